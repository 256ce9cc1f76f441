"""``SymSeedReset``: every reset of an environment starts from the SymSeed mixture."""

from __future__ import annotations

import os
from typing import Any, cast

import gymnasium as gym

from symseed.envs import SymseedEnv, adapter_for, set_state
from symseed.errors import UsageError
from symseed.seeding.distribution import StartDistribution
from symseed.seeding.seedset import SeedSet
from symseed.seeding.strategies import Dynamics

#: ``info["symseed"]`` of a reset whose state was given with ``options={"state": ...}``
GIVEN = "given"
#: the info key of the task a reset drew from (what ``distribution.observe`` takes)
TASK = "symseed_task"


class PartitionId(int):
    """The partition id in ``info["symseed"]``: an ``int`` that Gymnasium's vector envs batch
    into an object array, so one env's ``"uniform"`` fits beside another's id (an exact ``int``
    makes an integer array, and the next string fails to go in)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return int.__repr__(self)


def _info_source(source: Any) -> Any:
    return PartitionId(source) if isinstance(source, int) else source


def env_id_of(env: gym.Env) -> str:
    """The id whose bounds apply to ``env``: its registration, or its class's."""
    spec = getattr(env, "spec", None)
    if spec is not None and getattr(spec, "id", None):
        return str(spec.id)
    unwrapped = env.unwrapped
    if isinstance(unwrapped, SymseedEnv):
        return f"symseed/{unwrapped.ENV_NAME}"
    return adapter_for(env).env_id


class SymSeedReset(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Start every episode from a seed (probability ``p_seed``) or from ``base``: a uniform
    state over the bounds (``"uniform"``, the paper's baseline) or the environment's own reset
    (``"standard"``).

    Every reset is drawn, automatic ones inside vector environments included (they pass no
    options): ``StartDistribution(env_id, seeds, p_seed).sample(env.np_random)``, so
    ``reset(seed=...)`` is reproducible. ``reset(options={"state": s})`` still starts from
    ``s``. ``info["symseed"]`` is the partition id of the seed, ``"uniform"``, ``"standard"``,
    or ``"given"`` (a state from the options). ``p_seed`` can be changed at any time (vector envs:
    ``set_attr("p_seed", x)`` or ``env_method("set_p_seed", x)``).

    ``seeds``: a :class:`SeedSet` (validated against the environment), the path of a
    ``symseed.seeds/1`` file, or None with ``p_seed=0`` (the uniform baseline).
    ``strategy`` (and ``strategy_options``): how seeded starts are drawn
    (:mod:`symseed.seeding.strategies`); the adaptive ones learn from
    ``self.distribution.observe(tasks, successes)``, which this wrapper does not call (it does
    not see episodes end): give them the outcomes, with each episode's task from its reset's
    ``info["symseed_task"]`` (-1: a start of the base or a given state), or use a non-adaptive
    strategy. ``dynamics``: the step the reverse curriculum's random walks take (its own copy).
    """

    def __init__(self, env: gym.Env, seeds: SeedSet | str | os.PathLike[str] | None = None,
                 p_seed: float = 1.0, env_id: str | None = None,
                 base: str = "uniform", strategy: str = "symseed",
                 strategy_options: dict[str, Any] | None = None,
                 dynamics: Dynamics | None = None) -> None:
        # not deep-copied: a seed set of a few thousand seeds took a second to copy
        gym.utils.RecordConstructorArgs.__init__(self, _disable_deepcopy=True, seeds=seeds,
                                                 p_seed=p_seed, env_id=env_id,
                                                 base=base, strategy=strategy,
                                                 strategy_options=strategy_options)
        gym.Wrapper.__init__(self, env)
        if isinstance(seeds, (str, os.PathLike)):
            seeds = SeedSet.load(seeds)
        elif seeds is not None and not isinstance(seeds, SeedSet):
            raise UsageError(f"seeds must be a SeedSet, a seed file path or None, got "
                             f"{type(seeds).__name__}")
        self.env_id = env_id or env_id_of(env)
        self.distribution = StartDistribution(self.env_id, seeds, p_seed, base=base,
                                              strategy=strategy, strategy_options=strategy_options,
                                              dynamics=dynamics)
        self._unwrapped = env.unwrapped
        self._native = isinstance(self._unwrapped, SymseedEnv)
        self._adapter = None if self._native else adapter_for(env)
        self._sample = self.distribution.sample_task
        self._source: Any = None
        self._task = -1

    @property
    def p_seed(self) -> float:
        return self.distribution.p_seed

    @p_seed.setter
    def p_seed(self, value: float) -> None:
        self.distribution.p_seed = value

    def set_p_seed(self, value: float) -> float:
        """Set ``p_seed`` (for ``env_method``); returns the new value."""
        self.distribution.p_seed = value
        return self.distribution.p_seed

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        if options and options.get("state") is not None:
            if self._native:
                obs, info = self.env.reset(seed=seed, options=options)
            else:
                rest = {k: v for k, v in options.items() if k != "state"}
                obs, info = self.env.reset(seed=seed, options=rest or None)
                obs = set_state(self.env, options["state"])
                if self._adapter is not None:
                    info = self._adapter.reset_info(self.env, info)
            info["symseed"] = GIVEN
            info[TASK] = -1
            return obs, info
        unwrapped = self._unwrapped
        if self._adapter is None:  # a symseed environment (no adapter is made for one)
            native = cast(SymseedEnv, unwrapped)
            # the environment's own reset seeds np_random, then draws the start state through
            # the hook (seeds are validated once, when the distribution is built)
            native.start_sampler = self._draw
            try:
                obs, info = self.env.reset(seed=seed, options=options)
            finally:
                native.start_sampler = None
            info["symseed"] = _info_source(self._source)
            info[TASK] = self._task
            return obs, info
        if seed is not None:
            gym.Env.reset(unwrapped, seed=seed)  # seeds np_random, as the env's own reset would
        state, source, task = self._sample(unwrapped.np_random)
        obs, info = self.env.reset(options=options)
        if state is not None:  # None: a draw of the standard base, the reset's own start
            obs = self._adapter.set_state(self.env, state)
            info = self._adapter.reset_info(self.env, info)
        info["symseed"] = _info_source(source)
        info[TASK] = task
        return obs, info

    def _draw(self, rng: Any) -> Any:
        state, self._source, self._task = self._sample(rng)
        return state  # None (the standard base): the environment's own start distribution
