"""The version of symseed (a leaf module: any layer may read it)."""

__version__ = "0.1.0"
