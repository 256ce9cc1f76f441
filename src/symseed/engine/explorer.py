"""The explorer: the loop that ties a concolic runner, a decision tree and the reach strategies
together, for one step function and one assignment of its enumerated variables (concolic, DFS).

The engine in parts (each module's docstring says more):

* runner (:mod:`.concolic`): runs the step on concrete inputs as proxies and records every
  decision it takes (a :class:`~.tracer.Run`); :class:`~.concolic.PathRunner` answers "which path
  do these inputs take?" with runs alone, no tree and no solver.
* decision tree (:mod:`.tree`): for every prefix a run reached, the condition decided there and
  which outcomes are explored, infeasible or unknown; the paths that returned (leaves, with
  their witnesses); the goals left (pending, the DFS stack, deferred for a larger budget).
* input space (:mod:`.space`): the symbolic variables' box and bound literals, points moved
  into it.
* reach strategies (:mod:`.reach`: the protocol and shared searches; :mod:`.strategies`: the
  cheap ones and :func:`~.strategies.plan`, the policy that picks them per goal;
  :mod:`.interval_reach`: a focused search and branch and prune; :mod:`.solver_chain`: z3,
  interval refinement, numeric search, cvc5 and the float64 checks).
* explorer (here): the first run and the sampling pass, then goal after goal from the tree's
  stack, each given to the strategies of its plan until one ends its turn; the budget, the
  pause and the deadline.
* validation (:mod:`.validation`): the replay of each new leaf's witness.

An unexplored outcome is reached by solving its path condition for new inputs and running
again; the inputs of the run that reached a leaf are that path's witness. So every witness
follows its path by construction, and validation replays it to catch non-determinism.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from symseed.engine import collector, finite_reach, tracer
from symseed.engine.concolic import ConcolicRunner, Key, Point, concrete
from symseed.engine.counters import Counters
from symseed.engine.deadline import Interrupter
from symseed.engine.enumeration import BoxPass, settle_top, settled, tail_settled
from symseed.engine.libimpl import randomlib
from symseed.engine.literals import run_literals
from symseed.engine.reach import PathCondition, Search
from symseed.engine.signals import DeadlineReached
from symseed.engine.solver_chain import close_block
from symseed.engine.space import InputSpace
from symseed.engine.spec import Options, Var
from symseed.engine.strategies import plan
from symseed.engine.tracer import OTHER
from symseed.engine.tree import (
    EXPLORED,
    INFEASIBLE,
    UNKNOWN,
    DecisionTree,
    Goal,
    GoalRef,
    LeafRecord,
    Node,
    Tail,
    UnknownRecord,
)
from symseed.engine.validation import LeafValidator
from symseed.solvers.worker import SolverProcess

__all__ = ["EXPLORED", "INFEASIBLE", "UNKNOWN", "Counters", "Explorer", "Goal", "LeafRecord",
           "Node", "RunFailed", "UnknownRecord", "concrete"]

#: the sampling pass (``Options.sample_first``) goes on while a batch of this many runs finds
#: new paths in at least this share of them
_SAMPLE_BATCH, _SAMPLE_NEW = 64, 0.2
#: ``Options.sample_first=None``: the pass starts once this many paths are known, and makes at
#: most this many runs
_SAMPLE_AFTER, _SAMPLE_AUTO_MAX = 64, 100_000


def _no(_nodes: list[Node], _tails: list[Tail]) -> bool:
    return False


class RunFailed(Exception):
    """A concolic run that did not finish normally (internal)."""


class Explorer(ConcolicRunner):
    """Explores one step function for one assignment of the enumerated action variables."""

    def __init__(self, call: Callable[[list[Any]], Any], state: Sequence[Var],
                 action: Sequence[Var], fixed_action: dict[str, Any], options: Options,
                 solver: SolverProcess, counters: Counters, deadline: float | None,
                 on_path: Callable[[], None] | None = None,
                 path_budget: Callable[[], bool] | None = None,
                 interrupter: Interrupter | None = None, enumerate_box: bool = False,
                 exact_checks: finite_reach.ExactChecks | None = None) -> None:
        super().__init__(call, state, action, fixed_action, options, counters,
                         interrupter or Interrupter(deadline))
        self.counters: Counters = counters
        self._draws_synced = 0
        self.solver = solver
        self.deadline = deadline
        self.on_path = on_path
        self.path_budget = path_budget or (lambda: True)
        self.tree = DecisionTree(fixed_action, counters)
        self.truncated = False
        #: ``time.monotonic()`` at which exploring pauses, between two goals (never inside one:
        #: a paused explorer resumes exactly as if it had not stopped); ``deadline`` ends it
        self.pause_at: float | None = None
        self._started = False  # the first run (and the sampling pass) done
        self._auto = False
        self._key = repr(sorted(fixed_action.items())).encode()
        #: names this explorer's state in the shared solver (``SolverProcess.use``)
        self.stream = self._key.decode()
        self.space = InputSpace(self.symbolic)
        #: the numeric searches' random numbers (the strategies draw from it)
        self.rng = np.random.default_rng([options.seed, zlib.crc32(self._key)])
        self.search = Search(self, self.tree, solver, options, self._key)
        self.validator = LeafValidator(self)
        #: the witnesses' exact checks, shared with the analysis's other explorers
        self.exact_checks = finite_reach.ExactChecks() if exact_checks is None else exact_checks
        #: run every point of the integer box first (:mod:`.enumeration`)
        self.enumerate_box = enumerate_box
        #: the points of the box that ran or were placed on their path by that pass (0: none)
        self.enumerated_inputs = 0

    @property
    def leaves(self) -> dict[Key, LeafRecord]:
        return self.tree.leaves

    @property
    def unknown(self) -> list[UnknownRecord]:
        return self.tree.unknown

    # ------------------------------------------------------------------ running the program

    def _sync_draws(self) -> None:
        """Random draws met for the first time become variables of the search (with bounds)."""
        if len(self.draw_vars) == self._draws_synced:  # (the registry only grows)
            return
        self._draws_synced = len(self.draw_vars)
        known = {v.name for v in self.symbolic}
        new = [v for n, v in self.draw_vars.items() if n not in known]
        if new:
            self.symbolic.extend(new)
            self.space.refresh()

    def _witness_of(self, point: Point, run: tracer.Run) -> Point:
        """The state and action values of ``point`` and the values of the run's draws."""
        out = {v.name: point[v.name] for v in self.state + self.action if v.symbolic}
        out.update(run.draws)
        return out

    def plain_run(self, point: Point) -> tuple[Any, Exception | None]:
        """What the step returns on plain values, or the exception it raises (a DeadlineReached
        is raised when the deadline interrupts it)."""
        args = self.args_for(point, symbolic=False)
        prev_draws = randomlib.activate(randomlib.DrawSource(dict(point), False, self.draw_vars))
        try:
            return self.interrupter.call(self.call, args), None
        except Exception as e:  # noqa: BLE001 - the caller tells the step's own from symseed's
            return None, e
        finally:
            randomlib.activate(prev_draws)

    def record(self, run: tracer.Run, point: Point, out: Any, cut: BaseException | None,
               replay: Callable[[], bool] | None = None) -> Key:
        """Add a run to the tree; a new leaf's witness is validated at once (so that replays
        stay within the deadline; ``replay``: whether to replay it concolically too, asked per
        new leaf, None: always). Returns the run's path."""
        key = self.tree.follow(run, point)
        if cut is not None:
            if self.tree.cut(key, run, cut) and isinstance(cut, DeadlineReached):
                self.truncated = True
            return key
        if self.tree.returned(key, point, run.raised):
            validate = self.options.validate
            # (validated: the returns are the plain replay's, the run's only if it is cut)
            leaf = LeafRecord(key, run_literals(run), self._witness_of(point, run),
                              None if validate else concrete(out), raised=run.raised)
            self.tree.leaves[key] = leaf
            if validate:
                leaf.checked = self.validate_leaf(leaf, replay is None or replay(), out)
            if self.on_path is not None:
                self.on_path()
        return key

    def try_point(self, point: Point, goal: Goal) -> Key | None:
        """Run the program on ``point`` (moved into the box); the path, if it reaches ``goal``."""
        if self.late():  # the goal stays unresolved; the explorer reports truncation
            return None
        point = self.space.inside(point)
        run, out, cut = self.run(point)
        key = self.record(run, point, out, cut)
        return key if goal.hit(key) else None

    # ------------------------------------------------------------------ the loop

    def initial_point(self) -> Point:
        return self.space.initial_point()

    def explore(self) -> None:
        """Explore until every goal is decided or the budget ends (``truncated``). A truncated
        explorer resumes where it stopped when called again with a later ``deadline``."""
        self.truncated = False
        if self.solver is not None:
            self.solver.use(self.stream)  # this explorer's own solver state, whatever ran between
        if not self._started:
            self._start()
        while True:
            if self._auto and len(self.leaves) >= _SAMPLE_AFTER:  # many paths: runs are cheaper
                self._auto = False
                self._sample(_SAMPLE_AUTO_MAX)
            if not self.tree.goals_left():
                return
            if self._out_of_budget():
                self.truncated = True
                return
            if self._settle_top() and not self.tree.stack:
                continue
            if not self._step(self.tree.stack.pop()):
                self.truncated = True
                return

    def _start(self) -> None:
        point = self.initial_point()
        run, out, cut = self.run(point)
        key = self.record(run, point, out, cut)
        if self.enumerate_box:
            self._enumerate(None if cut is not None else (point, key))
        else:
            self._auto = self.options.sample_first is None
            if self.options.sample_first is not None:
                self._sample(self.options.sample_first)
        self._started = True

    def _enumerate(self, first: tuple[Point, Key] | None) -> None:
        """Every point of the integer box run or placed on a known path (:class:`BoxPass`); then
        the strategies settle the branches none took. The deadline, the path budget and, in mode
        "auto", runs that stop finding new paths end the pass (the goals left go to the
        strategies as usual). ``first``: the inputs of the explorer's first run and its path
        (None: it was cut), which the pass takes as run when the step drew nothing (it would
        run the same inputs again)."""
        grid = finite_reach.grid_of(self.space, self.search.grids)
        if not grid.usable:
            return
        start = None  # (the first run's grid index and path, when the pass may take it)
        if first is not None and not self.draw_vars:
            at = grid.index(first[0])
            start = None if at is None else (at, first[1])
        self.tree.lazy = True  # (the runs' new decisions as tails, no node each)
        try:
            complete = self._box_pass(BoxPass(grid, self.tree, start))
        except BaseException:
            self.tree.lazy = False
            raise
        if complete:
            self.search.enumerated = frozenset(grid.names)
            self.enumerated_inputs = grid.size
        self.tree.expand_tails(self._all_settle if complete else _no)

    def _box_pass(self, box: BoxPass) -> bool:
        """The runs of :meth:`_enumerate`; whether every point ran or was placed."""
        base = self.space.initial_point()  # (inputs off the grid: random draws)
        with collector.in_batches() as batches:
            while (p := box.next_point()) is not None:
                if self._must_stop() or (box.idle and self.options.mode == "auto"):
                    return False
                point = {**base, **p}
                known = len(self.leaves)
                run, out, cut = self.run(point)
                box.ran(self.record(run, point, out, cut, box.replay_due), len(self.leaves) > known)
                batches.ran()
        return True

    def _all_settle(self, nodes: list[Node], tails: list[Tail]) -> bool:
        """After a complete box pass, with the path budget left, no deadline and no pause:
        whether every goal of the tree (of the pending ``nodes`` and of the ``tails``,
        :class:`.tree.Tail`) is resolved or :func:`.enumeration.settled`. Then exploring
        settles them all in :meth:`_settle_top` and does nothing else (no run, so no path that
        could use up the budget; nothing that could end exploring between them), in any order:
        the tails' are settled at once (:meth:`.tree.DecisionTree.expand_tails`)."""
        names, memo, tree = self.search.enumerated, self.search.on_grid, self.tree
        if (names is None or not self.path_budget() or self.deadline is not None
                or self.pause_at is not None):
            return False
        for tail in tails:
            if not tail_settled(tail.parent, tail.decisions[tail.start:], names, memo):
                return False
        for ref in nodes:
            goal = tree.goal(ref)
            if not goal.resolved() and not settled(tree, goal, names, memo):
                return False
        return True

    def _settle_top(self) -> bool:
        """After the box pass, with no deadline and no pause: the goals on top of the stack
        that are resolved or settled (:func:`.enumeration.settled`), each as :meth:`_step` would
        take it (the settled marked infeasible), in one loop; whether it took any. Between them
        nothing could end exploring (no path is found, so the path budget stays as it was)."""
        names = self.search.enumerated
        if names is None or self.deadline is not None or self.pause_at is not None:
            return False
        return settle_top(self.tree, names, self.search.on_grid)

    def _step(self, ref: GoalRef) -> bool:
        """One goal's turn; False when the deadline or the path budget cut it short (it is
        asked again on resuming, unless a strategy deferred it)."""
        goal = self.tree.goal(ref)
        if goal.resolved():
            return True
        if self.search.enumerated is not None and settled(self.tree, goal, self.search.enumerated,
                                                          self.search.on_grid):
            # (the plan's first strategy, ``strategies.enumerated``, without building the plan:
            # after the box pass of a deep program, nearly every goal ends here)
            self.tree.infeasible(goal)
            return not self._must_stop()
        calls = self.counters.solver_calls
        waiting = len(self.tree.deferred)
        got = self._reach(goal)
        if self._must_stop():
            if not goal.resolved() and len(self.tree.deferred) == waiting:
                self.tree.stack.append(ref)
            return False
        if got is not None and goal.outcome is OTHER:
            self.tree.pending.append(goal.node)  # the integer may take still other values
        if (goal.node.child.get(goal.outcome) == INFEASIBLE and self.counters.solver_calls > calls
                and not self.search.struggling):
            close_block(self.search, goal)
        return True

    def _reach(self, goal: Goal) -> Key | None:
        """Find inputs whose run reaches ``goal`` (the strategies of its plan, in turn, until
        one ends its turn); they mark it infeasible or unknown when there are none or none could
        be found. Returns the key reached, if any."""
        path = PathCondition(self.tree, self.space, goal)
        for strategy in plan(self.search, goal, path):
            done = strategy(self.search, goal, path)
            if done is not None:
                return done.key
        return None

    def _sample(self, n: int) -> None:
        """Up to ``n`` runs from states drawn uniformly over the bounds (``Options.sample_first``),
        from a generator of their own (the search's stays as without sampling), in batches:
        the pass ends after a batch in which fewer than a fifth of the runs found a new path
        (a run costs about a fifth of a solver query and its model's run)."""
        if n <= 0:
            return
        rng = np.random.default_rng([self.options.seed, zlib.crc32(self._key), 1])
        box = self.space.box
        low, high = np.array(box.low), np.array(box.high)
        ints = np.array(box.integer, dtype=bool)
        fresh = 0
        for i in range(n):
            if i and i % _SAMPLE_BATCH == 0:  # paid off in the last batch?
                if fresh < _SAMPLE_BATCH * _SAMPLE_NEW:
                    break
                fresh = 0
            if self._must_stop():  # (not the pause: the pass is part of one step, as a goal is)
                break
            known = len(self.leaves)
            u = rng.uniform(low, high)
            point: Point = {}
            for j, name in enumerate(box.names):
                point[name] = int(rng.integers(int(low[j]), int(high[j]) + 1)) if ints[j] else float(u[j])
            point = self.space.inside(point)
            run, out, cut = self.run(point)
            self.record(run, point, out, cut)
            fresh += len(self.leaves) > known
        self.tree.order_pending()

    def settle_deferred(self) -> None:
        """The goals still open after an attempt when exploring ended (at the deadline) are
        unknown, with the reason of their last attempt."""
        self.tree.settle_deferred()

    def witnesses_below(self, prefix: Key, limit: int) -> list[Point]:
        return self.tree.witnesses_below(prefix, limit)

    def _out_of_budget(self) -> bool:
        """Whether to stop before the next goal: the deadline, the path budget, or the pause."""
        if self._must_stop():
            return True
        return self.pause_at is not None and time.monotonic() >= self.pause_at

    def _must_stop(self) -> bool:
        return self.late() or not self.path_budget()

    def late(self) -> bool:
        return self.deadline is not None and time.monotonic() >= self.deadline

    # ------------------------------------------------------------------ validation

    def validate_leaf(self, leaf: LeafRecord, concolic: bool = True, out: Any = None
                      ) -> tuple[str, float, Any]:
        """Replay the leaf's witness (:meth:`.validation.LeafValidator.validate`; ``out``: what
        the run that found it returned, when ``leaf.returns`` is None)."""
        return self.validator.validate(leaf, concolic, out)
