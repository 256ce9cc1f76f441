"""``symseed/SafariCar-v0`` in JAX: :func:`symseed.envs.safari_car.step`, branch for branch."""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
from gymnax.environments import environment, spaces

from symseed.envs import safari_car as py
from symseed.envs.jax.base import SeededEnvironment


def step(p: jax.Array, v: jax.Array, a: jax.Array
         ) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array]:
    """:func:`symseed.envs.safari_car.step` with ``jnp.where`` for its branches, the same
    operations in the same order: ``(p', v', reward, terminated)``."""
    push = (a - 1) * py.F
    v = jnp.where(p <= 0.6, v + push - py.G * jnp.cos(3 * p),
                  v + push - py.G * jnp.cos(3 * (p - 1.8)))
    v = jnp.minimum(jnp.maximum(v, -0.07), 0.07)
    p = p + v
    wall = p <= -1.2
    p = jnp.where(wall, -1.2, p)
    v = jnp.where(wall, 0.0, v)
    p = jnp.where(p >= 2.4, 2.4, p)
    reward = jnp.where(p == 2.4, 1000.0,
                       jnp.where(jnp.logical_and(p >= 0.6, p <= 0.65), 1.0, -1.0))
    return p, v, reward, p >= 2.4


class SafariCar(SeededEnvironment[environment.EnvState]):
    """Safari Car (``symseed/SafariCar-v0``): state (p, v), ``Discrete(3)``, 500 steps.

    Success (``info["is_success"]``): termination, on the rightmost summit p >= 2.4. Own
    reset: p uniform in [-0.6, -0.4], v = 0.
    """

    env_id = "symseed/SafariCar-v0"
    max_steps = py.SafariCarEnv.MAX_EPISODE_STEPS

    def dynamics(self, x: jax.Array, action: Any) -> tuple[jax.Array, jax.Array, jax.Array]:
        p, v, reward, terminated = step(x[0], x[1], jnp.asarray(action))
        return jnp.stack([p, v]), reward, terminated

    def standard_start(self, key: jax.Array) -> jax.Array:
        p = jax.random.uniform(key, (), dtype=jnp.result_type(float),
                               minval=py.START_P[0], maxval=py.START_P[1])
        return jnp.stack([p, jnp.zeros_like(p)])

    def terminal(self, x: jax.Array) -> jax.Array:
        return x[0] >= py.P_MAX

    @property
    def num_actions(self) -> int:
        return 3

    def action_space(self, params: Any = None) -> spaces.Discrete:
        return spaces.Discrete(3)
