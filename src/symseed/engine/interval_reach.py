"""Reaching a goal by sampling and interval constraint propagation (the reach strategy
:func:`symseed.engine.strategies.interval_search`), for the path conditions that z3 and cvc5
give up on (large, with transcendental functions or float32 rounding: Acrobot's RK4 through
``cos``/``sin`` and rational terms).

Attempts of growing budget (:data:`LEVELS`), each given to every open goal before the next: a
focused search (:func:`symseed.solvers.numeric.focused`: a cross-entropy search through the
compiled condition, from uniform points, points near the box's faces and the witnesses of the
runs that share the goal's prefix), and branch and prune (:mod:`symseed.solvers.icp`). Each
candidate point is run concretely and kept only if it follows the path; every box pruned
proves that no float64 run takes the path (the enclosures hold the program's float64 values),
so the goal is infeasible. What the last attempt leaves open is unknown, with the account of
every attempt."""

from __future__ import annotations

from collections.abc import Iterable

from symseed.core import terms as T
from symseed.engine.concolic import Key, Point
from symseed.engine.reach import Search
from symseed.engine.tree import Goal
from symseed.solvers import icp, numeric

#: conditions with at least this many nodes and a transcendental function or a float rounding
#: go to interval propagation before z3 (smaller ones are z3's and cvc5's to decide first)
MIN_NODES = 100
#: the attempts at a goal, each (rounds of the focused search, the rounds without progress it
#: allows, boxes of branch and prune); a goal an attempt leaves open waits until every other
#: goal has had that attempt, then gets the next. Budgets are counts, so that the same inputs
#: give the same partitions under any load.
#: Measured on Acrobot (``benchmarks/acrobot.py``): on its own box, whole-box propagation
#: refuted ~7% of the open goals at 57 ms each, and 64 to 20,480 boxes at once cost 0.1-1.5 s
#: per goal (so they come after every goal's first search); with its velocities narrowed to
#: +-4 rad/s, 4,096 boxes refute 198 of the 210 infeasible branches and 65,536 the other 12.
#: The third attempt's longer search finds thin paths the first one stopped short of
LEVELS: tuple[tuple[int, int, int], ...] = ((3, 2, 0), (0, 0, 4096), (30, 4, 0), (0, 0, 65_536))
SECONDS = 30.0
#: whether a goal that interval propagation leaves open goes on to z3, cvc5 and the float
#: checks (on Acrobot-sized conditions they time out: 20 s per query, never an answer)
GIVE_TO_SOLVERS = False
#: the centred form in branch and prune: fewer boxes on small problems, but on Acrobot half
#: the boxes per second and no goal decided that plain propagation leaves open (measured)
CENTRED = False
#: how many witnesses of the runs below the goal's prefix the focused search starts from
STARTS = 16


def wanted(path_lits: list[T.Term]) -> bool:
    nodes = T.postorder(path_lits)
    if len(nodes) < MIN_NODES:
        return False
    return any(n.op in T.TRANSCENDENTAL or n.op in T.ROUNDING for n in nodes)


def _first(search: Search, goal: Goal, points: Iterable[Point], limit: int | None = None
           ) -> tuple[Key | None] | None:
    """Run the points until one reaches the goal (its key), the goal is resolved by another run,
    or the deadline: ``(key or None,)`` then; None when the points (or ``limit`` of them) ran out."""
    for i, q in enumerate(points):
        got = search.prober.try_point(q, goal)
        if got is not None or goal.resolved() or search.late():
            return (got,)
        if limit is not None and i + 1 >= limit:
            break
    return None


def reach(search: Search, goal: Goal, path_lits: list[T.Term], level: int = 0, before: str = ""
          ) -> tuple[Key | None, str, str]:
    """Try to reach ``goal`` of the explorer that ``search`` serves: (key reached or None,
    verdict, reason), with the budgets of attempt ``level`` (:data:`LEVELS`). Verdicts: ``"done"`` (reached,
    resolved by another run, or the deadline), ``"infeasible"`` (every box pruned),
    ``"retry"`` (open: ask again at the next level once the other goals are decided),
    ``"unknown"`` (open after the last level, with the reason), ``"open"`` (left to the
    solvers); the caller marks the goal. ``before``: the account of the earlier attempts,
    which the reason goes on from."""
    rounds, patience, boxes = LEVELS[level]
    rng, late = search.prober.rng, search.late
    if rounds:
        starts = search.tree.witnesses_below(goal.prefix, STARTS)
        found = numeric.focused(path_lits, search.space.box, rng, starts, rounds=rounds,
                                patience=patience, stop=late)
        if (done := _first(search, goal, found)) is not None:
            return done[0], "done", ""
    searched = [before] if before else []
    if rounds:
        searched.append(f"the focused search ({rounds} rounds of 4096 points)")
    if boxes:
        search.counters.interval_searches += 1
        bnp = icp.Search(path_lits, search.space.box, max_boxes=boxes, seconds=SECONDS, stop=late,
                         rng=rng, centred=CENTRED, probe_every=4)
        if (done := _first(search, goal, bnp)) is not None:
            return done[0], "done", ""
        if late():
            return None, "done", ""
        if bnp.outcome.status == "infeasible":
            search.counters.interval_refuted += 1
            return None, "infeasible", ""
        searched.append(bnp.outcome.describe())
    if late():
        return None, "done", ""
    why = "; ".join(searched)
    if level + 1 < len(LEVELS):
        return None, "retry", why
    return None, ("open" if GIVE_TO_SOLVERS else "unknown"), "no witness found and not refuted: " + why
