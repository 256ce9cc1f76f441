"""Path conditions as fast predicates, evaluated over whole batches of states at once (numpy,
:mod:`symseed.solvers.evaluate`).

A partition's condition is the conjunction of its literals. :func:`literals_of` gives them for a
:class:`~symseed.partitioning.Partition`, computed (its terms) or read from a file (its
``smtlib``, parsed back by :func:`symseed.core.smtlib.parse_smtlib`, the inverse of
:func:`symseed.core.terms.to_smtlib`; re-exported here).
:class:`Condition` evaluates them in float64 over arrays; this is the cheap filter, and every
state it accepts is still confirmed by a concrete replay (:class:`~symseed.partitioning.PathClassifier`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from symseed.core import terms as T
from symseed.core.smtlib import parse_smtlib, split_and
from symseed.partitioning import Partition
from symseed.solvers.compiled import predicate_fn

__all__ = ["Condition", "is_zero_measure", "literals_of", "parse_smtlib", "split_and"]


def literals_of(partition: Partition) -> list[T.Term]:
    """The literals of a :class:`~symseed.partitioning.Partition` (computed, or read from a
    file: its ``smtlib`` parsed back), conjunctions split."""
    return [x for lit in partition.literals for x in split_and(lit)]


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
