"""Environments written the way third-party Gymnasium environments usually are, for
``symseed partition --env examples.third_party_envs:ID --state-attr NAME`` (run from the
repository's root). Importing this module registers them (Gymnasium's ``module:ID`` syntax).

* ``TupleGrid-v0``: a 6 x 6 grid world keeping its position in ``self.agent_pos``, a tuple;
  walls from a set of cells, the goal in a corner. Observation ``Tuple(Discrete(6), Discrete(6))``.
* ``ArrayGrid-v0``: Gymnasium's own tutorial grid world: ``self._agent_location`` and
  ``self._target_location`` int32 arrays, ``np.clip`` moves, ``np.array_equal`` goal test,
  a ``Dict`` observation with ``agent`` and ``target`` boxes.
* ``TableGrid-v0``: a plain int state ``self.s`` and a transition table ``self.P[s][a]``
  (next state, reward, done), slippery: with probability ``slip`` (0.1) the move is random
  (``self.np_random.random()``, ``self.np_random.integers(4)``).
* ``Puck-v0``: a physics puck on a table, ``self.pos`` and ``self.vel`` float64 arrays,
  Euler steps, friction, a wall bounce, reward ``-float(math.hypot(...))`` and a goal radius.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

SIZE = 6
WALLS = frozenset({(1, 1), (1, 2), (3, 3), (4, 3), (2, 4)})
MOVES = ((0, -1), (0, 1), (-1, 0), (1, 0))  # up, down, left, right


class TupleGrid(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self) -> None:
        self.observation_space = spaces.Tuple((spaces.Discrete(SIZE), spaces.Discrete(SIZE)))
        self.action_space = spaces.Discrete(4)
        self.goal = (SIZE - 1, SIZE - 1)
        self.agent_pos = (0, 0)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.agent_pos = (0, 0)
        return self.agent_pos, {}

    def step(self, action):
        dx, dy = MOVES[action]
        x, y = self.agent_pos
        nx, ny = min(max(x + dx, 0), SIZE - 1), min(max(y + dy, 0), SIZE - 1)
        if (nx, ny) not in WALLS:
            self.agent_pos = (nx, ny)
        done = self.agent_pos == self.goal
        return self.agent_pos, (1.0 if done else -0.01), done, False, {}


class ArrayGrid(gym.Env):
    """After Gymnasium's "Create a custom environment" tutorial (GridWorldEnv)."""

    metadata = {"render_modes": []}

    def __init__(self, size: int = 5) -> None:
        self.size = size
        self._agent_location = np.array([-1, -1], dtype=np.int32)
        self._target_location = np.array([-1, -1], dtype=np.int32)
        self.observation_space = spaces.Dict({
            "agent": spaces.Box(0, size - 1, shape=(2,), dtype=int),
            "target": spaces.Box(0, size - 1, shape=(2,), dtype=int),
        })
        self.action_space = spaces.Discrete(4)
        self._action_to_direction = {
            0: np.array([1, 0]), 1: np.array([0, 1]), 2: np.array([-1, 0]), 3: np.array([0, -1])}

    def _get_obs(self):
        return {"agent": self._agent_location, "target": self._target_location}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._agent_location = self.np_random.integers(0, self.size, size=2, dtype=np.int32)
        self._target_location = self._agent_location
        while np.array_equal(self._target_location, self._agent_location):
            self._target_location = self.np_random.integers(0, self.size, size=2, dtype=np.int32)
        return self._get_obs(), {}

    def step(self, action):
        direction = self._action_to_direction[action]
        self._agent_location = np.clip(self._agent_location + direction, 0, self.size - 1)
        terminated = np.array_equal(self._agent_location, self._target_location)
        reward = 1 if terminated else 0
        return self._get_obs(), reward, terminated, False, {}


class TableGrid(gym.Env):
    """A 4 x 4 grid as a table: ``P[s][a] = (next state, reward, done)``."""

    metadata = {"render_modes": []}
    N = 4

    def __init__(self, slip: float = 0.1) -> None:
        n = self.N
        self.slip = slip
        self.observation_space = spaces.Discrete(n * n)
        self.action_space = spaces.Discrete(4)
        self.P = {}
        for s in range(n * n):
            r, c = divmod(s, n)
            self.P[s] = {}
            for a, (dc, dr) in enumerate(MOVES):
                nr, nc = min(max(r + dr, 0), n - 1), min(max(c + dc, 0), n - 1)
                ns = nr * n + nc
                done = ns == n * n - 1
                self.P[s][a] = (ns, 1.0 if done else 0.0, done)
        self.s = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return self.s, {}

    def step(self, a):
        if self.np_random.random() < self.slip:
            a = int(self.np_random.integers(4))
        self.s, reward, done = self.P[self.s][a]
        return self.s, reward, done, False, {}


class Puck(gym.Env):
    """A puck pushed on a table: Euler steps, friction, bounces off the walls at |x| = 1."""

    metadata = {"render_modes": []}
    DT = 0.1
    FRICTION = 0.9
    GOAL = (0.5, 0.5)

    def __init__(self) -> None:
        self.observation_space = spaces.Box(np.array([-1.0, -1.0, -1.0, -1.0]),
                                            np.array([1.0, 1.0, 1.0, 1.0]), dtype=np.float64)
        self.action_space = spaces.Discrete(5)
        self.pos = np.zeros(2)
        self.vel = np.zeros(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = self.np_random.uniform(-1, 1, size=2)
        self.vel = np.zeros(2)
        return np.concatenate([self.pos, self.vel]), {}

    def step(self, action):
        push = (np.zeros(2), np.array([0.5, 0.0]), np.array([-0.5, 0.0]),
                np.array([0.0, 0.5]), np.array([0.0, -0.5]))[action]
        vel = (self.vel + push * self.DT) * self.FRICTION
        pos = self.pos + vel * self.DT
        for i in range(2):
            if pos[i] > 1.0:
                pos[i], vel[i] = 1.0, -vel[i]
            elif pos[i] < -1.0:
                pos[i], vel[i] = -1.0, -vel[i]
        self.pos, self.vel = pos, vel
        dist = float(math.hypot(pos[0] - self.GOAL[0], pos[1] - self.GOAL[1]))
        terminated = dist < 0.2
        return np.concatenate([pos, vel]), -dist, terminated, False, {}


for _id, _cls in (("TupleGrid-v0", TupleGrid), ("ArrayGrid-v0", ArrayGrid),
                  ("TableGrid-v0", TableGrid), ("Puck-v0", Puck)):
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_cls, max_episode_steps=100)
