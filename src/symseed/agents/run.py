"""One training run: ``run(config) -> RunResult``, a pure function of the config.

The run checks the config (algorithm, action space, extra installed, seed file) before it does
anything, gets the seed set (from ``config.seeds_file``, or ``symseed.seeding.seeds_for_env``,
cached on disk; none is needed when ``p_seed == 0``, the uniform baseline), builds the
:class:`~symseed.agents.learner.Task` whose episodes start from
``StartDistribution(env_id, seeds, p_seed)`` (``SymSeedReset`` for the learners that step
Gymnasium environments), trains the learner inside a
:class:`~symseed.agents.learner.Session` that evaluates it on schedule, and returns the records.
"""

from __future__ import annotations

import contextlib
import importlib
import sys
import time
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from symseed.agents.config import (
    CONTINUOUS_ALGOS,
    DISCRETE_ALGOS,
    SB3_ALGOS,
    RunConfig,
    hyperparams_for,
)
from symseed.agents.deep_ranges import check_deep_hyperparams
from symseed.agents.dynamics import VecDynamics
from symseed.agents.learner import GetState, Learner, Session, State, Task
from symseed.agents.metrics import start_code, visit_grid
from symseed.agents.result import RunResult
from symseed.agents.runinfo import load_seeds, run_summary, seeds_summary, versions
from symseed.engine.libimpl.oslib import StepEndsProcess, exits_refused
from symseed.engine.raises import target_raise
from symseed.errors import UsageError

if TYPE_CHECKING:
    from rich.progress import Progress, TaskID

    from symseed.seeding import SeedSet

#: algorithm -> "module:class" of its learner
LEARNERS: dict[str, str] = {
    "q-learning": "symseed.agents.tabular:QLearning",
    "cat-rl": "symseed.agents.catrl:CatRL",
    **{algo: "symseed.agents.sb3:SB3Learner" for algo in SB3_ALGOS},
}

RL_EXTRA_HINT = ("install it with: pip install torch==2.13.0 && pip install 'symseed[rl]' "
                 "(torch's CPU build first)")


class DefaultStarts:
    """Episode starts from the environment's own default ``reset()`` (code -1), e.g. for the
    benchmarks' runs without SymSeedReset. The first draw seeds the environment from ``rng``;
    later ones continue the environment's own random stream, as its resets do."""

    def __init__(self, make_env: Callable[[], gym.Env], get_state: GetState) -> None:
        self.env = make_env()
        self.get_state = get_state
        self._seeded = False

    def sample(self, rng: np.random.Generator) -> tuple[State, int]:
        if self._seeded:
            self.env.reset()
        else:
            self.env.reset(seed=int(rng.integers(2**31)))
            self._seeded = True
        return tuple(self.get_state(self.env)), -1


class SeedStarts:
    """Episode starts from ``symseed.seeding.StartDistribution(env_id, seeds, p_seed, base)``;
    the ``standard`` base draws from ``standard`` (the environment's own reset)."""

    def __init__(self, env_id: str, seeds: SeedSet | None, p_seed: float, base: str = "uniform",
                 standard: DefaultStarts | None = None, strategy: str = "symseed",
                 strategy_options: dict[str, Any] | None = None,
                 dynamics: VecDynamics | None = None) -> None:
        from symseed.seeding import StartDistribution

        draw = None if standard is None else (lambda rng: standard.sample(rng)[0])
        self.dist = StartDistribution(env_id, seeds, p_seed, base=base, standard=draw,
                                      strategy=strategy, strategy_options=strategy_options,
                                      dynamics=dynamics)

    def sample(self, rng: np.random.Generator) -> tuple[State, int]:
        state, source = self.dist.sample(rng)
        assert state is not None  # the standard base has its sampler here
        return tuple(state), start_code(source)

    @property
    def adaptive(self) -> bool:
        """Whether the strategy learns from the episodes' outcomes (:meth:`observe`)."""
        return self.dist.adaptive

    def sample_task(self, rng: np.random.Generator) -> tuple[State, int, int]:
        """:meth:`sample` and the task it was drawn from (-1: the base)."""
        state, source, task = self.dist.sample_task(rng)
        assert state is not None
        return tuple(state), start_code(source), task

    @property
    def needs_td(self) -> bool:
        """Whether :meth:`observe` needs each episode's mean absolute TD error."""
        return self.dist.needs_td

    def observe(self, tasks: np.ndarray, successes: np.ndarray,
                td_errors: np.ndarray | None = None) -> None:
        self.dist.observe(tasks, successes, td_errors)

    def stats(self) -> dict[str, Any] | None:
        """What a strategy other than the paper's did (None for the paper's)."""
        return self.dist.stats()


#: the episode cap of a run on an id registered without a time limit (CliffWalking), unless
#: its ``env_kwargs`` give ``max_episode_steps``: ``gym.make`` adds it as a ``TimeLimit``, so
#: that every learner, in training and evaluation, stops its episodes there
DEFAULT_MAX_STEPS = 1000


def make_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of ``gym.make`` for a run: ``env_kwargs``, with
    ``max_episode_steps=DEFAULT_MAX_STEPS`` for an id registered without a time limit."""
    kwargs = dict(env_kwargs)
    if "max_episode_steps" not in kwargs:
        try:
            spec = gym.spec(env_id)
        except gym.error.Error:
            return kwargs  # (gym.make says what is wrong with the id)
        if spec.max_episode_steps is None:
            kwargs["max_episode_steps"] = DEFAULT_MAX_STEPS
    return kwargs


def _make_env_factory(env_id: str, env_kwargs: dict[str, Any]) -> Callable[[], gym.Env]:
    from symseed.envs import SuccessInfo

    kwargs = make_kwargs(env_id, env_kwargs)

    def make() -> gym.Env:
        return SuccessInfo(gym.make(env_id, **kwargs))

    return make


def check_config(config: RunConfig) -> gym.Space[Any]:
    """Everything about a config that can be checked before a run; returns the action space.

    Raises :class:`UsageError` for an unknown environment, an algorithm that does not fit its
    action space, a missing ``[rl]`` extra.
    """
    from symseed.envs import check_instance, state_spec

    state_spec(config.env_id)  # UsageError naming the known ids
    try:
        env = gym.make(config.env_id, **config.env_kwargs)
    except gym.error.Error as e:
        raise UsageError(f"cannot make environment {config.env_id!r}: {e}") from None
    except TypeError as e:
        raise UsageError(f"bad env_kwargs for {config.env_id!r}: {e}") from None
    except Exception as e:  # the constructor refusing a value (slip=2): the user's input
        raise UsageError(f"cannot make environment {config.env_id!r} with env_kwargs "
                         f"{dict(config.env_kwargs)!r}: {type(e).__name__}: {e}") from None
    try:
        check_instance(env)  # a toy-text id made with another map: refused
    finally:
        env.close()
    space = env.action_space
    if isinstance(space, gym.spaces.Discrete):
        fits, kind = config.algo in DISCRETE_ALGOS, "a discrete (Discrete) action"
        suited = DISCRETE_ALGOS
    elif isinstance(space, gym.spaces.Box):
        fits, kind = config.algo in CONTINUOUS_ALGOS, "a continuous (Box) action"
        suited = CONTINUOUS_ALGOS
    else:
        raise UsageError(f"{config.env_id} has a {type(space).__name__} action space; "
                         "symseed's learners need Discrete or Box")
    if not fits:
        raise UsageError(
            f"algorithm {config.algo!r} does not fit {config.env_id}, which has {kind}; "
            f"use one of {', '.join(suited)}"
        )
    if config.algo in SB3_ALGOS:
        require_rl_extra(config.algo)
    return space


def check_hyperparams_of(config: RunConfig) -> None:
    """UsageError for a tabular learner's unknown or mistyped hyperparameter, or an evaluation
    schedule finer than its lockstep batch (cheap: no environment is made; the SB3 learners
    check theirs when the model is built)."""
    from symseed.agents import catrl, tabular

    known = {"q-learning": tabular.HYPERPARAMS, "cat-rl": catrl.HYPERPARAMS}.get(config.algo)
    if config.algo in SB3_ALGOS:
        check_deep_hyperparams(config.algo, hyperparams_for(config), config.impl or "sb3")
    if known is not None:
        hyperparams = hyperparams_for(config)
        tabular.check_hyperparams(config.algo, hyperparams, known)
        from symseed.agents.metrics import lattice_or_bins
        from symseed.envs import state_spec

        key, default = ("grid", 20) if config.algo == "q-learning" else ("lattice", 64)
        try:
            lattice_or_bins(state_spec(config.env_id), hyperparams.get(key, default), key)
        except UsageError as e:
            raise UsageError(f"{config.algo}: hyperparameter {e}") from None
        check_eval_schedule(config, int(hyperparams.get("batch", LOCKSTEP_BATCH[config.algo])))


#: the lockstep batch of the tabular learners when the hyperparameters name none
LOCKSTEP_BATCH = {"q-learning": 32, "cat-rl": 8}


def check_eval_schedule(config: RunConfig, batch: int) -> None:
    """UsageError when ``eval_every`` episodes is below the lockstep ``batch``: the learner
    steps ``batch`` episodes together and evaluates at most once per lockstep iteration, so a
    finer schedule would silently be coarser than asked."""
    every = config.eval_every
    if config.eval_unit == "episodes" and 0 < every < batch:
        raise EvalScheduleError(config.algo, every, batch)


class EvalScheduleError(UsageError):
    """``eval_every`` (episodes) below a tabular learner's lockstep ``batch``; the message names
    the settings to change (the CLI names its flags)."""

    def __init__(self, algo: str, every: int, batch: int) -> None:
        self.algo, self.every, self.batch = algo, every, batch
        super().__init__(f"{algo}: eval_every {every} episodes is below its lockstep batch of "
                         f"{batch} episodes (it evaluates at most once per batch step, so the "
                         f"schedule would be coarser than asked); give `eval_every` >= {batch}, "
                         f"or `hyperparams` batch=N with N <= {every}",
                         param=("eval_every", "hyperparams"))


def require_rl_extra(algo: str) -> None:
    """UsageError unless Stable-Baselines3 and torch import."""
    try:
        importlib.import_module("stable_baselines3")
        importlib.import_module("torch")
    except ImportError as e:
        raise UsageError(
            f"algorithm {algo!r} needs the [rl] extra (stable-baselines3, torch), which is not "
            f"installed ({e.name or e}); {RL_EXTRA_HINT}"
        ) from None


def walk_dynamics(config: RunConfig, make_env: Callable[[], gym.Env]) -> VecDynamics | None:
    """The step the reverse curriculum (alone or ``+bandit``) walks, a copy of its own (its only
    user): the environment's batched dynamics, else one Gymnasium instance stepped state by
    state (MountainCar-v0), as the tabular learners fall back to. None for another strategy, or
    a JAX learner (the strategy is refused there)."""
    from symseed.agents.dynamics import GymDynamics, vec_dynamics
    from symseed.envs import get_state, set_state
    from symseed.seeding.strategies import REVERSE_CURRICULUM, parse_strategy

    if (config.impl == "jax" or config.p_seed == 0
            or parse_strategy(config.strategy, config.strategy_options).states
            != REVERSE_CURRICULUM):
        return None
    batched = vec_dynamics(config.env_id, dict(config.env_kwargs))
    return batched if batched is not None else GymDynamics(make_env, 1, get_state, set_state)


def make_task(config: RunConfig, seeds: SeedSet | None) -> Task:
    """The task of a run: its environment, starts (seeded) and batched dynamics."""
    from symseed.agents.dynamics import vec_dynamics
    from symseed.envs import get_state, set_state, state_spec

    env_id, env_kwargs = config.env_id, dict(config.env_kwargs)
    make_env = _make_env_factory(env_id, env_kwargs)
    probe = make_env()
    action_space = probe.action_space
    max_steps = probe.spec.max_episode_steps if probe.spec is not None else None
    probe.close()
    spec = state_spec(env_id)
    dynamics = (vec_dynamics(env_id, env_kwargs) if config.algo in ("q-learning", "cat-rl")
                else None)

    def make_train_env() -> gym.Env:
        from symseed.seeding import SymSeedReset

        return SymSeedReset(make_env(), seeds, p_seed=config.p_seed, base=config.base,
                            strategy=config.strategy,
                            strategy_options=dict(config.strategy_options),
                            dynamics=walk_dynamics(config, make_env))

    return Task(
        env_id=env_id,
        spec=spec,
        action_space=action_space,
        max_steps=int(max_steps or DEFAULT_MAX_STEPS),
        make_env=make_env,
        make_train_env=make_train_env,
        get_state=get_state,
        set_state=set_state,
        starts=SeedStarts(env_id, seeds, config.p_seed, config.base,
                          DefaultStarts(make_env, get_state) if config.base == "standard"
                          else None, config.strategy, dict(config.strategy_options),
                          walk_dynamics(config, make_env)),
        visit_grid=visit_grid(env_id, spec),
        dynamics=dynamics,
        env_kwargs=env_kwargs,
    )


def learner_class(algo: str) -> type[Learner]:
    module, _, name = LEARNERS[algo].partition(":")
    cls: type[Learner] = getattr(importlib.import_module(module), name)
    return cls


def make_learner(config: RunConfig, task: Task, hyperparams: dict[str, Any]) -> Learner:
    cls = learner_class(config.algo)
    if config.algo in SB3_ALGOS:
        return cls(task, hyperparams, config.seed,
                   algo=config.algo)  # type: ignore[call-arg]  # SB3Learner takes algo
    return cls(task, hyperparams, config.seed)


def summarise(session: Session, wall: float) -> dict[str, Any]:
    return run_summary(session.log.episode_reward, session.log.episode_success, session.evals,
                       session.steps, wall)


def run(config: RunConfig, *, progress: bool = False, cache_dir: str | None = None,
        deadline: float | None = None) -> RunResult:
    """Train ``config.algo`` on ``config.env_id`` and return the metrics (see the module doc).
    ``deadline`` (a ``time.monotonic()`` value): :class:`~symseed.errors.TimeLimitReached` is
    raised once it passes, whether computing the seed set, training or evaluating."""
    from symseed.agents.evaluation import Evaluator, paper_eval_states

    config.validate()
    if config.impl == "jax":  # the batched JAX learners (symseed.agents.jax), one run
        from symseed.agents.jax import run as jax_run

        return jax_run(config, cache_dir=cache_dir, deadline=deadline)
    check_config(config)
    check_hyperparams_of(config)
    vers = versions()  # before training: the code this run starts with
    hyperparams = hyperparams_for(config)
    full = config.replace(hyperparams=hyperparams)
    seeds = load_seeds(config, cache_dir, deadline)
    with exits_refused(), _no_process_end(config):
        task = make_task(config, seeds)
        learner = make_learner(config, task, hyperparams)
        evaluator = Evaluator(task, paper_eval_states(config.env_id), config.eval_episodes)
        t0 = time.perf_counter()
        with _progress_bar(progress, config) as bar:
            session = Session(
                task, budget_steps=config.budget_steps, episodes=config.episodes,
                eval_every=config.eval_every, eval_unit=config.eval_unit, evaluate=evaluator,
                progress=bar, deadline=deadline,
            )
            learner.train(session)
    wall = time.perf_counter() - t0
    summary = summarise(session, wall)
    stats = learner.start_stats()
    if stats is not None:
        summary.update({f"strategy_{k}": v for k, v in stats.items()
                        if isinstance(v, (int, float)) and not isinstance(v, bool)})
    return RunResult(
        config=full,
        versions=vers,
        seeds=seeds_summary(seeds),
        train=session.log.to_json(),
        eval=session.evals,
        visits=session.visits.to_json(),
        summary=summary,
    )


@contextlib.contextmanager
def _no_process_end(config: RunConfig) -> Iterator[None]:
    """An environment that ends the process while it trains (``os._exit(0)`` in its step,
    :func:`~symseed.engine.libimpl.oslib.exits_refused`) is a UsageError at its line: the
    command ended with the step's exit code (0 included) and nothing written."""
    try:
        yield
    except StepEndsProcess as e:
        where = target_raise(e)
        at = f" at {where.file}:{where.line}" if where is not None else ""
        raise UsageError(f"{config.env_id}: the environment ends the process ({e.what}){at} "
                         "while it trains; the run cannot go on past it, so it has no "
                         "result") from None


class _progress_bar:
    """A rich progress bar on stderr (off when stderr is not a terminal), as a callback."""

    def __init__(self, enabled: bool, config: RunConfig) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.config = config
        self._progress: Progress | None = None
        self._task: TaskID | None = None
        self._last = 0.0

    def __enter__(self) -> Callable[[int, int], None] | None:
        if not self.enabled:
            return None
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

        unit = "episodes" if self.config.episodes is not None else "steps"
        self._progress = Progress(
            f"{self.config.algo} on {self.config.env_id} ({unit})", BarColumn(),
            MofNCompleteColumn(), TimeElapsedColumn(), console=Console(stderr=True),
            transient=False,
        )
        self._progress.start()
        self._task = self._progress.add_task("train", total=self.config.episodes
                                             or self.config.budget_steps)
        return self._update

    def _update(self, done: int, total: int) -> None:
        now = time.monotonic()
        if now - self._last > 0.1 or done >= total:
            assert self._progress is not None and self._task is not None  # (__enter__)
            self._progress.update(self._task, completed=done)
            self._last = now

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.stop()


def train(env: str, algo: str, *, p_seed: float = 0.0, base: str = "uniform",
          budget: int | None = None,
          episodes: int | None = None, seed: int = 0, seeds: str | None = None,
          out: str | None = None, progress: bool = False, cache_dir: str | None = None,
          **fields: Any) -> RunResult:
    """``symseed.train``: build the config, check it, run, and save to ``out`` if given."""
    from symseed.agents.config import default_config

    overrides: dict[str, Any] = dict(fields, p_seed=p_seed, seed=seed, base=base)
    if budget is not None or episodes is None:
        overrides["budget_steps"] = budget
    if episodes is not None:
        overrides["episodes"] = episodes
        overrides.setdefault("budget_steps", None)
    if seeds is not None:
        overrides["seeds_file"] = str(seeds)
    config = default_config(env, algo, **overrides)
    result = run(config, progress=progress, cache_dir=cache_dir)
    if out is not None:
        result.save(out)
    return result
