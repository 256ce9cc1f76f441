"""State adapters for Gymnasium's classic-control environments, used unmodified.

None of ``CartPole-v1``, ``Pendulum-v1``, ``MountainCar-v0``, ``MountainCarContinuous-v0`` and
``Acrobot-v1`` can be reset to a given state. An adapter reads and writes the true state
(``env.unwrapped.state``), validated against finite bounds (a :class:`StateSpec`), repairs what
else the environment keeps (CartPole's ``steps_beyond_terminated``, Pendulum's ``last_u``) and
returns a fresh observation. It also defines a success signal for the id.

Bounds (documented here and fixed):

* ``CartPole-v1`` (x, x_dot, theta, theta_dot): x in [-2.4, 2.4] and theta in
  [-0.2094, 0.2094] (12 degrees), the non-terminal region (beyond it the episode is over);
  chosen velocity bounds x_dot in [-3, 3], theta_dot in [-3.5, 3.5] (Gymnasium leaves them
  unbounded). Success: the episode reaches its time limit (truncated) without terminating.
* ``Pendulum-v1`` (theta, theta_dot): theta in [-pi, pi] (Gymnasium's reset range; the
  dynamics never wrap theta, so a state read mid-episode may lie outside it, and the same
  pendulum is theta normalised into [-pi, pi]), theta_dot in [-8, 8] (the environment's clip).
  Success: at the end of the episode (truncation) the pendulum is up-right,
  |normalised theta| <= 0.1 rad and |theta_dot| <= 1 rad/s.
* ``MountainCar-v0`` and ``MountainCarContinuous-v0`` (position, velocity): position in
  [-1.2, 0.6], velocity in [-0.07, 0.07] (the environments' clips). Success: reaching the goal
  (termination).
* ``Acrobot-v1`` (theta1, theta2, theta1_dot, theta2_dot): angles in [-pi, pi] (wrapped by the
  environment), theta1_dot in [-4 pi, 4 pi], theta2_dot in [-9 pi, 9 pi] (its clips). Success:
  the tip reaches the target height (termination).

``set_state`` writes the state as a float64 array (the dtype the environments' own steps
produce) and leaves the ``TimeLimit`` step counter alone: call ``env.reset()`` first to start a
new episode, then ``set_state``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.envs.classic_control import (
    AcrobotEnv,
    CartPoleEnv,
    Continuous_MountainCarEnv,
    MountainCarEnv,
    PendulumEnv,
)
from gymnasium.envs.classic_control.pendulum import angle_normalize

from symseed.envs.base import StepResult, SymseedEnv
from symseed.envs.spec import StateSpec
from symseed.errors import EnvStateError, UsageError

CARTPOLE_THETA_MAX = 12 * 2 * math.pi / 360  # CartPoleEnv.theta_threshold_radians
PENDULUM_UPRIGHT_THETA = 0.1
PENDULUM_UPRIGHT_THETA_DOT = 1.0


class StateAdapter:
    """Gets and sets the true state of one classic-control environment id."""

    env_id: ClassVar[str]
    env_class: ClassVar[type[gym.Env]]
    spec: ClassVar[StateSpec]

    def get_state(self, env: gym.Env) -> tuple[float, ...]:
        """The true state, ``env.unwrapped.state``, as a tuple of floats."""
        state = self._unwrapped(env).state
        if state is None:
            raise EnvStateError(f"{self.env_id}: the environment has no state yet; call reset()")
        return tuple(float(x) for x in state)

    def set_state(self, env: gym.Env, state: Any, *, bounds: bool = True) -> np.ndarray:
        """Validate ``state`` against :attr:`spec` (its bounds too unless ``bounds=False``, for
        a state the environment reached), write it and return the fresh observation."""
        values = self.spec.validate(state, self.env_id, bounds=bounds)
        unwrapped = self._unwrapped(env)
        unwrapped.state = np.array(values, dtype=np.float64)
        self._after_write(unwrapped)
        return self._observe(unwrapped)

    def is_success(self, env: gym.Env, terminated: bool, truncated: bool) -> bool:
        """Whether an episode that ended with these flags (in the current state) succeeded."""
        return bool(terminated)

    def reset_info(self, env: gym.Env, info: dict[str, Any]) -> dict[str, Any]:
        """``info`` of a reset followed by :meth:`set_state`, made the set state's (as is
        here; Taxi's ``action_mask`` is recomputed)."""
        return info

    def is_terminal(self, state: Sequence[float]) -> bool:
        """Does the environment's termination test hold in ``state`` (no episode starts there)?"""
        return False

    def _after_write(self, unwrapped: Any) -> None:
        pass

    def _observe(self, unwrapped: Any) -> np.ndarray:
        return np.array(unwrapped.state, dtype=np.float32)

    def _unwrapped(self, env: gym.Env) -> Any:
        unwrapped = env.unwrapped
        if type(unwrapped) is not self.env_class:
            raise UsageError(
                f"{self.env_id}: the adapter needs a {self.env_class.__name__}, "
                f"got {type(unwrapped).__name__}"
            )
        return unwrapped


class CartPoleAdapter(StateAdapter):
    env_id = "CartPole-v1"
    env_class = CartPoleEnv
    spec = StateSpec(
        names=("x", "x_dot", "theta", "theta_dot"),
        low=(-2.4, -3.0, -CARTPOLE_THETA_MAX, -3.5),
        high=(2.4, 3.0, CARTPOLE_THETA_MAX, 3.5),
        integer=(False, False, False, False),
    )

    def _after_write(self, unwrapped: Any) -> None:
        unwrapped.steps_beyond_terminated = None

    def is_success(self, env: gym.Env, terminated: bool, truncated: bool) -> bool:
        return bool(truncated and not terminated)

    def is_terminal(self, state: Sequence[float]) -> bool:
        x, _x_dot, theta, _theta_dot = state
        return abs(x) > 2.4 or abs(theta) > CARTPOLE_THETA_MAX


class PendulumAdapter(StateAdapter):
    env_id = "Pendulum-v1"
    env_class = PendulumEnv
    spec = StateSpec(
        names=("theta", "theta_dot"),
        low=(-math.pi, -8.0),
        high=(math.pi, 8.0),
        integer=(False, False),
    )

    def _after_write(self, unwrapped: Any) -> None:
        unwrapped.last_u = None

    def _observe(self, unwrapped: Any) -> np.ndarray:
        obs: np.ndarray = unwrapped._get_obs()
        return obs

    def is_success(self, env: gym.Env, terminated: bool, truncated: bool) -> bool:
        if not (terminated or truncated):
            return False
        theta, theta_dot = self._unwrapped(env).state
        return bool(
            abs(angle_normalize(theta)) <= PENDULUM_UPRIGHT_THETA
            and abs(theta_dot) <= PENDULUM_UPRIGHT_THETA_DOT
        )


_MOUNTAIN_CAR_SPEC = StateSpec(
    names=("position", "velocity"),
    low=(-1.2, -0.07),
    high=(0.6, 0.07),
    integer=(False, False),
)


class MountainCarAdapter(StateAdapter):
    env_id = "MountainCar-v0"
    env_class: ClassVar[type[gym.Env]] = MountainCarEnv
    spec = _MOUNTAIN_CAR_SPEC
    goal_position = 0.5  # MountainCarEnv's default goal (goal_velocity 0)

    def is_terminal(self, state: Sequence[float]) -> bool:
        return state[0] >= self.goal_position and state[1] >= 0.0


class MountainCarContinuousAdapter(MountainCarAdapter):
    env_id = "MountainCarContinuous-v0"
    env_class = Continuous_MountainCarEnv
    spec = _MOUNTAIN_CAR_SPEC
    goal_position = 0.45  # Continuous_MountainCarEnv's default goal (goal_velocity 0)


class AcrobotAdapter(StateAdapter):
    env_id = "Acrobot-v1"
    env_class = AcrobotEnv
    spec = StateSpec(
        names=("theta1", "theta2", "theta1_dot", "theta2_dot"),
        low=(-math.pi, -math.pi, -AcrobotEnv.MAX_VEL_1, -AcrobotEnv.MAX_VEL_2),
        high=(math.pi, math.pi, AcrobotEnv.MAX_VEL_1, AcrobotEnv.MAX_VEL_2),
        integer=(False, False, False, False),
    )

    def _observe(self, unwrapped: Any) -> np.ndarray:
        obs: np.ndarray = unwrapped._get_ob()
        return obs

    def is_terminal(self, state: Sequence[float]) -> bool:
        theta1, theta2 = state[0], state[1]
        return bool(-math.cos(theta1) - math.cos(theta2 + theta1) > 1.0)


#: one adapter per classic-control id
ADAPTERS: dict[str, StateAdapter] = {
    a.env_id: a
    for a in (
        CartPoleAdapter(),
        PendulumAdapter(),
        MountainCarAdapter(),
        MountainCarContinuousAdapter(),
        AcrobotAdapter(),
    )
}
_BY_CLASS: dict[type, StateAdapter] = {a.env_class: a for a in ADAPTERS.values()}


#: more adapters, found by instance (:func:`register_lookup`): the toy-text ones
#: (:mod:`symseed.envs.toy_text`), each with the ids it serves
_LOOKUPS: list[tuple[tuple[str, ...], Callable[[gym.Env], StateAdapter | None]]] = []


def register_lookup(ids: Sequence[str], lookup: Callable[[gym.Env], StateAdapter | None]
                    ) -> None:
    """Let :func:`adapter_for` find the adapters of ``ids`` with ``lookup(env)`` (None: not
    one of them), for adapters of a module built on this one."""
    _LOOKUPS.append((tuple(ids), lookup))


def adapter_for(env: gym.Env) -> StateAdapter:
    """The adapter of a classic-control environment (looked up by its unwrapped class) or of
    one of :func:`register_lookup` (the toy-text ids: by the instance's id, its map checked)."""
    adapter = _BY_CLASS.get(type(env.unwrapped))
    if adapter is None:
        for _ids, lookup in _LOOKUPS:
            found = lookup(env)
            if found is not None:
                return found
        known = [*ADAPTERS, *(i for ids, _ in _LOOKUPS for i in ids)]
        raise UsageError(
            f"no state adapter for {type(env.unwrapped).__name__}; adapters exist for "
            f"{', '.join(known)}"
        )
    return adapter


class SuccessInfo(gym.Wrapper):
    """Adds ``info["is_success"]`` to a classic-control environment's steps.

    Wrap the made environment (outside its ``TimeLimit``, which decides truncation), e.g.
    ``SuccessInfo(gym.make("CartPole-v1"))``: ``is_success`` is the adapter's success signal at
    the end of an episode and False before (the toy-text ids too: :mod:`symseed.envs.toy_text`).
    Symseed environments set ``is_success`` themselves and pass through unchanged.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._adapter = None if isinstance(env.unwrapped, SymseedEnv) else adapter_for(env)

    def step(self, action: Any) -> StepResult:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._adapter is not None:
            ended = terminated or truncated
            info = dict(info)
            info["is_success"] = ended and self._adapter.is_success(self.env, terminated, truncated)
        return obs, reward, terminated, truncated, info
