"""``CartPole-v1`` in JAX: gymnax's dynamics, with Gymnasium's reward, termination and time
limit.

gymnax's :class:`~gymnax.environments.classic_control.cartpole.CartPole` computes Gymnasium's
Euler step with the same constants and the same operations (checked bit for bit in float64 by
``tests/envs/test_jax_ports.py``); its ``step_env`` gives the next state and the termination
(x or theta beyond 2.4 / 12 degrees). What differs and is done here instead: the reward is
Gymnasium's 1.0 on every step, the terminating one included and from a state already beyond the
thresholds (gymnax scores such a step 0: ``1 - prev_terminal``); termination and truncation
(500 steps) are kept apart, for the success rule of :mod:`symseed.envs.adapters`: an episode
succeeds when it reaches the time limit without terminating.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
from gymnax.environments import environment, spaces
from gymnax.environments.classic_control import cartpole as gx

from symseed.envs.adapters import CARTPOLE_THETA_MAX
from symseed.envs.jax.base import SeededEnvironment

ENV_ID = "CartPole-v1"
_GYMNAX = gx.CartPole()
#: gymnax's constants, as Python floats (weakly typed: they take the dtype of the state)
_GYMNAX_PARAMS = gx.EnvParams()


class CartPole(SeededEnvironment[environment.EnvState]):
    """CartPole-v1: state (x, x_dot, theta, theta_dot), ``Discrete(2)``, 500 steps.

    Success: truncated without terminating. Own reset: each variable uniform in [-0.05, 0.05].
    """

    env_id = ENV_ID
    max_steps = 500

    def dynamics(self, x: jax.Array, action: Any) -> tuple[jax.Array, jax.Array, jax.Array]:
        start = gx.EnvState(x=x[0], x_dot=x[1], theta=x[2], theta_dot=x[3], time=0)
        _, after, _, terminated, _ = _GYMNAX.step_env(
            jax.random.key(0), start, jnp.asarray(action), _GYMNAX_PARAMS)
        x_next = jnp.stack([after.x, after.x_dot, after.theta, after.theta_dot])
        return x_next, jnp.ones((), dtype=x_next.dtype), terminated

    def is_success(self, x_next: jax.Array, terminated: jax.Array,
                   truncated: jax.Array) -> jax.Array:
        return jnp.logical_and(truncated, jnp.logical_not(terminated))

    def standard_start(self, key: jax.Array) -> jax.Array:
        return jax.random.uniform(key, (4,), dtype=jnp.result_type(float),
                                  minval=-0.05, maxval=0.05)

    def terminal(self, x: jax.Array) -> jax.Array:
        return jnp.logical_or(jnp.abs(x[0]) > 2.4, jnp.abs(x[2]) > CARTPOLE_THETA_MAX)

    @property
    def num_actions(self) -> int:
        return 2

    def action_space(self, params: Any = None) -> spaces.Discrete:
        return spaces.Discrete(2)

    def observation_space(self, params: Any = None) -> spaces.Box:
        high = jnp.asarray([2.4 * 2, jnp.inf, CARTPOLE_THETA_MAX * 2, jnp.inf], dtype=jnp.float32)
        return spaces.Box(-high, high, (4,), jnp.float32)

