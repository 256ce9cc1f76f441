"""Interval bounds of terms over the variable box (plain floats, widened outward).

Used for magnitudes: ``|t| <= mag[t]`` everywhere in the box lets the float-shadow query bound
rounding errors by constants, which keeps it linear.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Iterable, Mapping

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
        try:
            if op == "const":
                v = float(n.value)
                r = (v, v)
            elif op == "var":
                r = box.get(n.args[0], (-inf, inf))
            else:
                xs = [iv.get(c.id, (-inf, inf)) for c in n.children() if c.sort != T.BOOL]
                if op in ("to_real",):
                    r = xs[0]
                elif op == "neg":
                    r = (-xs[0][1], -xs[0][0])
                elif op in ("add", "sub"):
                    (a, b), (c, d) = xs
                    r = (a + c, b + d) if op == "add" else (a - d, b - c)
                elif op == "mul":
                    (a, b), (c, d) = xs
                    ps = [a * c, a * d, b * c, b * d]
                    ps = [0.0 if math.isnan(p) else p for p in ps]
                    r = (min(ps), max(ps))
                elif op == "div":
                    (a, b), (c, d) = xs
                    if c <= 0 <= d:
                        r = (-inf, inf)
                    else:
                        ps = [a / c, a / d, b / c, b / d]
                        r = (min(ps), max(ps))
                elif op == "pow":
                    a, b = xs[0]
                    k = int(n.args[1].value)
                    m = max(abs(a), abs(b)) ** k
                    r = (-m, m)
                elif op in ("cos", "sin", "tanh"):
                    r = (-1.0, 1.0)
                elif op == "atan":
                    r = (-math.pi / 2, math.pi / 2)
                elif op == "exp":
                    b = xs[0][1]
                    r = (0.0, math.exp(b) if b < 700 else inf)
                elif op == "sqrt":
                    b = xs[0][1]
                    r = (0.0, math.sqrt(b) if b >= 0 else 0.0)
                elif op in ("float32", "float16"):
                    a, b = xs[0]
                    r = (a * (1 + 2**-10) - 1e-30 if a < 0 else a, b * (1 + 2**-10) + 1e-30 if b > 0 else b)
                elif op in ("floor",):
                    a, b = xs[0]
                    r = (math.floor(a) if math.isfinite(a) else a, math.floor(b) if math.isfinite(b) else b)
                elif op == "ite":
                    (a, b), (c, d) = xs[-2], xs[-1]
                    r = (min(a, c), max(b, d))
                else:
                    r = (-inf, inf)
        except (OverflowError, ValueError, ZeroDivisionError):
            r = (-inf, inf)
        if any(math.isnan(e) for e in r):
            r = (-inf, inf)
        r = _wide(*r)
        iv[n.id] = r
        m = max(abs(r[0]), abs(r[1]))
        if math.isfinite(m):
            out[n.id] = m
    return out
