"""Braking Car (Varshosaz et al., ICFP 2023; symsim's ``examples/concrete/braking/Car.scala``).

:func:`step` is the pure, deterministic dynamics over explicit state, with the deceleration as a
number; :class:`BrakingCarEnv` is the thin Gymnasium wrapper with the seven discrete
decelerations of symsim, registered as ``symseed/BrakingCar-v0``. The continuous variant
(:mod:`symseed.envs.braking_car_continuous`) reuses :func:`step`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from symseed.envs.base import StepResult, SymseedEnv
from symseed.envs.spec import StateSpec

OBSTACLE = 10.0  # position of the obstacle
DT = 2.0  # length of a step, in seconds
CRASH_REWARD = -100.0
V_MAX = 15.0
#: the decelerations of symsim's car, indexed by the discrete action
DECELERATIONS = (-10.0, -5.0, -2.5, -0.5, -0.05, -0.01, -0.001)

STATE_SPEC = StateSpec(
    names=("v", "p"), low=(0.0, 0.0), high=(V_MAX, OBSTACLE), integer=(False, False)
)


def step(v: float, p: float, a: float) -> tuple[float, float, float, bool]:
    """One 2-second step of a car at speed v and position p braking with deceleration a < 0.

    Returns ``(v', p', reward, terminated)``. The car brakes for ``t = min(-v/a, 2)`` seconds of
    uniform deceleration (it stops at ``t = -v/a`` if that comes first), travelling
    ``v t + a t^2 / 2``. Reaching the obstacle (p' >= 10) is a crash: the car ends at (0, 10)
    with reward -100. Otherwise the reward is a (less braking is better) and the episode ends
    when the car has stopped (v' = 0).
    """
    if v + a * DT <= 0.0:  # the car stops within the step, at t = -v / a <= DT
        t = -v / a
        v_next = 0.0
        stopped = True
    else:
        t = DT
        v_next = v + a * DT
        stopped = False
    p_next = p + v * t + 0.5 * a * t * t
    if p_next >= OBSTACLE:
        return 0.0, OBSTACLE, CRASH_REWARD, True
    return v_next, p_next, a, stopped


def is_final(state: Sequence[float]) -> bool:
    """Stopped (v <= 0) or at the obstacle (p >= 10): where every episode ends."""
    return state[0] <= 0.0 or state[1] >= OBSTACLE


def start_state(np_random: np.random.Generator) -> tuple[float, float]:
    """v uniform in [0, 15], p uniform in [0, 10], resampled until non-final (v > 0, p < 10)."""
    while True:
        v = np_random.uniform(0.0, V_MAX)
        p = np_random.uniform(0.0, OBSTACLE)
        if v > 0.0 and p < OBSTACLE:
            return (v, p)


class BrakingCarEnv(SymseedEnv):
    """Braking Car: stop before the obstacle with the least braking pressure.

    ## Description
    A car at speed v (m/s) and position p (m, distance travelled) drives towards an obstacle at
    p = 10 and brakes, every 2 s, with one of seven decelerations (symsim's car). The dynamics
    are the pure function :func:`symseed.envs.braking_car.step`:
    ``t = min(-v/a, 2)``, ``p' = p + v t + a t^2 / 2``, ``v' = v + a t``; p' >= 10 is a crash.
    The stopping case is decided exactly as ``v + 2a <= 0`` and sets v' = 0 exactly (symsim's
    ``max(v + a t, 0)`` with ``t = -v/a`` can leave a float residue of 1e-17).

    ## Action Space
    ``Discrete(7)``: the deceleration a in m/s^2 is ``DECELERATIONS[action]``, i.e. 0: -10,
    1: -5, 2: -2.5, 3: -0.5, 4: -0.05, 5: -0.01, 6: -0.001.

    ## Observation Space
    ``Box([0, 0], [15, 10], float32)``: the state (v, p) itself, in symsim's order. The state
    (``env.unwrapped.state``) is the tuple (v, p) of Python floats with bounds v in [0, 15] (the
    start speeds; the car never speeds up) and p in [0, 10] (the obstacle; positions are clamped
    to it on a crash).

    ## Rewards
    -100 for a crash, else the deceleration a of the step (between -10 and -0.001).

    ## Starting State
    v uniform in [0, 15] and p uniform in [0, 10], resampled until non-final (v > 0 and p < 10):
    the same distribution as symsim's p ~ U(0, 20) resampled until p < 10. Any state in the
    bounds can be given with ``reset(options={"state": (v, p)})``.

    ## Episode End
    Termination: the car has stopped (v' = 0) or crashed (p' >= 10, then v' = 0 and p' = 10).
    ``info["is_success"]`` is True when the car has stopped without a crash (every step carries
    it). Truncation at 200 steps (``max_episode_steps``) is a safety net that never triggers: a
    step that does not stop the car has v > 2|a| >= 0.002, so it lowers v by 2|a| >= 0.002 and
    advances p by 2v - 2|a| > v; the j-th last such step has v > 0.002 j, and n of them travel
    more than 0.001 n (n + 1) < 10 m, so n <= 99 and every episode ends within 100 steps.

    ## Version History
    * v0: initial version.
    """

    ENV_NAME = "BrakingCar-v0"
    STATE_SPEC = STATE_SPEC
    #: never reached: an episode ends by itself within 100 steps (see above)
    MAX_EPISODE_STEPS = 200

    def __init__(self) -> None:
        super().__init__()
        self.action_space = spaces.Discrete(len(DECELERATIONS))

    def _start_state(self) -> tuple[float, float]:
        return start_state(self.np_random)

    @classmethod
    def is_terminal(cls, state: tuple[float | int, ...]) -> bool:
        """Stopped (v = 0) or at the obstacle (p >= 10): the final states the start
        distribution resamples too."""
        return is_final(state)

    def step(self, action: Any) -> StepResult:
        a = DECELERATIONS[self._discrete_action(action)]
        v, p = self.state
        v, p, reward, terminated = step(v, p, a)
        self.state = (v, p)
        success = terminated and p < OBSTACLE
        return self._obs(), reward, terminated, False, {"is_success": success}
