"""Interval bounds of terms over the variable box (plain floats, widened outward).

Every computed end is widened by a relative 1e-9 (and 1e-300), far more than one rounding, so an
enclosure holds both the exact real value of a term and the value a float64 run computes for it,
anywhere in the box. Used for magnitudes (``|t| <= mag[t]`` everywhere in the box lets the
float-shadow query bound rounding errors by constants, which keeps it linear) and to decide a
literal over a box without a solver (:func:`decide`).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Iterable, Mapping

from symseed.engine import terms as T

_W = 1 + 1e-9  # outward widening of every computed end


def _wide(lo: float, hi: float) -> tuple[float, float]:
    lo = lo * _W if lo < 0 else lo / _W
    hi = hi * _W if hi > 0 else hi / _W
    return (lo - 1e-300, hi + 1e-300)


def magnitudes(roots: Iterable[T.Term], box: Mapping[str, tuple[float, float]]) -> dict[int, float]:
    """``{term id: M}`` with ``|t| <= M`` over the box, for every real/int node below ``roots``
    whose bound is finite."""
    out: dict[int, float] = {}
    for nid, r in enclosures(roots, box).items():
        m = max(abs(r[0]), abs(r[1]))
        if math.isfinite(m):
            out[nid] = m
    return out


def enclosures(roots: Iterable[T.Term], box: Mapping[str, tuple[float, float]],
               order: list[T.Term] | None = None) -> dict[int, tuple[float, float]]:
    """``{term id: (lo, hi)}`` for every real/int node below ``roots``: over the box, the term's
    exact value and its float64 value lie in ``[lo, hi]``. ``order``: the nodes in post-order,
    when the caller has them."""
    iv: dict[int, tuple[float, float]] = {}
    inf = math.inf
    for n in (order if order is not None else T.postorder(list(roots))):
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
        iv[n.id] = _wide(*r)
    return iv


def decide(lit: T.Term, box: Mapping[str, tuple[float, float]],
           order: list[T.Term] | None = None) -> bool | None:
    """Whether the literal holds everywhere in the box (True), nowhere (False), in the reals and
    in every float64 run alike, or None when the enclosures cannot tell. ``order``: its nodes in
    post-order."""
    iv = enclosures([lit], box, order)

    def truth(t: T.Term) -> bool | None:
        op = t.op
        if op == "not":
            v = truth(t.args[0])
            return None if v is None else not v
        if op in ("and", "or"):
            a, b = truth(t.args[0]), truth(t.args[1])
            if op == "and":
                return False if a is False or b is False else (True if a and b else None)
            return True if a is True or b is True else (False if a is False and b is False else None)
        if op == "const" and isinstance(t.value, bool):
            return t.value
        if op not in _CMP or t.args[0].sort == T.BOOL:
            return None
        (a, b), (c, d) = iv[t.args[0].id], iv[t.args[1].id]
        return _CMP[op](a, b, c, d)

    return truth(lit)


def _decide_lt(a: float, b: float, c: float, d: float) -> bool | None:
    return True if b < c else (False if a >= d else None)


def _decide_le(a: float, b: float, c: float, d: float) -> bool | None:
    return True if b <= c else (False if a > d else None)


def _decide_eq(a: float, b: float, c: float, d: float) -> bool | None:
    return False if b < c or a > d else None


def _decide_ne(a: float, b: float, c: float, d: float) -> bool | None:
    return True if b < c or a > d else None


#: (lo, hi) of both sides -> truth of ``left op right`` over the box (None: cannot tell)
_CMP = {"lt": _decide_lt, "le": _decide_le, "eq": _decide_eq, "ne": _decide_ne,
        "gt": lambda a, b, c, d: _decide_lt(c, d, a, b),
        "ge": lambda a, b, c, d: _decide_le(c, d, a, b)}
