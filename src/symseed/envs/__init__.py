"""The paper's environments as pure step functions with thin Gymnasium wrappers."""

from __future__ import annotations


def register() -> None:
    """Register every symseed environment under the ``symseed/`` namespace (idempotent)."""
