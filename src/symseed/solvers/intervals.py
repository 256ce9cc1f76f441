"""Interval bounds of terms over the variable box (plain floats, widened outward).

Each operation's enclosure is its op-table form (:func:`symseed.core.ops.enclose`, ends widened
by far more than one rounding), so an enclosure holds both the exact real value of a term and
the value a float64 run computes for it, anywhere in the box; the backward steps of
:func:`contract` are the ops' backward rules over plain floats (``Op.backward_scalar``, ends
widened by a relative 1e-9 and 1e-300). Used for magnitudes (``|t| <= mag[t]`` everywhere in the box lets the
float-shadow query bound rounding errors by constants, which keeps it linear) and to decide a
literal over a box without a solver (:func:`decide`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from math import ceil, floor, isfinite  # unpatched: an analysis patches math.*

from symseed.core import ops, terms as T

_FULL = (-math.inf, math.inf)
_meet = ops.SCALAR.meet
#: the ops' backward rules over plain floats, by name (the op table's ``backward_scalar``):
#: the arithmetic ones, and the comparisons' (a literal that holds narrows its sides)
_BACKWARD = {name: op.backward_scalar for name, op in ops.OPS.items()
             if op.backward_scalar is not None and op.kind != "compare"}
_COMPARE = {name: op.backward_scalar for name, op in ops.OPS.items()
            if op.backward_scalar is not None and op.kind == "compare"}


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
            iv[n.id] = (v, v) if exact else ops.widen(v, v)  # an exact one has no rounding to allow for
        elif op == "var":
            iv[n.id] = tuple(box.get(n.args[0], (-inf, inf)))  # type: ignore[assignment]  # a (lo, hi) pair, maybe a list
        else:
            lo, hi = ops.enclose(op, *[iv.get(c.id, (-inf, inf)) for c in n.children()])
            iv[n.id] = _integral(lo, hi) if n.sort == T.INT else (lo, hi)
    return iv


def _integral(lo: float, hi: float) -> tuple[float, float]:
    """An integer term's enclosure without the widening's fringe: its values are integers, so
    ``x - 1`` over x in [1, 6] is [0, 5], not [-5e-324, 5] (which left ``x - 1 < 0`` undecided)."""
    ilo, ihi = (float(ceil(lo)) if isfinite(lo) else lo), (float(floor(hi)) if isfinite(hi) else hi)
    return (ilo, ihi) if ilo <= ihi else (lo, hi)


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


def _revise(lit: T.Term, order: list[T.Term], box: Mapping[str, tuple[float, float]]
            ) -> dict[str, tuple[float, float]] | None:
    """New bounds of the variables under one literal (only those that moved), None: empty."""
    held = _COMPARE.get(lit.op)
    if held is None or lit.args[0].sort == T.BOOL:
        return {}
    iv = enclosures([lit], box, order)
    left, right = lit.args
    A, B = held(iv[left.id], iv[right.id], left.sort == T.INT and right.sort == T.INT)
    nar = {left.id: A, right.id: B}
    out: dict[str, tuple[float, float]] = {}
    for n in reversed(order):
        N = nar.get(n.id)
        if N is None:
            continue
        if N[0] > N[1]:
            return None
        op = n.op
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
        rule = _BACKWARD.get(op)
        if rule is None:
            continue
        kids = tuple(n.children())
        got = rule(N, *[nar.get(k.id) or iv.get(k.id, _FULL) for k in kids])
        for kid, K in zip(kids, got):
            had = nar.get(kid.id)
            nar[kid.id] = K if had is None else _meet(had, K)  # (an operand twice: x - x)
    return out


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
_CMP: dict[str, Callable[[float, float, float, float], bool | None]] = {
    "lt": _decide_lt, "le": _decide_le, "eq": _decide_eq, "ne": _decide_ne,
    "gt": lambda a, b, c, d: _decide_lt(c, d, a, b),
    "ge": lambda a, b, c, d: _decide_le(c, d, a, b)}
