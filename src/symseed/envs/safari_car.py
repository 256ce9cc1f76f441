"""Safari Car (the paper's Sect. II, equations (1)-(2)): a mountain car with two hills.

:func:`step` is the pure, deterministic step function over explicit state; :class:`SafariCarEnv`
is the thin Gymnasium wrapper registered as ``symseed/SafariCar-v0``.
"""

from __future__ import annotations

import math
from typing import Any

from gymnasium import spaces

from symseed.envs.base import StepResult, SymseedEnv
from symseed.envs.spec import StateSpec

F = 0.001  # engine force
G = 0.0025  # gravity
P_MIN, P_MAX = -1.2, 2.4
V_MAX = 0.07
#: start positions are drawn uniformly from this interval (the left valley), with v = 0
START_P = (-0.6, -0.4)


def step(p: float, v: float, a: int) -> tuple[float, float, float, bool]:
    """One transition from (p, v) under action a in {0 left, 1 skip, 2 right}.

    Returns ``(p', v', reward, terminated)``; the reward is that of the new position.
    """
    if p <= 0.6:
        v = v + (a - 1) * F - G * math.cos(3 * p)
    else:
        v = v + (a - 1) * F - G * math.cos(3 * (p - 1.8))
    v = min(max(v, -0.07), 0.07)
    p = p + v
    if p <= -1.2:
        p, v = -1.2, 0.0
    if p >= 2.4:
        p = 2.4
    if p == 2.4:
        reward = 1000.0
    elif 0.6 <= p <= 0.65:
        reward = 1.0
    else:
        reward = -1.0
    return p, v, reward, p >= 2.4


class SafariCarEnv(SymseedEnv):
    """Safari Car: reach the rightmost summit past a rewarding centre hill.

    ## Description
    The car of the paper's Sect. II (a variation of Mountain Car) moves on a track of two hills:
    the centre hill, whose summit region 0.6 <= p <= 0.65 pays a small reward at every step (a
    local optimum), and the rightmost hill, whose top p = 2.4 pays 1000 and ends the episode (the
    global optimum). The engine is too weak to climb directly: the car must build momentum. The
    dynamics are the pure function :func:`symseed.envs.safari_car.step`, equations (1)-(2) of
    the paper with f = 0.001, g = 0.0025: for p <= 0.6,
    ``v' = v + (a - 1) f - g cos(3p)``, else ``v' = v + (a - 1) f - g cos(3(p - 1.8))``; then
    ``v'`` is clipped to [-0.07, 0.07] and ``p' = p + v'``. At the left wall (p' <= -1.2) the car
    stops at (-1.2, 0); positions past the right end are clamped to 2.4.

    ## Action Space
    ``Discrete(3)``: 0 accelerate left, 1 skip (no acceleration), 2 accelerate right.

    ## Observation Space
    ``Box([-1.2, -0.07], [2.4, 0.07], float32)``: the state (p, v) itself, position and velocity.
    The state (``env.unwrapped.state``) is the tuple (p, v) of Python floats, with bounds
    p in [-1.2, 2.4] and v in [-0.07, 0.07] (``symseed.envs.state_spec``).

    ## Rewards
    Equation (2), on the position after the step: 1000 if p' = 2.4; 1 if 0.6 <= p' <= 0.65;
    -1 otherwise.

    ## Starting State
    p uniform in [-0.6, -0.4] (the left valley, as in Mountain Car) and v = 0. Any state inside
    the bounds can be given instead with ``reset(options={"state": (p, v)})``; the paper's
    uniform initialisation is that over the whole state space.

    ## Episode End
    Termination: p' >= 2.4 (the car is on the rightmost summit); ``info["is_success"]`` is True
    exactly then (every step carries ``is_success``). Truncation: after 500 steps
    (``max_episode_steps`` of the registration; an energy-pumping policy, accelerating in the
    direction of v, reaches the summit from the valley in about 150 steps).

    ## Version History
    * v0: initial version.
    """

    ENV_NAME = "SafariCar-v0"
    STATE_SPEC = StateSpec(
        names=("p", "v"), low=(P_MIN, -V_MAX), high=(P_MAX, V_MAX), integer=(False, False)
    )
    MAX_EPISODE_STEPS = 500

    def __init__(self) -> None:
        super().__init__()
        self.action_space = spaces.Discrete(3)

    def _start_state(self) -> tuple[float, float]:
        return (self.np_random.uniform(*START_P), 0.0)

    @classmethod
    def is_terminal(cls, state: tuple[float | int, ...]) -> bool:
        """On the rightmost summit (p >= 2.4), where an episode terminates."""
        return state[0] >= P_MAX

    def step(self, action: Any) -> StepResult:
        a = self._discrete_action(action)
        p, v = self.state
        p, v, reward, terminated = step(p, v, a)
        self.state = (p, v)
        return self._obs(), reward, terminated, False, {"is_success": terminated}
