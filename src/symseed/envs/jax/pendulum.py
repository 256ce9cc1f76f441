"""``Pendulum-v1`` in JAX: gymnax's dynamics and reward, with Gymnasium's success rule.

gymnax's :class:`~gymnax.environments.classic_control.pendulum.Pendulum` computes Gymnasium's
step with the same constants and the same operations, the torque clipped to [-2, 2] and the
angle normalised only in the reward, as Gymnasium (``theta`` itself is never wrapped); its reset
draws theta in [-pi, pi] and theta_dot in [-1, 1] as Gymnasium's; the observation is
(cos theta, sin theta, theta_dot). Both time-limit at 200 steps and never terminate. Used
here: its ``step_env`` for the next state and the reward (its constants as Python floats, so a
float32 torque is squared and scaled in float32, as NumPy does in Gymnasium). One last-bit
difference remains, in the reward: Gymnasium squares NumPy scalars
(``angle_normalize(th) ** 2`` and ``thdot ** 2`` in float64, ``u ** 2`` in float32) with the C
library's ``pow``/``powf``, which are not correctly rounded; gymnax and XLA (which compiles any
``pow(x, 2)`` to ``x * x``) round correctly, so about 0.14% of the rewards differ, by at most
5e-10 (one float32 ulp of ``0.001 u^2``). Added: the success rule of
:mod:`symseed.envs.adapters`: at the end of the episode the pendulum is up-right,
``|normalised theta| <= 0.1`` and ``|theta_dot| <= 1``.
"""

from __future__ import annotations

import math
from typing import Any

import jax
import jax.numpy as jnp
from gymnax.environments import environment, spaces
from gymnax.environments.classic_control import pendulum as gx

from symseed.envs.adapters import PENDULUM_UPRIGHT_THETA, PENDULUM_UPRIGHT_THETA_DOT
from symseed.envs.jax.base import SeededEnvironment

_GYMNAX = gx.Pendulum()
_GYMNAX_PARAMS = gx.EnvParams()


class Pendulum(SeededEnvironment[environment.EnvState]):
    """Pendulum-v1: state (theta, theta_dot), ``Box(-2, 2, (1,))`` torque, 200 steps."""

    env_id = "Pendulum-v1"
    max_steps = 200

    def dynamics(self, x: jax.Array, action: Any) -> tuple[jax.Array, jax.Array, jax.Array]:
        start = gx.EnvState(theta=x[0], theta_dot=x[1], last_u=jnp.zeros(()), time=0)
        _, after, reward, _, _ = _GYMNAX.step_env(
            jax.random.key(0), start, jnp.asarray(action), _GYMNAX_PARAMS)
        return jnp.stack([after.theta, after.theta_dot]), reward, jnp.asarray(False)

    def is_success(self, x_next: jax.Array, terminated: jax.Array,
                   truncated: jax.Array) -> jax.Array:
        upright = jnp.logical_and(jnp.abs(gx.angle_normalize(x_next[0])) <= PENDULUM_UPRIGHT_THETA,
                                  jnp.abs(x_next[1]) <= PENDULUM_UPRIGHT_THETA_DOT)
        return jnp.logical_and(jnp.logical_or(terminated, truncated), upright)

    def standard_start(self, key: jax.Array) -> jax.Array:
        high = jnp.asarray([math.pi, 1.0], dtype=jnp.result_type(float))
        return jax.random.uniform(key, (2,), dtype=jnp.result_type(float),
                                  minval=-high, maxval=high)

    def observe(self, x: jax.Array) -> jax.Array:
        return jnp.stack([jnp.cos(x[0]), jnp.sin(x[0]), x[1]]).astype(jnp.float32)

    @property
    def num_actions(self) -> int:
        return 1

    def action_space(self, params: Any = None) -> spaces.Box:
        return spaces.Box(-2.0, 2.0, (1,), jnp.float32)

    def observation_space(self, params: Any = None) -> spaces.Box:
        high = jnp.asarray([1.0, 1.0, 8.0], dtype=jnp.float32)
        return spaces.Box(-high, high, (3,), jnp.float32)
