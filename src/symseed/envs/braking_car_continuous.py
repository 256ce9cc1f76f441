"""Braking Car with a continuous braking pressure (for SAC and TD3).

The dynamics are :func:`symseed.envs.braking_car.step`, unchanged; only the action differs.
Registered as ``symseed/BrakingCarContinuous-v0``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from symseed.envs import braking_car
from symseed.envs.base import StepResult, SymseedEnv

#: the range of the braking pressure b (m/s^2); the deceleration is a = -b. The same extremes
#: as the discrete decelerations; b > 0 keeps the stopping time -v/a finite.
PRESSURE_MIN, PRESSURE_MAX = 0.001, 10.0


def pressure(u: float) -> float:
    """The braking pressure of the normalised action u in [-1, 1] (clipped to it): linear,
    from 0.001 at u = -1 to 10 at u = 1."""
    u = min(max(u, -1.0), 1.0)
    return PRESSURE_MIN + (u + 1.0) * ((PRESSURE_MAX - PRESSURE_MIN) / 2.0)


class BrakingCarContinuousEnv(SymseedEnv):
    """Braking Car with a continuous braking pressure: stop before the obstacle, braking least.

    ## Description
    The car of ``symseed/BrakingCar-v0`` (same state, bounds, dynamics, rewards and start
    distribution: see :class:`symseed.envs.braking_car.BrakingCarEnv`), but the deceleration is
    chosen from a continuous range: the action sets the braking pressure b and the deceleration
    is a = -b, applied by :func:`symseed.envs.braking_car.step`.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: the normalised braking pressure u (symmetric and normalised,
    as Stable-Baselines3 recommends for SAC and TD3). The pressure in m/s^2 is linear in u:
    ``b = 0.001 + (u + 1) * 9.999 / 2``, from 0.001 at u = -1 to 10 at u = 1 (the extremes of
    the discrete decelerations; :func:`symseed.envs.braking_car_continuous.pressure`). Values
    of u outside [-1, 1] are clipped to it (as Pendulum clips its torque).

    ## Observation Space
    ``Box([0, 0], [15, 10], float32)``: the state (v, p), v in [0, 15], p in [0, 10].

    ## Rewards
    -100 for a crash (p' >= 10), else -b (the deceleration a of the step, in [-10, -0.001]).

    ## Starting State
    v uniform in [0, 15] and p uniform in [0, 10], resampled until v > 0 and p < 10; or the state
    given with ``reset(options={"state": (v, p)})``.

    ## Episode End
    Termination: the car has stopped (v' = 0) or crashed. ``info["is_success"]`` is True when it
    has stopped without a crash. Truncation at 200 steps never triggers (episodes end within
    100 steps since b >= 0.001; see ``BrakingCarEnv``).

    ## Version History
    * v0: initial version.
    """

    ENV_NAME = "BrakingCarContinuous-v0"
    STATE_SPEC = braking_car.STATE_SPEC
    MAX_EPISODE_STEPS = braking_car.BrakingCarEnv.MAX_EPISODE_STEPS

    def __init__(self) -> None:
        super().__init__()
        self.action_space = spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float32)

    def _start_state(self) -> tuple[float, float]:
        return braking_car.start_state(self.np_random)

    @classmethod
    def is_terminal(cls, state: tuple[float | int, ...]) -> bool:
        """Stopped (v = 0) or at the obstacle (p >= 10), as ``BrakingCar-v0``."""
        return braking_car.is_final(state)

    def step(self, action: Any) -> StepResult:
        u = action.reshape(-1) if isinstance(action, np.ndarray) else action
        if isinstance(u, (np.ndarray, list, tuple)):
            if len(u) != 1:
                raise ValueError(f"{self.ENV_NAME}: action {action!r} must hold one value")
            u = u[0]
        if isinstance(u, np.generic):  # a concrete numpy number: compute in float64
            u = u.item()
        v, p = self.state
        v, p, reward, terminated = braking_car.step(v, p, -pressure(u))
        self.state = (v, p)
        success = terminated and p < braking_car.OBSTACLE
        return self._obs(), reward, terminated, False, {"is_success": success}
