"""The JAX environments the learners train on, behind one small interface (:class:`Port`),
and the wrapper that draws seeded starts and records every step (:class:`RecordingEnv`).

A :class:`Port` is a gymnax ``Environment`` with its parameters and four functions:

* ``base_params(params, base_code)``: parameters whose ``reset_env`` draws from the *base*
  (0 = ``uniform`` over the state bounds, terminal states redrawn; 1 = ``standard``, the
  environment's own reset);
* ``reset_to(key, params, state)``: an episode started at a given state vector (evaluation, and
  the seed draws of the mixture);
* ``state_vector(state)``: the true state as a vector in the order of
  ``symseed.envs.state_spec(env_id).names``;
* ``success(info, state, done)``: the episode's success signal at its end
  (``info["is_success"]``).

:func:`make_port` builds it from the JAX ports in :mod:`symseed.envs.jax` (``make(env_id)``,
``with_starts`` with ``p_seed = 0`` for the base, ``env.reset_to``, ``state_vector``,
``info["is_success"]``).

:class:`RecordingEnv` does the mixture itself (so it knows each episode's start code): with
probability ``p_seed`` a partition uniformly among the usable ones, then one of its seeds
uniformly (one uniform draw, as ``StartDistribution.sample``), else the base. Its state carries a
per-environment log of the current chunk of training (one row per step: episode end, return,
length, success, start code, the state after the step and the next start), which the trainer
reads out between chunks; its ``step`` auto-resets only the inner state, so the log is never
copied by the reset's select.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from symseed.errors import UsageError

#: the base codes of symseed.envs.jax.with_starts
BASE_CODES = {"uniform": 0, "standard": 1}

#: a gymnax environment, its parameters and state (flax struct dataclasses of each environment's
#: own) and its spaces: gymnax ships no types
GymnaxEnv = Any
EnvParams = Any
EnvState = Any
GymnaxSpace = Any


@dataclass(frozen=True)
class Port:
    """A gymnax environment of an env id and what the learners need of it (module doc)."""

    env_id: str
    env: GymnaxEnv
    params: EnvParams
    state_dim: int
    base_params: Callable[[EnvParams, int], EnvParams]
    reset_to: Callable[[jax.Array, EnvParams, jax.Array], tuple[jax.Array, EnvState]]
    state_vector: Callable[[EnvState], jax.Array]
    success: Callable[[dict[str, Any], EnvState, jax.Array], jax.Array]

    @property
    def max_steps(self) -> int:
        return int(self.params.max_steps_in_episode)


# -- the ports ---------------------------------------------------------------------------------

def make_port(env_id: str, env_kwargs: dict[str, Any] | None = None) -> Port:
    """The JAX port of ``env_id`` from :mod:`symseed.envs.jax` (UsageError naming the ported
    ids, for any other)."""
    from symseed.envs import jax as jax_envs, state_spec

    if env_id not in jax_envs.PORTED_IDS:
        raise UsageError(f"impl 'jax': {env_id} has no JAX port (ported: "
                         f"{', '.join(jax_envs.PORTED_IDS)}); use impl 'sb3'")
    kwargs = dict(env_kwargs or {})
    if "max_episode_steps" in kwargs:  # gymnasium.make's time limit, the port's params field
        limit = kwargs.pop("max_episode_steps")
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 1:
            raise UsageError(f"impl 'jax': env_kwargs max_episode_steps must be a whole number "
                             f">= 1, got {limit!r}")
        kwargs["max_steps_in_episode"] = limit
    env, params = jax_envs.make(env_id, **kwargs)
    d = len(state_spec(env_id).names)

    def base_params(p: EnvParams, base_code: int) -> EnvParams:
        empty = jnp.zeros((1, 1, d), jnp.float32)
        return jax_envs.with_starts(p, empty, jnp.zeros((1,), jnp.int32), 0.0, base_code)

    def reset_to(key: jax.Array, p: EnvParams, s: jax.Array) -> tuple[jax.Array, EnvState]:
        return env.reset_to(p, s)

    def success(info: dict[str, Any], state: EnvState, done: jax.Array) -> jax.Array:
        return jnp.logical_and(done, info["is_success"])

    return Port(env_id, env, params, d, base_params, reset_to,
                lambda s: jnp.asarray(jax_envs.state_vector(s), jnp.float32), success)


def jax_env_ids() -> tuple[str, ...]:
    """The env ids with a JAX port."""
    from symseed.envs import jax as jax_envs

    return tuple(jax_envs.PORTED_IDS)


# -- seeded starts and records -----------------------------------------------------------------

@struct.dataclass
class Starts:
    """A run's start distribution as arrays: ``states`` (P, M, d) padded, ``counts`` (P,) the
    usable seeds per partition, ``pids`` (P,), ``n`` partitions in use, ``p_seed``."""

    states: jax.Array
    counts: jax.Array
    pids: jax.Array
    n: jax.Array
    p_seed: jax.Array


def starts_arrays(partitions: list[tuple[int, list[tuple[float, ...]]]], p_seed: float,
                  shape: tuple[int, int, int]) -> Starts:
    """:class:`Starts` of a run from ``[(pid, seed states)]``, padded to ``shape`` (P, M, d)."""
    P, M, d = shape
    states = np.zeros((P, M, d), np.float32)
    counts = np.ones(P, np.int32)
    pids = np.full(P, -1, np.int32)
    for i, (pid, seeds) in enumerate(partitions):
        states[i, : len(seeds)] = np.asarray(seeds, np.float32)
        counts[i] = len(seeds)
        pids[i] = pid
    return Starts(jnp.asarray(states), jnp.asarray(counts), jnp.asarray(pids),
                  jnp.asarray(max(len(partitions), 1), jnp.int32),
                  jnp.asarray(p_seed if partitions else 0.0, jnp.float32))


@struct.dataclass
class RecParams:
    inner: EnvParams
    starts: Starts
    max_steps_in_episode: int = struct.field(pytree_node=False, default=500)


@struct.dataclass
class Log:
    """One chunk's records of one environment, a row per step (``t`` rows written)."""

    done: jax.Array
    ret: jax.Array
    length: jax.Array
    success: jax.Array
    start: jax.Array
    after: jax.Array   # the state after the step (the terminal one when the episode ended)
    restart: jax.Array  # the next episode's start state (where ``done``)


@struct.dataclass
class RecState:
    inner: EnvState
    ret: jax.Array
    length: jax.Array
    start: jax.Array
    t: jax.Array
    log: Log


class RecordingEnv:
    """A port's environment with seeded starts and a step log (module doc). gymnax-like:
    ``reset(key, params)``, ``step(key, state, action, params)``, spaces."""

    def __init__(self, port: Port, capacity: int) -> None:
        self.port = port
        self.capacity = int(capacity)

    # gymnax Environment surface used by rejax
    def action_space(self, params: RecParams | None = None) -> GymnaxSpace:
        return self.port.env.action_space(self.port.params)

    def observation_space(self, params: RecParams | None = None) -> GymnaxSpace:
        return self.port.env.observation_space(self.port.params)

    @property
    def default_params(self) -> EnvParams:
        return self.port.params

    def empty_log(self) -> Log:
        c, d = self.capacity, self.port.state_dim
        return Log(jnp.zeros(c, bool), jnp.zeros(c, jnp.float32), jnp.zeros(c, jnp.int32),
                   jnp.zeros(c, bool), jnp.zeros(c, jnp.int32), jnp.zeros((c, d), jnp.float32),
                   jnp.zeros((c, d), jnp.float32))

    def draw_start(self, key: jax.Array, params: RecParams
                   ) -> tuple[jax.Array, EnvState, jax.Array]:
        """(obs, inner state, start code): a seed with probability p_seed, else the base."""
        st = params.starts
        k_mix, k_seed, k_base = jax.random.split(key, 3)
        use_seed = jax.random.uniform(k_mix) < st.p_seed
        un = jax.random.uniform(k_seed) * st.n
        j = jnp.minimum(un.astype(jnp.int32), st.n - 1)
        i = jnp.minimum(((un - j) * st.counts[j]).astype(jnp.int32), st.counts[j] - 1)
        obs_b, s_b = self.port.env.reset_env(k_base, params.inner)
        obs_s, s_s = self.port.reset_to(k_base, params.inner, st.states[j, i])
        state = jax.tree.map(lambda a, b: jnp.where(use_seed, a, b), s_s, s_b)
        obs = jnp.where(use_seed, obs_s, obs_b)
        return obs, state, jnp.where(use_seed, st.pids[j], -1)

    def reset(self, key: jax.Array, params: RecParams) -> tuple[jax.Array, RecState]:
        obs, inner, code = self.draw_start(key, params)
        state = RecState(inner, jnp.zeros((), jnp.float32), jnp.zeros((), jnp.int32), code,
                         jnp.zeros((), jnp.int32), self.empty_log())
        return obs, state

    def step(self, key: jax.Array, state: RecState, action: jax.Array, params: RecParams
             ) -> tuple[jax.Array, RecState, jax.Array, jax.Array, dict[str, jax.Array]]:
        k_step, k_reset = jax.random.split(key)
        obs_st, inner_st, reward, done, info = self.port.env.step_env(
            k_step, state.inner, action, params.inner)
        reward = jnp.asarray(reward, jnp.float32).reshape(())
        obs_re, inner_re, code = self.draw_start(k_reset, params)
        ret = state.ret + reward
        length = state.length + 1
        success = self.port.success(info, inner_st, done)
        t = state.t
        log = state.log
        log = Log(
            log.done.at[t].set(done), log.ret.at[t].set(ret), log.length.at[t].set(length),
            log.success.at[t].set(success), log.start.at[t].set(state.start),
            log.after.at[t].set(self.port.state_vector(inner_st)),
            log.restart.at[t].set(self.port.state_vector(inner_re)),
        )
        inner = jax.tree.map(lambda a, b: jax.lax.select(done, a, b), inner_re, inner_st)
        obs = jax.lax.select(done, obs_re, obs_st)
        new = RecState(inner, jnp.where(done, 0.0, ret), jnp.where(done, 0, length),
                       jnp.where(done, code, state.start), t + 1, log)
        return obs, new, reward, done, {"is_success": success}
