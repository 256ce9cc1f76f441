"""The Safari Car step function with a typed signature, as CrossHair needs it.

CrossHair reads parameter annotations to pick symbolic types, and ``pre:`` lines in the
docstring as preconditions. This wrapper only forwards to ``examples/safari.py:step``; it is the
target of ``crosshair cover --coverage_type=path crosshair_safari.safari`` in ``run.py``.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "examples"))

from safari import step  # noqa: E402


def safari(p: float, v: float, a: int):
    """
    pre: -1.2 <= p <= 2.4
    pre: -0.07 <= v <= 0.07
    pre: 0 <= a <= 2
    """
    return step(p, v, a)


def safari_guarded(p: float, v: float, a: int):
    """The same, with the bounds as an explicit guard (``crosshair cover`` does not apply ``pre:``
    conditions): out-of-bounds inputs take one early-return path instead of many."""
    if not (-1.2 <= p <= 2.4 and -0.07 <= v <= 0.07 and a in (0, 1, 2)):
        return None
    return step(p, v, a)
