"""Braking Car (discrete and continuous): hand-computed transitions, crash, clean stop."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401
from symseed.envs import braking_car, braking_car_continuous, get_state

TOL = 1e-12


def _step(env_id, state, action):
    env = gym.make(env_id)
    env.reset(options={"state": state})
    _, reward, terminated, truncated, info = env.step(action)
    assert truncated is False
    return get_state(env), reward, terminated, info["is_success"]


def test_decelerations_are_symsims():
    assert braking_car.DECELERATIONS == (-10.0, -5.0, -2.5, -0.5, -0.05, -0.01, -0.001)
    assert gym.make("symseed/BrakingCar-v0").action_space == gym.spaces.Discrete(7)


def test_clean_stop():
    # v = 4, a = -2.5: stops at t = 1.6 s after 4 * 1.6 - 1.25 * 1.6^2 = 3.2 m
    (v, p), reward, terminated, success = _step("symseed/BrakingCar-v0", (4.0, 0.0), 2)
    assert v == 0.0 and p == pytest.approx(3.2, abs=TOL)
    assert (reward, terminated, success) == (-2.5, True, True)


def test_stop_exactly_at_the_end_of_the_step():
    # v = 5, a = -2.5: v + 2a = 0, stops at t = 2 s after 10 - 5 = 5 m
    assert _step("symseed/BrakingCar-v0", (5.0, 1.0), 2) == ((0.0, 6.0), -2.5, True, True)


def test_crash():
    # v = 10, a = -0.5: t = 2, p' = 20 - 1 = 19 >= 10
    assert _step("symseed/BrakingCar-v0", (10.0, 0.0), 3) == ((0.0, 10.0), -100.0, True, False)


def test_stopping_exactly_at_the_obstacle_is_a_crash():
    # v = 10, a = -5: stops at t = 2 after exactly 10 m
    assert _step("symseed/BrakingCar-v0", (10.0, 0.0), 1) == ((0.0, 10.0), -100.0, True, False)


def test_still_moving():
    # v = 3, a = -0.5: v' = 2, p' = 2 + 6 - 1 = 7
    assert _step("symseed/BrakingCar-v0", (3.0, 2.0), 3) == ((2.0, 7.0), -0.5, False, False)


def test_tiny_braking():
    # v = 0.1, a = -0.001: v' = 0.098, p' = 0.2 - 0.002 = 0.198
    (v, p), reward, terminated, success = _step("symseed/BrakingCar-v0", (0.1, 0.0), 6)
    assert (v, p) == pytest.approx((0.098, 0.198), abs=TOL)
    assert (reward, terminated, success) == (-0.001, False, False)


def test_a_stop_sets_v_to_exactly_zero():
    """symsim's max(v + a t, 0) with t = -v/a can leave a float residue: v = 0.013, a = -0.05."""
    assert max(0.013 + (-0.05) * (-0.013 / -0.05), 0.0) == pytest.approx(1.7347e-18, rel=1e-4)
    v, p, reward, terminated = braking_car.step(0.013, 0.0, -0.05)
    assert v == 0.0 and terminated is True and p == pytest.approx(0.013**2 / 0.1, abs=TOL)


def test_already_stopped_stays():
    assert braking_car.step(0.0, 4.0, -10.0) == (0.0, 4.0, -10.0, True)


def test_episodes_end_within_100_steps_with_the_least_braking():
    """The docstring's bound: the slowest car that does not stop in one step."""
    env = gym.make("symseed/BrakingCar-v0")
    longest = 0
    for v0 in np.linspace(0.002, 0.2, 100):
        env.reset(options={"state": (float(v0), 0.0)})
        for t in range(1, 201):  # noqa: B007 (t: read after the loop)
            _, _, terminated, truncated, _ = env.step(6)
            if terminated:
                break
        assert terminated and not truncated
        longest = max(longest, t)
    assert 60 <= longest <= 100


def test_default_start_is_non_final():
    env = gym.make("symseed/BrakingCar-v0")
    for seed in range(50):
        env.reset(seed=seed)
        v, p = get_state(env)
        assert 0.0 < v <= 15.0 and 0.0 <= p < 10.0


# -- continuous braking pressure ---------------------------------------------------------------


def test_pressure_is_linear_over_the_normalised_action():
    assert braking_car_continuous.pressure(-1.0) == pytest.approx(0.001, abs=TOL)
    assert braking_car_continuous.pressure(1.0) == pytest.approx(10.0, abs=TOL)
    assert braking_car_continuous.pressure(0.0) == pytest.approx(5.0005, abs=TOL)
    assert braking_car_continuous.pressure(3.0) == pytest.approx(10.0, abs=TOL)  # clipped
    assert braking_car_continuous.pressure(-7.0) == pytest.approx(0.001, abs=TOL)


def test_continuous_action_space():
    env = gym.make("symseed/BrakingCarContinuous-v0")
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)


def test_continuous_clean_stop():
    # u = 0.5 -> b = 0.001 + 1.5 * 4.9995 = 7.50025; v = 4 stops at t = 4/7.50025 after
    # 16 / (2 * 7.50025) = 1.06663111229625679144... m
    (v, p), reward, terminated, success = _step(
        "symseed/BrakingCarContinuous-v0", (4.0, 0.0), np.array([0.5], dtype=np.float32)
    )
    assert v == 0.0 and p == pytest.approx(1.0666311122962567914, abs=TOL)
    assert reward == pytest.approx(-7.50025, abs=TOL)
    assert (terminated, success) == (True, True)


def test_continuous_crash_and_moving():
    env_id = "symseed/BrakingCarContinuous-v0"
    assert _step(env_id, (10.0, 0.0), np.array([-1.0], np.float32)) == (
        (0.0, 10.0), -100.0, True, False
    )
    # u = -1 -> b = 0.001: v' = 0.998, p' = 2 - 0.002 = 1.998
    (v, p), reward, terminated, success = _step(env_id, (1.0, 0.0), [-1.0])
    assert (v, p) == pytest.approx((0.998, 1.998), abs=TOL)
    assert reward == pytest.approx(-0.001, abs=TOL)
    assert (terminated, success) == (False, False)


def test_continuous_uses_the_discrete_dynamics():
    rng = np.random.default_rng(1)
    env = gym.make("symseed/BrakingCarContinuous-v0")
    for _ in range(50):
        state = (rng.uniform(0, 15), rng.uniform(0, 10))
        u = rng.uniform(-1, 1)
        env.reset(options={"state": state})
        _, reward, terminated, _, _ = env.step(np.array([u]))
        expected = braking_car.step(*state, -braking_car_continuous.pressure(u))
        assert (*get_state(env), reward, terminated) == expected


def test_continuous_action_of_the_wrong_size():
    env = gym.make("symseed/BrakingCarContinuous-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="must hold one value"):
        env.unwrapped.step(np.array([0.1, 0.2]))
