"""Deep k-step seeds (issue 19, part 1): the sets that may reach a goal within ``K`` steps,
computed backward over a grid of boxes, and seeds whose plan, found forward, replays.

Composed path conditions (:mod:`symseed.seeding.horizon`) grow with every step; beyond a few the
sets are computed here as unions of boxes instead. The state box is cut into a uniform grid of
``cells`` per dimension. For each cell and each transition (a partition whose path does not
raise: its literals, next-state terms and goal term, :class:`~symseed.seeding.horizon.Step`),
the engine's interval contraction (:func:`symseed.solvers.intervals.contract`) narrows the cell
by the partition's condition (no box left: no float64 run of that partition starts there); the
next state is enclosed over what is left (:func:`~symseed.solvers.intervals.enclosures`), and
the cells the enclosure meets are the cell's successors; where the goal term is not refuted
(:func:`~symseed.solvers.intervals.decide`), the cell may reach the goal in one step. A
backward breadth-first search over these edges labels each cell with the least depth ``d <=
K`` at which it may reach the goal.

**The sets are over-approximate.** Enclosures are wider than the images they hold, a cell
reaches every cell its image meets, and a cell may hold states of a partition only near a
corner: nothing proves that a cell labelled ``d`` holds a state that reaches the goal, in ``d``
steps or at all. What holds is the converse: a state from which the goal is reached at step
``k <= K`` lies in a cell labelled ``d <= k`` (for the partitions found; an incomplete
partitioning misses the edges of the states it missed), so labels are lower bounds on the
steps still needed.

A seed's claim rests on its replay alone: states are drawn uniformly in each depth's cells, and
from each a forward search on the real step (plain runs of every enumerated action) looks for a
plan of at most ``K`` actions, best first: the next states in order of their cell's label, then
of the steps taken, then as found, one state per box of a finer grid (:data:`KEY_CELLS` per
dimension), at most ``expansions`` states expanded; a step that terminates without the goal is
no way forward. A state is kept only when the plan found reaches the goal at its last step and
not before, every step of it on a known partition (its ``path``); its ``k`` is the plan's
length, at least the label it was drawn at and often far above it (a plan found, not the
shortest).
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.errors import UsageError
from symseed.partitioning import Partitioning
from symseed.seeding.goals import Goal, check_backward_horizon, parse_goal
from symseed.seeding.horizon import (
    Search,
    Step,
    Transition,
    _check_supported,
    _step_target,
    transitions_of,
)
from symseed.seeding.seedset import Origin, Seed, SeedSet
from symseed.solvers import intervals

#: grid cells per state dimension, by default
DEFAULT_CELLS = 64
#: states drawn per depth, by default
DEFAULT_PER_DEPTH = 20
#: most states the forward search of one plan expands, by default
DEFAULT_EXPANSIONS = 4096
#: most cells a grid may have (the cells times the transitions are contracted one by one)
MAX_CELLS = 1_000_000
#: the forward search expands one state per box of a finer grid, this many boxes per
#: dimension (whatever the labels' grid: a coarse one must not merge the search's states)
KEY_CELLS = 256
#: the origin of a seed whose plan was found by the forward search
ORIGIN: Origin = "backward"


# --------------------------------------------------------------------------- the grid


@dataclass(frozen=True)
class Grid:
    """A uniform grid over the state box: per dimension the cells' lower ends ``starts`` and
    upper ends ``ends`` (real: each cell's box ends at the last float below the next cell's
    start, so that every float64 state lies in exactly one cell; integer: disjoint ranges of
    whole values). Cells are numbered in C order."""

    names: tuple[str, ...]
    integer: tuple[bool, ...]
    starts: tuple[np.ndarray, ...]
    ends: tuple[np.ndarray, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(s) for s in self.starts)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def box(self, lo: Sequence[int], hi: Sequence[int]) -> dict[str, tuple[float, float]]:
        """The box of the cells ``lo .. hi`` (indices per dimension, inclusive)."""
        return {n: (float(s[a]), float(e[b]))
                for n, s, e, a, b in zip(self.names, self.starts, self.ends, lo, hi)}

    def index(self, values: Sequence[float]) -> tuple[int, ...] | None:
        """The cell of a point, None outside the grid."""
        out = []
        for x, s, e in zip(values, self.starts, self.ends):
            if not s[0] <= x <= e[-1]:
                return None
            out.append(min(int(np.searchsorted(s, x, side="right")) - 1, len(s) - 1))
        return tuple(out)

    def span(self, low: Sequence[float], high: Sequence[float]
             ) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
        """The cells an enclosure ``[low, high]`` meets (clipped to the grid), None when it lies
        wholly outside."""
        lo, hi = [], []
        for a, b, s, e in zip(low, high, self.starts, self.ends):
            a, b = max(a, s[0]), min(b, e[-1])  # NaN ends: the max/min keep the grid's
            if not a <= b:
                return None
            lo.append(min(int(np.searchsorted(s, a, side="right")) - 1, len(s) - 1))
            hi.append(min(int(np.searchsorted(s, b, side="right")) - 1, len(s) - 1))
        return tuple(lo), tuple(hi)

    def flat(self, idx: Sequence[int]) -> int:
        return int(np.ravel_multi_index(tuple(idx), self.shape))

    def sample(self, flat: int, rng: np.random.Generator) -> dict[str, int | float]:
        """A state uniformly in one cell."""
        idx = np.unravel_index(flat, self.shape)
        out: dict[str, int | float] = {}
        for n, i, s, e, integer in zip(self.names, idx, self.starts, self.ends, self.integer):
            a, b = float(s[i]), float(e[i])
            out[n] = int(rng.integers(int(a), int(b) + 1)) if integer else float(rng.uniform(a, b))
        return out


def make_grid(partitioning: Partitioning, cells: int) -> Grid:
    """``cells`` per state dimension over the partitioning's bounds (an integer dimension with
    fewer values: one cell per value). UsageError for an unbounded dimension or a grid of more
    than :data:`MAX_CELLS`."""
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 1:
        raise UsageError(f"the grid's cells per dimension must be a whole number >= 1, got "
                         f"{cells!r}")
    starts, ends, total = [], [], 1
    for v in partitioning.state:
        lo, hi = float(v.bounds.low), float(v.bounds.high)
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise UsageError(f"backward k-step sets grid the state box: variable {v.name!r} is "
                             f"unbounded ({lo:g} .. {hi:g}); give it bounds (`state`)",
                             param="state")
        if v.type == "int":
            n = int(hi) - int(lo) + 1
            count = min(int(cells), n)
            first = int(lo) + (np.arange(count + 1) * n) // count
            starts.append(first[:-1].astype(np.float64))
            ends.append(first[1:].astype(np.float64) - 1.0)
        else:  # half-open cells [e_j, e_j+1), closed as boxes just below e_j+1; the last closed
            count = int(cells)
            edges = np.linspace(lo, hi, count + 1)
            starts.append(edges[:-1])
            ends.append(np.append(np.nextafter(edges[1:-1], -np.inf), hi))
        total *= count
    if total > MAX_CELLS:
        raise UsageError(f"a grid of {cells} cells per dimension over {len(starts)} dimensions "
                         f"has {total:,} cells, more than {MAX_CELLS:,}: give fewer `cells`",
                         param="cells")
    return Grid(tuple(partitioning.state_names), tuple(v.type == "int" for v in partitioning.state),
                tuple(starts), tuple(ends))


# --------------------------------------------------------------------------- the abstraction


@dataclass
class Abstraction:
    """The over-approximate graph of the grid: cells that may reach the goal in one step, and
    edges (cell, cell) a transition may take without reaching it."""

    goal: np.ndarray  # bool, one per cell
    src: np.ndarray
    dst: np.ndarray
    #: transitions whose next state may leave the grid (ids), contractions run
    leaving: set[int]
    contractions: int = 0
    timed_out: bool = False


class _Builder:
    """Contracts each transition over blocks of cells, halving a block until it is one cell:
    a block the contraction empties holds no state of that partition, nor do its cells."""

    def __init__(self, grid: Grid, deadline: float | None) -> None:
        self.grid = grid
        self.deadline = deadline
        self.goal = np.zeros(grid.size, dtype=bool)
        self.src: list[np.ndarray] = []
        self.dst: list[np.ndarray] = []
        self.leaving: set[int] = set()
        self.contractions = 0
        self.timed_out = False
        self._orders: dict[int, list[T.Term]] = {}

    def add(self, t: Transition) -> None:
        lits = [lit for lit in t.literals if not (lit.is_const and lit.value)]
        if any(lit.is_const for lit in lits):
            return  # a literal constant false: the partition holds no state
        top = ((0,) * len(self.grid.shape), tuple(n - 1 for n in self.grid.shape))
        stack = [top]
        while stack:
            if self.deadline is not None and time.monotonic() >= self.deadline:
                self.timed_out = True
                return
            lo, hi = stack.pop()
            self.contractions += 1
            box = intervals.contract(lits, self.grid.box(lo, hi), self._orders)
            if box is None:
                continue
            if lo == hi:
                self._cell(t, self.grid.flat(lo), box)
                continue
            d = max(range(len(lo)), key=lambda j: hi[j] - lo[j])
            mid = (lo[d] + hi[d]) // 2
            stack.append((lo, (*hi[:d], mid, *hi[d + 1:])))
            stack.append(((*lo[:d], mid + 1, *lo[d + 1:]), hi))

    def _cell(self, t: Transition, cell: int, box: dict[str, tuple[float, float]]) -> None:
        verdict = intervals.decide(t.goal, box) if not t.goal.is_const else bool(t.goal.value)
        if verdict is not False:
            self.goal[cell] = True
        if verdict is True:
            return  # every run from here reaches the goal: no step beyond it
        iv = intervals.enclosures(t.next_state, box)
        low = [iv[x.id][0] if x.id in iv else -np.inf for x in t.next_state]
        high = [iv[x.id][1] if x.id in iv else np.inf for x in t.next_state]
        span = self.grid.span(low, high)
        if span is None or any(a < s[0] or b > e[-1] for a, b, s, e in
                               zip(low, high, self.grid.starts, self.grid.ends)):
            self.leaving.add(t.partition.id)
        if span is None:
            return
        ranges = [np.arange(a, b + 1) for a, b in zip(*span)]
        targets = np.ravel_multi_index(np.meshgrid(*ranges, indexing="ij"), self.grid.shape)
        targets = targets.ravel()
        self.src.append(np.full(len(targets), cell, dtype=np.int64))
        self.dst.append(targets.astype(np.int64))

    def done(self) -> Abstraction:
        return Abstraction(self.goal, _joined(self.src), _joined(self.dst), self.leaving,
                           self.contractions, self.timed_out)


def _joined(parts: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)


def abstraction(transitions: Sequence[Transition], grid: Grid,
                deadline: float | None = None) -> Abstraction:
    """The grid's over-approximate graph under ``transitions`` (module docstring)."""
    builder = _Builder(grid, deadline)
    for t in transitions:
        builder.add(t)
        if builder.timed_out:
            break
    return builder.done()


def labels(graph: Abstraction, horizon: int) -> np.ndarray:
    """Per cell the least depth ``d <= horizon`` at which it may reach the goal, 0 for none."""
    out = np.where(graph.goal, 1, 0).astype(np.int64)
    frontier = graph.goal.copy()
    for d in range(2, horizon + 1):
        if not frontier.any():
            break
        reached = np.zeros_like(frontier)
        reached[graph.src[frontier[graph.dst]]] = True
        frontier = reached & (out == 0)
        out[frontier] = d
    return out


# --------------------------------------------------------------------------- the plans


def enumerated_actions(partitioning: Partitioning) -> list[dict[str, Any]]:
    """Every assignment of the enumerated action variables, in the partitioning's order."""
    names = [v.name for v in partitioning.action]
    return [dict(zip(names, combo)) for combo in
            itertools.product(*(v.values or () for v in partitioning.action))]


@dataclass
class Planner:
    """The forward search along the labels (module docstring) and the replay of its plans."""

    search: Search
    grid: Grid
    label: np.ndarray
    actions: list[dict[str, Any]]
    #: most states the search of one plan expands
    budget: int = DEFAULT_EXPANSIONS
    #: no state is expanded past it (``time.monotonic()``; None: no limit): :meth:`plan`
    #: returns None, and :meth:`past` says why
    deadline: float | None = None

    def past(self) -> bool:
        return self.deadline is not None and time.monotonic() >= self.deadline

    def rank(self, state: Mapping[str, Any]) -> float:
        """The label of a state's cell (inf: outside the grid or unlabelled)."""
        idx = self.grid.index([float(state[n]) for n in self.grid.names])
        if idx is None:
            return float("inf")
        d = int(self.label[self.grid.flat(idx)])
        return float(d) if d > 0 else float("inf")

    def key(self, state: Mapping[str, Any]) -> tuple[int, ...]:
        """The box of the search's finer grid (:data:`KEY_CELLS` per dimension) a state lies
        in: the search expands one state per box."""
        out = []
        for n, s, e in zip(self.grid.names, self.grid.starts, self.grid.ends):
            width = (e[-1] - s[0]) / KEY_CELLS
            out.append(int((float(state[n]) - s[0]) / width) if width > 0 else 0)
        return tuple(out)

    def plan(self, state: Mapping[str, Any], limit: int) -> list[dict[str, Any]] | None:
        """A plan of at most ``limit`` actions from ``state`` to the goal, found best first
        (least label, then fewest steps, then first found), None within :attr:`budget`
        expansions or past :attr:`deadline`."""
        goal = self.search.goal
        nodes: list[tuple[dict[str, Any], int, int]] = [(dict(state), -1, -1)]  # state, parent, action
        heap = [(self.rank(state), 0, 0)]
        seen = {self.key(state)}
        expanded = 0
        while heap and expanded < self.budget:
            if self.past():
                return None
            _, g, i = heapq.heappop(heap)
            expanded += 1
            for j, action in enumerate(self.actions):
                try:
                    nxt, outcome = self.search.step.plain(nodes[i][0], action)
                except Exception:  # noqa: BLE001 - a raising step is no way forward
                    continue
                if bool(outcome.goal(goal)):
                    return self._unwind(nodes, i, j)
                if bool(outcome.terminated) or g + 1 >= limit:
                    continue  # ended without the goal, or too long
                r, key = self.rank(nxt), self.key(nxt)
                if r == float("inf") or key in seen:
                    continue
                seen.add(key)
                nodes.append((nxt, i, j))
                heapq.heappush(heap, (r, g + 1, len(nodes) - 1))
        return None

    def _unwind(self, nodes: list[tuple[dict[str, Any], int, int]], i: int, last: int
                ) -> list[dict[str, Any]]:
        out = [self.actions[last]]
        while nodes[i][1] >= 0:
            out.append(self.actions[nodes[i][2]])
            i = nodes[i][1]
        return out[::-1]

    def path(self, state: Mapping[str, Any], plan: Sequence[Mapping[str, Any]]
             ) -> tuple[int, ...] | None:
        """The replay: the partitions the plan follows from ``state``, None unless each is
        known and the goal is reached at the last step and not before."""
        here, out = dict(state), []
        for j, action in enumerate(plan):
            pid = self.search.classifier.partition_id(here, action)
            if pid is None:
                return None
            out.append(pid)
            here, outcome = self.search.step.plain(here, action)
            if bool(outcome.goal(self.search.goal)) != (j == len(plan) - 1):
                return None
        return tuple(out)


def _draws(label: np.ndarray, depth: int, n: int, grid: Grid, seed: int
           ) -> Iterator[dict[str, int | float]]:
    """``n`` states uniformly in the cells labelled ``depth`` (a cell uniformly, then a point
    in it)."""
    cells = np.flatnonzero(label == depth)
    if not len(cells):
        return
    rng = np.random.default_rng([seed, depth])
    for _ in range(n):
        cell = int(cells[int(rng.integers(len(cells)))])
        yield grid.sample(cell, rng)


def _seeds(planner: Planner, horizon: int, per_depth: int, seed: int,
           deadline: float | None) -> tuple[list[Seed], dict[str, Any]]:
    counts: dict[str, Any] = {"samples": 0, "no_plan": 0, "replay_failures": 0,
                              "timed_out": False}
    seeds: list[Seed] = []
    for depth in range(1, horizon + 1):
        for state in _draws(planner.label, depth, per_depth, planner.grid, seed):
            if deadline is not None and time.monotonic() >= deadline:
                counts["timed_out"] = True
                return seeds, counts
            plan = planner.plan(state, horizon)
            if plan is None and planner.past():  # cut by the deadline: no draw
                counts["timed_out"] = True
                return seeds, counts
            counts["samples"] += 1
            if plan is None:
                counts["no_plan"] += 1
                continue
            path = planner.path(state, plan)
            if path is None:
                counts["replay_failures"] += 1
                continue
            seeds.append(Seed(path[0], dict(state), ORIGIN,
                              k=len(plan), plan=tuple(dict(a) for a in plan), path=path))
    return seeds, counts


# --------------------------------------------------------------------------- seeds


def check_count(value: Any, what: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise UsageError(f"{what} must be a whole number >= {minimum}, got {value!r}")
    return int(value)


def make_backward_seeds(partitioning: Partitioning, horizon: int, goal: Goal | str = "success",
                        *, cells: int = DEFAULT_CELLS, per_depth: int = DEFAULT_PER_DEPTH,
                        seed: int = 0, env_id: str | None = None,
                        expansions: int = DEFAULT_EXPANSIONS,
                        deadline: float | None = None) -> SeedSet:
    """Deep k-step seeds of ``partitioning`` for ``k = 1 .. horizon`` (module docstring):
    ``per_depth`` states drawn in the cells of each label, each kept only if its plan (found
    expanding at most ``expansions`` states) replays.
    ``sampler["horizon"]`` reports the cells per label, the seeds per plan length, the draws
    and why the dropped ones were; ``complete`` is always False and ``over_approximate`` true
    (the labelled sets hold more than the states that reach the goal). ``deadline`` (a
    ``time.monotonic()`` value): what is not built, drawn or searched by then is not (a plan
    search cut by it is no draw), and ``timed_out`` is true."""
    horizon = check_backward_horizon(horizon)
    goal = parse_goal(goal) if isinstance(goal, str) else goal
    per_depth = check_count(per_depth, "the states drawn per depth", 0)
    seed = check_count(seed, "the seed", 0)
    expansions = check_count(expansions, "the states a plan's search expands", 1)
    _check_supported(partitioning)
    grid = make_grid(partitioning, cells)
    step = Step(partitioning, _step_target(partitioning))
    search = Search(step, goal, partitioning.classifier(load_target=True), seed)
    search.transitions, cut = transitions_of(step, goal, deadline)
    graph = abstraction(search.transitions, grid, deadline)
    graph.timed_out = graph.timed_out or cut
    label = labels(graph, horizon)
    planner = Planner(search, grid, label, enumerated_actions(partitioning), expansions,
                      deadline)
    seeds, counts = _seeds(planner, horizon, per_depth, seed, deadline) if not graph.timed_out \
        else ([], {"samples": 0, "timed_out": True})
    report = _report(horizon, goal, grid, graph, label, seeds, counts, per_depth, seed,
                     expansions)
    return SeedSet(partitioning, tuple(seeds), env_id or partitioning.target_ref.env_id,
                   {"method": "horizon", "replayed": True, "horizon": report})


def _report(horizon: int, goal: Goal, grid: Grid, graph: Abstraction, label: np.ndarray,
            seeds: list[Seed], counts: dict[str, Any], per_depth: int, seed: int,
            expansions: int) -> dict[str, Any]:
    by_k: dict[int, list[Seed]] = {}
    for s in seeds:
        by_k.setdefault(int(s.k or 0), []).append(s)
    levels = [{"k": k, "pieces": len({x.path for x in group}),
               "feasible": len({x.path for x in group}), "unknown": 0, "refuted": 0,
               "seeds": len(group)} for k, group in sorted(by_k.items())]
    cells = {str(d): int(n) for d, n in zip(*np.unique(label[label > 0], return_counts=True))}
    return {
        "horizon": horizon, "goal": goal.text, "seed": int(seed),
        "backward": {"cells_per_dimension": list(grid.shape), "grid_cells": grid.size,
                     "per_depth": per_depth, "expansions": expansions,
                     "cells_by_label": cells,
                     "unlabelled_cells": int((label == 0).sum()),
                     "contractions": graph.contractions, "edges": int(len(graph.src)),
                     **{k: v for k, v in counts.items() if k != "timed_out"}},
        "over_approximate": True,
        "levels": levels, "unknown": [], "leaves_bounds": sorted(graph.leaving),
        "timed_out": bool(graph.timed_out or counts.get("timed_out")),
        "complete": False,
    }
