"""Stable-Baselines3's DQN, PPO, A2C, SAC and TD3 behind the :class:`Learner` interface.

Needs the ``[rl]`` extra (stable-baselines3, torch; install torch's CPU build first:
``pip install torch==2.13.0``). Runs on CPU with one torch thread. The paper's "A3C" is
asynchronous; SB3 has only its synchronous variant A2C, which is what ``a2c`` runs.

Training environments are ``task.make_train_env()`` (``SymSeedReset`` over the environment, so
every reset, the vector env's automatic ones included, starts from the run's start
distribution), ``n_envs`` of them in a ``DummyVecEnv``, each wrapped in a recorder that reports
every step and episode to the session (the same records as the tabular learners). A callback
evaluates on schedule and stops training when the budget is spent: a step budget is met to
within ``n_envs - 1`` steps and an episode budget to within ``n_envs - 1`` episodes (the vector
env steps all its environments at once); with ``n_envs = 1`` both are exact.

Hyperparameters (``configs/<algo>.yaml``) are SB3 constructor arguments, plus ``policy``,
``n_envs``, and for SAC / TD3 ``noise_type`` (``normal`` | ``ornstein-uhlenbeck``) with
``noise_std`` (rl-zoo3's action noise). ``lin_<x>`` is a linear schedule from x to 0 (rl-zoo3).

With a learning-progress strategy scored by TD error (``score: td-error``, DQN only), each
recorder keeps its episode's transitions and, as the episode ends, tells the strategy their mean
absolute TD error under the model's networks (:func:`dqn_td_error`).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, SupportsFloat

import gymnasium as gym
import numpy as np

from symseed.agents.learner import Learner, Session, Task
from symseed.agents.metrics import start_code
from symseed.agents.run import require_rl_extra
from symseed.errors import UsageError
from symseed.seeding import StartDistribution, SymSeedReset
from symseed.seeding.wrapper import TASK

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

_CLASSES = {"dqn": "DQN", "ppo": "PPO", "a2c": "A2C", "sac": "SAC", "td3": "TD3"}
_OURS = ("policy", "n_envs", "noise_type", "noise_std")

#: the mean absolute TD error of one episode's transitions (observations, actions, rewards,
#: next observations, terminated)
TDError = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], float]


def dqn_td_error(model: Any) -> TDError:
    """DQN's TD errors of an episode's transitions under its current networks, as its loss
    sees them: ``r + gamma (1 - terminated) max_a' Q_target(s', a') - Q(s, a)`` (a time-limit
    truncation bootstraps, as SB3's replay buffer does)."""
    import torch

    def td_error(obs: np.ndarray, act: np.ndarray, rew: np.ndarray, nxt: np.ndarray,
                 term: np.ndarray) -> float:
        with torch.no_grad():
            o = model.policy.obs_to_tensor(obs)[0]
            n = model.policy.obs_to_tensor(nxt)[0]
            a = torch.as_tensor(act, dtype=torch.long).reshape(-1, 1)
            q = model.q_net(o).gather(1, a).squeeze(1)
            nq = model.q_net_target(n).max(dim=1).values
            live = 1.0 - torch.as_tensor(term, dtype=torch.float32)
            target = torch.as_tensor(rew, dtype=torch.float32) + model.gamma * live * nq
            return float((target - q).abs().mean())

    return td_error


def _schedule(value: Any) -> Any:
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value[4:])
        return lambda progress_remaining: progress_remaining * start
    return value


class _Recorder(gym.Wrapper):
    """Reports every step, visited state and finished episode of one environment to a session,
    and each finished episode's task and success to its starts' adaptive strategy."""

    def __init__(self, env: gym.Env, session: Session, task: Task) -> None:
        super().__init__(env)
        self.session, self.task = session, task
        self._ret, self._len, self._start, self._task = 0.0, 0, -1, -1
        dist = env.distribution if isinstance(env, SymSeedReset) else None
        self.starts: StartDistribution | None = dist
        self._adaptive = dist if dist is not None and dist.adaptive else None
        #: with ``score: td-error``: the episode's transitions so far, and what turns them into
        #: its mean absolute TD error (set by the learner once its model exists)
        self.wants_td = self._adaptive is not None and self._adaptive.needs_td
        self.td_of: TDError | None = None
        self._steps: list[tuple[Any, Any, float, Any, bool]] = []
        self._obs: Any = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._ret, self._len = 0.0, 0
        if self.wants_td:
            self._obs, self._steps = obs, []
        self._start = start_code(info.get("symseed"))
        self._task = int(info.get(TASK, -1))
        self.session.visits.add_one(self.task.get_state(self.env))
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, r, term, trunc, info = self.env.step(action)
        self._ret += float(r)
        self._len += 1
        self.session.add_steps(1)
        self.session.visits.add_one(self.task.get_state(self.env))
        if self.wants_td:
            self._steps.append((self._obs, action, float(r), obs, bool(term)))
            self._obs = obs
        if term or trunc:
            success = bool(info.get("is_success", False))
            self.session.end_episode(self._ret, self._len, success, self._start)
            if self._adaptive is not None:
                td = np.array([self._episode_td()]) if self.wants_td else None
                self._adaptive.observe(np.array([self._task]), np.array([success]), td)
        return obs, r, term, trunc, info

    def _episode_td(self) -> float:
        """The finished episode's mean absolute TD error (NaN without a model to tell it)."""
        if self.td_of is None or not self._steps:
            return math.nan
        obs, act, rew, nxt, term = (np.asarray(c) for c in zip(*self._steps, strict=True))
        return self.td_of(obs, act, rew.astype(np.float32), nxt, term)


class SB3Learner(Learner):
    """One of SB3's DQN, PPO, A2C, SAC, TD3 (``algo``)."""

    needs_obs = True

    def __init__(self, task: Task, hyperparams: dict[str, Any], seed: int, *, algo: str) -> None:
        super().__init__(task, hyperparams, seed)
        if algo not in _CLASSES:
            raise UsageError(f"not a Stable-Baselines3 algorithm: {algo!r}")
        require_rl_extra(algo)
        self.algo = algo
        self.model: BaseAlgorithm | None = None
        self._starts: StartDistribution | None = None

    def start_stats(self) -> dict[str, Any] | None:
        """The stats of the first training environment's starts (each environment's strategy
        learns from its own episodes; DQN's ``n_envs`` is 1)."""
        return self._starts.stats() if self._starts is not None else None

    def _kwargs(self) -> dict[str, Any]:
        # a deep copy: SB3 adds entries to policy_kwargs (A2C's optimizer class)
        kwargs = {k: _schedule(v) for k, v in copy.deepcopy(self.hyperparams).items()
                  if k not in _OURS}
        noise_type = self.hyperparams.get("noise_type")
        if noise_type is not None:
            from stable_baselines3.common.noise import (
                NormalActionNoise,
                OrnsteinUhlenbeckActionNoise,
            )

            if self.algo not in ("sac", "td3"):
                raise UsageError(f"{self.algo}: noise_type is for sac and td3 only")
            space = self.task.action_space
            if not isinstance(space, gym.spaces.Box):
                raise UsageError(f"{self.algo}: noise_type needs a Box action space, got {space}")
            n = int(np.prod(space.shape))
            sigma = float(self.hyperparams.get("noise_std", 0.1)) * np.ones(n)
            cls = {"normal": NormalActionNoise,
                   "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}.get(noise_type)
            if cls is None:
                raise UsageError(f"{self.algo}: noise_type must be 'normal' or "
                                 f"'ornstein-uhlenbeck', got {noise_type!r}")
            kwargs["action_noise"] = cls(mean=np.zeros(n), sigma=sigma)
        return kwargs

    def greedy(self, states: np.ndarray, obs: np.ndarray | None = None) -> np.ndarray:
        if obs is None:
            raise ValueError("SB3 policies act on observations")
        assert self.model is not None  # (train builds it before the first evaluation)
        actions, _ = self.model.predict(obs, deterministic=True)
        return actions

    def train(self, session: Session) -> None:
        import stable_baselines3 as sb3
        import torch
        from stable_baselines3.common.callbacks import BaseCallback
        from stable_baselines3.common.logger import Logger
        from stable_baselines3.common.vec_env import DummyVecEnv

        torch.set_num_threads(1)
        n_envs = int(self.hyperparams.get("n_envs", 1))
        task = self.task

        recorders: list[_Recorder] = []

        def factory() -> gym.Env:
            recorder = _Recorder(task.make_train_env(), session, task)
            if self._starts is None:
                self._starts = recorder.starts
            recorders.append(recorder)
            return recorder

        venv = DummyVecEnv([factory] * n_envs)
        cls = getattr(sb3, _CLASSES[self.algo])
        try:
            model: BaseAlgorithm = cls(self.hyperparams.get("policy", "MlpPolicy"), venv,
                                       seed=self.seed, device="cpu", verbose=0, **self._kwargs())
        except (TypeError, ValueError, AssertionError) as e:  # SB3's own checks of its arguments
            raise UsageError(f"{self.algo}: bad hyperparameter: {e}") from None
        self.model = model
        if self.algo == "dqn":
            for recorder in recorders:
                recorder.td_of = dqn_td_error(model)
        # SB3's default logger makes a folder in the temp dir for every run: log nowhere
        model.set_logger(Logger(folder=None, output_formats=[]))
        learner = self

        class _Schedule(BaseCallback):
            def _on_step(self) -> bool:
                session.maybe_evaluate(learner)
                return not session.done

        if session.budget_steps is not None:
            total = session.budget_steps
        else:
            total = int(session.episodes) * task.max_steps  # type: ignore[arg-type]  # set: no step budget
        model.learn(total_timesteps=total, callback=_Schedule(), progress_bar=False)
        venv.close()
        session.finish(self)
