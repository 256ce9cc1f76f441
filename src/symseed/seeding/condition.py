"""Path conditions as fast predicates: parsed back from a partitioning's SMT-LIB text, evaluated
over whole batches of states at once (numpy, :mod:`symseed.solvers.evaluate`).

A partition's condition is the conjunction of its literals. :func:`literals_of` gives them for an
in-memory :class:`~symseed.partitioning.Partition` (its terms) or for the JSON of one (its
``smtlib``, parsed by :func:`parse_smtlib`, the inverse of :func:`symseed.core.terms.to_smtlib`).
:class:`Condition` evaluates them in float64 over arrays; this is the cheap filter, and every
state it accepts is still confirmed by a concrete replay (:mod:`symseed.seeding.replay`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from symseed.core import ops, terms as T
from symseed.errors import UsageError
from symseed.solvers.compiled import predicate_fn

#: SMT-LIB heads of the ops that :func:`~symseed.core.terms.to_smtlib` writes as applications
#: (``-`` is both ``sub`` and ``neg``: told apart by the operand count; n-ary ones fold left)
_HEADS = {op.smtlib: op.name for op in ops.OPS.values()
          if op.smt_text is None and op.name not in ("neg", "pow")}
#: float formats by (exponent bits, significand bits), inside ``fp.to_real``
_FORMATS = {op.rounding[2:]: op.name for op in ops.OPS.values() if op.rounding is not None}


def _tokens(text: str) -> list[str]:
    return text.replace("(", " ( ").replace(")", " ) ").split()


def _sexpr(tokens: list[str], i: int) -> tuple[Any, int]:
    if tokens[i] == "(":
        out = []
        i += 1
        while tokens[i] != ")":
            item, i = _sexpr(tokens, i)
            out.append(item)
        return out, i + 1
    return tokens[i], i + 1


def parse_smtlib(text: str, sorts: Mapping[str, str]) -> T.Term:
    """The boolean term of ``(assert ...)`` text written by :func:`~symseed.core.terms.to_smtlib`.

    ``sorts`` maps each variable name to ``"real"`` or ``"int"``.
    """
    toks = _tokens(text)
    try:
        tree, end = _sexpr(toks, 0)
    except IndexError:
        raise UsageError(f"unbalanced SMT-LIB condition: {text[:80]!r}") from None
    if end != len(toks) or not (isinstance(tree, list) and len(tree) == 2 and tree[0] == "assert"):
        raise UsageError(f"a partition's smtlib must be one (assert ...), got {text[:80]!r}")
    return _build(tree[1], sorts)


def _build(e: Any, sorts: Mapping[str, str]) -> T.Term:
    if isinstance(e, str):
        if len(e) > 2 and e[0] == e[-1] == "|":  # a quoted symbol: |pos[0]|
            e = e[1:-1]
        if e in ("true", "false"):
            return T.mk_const(e == "true")
        if e in sorts:
            return T.mk_var(e, T.INT if sorts[e] == "int" else T.REAL)
        try:
            return T.mk_const(int(e)) if e.lstrip("-").isdigit() else T.mk_const(Fraction(e))
        except ValueError:
            raise UsageError(f"unknown name {e!r} in a partition's smtlib (state and action "
                             f"variables: {', '.join(sorts)})") from None
    if not e:
        raise UsageError("empty expression in a partition's smtlib")
    head = e[0]
    if isinstance(head, list):  # ((_ to_fp 8 24) RNE x) inside fp.to_real
        raise UsageError(f"unsupported SMT-LIB expression {e!r}")
    if head == "fp.to_real":
        inner = e[1]
        eb, sb = int(inner[0][2]), int(inner[0][3])
        fmt = _FORMATS.get((eb, sb))
        if fmt is None:
            raise UsageError(f"unsupported float format ({eb}, {sb}) in a partition's smtlib")
        return T.mk_round(fmt, _build(inner[2], sorts))
    args = [_build(a, sorts) for a in e[1:]]
    if head == "-" and len(args) == 1:
        return T.mk_neg(args[0])
    name = _HEADS.get(head)
    if name is None:
        raise UsageError(f"unsupported SMT-LIB operator {head!r} in a partition's smtlib")
    if ops.OPS[name].arity != 2:
        return T.mk(name, *args)
    out = args[0]
    for a in args[1:]:
        out = T.mk(name, out, a)
    return out


def split_and(t: T.Term) -> list[T.Term]:
    """The conjuncts of a (nested) conjunction."""
    if t.op == "and":
        return split_and(t.args[0]) + split_and(t.args[1])
    if t.is_const and t.value is True:
        return []
    return [t]


def literals_of(partition: Any, sorts: Mapping[str, str]) -> list[T.Term]:
    """The literals of a :class:`~symseed.partitioning.Partition` or of its JSON dict."""
    lits = getattr(partition, "literals", None)
    if lits is not None:
        return [x for lit in lits for x in split_and(lit)]
    return split_and(parse_smtlib(partition["smtlib"], sorts))


def is_zero_measure(lits: Sequence[T.Term], real_names: set[str]) -> bool:
    """Does the condition force an equality between real-valued terms of real variables?

    The zero set of a non-constant real analytic function has measure zero, so such a partition
    is a curve or a point of the real state space (the paper's ``p == 0.6`` and
    ``p == 2.4 && v == 0.07``); noise or a walk almost surely leaves it, so it keeps its witness
    alone. Integer equalities (``row == 6``) do not count: integers live on their lattice; nor
    do equalities through float32 rounding or floor, which are constant on intervals.
    """
    for lit in lits:
        # rounding (float32(x) == c) and floors are piecewise constant: their level sets
        # have volume, so such an equality does not make the partition zero-measure
        if (lit.op == "eq" and lit.args[0].sort == T.REAL and lit.variables() & real_names
                and not any(n.op in T.ROUNDING or n.op == "floor" for n in T.postorder([lit]))):
            return True
    return False


class Condition:
    """The conjunction of literals as a vectorised predicate over named arrays, compiled once
    (:func:`symseed.solvers.compiled.predicate_fn`: straight-line numpy code, shared subterms
    computed once, the float64 semantics of numeric search)."""

    def __init__(self, lits: Sequence[T.Term]) -> None:
        self.lits = list(lits)
        self._fn = predicate_fn(self.lits)

    def __call__(self, points: Mapping[str, np.ndarray]) -> np.ndarray:
        return self._fn(points)
