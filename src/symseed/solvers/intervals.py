"""Interval bounds of terms over the variable box (plain floats, widened outward).

Each operation's enclosure is its op-table form (:func:`symseed.core.ops.enclose`, ends widened
by far more than one rounding), so an enclosure holds both the exact real value of a term and
the value a float64 run computes for it, anywhere in the box; the backward steps of
:func:`contract` are widened by a relative 1e-9 (and 1e-300). Used for magnitudes (``|t| <= mag[t]`` everywhere in the box lets the
float-shadow query bound rounding errors by constants, which keeps it linear) and to decide a
literal over a box without a solver (:func:`decide`).
"""

from __future__ import annotations

import math
from math import ceil, floor, isfinite, isnan  # unpatched: an analysis patches math.*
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
    out: dict[int, float] = {}
    for nid, r in enclosures(roots, box).items():
        m = max(abs(r[0]), abs(r[1]))
        if isfinite(m):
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
        if op == "const":
            v = float(n.value)
            exact = isinstance(n.value, (bool, int)) or v.as_integer_ratio() == (n.value.numerator, n.value.denominator)
            iv[n.id] = (v, v) if exact else _wide(v, v)  # an exact one has no rounding to allow for
        elif op == "var":
            iv[n.id] = tuple(box.get(n.args[0], (-inf, inf)))  # type: ignore[assignment]
        else:
            iv[n.id] = ops.enclose(op, *[iv.get(c.id, (-inf, inf)) for c in n.children()])
    return iv


def contract(lits: list[T.Term], box: Mapping[str, tuple[float, float]],
             orders: dict[int, list[T.Term]] | None = None,
             rounds: int = 4) -> dict[str, tuple[float, float]] | None:
    """The box narrowed by the conjunction of ``lits`` (each literal's enclosures forward, then
    its comparison propagated back down to the variables; passes repeated while a bound moves
    by more than 1% of its width), or None when no point of the box satisfies them, in the
    reals or in any float64 run (the backward steps are widened like the forward ones).
    ``orders``: literal id -> its nodes in post-order, kept by the caller between calls."""
    cur = dict(box)
    for _ in range(rounds):
        moved = False
        for lit in lits:
            order = orders.get(lit.id) if orders is not None else None
            if order is None:
                order = T.postorder([lit])
                if orders is not None:
                    orders[lit.id] = order
            got = _revise(lit, order, cur)
            if got is None:
                return None
            for name, (lo, hi) in got.items():
                olo, ohi = cur[name]
                if lo > olo or hi < ohi:
                    w = ohi - olo
                    if not isfinite(w) or (lo - olo) + (ohi - hi) > 0.01 * w:
                        moved = True
                    cur[name] = (max(lo, olo), min(hi, ohi))
        if not moved:
            break
    return cur


def _meet(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    return (max(a[0], b[0]), min(a[1], b[1]))


def _revise(lit: T.Term, order: list[T.Term], box: Mapping[str, tuple[float, float]]
            ) -> dict[str, tuple[float, float]] | None:
    """New bounds of the variables under one literal (only those that moved), None: empty."""
    if lit.op not in ("lt", "le", "gt", "ge", "eq") or lit.args[0].sort == T.BOOL:
        return {}
    iv = enclosures([lit], box, order)
    inf = math.inf
    left, right = lit.args
    A, B = iv[left.id], iv[right.id]
    # strict comparisons of integers move the bound by one; others are closed over-approximations
    gap = 1 if lit.op in ("lt", "gt") and left.sort == T.INT and right.sort == T.INT else 0
    if lit.op in ("lt", "le"):
        nar = {left.id: _meet(A, (-inf, B[1] - gap)), right.id: _meet(B, (A[0] + gap, inf))}
    elif lit.op in ("gt", "ge"):
        nar = {left.id: _meet(A, (B[0] + gap, inf)), right.id: _meet(B, (-inf, A[1] - gap))}
    else:
        both = _meet(A, B)
        nar = {left.id: both, right.id: both}
    out: dict[str, tuple[float, float]] = {}
    for n in reversed(order):
        N = nar.get(n.id)
        if N is None:
            continue
        if N[0] > N[1]:
            return None
        op = n.op
        kids = [c for c in n.children()]
        if op == "var":
            name = n.args[0]
            if name in box:
                lo, hi = _meet(box[name], N)
                if n.sort == T.INT:
                    lo, hi = (ceil(lo) if isfinite(lo) else lo), (floor(hi) if isfinite(hi) else hi)
                if lo > hi:
                    return None
                if (lo, hi) != tuple(box[name]):
                    prev = out.get(name, box[name])
                    out[name] = _meet(prev, (lo, hi))
            continue
        targets: list[tuple[T.Term, tuple[float, float]]] = []
        try:
            if op == "to_real":
                targets = [(kids[0], N)]
            elif op == "neg":
                targets = [(kids[0], (-N[1], -N[0]))]
            elif op in ("add", "sub", "mul", "div"):
                N = _wide(*N)  # the value before this node's rounding (float64 runs)
            if op in ("add", "sub"):
                (a, b), (c, d) = iv[kids[0].id], iv[kids[1].id]
                if op == "add":
                    targets = [(kids[0], _wide(N[0] - d, N[1] - c)), (kids[1], _wide(N[0] - b, N[1] - a))]
                else:
                    targets = [(kids[0], _wide(N[0] + c, N[1] + d)), (kids[1], _wide(a - N[1], b - N[0]))]
            elif op in ("mul", "div"):
                (a, b), (c, d) = iv[kids[0].id], iv[kids[1].id]
                if op == "mul" and not c <= 0 <= d:  # left = N / right
                    targets.append((kids[0], _quotient(N, (c, d))))
                if op == "mul" and not a <= 0 <= b:
                    targets.append((kids[1], _quotient(N, (a, b))))
                if op == "div" and not c <= 0 <= d:  # left = N * right
                    ps = [N[0] * c, N[0] * d, N[1] * c, N[1] * d]
                    if not any(isnan(p) for p in ps):
                        targets.append((kids[0], _wide(min(ps), max(ps))))
        except (OverflowError, ValueError, ZeroDivisionError):
            targets = []
        for kid, K in targets:
            if isnan(K[0]) or isnan(K[1]):
                continue
            prev = nar.get(kid.id, iv.get(kid.id, (-inf, inf)))
            nar[kid.id] = _meet(prev, K)
    return out


def _quotient(N: tuple[float, float], D: tuple[float, float]) -> tuple[float, float]:
    """An enclosure of N / D for D not containing 0."""
    ps = [N[0] / D[0], N[0] / D[1], N[1] / D[0], N[1] / D[1]]
    if any(isnan(p) for p in ps):
        return (-math.inf, math.inf)
    return _wide(min(ps), max(ps))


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
        (al, ah), (bl, bh) = iv[t.args[0].id], iv[t.args[1].id]
        return _CMP[op](al, ah, bl, bh)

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
