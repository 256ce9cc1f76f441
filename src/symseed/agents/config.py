"""The configuration of one training run, and its defaults from the package's YAML files.

A :class:`RunConfig` says everything a run depends on: the environment, the algorithm, the
mixing ratio ``p_seed``, the budget (environment steps or episodes), the run seed, the
evaluation schedule, the algorithm's hyperparameters and how the seed set is made. ``run(config)``
is a pure function of it.

Hyperparameters come from ``symseed/agents/configs/<algo>.yaml`` (rl-zoo3 style: one section per
environment id, plus ``defaults``; every value says where it comes from in a comment), merged
under the ``hyperparams`` given by the user. :func:`default_config` builds a config from them.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import numbers
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any, Literal

import yaml

from symseed.errors import UsageError
from symseed.io import load_yaml
from symseed.seeding.distribution import check_base
from symseed.seeding.make import check_noise
from symseed.seeding.strategies import DEFAULT as DEFAULT_STRATEGY, parse_strategy

#: the algorithm names of ``symseed train --algo``
ALGOS: tuple[str, ...] = ("q-learning", "cat-rl", "dqn", "ppo", "a2c", "sac", "td3")
#: the algorithms that need the ``[rl]`` extra (Stable-Baselines3 and torch)
SB3_ALGOS: tuple[str, ...] = ("dqn", "ppo", "a2c", "sac", "td3")
#: the learners (algorithm, impl) that report each episode's TD errors (strategy option
#: ``score: td-error``)
TD_LEARNERS: tuple[tuple[str, str], ...] = (("q-learning", "numpy"), ("cat-rl", "numpy"),
                                            ("dqn", "sb3"))
#: algorithms for a Discrete action space, and those for a Box one
DISCRETE_ALGOS: tuple[str, ...] = ("q-learning", "cat-rl", "dqn", "ppo", "a2c")
CONTINUOUS_ALGOS: tuple[str, ...] = ("ppo", "a2c", "sac", "td3")

#: The (environment, algorithm) pairs of the paper's Fig. 6 and 8 (Q-learning, DQN, PPO,
#: A3C -> A2C, SAC, TD3 and CAT-RL on Safari Car, Braking Car, Cart Pole, Pendulum and Office
#: World 1-3). The paper does not list which algorithm ran on which environment; our rule:
#: every discrete-action algorithm (Q-learning, CAT-RL, DQN, PPO, A2C) on the discrete-action
#: environments Safari Car, Braking Car and Cart Pole; the tabular learners only (Q-learning,
#: CAT-RL) on the three Office Worlds (the paper, RQ3: "approximate methods do not naturally
#: apply" there); the continuous-action algorithms SAC and TD3, and PPO and A2C, on the
#: continuous-action environments BrakingCarContinuous-v0, Pendulum-v1 and
#: MountainCarContinuous-v0 (the paper's Pendulum, plus the continuous Braking Car for SAC and
#: TD3 and Mountain Car, the model of Safari Car, with a continuous action).
PAPER_PAIRS: tuple[tuple[str, str], ...] = (
    *(
        (env, algo)
        for env in ("symseed/SafariCar-v0", "symseed/BrakingCar-v0", "CartPole-v1")
        for algo in ("q-learning", "cat-rl", "dqn", "ppo", "a2c")
    ),
    *(
        (env, algo)
        for env in ("symseed/OfficeWorld1-v0", "symseed/OfficeWorld2-v0", "symseed/OfficeWorld3-v0")
        for algo in ("q-learning", "cat-rl")
    ),
    *(
        (env, algo)
        for env in ("symseed/BrakingCarContinuous-v0", "Pendulum-v1", "MountainCarContinuous-v0")
        for algo in ("ppo", "a2c", "sac", "td3")
    ),
)

EvalUnit = Literal["episodes", "steps"]

#: implementations of the learners (``RunConfig.impl``): ``numpy`` (the tabular learners),
#: ``sb3`` (Stable-Baselines3, the deep algorithms' default) and ``jax`` (batched JAX learners
#: of the deep algorithms on the JAX ports of the environments)
IMPLS: tuple[str, ...] = ("numpy", "sb3", "jax")


def default_impl(algo: str) -> str:
    """The implementation a run of ``algo`` uses unless it names one."""
    return "sb3" if algo in SB3_ALGOS else "numpy"


def impls_of(algo: str) -> tuple[str, ...]:
    """The implementations ``algo`` has."""
    return ("sb3", "jax") if algo in SB3_ALGOS else ("numpy",)


@dataclass(frozen=True)
class RunConfig:
    """One training run. Exactly one of ``budget_steps`` and ``episodes`` is set.

    Fields:
        env_id: a symseed id (``symseed/SafariCar-v0``), a classic-control id (``CartPole-v1``)
            or a toy-text id (``FrozenLake8x8-v1``): :data:`symseed.envs.KNOWN_IDS`.
        algo: one of :data:`ALGOS`.
        p_seed: probability that an episode starts from a seed (else from ``base``); 0 is the
            base alone, 1 is pure SymSeed.
        base: where the other episodes start (:data:`BASES`): ``uniform`` over the state bounds
            (the paper's baseline) or ``standard``, the environment's own ``reset()``.
        impl: the learner's implementation (:data:`IMPLS`); None: :func:`default_impl`.
        budget_steps: the training budget in environment steps, or None.
        episodes: the training budget in episodes (the paper's budgets), or None.
        seed: the run seed (learner, exploration, start states, environment noise).
        eval_every: evaluate the greedy policy every this many ``eval_unit`` (0: only at the end).
        eval_unit: "episodes" (the paper: every 100 training episodes) or "steps".
        eval_episodes: episodes of the "standard" evaluation protocol (the env's own reset from
            fixed evaluation seeds); the "paper10" protocol always uses its 10 fixed states.
        hyperparams: the algorithm's hyperparameters, over the package YAML defaults.
        env_kwargs: keyword arguments of the environment (e.g. Office World's ``slip``).
        k, method, noise, seeds_seed, partition_options: how the seed set is made
            (``symseed.seeding.seeds_for_env(env_id, k=, method=, noise=, seed=seeds_seed,
            **partition_options)``), unless ``seeds_file`` names a ``symseed.seeds/1`` file.
        strategy, strategy_options: how the seeded share of the episodes draws its starts
            (:mod:`symseed.seeding.strategies`): ``symseed`` (the paper's), ``fresh``,
            ``k-step`` (needs a k-step ``seeds_file``), ``learning-progress`` and their
            combinations; the tabular learners and the SB3 ones (each reports every episode
            as it ends), not the JAX learners (they draw their starts inside the compiled
            step).
            With ``p_seed = 0`` no seed is drawn: the strategy is then ``symseed`` with no
            options, whatever is given. Both are left out of :meth:`to_dict` at their defaults,
            so the plain form of a config (and the records made before they existed) stays.
    """

    env_id: str
    algo: str
    p_seed: float = 0.0
    base: str = "uniform"
    impl: str | None = None
    budget_steps: int | None = None
    episodes: int | None = None
    seed: int = 0
    eval_every: int = 100
    eval_unit: EvalUnit = "episodes"
    eval_episodes: int = 10
    hyperparams: dict[str, Any] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    k: int = 20
    method: str = "noise"
    noise: float | None = None
    seeds_seed: int = 0
    partition_options: dict[str, Any] = field(default_factory=dict)
    seeds_file: str | None = None
    strategy: str = DEFAULT_STRATEGY
    strategy_options: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.impl is None and self.algo in ALGOS:
            object.__setattr__(self, "impl", default_impl(self.algo))
        if isinstance(self.p_seed, numbers.Real) and self.p_seed == 0:
            parse_strategy(self.strategy, self.strategy_options)  # a typo is refused at 0% too
            object.__setattr__(self, "strategy", DEFAULT_STRATEGY)
            object.__setattr__(self, "strategy_options", {})
        self.validate()

    # -- checks ---------------------------------------------------------------------------
    def validate(self) -> None:
        """Raise :class:`UsageError` naming the first bad field and how to fix it."""
        if self.algo not in ALGOS:
            raise UsageError(f"unknown algorithm {self.algo!r}; choose one of {', '.join(ALGOS)}")
        if not isinstance(self.env_id, str) or not self.env_id:
            raise UsageError(f"env_id must be an environment id, got {self.env_id!r}")
        p = self.p_seed
        if isinstance(p, bool) or not isinstance(p, numbers.Real) or not (0.0 <= p <= 1.0):
            raise UsageError(f"p_seed must be a probability in [0, 1], got {p!r}")
        check_base(self.base)
        if self.impl not in impls_of(self.algo):
            raise UsageError(f"{self.algo} has no {self.impl!r} implementation; choose one of "
                             f"{', '.join(impls_of(self.algo))}")
        if (self.budget_steps is None) == (self.episodes is None):
            raise UsageError(
                "give exactly one budget: `budget_steps` or `episodes`, "
                f"got budget_steps={self.budget_steps!r}, episodes={self.episodes!r}",
                param=("budget_steps", "episodes"))
        for name in ("budget_steps", "episodes"):
            v = getattr(self, name)
            if v is not None and (_not_int(v) or v <= 0):
                raise UsageError(f"{name} must be a positive integer, got {v!r}")
        for name in ("seed", "seeds_seed"):
            if _not_int(getattr(self, name)) or getattr(self, name) < 0:
                raise UsageError(f"{name} must be a whole number >= 0, got {getattr(self, name)!r}")
        if self.seed > MAX_SEED:  # numpy's global seed, torch's, SB3's and JAX's keys
            raise UsageError(f"seed must be at most {MAX_SEED:,} (2**32 - 1: the learners' "
                             f"random generators take no more), got {self.seed!r}")
        if _not_int(self.eval_every) or self.eval_every < 0:
            raise UsageError(f"eval_every must be an integer >= 0, got {self.eval_every!r}")
        if self.eval_unit not in ("episodes", "steps"):
            raise UsageError(f"eval_unit must be 'episodes' or 'steps', got {self.eval_unit!r}")
        if _not_int(self.eval_episodes) or not 0 < self.eval_episodes <= MAX_EVAL_EPISODES:
            raise UsageError(f"eval_episodes must be a whole number in 1..{MAX_EVAL_EPISODES:,} "
                             f"(the standard protocol's episodes at every evaluation point), got "
                             f"{self.eval_episodes!r}")
        if _not_int(self.k) or self.k <= 0:
            raise UsageError(f"k (seeds per partition) must be a positive integer, got {self.k!r}")
        if self.noise is not None:
            check_noise(self.noise)
        if self.seeds_file is not None and (not isinstance(self.seeds_file, str)
                                            or not self.seeds_file):
            raise UsageError(f"seeds_file must be the path of a seed file or None, got "
                             f"{self.seeds_file!r}")
        for name in ("hyperparams", "env_kwargs", "partition_options", "strategy_options"):
            if not isinstance(getattr(self, name), dict):
                raise UsageError(f"{name} must be a mapping, got {getattr(self, name)!r}")
            check_plain(getattr(self, name), name)
        _check_partition_options(self.partition_options)
        strategy = parse_strategy(self.strategy, self.strategy_options)
        if strategy.needs_td and (self.algo, self.impl) not in TD_LEARNERS:
            raise UsageError(f"strategy option score 'td-error' needs each episode's TD "
                             f"errors, which only q-learning, cat-rl and dqn (impl sb3) report; "
                             f"{self.algo} (impl {self.impl}) does not: use score 'success' "
                             "(the default) or one of those learners")
        if self.strategy != DEFAULT_STRATEGY and self.impl == "jax":
            raise UsageError(f"strategy {self.strategy!r} needs a learner that reports each "
                             f"episode as it ends (tabular, or impl sb3); {self.algo} with impl "
                             "jax draws its starts inside the compiled step: use strategy symseed")
        if self.strategy.startswith(("k-step", "reverse-curriculum")) and self.seeds_file is None:
            raise UsageError(f"strategy {self.strategy!r} needs seeds_file: a k-step seed file "
                             "(symseed seeds --env ID --horizon K --json FILE)")

    # -- plain data -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        for name, default in LATER_FIELDS.items():
            if d[name] == default:
                del d[name]
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        if not isinstance(data, dict):
            raise UsageError(f"a run config must be a mapping, got {type(data).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise UsageError(
                f"unknown run config key {unknown[0]!r}; known keys: {', '.join(sorted(known))}"
            )
        for required in ("env_id", "algo"):
            if required not in data:
                raise UsageError(f"run config is missing {required!r}")
        return cls(**data)

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    @classmethod
    def from_yaml(cls, text: str) -> RunConfig:
        try:
            data = load_yaml(text)
        except ValueError as e:
            raise UsageError(f"run config is not valid YAML: {e}") from None
        return cls.from_dict(data)

    def replace(self, **changes: Any) -> RunConfig:
        return dataclasses.replace(self, **changes)


#: most episodes of the standard evaluation protocol (its start states are held in memory and
#: replayed at every evaluation point)
MAX_EVAL_EPISODES = 100_000
#: the largest run seed: what numpy's global generator, torch, SB3 and JAX's keys take
MAX_SEED = 2**32 - 1
#: fields added after records were first written, left out of ``to_dict`` at these defaults
LATER_FIELDS: dict[str, Any] = {"strategy": DEFAULT_STRATEGY, "strategy_options": {}}


def _check_partition_options(options: dict[str, Any]) -> None:
    """UsageError unless ``options`` are fields of the engine's Options with values it takes
    (checked when the config is, not when the seed set is computed)."""
    from symseed.engine.spec import Options

    known = [f.name for f in dataclasses.fields(Options)]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise UsageError(f"partition_options: unknown option {unknown[0]!r}; known: "
                         f"{', '.join(known)}")
    try:
        Options(**options)
    except TypeError as e:  # a value of the wrong type ("x" < 1)
        raise UsageError(f"partition_options: a value has the wrong type ({e})") from None
    except UsageError as e:
        raise UsageError(f"partition_options: {e}") from None


def check_plain(value: object, where: str) -> None:
    """UsageError unless ``value`` is plain data a run's config.yaml and run.json can hold and
    give back unchanged: None, booleans, whole numbers, finite numbers, text, lists and mappings
    with text keys of such (``inf`` from ``1e400``, NaN, ``1j``, a set or a YAML date would
    pass training and fail the write at its end)."""
    if value is None or isinstance(value, (bool, str, numbers.Integral)):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise UsageError(f"{where} must be a finite number, got {value!r}")
        return
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            check_plain(v, f"{where}[{i}]")
        return
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                raise UsageError(f"{where} has the key {k!r}: keys must be text")
            check_plain(v, f"{where}.{k}")
        return
    raise UsageError(f"{where} must be plain data (a number, text, a list or a mapping), got "
                     f"{value!r} ({type(value).__name__})")


def _not_int(v: object) -> bool:
    return isinstance(v, bool) or not isinstance(v, numbers.Integral)


# -- package YAML defaults ----------------------------------------------------------------
#: keys of a YAML env section that set the run budget, not hyperparameters
_BUDGET_KEYS = ("n_timesteps", "episodes", "eval_every", "eval_unit")


@cache
def _algo_yaml(algo: str) -> dict[str, Any]:
    text = resources.files("symseed.agents").joinpath("configs", f"{algo}.yaml").read_text()
    data = yaml.safe_load(text) or {}
    if not isinstance(data, dict):
        raise RuntimeError(f"symseed/agents/configs/{algo}.yaml must hold a mapping")
    return data


def algo_defaults(algo: str, env_id: str) -> dict[str, Any]:
    """The package YAML's section for (algo, env_id) over its ``defaults`` section (a copy)."""
    if algo not in ALGOS:
        raise UsageError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    data = _algo_yaml(algo)
    merged: dict[str, Any] = dict(data.get("defaults") or {})
    merged.update(data.get(env_id) or {})
    return copy.deepcopy(merged)


def hyperparams_for(config: RunConfig) -> dict[str, Any]:
    """The effective hyperparameters of a run: the package YAML under ``config.hyperparams``."""
    merged = {k: v for k, v in algo_defaults(config.algo, config.env_id).items()
              if k not in _BUDGET_KEYS}
    merged.update(config.hyperparams)
    return merged


def default_config(env_id: str, algo: str, **overrides: Any) -> RunConfig:
    """A run config for (env_id, algo) with the package defaults, then ``overrides`` applied.

    The default budget is the YAML section's ``episodes`` or ``n_timesteps`` (rl-zoo3's budget);
    giving ``episodes=`` or ``budget_steps=`` in ``overrides`` replaces it (the other is cleared).
    ``hyperparams`` in ``overrides`` are merged over the YAML values.
    """
    section = algo_defaults(algo, env_id)
    base: dict[str, Any] = {"env_id": env_id, "algo": algo}
    if "budget_steps" in overrides or "episodes" in overrides:
        base["budget_steps"] = overrides.pop("budget_steps", None)
        base["episodes"] = overrides.pop("episodes", None)
    elif "episodes" in section:
        base["episodes"] = int(section["episodes"])
    else:
        base["budget_steps"] = int(section.get("n_timesteps", 100_000))
    for key in ("eval_every", "eval_unit"):
        if key in section:
            base[key] = section[key]
    hyper = {k: v for k, v in section.items() if k not in _BUDGET_KEYS}
    given = overrides.pop("hyperparams", None) or {}
    if not isinstance(given, dict):
        raise UsageError(f"hyperparams must be a mapping, got {given!r}")
    hyper.update(given)
    base["hyperparams"] = hyper
    known = {f.name for f in dataclasses.fields(RunConfig)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise UsageError(f"unknown run config key {unknown[0]!r}; known keys: {', '.join(sorted(known))}")
    base.update(overrides)
    return RunConfig(**base)
