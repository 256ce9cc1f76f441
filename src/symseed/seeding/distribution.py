"""The initial-state distribution: a mixture of SymSeed seeds and a base distribution at ratio
``p_seed``.

With probability ``p_seed`` a partition is drawn uniformly among those with a usable seed, then
one of its seeds uniformly; otherwise the state comes from the *base* (:data:`BASES`):

* ``uniform``: uniformly over the environment's finite bounds (:func:`symseed.envs.state_spec`;
  integers uniformly on their lattice), the paper's baseline;
* ``standard``: the environment's own ``reset()``, the start distribution users train from.

``p_seed = 0`` is the base alone, ``p_seed = 1`` SymSeed alone.

Terminal states (:func:`symseed.envs.is_terminal`, documented per environment: e.g. Safari
Car's summit p >= 2.4, Braking Car's v = 0 or p >= 10) never start an episode: a uniform draw
that is terminal is redrawn, and terminal seeds are set aside when the distribution is built
(so redrawing them is never needed); a partition whose seeds are all terminal is not drawn
(:attr:`StartDistribution.excluded`), and the others keep probability 1/N each.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from symseed.envs import StateSpec, is_terminal, state_spec, terminal_test
from symseed.errors import UsageError
from symseed.seeding.ratio import RatioBandit
from symseed.seeding.seedset import SeedSet
from symseed.seeding.strategies import (
    DEFAULT as DEFAULT_STRATEGY,
    Dynamics,
    SeededStarts,
    parse_strategy,
)

#: uniform draws before giving up on finding a non-terminal state
MAX_REDRAWS = 10_000
#: the base distributions of a mixture (module docstring)
BASES: tuple[str, ...] = ("uniform", "standard")
#: the source of a start drawn from the ``standard`` base (``info["symseed"]``)
STANDARD = "standard"


def check_base(base: Any) -> str:
    if base not in BASES:
        raise UsageError(f"base must be one of {', '.join(BASES)} (uniform: over the state "
                         f"bounds; standard: the environment's own reset()), got {base!r}")
    return str(base)


def base_acts(p_seed: float, strategy: str = DEFAULT_STRATEGY) -> bool:
    """Whether a start distribution of this ratio and strategy ever draws from its base. At
    ``p_seed = 1`` with a fixed ratio (no ``+bandit``) every start is a seed and the draws take
    the same random numbers whatever the base is, so two runs that differ only in ``base``
    give the same results (a sweep writes the second from the first:
    :func:`symseed.experiments.records.derived_record`)."""
    return float(p_seed) < 1.0 or parse_strategy(strategy).bandit


def check_p_seed(p_seed: Any) -> float:
    if isinstance(p_seed, bool) or not isinstance(p_seed, (int, float, np.floating, np.integer)):
        raise UsageError(f"p_seed must be a number in [0, 1], got {p_seed!r}")
    p = float(p_seed)
    if not (0.0 <= p <= 1.0) or math.isnan(p):
        raise UsageError(f"p_seed must be in [0, 1] (0: uniform only, 1: seeds only), got {p_seed!r}")
    return p


def uniform_state(spec: StateSpec, rng: np.random.Generator) -> tuple[float | int, ...]:
    """One state drawn uniformly over ``spec``'s bounds (integers uniformly on their lattice).

    One ``rng.random(d)`` draw: real ``x = lo + U (hi - lo)``, integer ``lo + floor(U (hi - lo + 1))``.
    """
    u = rng.random(len(spec.names))
    out: list[float | int] = []
    for x, lo, hi, is_int in zip(u.tolist(), spec.low, spec.high, spec.integer):
        if is_int:
            out.append(min(int(lo) + math.floor(x * (hi - lo + 1)), int(hi)))
        else:
            out.append(lo + x * (hi - lo))
    return tuple(out)


class StartDistribution:
    """Draws start states of ``env_id``: seeds with probability ``p_seed``, else from ``base``.

    ``standard``: draws one start of the environment's own ``reset()`` from a generator; without
    it a ``standard`` base draw is ``None``, which tells the caller (``SymSeedReset``) to let the
    environment reset itself.
    """

    def __init__(self, env_id: str, seeds: SeedSet | None, p_seed: float,
                 base: str = "uniform",
                 standard: Callable[[np.random.Generator], tuple[float | int, ...]] | None
                 = None, strategy: str = DEFAULT_STRATEGY,
                 strategy_options: Mapping[str, Any] | None = None,
                 dynamics: Dynamics | None = None) -> None:
        self.env_id = env_id
        self.base = check_base(base)
        self.strategy = parse_strategy(strategy, strategy_options)
        self._standard = standard
        self.spec = state_spec(env_id)
        self._p = check_p_seed(p_seed)
        self.seeds = seeds.validate(env_id) if seeds is not None else None
        names = self.spec.names
        self._pids: list[int] = []
        self._states: list[list[tuple[float | int, ...]]] = []
        self.excluded: tuple[int, ...] = ()
        excluded = []
        if self.seeds is not None:
            for pid in self.seeds.partition_ids:
                states = []
                for s in self.seeds.seeds_of(pid):
                    st = tuple(int(s.state[n]) if self.spec.integer[i] else float(s.state[n])
                               for i, n in enumerate(names))
                    if not is_terminal(env_id, st):
                        states.append(st)
                if states:
                    self._pids.append(pid)
                    self._states.append(states)
                else:
                    excluded.append(pid)
            self.excluded = tuple(excluded)
        #: the seeded draws of a strategy other than the paper's (None: the paper's)
        self.seeded: SeededStarts | None = None
        #: the bandit over the ratio of a ``+bandit`` strategy (None: the ratio is p_seed)
        self.bandit = RatioBandit(self._p, self.strategy.options) if self.strategy.bandit \
            else None
        if self.seeds is not None and (self.strategy.states != DEFAULT_STRATEGY
                                       or self.strategy.learning_progress):
            self.seeded = SeededStarts(self.strategy, self.seeds, names, self.spec.integer,
                                       terminal_test(env_id), dynamics)
            self._pids = list(self.seeded.partitions)
        self._n = len(self._pids)
        self._d = len(names)
        self._low = list(self.spec.low)
        self._width = [hi - lo for lo, hi in zip(self.spec.low, self.spec.high)]
        self._all_real = not any(self.spec.integer)
        self._terminal = terminal_test(env_id)
        self._check()

    def _check(self) -> None:
        if self._p > 0 and self.seeds is None:
            raise UsageError(f"p_seed = {self._p} needs seeds: pass a SeedSet (e.g. "
                             f"symseed.seeding.seeds_for_env({self.env_id!r})) or p_seed=0")
        if self._p > 0 and not self._pids:
            raise UsageError(f"every seed of {self.env_id!r} is a terminal state: nothing to "
                             "start from (use p_seed=0)")

    @property
    def p_seed(self) -> float:
        return self._p

    @p_seed.setter
    def p_seed(self, value: float) -> None:
        old, self._p = self._p, check_p_seed(value)
        try:
            self._check()
        except UsageError:
            self._p = old
            raise
        if self.bandit is not None:
            self.bandit.p = self._p

    @property
    def partitions(self) -> tuple[int, ...]:
        """The partition ids seeds are drawn from (each with probability p_seed / N)."""
        return tuple(self._pids)

    def sample(self, rng: np.random.Generator) -> tuple[tuple[float | int, ...] | None, int | str]:
        """A start state and where it came from: a partition id, ``"uniform"`` or
        ``"standard"`` (the state is None for a ``standard`` draw without a ``standard``
        sampler: the environment's own reset gives it)."""
        state, source, _ = self.sample_task(rng)
        return state, source

    @property
    def adaptive(self) -> bool:
        """Whether the draws depend on the episodes' outcomes (:meth:`observe`)."""
        return self.bandit is not None or (self.seeded is not None and self.strategy.adaptive)

    @property
    def needs_td(self) -> bool:
        """Whether :meth:`observe` needs each episode's mean absolute TD error (strategy option
        ``score: td-error``)."""
        return self.seeded is not None and self.strategy.needs_td

    def observe(self, tasks: np.ndarray, successes: np.ndarray,
                td_errors: np.ndarray | None = None) -> None:
        """The success of episodes started from these tasks of :meth:`sample_task` (-1: the
        base), in the order they ended, and each one's mean absolute TD error (needed with
        :attr:`needs_td`, else ignored); used by the adaptive strategies."""
        if self.seeded is not None:
            self.seeded.observe(tasks, successes, td_errors)
        if self.bandit is not None:
            self.bandit.observe(np.asarray(tasks) < 0, successes)

    def stats(self) -> dict[str, Any] | None:
        """What a strategy other than the paper's did (None for the paper's)."""
        if self.seeded is None and self.bandit is None:
            return None
        out = self.seeded.stats() if self.seeded is not None else {
            "strategy": self.strategy.name, "tasks": self._n}
        out["strategy"] = self.strategy.name
        if self.bandit is not None:
            out.update(self.bandit.stats())
        return out

    def sample_task(self, rng: np.random.Generator
                    ) -> tuple[tuple[float | int, ...] | None, int | str, int]:
        """:meth:`sample` and the task the state was drawn from (an index, -1 for the base)."""
        p = self._p if self.bandit is None else self.bandit.use(rng)
        if p > 0.0 and (p >= 1.0 or rng.random() < p):
            if self.seeded is not None:
                return self.seeded.draw(rng)
            # One uniform U in [0, 1) picks both: the partition j = floor(U N), then the seed
            # from the fractional part of U N, itself uniform on [0, 1) given j (to the 2^-53
            # resolution of U less log2 N bits). Generator.random is several times faster than
            # Generator.integers for one value, and this reset path is timed in the benchmark.
            un = rng.random() * self._n
            j = int(un)
            states = self._states[j]
            return states[int((un - j) * len(states))], self._pids[j], j
        if self.base == STANDARD:
            return (None if self._standard is None else self._standard(rng)), STANDARD, -1
        terminal = self._terminal
        for _ in range(MAX_REDRAWS):
            st = self._uniform(rng)
            if not terminal(st):
                return st, "uniform", -1
        raise UsageError(f"{MAX_REDRAWS} uniform states of {self.env_id!r} were all terminal")

    def _uniform(self, rng: np.random.Generator) -> tuple[float | int, ...]:
        u = rng.random(self._d).tolist()
        if self._all_real:
            return tuple([lo + x * w for x, lo, w in zip(u, self._low, self._width)])
        return tuple([min(lo + int(x * (w + 1)), lo + w) if is_int else lo + x * w
                      for x, lo, w, is_int in zip(u, self._low, self._width, self.spec.integer)])
