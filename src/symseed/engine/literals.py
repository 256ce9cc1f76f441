"""Questions about path literals that the tree and the reach strategies ask without a solver:
repeats dropped, whether a term rounds in float64 or is abstracted by z3, the bound a literal
puts on one variable, and whether simple comparisons hold at a point."""

from __future__ import annotations

import itertools
import operator
from collections.abc import Callable, Iterable, Sequence
from fractions import Fraction
from math import isfinite  # unpatched: an analysis patches math.* with its models

from symseed.core import terms as T
from symseed.engine import tracer
from symseed.engine.concolic import Point
from symseed.engine.tracer import outcome_literal

#: a box of the inputs: name -> (low, high)
Bounds = dict[str, tuple[float, float]]


def distinct(lits: Iterable[T.Term]) -> tuple[T.Term, ...]:
    """The literals without repeats, in order (terms are interned: equal ones are the same)."""
    return tuple(dict.fromkeys(lits))


def run_literals(run: tracer.Run) -> tuple[T.Term, ...]:
    """The path condition of a run: its decisions' literals, without repeats (repeated
    decisions dropped first: a deep path takes the same one again and again)."""
    return distinct(itertools.starmap(outcome_literal, dict.fromkeys(run.decisions)))


def has_float_arith(t: T.Term, memo: dict[int, bool]) -> bool:
    """Whether evaluating ``t`` involves float operations that round (or a folded constant that
    the program computed in floats). ``memo``: term id -> answer, shared by the calls of one
    exploration (deep paths share their subterms: without it, a path costs its length squared)."""
    return below_any(t, memo, _rounds)


def _rounds(n: T.Term) -> bool:
    return (n.sort == T.REAL and n.op not in ("var", "const", "to_real", "neg")) or (
        n.op == "const" and n.sort == T.REAL and Fraction(float(n.value)) != n.value)


def abstracted(n: T.Term) -> bool:
    """Whether z3 abstracts the node (its answers about terms above it are approximate)."""
    return n.op in T.TRANSCENDENTAL or n.op in T.ROUNDING


def below_any(t: T.Term, memo: dict[int, bool], own: Callable[[T.Term], bool]) -> bool:
    """Whether ``own`` holds for a node of ``t`` (memoised by term id in ``memo``)."""
    got = memo.get(t.id)
    if got is not None:
        return got
    kids = [memo.get(c.id) for c in t.children()]
    if None not in kids:  # (a new literal on known subterms: a deep path's usual one)
        got = memo[t.id] = own(t) or any(kids)
        return got
    for n in T.postorder([t], stop=memo):
        if n.id not in memo:
            memo[n.id] = own(n) or any(memo[c.id] for c in n.children())
    return memo[t.id]


def narrowed(box: Bounds, lit: T.Term) -> Bounds:
    """``box`` with the bound that ``lit`` puts on one variable (``x <= c``, ``x == c``, ...:
    exact in floats too) applied; the same dict when it puts none."""
    if lit.op not in ("lt", "le", "gt", "ge", "eq") or lit.args[0].op != "var" or not lit.args[1].is_const:
        return box
    name, c = lit.args[0].args[0], lit.args[1].value
    if name not in box or isinstance(c, bool):
        return box
    lo, hi = box[name]
    c = float(c)
    if lit.op in ("lt", "le", "eq") and c < hi:
        hi = c
    if lit.op in ("gt", "ge", "eq") and c > lo:
        lo = c
    if (lo, hi) == box[name]:
        return box
    out = dict(box)
    out[name] = (lo, hi)
    return out


_CMP_FLOAT = {"lt": operator.lt, "le": operator.le, "gt": operator.gt, "ge": operator.ge,
              "eq": operator.eq, "ne": operator.ne}

#: a literal ``input <op> constant`` as (input, op, constant)
SimpleForm = tuple[str, str, "int | float"]


def simple_form(lit: T.Term) -> SimpleForm | None:
    if lit.op not in _CMP_FLOAT or lit.args[0].op != "var" or not lit.args[1].is_const:
        return None
    c = lit.args[1].value
    if isinstance(c, bool):
        return None
    if isinstance(c, int):
        return lit.args[0].args[0], lit.op, c
    f = float(c)
    if not isfinite(f) or f.as_integer_ratio() != (c.numerator, c.denominator):
        return None
    return lit.args[0].args[0], lit.op, f


class SimpleHold:
    """Whether every literal compares an input with a float64 (or integer) constant and holds
    at a point: such a comparison is exact in floats, so no exact evaluation is needed.
    Remembers each literal's form (literal id -> (input, comparison, constant), or None)."""

    def __init__(self) -> None:
        self._forms: dict[int, SimpleForm | None] = {}

    def __call__(self, lits: Sequence[T.Term], point: Point) -> bool:
        for lit in lits:
            if lit.id not in self._forms:
                self._forms[lit.id] = simple_form(lit)
            got = self._forms[lit.id]
            if got is None:
                return False
            name, op, c = got
            x = point.get(name)
            if x is None or isinstance(x, bool) or not _CMP_FLOAT[op](x, c):
                return False
        return True
