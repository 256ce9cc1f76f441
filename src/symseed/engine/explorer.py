"""Path exploration by re-execution over a persistent decision tree (concolic, DFS).

Each run of the step function on concolic inputs yields the decisions it took. The tree keeps,
for every path prefix, the condition decided there and which outcomes are explored, infeasible or
unknown. An unexplored outcome is reached by solving its path condition for new inputs and
running again; the inputs of the run that reached a leaf are that path's witness. So every witness
follows its path by construction, and validation replays it to catch non-determinism.
"""

from __future__ import annotations

import itertools
import math
import operator
import time
import zlib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from math import isfinite, isnan  # unpatched: an analysis patches math.* with its models
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.engine import interval_reach, tracer
from symseed.engine.concolic import ConcolicRunner, Key, Point, fmt_action, fmt_point
from symseed.engine.deadline import Interrupter
from symseed.engine.libimpl import randomlib
from symseed.engine.signals import DeadlineReached
from symseed.engine.spec import Options, Var
from symseed.engine.tracer import OTHER, outcome_literal
from symseed.errors import NondeterminismError
from symseed.solvers import intervals, numeric
from symseed.solvers.evaluate import batch_violation, exact_delta
from symseed.solvers.worker import SolverProcess

EXPLORED, INFEASIBLE, UNKNOWN = "explored", "infeasible", "unknown"

#: path conditions with more nodes than this get no bit-exact float64 check (z3 bit-blasts
#: every operation: seconds for a few dozen, hopeless for thousands)
_MAX_FP_NODES = 300

#: literals with more nodes than this are not tried by interval evaluation before the solver
#: (it would cost a deep path its length squared)
_MAX_INTERVAL_NODES = 64

#: the sampling pass (``Options.sample_first``) goes on while a batch of this many runs finds
#: new paths in at least this share of them
_SAMPLE_BATCH, _SAMPLE_NEW = 64, 0.2
#: ``Options.sample_first=None``: the pass starts once this many paths are known, and makes at
#: most this many runs
_SAMPLE_AFTER, _SAMPLE_AUTO_MAX = 64, 100_000

#: uniform points of a contracted box tried before z3 refines its abstraction
_CONTRACTED_SAMPLES = 256

#: goals that one query may close together (``Explorer._close_block``)
_MIN_BLOCK = 2


@dataclass
class Node:
    """A decision point: binary (a condition) or multi-way (an integer pinned to a value)."""

    term: T.Term
    is_pin: bool = False
    child: dict[Any, str] = field(default_factory=dict)  # outcome -> status
    other: str | None = None  # multi-way: status of "a value not seen yet"
    #: the inputs of the run that first reached this node
    point: dict | None = None


class Goal:
    """An outcome to reach at a node: True/False, or OTHER (a value of a pin not yet seen)."""

    def __init__(self, node: Node, prefix: Key, outcome: Any) -> None:
        self.node, self.prefix, self.outcome = node, prefix, outcome
        self.before = frozenset(node.child) if outcome is OTHER else frozenset()

    def literals(self) -> list[T.Term]:
        if self.outcome is OTHER:
            return [T.mk_cmp("ne", self.node.term, T.mk_const(v[1])) for v in sorted(self.node.child)]
        return [T.literal(self.node.term, self.outcome)]

    def hit(self, key: Key) -> bool:
        n = len(self.prefix)
        if len(key) <= n or key[:n] != self.prefix:
            return False
        return key[n] not in self.before if self.outcome is OTHER else key[n] == self.outcome

    def resolved(self) -> bool:
        if self.outcome is OTHER:
            return self.node.other is not None or len(self.node.child) > len(self.before)
        return self.outcome in self.node.child

    def mark(self, status: str) -> None:
        if self.outcome is OTHER:
            self.node.other = status
        else:
            self.node.child[self.outcome] = status


@dataclass
class LeafRecord:
    key: Key
    literals: tuple[T.Term, ...]
    witness: Point
    returns: Any
    #: (status, delta, returns) once the witness has been replayed (``validate_leaf``)
    checked: tuple[str, float, Any] | None = None


@dataclass
class UnknownRecord:
    key: Key
    literals: tuple[T.Term, ...]
    reason: str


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


class RunFailed(Exception):
    """A concolic run that did not finish normally (internal)."""


class Explorer(ConcolicRunner):
    """Explores one step function for one assignment of the enumerated action variables."""

    def __init__(self, call: Callable[[list[Any]], Any], state: Sequence[Var],
                 action: Sequence[Var], fixed_action: dict[str, Any], options: Options,
                 solver: SolverProcess, counters: Counters, deadline: float | None,
                 on_path: Callable[[], None] | None = None,
                 path_budget: Callable[[], bool] | None = None,
                 interrupter: Interrupter | None = None) -> None:
        super().__init__(call, state, action, fixed_action, options, counters,
                         interrupter or Interrupter(deadline))
        self.counters: Counters = counters
        self.solver = solver
        self.deadline = deadline
        self.on_path = on_path
        self.path_budget = path_budget or (lambda: True)
        self.tree: dict[Key, Node] = {}
        self.leaves: dict[Key, LeafRecord] = {}
        self.unknown: list[UnknownRecord] = []
        self.truncated = False
        self.pending: list[tuple[Key, Any]] = []
        #: ``time.monotonic()`` at which exploring pauses, between two goals (never inside one:
        #: a paused explorer resumes exactly as if it had not stopped); ``deadline`` ends it
        self.pause_at: float | None = None
        self._stack: list[tuple[Key, Any]] | None = None  # goals left, once exploring
        self._auto = False
        #: goals interval_reach left open, asked again with a larger budget once the stack is
        #: empty, in the order met; and for each goal attempted and still open, its next attempt,
        #: path literals and account so far (unknown if exploring ends before it is decided)
        self._deferred: list[tuple[Key, Any]] = []
        self._waiting: dict[tuple[Key, Any], tuple[int, tuple[T.Term, ...], str]] = {}
        self.struggling = False
        key = repr(sorted(fixed_action.items())).encode()
        #: names this explorer's state in the shared solver (``SolverProcess.use``)
        self.stream = key.decode()
        self._float_arith: dict[int, bool] = {}
        self._abstract: dict[int, bool] = {}
        #: literal id -> (input, comparison, constant) when it compares an input with a constant
        #: exactly representable in float64, else None (``_simple_hold``)
        self._simple: dict[int, tuple[str, str, Any] | None] = {}
        self._contracted: dict[str, tuple[float, float]] | None = None
        #: draws the points of ``_try_contracted`` (the numeric search keeps ``rng`` to itself)
        self._box_rng = np.random.default_rng([options.seed, zlib.crc32(key), 2])
        #: literal id -> its nodes in post-order (None: too large for interval evaluation)
        self._lit_order: dict[int, list[T.Term] | None] = {}
        self._set_box()
        self.rng = np.random.default_rng([options.seed, zlib.crc32(key)])

    # ------------------------------------------------------------------ running the program

    def _set_box(self) -> None:
        self.box = numeric.Box(
            tuple(v.name for v in self.symbolic),
            tuple(float(v.low) for v in self.symbolic),  # type: ignore[arg-type]
            tuple(float(v.high) for v in self.symbolic),  # type: ignore[arg-type]
            tuple(v.type == "int" for v in self.symbolic),
        )
        self.bounds = self._bound_literals()
        self.box_bounds = {n: (lo, hi) for n, lo, hi in zip(self.box.names, self.box.low, self.box.high)}
        #: path prefix -> the variable bounds its simple literals (``x <= c``) leave
        self._boxes: dict[Key, dict[str, tuple[float, float]]] = {(): self.box_bounds}

    def _sync_draws(self) -> None:
        """Random draws met for the first time become variables of the search (with bounds)."""
        known = {v.name for v in self.symbolic}
        new = [v for n, v in self.draw_vars.items() if n not in known]
        if new:
            self.symbolic.extend(new)
            self._set_box()

    def _witness_of(self, point: Point, run: tracer.Run) -> Point:
        """The state and action values of ``point`` and the values of the run's draws."""
        out = {v.name: point[v.name] for v in self.state + self.action if v.symbolic}
        out.update(run.draws)
        return out

    def _bound_literals(self) -> list[T.Term]:
        out = []
        for v in self.symbolic:
            sort = T.INT if v.type == "int" else T.REAL
            x = T.mk_var(v.name, sort)
            lo = int(v.low) if v.type == "int" else float(v.low)  # type: ignore[arg-type]
            hi = int(v.high) if v.type == "int" else float(v.high)  # type: ignore[arg-type]
            out.append(T.mk_cmp("ge", x, T.mk_const(lo)))
            out.append(T.mk_cmp("le", x, T.mk_const(hi)))
        return [b for b in out if not b.is_const]

    def plain_returns(self, point: Point) -> Any:
        """What the step returns on plain values (None, with a DeadlineReached raised, when the
        deadline interrupts it)."""
        args = self.args_for(point, symbolic=False)
        prev_draws = randomlib.activate(randomlib.DrawSource(dict(point), False, self.draw_vars))
        try:
            with self.interrupter.armed():
                return self.call(args)
        except DeadlineReached:
            raise
        except Exception as e:  # noqa: BLE001
            self._raise_step_error(e, f"when replayed on its witness {fmt_point(point)}")
            raise  # unreachable
        finally:
            randomlib.activate(prev_draws)

    # ------------------------------------------------------------------ the tree

    def record(self, run: tracer.Run, point: Point, out: Any, cut: BaseException | None) -> Key:
        prefix: Key = ()
        for term, outcome in run.decisions:
            is_pin = isinstance(outcome, tuple)
            node = self.tree.get(prefix)
            if node is None:
                if prefix in self.leaves:
                    raise NondeterminismError(
                        f"the step function is not deterministic: a run from {fmt_point(point)} "
                        f"took a decision ({T.to_infix(term)}) where an earlier run of the same "
                        "path had returned")
                node = Node(term, is_pin, point=dict(point))
                self.tree[prefix] = node
                self.pending.append((prefix, OTHER if is_pin else not outcome))
            elif node.term is not term or node.is_pin != is_pin:
                raise NondeterminismError(
                    "the step function is not deterministic: at the same point of the same path "
                    f"one run decided {T.to_infix(node.term)} and another {T.to_infix(term)} "
                    f"(inputs {fmt_point(point)}{fmt_action(self.fixed_action)})")
            if outcome not in node.child:
                node.child[outcome] = EXPLORED
            prefix = prefix + (outcome,)
        if cut is not None:
            if not any(u.key == prefix for u in self.unknown):
                lits = _distinct(outcome_literal(t, o) for t, o in run.decisions)
                if isinstance(cut, DeadlineReached):
                    self.truncated = True
                why = (f"path cut: {cut}" if not isinstance(cut, DeadlineReached) else
                       "the run was interrupted at the deadline (timeout): the step function did "
                       "not return in time on this path")
                self.unknown.append(UnknownRecord(prefix, lits, why))
            return prefix
        if prefix in self.tree:
            raise NondeterminismError(
                f"the step function is not deterministic: a run from {fmt_point(point)} returned "
                "where an earlier run of the same path went on to decide "
                f"{T.to_infix(self.tree[prefix].term)}")
        if prefix not in self.leaves:
            lits = _distinct(outcome_literal(t, o) for t, o in run.decisions)
            leaf = LeafRecord(prefix, lits, self._witness_of(point, run), concrete(out))
            self.leaves[prefix] = leaf
            if self.options.validate:  # at once, so that replays stay within the deadline
                leaf.checked = self.validate_leaf(leaf)
            if self.on_path is not None:
                self.on_path()
        return prefix

    def literals_of(self, key: Key) -> list[T.Term]:
        return list(_distinct(outcome_literal(self.tree[key[:i]].term, o) for i, o in enumerate(key)))

    # ------------------------------------------------------------------ search

    def initial_point(self) -> Point:
        pt: Point = {}
        for v in self.symbolic:
            if v.type == "int":
                pt[v.name] = (int(v.low) + int(v.high)) // 2  # type: ignore[arg-type]
            else:
                pt[v.name] = numeric.midpoint(float(v.low), float(v.high))  # type: ignore[arg-type]
        return pt

    def explore(self) -> None:
        """Explore until every goal is decided or the budget ends (``truncated``). A truncated
        explorer resumes where it stopped when called again with a later ``deadline``."""
        self.truncated = False
        if self.solver is not None:
            self.solver.use(self.stream)  # this explorer's own solver state, whatever ran between
        if self._stack is None:
            point = self.initial_point()
            run, out, cut = self.run(point)
            self.record(run, point, out, cut)
            self._auto = self.options.sample_first is None
            if not self._auto:
                self._sample(self.options.sample_first)  # type: ignore[arg-type]
            self._stack = []
        stack = self._stack
        while True:
            if self._auto and len(self.leaves) >= _SAMPLE_AFTER:  # many paths: runs are cheaper
                self._auto = False
                self._sample(_SAMPLE_AUTO_MAX)
            stack.extend(self.pending)  # shallow first, so the deepest is popped first (DFS)
            self.pending.clear()
            if not stack and self._deferred:  # the goals left open, again, in the order met
                stack.extend(reversed(self._deferred))
                self._deferred.clear()
            if not stack:
                return
            if self._out_of_budget():
                self.truncated = True
                return
            prefix, outcome = stack.pop()
            goal = Goal(self.tree[prefix], prefix, outcome)
            if goal.resolved():
                continue
            calls = self.counters.solver_calls
            waiting = len(self._deferred)
            got = self._reach(goal)
            if self._late() or not self.path_budget():
                if not goal.resolved() and len(self._deferred) == waiting:
                    stack.append((prefix, outcome))  # cut short: asked again on resuming
                self.truncated = True
                return
            if got is not None and outcome is OTHER:
                self.pending.append((prefix, OTHER))  # the integer may take still other values
            if (goal.node.child.get(outcome) == INFEASIBLE and self.counters.solver_calls > calls
                    and not self.struggling):
                self._close_block(goal, stack)

    def _close_block(self, goal: Goal, stack: list[tuple[Key, Any]]) -> None:
        """After the solver proved ``goal`` infeasible: the goals just below it on the stack that
        branch off the same path higher up (a run's new decisions, deepest first) are often
        infeasible too (a deep loop's later decisions follow from its earlier ones). One query
        asks whether any input leaves the path at any of them; UNSAT (over the reals, then over
        float shadows) closes them all at once, which keeps a path of L decisions at O(1)
        queries instead of O(L). Otherwise the model's run settles one, or nothing changes and
        they are asked one by one as before."""
        key = goal.prefix
        block: list[Goal] = []
        for prefix, outcome in reversed(stack):
            if (outcome is OTHER or len(prefix) >= len(key) or key[:len(prefix)] != prefix
                    or (block and len(prefix) >= len(block[-1].prefix))):
                break
            g = Goal(self.tree[prefix], prefix, outcome)
            if g.resolved():
                break
            block.append(g)
        if len(block) < _MIN_BLOCK or any(
                _below_any(outcome_literal(self.tree[key[:i]].term, key[i]), self._abstract, _abstracted)
                for i in range(len(key))):
            return  # (a model of an abstraction seldom replays: there, one by one as before)
        work = [block]
        while work and not self._late():
            group = [g for g in work.pop() if not g.resolved()]
            if len(group) < 2:
                continue  # one goal: its own query, in DFS order
            got = self._leave_query(key, group)
            if got == "hit":  # a new path: the rest may be infeasible now
                work.append(group)
            elif got == "miss":  # split, to isolate the goal whose model does not replay
                half = len(group) // 2
                work += [group[half:], group[:half]]
            elif got != "closed":
                return

    def _leave_query(self, key: Key, group: list[Goal]) -> str:
        """Whether any input leaves the path ``key`` at one of the goals of ``group`` (below
        it): "closed" (no: all infeasible, over the reals and under float64 rounding), "hit"
        (a run from the model reached one of them), "miss" (a model, but its runs did not) or
        "unknown"."""
        depths = {len(g.prefix) for g in group}
        d0 = min(depths)
        leave = T.mk_const(False)  # the input leaves the path at one of the group's goals
        for i in range(max(depths), d0 - 1, -1):
            lit = outcome_literal(self.tree[key[:i]].term, key[i])
            leave = T.mk_or(T.mk_not(lit), leave) if i in depths else T.mk_and(lit, leave)
        lits = self.bounds + self.literals_of(key[:d0]) + [leave]
        self.counters.solver_calls += 1
        ans = self.solver.check(lits, self.options.solver_timeout)
        if self._late() or ans.status == "unknown" or ans.status == "sat" and ans.abstracted:
            return "unknown"  # (a model of the abstraction seldom replays: one by one, as before)
        if ans.status == "sat":  # the model, or a float64 neighbour, leaves at one of them
            hint = self._point_from_model(ans.model)
            for q in itertools.chain([hint], itertools.islice(  # up to 256 ulps away
                    numeric.float_neighbours(hint, self.box, self.rng), 10)):
                if self._late():
                    return "unknown"
                self._try(q, group[0])
                if any(g.resolved() for g in group):
                    return "hit"
            return "miss"
        if any(_has_float_arith(l, self._float_arith) for l in lits):
            self.counters.solver_calls += 1
            fl = self.solver.check_float(lits, self.options.solver_timeout, self.box_bounds)
            if self._late():
                return "unknown"
            if fl.status != "unsat":
                return "miss" if fl.status == "sat" else "unknown"
        for g in group:
            self._infeasible(g)
        return "closed"

    def _sample(self, n: int) -> None:
        """Up to ``n`` runs from states drawn uniformly over the bounds (``Options.sample_first``),
        from a generator of their own (the search's stays as without sampling), in batches:
        the pass ends after a batch in which fewer than a fifth of the runs found a new path
        (a run costs about a fifth of a solver query and its model's run)."""
        if n <= 0:
            return
        key = repr(sorted(self.fixed_action.items())).encode()
        rng = np.random.default_rng([self.options.seed, zlib.crc32(key), 1])
        low, high = np.array(self.box.low), np.array(self.box.high)
        ints = np.array(self.box.integer, dtype=bool)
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
            for j, name in enumerate(self.box.names):
                point[name] = int(rng.integers(int(low[j]), int(high[j]) + 1)) if ints[j] else float(u[j])
            point = self._inside(point)
            run, out, cut = self.run(point)
            self.record(run, point, out, cut)
            fresh += len(self.leaves) > known
        self._order_pending()

    def _order_pending(self) -> None:
        """The goals the samples left, in the order of the tree (a path's prefixes before it):
        popped from the end, consecutive queries then share long prefixes, as in plain DFS,
        and the solver's assertion stack moves little between them."""
        self.pending.sort(key=lambda item: item[0])

    def _infeasible(self, goal: Goal) -> None:
        goal.mark(INFEASIBLE)
        self.counters.infeasible += 1

    def _unknown(self, goal: Goal, path_lits: Sequence[T.Term], reason: str) -> None:
        goal.mark(UNKNOWN)
        self.unknown.append(UnknownRecord(goal.prefix + (goal.outcome,), tuple(path_lits), reason))

    def settle_deferred(self) -> None:
        """The goals still open after an attempt when exploring ended (at the deadline) are
        unknown, with the reason of their last attempt."""
        for (prefix, outcome), (_level, lits, why) in self._waiting.items():
            goal = Goal(self.tree[prefix], prefix, outcome)
            if not goal.resolved():
                self._unknown(goal, lits, f"no witness found and not refuted: {why}; a larger "
                              "budget was due when exploring ended")
        self._deferred.clear()
        self._waiting.clear()

    def witnesses_below(self, prefix: Key, limit: int) -> list[Point]:
        """Witnesses of up to ``limit`` known paths through ``prefix`` (they satisfy its
        literals), else through its longest known prefix; the latest first."""
        for n in range(len(prefix), -1, -1):
            head = prefix[:n]
            got = [leaf.witness for key, leaf in reversed(self.leaves.items()) if key[:n] == head]
            if got:
                return got[:limit]
        return []

    def _out_of_budget(self) -> bool:
        """Whether to stop before the next goal: the deadline, the path budget, or the pause."""
        if self._must_stop():
            return True
        return self.pause_at is not None and time.monotonic() >= self.pause_at

    def _must_stop(self) -> bool:
        return self._late() or not self.path_budget()

    def _late(self) -> bool:
        return self.deadline is not None and time.monotonic() >= self.deadline

    def _try(self, point: Point, goal: Goal) -> Key | None:
        if self._late():  # the goal stays unresolved; the explorer reports truncation
            return None
        point = self._inside(point)
        run, out, cut = self.run(point)
        key = self.record(run, point, out, cut)
        return key if goal.hit(key) else None

    def _inside(self, point: Point) -> Point:
        """The point with every variable moved into its bounds (and finite): witnesses lie in
        their bounds, always."""
        out = dict(point)
        for v in self.symbolic:
            if v.name not in out:  # a draw the point does not give: its default
                continue
            x = out[v.name]
            if v.type == "int":
                out[v.name] = min(max(int(x), int(v.low)), int(v.high))  # type: ignore[arg-type]
            else:
                lo, hi = float(v.low), float(v.high)  # type: ignore[arg-type]
                x = float(x)
                out[v.name] = numeric.midpoint(lo, hi) if isnan(x) else min(max(x, lo), hi)
        return out

    def _try_around(self, point: Point, goal: Goal, n: int) -> Key | None:
        got = self._try(point, goal)
        if got is not None:
            return got
        for q in itertools.islice(numeric.float_neighbours(point, self.box, self.rng), n):
            if goal.resolved() or self._late():
                return None
            got = self._try(q, goal)
            if got is not None:
                return got
        return None

    def _numeric(self, path_lits: list[T.Term], goal: Goal, hint: Point | None) -> Key | None:
        """Numeric search over the program's own float arithmetic."""
        self.counters.numeric_searches += 1
        for q in numeric.candidates(path_lits, self.box, self.rng, hint=hint,
                                    rounds=self.options.numeric_rounds, stop=self._late):
            if goal.resolved() or self._late():
                return None
            got = self._try_around(q, goal, 8)
            if got is not None:
                return got
        return None

    def _point_from_model(self, model: dict[str, Any]) -> Point:
        pt: Point = {}
        for v in self.symbolic:
            val = model.get(v.name)
            if val is None:
                pt[v.name] = self.initial_point()[v.name]
            elif v.type == "int":
                pt[v.name] = min(max(int(val), int(v.low)), int(v.high))  # type: ignore[arg-type]
            else:
                try:
                    x = float(Fraction(val))
                except OverflowError:
                    x = math.inf if Fraction(val) > 0 else -math.inf
                pt[v.name] = min(max(x, float(v.low)), float(v.high))  # type: ignore[arg-type]
        return pt

    def _reach(self, goal: Goal) -> Key | None:
        """Find inputs whose run reaches ``goal``; mark it infeasible or unknown when there are
        none or none could be found. Returns the key reached, if any."""
        if goal.outcome is OTHER and goal.node.term.op == "var":
            got = self._next_value(goal)
            if got is not None or goal.resolved() or self._late():
                return got
        if goal.outcome is not OTHER and self._settled_by_intervals(goal):
            self._infeasible(goal)
            return None
        path_lits = self.literals_of(goal.prefix) + goal.literals()
        lits = self.bounds + path_lits
        if interval_reach.wanted(path_lits):
            level, _lits, before = self._waiting.get((goal.prefix, goal.outcome), (0, (), ""))
            got, verdict, why = interval_reach.reach(self, goal, path_lits, level, before)
            if verdict == "infeasible":  # every box pruned: no float64 run takes it
                self._infeasible(goal)
            elif verdict == "unknown":
                self._unknown(goal, path_lits, why)
            elif verdict == "retry":  # a larger budget once every other goal is decided
                self._deferred.append((goal.prefix, goal.outcome))
                self._waiting[(goal.prefix, goal.outcome)] = (level + 1, tuple(path_lits), why)
            if verdict != "open":
                return got
        if self.struggling:  # z3 timed out here before: the cheap numeric search goes first
            got = self._numeric(path_lits, goal, None)
            if got is not None or goal.resolved() or self._late():
                return got
        self.counters.solver_calls += 1
        ans = self.solver.check(lits, self.options.solver_timeout)
        if self._late():
            return None
        if ans.status == "unknown" and ("timeout" in ans.reason or "canceled" in ans.reason
                                        or "resource" in ans.reason):
            self.struggling = True
        if ans.status == "unsat":
            return self._infeasible_in_floats(goal, lits, path_lits, searched=False)
        hint: Point | None = None
        if ans.status == "sat":
            hint = self._point_from_model(ans.model)
            got = self._try_around(hint, goal, 6)
            if got is not None or goal.resolved() or self._late():
                return got
        if ans.abstracted or ans.status == "unknown":
            if self._contracted_empty(goal, path_lits):
                self._infeasible(goal)
                return None
            got = self._try_contracted(goal, path_lits)
            if got is not None or goal.resolved() or self._late():
                return got
            self.counters.solver_calls += 1
            ref = self.solver.check_refined(lits, self.options.solver_timeout)
            if self._late():
                return None
            if ref.status == "unsat":
                return self._infeasible_in_floats(goal, lits, path_lits, searched=False)
            if ref.status == "sat":
                hint = self._point_from_model(ref.model)
                got = self._try_around(hint, goal, 6)
                if got is not None or goal.resolved() or self._late():
                    return got
        got = self._numeric(path_lits, goal, hint)
        if got is not None or goal.resolved() or self._late():
            return got
        reason = self._unresolved_reason(ans, lits)
        if self._late():
            return None
        if reason is None:
            return self._infeasible_in_floats(goal, lits, path_lits, searched=True)
        self._unknown(goal, path_lits, reason)
        return None

    def _settled_by_intervals(self, goal: Goal) -> bool:
        """Whether interval evaluation proves the goal's literal false everywhere in the box that
        the prefix's simple bounds leave: then no input reaches it, in the reals or in float64
        (the enclosures hold both), and no solver is asked."""
        lit = goal.literals()[0]
        order = self._interval_order(lit)
        if order is None:
            return False
        return intervals.decide(lit, self._prefix_box(goal.prefix), order) is False

    def _interval_order(self, lit: T.Term) -> list[T.Term] | None:
        """The literal's nodes in post-order, or None when it is too large for interval work."""
        if lit.id not in self._lit_order:
            nodes = T.postorder([lit])
            self._lit_order[lit.id] = nodes if len(nodes) <= _MAX_INTERVAL_NODES else None
        return self._lit_order[lit.id]

    def _contracted_empty(self, goal: Goal, path_lits: list[T.Term]) -> bool:
        """Whether interval constraint propagation over the path's literals (those small enough)
        empties the box: then neither a real solution nor a float64 run takes the path."""
        small: list[T.Term] = []
        budget = _MAX_INTERVAL_NODES * 8  # the goal and the latest literals first
        for lit in reversed(path_lits):
            order = self._interval_order(lit)
            if order is None and not small:  # the goal's own literal is too large: no use
                return False
            if order is not None:
                budget -= len(order)
                if budget < 0:
                    break
                small.append(lit)
        orders = {l.id: o for l in small if (o := self._lit_order[l.id]) is not None}
        self._contracted = intervals.contract(small, self._prefix_box(goal.prefix), orders)
        return self._contracted is None

    def _try_contracted(self, goal: Goal, path_lits: list[T.Term]) -> Key | None:
        """Before z3 refines its abstraction: a few uniform points of the box that interval
        propagation left (``_contracted_empty``, just before) that satisfy the path condition in
        float64 are run (a thin sliver of the box is often all that is left)."""
        box = self._contracted
        if not box or len(self.symbolic) != len(box):
            return None
        names = list(self.box.names)
        pts: dict[str, np.ndarray] = {}
        for name, is_int in zip(names, self.box.integer):
            lo, hi = box[name]
            if not (isfinite(lo) and isfinite(hi)):
                return None
            x = self._box_rng.uniform(lo, hi, _CONTRACTED_SAMPLES)
            pts[name] = np.clip(np.rint(x), lo, hi).astype(np.int64) if is_int else x
        score = batch_violation(path_lits, pts)
        for i in np.flatnonzero(score == 0.0)[:3]:
            if goal.resolved() or self._late():
                return None
            got = self._try({n: (int(pts[n][i]) if isinstance(pts[n][i], np.integer) else float(pts[n][i]))
                             for n in names}, goal)
            if got is not None:
                return got
        return None

    def _prefix_box(self, prefix: Key) -> dict[str, tuple[float, float]]:
        box = self._boxes.get(prefix)
        if box is not None:
            return box
        i = len(prefix) - 1
        while prefix[:i] not in self._boxes:
            i -= 1
        box = self._boxes[prefix[:i]]
        for j in range(i, len(prefix)):
            box = _narrowed(box, outcome_literal(self.tree[prefix[:j]].term, prefix[j]))
            self._boxes[prefix[:j + 1]] = box
        return box

    def _next_value(self, goal: Goal) -> Key | None:
        """An integer variable pinned to a value (``P[s]``, a categorical draw): its other values
        are enumerated directly (the smallest unseen one, from the inputs that reached the pin),
        before any solver call; when the bounds hold no unseen value, there is none."""
        name = goal.node.term.args[0]
        var = next((v for v in self.symbolic if v.name == name), None)
        if var is None or var.type != "int":
            return None
        seen = {o[1] for o in goal.node.child}
        lo, hi = int(var.low), int(var.high)  # type: ignore[arg-type]
        if len(seen) >= hi - lo + 1 and all(lo <= x <= hi for x in seen):
            self._infeasible(goal)
            return None
        x = next((x for x in range(lo, hi + 1) if x not in seen), None)
        if x is None or goal.node.point is None:
            return None
        return self._try({**goal.node.point, name: x}, goal)

    def _infeasible_in_floats(self, goal: Goal, lits: list[T.Term], path_lits: list[T.Term],
                              searched: bool) -> Key | None:
        """The path condition has no real solution; make sure no float64 run takes the path
        either (rounding can make a real-infeasible path feasible: ``x * 0.7 / 0.7 != x`` for a
        tenth of all x in [-1, 1]). First the float shadows (UNSAT: no float64 run takes it);
        then, unless ``searched`` already, a witness search over the program's float64
        arithmetic; what is neither is listed as unknown (``assume_real_arithmetic``: counted
        as infeasible in ``stats.rounding_unverified`` instead)."""
        if not any(_has_float_arith(l, self._float_arith) for l in path_lits) or (
                self._contracted_empty(goal, path_lits)):
            self._infeasible(goal)
            return None
        self.counters.solver_calls += 1
        fl = self.solver.check_float(lits, self.options.solver_timeout, self.box_bounds)
        if self._late():
            return None
        if fl.status == "unsat":
            self._infeasible(goal)
            return None
        hint: Point | None = None
        if fl.status == "sat":
            hint = self._point_from_model(fl.model)
            got = self._try_around(hint, goal, 64)
            if got is not None or goal.resolved() or self._late():
                return got
            reason = ("infeasible over the reals, but float64 rounding may make it feasible near "
                      f"{fmt_point(hint)} (no float64 witness found there")
        else:
            reason = f"infeasible over the reals; float64 rounding not ruled out ({fl.reason}"
        if self.options.assume_real_arithmetic:
            self._infeasible(goal)
            self.counters.rounding_unverified += 1
            return None
        if not searched:
            got = self._numeric(path_lits, goal, hint)
            if got is not None or goal.resolved() or self._late():
                return got
        if len(T.postorder(path_lits)) > _MAX_FP_NODES:  # bit-blasting would not finish
            reason += "; too large for a bit-exact float64 check"
            self._unknown(goal, path_lits, reason + "; numeric search over float64 found no witness)")
            return None
        self.counters.solver_calls += 1
        ex = self.solver.check_fp(lits, self.options.solver_timeout)
        if self._late():
            return None
        if ex.status == "unsat":
            self._infeasible(goal)
            return None
        if ex.status == "sat":
            got = self._try_around(self._point_from_model(ex.model), goal, 8)
            if got is not None or goal.resolved() or self._late():
                return got
            reason += "; a bit-exact float64 model did not replay"
        else:
            reason += f"; {ex.reason}"
        reason += "; numeric search over float64 found no witness)"
        self._unknown(goal, path_lits, reason)
        return None

    def _unresolved_reason(self, ans, lits: list[T.Term]) -> str | None:
        """None when cvc5 proves the condition infeasible; otherwise why it stays unknown."""
        if ans.status == "sat" and not ans.abstracted:
            return ("the exact solution has no float64 neighbour that follows the path "
                    f"(model {fmt_point(self._point_from_model(ans.model))})")
        self.counters.cvc5_calls += 1
        c = self.solver.check_cvc5(lits, self.options.cvc5_rlimit, self.options.cvc5_timeout)
        if c.status == "unsat":
            return None
        z3_part = ans.reason if ans.status == "unknown" else "z3: sat after abstracting transcendental functions"
        cvc5_part = c.reason or f"cvc5: {c.status}"
        return f"no witness found by solving or numeric search ({z3_part}; {cvc5_part})"

    # ------------------------------------------------------------------ validation

    def validate_leaf(self, leaf: LeafRecord) -> tuple[str, float, Any]:
        """Replay the witness (again concolically: must take the same path; and with plain values:
        what it returns). Returns (status, delta, returns). When the deadline interrupts a
        replay, ``returns`` are those of the exploring run (counted in ``unvalidated``)."""
        self._check_inside(leaf.witness)
        run, _out, cut = self.run(leaf.witness)
        returns = leaf.returns
        if isinstance(cut, DeadlineReached):
            self.counters.unvalidated += 1
        elif run.key != leaf.key or cut is not None:
            raise NondeterminismError(
                "the step function is not deterministic: replaying the witness "
                f"{fmt_point(leaf.witness)}{fmt_action(self.fixed_action)} took a different path")
        else:
            try:
                returns = self.plain_returns(leaf.witness)
            except DeadlineReached:
                self.counters.unvalidated += 1
        # the path's literals are checked in exact arithmetic
        if self._simple_hold(leaf.literals, leaf.witness):
            return "sat", 0.0, returns
        holds, delta = exact_delta(list(leaf.literals), leaf.witness)
        return ("sat" if holds else "delta-sat"), (0.0 if holds else delta), returns

    def _simple_hold(self, lits: Sequence[T.Term], point: Point) -> bool:
        """Whether every literal compares an input with a float64 (or integer) constant and holds
        at ``point``: such a comparison is exact in floats, so no exact evaluation is needed."""
        for lit in lits:
            if lit.id not in self._simple:
                self._simple[lit.id] = _simple_form(lit)
            got = self._simple[lit.id]
            if got is None:
                return False
            name, op, c = got
            x = point.get(name)
            if x is None or isinstance(x, bool) or not _CMP_FLOAT[op](x, c):
                return False
        return True

    def _check_inside(self, point: Point) -> None:
        for v in self.symbolic:
            if v.name not in point:  # a draw not made on this path
                continue
            x = point[v.name]
            ok = (int(v.low) <= x <= int(v.high)) if v.type == "int" else (  # type: ignore[arg-type]
                isfinite(x) and float(v.low) <= x <= float(v.high))  # type: ignore[arg-type]
            if not ok:  # an engine bug: never report such a witness
                raise AssertionError(f"internal error: witness {v.name}={x!r} outside its bounds "
                                     f"[{v.low!r}, {v.high!r}]")


def _has_float_arith(t: T.Term, memo: dict[int, bool]) -> bool:
    """Whether evaluating ``t`` involves float operations that round (or a folded constant that
    the program computed in floats). ``memo``: term id -> answer, shared by the calls of one
    exploration (deep paths share their subterms: without it, a path costs its length squared)."""
    return _below_any(t, memo, _rounds)


def _rounds(n: T.Term) -> bool:
    return (n.sort == T.REAL and n.op not in ("var", "const", "to_real", "neg")) or (
        n.op == "const" and n.sort == T.REAL and Fraction(float(n.value)) != n.value)


def _abstracted(n: T.Term) -> bool:
    """Whether z3 abstracts the node (its answers about terms above it are approximate)."""
    return n.op in T.TRANSCENDENTAL or n.op in T.ROUNDING


def _below_any(t: T.Term, memo: dict[int, bool], own: Callable[[T.Term], bool]) -> bool:
    """Whether ``own`` holds for a node of ``t`` (memoised by term id in ``memo``)."""
    got = memo.get(t.id)
    if got is not None:
        return got
    for n in T.postorder([t], stop=memo):  # type: ignore[arg-type]
        if n.id not in memo:
            memo[n.id] = own(n) or any(memo[c.id] for c in n.children())
    return memo[t.id]


_CMP_FLOAT = {"lt": operator.lt, "le": operator.le, "gt": operator.gt, "ge": operator.ge,
              "eq": operator.eq, "ne": operator.ne}


def _simple_form(lit: T.Term) -> tuple[str, str, Any] | None:
    if lit.op not in _CMP_FLOAT or lit.args[0].op != "var" or not lit.args[1].is_const:
        return None
    c = lit.args[1].value
    if isinstance(c, bool):
        return None
    if isinstance(c, int):
        return lit.args[0].args[0], lit.op, c
    f = float(c)
    if not isfinite(f) or f.as_integer_ratio() != (c.numerator, c.denominator):  # type: ignore[union-attr]
        return None
    return lit.args[0].args[0], lit.op, f


def _narrowed(box: dict[str, tuple[float, float]], lit: T.Term) -> dict[str, tuple[float, float]]:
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


def _distinct(lits: Iterable[T.Term]) -> tuple[T.Term, ...]:
    """The literals without repeats, in order (terms are interned: equal ones are the same)."""
    return tuple(dict.fromkeys(lits))


def concrete(x: Any) -> Any:
    """``x`` with every proxy replaced by its concrete value (what the plain program returns)."""
    from symseed.engine.proxy import SymBool, SymNum

    if isinstance(x, (SymNum, SymBool)):
        return x.c
    if isinstance(x, tuple):
        return tuple(concrete(e) for e in x)
    if isinstance(x, list):
        return [concrete(e) for e in x]
    if isinstance(x, dict):
        return {k: concrete(v) for k, v in x.items()}
    if isinstance(x, np.ndarray) and x.dtype == object:
        flat = [concrete(e) for e in x.ravel().tolist()]
        try:
            return np.array(flat).reshape(x.shape)
        except (ValueError, TypeError):
            return x
    return x
