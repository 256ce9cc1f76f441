"""``symseed/BrakingCar-v0`` and ``symseed/BrakingCarContinuous-v0`` in JAX:
:func:`symseed.envs.braking_car.step`, branch for branch, with the seven decelerations or the
continuous pressure of :func:`symseed.envs.braking_car_continuous.pressure`."""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
from gymnax.environments import environment, spaces

from symseed.envs import braking_car as py, braking_car_continuous as py_continuous
from symseed.envs.jax.base import SeededEnvironment


def step(v: jax.Array, p: jax.Array, a: jax.Array
         ) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array]:
    """:func:`symseed.envs.braking_car.step` with ``jnp.where`` for its branches, the same
    operations in the same order: ``(v', p', reward, terminated)``."""
    stops = v + a * py.DT <= 0.0
    t = jnp.where(stops, -v / a, py.DT)
    v_next = jnp.where(stops, 0.0, v + a * py.DT)
    p_next = p + v * t + 0.5 * a * t * t
    crash = p_next >= py.OBSTACLE
    return (jnp.where(crash, 0.0, v_next), jnp.where(crash, py.OBSTACLE, p_next),
            jnp.where(crash, py.CRASH_REWARD, a), jnp.logical_or(crash, stops))


def pressure(u: jax.Array) -> jax.Array:
    """:func:`symseed.envs.braking_car_continuous.pressure`: u clipped to [-1, 1], linear."""
    u = jnp.minimum(jnp.maximum(u, -1.0), 1.0)
    return py_continuous.PRESSURE_MIN + (u + 1.0) * (
        (py_continuous.PRESSURE_MAX - py_continuous.PRESSURE_MIN) / 2.0)


class BrakingCar(SeededEnvironment[environment.EnvState]):
    """Braking Car (``symseed/BrakingCar-v0``): state (v, p), ``Discrete(7)`` decelerations,
    200 steps (never reached).

    Success: stopped without a crash (termination with p' < 10). Own reset: v in [0, 15] and
    p in [0, 10] uniformly, redrawn while final: the uniform base itself.
    """

    env_id = "symseed/BrakingCar-v0"
    max_steps = py.BrakingCarEnv.MAX_EPISODE_STEPS

    def deceleration(self, action: Any) -> jax.Array:
        return jnp.asarray(py.DECELERATIONS, dtype=jnp.result_type(float))[action]

    def dynamics(self, x: jax.Array, action: Any) -> tuple[jax.Array, jax.Array, jax.Array]:
        v, p, reward, terminated = step(x[0], x[1], self.deceleration(action))
        return jnp.stack([v, p]), reward, terminated

    def is_success(self, x_next: jax.Array, terminated: jax.Array,
                   truncated: jax.Array) -> jax.Array:
        return jnp.logical_and(terminated, x_next[1] < py.OBSTACLE)

    def standard_start(self, key: jax.Array) -> jax.Array:
        return self.uniform_start(key)

    def terminal(self, x: jax.Array) -> jax.Array:
        return jnp.logical_or(x[0] <= 0.0, x[1] >= py.OBSTACLE)

    @property
    def num_actions(self) -> int:
        return len(py.DECELERATIONS)

    def action_space(self, params: Any = None) -> spaces.Discrete | spaces.Box:
        return spaces.Discrete(len(py.DECELERATIONS))


class BrakingCarContinuous(BrakingCar):
    """Braking Car with a continuous pressure (``symseed/BrakingCarContinuous-v0``): the action
    is ``u`` of shape (1,), clipped to [-1, 1]; the deceleration is ``-pressure(u)``, computed
    in the float dtype (the Python env takes ``u`` as a float64)."""

    env_id = "symseed/BrakingCarContinuous-v0"
    max_steps = py_continuous.BrakingCarContinuousEnv.MAX_EPISODE_STEPS

    def deceleration(self, action: Any) -> jax.Array:
        u = jnp.reshape(jnp.asarray(action), (-1,))[0].astype(jnp.result_type(float))
        return -pressure(u)

    @property
    def num_actions(self) -> int:
        return 1

    def action_space(self, params: Any = None) -> spaces.Discrete | spaces.Box:
        return spaces.Box(-1.0, 1.0, (1,), jnp.float32)
