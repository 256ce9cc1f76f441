"""The one small interface between a learner and a training run.

A :class:`Task` says what to learn on (the environment, its state bounds, where episodes start,
its batched dynamics if it has any); a :class:`Session` is the run's bookkeeping (budget,
episode records, visit counts, evaluation schedule). A :class:`Learner` trains inside a session
and acts greedily::

    learner = QLearning(task, hyperparams, seed)
    learner.train(session)          # calls session.end_episode / add_steps / maybe_evaluate
    actions = learner.greedy(states, obs)

Every learner reports the same things to the session, so every algorithm and every strategy is
measured the same way.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeGuard, cast

import gymnasium as gym
import numpy as np

from symseed.agents.dynamics import VecDynamics
from symseed.agents.metrics import Grid, TrainLog, VisitCounter
from symseed.envs.spec import StateSpec
from symseed.errors import TimeLimitReached

#: a true state, in the order of the environment's :class:`StateSpec`
State = tuple[float | int, ...]
#: reads the true state of an environment (``symseed.envs.get_state``)
GetState = Callable[[gym.Env], State]
#: sets the true state of an environment, returns the observation (``symseed.envs.set_state``)
SetState = Callable[[gym.Env, Sequence[float]], np.ndarray]
#: an evaluation of a learner at (episode, step): its records (``Session(evaluate=...)``)
Evaluate = Callable[["Learner", int, int], list[dict[str, Any]]]


class StartSampler(Protocol):
    """Where training episodes start: ``sample(rng) -> (state tuple, start code)``, the code a
    partition id or -1 for a uniform (or the environment's default) start."""

    def sample(self, rng: np.random.Generator) -> tuple[State, int]: ...


class AdaptiveStartSampler(StartSampler, Protocol):
    """A :class:`StartSampler` whose strategy learns from the episodes' outcomes: it says
    which task each start was drawn from and is told whether the episodes succeeded."""

    @property
    def adaptive(self) -> bool: ...

    def sample_task(self, rng: np.random.Generator) -> tuple[State, int, int]: ...

    def observe(self, tasks: np.ndarray, successes: np.ndarray,
                td_errors: np.ndarray | None = None) -> None: ...


def needs_td(starts: StartSampler) -> bool:
    """Whether ``starts`` must be told each episode's mean absolute TD error (a learning-progress
    strategy with ``score: td-error``)."""
    return is_adaptive(starts) and bool(getattr(starts, "needs_td", False))


def is_adaptive(starts: StartSampler) -> TypeGuard[AdaptiveStartSampler]:
    """Whether ``starts`` learns from the outcomes (its ``adaptive`` is true)."""
    return bool(getattr(starts, "adaptive", False))


@dataclass
class Task:
    """An environment to learn on, with everything the learners and the evaluation need.

    ``make_env()`` builds a plain evaluation environment (time limit, ``info["is_success"]``);
    ``make_train_env()`` one whose resets follow ``starts`` (``SymSeedReset`` in a run), for the
    learners that step Gymnasium environments (SB3). ``dynamics`` (batched, no time limit) is
    what the tabular learners step; None if the environment has none.
    """

    env_id: str
    spec: StateSpec
    action_space: gym.Space[Any]
    max_steps: int
    make_env: Callable[[], gym.Env]
    make_train_env: Callable[[], gym.Env]
    get_state: GetState
    set_state: SetState
    starts: StartSampler
    visit_grid: Grid
    dynamics: VecDynamics | None = None
    env_kwargs: dict[str, Any] = field(default_factory=dict)


class Session:
    """A run's bookkeeping: budget, training records, visits, evaluations.

    Exactly one of ``budget_steps`` and ``episodes`` is set. ``evaluate(episode, step)`` is
    called by :meth:`maybe_evaluate` every ``eval_every`` episodes (or steps) and once at the end
    (if the last scheduled one was not at the end); it returns the evaluation records.
    """

    def __init__(
        self,
        task: Task,
        *,
        budget_steps: int | None,
        episodes: int | None,
        eval_every: int,
        eval_unit: str,
        evaluate: Evaluate | None,
        progress: Callable[[int, int], None] | None = None,
        deadline: float | None = None,
    ) -> None:
        self.task = task
        self.deadline = deadline
        self.budget_steps = budget_steps
        self.episodes = episodes
        self.eval_every = eval_every
        self.eval_unit = eval_unit
        self._evaluate = evaluate
        self._progress = progress
        self.log = TrainLog()
        self.visits = VisitCounter(task.visit_grid)
        self.evals: list[dict[str, Any]] = []
        self.steps = 0
        self.episodes_started = 0
        self._next_eval = eval_every if eval_every > 0 else None
        self._last_eval_at: tuple[int, int] | None = None

    # -- budget ---------------------------------------------------------------------------
    @property
    def episodes_done(self) -> int:
        return len(self.log)

    def may_start_episode(self) -> bool:
        """Whether another episode may start (episode budget left, and steps left)."""
        if self.episodes is not None:
            return self.episodes_started < self.episodes
        return self.steps < self.budget_steps  # type: ignore[operator]  # set: no episode budget

    def start_episode(self) -> None:
        self.episodes_started += 1

    def steps_left(self) -> int | None:
        """Steps left in a step budget (None for an episode budget)."""
        if self.budget_steps is None:
            return None
        return max(self.budget_steps - self.steps, 0)

    @property
    def done(self) -> bool:
        if self.episodes is not None:
            return self.episodes_done >= self.episodes
        return self.steps >= self.budget_steps  # type: ignore[operator]  # set: no episode budget

    # -- records --------------------------------------------------------------------------
    def check_time(self, doing: str = "training") -> None:
        """:class:`TimeLimitReached` once the run's ``deadline`` (``time.monotonic()``) has
        passed; called at every step, episode and evaluation."""
        if self.deadline is not None and time.monotonic() >= self.deadline:
            raise TimeLimitReached(f"{doing} ({self.episodes_done} episodes, {self.steps} "
                                   "steps done)")

    def add_steps(self, n: int) -> None:
        self.steps += int(n)
        if self._progress is not None and self.budget_steps is not None:
            self._progress(self.steps, self.budget_steps)
        self.check_time()

    def end_episode(self, reward: float, length: int, success: bool, start: int) -> None:
        self.log.add(reward, length, success, start, self.steps)
        if self._progress is not None and self.episodes is not None:
            self._progress(self.episodes_done, self.episodes)
        self.check_time()

    def end_episodes(self, rewards: np.ndarray, lengths: np.ndarray, successes: np.ndarray,
                     starts: np.ndarray) -> None:
        """:meth:`end_episode` for several episodes at once (in order), at the current step."""
        log = self.log
        log.episode_reward.extend(np.asarray(rewards, dtype=np.float64).tolist())
        log.episode_length.extend(np.asarray(lengths, dtype=np.int64).tolist())
        log.episode_success.extend(np.asarray(successes, dtype=bool).tolist())
        log.episode_start.extend(np.asarray(starts, dtype=np.int64).tolist())
        log.episode_end_step.extend([self.steps] * len(rewards))
        if self._progress is not None and self.episodes is not None:
            self._progress(self.episodes_done, self.episodes)
        self.check_time()

    def _clock(self) -> int:
        return self.episodes_done if self.eval_unit == "episodes" else self.steps

    def eval_due(self) -> bool:
        return self._next_eval is not None and self._clock() >= self._next_eval

    def maybe_evaluate(self, learner: Learner) -> None:
        """Evaluate if a scheduled evaluation is due (at most once per call, labelled with the
        last scheduled point passed; lockstep learners call this once per batch step)."""
        if not self.eval_due():
            return
        mark = self._next_eval
        while self._next_eval is not None and self._clock() >= self._next_eval:
            mark = self._next_eval  # several points passed at once: one evaluation, the last
            self._next_eval += self.eval_every
        self._run_eval(learner, mark)

    def finish(self, learner: Learner) -> None:
        """The closing evaluation, unless the last one was at this very point."""
        if self._last_eval_at != (self.episodes_done, self.steps):
            self._run_eval(learner, None)
        self.visits._flush()

    def _run_eval(self, learner: Learner, mark: int | None) -> None:
        if self._evaluate is None:
            return
        episode, step = self.episodes_done, self.steps
        if mark is not None:  # report the scheduled point, in the schedule's unit
            if self.eval_unit == "episodes":
                episode = min(mark, episode)
            else:
                step = min(mark, step)
        self.check_time("training")
        self.evals.extend(self._evaluate(learner, episode, step))
        self._last_eval_at = (self.episodes_done, self.steps)
        self.check_time("evaluating")


class Learner(ABC):
    """A learning algorithm: trains inside a :class:`Session`, then acts greedily.

    ``needs_obs``: whether :meth:`greedy` needs the observation (SB3 policies) or only the true
    state (tabular learners, which the evaluation then rolls out on the batched dynamics).
    """

    needs_obs: bool = False

    def __init__(self, task: Task, hyperparams: dict[str, Any], seed: int) -> None:
        self.task = task
        self.hyperparams = dict(hyperparams)
        self.seed = int(seed)

    @abstractmethod
    def train(self, session: Session) -> None:
        """Train until ``session.done``; report every episode and step to the session."""

    @abstractmethod
    def greedy(self, states: np.ndarray, obs: np.ndarray | None = None) -> np.ndarray:
        """The greedy actions for a batch of states (B, d) (and observations, if needed)."""

    def start_stats(self) -> dict[str, Any] | None:
        """What the strategy of the starts it trained from did (None for the paper's):
        ``task.starts``' stats, for the learners that draw from it."""
        stats = getattr(self.task.starts, "stats", None)
        return cast("dict[str, Any] | None", stats()) if callable(stats) else None


def discrete_actions(task: Task) -> int:
    """The number of actions of the task's Discrete action space (what the tabular learners
    need; ``check_config`` refuses them any other)."""
    space = task.action_space
    assert isinstance(space, gym.spaces.Discrete)
    return int(space.n)
