"""Seeding strategies beyond the paper's (issue 19): which seeded state starts an episode.

A strategy names how the seeded share ``p_seed`` of the episodes draw their start state; the
rest start from the run's base, as for every strategy. Its name is a *states* component,
optionally joined by ``+`` with ``learning-progress``:

* ``symseed`` (the paper's): a partition uniformly, then one of its fixed seeds (the witness and
  the states sampled near it).
* ``fresh``: a partition uniformly, then a *fresh* state uniformly inside it: rejection from the
  box of its variables for a partition that holds at least one of :data:`FRESH_BATCH` uniform
  candidates, else (a thin partition) a walk inside it (:func:`~symseed.seeding.samplers.walk`,
  uniform on the partition, its chains continued from refill to refill); the witness alone for a
  zero-measure partition. Each drawn state starts one episode. Fresh states satisfy the
  partition's condition in float64 (the sampler's predicate) but are not replayed through the
  step, unlike seeds: a state on a boundary may take the neighbouring path.
* ``k-step``: the seeds of a k-step seed file (``symseed seeds --horizon K``), each reaching the
  goal in ``k`` steps: a reverse curriculum. The schedule (option ``schedule``) is ``expand``
  (default): the shallowest ``expand_by`` depths that have seeds first (depths without seeds
  are skipped: a deep file's plan lengths have gaps), the next ``expand_by`` of them each time
  the success rate of the last ``window`` episodes started at the depths the last expansion
  opened reaches ``expand_at`` (``expand_by`` 1: depth 1, then one depth deeper at a time);
  a depth uniformly among those open, then a piece (a sequence of partitions) uniformly, then
  one of its seeds. ``fixed``: every depth open from the start.
* ``+learning-progress``: the partition (k-step: the piece, among the open depths) is drawn by
  learning progress instead of uniformly, as Prioritised Level Replay (Jiang et al. 2021) draws
  levels: each task's score is its absolute learning progress (Portelas et al. 2020), the
  distance between a fast and a slow moving average of the success of the episodes started
  from it (rates ``fast`` and ``slow``); tasks never tried come first (in a random order); then
  a task is drawn with probability ``(1 - staleness) P_score + staleness P_stale``, where
  ``P_score`` is proportional to ``(1 / rank) ** (1 / temperature)`` (rank 1: the highest
  score) and ``P_stale`` to the draws since the task was last drawn (PLR's rank prioritisation
  and staleness, with its defaults 0.1 and 0.1). Option ``score`` chooses the score:
  ``success`` (default, the above) or ``td-error``, PLR's own (its "L1 value loss"): a moving
  average, at rate ``fast``, of the mean absolute TD error of the episodes started from the task
  (the TD errors of the value updates the episode made; its first episode sets the score; an
  episode that made no update leaves it as it was). ``td-error`` needs a learner that reports
  each episode's TD errors: the tabular ones (``q-learning``, ``cat-rl``) and SB3's DQN. A run's strategy
  label (:func:`strategy_label`: run ids, the report's strategy column) names it:
  ``learning-progress@td-error``.

* ``reverse-curriculum``, the black-box baseline (Florensa et al. 2017, *Reverse Curriculum
  Generation*): no partition is used. It starts from goal states given to it (here the ``k = 1``
  states of a k-step seed file, standing in for the goal state the method needs by hand) and,
  every ``period`` seeded episodes, generates ``new_starts`` starts by Brownian walks of
  ``walk_steps`` uniformly random actions on the environment's dynamics from the *good* starts
  of the last generation (success rate in ``[r_min, r_max]``; all of them if none is); a draw
  takes a start of the current generation uniformly, or with probability ``replay`` one of every
  start so far. The start code of a generated start is the partition of the goal state its walk
  began from.

* ``+bandit`` (after any of the above): the ratio itself is chosen online, block by block, by
  a bandit over ``p_seed`` whose reward is the progress of the episodes started from the base
  (:mod:`symseed.seeding.ratio`); the run's ``p_seed`` is the first block's ratio.

The adaptive parts (``expand``, ``learning-progress``, ``reverse-curriculum``, ``bandit``) need each
episode's success as it ends (and, for ``score: td-error``, its mean absolute TD error):
:meth:`SeededStarts.observe`. Every parameter is an entry of :data:`OPTIONS`, the same for every
environment; nothing is tuned per environment.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from symseed.errors import UsageError
from symseed.partitioning import Partitioning
from symseed.seeding.make import Region, region_of
from symseed.seeding.samplers import walk as walk_sampler
from symseed.seeding.seedset import SeedSet

#: the states components of a strategy name, and the partition choice that may join them
STATES: tuple[str, ...] = ("symseed", "fresh", "k-step")
LEARNING_PROGRESS = "learning-progress"
#: the black-box baseline (module docstring): random walks from given goal states
REVERSE_CURRICULUM = "reverse-curriculum"
#: the suffix of a strategy whose ratio is chosen by a bandit (module docstring)
BANDIT = "bandit"
_FIXED_RATIO: tuple[str, ...] = (*STATES, LEARNING_PROGRESS,
                                 *(f"{s}+{LEARNING_PROGRESS}" for s in STATES[1:]),
                                 REVERSE_CURRICULUM)
#: the strategy names (the ``strategy`` field of a run config)
STRATEGIES: tuple[str, ...] = (*_FIXED_RATIO, *(f"{s}+{BANDIT}" for s in _FIXED_RATIO))
DEFAULT = "symseed"

#: the scores of a learning-progress task (option ``score``; module docstring)
SCORES: tuple[str, ...] = ("success", "td-error")
#: the score that needs each episode's TD error
TD_ERROR = "td-error"
#: the options that name a run's strategy (:func:`strategy_label`) when not at their default
LABEL_OPTIONS: tuple[str, ...] = ("score",)

#: each option: its default, the strategies it applies to, a check and what it means
OPTIONS: dict[str, tuple[Any, tuple[str, ...], Callable[[Any], bool], str]] = {
    "schedule": ("expand", ("k-step",), lambda v: v in ("expand", "fixed"),
                 "'expand' (one depth deeper each time the deepest is mastered) or 'fixed'"),
    "expand_at": (0.5, ("k-step",), lambda v: _real(v) and 0.0 < v <= 1.0,
                  "the success rate at the deepest open depth that opens the next, in (0, 1]"),
    "window": (50, ("k-step",), lambda v: _whole(v) and v >= 1,
               "the episodes from the deepest open depth that the success rate is taken over"),
    "expand_by": (1, ("k-step",), lambda v: _whole(v) and v >= 1,
                  "the depths that have seeds one expansion opens, a whole number >= 1"),
    "temperature": (0.1, (LEARNING_PROGRESS,), lambda v: _real(v) and v > 0,
                    "the rank prioritisation's temperature, > 0 (PLR's beta)"),
    "staleness": (0.1, (LEARNING_PROGRESS,), lambda v: _real(v) and 0.0 <= v <= 1.0,
                  "the weight of staleness in [0, 1] (PLR's rho)"),
    "score": ("success", (LEARNING_PROGRESS,), lambda v: v in SCORES,
              "what ranks a task: 'success' (absolute learning progress of its success) or "
              "'td-error' (a moving average of its episodes' mean absolute TD error, PLR's)"),
    "fast": (0.1, (LEARNING_PROGRESS,), lambda v: _real(v) and 0.0 < v <= 1.0,
             "the fast moving average's rate in (0, 1]"),
    "slow": (0.01, (LEARNING_PROGRESS,), lambda v: _real(v) and 0.0 < v <= 1.0,
             "the slow moving average's rate in (0, 1]"),
    "period": (200, (REVERSE_CURRICULUM,), lambda v: _whole(v) and v >= 1,
               "the seeded episodes between two generations of starts"),
    "new_starts": (100, (REVERSE_CURRICULUM,), lambda v: _whole(v) and v >= 1,
                   "the starts of a generation (Florensa et al.'s N_new)"),
    "walk_steps": (20, (REVERSE_CURRICULUM,), lambda v: _whole(v) and v >= 1,
                   "the random-action steps of each Brownian walk (T_B)"),
    "r_min": (0.1, (REVERSE_CURRICULUM,), lambda v: _real(v) and 0.0 <= v <= 1.0,
              "the lowest success rate of a good start (R_min)"),
    "r_max": (0.9, (REVERSE_CURRICULUM,), lambda v: _real(v) and 0.0 <= v <= 1.0,
              "the highest success rate of a good start (R_max)"),
    "replay": (0.1, (REVERSE_CURRICULUM,), lambda v: _real(v) and 0.0 <= v <= 1.0,
               "the share of draws from every start so far (the old starts)"),
    "bandit_block": (100, (BANDIT,), lambda v: _whole(v) and v >= 1,
                     "the episodes of one block of the ratio bandit (one ratio each)"),
    "bandit_explore": (0.1, (BANDIT,), lambda v: _real(v) and 0.0 <= v <= 1.0,
                       "the share of blocks whose ratio is drawn uniformly, in [0, 1]"),
    "bandit_temperature": (0.1, (BANDIT,), lambda v: _real(v) and v > 0,
                           "the softmax temperature over the ratios' rewards (in [0, 1]), > 0"),
    "bandit_rate": (0.1, (BANDIT,), lambda v: _real(v) and 0.0 < v <= 1.0,
                    "the rate of each ratio's moving average of rewards, in (0, 1]"),
}

#: most states the walks of one reverse-curriculum generation visit (new_starts x walk_steps),
#: all held at once
MAX_WALK_STATES = 10_000_000
#: uniform candidates drawn at once to refill a fresh partition's states
FRESH_BATCH = 1024
#: walk chains of a thin partition, and the moves between two refills
WALK_CHAINS = 16
WALK_MOVES = 4


def _real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _whole(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


@dataclass(frozen=True)
class Strategy:
    """A parsed strategy name with its options (defaults filled in)."""

    states: str
    learning_progress: bool
    options: Mapping[str, Any]
    bandit: bool = False

    @property
    def name(self) -> str:
        if self.learning_progress:
            name = LEARNING_PROGRESS if self.states == DEFAULT else \
                f"{self.states}+{LEARNING_PROGRESS}"
        else:
            name = self.states
        return f"{name}+{BANDIT}" if self.bandit else name

    @property
    def needs_td(self) -> bool:
        """Whether the strategy needs each episode's mean absolute TD error (``score:
        td-error``)."""
        return self.learning_progress and self.options["score"] == TD_ERROR

    @property
    def label(self) -> str:
        """:func:`strategy_label` of this strategy."""
        return strategy_label(self.name, self.options)

    @property
    def adaptive(self) -> bool:
        """Whether draws depend on the episodes observed so far."""
        return self.bandit or self.learning_progress or self.states == REVERSE_CURRICULUM or (
            self.states == "k-step" and self.options["schedule"] == "expand")


def strategy_label(name: str, options: Mapping[str, Any] | None = None) -> str:
    """The strategy of a run as its id and the report name it: the strategy's name, then
    ``@`` and the value of each of :data:`LABEL_OPTIONS` not at its default
    (``learning-progress@td-error``); the name alone otherwise (every run before the option)."""
    options = options or {}
    extra = [str(options[k]) for k in LABEL_OPTIONS
             if k in options and options[k] != OPTIONS[k][0]]
    return "@".join([name, *extra])


def parse_strategy(name: Any, options: Mapping[str, Any] | None = None) -> Strategy:
    """The :class:`Strategy` of a name in :data:`STRATEGIES` and its options (UsageError naming
    the bad name, option or value)."""
    if name not in STRATEGIES:
        raise UsageError(f"unknown strategy {name!r}; choose one of {', '.join(STRATEGIES)}")
    fixed = str(name)
    bandit = fixed.endswith(f"+{BANDIT}")
    if bandit:
        fixed = fixed[: -len(BANDIT) - 1]
    states, _, lp = fixed.partition("+")
    learning_progress = fixed == LEARNING_PROGRESS or lp == LEARNING_PROGRESS
    if fixed == LEARNING_PROGRESS:
        states = DEFAULT
    parts = {states} | ({LEARNING_PROGRESS} if learning_progress else set()) | \
        ({BANDIT} if bandit else set())
    if not isinstance(options, (Mapping, type(None))):
        raise UsageError(f"strategy_options must be a mapping, got {options!r}")
    given = dict(options or {})
    resolved: dict[str, Any] = {}
    for key, (default, applies, ok, meaning) in OPTIONS.items():
        if key in given:
            if not parts & set(applies):
                raise UsageError(f"strategy option {key!r} applies to {', '.join(applies)}, "
                                 f"not to strategy {name!r}")
            if not ok(given[key]):
                raise UsageError(f"strategy option {key}: {meaning}; got {given[key]!r}")
            resolved[key] = given.pop(key)
        elif parts & set(applies):
            resolved[key] = default
    if given:
        raise UsageError(f"unknown strategy option {sorted(given)[0]!r}; known: "
                         f"{', '.join(OPTIONS)}")
    if states == REVERSE_CURRICULUM:
        if resolved["r_min"] > resolved["r_max"]:
            raise UsageError(f"strategy options r_min and r_max: the success rates of a good "
                             f"start are [r_min, r_max], got r_min {resolved['r_min']!r} above "
                             f"r_max {resolved['r_max']!r}")
        walked = resolved["new_starts"] * resolved["walk_steps"]
        if walked > MAX_WALK_STATES:
            raise UsageError(f"strategy options new_starts x walk_steps: the states a "
                             f"generation's walks visit, at most {MAX_WALK_STATES:,}, got "
                             f"{resolved['new_starts']!r} x {resolved['walk_steps']!r}")
    return Strategy(states, learning_progress, resolved, bandit)


# --------------------------------------------------------------------------- the tasks


class FreshStates:
    """Fresh states inside one partition (module docstring), drawn in batches as they run out."""

    def __init__(self, region: Region, state_of: Callable[[Mapping[str, Any]], tuple[float | int, ...]],
                 terminal: Callable[[tuple[float | int, ...]], bool],
                 fallback: Sequence[tuple[float | int, ...]]) -> None:
        self.region = region
        self._state_of = state_of
        self._terminal = terminal
        self._fallback = list(fallback)  # the partition's seeds that are not terminal
        self._pool: list[tuple[float | int, ...]] = []
        self._chains: np.ndarray | None = None  # a thin partition's walk chains
        self.thin = False

    def draw(self, rng: np.random.Generator) -> tuple[float | int, ...]:
        if not self._pool:
            self._refill(rng)
        return self._pool.pop()

    def _refill(self, rng: np.random.Generator) -> None:
        region, box = self.region, self.region.box
        if region.zero_measure or len(box.names) == 0:
            rows = region.witness[None, :]
        elif not self.thin:
            width = box.high - box.low
            x = box.low + rng.random((FRESH_BATCH, len(box.names))) * np.where(
                box.integer, width + 1, width)
            x = np.where(box.integer, np.minimum(np.floor(x), box.high), x)
            rows = x[region.accept(x)]
            if len(rows) == 0:
                self.thin = True
        if self.thin:
            start = region.witness if self._chains is None else self._chains
            self._chains = walk_sampler(start, box, region.accept, k=WALK_CHAINS,
                                        steps=WALK_MOVES, rng=rng)[0]
            rows = self._chains
        states = [self._state_of(region.point(r)) for r in rows]
        self._pool = [s for s in states if not self._terminal(s)] or list(self._fallback)


@dataclass
class SeedTask:
    """What one seeded start is drawn from: a partition (or a k-step piece) and its states."""

    partition: int
    depth: int  # k of a k-step piece; 0 otherwise
    states: Sequence[tuple[float | int, ...]] | None  # fixed seeds, or None
    fresh: FreshStates | None = None

    def draw(self, rng: np.random.Generator) -> tuple[float | int, ...]:
        if self.fresh is not None:
            return self.fresh.draw(rng)
        assert self.states
        return self.states[int(rng.random() * len(self.states))]


class LearningProgress:
    """Rank-prioritised sampling by a score (absolute learning progress of success, or a moving
    average of the mean absolute TD error), with staleness (module docstring), over ``n``
    tasks."""

    def __init__(self, n: int, options: Mapping[str, Any]) -> None:
        self.fast_rate, self.slow_rate = float(options["fast"]), float(options["slow"])
        self.temperature, self.rho = float(options["temperature"]), float(options["staleness"])
        self.td_score = options.get("score", "success") == TD_ERROR
        self.fast = np.zeros(n)
        self.slow = np.zeros(n)
        #: the td-error score of each task, and whether an episode has set it
        self.td = np.zeros(n)
        self.td_set = np.zeros(n, dtype=bool)
        self.tried = np.zeros(n, dtype=bool)
        self.last = np.zeros(n, dtype=np.int64)
        self.draws = 0

    def scores(self) -> np.ndarray:
        return self.td if self.td_score else np.abs(self.fast - self.slow)

    def pick(self, eligible: np.ndarray, rng: np.random.Generator) -> int:
        self.draws += 1
        untried = eligible[~self.tried[eligible]]
        if len(untried):
            i = int(untried[int(rng.random() * len(untried))])
        else:
            scores = self.scores()[eligible]
            order = np.argsort(-scores, kind="stable")
            rank = np.empty(len(eligible))
            rank[order] = np.arange(1, len(eligible) + 1)
            h = rank ** (-1.0 / self.temperature)
            p = (1.0 - self.rho) * h / h.sum()
            stale = (self.draws - self.last[eligible]).astype(np.float64)
            p += self.rho * (stale / stale.sum() if stale.sum() > 0 else 1.0 / len(eligible))
            c = np.cumsum(p)
            i = int(eligible[min(int(np.searchsorted(c, rng.random() * c[-1], side="right")),
                                 len(eligible) - 1)])
        self.tried[i] = True
        self.last[i] = self.draws
        return i

    def observe(self, i: int, success: bool, td_error: float = math.nan) -> None:
        """One episode started from task ``i``: its success and (score ``td-error``) its mean
        absolute TD error (NaN: it made no update)."""
        if self.td_score:
            if math.isnan(td_error):
                return
            if self.td_set[i]:
                self.td[i] += self.fast_rate * (td_error - self.td[i])
            else:
                self.td[i], self.td_set[i] = td_error, True
            return
        s = float(success)
        self.fast[i] += self.fast_rate * (s - self.fast[i])
        self.slow[i] += self.slow_rate * (s - self.slow[i])


class Dynamics(Protocol):
    """A batched step (``symseed.agents.dynamics.VecDynamics``), for the reverse curriculum's
    random walks."""

    n_actions: int

    def step(self, states: np.ndarray, actions: np.ndarray, rng: np.random.Generator
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...


class ReverseCurriculum:
    """The black-box reverse curriculum (module docstring)."""

    def __init__(self, goals: Sequence[tuple[tuple[float | int, ...], int]], dynamics: Dynamics,
                 options: Mapping[str, Any],
                 terminal: Callable[[tuple[float | int, ...]], bool],
                 integer: Sequence[bool]) -> None:
        self.dynamics, self.options, self._terminal = dynamics, options, terminal
        self._integer = np.asarray(integer, dtype=bool)
        self.states: list[tuple[float | int, ...]] = [g for g, _ in goals]
        self.origin: list[int] = [pid for _, pid in goals]
        self.tries: list[int] = [0] * len(goals)
        self.wins: list[int] = [0] * len(goals)
        self.current: list[int] = list(range(len(goals)))
        self.generations = 0
        self._since = 0

    def draw(self, rng: np.random.Generator) -> tuple[tuple[float | int, ...], int, int]:
        if len(self.states) > len(self.current) and rng.random() < self.options["replay"]:
            i = int(rng.random() * len(self.states))
        else:
            i = self.current[int(rng.random() * len(self.current))]
        return self.states[i], self.origin[i], i

    def observe(self, i: int, success: bool, rng: np.random.Generator) -> None:
        self.tries[i] += 1
        self.wins[i] += bool(success)
        self._since += 1
        if self._since >= self.options["period"]:
            self._since = 0
            self._generate(rng)

    def _generate(self, rng: np.random.Generator) -> None:
        lo, hi = self.options["r_min"], self.options["r_max"]
        good = [i for i in self.current
                if self.tries[i] and lo <= self.wins[i] / self.tries[i] <= hi] or self.current
        n, steps = int(self.options["new_starts"]), int(self.options["walk_steps"])
        roots = np.array([good[int(u * len(good))] for u in rng.random(n)])
        x = np.array([self.states[i] for i in roots], dtype=np.float64)
        alive = np.ones(n, dtype=bool)
        visited: list[tuple[np.ndarray, np.ndarray]] = []
        for _ in range(steps):
            a = rng.integers(self.dynamics.n_actions, size=int(alive.sum()))
            nxt, _, term, _ = self.dynamics.step(x[alive], a, rng)
            idx = np.flatnonzero(alive)
            x[idx] = nxt
            alive[idx[term]] = False
            keep = idx[~term]
            visited.append((x[keep].copy(), roots[keep]))
            if not alive.any():
                break
        pool = np.concatenate([v for v, _ in visited]) if visited else np.empty((0, x.shape[1]))
        pool_roots = np.concatenate([r for _, r in visited]) if visited else np.empty(0, int)
        fresh: list[int] = []
        if len(pool):
            for j in rng.choice(len(pool), size=min(n, len(pool)), replace=False):
                st = tuple(int(v) if self._integer[d] else float(v)
                           for d, v in enumerate(pool[j]))
                if self._terminal(st):
                    continue
                fresh.append(len(self.states))
                self.states.append(st)
                self.origin.append(self.origin[int(pool_roots[j])])
                self.tries.append(0)
                self.wins.append(0)
        if fresh:
            self.current = fresh
            self.generations += 1


class SeededStarts:
    """The seeded draws of a strategy other than plain ``symseed`` with uniform choice:
    :meth:`draw` gives ``(state, partition id, task)``, :meth:`observe` takes the success of
    the episodes started from tasks."""

    def __init__(self, strategy: Strategy, seeds: SeedSet, names: Sequence[str],
                 integer: Sequence[bool], terminal: Callable[[tuple[float | int, ...]], bool],
                 dynamics: Dynamics | None = None) -> None:
        self.strategy = strategy
        self._terminal = terminal
        self._rc: ReverseCurriculum | None = None
        self._rng_observe = np.random.default_rng(0)  # replaced by the first draw's

        def state_of(values: Mapping[str, Any]) -> tuple[float | int, ...]:
            return tuple(int(values[n]) if integer[i] else float(values[n])
                         for i, n in enumerate(names))

        self.tasks: list[SeedTask] = []
        if strategy.states == "fresh":
            self._fresh_tasks(seeds.partitioning, seeds, state_of)
        elif strategy.states == "k-step":
            self._kstep_tasks(seeds, state_of)
        elif strategy.states == REVERSE_CURRICULUM:
            if dynamics is None:
                raise UsageError("strategy reverse-curriculum walks the environment's "
                                 "dynamics: give its start distribution (or SymSeedReset) "
                                 "dynamics=")
            goals = [(state_of(x.state), x.partition) for x in seeds.seeds if x.k == 1]
            goals = [g for g in goals if not terminal(g[0])]
            if not goals:
                raise UsageError("strategy reverse-curriculum needs goal states: a k-step seed "
                                 "file (symseed seeds --horizon K) with seeds at k = 1")
            self._rc = ReverseCurriculum(goals, dynamics, strategy.options, terminal, integer)
            self.tasks = [SeedTask(pid, 0, None) for pid in sorted({p for _, p in goals})]
        else:
            for pid in seeds.partition_ids:
                states = [s for s in (state_of(x.state) for x in seeds.seeds_of(pid))
                          if not terminal(s)]
                if states:
                    self.tasks.append(SeedTask(pid, 0, states))
        n = len(self.tasks)
        self.depths = np.array([t.depth for t in self.tasks], dtype=np.int64)
        self.max_depth = int(self.depths.max()) if n else 0
        opts = strategy.options
        expanding = strategy.states == "k-step" and opts["schedule"] == "expand"
        #: the depths that have seeds, shallowest first: ``expand`` opens them in groups
        self.present: list[int] = sorted(set(self.depths.tolist()))
        self._expanding = expanding
        self._stage = 1
        self.depth = self._stage_depth() if expanding else self.max_depth
        self._window: deque[bool] = deque(maxlen=int(opts.get("window", 1)))
        #: (episodes observed, depth) each time the open depth grew
        self.expansions: list[tuple[int, int]] = []
        self.observed = 0
        self._lp = LearningProgress(n, opts) if strategy.learning_progress else None
        self._by_depth = {d: np.flatnonzero(self.depths == d) for d in sorted(set(self.depths.tolist()))}
        self._eligible = self._open()

    def _fresh_tasks(self, part: Partitioning, seeds: SeedSet,
                     state_of: Callable[[Mapping[str, Any]], tuple[float | int, ...]]) -> None:
        by_id = {p.id: p for p in part.partitions}
        for pid in seeds.partition_ids:
            fallback = [s for s in (state_of(x.state) for x in seeds.seeds_of(pid))
                        if not self._terminal(s)]
            if not fallback:
                continue  # as for the paper's seeds: a partition of terminal states only
            fresh = FreshStates(region_of(part, by_id[pid]), state_of, self._terminal, fallback)
            self.tasks.append(SeedTask(pid, 0, None, fresh))

    def _kstep_tasks(self, seeds: SeedSet,
                     state_of: Callable[[Mapping[str, Any]], tuple[float | int, ...]]) -> None:
        pieces: dict[tuple[int, ...], list[tuple[float | int, ...]]] = {}
        depth: dict[tuple[int, ...], int] = {}
        for s in seeds.seeds:
            if s.k is None or s.path is None:
                raise UsageError("strategy k-step needs a k-step seed file (symseed seeds "
                                 f"--horizon K); seed of partition {s.partition} has no k")
            st = state_of(s.state)
            if self._terminal(st):
                continue
            pieces.setdefault(tuple(s.path), []).append(st)
            depth[tuple(s.path)] = int(s.k)
        for path in sorted(pieces, key=lambda p: (depth[p], p)):
            self.tasks.append(SeedTask(path[0], depth[path], pieces[path]))

    def _open(self) -> np.ndarray:
        return np.flatnonzero(self.depths <= self.depth) if self.strategy.states == "k-step" \
            else np.arange(len(self.tasks))

    @property
    def partitions(self) -> tuple[int, ...]:
        return tuple(sorted({t.partition for t in self.tasks}))

    def draw(self, rng: np.random.Generator) -> tuple[tuple[float | int, ...], int, int]:
        if self._rc is not None:
            self._rng_observe = rng  # the run's generator: walks are reproducible
            return self._rc.draw(rng)
        if self._lp is not None:
            i = self._lp.pick(self._eligible, rng)
        elif self.strategy.states == "k-step":
            open_depths = [d for d in self._by_depth if d <= self.depth]
            group = self._by_depth[open_depths[int(rng.random() * len(open_depths))]]
            i = int(group[int(rng.random() * len(group))])
        else:
            i = int(rng.random() * len(self.tasks))
        task = self.tasks[i]
        return task.draw(rng), task.partition, i

    def observe(self, tasks: np.ndarray, successes: np.ndarray,
                td_errors: np.ndarray | None = None) -> None:
        """The success of episodes started from ``tasks`` (-1: a start of the base, ignored),
        in the order they ended, and (needed by ``score: td-error``) each one's mean absolute
        TD error (NaN: it made no update)."""
        if td_errors is None:
            if self.strategy.needs_td:
                raise UsageError(f"strategy {self.strategy.name!r} with score 'td-error' needs "
                                 "each episode's TD error: observe(tasks, successes, td_errors)"
                                 " (q-learning, cat-rl and SB3's dqn report them); or use "
                                 "score 'success'")
            td = [math.nan] * len(np.asarray(tasks))
        else:
            td = np.asarray(td_errors, dtype=np.float64).tolist()
        for i, ok, err in zip(np.asarray(tasks).tolist(), np.asarray(successes).tolist(), td):
            if i < 0:
                continue
            self.observed += 1
            if self._rc is not None:
                self._rc.observe(i, bool(ok), self._rng_observe)
                continue
            if self._lp is not None:
                self._lp.observe(i, bool(ok), err)
            if self._expanding and self.depth < self.max_depth \
                    and self.tasks[i].depth in self._newest():
                self._window.append(bool(ok))
                w = self._window
                if len(w) == w.maxlen and sum(w) >= self.strategy.options["expand_at"] * len(w):
                    self._stage += 1
                    self.depth = self._stage_depth()
                    self._window.clear()
                    self.expansions.append((self.observed, self.depth))
                    self._eligible = self._open()

    def _stage_depth(self) -> int:
        """The deepest depth open at the current stage: the first ``stage x expand_by`` depths
        that have seeds (none: 0)."""
        if not self.present:
            return 0
        by = int(self.strategy.options["expand_by"])
        return self.present[min(self._stage * by, len(self.present)) - 1]

    def _newest(self) -> list[int]:
        """The depths the last expansion opened (at the start: the first group), whose
        episodes the window counts."""
        by = int(self.strategy.options["expand_by"])
        end = min(self._stage * by, len(self.present))
        return self.present[(self._stage - 1) * by:end]

    def stats(self) -> dict[str, Any]:
        """What the strategy did, for the run's record."""
        out: dict[str, Any] = {"strategy": self.strategy.name, "tasks": len(self.tasks),
                               "observed": self.observed}
        if self.strategy.states == "k-step":
            out["depth"] = self.depth
            out["max_depth"] = self.max_depth
            out["expansions"] = [list(e) for e in self.expansions]
        if self.strategy.states == "fresh":
            out["thin_partitions"] = sum(bool(t.fresh and t.fresh.thin) for t in self.tasks)
        if self._lp is not None and self._lp.td_score:
            out["td_scored"] = int(self._lp.td_set.sum())  # tasks an episode's TD error scored
        if self._rc is not None:
            out["generations"] = self._rc.generations
            out["tasks"] = len(self._rc.states)
        return out
