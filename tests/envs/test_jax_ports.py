"""The JAX ports (:mod:`symseed.envs.jax`) against the Python steps symseed analyses, and their
seeded reset against :class:`symseed.seeding.distribution.StartDistribution`.

Steps (machinery in ``jax_port_checks.py``): for every port, on every partition witness (every
discrete action; for a continuous action the witness's own, the bounds, 0 and clipped values)
and on 10,000 random in-bounds states x actions, the next state, observation, reward,
termination, ``done`` and success of ``env.step_env`` against the Python step: the module-level
pure ``step`` of the symseed environments (through their Gymnasium wrapper, which converts the
action), Gymnasium's environment stepped after :func:`symseed.envs.set_state` for the classic
ids. Every other step starts one step before the time limit, so the success rules of truncated
episodes are covered.

* float64, XLA made IEEE-faithful (a subprocess with ``jax_port_checks.IEEE_XLA_FLAGS``): equal
  bit for bit, witnesses included;
* float64 with XLA's default CPU pipeline (fused multiply-adds, ``x / c`` as ``x * (1 / c)``):
  states within :data:`F64_STATE_TOL` of the bound widths, decisions equal on random states;
* float32 (JAX's default, what training uses): within :data:`F32_STATE_TOL`, decisions equal but
  for at most :data:`F32_DECISION_MISMATCH` of the random cases (measured values in
  docs/training.md).
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from functools import partial
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("jax")  # the [jax] extra

import jax
import jax.numpy as jnp

import symseed
import symseed.envs.jax as J
from symseed.envs import is_terminal, state_spec
from symseed.errors import EnvStateError, UsageError
from symseed.seeding.distribution import StartDistribution

from jax_port_checks import IEEE_XLA_FLAGS, RANDOM, compare, python_env, random_cases

#: float64 under XLA's default pipeline, random states: |jax - python| / (bound width); for
#: MountainCarContinuous, whose states are rounded to float32, one float32 ulp
F64_STATE_TOL = {"MountainCarContinuous-v0": 1e-7}
F64_STATE_TOL_DEFAULT = 1e-14
#: float32, random states whose decisions agree: |jax - python| / (bound width) of every state
#: variable, and |reward difference| / max(1, |reward|)
F32_STATE_TOL = 1e-6
F32_REWARD_TOL = 1e-5
#: float32: the largest fraction of random (state, action) cases whose reward, termination or
#: success differs from the float64 Python step on the same float32 state
F32_DECISION_MISMATCH = 1e-4
CHECKS = Path(__file__).with_name("jax_port_checks.py")


#: float64, IEEE-faithful XLA: the only inexact field, Pendulum's reward. Gymnasium squares NumPy
#: scalars with the C library's pow (float64) and powf (the float32 torque), neither correctly
#: rounded: 1 ulp off x * x (which XLA computes) in 0.1% of the cases each. Measured: 28 of
#: 20,000 random rewards differ, by at most 1 float32 ulp of the torque term 0.001 u^2 (5e-10)
PENDULUM_REWARD_TOL = 1e-9


def _no_difference(env_id: str, report: dict[str, Any]) -> None:
    for key, value in report["differ"].items():
        count = value if isinstance(value, int) else value["count"]
        if (env_id, key) == ("Pendulum-v1", "reward"):
            assert count <= 0.002 * report["n"], report
            assert report["reward_err"] <= PENDULUM_REWARD_TOL, report
        else:
            assert count == 0, (key, value)


#: the ports whose bit-for-bit check runs in the default suite (the others: ./run slow)
DEFAULT_SUITE_PORTS = ("symseed/SafariCar-v0", "CartPole-v1")


def _suite(env_ids):
    """Every port, the ones outside DEFAULT_SUITE_PORTS marked slow (the 6-minute suite)."""
    return [e if e in DEFAULT_SUITE_PORTS else pytest.param(e, marks=pytest.mark.slow)
            for e in env_ids]


@pytest.mark.parametrize("env_id", _suite(J.PORTED_IDS))
def test_float64_steps_equal_the_python_steps_bit_for_bit(env_id):
    env = {**os.environ, "JAX_PLATFORMS": "cpu",
           "XLA_FLAGS": IEEE_XLA_FLAGS + " --xla_cpu_multi_thread_eigen=false "
                                         "intra_op_parallelism_threads=1"}
    r = subprocess.run([sys.executable, str(CHECKS), env_id], capture_output=True, text=True,
                       env=env, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    report = json.loads(r.stdout.strip().splitlines()[-1])
    for cases in ("witnesses", "random"):
        assert report[cases]["dtype"] == "float64"
        _no_difference(env_id, report[cases])
    assert report["witnesses"]["n"] >= 3 and report["random"]["n"] >= RANDOM


@pytest.mark.parametrize("env_id", J.PORTED_IDS)
def test_float64_steps_with_xla_defaults_are_within_rounding(env_id):
    with jax.enable_x64(True):
        m = compare(env_id, *random_cases(env_id, RANDOM // 2, seed=3))
    assert m["dtype"] == "float64"
    assert m["decisions"] == 0, m
    assert m["state_err"] <= F64_STATE_TOL.get(env_id, F64_STATE_TOL_DEFAULT), m
    assert m["differ"]["terminated"]["count"] == m["differ"]["success"]["count"] == 0


@pytest.mark.parametrize("env_id", J.PORTED_IDS)
def test_float32_steps_are_close_to_the_python_steps(env_id):
    m = compare(env_id, *random_cases(env_id, RANDOM, seed=2))
    assert m["dtype"] == "float32"
    assert m["decisions"] <= F32_DECISION_MISMATCH * m["n"], m
    assert m["state_err"] <= F32_STATE_TOL, m
    assert m["reward_err"] <= F32_REWARD_TOL, m


@pytest.fixture(scope="module")
def ports() -> dict[str, Any]:
    return {env_id: J.make(env_id) for env_id in J.PORTED_IDS}


# -- state layout, registry -------------------------------------------------------------------
@pytest.mark.parametrize("env_id", J.PORTED_IDS)
def test_state_holds_the_state_spec_variables_in_order(env_id, ports):
    env, params = ports[env_id]
    names = state_spec(env_id).names
    assert env.names == names
    fields = tuple(f.name for f in dataclasses.fields(env.state_class))
    assert fields == ("time", *names, "source")
    x = np.linspace(0.1, 0.2, len(names))
    state = env.from_vector(x, 3, 7)
    assert [float(getattr(state, n)) for n in names] == pytest.approx(x.tolist())
    np.testing.assert_allclose(np.asarray(J.state_vector(state)), x, rtol=1e-7)
    assert (int(state.time), int(state.source)) == (3, 7)
    assert params.max_steps_in_episode == gym.spec(env_id).max_episode_steps


def test_make_names_the_ported_ids_for_an_unknown_id():
    assert J.PORTED_IDS == ("symseed/SafariCar-v0", "symseed/BrakingCar-v0",
                            "symseed/BrakingCarContinuous-v0", "CartPole-v1", "Pendulum-v1",
                            "MountainCarContinuous-v0")
    for bad in ("symseed/OfficeWorld1-v0", "Acrobot-v1", "nope"):
        with pytest.raises(UsageError, match="ported ids: symseed/SafariCar-v0, ") as e:
            J.make(bad)
        assert all(i in str(e.value) for i in J.PORTED_IDS)
    with pytest.raises(UsageError, match="unknown environment arguments"):
        J.make("CartPole-v1", slip=0.1)
    _, params = J.make("CartPole-v1", max_steps_in_episode=7)
    assert params.max_steps_in_episode == 7


def test_importing_symseed_and_its_envs_does_not_import_jax():
    code = ("import sys, symseed, symseed.envs; "
            "sys.exit(1 if 'jax' in sys.modules or 'gymnax' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 0


@pytest.mark.parametrize("env_id", J.PORTED_IDS)
def test_spaces_are_those_of_the_gymnasium_env(env_id, ports):
    env, params = ports[env_id]
    py_space = python_env(env_id).action_space
    space = env.action_space(params)
    if isinstance(py_space, gym.spaces.Discrete):
        assert (space.n, env.num_actions) == (py_space.n, py_space.n)
    else:
        assert space.shape == py_space.shape
        assert (float(space.low), float(space.high)) == (py_space.low[0], py_space.high[0])
    obs_space = python_env(env_id).observation_space
    box = env.observation_space(params)
    np.testing.assert_array_equal(np.asarray(box.low), obs_space.low)
    np.testing.assert_array_equal(np.asarray(box.high), obs_space.high)


# -- the seeded reset ---------------------------------------------------------------------------
N_DRAWS = 20_000
#: chi-square critical values at significance 0.001 (degrees of freedom -> value)
CHI2_001 = {3: 16.27, 9: 27.88}
#: two-sample Kolmogorov-Smirnov: D > KS_001 sqrt((n + m) / (n m)) rejects at 0.001
KS_001 = 1.95


@partial(jax.jit, static_argnums=(0, 2))
def _resets(env: J.SeededEnvironment[Any], params: J.EnvParams, n: int, key: jax.Array
            ) -> tuple[jax.Array, jax.Array, jax.Array]:
    obs, state = jax.vmap(env.reset_env, in_axes=(0, None))(jax.random.split(key, n), params)
    return J.state_vector(state), state.source, obs


def _chi2(counts: np.ndarray) -> float:
    expected = counts.sum() / len(counts)
    return float(((counts - expected) ** 2 / expected).sum())


def _ks(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """The two-sample KS statistic and its 0.001 critical value."""
    grid = np.sort(np.concatenate([a, b]))
    fa = np.searchsorted(np.sort(a), grid, side="right") / len(a)
    fb = np.searchsorted(np.sort(b), grid, side="right") / len(b)
    return float(np.abs(fa - fb).max()), KS_001 * np.sqrt((len(a) + len(b)) / (len(a) * len(b)))


#: Safari Car seeds: partition ids 3, 8, 11, 20 with 1..4 seeds; a padding row (count 0,
#: pid 99) in the middle must never be drawn
SAFARI_SEEDS = {3: [(-1.0, 0.0)], 8: [(0.1, 0.01), (0.2, 0.02)],
                11: [(0.3, -0.01), (0.4, -0.02), (0.5, -0.03)],
                20: [(1.0, 0.05), (1.1, 0.06), (1.2, 0.07), (1.3, 0.04)]}


def _safari_params(params: J.EnvParams, p_seed: float, base: str = "uniform") -> J.EnvParams:
    states, counts, pids = J.pack_seeds("symseed/SafariCar-v0", SAFARI_SEEDS, n_partitions=5)
    order = [0, 4, 1, 2, 3]  # the padding row (last, from pack_seeds) into the middle
    states, counts, pids = states[order], counts[order], pids[order]
    pids[1] = 99
    return J.with_starts(params, states, counts, p_seed, base, pids)


def test_p_seed_1_draws_partitions_then_seeds_uniformly(ports):
    env, params = ports["symseed/SafariCar-v0"]
    x, source, _ = map(np.asarray, _resets(env, _safari_params(params, 1.0), N_DRAWS,
                                           jax.random.key(0)))
    pids = sorted(SAFARI_SEEDS)
    assert set(source.tolist()) == set(pids)
    counts = np.array([(source == p).sum() for p in pids])
    assert _chi2(counts) < CHI2_001[3], counts
    for pid, seeds in SAFARI_SEEDS.items():
        drawn = x[source == pid].astype(np.float64)
        index = [np.flatnonzero(np.all(np.isclose(np.asarray(seeds), s, rtol=0, atol=1e-7), 1))
                 for s in drawn]
        assert all(len(i) == 1 for i in index), pid  # every draw is one of its own seeds
        per_seed = np.bincount(np.concatenate(index), minlength=len(seeds))
        if len(seeds) == 4:
            assert _chi2(per_seed) < CHI2_001[3], per_seed
        assert per_seed.min() > 0


def test_a_0_3_mixture_starts_30_percent_from_seeds(ports):
    env, params = ports["symseed/SafariCar-v0"]
    _, source, _ = map(np.asarray, _resets(env, _safari_params(params, 0.3), N_DRAWS,
                                           jax.random.key(1)))
    share = (source >= 0).mean()
    assert abs(share - 0.3) < 4 * np.sqrt(0.3 * 0.7 / N_DRAWS), share
    assert set(source.tolist()) == {J.SOURCE_BASE, *SAFARI_SEEDS}


def _python_uniform(env_id: str, n: int) -> np.ndarray:
    dist = StartDistribution(env_id, None, 0.0, base="uniform")
    rng = np.random.default_rng(5)
    return np.asarray([dist.sample(rng)[0] for _ in range(n)])


def _python_standard(env_id: str, n: int) -> np.ndarray:
    env = gym.make(env_id)
    return np.asarray([(env.reset(seed=i), symseed.envs.get_state(env))[1] for i in range(n)])


@pytest.mark.parametrize("base", ["uniform", "standard"])
@pytest.mark.parametrize("env_id", _suite(J.PORTED_IDS))
def test_base_draws_match_the_python_distribution(env_id, base, ports):
    """p_seed = 0: in bounds, never terminal (uniform), each variable distributed as the Python
    side's draws (StartDistribution's uniform base, the environment's own reset)."""
    env, params = ports[env_id]
    n = 5_000
    x, source, obs = map(np.asarray, _resets(env, J.with_starts(
        params, params.seed_states, params.seed_counts, 0.0, base), n, jax.random.key(2)))
    assert (source == J.SOURCE_BASE).all()
    spec = state_spec(env_id)
    reference = _python_uniform(env_id, n) if base == "uniform" else _python_standard(env_id, n)
    if base == "uniform":
        assert ((x >= np.float32(spec.low)) & (x <= np.float32(spec.high))).all()
        assert not any(is_terminal(env_id, tuple(map(float, s))) for s in x)
    for i, name in enumerate(spec.names):
        d, critical = _ks(x[:, i], reference[:, i])
        assert d < critical, (name, d, critical)
    assert obs.dtype == np.float32 and len(obs) == n


def test_standard_base_is_the_safari_valley_at_rest(ports):
    env, params = ports["symseed/SafariCar-v0"]
    x, _, _ = map(np.asarray, _resets(env, params, 5_000, jax.random.key(3)))
    assert ((x[:, 0] >= -0.6) & (x[:, 0] <= -0.4)).all() and (x[:, 1] == 0).all()
    assert _chi2(np.histogram(x[:, 0], 10, (-0.6, -0.4))[0]) < CHI2_001[9]


def test_uniform_base_never_starts_at_the_mountain_car_goal(ports):
    """4% of MountainCarContinuous's box is terminal (position >= 0.45, velocity >= 0)."""
    env, params = ports["MountainCarContinuous-v0"]
    x, _, _ = map(np.asarray, _resets(env, J.with_starts(
        params, params.seed_states, params.seed_counts, 0.0, "uniform"), N_DRAWS,
        jax.random.key(4)))
    goal = (x[:, 0] >= 0.45) & (x[:, 1] >= 0)
    assert not goal.any()
    assert ((x[:, 0] >= 0.45) & (x[:, 1] < 0)).sum() > 0.8 * N_DRAWS * 0.15 / 1.8 / 2


def test_reset_vmaps_over_params_with_different_p_seed(ports):
    env, params = ports["symseed/SafariCar-v0"]
    batch = [_safari_params(params, p, b)
             for p, b in ((0.0, "uniform"), (0.5, "standard"), (1.0, "uniform"))]
    stacked = jax.tree.map(lambda *leaves: jnp.stack(leaves), *batch)
    keys = jax.random.split(jax.random.key(6), 4_000)

    @jax.jit
    def run(p: J.EnvParams) -> tuple[jax.Array, jax.Array]:
        _, state = jax.vmap(env.reset_env, in_axes=(0, None))(keys, p)
        return J.state_vector(state), state.source

    x, source = map(np.asarray, jax.vmap(run)(stacked))
    shares = (source >= 0).mean(axis=1)
    assert shares[0] == 0.0 and shares[2] == 1.0 and abs(shares[1] - 0.5) < 0.04, shares
    base_half = x[1][source[1] < 0]
    assert (base_half[:, 1] == 0).all() and (base_half[:, 0] <= -0.4).all()  # standard base
    assert abs((x[0][:, 0] > -0.4).mean() - 2.8 / 3.6) < 0.03  # uniform base over [-1.2, 2.4]


def test_same_key_same_start_and_a_different_key_a_different_one(ports):
    env, params = ports["Pendulum-v1"]
    params = J.with_starts(params, params.seed_states, params.seed_counts, 0.0, "uniform")
    a = np.asarray(_resets(env, params, 64, jax.random.key(9))[0])
    b = np.asarray(_resets(env, params, 64, jax.random.key(9))[0])
    c = np.asarray(_resets(env, params, 64, jax.random.key(10))[0])
    np.testing.assert_array_equal(a, b)
    assert not np.isclose(a, c).any()


def test_auto_reset_after_a_crash_starts_from_a_seed(ports):
    env, params = ports["symseed/BrakingCar-v0"]
    seeds = {4: [(5.0, 1.0), (6.0, 2.0)], 9: [(7.0, 3.0)]}
    params = J.with_starts(params, *J.pack_seeds("symseed/BrakingCar-v0", seeds)[:2], 1.0,
                           "uniform", J.pack_seeds("symseed/BrakingCar-v0", seeds)[2])
    _, state = env.reset_to(params, jnp.asarray([15.0, 9.5]))
    assert int(state.source) == J.SOURCE_FIXED
    obs, after, reward, done, info = env.step(jax.random.key(0), state, 6, params)
    assert bool(done) and bool(info["terminated"]) and not bool(info["is_success"])
    assert float(reward) == -100.0
    assert np.asarray(info["next_state"]).tolist() == [0.0, 10.0]  # the crash, before the reset
    np.testing.assert_array_equal(np.asarray(info["next_obs"]), np.float32([0.0, 10.0]))
    assert int(after.time) == 0 and int(after.source) in seeds
    start = tuple(np.asarray(J.state_vector(after)).tolist())
    assert start in [s for ss in seeds.values() for s in ss]
    np.testing.assert_array_equal(np.asarray(obs), np.float32(start))


def test_reset_to_starts_at_each_given_state(ports):
    env, params = ports["CartPole-v1"]
    xs = jnp.asarray([[0.0, 0.1, 0.02, -0.3], [1.0, -2.0, 0.2, 3.0]], dtype=jnp.float32)
    obs, state = jax.vmap(env.reset_to, in_axes=(None, 0))(params, xs)
    np.testing.assert_array_equal(np.asarray(J.state_vector(state)), np.asarray(xs))
    np.testing.assert_array_equal(np.asarray(obs), np.asarray(xs))
    assert (np.asarray(state.source) == J.SOURCE_FIXED).all()
    assert (np.asarray(state.time) == 0).all()


def test_with_starts_refuses_what_start_distribution_refuses(ports):
    _, params = ports["symseed/SafariCar-v0"]
    states, counts, pids = J.pack_seeds("symseed/SafariCar-v0", SAFARI_SEEDS)
    with pytest.raises(UsageError, match=r"p_seed must be in \[0, 1\]"):
        J.with_starts(params, states, counts, 1.5)
    with pytest.raises(UsageError, match="needs seeds"):
        J.with_starts(params, states, np.zeros_like(counts), 0.2)
    with pytest.raises(UsageError, match=r"shape \(P, M, 2\)"):
        J.with_starts(params, states[..., :1], counts, 0.2)
    with pytest.raises(UsageError, match=r"seed_counts must lie in \[0, 4\]"):
        J.with_starts(params, states, counts + 1, 0.2)
    with pytest.raises(UsageError, match="base must be one of uniform, standard"):
        J.with_starts(params, states, counts, 0.2, "gaussian")
    with pytest.raises(UsageError, match="base must be 0"):
        J.with_starts(params, states, counts, 0.2, 2)
    fine = J.with_starts(params, states, counts, 0.2, "standard", pids)
    assert int(fine.base) == J.BASE_STANDARD and float(fine.p_seed) == pytest.approx(0.2)


def test_pack_seeds_drops_terminal_seeds_and_empty_partitions():
    seeds = {5: [(2.4, 0.0)], 2: [(0.0, 0.0), (2.4, 0.01), (0.5, 0.0)], 7: [(1.0, 0.0)]}
    states, counts, pids = J.pack_seeds("symseed/SafariCar-v0", seeds, n_seeds=3)
    assert pids.tolist() == [2, 7] and counts.tolist() == [2, 1]
    assert states.shape == (2, 3, 2)
    assert states[0, :2].tolist() == [[0.0, 0.0], [0.5, 0.0]]
    empty = J.pack_seeds("symseed/SafariCar-v0", {5: [(2.4, 0.0)]})
    assert empty[0].shape == (1, 1, 2) and empty[1].tolist() == [0]
    with pytest.raises(UsageError, match="cannot hold 2 partitions"):
        J.pack_seeds("symseed/SafariCar-v0", seeds, n_partitions=1)
    with pytest.raises(EnvStateError, match="'v' = 0.5 is outside"):
        J.pack_seeds("symseed/SafariCar-v0", {1: [(0.0, 0.5)]})


def test_uniform_draws_integer_variables_on_their_lattice():
    """None of the six ports has an integer variable: a Safari Car whose p is declared an
    integer in [0, 3] stands in for one."""
    env = J.SafariCar()
    env._low, env._high, env._integer = (0.0, -0.07), (3.0, 0.07), (True, False)
    x = np.asarray(jax.jit(jax.vmap(env.uniform_state))(jax.random.split(jax.random.key(8), 8000)))
    assert set(np.unique(x[:, 0]).tolist()) == {0.0, 1.0, 2.0, 3.0}
    assert _chi2(np.bincount(x[:, 0].astype(int))) < CHI2_001[3]
    assert len(np.unique(x[:, 1])) > 7000 and (np.abs(x[:, 1]) <= 0.07).all()
