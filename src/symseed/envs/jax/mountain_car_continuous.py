"""``MountainCarContinuous-v0`` in JAX, written here: gymnax's port differs from Gymnasium.

gymnax's :class:`~gymnax.environments.classic_control.continuous_mountain_car.
ContinuousMountainCar` zeroes the velocity at the goal when it is negative, where Gymnasium
zeroes it at the left wall (``position == min_position and velocity < 0``); it squares the
float32 action in float32 for the reward; and it keeps the state in the float dtype, where
Gymnasium stores every new state as float32. This port follows Gymnasium's ``step`` line by
line, including its float32 arithmetic under NumPy 2's rules (NEP 50: a Python float meeting a
float32 is cast to float32):

* an unclipped float32 force: ``force * power`` and the subtraction of
  ``0.0025 * cos(3 position)`` are done in float32, the cosine itself in the state's dtype;
  a clipped force is the Python float -1.0 or 1.0 and the whole increment is done in the
  state's dtype;
* the velocity and position updates, clips, the wall rule, the termination
  (position >= 0.45 and velocity >= 0) and the reward (100 on termination, less
  ``0.1 action^2`` with the unclipped action, in the state's dtype: Gymnasium's
  ``math.pow(action, 2)`` is exact for a float32 action) are computed before
  rounding; then the state is rounded to float32, as ``np.array(..., dtype=np.float32)`` does.

From a float64 state (as :func:`symseed.envs.set_state` writes) in x64 mode the step is
Gymnasium's exactly. From its own float32-rounded state Gymnasium computes ``3 * position`` in
float32, this port in the state's dtype: they agree to float32 rounding.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
from gymnax.environments import environment, spaces

from symseed.envs.adapters import MountainCarContinuousAdapter
from symseed.envs.jax.base import SeededEnvironment

ENV_ID = "MountainCarContinuous-v0"
MIN_ACTION, MAX_ACTION = -1.0, 1.0
MIN_POSITION, MAX_POSITION = -1.2, 0.6
MAX_SPEED = 0.07
GOAL_POSITION = MountainCarContinuousAdapter.goal_position  # 0.45
GOAL_VELOCITY = 0.0
POWER = 0.0015
START_POSITION = (-0.6, -0.4)


def step(position: jax.Array, velocity: jax.Array, action: jax.Array
         ) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array]:
    """Gymnasium's ``Continuous_MountainCarEnv.step`` (module docstring): ``(position',
    velocity', reward, terminated)``, the new state rounded to float32 (in the state's
    dtype)."""
    a = jnp.reshape(action, (-1,))[0]
    dtype = position.dtype
    gravity = 0.0025 * jnp.cos(3 * position)
    unclipped = (a * POWER - gravity.astype(a.dtype)).astype(dtype)
    clipped = jnp.where(a < MIN_ACTION, MIN_ACTION, MAX_ACTION).astype(dtype) * POWER - gravity
    velocity = velocity + jnp.where(jnp.logical_or(a < MIN_ACTION, a > MAX_ACTION),
                                    clipped, unclipped)
    velocity = jnp.where(velocity > MAX_SPEED, MAX_SPEED, velocity)
    velocity = jnp.where(velocity < -MAX_SPEED, -MAX_SPEED, velocity)
    position = position + velocity
    position = jnp.where(position > MAX_POSITION, MAX_POSITION, position)
    position = jnp.where(position < MIN_POSITION, MIN_POSITION, position)
    velocity = jnp.where(jnp.logical_and(position == MIN_POSITION, velocity < 0), 0.0, velocity)
    terminated = jnp.logical_and(position >= GOAL_POSITION, velocity >= GOAL_VELOCITY)
    a_wide = a.astype(dtype)
    reward = jnp.where(terminated, 100.0, 0.0) - a_wide * a_wide * 0.1
    return (position.astype(jnp.float32).astype(dtype),
            velocity.astype(jnp.float32).astype(dtype), reward, terminated)


class MountainCarContinuous(SeededEnvironment[environment.EnvState]):
    """MountainCarContinuous-v0: state (position, velocity), ``Box(-1, 1, (1,))`` force,
    999 steps.

    Success: termination (the goal). Own reset: position uniform in [-0.6, -0.4], velocity 0.
    """

    env_id = ENV_ID
    max_steps = 999

    def dynamics(self, x: jax.Array, action: Any) -> tuple[jax.Array, jax.Array, jax.Array]:
        position, velocity, reward, terminated = step(x[0], x[1], jnp.asarray(action))
        return jnp.stack([position, velocity]), reward, terminated

    def standard_start(self, key: jax.Array) -> jax.Array:
        position = jax.random.uniform(key, (), dtype=jnp.result_type(float),
                                      minval=START_POSITION[0], maxval=START_POSITION[1])
        return jnp.stack([position, jnp.zeros_like(position)])

    def terminal(self, x: jax.Array) -> jax.Array:
        return jnp.logical_and(x[0] >= GOAL_POSITION, x[1] >= GOAL_VELOCITY)

    @property
    def num_actions(self) -> int:
        return 1

    def action_space(self, params: Any = None) -> spaces.Box:
        return spaces.Box(MIN_ACTION, MAX_ACTION, (1,), jnp.float32)

