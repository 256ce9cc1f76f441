"""The concolic engine: proxies, decisions and the path explorer (the term language is in
:mod:`symseed.core`).

Importing the package installs numpy's override protocols for proxies
(:mod:`.numpy_support` registers them with :mod:`.proxy`, which never imports it back).
"""

from symseed.engine import numpy_support as _numpy_support  # noqa: F401  (registers the protocols)
