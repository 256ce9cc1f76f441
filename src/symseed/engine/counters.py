"""What the explorers of one analysis count (they share one :class:`Counters`; the analysis'
``Stats`` report them)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Counters:
    solver_calls: int = 0
    runs: int = 0
    infeasible: int = 0
    numeric_searches: int = 0
    cvc5_calls: int = 0
    rounding_unverified: int = 0
    #: witnesses whose replay the deadline interrupted (their path and returns come from the
    #: exploring run itself)
    unvalidated: int = 0
    #: branch and prune searches (symseed.solvers.icp), and the goals they proved infeasible
    interval_searches: int = 0
    interval_refuted: int = 0
