"""The machinery of tests/envs/test_jax_ports.py: the Python steps and the ports' steps on the
same (state, action) cases, compared; run as a script, the float64 comparison of one environment
id, printed as JSON (the test runs it in a subprocess with XLA's IEEE-faithful flags).

XLA on CPU is not IEEE-faithful by default: it contracts ``a * b + c`` into a fused multiply-add
where the CPU has FMA, and its algebraic simplifier rewrites ``x / c`` (c a scalar) into
``x * (1 / c)``; either changes the last bit. :data:`IEEE_XLA_FLAGS` turns both off
(``--xla_cpu_max_isa=AVX``: no FMA instructions; ``--xla_disable_hlo_passes=algsimp``), so that a
jitted port performs exactly the operations it is written with.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np

import symseed  # noqa: F401  (registers the symseed ids)
import symseed.envs.jax as J
from symseed.envs import ADAPTERS, set_state, state_spec
from symseed.partitioning import partition_env

RANDOM = 10_000
CONTINUOUS_ACTIONS_PER_STATE = 2
IEEE_XLA_FLAGS = "--xla_cpu_max_isa=AVX --xla_disable_hlo_passes=algsimp"


# -- the Python side ---------------------------------------------------------------------------
def python_env(env_id: str) -> gym.Env:
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    return env


def python_action(env: gym.Env, action: Any) -> Any:
    if isinstance(env.action_space, gym.spaces.Discrete):
        return int(action)
    return np.array([action], dtype=np.asarray(action).dtype)


def python_steps(env_id: str, states: np.ndarray, actions: np.ndarray, truncated: np.ndarray
                 ) -> dict[str, np.ndarray]:
    """The Python step from each state (after ``set_state``): next state, observation, reward,
    termination and success (``info["is_success"]`` of the symseed envs; the adapter's rule
    for the classic ids, at the end of an episode)."""
    env = python_env(env_id)
    out: dict[str, list[Any]] = {"x": [], "obs": [], "reward": [], "terminated": [],
                                 "success": []}
    for x, a, trunc in zip(states, actions, truncated):
        set_state(env, tuple(float(v) for v in x))
        obs, reward, terminated, _, info = env.step(python_action(env, a))
        if env_id in ADAPTERS:
            ended = terminated or bool(trunc)
            success = ended and ADAPTERS[env_id].is_success(env, terminated, bool(trunc))
        else:
            success = info["is_success"]
        out["x"].append(np.asarray(env.state, dtype=np.float64))
        out["obs"].append(np.asarray(obs, dtype=np.float32))
        out["reward"].append(float(reward))
        out["terminated"].append(bool(terminated))
        out["success"].append(bool(success))
    return {k: np.asarray(v) for k, v in out.items()}


def _steps(env: J.SeededEnvironment[Any], params: J.EnvParams, states: jax.Array,
           actions: jax.Array, times: jax.Array) -> dict[str, jax.Array]:
    """``env.step_env`` from each state (vmapped), without the auto-reset of ``env.step``."""
    def one(x: jax.Array, a: jax.Array, t: jax.Array) -> dict[str, jax.Array]:
        state = env.from_vector(x, t, J.SOURCE_FIXED)
        obs, after, reward, done, info = env.step_env(jax.random.key(0), state, a, params)
        return {"x": J.state_vector(after), "obs": obs, "reward": reward, "done": done,
                "terminated": info["terminated"], "truncated": info["truncated"],
                "success": info["is_success"]}

    return jax.vmap(one)(states, actions, times)


jax_steps = jax.jit(_steps, static_argnums=0)


def witness_cases(env_id: str) -> tuple[np.ndarray, np.ndarray]:
    """Every partition witness x every discrete action, or x (its own action, the bounds, 0
    and two clipped actions) for a continuous one; continuous actions as float64."""
    result = partition_env(env_id)
    names = state_spec(env_id).names
    env = python_env(env_id)
    states, actions = [], []
    for p in result.partitions:
        x = [float(p.witness[n]) for n in names]
        if isinstance(env.action_space, gym.spaces.Discrete):
            acts: list[Any] = list(range(int(env.action_space.n)))
        else:
            (name,) = [k for k in p.witness if k not in names]
            lo, hi = float(env.action_space.low[0]), float(env.action_space.high[0])
            acts = [float(p.witness[name]), lo, 0.0, hi, 1.5 * lo, 1.5 * hi]
        for a in acts:
            states.append(x)
            actions.append(a)
    return np.asarray(states), np.asarray(actions)


def random_cases(env_id: str, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` uniform in-bounds states x every discrete action, or x random float32 actions in
    1.5 times the action bounds (a third of them clipped)."""
    rng = np.random.default_rng(seed)
    spec = state_spec(env_id)
    x = rng.uniform(spec.low, spec.high, size=(n, len(spec.names)))
    space = python_env(env_id).action_space
    if isinstance(space, gym.spaces.Discrete):
        k = int(space.n)
        return np.repeat(x, k, axis=0), np.tile(np.arange(k), n)
    lo, hi = 1.5 * float(space.low[0]), 1.5 * float(space.high[0])
    states = np.repeat(x, CONTINUOUS_ACTIONS_PER_STATE, axis=0)
    return states, rng.uniform(lo, hi, len(states)).astype(np.float32)


def step_times(env: J.SeededEnvironment[Any], n: int) -> np.ndarray:
    """Every other step starts one step before the time limit (so it truncates)."""
    return np.where(np.arange(n) % 2 == 1, env.max_steps - 1, 0).astype(np.int32)


def compare(env_id: str, states: np.ndarray, actions: np.ndarray) -> dict[str, Any]:
    """The port (jitted, in the current float mode) vs the Python step on each (state, action):
    for each of next state, observation, reward, termination, success, the cases that differ
    (first three, and their number); ``decisions``: how many differ in termination, success or
    reward; ``state_err``: the largest |difference| / (state bound width) among the others."""
    env, params = J.make(env_id)
    times = step_times(env, len(states))
    truncated = times + 1 >= env.max_steps
    x32 = jnp.result_type(float) == jnp.float32
    expected = python_steps(env_id, states.astype(np.float32).astype(np.float64) if x32
                            else states, actions, truncated)
    got = {k: np.asarray(v) for k, v in jax_steps(
        env, params, jnp.asarray(states), jnp.asarray(actions), jnp.asarray(times)).items()}
    differ: dict[str, Any] = {"truncated": int((got["truncated"] != truncated).sum()),
                              "done": int((got["done"] != (got["terminated"] | truncated)).sum())}
    for key in ("x", "obs", "reward", "terminated", "success"):
        bad = np.flatnonzero(~np.all((got[key] == expected[key]).reshape(len(states), -1), 1))
        differ[key] = {"count": int(bad.size),
                       "first": [(states[i].tolist(), actions[i].item(), got[key][i].tolist(),
                                  expected[key][i].tolist()) for i in bad[:3]]}
    reward_err = (np.abs(got["reward"] - expected["reward"])
                  / np.maximum(1.0, np.abs(expected["reward"])))
    decided = ((got["terminated"] == expected["terminated"])
               & (got["success"] == expected["success"]) & (reward_err <= 1e-5))
    spec = state_spec(env_id)
    width = np.asarray(spec.high) - np.asarray(spec.low)
    state_err = np.abs(got["x"].astype(np.float64) - expected["x"]) / width
    return {"differ": differ, "n": len(states), "decisions": int((~decided).sum()),
            "state_err": float(state_err[decided].max(initial=0.0)),
            "reward_err": float(reward_err[decided].max(initial=0.0)),
            "dtype": str(got["x"].dtype)}


def main(env_id: str) -> None:
    """Print the float64 comparisons of ``env_id`` on its witnesses and on random states."""
    jax.config.update("jax_enable_x64", True)
    report = {"witnesses": compare(env_id, *witness_cases(env_id)),
              "random": compare(env_id, *random_cases(env_id, RANDOM, seed=1))}
    print(json.dumps(report))


if __name__ == "__main__":
    main(sys.argv[1])
