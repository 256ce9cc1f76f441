"""k-step seeds (issue 19, part 1): states from which a plan of ``k`` actions reaches a goal at
step ``k`` and not before, computed backward from the partitions, for ``k = 1 .. K``.

Each partition of a deterministic step with enumerated actions is a *transition*: its path
condition ``C_i(s)``, its action ``a_i``, its next state as terms ``f_i(s)`` and whether the goal
holds after it, ``G_i(s)`` (a term: constant on most paths, a condition on the others). These
come from one concolic run at the partition's witness: on a path, the step computes the same
terms at every input, so they hold on the whole partition.

A *piece* of depth ``k`` is a sequence of partitions ``(i_1, ..., i_k)`` with its composed
condition over the start state: ``C_i1(s) && !G_i1(s) && bounds(f_i1(s)) && P(f_i1(s))``, where
``P`` is the condition of the piece ``(i_2, ..., i_k)`` of depth ``k - 1`` (depth 1:
``C_i(s) && G_i(s)``). Over the reals, its states are those from which the plan
``(a_i1, ..., a_ik)`` follows those partitions and reaches the goal at step ``k`` and not before
(a float64 run may differ at a boundary by rounding: what counts is the replay, below). Every
sequence is tried, so a state reachable only through zero-measure partitions is in some piece. A
partition whose path raises is no transition (the run ends there).

Each composed condition is decided by branch and prune (:mod:`symseed.solvers.icp`, whose
enclosures hold the program's float64 values: every box pruned proves that no float64 run
follows the sequence) and a focused numeric search; a candidate counts only if its plan
*replays*: the step run on plain values from it follows the pieces' partitions and reaches the
goal at step ``k`` and not before. A piece neither replayed nor refuted is ``unknown``, listed
with its reason, and extended like a feasible one. Depth is limited to :data:`MAX_HORIZON`:
composed conditions grow with ``k`` (deeper goals need backward boxes, not done here).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.core import ops, terms as T
from symseed.engine.concolic import PathRunner
from symseed.engine.libimpl import randomlib
from symseed.errors import UsageError
from symseed.partitioning import Partition, Partitioning, PathClassifier
from symseed.seeding.condition import Condition, is_zero_measure, literals_of
from symseed.seeding.goals import Goal, check_horizon, parse_goal
from symseed.seeding.make import DEFAULT_NOISE, check_noise
from symseed.seeding.samplers import Box as SamplerBox, noise as noise_sampler
from symseed.seeding.seedset import Origin, Seed, SeedSet
from symseed.solvers import icp, numeric
from symseed.targets import Target, load_target

#: states sampled per piece besides its witness, by default
DEFAULT_PER_PIECE = 5
#: branch and prune budgets (boxes) of the two attempts at a composed condition: counts, so that
#: the same inputs give the same pieces under any load
FIRST_BOXES = 2048
SECOND_BOXES = 32_768
#: candidates of one branch and prune attempt that are replayed (certain boxes first)
CANDIDATES = 16


# --------------------------------------------------------------------------- the step


@dataclass(frozen=True)
class Outcome:
    """What one step says of the goal: its reward, terminated and success (values or proxies)."""

    reward: Any
    terminated: Any
    success: Any

    def goal(self, goal: Goal) -> Any:
        if goal.kind == "terminated":
            return self.terminated
        if goal.kind == "success":
            return self.success
        return self.reward > goal.threshold


def outcome_of(out: Any, env: bool, n_state: int) -> Outcome:
    """An environment's ``(obs, reward, terminated, truncated, info)``; a function target's
    ``(*next_state, reward, terminated, ...)``."""
    if env:
        if not isinstance(out, tuple) or len(out) != 5:
            raise UsageError("k-step seeds need a step that returns (obs, reward, terminated, "
                             f"truncated, info), got {type(out).__name__}")
        info = out[4] if isinstance(out[4], dict) else {}
        return Outcome(out[1], out[2], info.get("is_success", out[2]))
    if not isinstance(out, (tuple, list)) or len(out) < n_state + 2:
        raise UsageError(f"k-step seeds need a step function that returns (*next_state, reward, "
                         f"terminated): {n_state} state values then the reward and the "
                         f"termination flag, got {out!r}")
    return Outcome(out[n_state], out[n_state + 1], out[n_state + 1])


def term_of(x: Any) -> T.Term:
    """The term of a proxy, or the constant of a plain number or bool."""
    t = getattr(x, "t", None)
    if isinstance(t, T.Term):
        return t
    if isinstance(x, np.ndarray) and x.ndim == 0:
        return term_of(x[()])
    return T.mk_const(x.item() if isinstance(x, np.generic) else x)


@dataclass(frozen=True)
class Transition:
    """One partition as a map of the state: its literals, next state, goal condition."""

    partition: Partition
    literals: tuple[T.Term, ...]
    next_state: tuple[T.Term, ...]
    goal: T.Term


class Step:
    """The partitioning's step run as a transition: symbolically at a witness, plainly from a
    state (each run on a fresh copy of an environment)."""

    def __init__(self, partitioning: Partitioning, target: Target) -> None:
        self.partitioning = partitioning
        self.target = target
        self.names = partitioning.state_names
        self.env = partitioning.target_ref.kind == "env"
        self.kinds = {v.name: v.type for v in partitioning.state}
        #: the draws of a step that draws without depending on them (no condition mentions
        #: one, :func:`_check_supported`; no next state nor goal either, :meth:`symbolic`):
        #: plain runs give each the middle of its support
        self._draws = frozenset(v.name for v in partitioning.draws)

    def _transition(self, args: list[Any]) -> tuple[Any, list[Any]]:
        if self.target.transition is not None:
            return self.target.transition(args)
        out = self.target.call(args)
        return out, list(out[: len(self.names)]) if isinstance(out, (tuple, list)) else []

    def symbolic(self, p: Partition, goal: Goal) -> Transition:
        runner = PathRunner(self._transition, self.partitioning.state, self.partitioning.action,
                            self.target.module_globals, plain_pins=False)  # (terms of the next state)
        run, out, cut = runner.run({**p.witness, **p.action})
        if (cut is not None or run.raised is not None or out is None
                or (p.path and run.key != p.path)):
            raise UsageError(f"partition {p.id}'s witness did not replay along its own path: "
                             "the partitioning is not of this code")
        result, nxt = out
        outcome = outcome_of(result, self.env, len(self.names))
        t = Transition(p, tuple(literals_of(p)), tuple(term_of(x) for x in nxt),
                       _as_bool(term_of(outcome.goal(goal))))
        if self._draws and _mentions((*t.next_state, t.goal), self._draws):
            raise UsageError(f"k-step seeds need a deterministic step: partition {p.id}'s next "
                             f"state or goal depends on a random draw "
                             f"({', '.join(sorted(self._draws))})")
        return t

    def plain(self, state: Mapping[str, Any], action: Mapping[str, Any]
              ) -> tuple[dict[str, Any], Outcome]:
        args = [self._value(v.name, state, action) for v in
                self.partitioning.state + self.partitioning.action]
        prev = randomlib.activate(randomlib.DrawSource({}, False, {})) if self._draws else None
        try:
            out, nxt = self._transition(args)
        finally:
            if self._draws:
                randomlib.activate(prev)
        following = {n: _plain_number(x, self.kinds[n]) for n, x in zip(self.names, nxt)}
        return following, outcome_of(out, self.env, len(self.names))

    def _value(self, name: str, state: Mapping[str, Any], action: Mapping[str, Any]) -> Any:
        x = state[name] if name in state else action[name]
        kind = self.kinds.get(name) or next(v.type for v in self.partitioning.action
                                            if v.name == name)
        return int(x) if kind == "int" else float(x)


def _as_bool(t: T.Term) -> T.Term:
    return t if t.sort == T.BOOL else T.mk_cmp("ne", t, T.mk_const(0))


def _plain_number(x: Any, kind: str) -> int | float:
    if isinstance(x, np.ndarray):
        x = x[()]
    return int(x) if kind == "int" else float(x)


def substitute(lits: Sequence[T.Term], values: Mapping[str, T.Term]) -> list[T.Term]:
    """``lits`` with each variable named in ``values`` replaced by its term. An operation on
    real constants is computed in float64, as the program computes it (the constructors fold
    exactly, over the rationals)."""
    memo: dict[int, T.Term] = {}
    for n in T.postorder(lits):
        if n.op == "var":
            memo[n.id] = values.get(n.args[0], n)
        elif n.op == "const":
            memo[n.id] = n
        else:
            args = [memo[a.id] for a in n.args]
            memo[n.id] = _float_fold(n, args) or T.mk(n.op, *args)
    return [memo[l.id] for l in lits]


def _float_fold(n: T.Term, args: list[T.Term]) -> T.Term | None:
    op = ops.OPS[n.op]
    if n.sort != T.REAL or op.kind == "compare" or not all(a.is_const for a in args):
        return None
    if op.scalar is None or n.op == "ite":
        return None
    values = [float(a.value) if a.sort == T.REAL else a.value for a in args]
    with np.errstate(all="ignore"):
        try:
            r = float(op.scalar(*values))
        except (ArithmeticError, ValueError):
            return None
    return T.mk_const(r) if math.isfinite(r) else None


# --------------------------------------------------------------------------- the pieces


@dataclass
class Piece:
    """A sequence of partitions whose plan reaches the goal at its last step, with the composed
    condition over the start state; ``status`` feasible (``witness`` replays), infeasible
    (refuted) or unknown (``reason``)."""

    path: tuple[int, ...]
    plan: tuple[Mapping[str, Any], ...]
    literals: tuple[T.Term, ...]
    status: str = "unknown"
    witness: dict[str, Any] | None = None
    reason: str = ""

    @property
    def k(self) -> int:
        return len(self.path)

    def to_json(self) -> dict[str, Any]:
        return {"k": self.k, "path": list(self.path), "plan": [dict(a) for a in self.plan],
                "reason": self.reason}


@dataclass
class Search:
    """The backward search over one partitioning: transitions, the box, the plan replays."""

    step: Step
    goal: Goal
    classifier: PathClassifier
    seed: int = 0
    transitions: list[Transition] = field(default_factory=list)
    #: composed conditions decided, refuted, and skipped because their first two steps were
    #: refuted together (:meth:`compatible`); plan replays
    counts: dict[str, int] = field(default_factory=lambda: {"queries": 0, "refuted": 0,
                                                            "pruned": 0, "replays": 0})

    def __post_init__(self) -> None:
        svars = self.step.partitioning.state
        self.box = numeric.Box(tuple(v.name for v in svars),
                               tuple(float(v.bounds.low) for v in svars),
                               tuple(float(v.bounds.high) for v in svars),
                               tuple(v.type == "int" for v in svars))
        self.rng = np.random.default_rng([self.seed, 19])
        self._compatible: dict[tuple[int, int], bool] = {}

    @functools.cached_property
    def transitions_by_id(self) -> dict[int, Transition]:
        return {t.partition.id: t for t in self.transitions}

    def bounds(self, terms: Sequence[T.Term]) -> list[T.Term]:
        """The literals that keep a next state inside the partitioning's bounds."""
        out = []
        for t, lo, hi in zip(terms, self.box.low, self.box.high):
            out += [T.mk_cmp("ge", t, T.mk_const(lo)), T.mk_cmp("le", t, T.mk_const(hi))]
        return out

    def leaves_bounds(self, t: Transition) -> bool:
        """Is the partition's next state not proven inside the bounds? (Then k-step sets miss
        whatever lies beyond: the partitions say nothing of states there.)"""
        outside = [T.mk_not(b) for b in self.bounds(t.next_state)]
        for lit in outside:
            lits = _folded([*t.literals, lit])
            if lits is None:
                continue
            search = icp.Search(lits, self.box, max_boxes=SECOND_BOXES, seconds=math.inf,
                                rng=self.rng)
            for _ in search:
                pass
            if search.outcome.status != "infeasible":
                return True
        return False

    def first(self) -> list[Piece]:
        out = []
        for t in self.transitions:
            if t.goal.is_const and not t.goal.value:
                continue
            out.append(Piece((t.partition.id,), (t.partition.action,), (*t.literals, t.goal)))
        return out

    def extend(self, pieces: Sequence[Piece]) -> list[Piece]:
        """The pieces one step deeper: every transition that does not reach the goal, into a
        piece that is not refuted."""
        out = []
        for t in self.transitions:
            not_goal = T.mk_not(t.goal)
            if not_goal.is_const and not not_goal.value:
                continue
            inside = self.bounds(t.next_state)
            values = dict(zip(self.box.names, t.next_state))
            for q in pieces:
                if q.status == "infeasible":
                    continue
                if not self.compatible(t, q.path[0]):
                    self.counts["pruned"] += 1
                    continue
                lits = (*t.literals, not_goal, *inside, *substitute(q.literals, values))
                out.append(Piece((t.partition.id, *q.path), (t.partition.action, *q.plan), lits))
        return out

    def compatible(self, t: Transition, pid: int) -> bool:
        """Can a state of ``t``'s partition, not at the goal, step into partition ``pid``?
        False only when refuted (then every piece through that step is too: its condition
        holds these literals); remembered per pair."""
        key = (t.partition.id, pid)
        if key not in self._compatible:
            nxt = self.transitions_by_id[pid]
            values = dict(zip(self.box.names, t.next_state))
            lits = _folded([*t.literals, T.mk_not(t.goal), *self.bounds(t.next_state),
                            *substitute(nxt.literals, values)])
            ok = lits is not None
            if ok:
                search = icp.Search(lits or [T.mk_const(True)], self.box, max_boxes=FIRST_BOXES,
                                    seconds=math.inf, max_candidates=0, rng=self.rng)
                for _ in search:
                    pass
                ok = search.outcome.status != "infeasible"
            self._compatible[key] = ok
        return self._compatible[key]

    def decide(self, piece: Piece) -> None:
        self.counts["queries"] += 1
        lits = _folded(piece.literals)
        if lits is None:
            piece.status = "infeasible"
            self.counts["refuted"] += 1
            return
        if not lits:  # true everywhere: the box's corners are candidates
            lits = [T.mk_const(True)]
        first = icp.Search(lits, self.box, max_boxes=FIRST_BOXES, seconds=math.inf,
                           max_candidates=CANDIDATES, rng=self.rng)
        if self._replays_one(piece, first) or self._settled(piece, first):
            return
        starts = [self.step.partitioning.partitions[piece.path[0]].witness]
        focused = numeric.focused(lits, self.box, self.rng, starts=starts)
        if self._replays_one(piece, focused):
            return
        second = icp.Search(lits, self.box, max_boxes=SECOND_BOXES, seconds=math.inf,
                            max_candidates=CANDIDATES, rng=self.rng)
        if self._replays_one(piece, second) or self._settled(piece, second):
            return
        piece.reason = ("no state found whose plan replays, and not refuted: "
                        + second.outcome.describe())

    def _settled(self, piece: Piece, search: icp.Search) -> bool:
        if search.outcome.status == "infeasible":
            piece.status = "infeasible"
            self.counts["refuted"] += 1
            return True
        return False

    def _replays_one(self, piece: Piece, points: Any) -> bool:
        for point in points:  # bounded: each search yields at most a few dozen points
            state = {n: point[n] for n in self.box.names}
            if self.replays(state, piece):
                piece.status, piece.witness = "feasible", state
                return True
        return False

    def replays(self, state: Mapping[str, Any], piece: Piece) -> bool:
        """From ``state``, the plan follows the piece's partitions and reaches the goal at its
        last step and not before (plain runs of the step; paths by concolic replay)."""
        self.counts["replays"] += 1
        here = dict(state)
        for j, (pid, action) in enumerate(zip(piece.path, piece.plan)):
            if self.classifier.partition_id(here, action) != pid:
                return False
            here, outcome = self.step.plain(here, action)
            if bool(outcome.goal(self.goal)) != (j == piece.k - 1):
                return False
        return True


def _folded(lits: Sequence[T.Term]) -> list[T.Term] | None:
    """The literals that are not constant true; None if one is constant false."""
    out = []
    for lit in lits:
        if lit.is_const:
            if not lit.value:
                return None
            continue
        out.append(lit)
    return out


# --------------------------------------------------------------------------- seeds


def make_horizon_seeds(partitioning: Partitioning, horizon: int, goal: Goal | str = "success", *,
                       per_piece: int = DEFAULT_PER_PIECE, noise: float | None = None,
                       seed: int = 0, env_id: str | None = None,
                       on_level: Callable[[int, list[Piece]], None] | None = None,
                       deadline: float | None = None) -> SeedSet:
    """The k-step seed set of ``partitioning`` for ``k = 1 .. horizon`` (module docstring):
    every piece's witness and up to ``per_piece`` noisy states around it, each kept only if
    its plan replays. ``sampler["horizon"]`` reports every depth (pieces feasible, unknown,
    refuted) and lists the unknown pieces; ``complete`` is False when a piece is unknown, a
    next state may leave the bounds, or the partitioning is incomplete. ``deadline`` (a
    ``time.monotonic()`` value, e.g. from ``--timeout``): the transitions not built by then are
    not (no depth is composed), the pieces not decided are unknown, the depths not reached are
    not composed, the pieces not sampled keep their witness alone, and ``timed_out`` is
    true."""
    horizon = check_horizon(horizon)
    goal = parse_goal(goal) if isinstance(goal, str) else goal
    scale = check_noise(noise) if noise is not None else DEFAULT_NOISE
    if isinstance(per_piece, bool) or not isinstance(per_piece, int) or per_piece < 0:
        raise UsageError(f"states per piece must be a whole number >= 0, got {per_piece!r}")
    _check_supported(partitioning)
    step = Step(partitioning, _step_target(partitioning))
    search = Search(step, goal, partitioning.classifier(load_target=True), seed)
    search.transitions, cut = transitions_of(step, goal, deadline)
    leaving = [t.partition.id for t in search.transitions if search.leaves_bounds(t)]
    levels, timed_out = _levels(search, horizon, on_level, deadline, cut)
    seeds, sampled, sampling_cut = _seeds(search, levels, per_piece, scale, seed, deadline)
    timed_out = timed_out or sampling_cut
    unknown = [p for level in levels for p in level if p.status == "unknown"]
    report = {
        "horizon": horizon, "goal": goal.text, "per_piece": per_piece, "noise": scale,
        "seed": int(seed),
        "levels": [_level(k + 1, level, seeds) for k, level in enumerate(levels)],
        "unknown": [p.to_json() for p in unknown],
        "leaves_bounds": leaving,
        "timed_out": timed_out,
        "complete": partitioning.complete and not unknown and not leaving and not timed_out,
        **search.counts, **sampled,
    }
    return SeedSet(partitioning, tuple(seeds), env_id or partitioning.target_ref.env_id,
                   {"method": "horizon", "replayed": True, "horizon": report})


#: why a piece left undecided at the deadline is unknown
TIMED_OUT = "not decided: the time limit (--timeout) was reached"


def transitions_of(step: Step, goal: Goal, deadline: float | None = None
                   ) -> tuple[list[Transition], bool]:
    """The transitions of the partitions whose path does not raise (a raising path ends the
    run: it is no transition), and whether ``deadline`` stopped the list short."""
    out: list[Transition] = []
    for p in step.partitioning.partitions:
        if deadline is not None and time.monotonic() >= deadline:
            return out, True
        if p.raises is None:
            out.append(step.symbolic(p, goal))
    return out, False


def _levels(search: Search, horizon: int, on_level: Callable[[int, list[Piece]], None] | None,
            deadline: float | None = None, timed_out: bool = False
            ) -> tuple[list[list[Piece]], bool]:
    """The pieces of every depth 1 .. horizon, each decided, and whether ``deadline`` stopped
    it (the pieces after it unknown, the deeper depths not composed; none when ``timed_out``
    already)."""
    levels: list[list[Piece]] = []
    for k in range(1, horizon + 1):
        if timed_out:
            break
        pieces = search.first() if k == 1 else search.extend(levels[-1])
        for piece in pieces:
            if deadline is not None and time.monotonic() >= deadline:
                timed_out = True
            if timed_out:
                piece.status, piece.reason = "unknown", TIMED_OUT
                continue
            search.decide(piece)
        levels.append(pieces)
        if on_level is not None:
            on_level(k, pieces)
    return levels, timed_out


def _step_target(partitioning: Partitioning) -> Target:
    """The step to run: a computed function partitioning's own; an environment's loaded again
    (its runs need the state the step leaves in the environment); a file's target loaded."""
    ref = partitioning.target_ref
    if partitioning.runnable and ref.kind != "env":
        assert partitioning._call is not None
        return Target(partitioning.target, partitioning._call, list(partitioning._globals))
    if ref.kind == "text":
        raise UsageError(f"cannot replay plans of the target {partitioning.target!r}: it names "
                         "no --env ID or module:function")
    return load_target(ref)


def _check_supported(partitioning: Partitioning) -> None:
    draws = frozenset(v.name for v in partitioning.draws)
    if draws and any(_mentions(literals_of(p), draws) for p in partitioning.partitions):
        raise UsageError("k-step seeds need a deterministic step: this one makes random draws "
                         f"({', '.join(v.name for v in partitioning.draws)}) that its paths "
                         "depend on, and a plan of a random step reaches nothing for sure")
    symbolic = [v.name for v in partitioning.action if v.symbolic]
    if symbolic:
        raise UsageError("k-step seeds need enumerated (discrete) actions, a plan being a "
                         f"sequence of them; {', '.join(symbolic)} is continuous")
    enumerated = [v.name for v in partitioning.state if not v.symbolic]
    if enumerated:
        raise UsageError("k-step seeds need symbolic state variables (LO:HI or LO..HI); "
                         f"{', '.join(enumerated)} is enumerated")


def _seeds(search: Search, levels: list[list[Piece]], per_piece: int, scale: float,
           seed: int, deadline: float | None = None
           ) -> tuple[list[Seed], dict[str, int], bool]:
    """Every decided piece's witness and the noisy states around it whose plan replays, their
    counts, and whether ``deadline`` stopped the sampling (the pieces after it keep their
    witness alone)."""
    svars = search.step.partitioning.state
    box = SamplerBox(search.box.names, np.array(search.box.low), np.array(search.box.high),
                     np.array(search.box.integer))
    real = {v.name for v in svars if v.type == "real"}
    counts = {"sampled": 0, "sample_replay_failures": 0, "zero_measure_pieces": 0}
    seeds: list[Seed] = []
    cut = False
    for level in levels:
        for i, piece in enumerate(level):
            if piece.witness is None:
                continue
            seeds.append(_seed(piece, piece.witness, "solved"))
            lits = _folded(piece.literals) or []
            if is_zero_measure(lits, real):
                counts["zero_measure_pieces"] += 1
                continue
            if per_piece == 0 or cut:
                continue
            rng = np.random.default_rng([seed, piece.k, i])
            for state in _sampled(piece, lits, box, per_piece, scale, rng):
                if deadline is not None and time.monotonic() >= deadline:
                    cut = True
                    break
                counts["sampled"] += 1
                if search.replays(state, piece):
                    seeds.append(_seed(piece, state, "noise"))
                else:
                    counts["sample_replay_failures"] += 1
    return seeds, counts, cut


def _sampled(piece: Piece, lits: list[T.Term], box: SamplerBox, n: int, scale: float,
             rng: np.random.Generator) -> list[dict[str, Any]]:
    """Noisy states around the piece's witness that satisfy its composed condition (float64)."""
    assert piece.witness is not None
    cond = Condition(lits) if lits else None

    def accept(x: np.ndarray) -> np.ndarray:
        if cond is None:
            return np.ones(len(x), dtype=bool)
        pts = {nm: (x[:, j].astype(np.int64) if box.integer[j] else x[:, j])
               for j, nm in enumerate(box.names)}
        return np.asarray(cond(pts), dtype=bool)

    x0 = np.array([float(piece.witness[nm]) for nm in box.names])
    cand, _drawn = noise_sampler(x0, box, accept, k=n, scale=scale, rng=rng)
    out, seen = [], {tuple(x0)}
    for row in cand:
        if tuple(row) in seen:
            continue
        seen.add(tuple(row))
        out.append({nm: (int(v) if box.integer[j] else float(v))
                    for j, (nm, v) in enumerate(zip(box.names, row))})
    return out


def _seed(piece: Piece, state: Mapping[str, Any], origin: Origin) -> Seed:
    return Seed(piece.path[0], dict(state), origin, k=piece.k,
                plan=tuple(dict(a) for a in piece.plan), path=piece.path)


def _level(k: int, pieces: list[Piece], seeds: list[Seed]) -> dict[str, int]:
    return {"k": k, "pieces": len(pieces),
            "feasible": sum(p.status == "feasible" for p in pieces),
            "unknown": sum(p.status == "unknown" for p in pieces),
            "refuted": sum(p.status == "infeasible" for p in pieces),
            "seeds": sum(s.k == k for s in seeds)}


def _mentions(terms: Sequence[T.Term], names: frozenset[str]) -> bool:
    """Whether one of ``terms`` holds a variable named in ``names``."""
    return any(n.op == "var" and n.args[0] in names for n in T.postorder(list(terms)))
