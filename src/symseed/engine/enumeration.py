"""Every input of a small finite box run for the path it takes (``Options.mode``; issue 18).

When every state and action variable is an integer with bounds or enumerated, and the box is
small (:func:`box_size` at most :data:`MAX_BOX` points for each assignment of the enumerated
variables, :data:`MAX_INPUTS` inputs in all), the explorer runs the step on the points of the
box in order (:class:`BoxPass`) instead of reaching branch after branch. A run that finds a new
path places every point where that path's condition holds exactly (integer arithmetic
evaluated over the grid, :class:`~.finite_reach.IntegerGrid`): those points take the same path,
so they are not run. Once every point has run or been placed, a branch that no run took and
whose path condition names the grid's inputs alone is infeasible (:func:`settled`): an input
taking it would have a grid point whose own run, with the draws it made, takes it too, since no
decision on the way depends on a draw. Branches on random draws go on to the strategies. In
mode "auto" the pass ends early when its runs stop finding new paths (:data:`IDLE_BATCH`): the
strategies then reach what is left, as in the symbolic mode. A run of the pass that finds a path
ran at that path's witness: the witness is replayed with plain values (the step's own returns)
and, for a check of determinism, concolically for a sample of the paths (:data:`REPLAYED`,
:data:`REPLAY_EVERY`); the settled goals are taken in one loop (:func:`settle_top`). The
explorer's first run (the middle of the box) counts as the pass's run of its point when the step
drew nothing (the pass would run the same inputs).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence

import numpy as np

from symseed.core import terms as T
from symseed.engine.concolic import Key, Point
from symseed.engine.finite_reach import IntegerGrid
from symseed.engine.literals import Bounds, narrowed, simple_form
from symseed.engine.spec import MAX_BOX, MAX_INPUTS, Options, Var
from symseed.engine.tracer import OTHER
from symseed.engine.tree import INFEASIBLE, DecisionTree, Goal, Node
from symseed.errors import UsageError

__all__ = ["MAX_BOX", "MAX_INPUTS", "BoxPass", "box_size", "draws_point", "enumerates", "settle_top",
           "settled", "tail_settled", "why_not"]


def box_size(variables: Sequence[Var]) -> int | None:
    """The number of points of the box of the symbolic variables (1 when there are none);
    None when one of them is real or has no finite bounds."""
    size = 1
    for v in variables:
        if not v.symbolic:
            continue
        if v.type != "int" or v.low is None or v.high is None:
            return None
        if not (math.isfinite(v.low) and math.isfinite(v.high)):
            return None
        size *= int(v.high) - int(v.low) + 1
    return size


def why_not(variables: Sequence[Var], assignments: int) -> str | None:
    """Why the inputs cannot be enumerated (None: they can)."""
    size = box_size(variables)
    if size is None:
        return "a state or action variable is real or unbounded (enumeration needs integers)"
    if size > MAX_BOX:
        return f"the integer box has {size:,} points, above the {MAX_BOX:,} enumerated at most"
    if size * assignments > MAX_INPUTS:
        return (f"there are {size * assignments:,} inputs, above the {MAX_INPUTS:,} enumerated "
                "at most")
    return None


def enumerates(options: Options, variables: Sequence[Var], assignments: int) -> bool:
    """Whether the analysis enumerates the inputs: ``mode`` "enumerate" (refused with the reason
    when it does not apply), "auto" where it applies, never with "symbolic"."""
    if options.mode == "symbolic":
        return False
    reason = why_not(variables, assignments)
    if reason is not None and options.mode == "enumerate":
        raise UsageError(f"mode 'enumerate' does not apply: {reason}; use mode 'auto' or "
                         "'symbolic'")
    return reason is None


#: mode "auto" ends the box pass (the strategies take over) after a batch of this many runs in
#: which fewer than this share found a new path (each such run is one the strategies would not
#: have made: conditions the grid cannot evaluate place no point, so every point would run)
IDLE_BATCH, IDLE_NEW = 64, 0.2
#: the box pass computes a new path's mask while at least one in :data:`_PAYING` of the masks
#: so far placed a point besides the one that ran (a mask can cost about a run; it stops once
#: no unplaced point is left, :meth:`IntegerGrid.unplaced_mask`), after the first
#: :data:`_TRIAL`, and whatever the share for the new paths at doubling distances (the 32nd,
#: 64th, 128th...: Taxi's box, one point a path, 500 paths an action, computes 20 masks, not 46)
_TRIAL, _PAYING = 16, 4
#: the run of the box pass that finds a path ran at its witness, so the witness is replayed
#: with plain values (the step's own returns) and concolically (the same path again: a check of
#: determinism) only for the first :data:`REPLAYED` paths of a pass and one in
#: :data:`REPLAY_EVERY` after
REPLAYED, REPLAY_EVERY = 1, 16


#: :meth:`BoxPass.next_point` looks this many points ahead one by one before it scans the rest
_LOOK = 8


class BoxPass:
    """The points of one explorer's grid, each run or placed on a known path."""

    def __init__(self, grid: IntegerGrid, tree: DecisionTree,
                 ran_before: tuple[int, Key] | None = None) -> None:
        self.grid, self.tree = grid, tree
        #: the index of a point that ran before the pass, and its path
        self.ran_before = ran_before
        self.placed = np.zeros(grid.size, dtype=bool)
        self._next = 0
        self._paths = 0
        self._masks = 0
        self._paying = 0
        #: the new path whose mask is computed whatever the share (then the one twice as far)
        self._retry = 2 * _TRIAL
        self._masked: set[Key] = set()
        self._runs = 0
        self._batch_new = 0
        self._validated = 0
        self.idle = False

    def next_point(self) -> Point | None:
        """The first point neither run nor placed (None: the pass is over); the point that ran
        before the pass is taken as run on its way."""
        got = self._next_point()
        before = self.ran_before
        if got is not None and before is not None and before[0] == self._next:
            self.ran_before = None
            self.ran(before[1], False)
            got = self._next_point()
        return got

    def _next_point(self) -> Point | None:
        placed, i = self.placed, self._next
        end = min(i + _LOOK, placed.size)
        while i < end and placed[i]:  # (usually the next one: the scan below costs a box)
            i += 1
        if i == end:
            rest = np.flatnonzero(~placed[i:])
            if not rest.size:
                return None
            i += int(rest[0])
        self._next = i
        return self.grid.point(i)

    def ran(self, key: Key, new: bool) -> None:
        """The current point ran on the path ``key`` (``new``: found by this run): it and every
        point where the path's condition holds exactly are placed."""
        self.placed[self._next] = True
        self._count(new)
        leaf = self.tree.leaves.get(key)
        if leaf is None or key in self._masked or not self._mask_pays():
            return
        self._masked.add(key)
        new_points = self.grid.unplaced_mask(key, leaf.literals, self.placed)
        if new_points is not None:
            self._masks += 1
            self._paying += bool(new_points.any())
            self.placed |= new_points

    def replay_due(self) -> bool:
        """Whether the witness of the path just found is replayed concolically as well
        (:data:`REPLAYED`, :data:`REPLAY_EVERY`)."""
        self._validated += 1
        return self._validated <= REPLAYED or self._validated % REPLAY_EVERY == 0

    def _count(self, new: bool) -> None:
        """``idle`` once a batch of runs found too few new paths (:data:`IDLE_BATCH`)."""
        self._runs += 1
        self._batch_new += new
        if self._runs % IDLE_BATCH == 0:
            self.idle = self._batch_new < IDLE_BATCH * IDLE_NEW
            self._batch_new = 0

    def _mask_pays(self) -> bool:
        self._paths += 1
        if self._masks < _TRIAL or self._paying * _PAYING >= self._masks:
            return True
        if self._paths < self._retry:
            return False
        self._retry *= 2
        return True


def settled(tree: DecisionTree, goal: Goal, grid_names: frozenset[str],
            memo: dict[int, bool]) -> bool:
    """Whether the goal's condition (its prefix and its node's term) names the grid's inputs
    alone; ``memo``: the id of a node of ``tree`` -> that answer for its goals."""
    ok = memo.get(id(goal.node))
    return _on_grid(goal.node, grid_names, memo) if ok is None else ok


def settle_top(tree: DecisionTree, grid_names: frozenset[str], memo: dict[int, bool]) -> bool:
    """The goals on top of the tree's stack that are resolved or :func:`settled`, popped, the
    settled marked infeasible (as :meth:`Goal.resolved`, :func:`settled` and
    :meth:`DecisionTree.infeasible` would, in one loop: after the box pass of a deep program
    there are hundreds of thousands); whether it took any."""
    stack, known, ident = tree.stack, memo.get, id
    before, settled_now = len(stack), 0
    while stack:
        node = stack[-1]
        outcome = node.wanted
        # (a goal made now: for OTHER, no value is new since, so it is resolved once marked)
        if node.other is None if outcome is OTHER else outcome not in node.child:
            ok = known(ident(node))
            if not (_on_grid(node, grid_names, memo) if ok is None else ok):
                break
            if outcome is OTHER:
                node.other = INFEASIBLE
            else:
                node.child[outcome] = INFEASIBLE
            settled_now += 1
        stack.pop()
    tree.counters.infeasible += settled_now
    return len(stack) < before


def tail_settled(parent: Node, decisions: Sequence[tuple[T.Term, object]],
                 grid_names: frozenset[str], memo: dict[int, bool]) -> bool:
    """Whether the goals of a tail below ``parent`` (:class:`~.tree.Tail`: a node per decision
    not made) are all :func:`settled`: the terms of ``parent``, its ancestors and every
    decision of the tail name the grid's inputs alone."""
    ok = memo.get(id(parent))
    if not (_on_grid(parent, grid_names, memo) if ok is None else ok):
        return False
    terms = dict.fromkeys(map(_term, decisions))  # (a deep run decides the same terms again)
    return all(map(grid_names.issuperset, map(T.Term.variables, terms)))


#: a decision's term
_term = operator.itemgetter(0)


def _on_grid(node: Node, names: frozenset[str], memo: dict[int, bool]) -> bool:
    """Whether the terms of the node and of its ancestors (the decisions of its prefix) name
    ``names`` alone: up the parents to the first known answer, then down again."""
    chain = []
    n: Node | None = node
    while n is not None and id(n) not in memo:
        chain.append(n)
        n = n.parent
    ok = True if n is None else memo[id(n)]  # (above the root: no decision)
    for c in reversed(chain):
        ok = ok and c.term.variables() <= names
        memo[id(c)] = ok
    return ok


def draws_point(goal: Goal, lits: Sequence[T.Term], grid_names: frozenset[str],
                box: Bounds, start: Point) -> Point | None:
    """When every literal of the goal's condition that names an input off the grid (a random
    draw) is a simple bound on it (``u >= 1/3``, ``u < 2/3``): the inputs of the run that met the
    goal's node with those moved to the middle of what the bounds leave (None otherwise, or
    when they leave nothing). A point to run, not a proof: its run must take the path."""
    if goal.node.point is None:
        return None
    for lit in lits:
        if lit.variables() <= grid_names:
            continue
        if simple_form(lit) is None:
            return None
        box = narrowed(box, lit)
    point = {**start, **goal.node.point}
    for name, (lo, hi) in box.items():
        if name in grid_names or name not in point:
            continue
        if not lo <= hi:
            return None
        point[name] = _middle(point[name], lo, hi)
    return point


def _middle(x: object, lo: float, hi: float) -> object:
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return int((lo + hi) // 2)
    return lo + (hi - lo) / 2
