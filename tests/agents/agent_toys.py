"""Tiny environments with known optimal policies, for the learners' tests.

* Chain: positions 0..N-1 on a line, actions 0 left / 1 right, the episode ends at N-1 with
  reward 10; every other step costs 1. Optimal: always right.
* Room: an 8 x 8 grid, actions 0 up / 1 down / 2 left / 3 right, the goal (7, 7) pays 10 and
  ends the episode, every other step costs 1. Optimal: any move that brings the Manhattan
  distance to the goal down by one (down or right, whichever stays in the grid).
* Bandit (continuous action, for SAC/TD3): state x in [-1, 1], one step per episode, reward
  -(u - x/2)^2. Optimal: u = x/2.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from symseed.agents.learner import Session, Task
from symseed.agents.metrics import lattice_or_bins
from symseed.envs.spec import StateSpec


class UniformStarts:
    """Uniform non-terminal starts (code -1)."""

    def __init__(self, spec: StateSpec, terminal=lambda s: False) -> None:
        self.spec, self.terminal = spec, terminal

    def sample(self, rng):
        while True:
            s = tuple(
                int(rng.integers(lo, hi + 1)) if is_int else float(rng.uniform(lo, hi))
                for lo, hi, is_int in zip(self.spec.low, self.spec.high, self.spec.integer)
            )
            if not self.terminal(s):
                return s, -1


# -- chain --------------------------------------------------------------------------------
CHAIN_N = 6


class ChainDynamics:
    n_actions = 2

    def step(self, states, actions, rng):
        x = np.clip(states[:, 0] + np.where(actions == 1, 1, -1), 0, CHAIN_N - 1)
        done = x == CHAIN_N - 1
        return x[:, None].astype(float), np.where(done, 10.0, -1.0), done, done

    def success_at_truncation(self, states):
        return np.zeros(len(states), dtype=bool)


class ChainEnv(gym.Env):
    def __init__(self, starts=None):
        self.observation_space = gym.spaces.Box(0.0, 1.0, (1,), np.float32)
        self.action_space = gym.spaces.Discrete(2)
        self.starts = starts
        self.state = (0,)

    def _obs(self):
        return np.array([self.state[0] / (CHAIN_N - 1)], dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if self.starts is not None:
            self.state, code = self.starts.sample(self.np_random)
        else:
            self.state, code = (0,), -1
        return self._obs(), {"symseed": "uniform" if code < 0 else code}

    def step(self, action):
        s = np.array([self.state], dtype=float)
        nxt, r, done, succ = ChainDynamics().step(s, np.array([int(action)]), None)
        self.state = (int(nxt[0, 0]),)
        return self._obs(), float(r[0]), bool(done[0]), False, {"is_success": bool(succ[0])}


def _get(env):
    return tuple(env.unwrapped.state)


def _set(env, state):
    env.unwrapped.state = tuple(int(v) if isinstance(v, (int, np.integer)) or float(v).is_integer()
                                else float(v) for v in state)
    return env.unwrapped._obs()


def make_task(name: str) -> Task:
    if name == "chain":
        spec = StateSpec(("x",), (0,), (CHAIN_N - 1,), (True,))
        starts = UniformStarts(spec, lambda s: s[0] == CHAIN_N - 1)
        make = lambda: gym.wrappers.TimeLimit(ChainEnv(), 50)  # noqa: E731
        make_train = lambda: gym.wrappers.TimeLimit(ChainEnv(starts), 50)  # noqa: E731
        return Task("test/Chain", spec, gym.spaces.Discrete(2), 50, make, make_train, _get, _set,
                    starts, lattice_or_bins(spec, 1), ChainDynamics())
    if name == "room":
        spec = StateSpec(("r", "c"), (0, 0), (ROOM - 1, ROOM - 1), (True, True))
        starts = UniformStarts(spec, lambda s: s == (ROOM - 1, ROOM - 1))
        return Task("test/Room", spec, gym.spaces.Discrete(4), 100, None, None, _get, _set,
                    starts, lattice_or_bins(spec, 1), RoomDynamics())
    if name == "bandit":
        spec = StateSpec(("x",), (-1.0,), (1.0,), (False,))
        starts = UniformStarts(spec)
        make = lambda: gym.wrappers.TimeLimit(BanditEnv(), 1)  # noqa: E731
        make_train = lambda: gym.wrappers.TimeLimit(BanditEnv(starts), 1)  # noqa: E731
        return Task("test/Bandit", spec, gym.spaces.Box(-1, 1, (1,), np.float32), 1, make,
                    make_train, _get, _set, starts, lattice_or_bins(spec, 10), None)
    raise KeyError(name)


# -- room ---------------------------------------------------------------------------------
ROOM = 8


class RoomDynamics:
    n_actions = 4
    _dr = np.array([-1, 1, 0, 0])
    _dc = np.array([0, 0, -1, 1])

    def step(self, states, actions, rng):
        r = np.clip(states[:, 0] + self._dr[actions], 0, ROOM - 1)
        c = np.clip(states[:, 1] + self._dc[actions], 0, ROOM - 1)
        done = (r == ROOM - 1) & (c == ROOM - 1)
        return np.stack([r, c], 1).astype(float), np.where(done, 10.0, -1.0), done, done

    def success_at_truncation(self, states):
        return np.zeros(len(states), dtype=bool)


def room_policy_is_optimal(learner) -> list[tuple[int, int]]:
    """The non-goal cells whose greedy move does not shorten the distance to the goal."""
    cells = [(r, c) for r in range(ROOM) for c in range(ROOM) if (r, c) != (ROOM - 1, ROOM - 1)]
    actions = learner.greedy(np.array(cells, dtype=float))
    bad = []
    for (r, c), a in zip(cells, actions):
        nr = min(max(r + RoomDynamics._dr[a], 0), ROOM - 1)
        nc = min(max(c + RoomDynamics._dc[a], 0), ROOM - 1)
        if (ROOM - 1 - nr) + (ROOM - 1 - nc) != (ROOM - 1 - r) + (ROOM - 1 - c) - 1:
            bad.append((r, c))
    return bad


# -- bandit -------------------------------------------------------------------------------
class BanditEnv(gym.Env):
    def __init__(self, starts=None):
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.starts = starts
        self.state = (0.0,)

    def _obs(self):
        return np.array(self.state, dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if self.starts is not None:
            self.state, _ = self.starts.sample(self.np_random)
        else:
            self.state = (float(self.np_random.uniform(-1, 1)),)
        return self._obs(), {"symseed": "uniform"}

    def step(self, action):
        u = float(np.asarray(action).reshape(-1)[0])
        r = -((u - self.state[0] / 2) ** 2)
        return self._obs(), r, True, False, {"is_success": abs(u - self.state[0] / 2) < 0.1}


def session_for(task: Task, *, episodes: int | None = None, steps: int | None = None,
                evaluate: Any = None, eval_every: int = 0) -> Session:
    return Session(task, budget_steps=steps, episodes=episodes, eval_every=eval_every,
                   eval_unit="episodes", evaluate=evaluate)
