"""What the reach strategies share: the protocol they follow, the explorer as they see it, and
the searches that several of them use (a point and its float neighbours, the numeric search
over the program's float64 arithmetic, interval bounds of a prefix).

A strategy is a function ``(search, goal, path) -> Done | None``: it tries to reach the goal
(running the program on the points it finds: a point counts only if its run takes the path),
or marks it infeasible or unknown in the tree. ``Done`` ends the goal's turn (reached, marked,
resolved by some other run, or the deadline); None leaves it to the next strategy of the plan
(:func:`symseed.engine.strategies.plan`).
"""

from __future__ import annotations

import itertools
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from math import isfinite  # unpatched: an analysis patches math.* with its models
from typing import TYPE_CHECKING, Protocol

import numpy as np

from symseed.core import terms as T
from symseed.engine.concolic import Key, Point
from symseed.engine.counters import Counters
from symseed.engine.literals import Bounds, narrowed
from symseed.engine.space import InputSpace
from symseed.engine.spec import Options
from symseed.engine.tree import DecisionTree, Goal
from symseed.solvers import intervals, numeric
from symseed.solvers.evaluate import batch_violation
from symseed.solvers.worker import SolverProcess

if TYPE_CHECKING:
    from symseed.engine.finite_reach import IntegerGrid

#: literals with more nodes than this are not tried by interval evaluation before the solver
#: (it would cost a deep path its length squared)
MAX_INTERVAL_NODES = 64

#: uniform points of a contracted box tried before z3 refines its abstraction
_CONTRACTED_SAMPLES = 256


class Prober(Protocol):
    """The explorer as a strategy sees it: the inputs, its runs, its clock."""

    @property
    def counters(self) -> Counters: ...

    @property
    def space(self) -> InputSpace: ...

    #: the numeric searches' random numbers (one stream per explorer)
    @property
    def rng(self) -> np.random.Generator: ...

    def try_point(self, point: Point, goal: Goal) -> Key | None:
        """Run the program on ``point`` (moved into the box); the path, if it reaches ``goal``."""

    def late(self) -> bool:
        """Whether the deadline has passed (a goal then stays as it is)."""


@dataclass(frozen=True)
class Done:
    """A goal's turn is over: ``key`` is the path reached, if a run of the strategy reached it."""

    key: Key | None = None


class Search:
    """The state the strategies of one explorer share."""

    def __init__(self, prober: Prober, tree: DecisionTree, solver: SolverProcess,
                 options: Options, stream: bytes) -> None:
        self.prober = prober
        self.tree = tree
        self.solver = solver
        self.options = options
        #: z3 timed out on some goal: the cheap numeric search goes first from then on
        self.struggling = False
        #: memo of terms (by id): rounds in float64, abstracted by z3, nodes in post-order
        self.float_arith: dict[int, bool] = {}
        self.abstract: dict[int, bool] = {}
        self.lit_order: dict[int, list[T.Term] | None] = {}
        #: the box that the latest interval propagation left (``contracted_empty``)
        self.contracted: Bounds | None = None
        #: the integer grids of ``finite_reach``, by the inputs' names (draws join the box)
        self.grids: dict[tuple[str, ...], IntegerGrid] = {}
        #: the inputs whose every point has run or been placed on its path
        #: (:mod:`.enumeration`), once the explorer's pass is over; and, by the id of a node
        #: of the tree, whether its goals' conditions (its prefix's and its own term) name
        #: those inputs alone
        self.enumerated: frozenset[str] | None = None
        self.on_grid: dict[int, bool] = {}
        #: draws the points of ``try_contracted`` (the numeric search keeps ``rng`` to itself)
        self.box_rng = np.random.default_rng([options.seed, zlib.crc32(stream), 2])

    @property
    def counters(self) -> Counters:
        return self.prober.counters

    @property
    def space(self) -> InputSpace:
        return self.prober.space

    def late(self) -> bool:
        return self.prober.late()

    def over(self, got: Key | None, goal: Goal) -> Done | None:
        """``Done(got)`` when a run reached the goal, another run resolved it or the deadline
        passed; None when the goal is still open for the next step."""
        if got is not None or goal.resolved() or self.late():
            return Done(got)
        return None


class PathCondition:
    """A goal's path condition: the prefix's literals and the goal's (``literals``), and with
    the input bounds (``lits``: what the solver is asked). Computed once, when first needed,
    with the bounds known then."""

    def __init__(self, tree: DecisionTree, space: InputSpace, goal: Goal) -> None:
        self._tree, self._space, self._goal = tree, space, goal
        self._literals: list[T.Term] | None = None
        self._lits: list[T.Term] = []

    def _compute(self) -> list[T.Term]:
        if self._literals is None:
            self._literals = self._goal.prefix_literals() + self._goal.literals()
            self._lits = self._space.bounds + self._literals
        return self._literals

    @property
    def literals(self) -> list[T.Term]:
        return self._compute()

    @property
    def lits(self) -> list[T.Term]:
        self._compute()
        return self._lits


#: a reach strategy (see the module's docstring)
Strategy = Callable[[Search, Goal, PathCondition], "Done | None"]


def try_around(search: Search, point: Point, goal: Goal, n: int) -> Key | None:
    """Run ``point``, then up to ``n`` of its float neighbours, until one reaches the goal."""
    ex = search.prober
    got = ex.try_point(point, goal)
    if got is not None:
        return got
    for q in itertools.islice(numeric.float_neighbours(point, ex.space.box, ex.rng), n):
        if goal.resolved() or ex.late():
            return None
        got = ex.try_point(q, goal)
        if got is not None:
            return got
    return None


def numeric_search(search: Search, path_lits: list[T.Term], goal: Goal, hint: Point | None) -> Key | None:
    """Numeric search over the program's own float arithmetic."""
    ex = search.prober
    ex.counters.numeric_searches += 1
    for q in numeric.candidates(path_lits, ex.space.box, ex.rng, hint=hint,
                                rounds=search.options.numeric_rounds, stop=ex.late):
        if goal.resolved() or ex.late():
            return None
        got = try_around(search, q, goal, 8)
        if got is not None:
            return got
    return None


# ---------------------------------------------------------------------- interval bounds


def interval_order(search: Search, lit: T.Term) -> list[T.Term] | None:
    """The literal's nodes in post-order, or None when it is too large for interval work."""
    if lit.id not in search.lit_order:
        nodes = T.postorder([lit])
        search.lit_order[lit.id] = nodes if len(nodes) <= MAX_INTERVAL_NODES else None
    return search.lit_order[lit.id]


def prefix_box(search: Search, goal: Goal) -> Bounds:
    """The bounds that the simple literals (``x <= c``) of the goal's prefix leave of the box
    (kept by node: ``InputSpace.prefix_boxes``)."""
    boxes = search.space.prefix_boxes
    box = boxes.get(id(goal.node))
    if box is not None:
        return box
    nodes = goal.nodes
    i = len(nodes) - 1
    while i and id(nodes[i]) not in boxes:
        i -= 1
    box = boxes.get(id(nodes[i]), search.space.box_bounds) if i else search.space.box_bounds
    for j in range(i, len(nodes) - 1):
        box = narrowed(box, goal.literal_at(j))
        boxes[id(nodes[j + 1])] = box
    return box


def contracted_empty(search: Search, goal: Goal, path_lits: list[T.Term]) -> bool:
    """Whether interval constraint propagation over the path's literals (those small enough)
    empties the box: then neither a real solution nor a float64 run takes the path."""
    small: list[T.Term] = []
    budget = MAX_INTERVAL_NODES * 8  # the goal and the latest literals first
    for lit in reversed(path_lits):
        order = interval_order(search, lit)
        if order is None and not small:  # the goal's own literal is too large: no use
            return False
        if order is not None:
            budget -= len(order)
            if budget < 0:
                break
            small.append(lit)
    orders = {l.id: o for l in small if (o := search.lit_order[l.id]) is not None}
    search.contracted = intervals.contract(small, prefix_box(search, goal), orders)
    return search.contracted is None


def try_contracted(search: Search, goal: Goal, path_lits: list[T.Term]) -> Key | None:
    """Before z3 refines its abstraction: a few uniform points of the box that interval
    propagation left (``contracted_empty``, just before) that satisfy the path condition in
    float64 are run (a thin sliver of the box is often all that is left)."""
    box, space, ex = search.contracted, search.space, search.prober
    if not box or len(space.symbolic) != len(box):
        return None
    names = list(space.box.names)
    pts: dict[str, np.ndarray] = {}
    for name, is_int in zip(names, space.box.integer):
        lo, hi = box[name]
        if not (isfinite(lo) and isfinite(hi)):
            return None
        x = search.box_rng.uniform(lo, hi, _CONTRACTED_SAMPLES)
        pts[name] = np.clip(np.rint(x), lo, hi).astype(np.int64) if is_int else x
    score = batch_violation(path_lits, pts)
    for i in np.flatnonzero(score == 0.0)[:3]:
        if goal.resolved() or ex.late():
            return None
        got = ex.try_point({n: (int(pts[n][i]) if isinstance(pts[n][i], np.integer) else float(pts[n][i]))
                            for n in names}, goal)
        if got is not None:
            return got
    return None
