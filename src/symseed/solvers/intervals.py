"""Interval bounds of terms over the variable box (plain floats, widened outward).

Used for magnitudes: ``|t| <= mag[t]`` everywhere in the box lets the float-shadow query bound
rounding errors by constants, which keeps it linear.
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping

from symseed.core import ops
from symseed.core import terms as T

_W = 1 + 1e-9  # outward widening of every computed end


def _wide(lo: float, hi: float) -> tuple[float, float]:
    lo = lo * _W if lo < 0 else lo / _W
    hi = hi * _W if hi > 0 else hi / _W
    return (lo - 1e-300, hi + 1e-300)


def magnitudes(roots: Iterable[T.Term], box: Mapping[str, tuple[float, float]]) -> dict[int, float]:
    """``{term id: M}`` with ``|t| <= M`` over the box, for every real/int node below ``roots``
    whose bound is finite."""
    iv: dict[int, tuple[float, float]] = {}
    out: dict[int, float] = {}
    inf = math.inf
    for n in T.postorder(list(roots)):
        if n.sort == T.BOOL:
            continue
        op = n.op
        if op == "const":
            v = float(n.value)
            r = (v, v)
        elif op == "var":
            r = box.get(n.args[0], (-inf, inf))
        else:
            r = ops.enclose(op, *[iv.get(c.id, (-inf, inf)) for c in n.children()])
        r = _wide(*r)
        iv[n.id] = r
        m = max(abs(r[0]), abs(r[1]))
        if math.isfinite(m):
            out[n.id] = m
    return out
