"""The batched dynamics agree with the environments' own step functions."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from symseed.agents.dynamics import vec_dynamics
from symseed.envs import braking_car, get_state, safari_car, set_state, state_spec

N = 2000


def _uniform(env_id, rng, n=N):
    spec = state_spec(env_id)
    cols = [rng.integers(lo, hi + 1, n) if i else rng.uniform(lo, hi, n)
            for lo, hi, i in zip(spec.low, spec.high, spec.integer)]
    return np.stack(cols, axis=1).astype(float)


def test_safari_matches_pure_step():
    rng = np.random.default_rng(0)
    states = _uniform("symseed/SafariCar-v0", rng)
    states[:50, 0] = 2.39  # near the summit
    actions = rng.integers(3, size=N)
    nxt, r, done, succ = vec_dynamics("symseed/SafariCar-v0").step(states, actions, rng)
    ref = [safari_car.step(p, v, int(a)) for (p, v), a in zip(states.tolist(), actions)]
    np.testing.assert_allclose(nxt, [(p, v) for p, v, _, _ in ref], rtol=0, atol=1e-15)
    assert r.tolist() == [x[2] for x in ref]
    assert done.tolist() == [x[3] for x in ref] == succ.tolist()


def test_braking_matches_pure_step():
    rng = np.random.default_rng(1)
    states = _uniform("symseed/BrakingCar-v0", rng)
    actions = rng.integers(7, size=N)
    nxt, r, done, succ = vec_dynamics("symseed/BrakingCar-v0").step(states, actions, rng)
    ref = [braking_car.step(v, p, braking_car.DECELERATIONS[a])
           for (v, p), a in zip(states.tolist(), actions)]
    np.testing.assert_allclose(nxt, [(v, p) for v, p, _, _ in ref], rtol=0, atol=1e-12)
    assert r.tolist() == [x[2] for x in ref]
    assert done.tolist() == [x[3] for x in ref]
    assert succ.tolist() == [x[3] and x[1] < braking_car.OBSTACLE for x in ref]


@pytest.mark.parametrize("env_id", ["CartPole-v1", "symseed/OfficeWorld1-v0",
                                    "symseed/OfficeWorld3-v0"])
def test_matches_gym_step(env_id):
    """Against gymnasium's own env (Office World with slip 0: deterministic)."""
    kwargs = {"slip": 0.0} if "Office" in env_id else {}
    rng = np.random.default_rng(2)
    dyn = vec_dynamics(env_id, kwargs)
    env = gym.make(env_id, **kwargs)
    states = _uniform(env_id, rng, 300)
    actions = rng.integers(env.action_space.n, size=300)
    nxt, r, done, succ = dyn.step(states, actions, rng)
    for i, (s, a) in enumerate(zip(states.tolist(), actions)):
        env.reset(seed=i)
        set_state(env, s)
        _, ri, di, _, info = env.step(int(a))
        np.testing.assert_allclose(nxt[i], get_state(env), rtol=0, atol=1e-12)
        assert (r[i], done[i]) == (ri, di)
        if "is_success" in info:
            assert succ[i] == info["is_success"]


def test_office_slip_is_perpendicular_at_its_rate():
    dyn = vec_dynamics("symseed/OfficeWorld1-v0", {"slip": 0.2})
    rng = np.random.default_rng(3)
    n = 20000
    start = np.tile([[13.0, 13.0, 0.0, 0.0]], (n, 1))  # the middle of a room: every move free
    nxt, *_ = dyn.step(start, np.full(n, 3), rng)  # right
    moved = nxt[:, :2] - start[:, :2]
    right = (moved == [0, 1]).all(1).mean()
    up = (moved == [-1, 0]).all(1).mean()
    down = (moved == [1, 0]).all(1).mean()
    assert abs(right - 0.8) < 0.015 and abs(up - 0.1) < 0.01 and abs(down - 0.1) < 0.01
    assert right + up + down == 1.0


def test_gym_fallback_matches_batched_dynamics():
    from symseed.agents.dynamics import GymDynamics
    from symseed.envs import SuccessInfo

    rng = np.random.default_rng(4)
    states = _uniform("symseed/SafariCar-v0", rng, 200)
    actions = rng.integers(3, size=200)
    fallback = GymDynamics(lambda: SuccessInfo(gym.make("symseed/SafariCar-v0")), 4,
                           get_state, set_state)
    got = fallback.step(states, actions, np.random.default_rng(0))
    want = vec_dynamics("symseed/SafariCar-v0").step(states, actions, rng)
    np.testing.assert_allclose(got[0], want[0], rtol=0, atol=1e-15)
    for g, w in zip(got[1:], want[1:]):
        assert g.tolist() == w.tolist()


def test_q_learning_runs_on_an_env_without_batched_dynamics():
    from symseed.agents import default_config, run

    assert vec_dynamics("MountainCar-v0") is None
    r = run(default_config("MountainCar-v0", "q-learning", episodes=3, eval_every=0,
                           eval_episodes=1, hyperparams={"batch": 3}))
    assert r.summary["episodes"] == 3 and r.summary["env_steps"] == sum(
        r.train["episode_length"])
    assert all(1 <= n <= 200 for n in r.train["episode_length"])
