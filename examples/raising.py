"""Step functions that raise for some inputs, and a Gymnasium environment whose own ``step``
does, for ``symseed partition`` (run from the repository's root). Each path that raises is a
partition of its own, marked ``raises`` (type, message, file, line), with its witness: a state
at which the step really raises.

* ``grid_step(x, y, a)``: a move on a 5 x 5 map of terrain costs; a move past the far edge
  reads the cost table one past its end: ``IndexError``.
* ``thin_slice(x, y)``: ``1 / (x - y)``: ``ZeroDivisionError`` on the diagonal ``x == y``
  alone, a slice of measure zero.
* ``checked_step(p, v, a)``: a car whose step asserts the speed limit: ``AssertionError``.
* ``EdgeGrid-v0`` (``--env examples.raising:EdgeGrid-v0 --state-attr current_state``): a
  treasure map written as third-party grid worlds often are; its observation space
  ``Box(0, SIZE)`` includes ``SIZE``, one past the map's last row and column, so its own step
  raises ``IndexError`` at some states inside the declared bounds.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

SIZE = 5
ROW_COST = (1.0, 2.0, 1.0, 3.0, 1.0)
COL_COST = (0.0, 1.0, 0.0, 2.0, 0.0)
MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1))  # down, right, up, left


def grid_step(x, y, a):
    dx, dy = MOVES[a]
    nx, ny = x + dx, y + dy
    if nx < 0 or ny < 0:  # the near walls stop the move
        return x, y, -1.0
    cost = ROW_COST[nx] + COL_COST[ny]  # past the far edge: IndexError
    return nx, ny, -cost


def thin_slice(x, y):
    return 1.0 / (x - y)


SPEED_LIMIT = 0.07


def checked_step(p, v, a):
    v = v + 0.01 * (a - 1)
    assert abs(v) <= SPEED_LIMIT, "speed over the limit"
    return p + v, v


# --------------------------------------------------------------------------- EdgeGrid-v0

WALL = -10
SEA = np.array([[0, 0, 0, 0],
                [3, 0, 0, 0],
                [WALL, 5, 0, 0],
                [WALL, WALL, 8, 0]])
DIRS = np.array([[-1, 0], [1, 0], [0, -1], [0, 1]], dtype=np.int32)  # up, down, left, right


class EdgeGrid(gym.Env):
    """A small treasure map; the state is ``current_state``, an int32 array (row, column)."""

    metadata = {"render_modes": []}

    def __init__(self) -> None:
        n = SEA.shape[0]
        self.observation_space = spaces.Box(low=0, high=n, shape=(2,), dtype=np.int32)
        self.action_space = spaces.Discrete(4)
        self.current_state = np.array([0, 0], dtype=np.int32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.current_state = np.array([0, 0], dtype=np.int32)
        return self.current_state.copy(), {}

    def _is_valid(self, state) -> bool:
        n = SEA.shape[0]
        if state[0] >= 0 and state[0] < n and state[1] >= 0 and state[1] < n:
            return bool(SEA[state[0], state[1]] != WALL)
        return False

    def step(self, action):
        nxt = self.current_state + DIRS[action]
        if self._is_valid(nxt):
            self.current_state = nxt
        treasure = SEA[self.current_state[0], self.current_state[1]]
        terminal = treasure > 0
        reward = float(treasure) if terminal else -1.0
        return self.current_state.copy(), reward, bool(terminal), False, {}


if "EdgeGrid-v0" not in gym.registry:  # loaded again as a file target: registered once
    gym.register("EdgeGrid-v0", entry_point=EdgeGrid, max_episode_steps=100)
