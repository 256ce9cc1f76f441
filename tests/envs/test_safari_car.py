"""Safari Car: hand-computed transitions (high-precision values of equations (1)-(2))."""

from __future__ import annotations

import importlib.util
import pathlib

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401
from symseed.envs import get_state, safari_car

TOL = 1e-12

# (p, v, a) -> (p', v', reward); values computed with 30-digit arithmetic (mpmath), e.g. from
# (0.5, 0): v' = (a - 1) 0.001 - 0.0025 cos(1.5), cos(1.5) = 0.0707372016677029100881...
GOLDEN = [
    ((0.5, 0.0, 0), (0.498823156995830742725, -0.001176843004169257275, -1.0)),
    ((0.5, 0.0, 1), (0.499823156995830742725, -0.000176843004169257275, -1.0)),
    ((0.5, 0.0, 2), (0.500823156995830742725, 0.000823156995830742725, -1.0)),
    # right segment (p > 0.6): cos(3 (1.0 - 1.8)) = cos(-2.4)
    ((1.0, 0.0, 2), (1.002843484288853113749, 0.002843484288853113749, -1.0)),
    # p = 0.6 still uses the left formula
    ((0.6, 0.0, 1), (0.600568005236732717638, 0.000568005236732717638, 1.0)),
    ((0.61, 0.0, 1), (0.612274071318394861130, 0.002274071318394861130, 1.0)),
    # landing on the centre summit region [0.6, 0.65]: the local reward
    ((0.55, 0.06, 1), (0.610197802222016834881, 0.060197802222016834881, 1.0)),
    # velocity clipped at 0.07 (the unclipped v' is 0.0734999116...)
    ((0.75, 0.07, 2), (0.82, 0.07, -1.0)),
]


@pytest.mark.parametrize(("start", "expected"), GOLDEN)
def test_golden_transitions(start, expected):
    p, v, a = start
    p1, v1, reward, terminated = safari_car.step(p, v, a)
    assert (p1, v1) == pytest.approx(expected[:2], abs=TOL)
    assert reward == expected[2]
    assert terminated is False


def test_left_wall_stops_the_car():
    # v' = -0.05 - 0.001 - 0.0025 cos(-3.57) = -0.04872592868..., p' = -1.2387... <= -1.2
    assert safari_car.step(-1.19, -0.05, 0) == (-1.2, 0.0, -1.0, False)


def test_rightmost_summit_ends_the_episode_with_1000_and_success():
    env = gym.make("symseed/SafariCar-v0")
    env.reset(options={"state": (2.35, 0.07)})
    obs, reward, terminated, truncated, info = env.step(2)
    # v' = 0.07 + 0.001 - 0.0025 cos(1.65) = 0.07119... -> 0.07; p' = 2.42 -> 2.4
    assert get_state(env) == (2.4, 0.07)
    assert (reward, terminated, truncated, info) == (1000.0, True, False, {"is_success": True})
    assert obs.tolist() == [np.float32(2.4), np.float32(0.07)]


def test_no_success_elsewhere():
    env = gym.make("symseed/SafariCar-v0")
    env.reset(options={"state": (0.55, 0.06)})
    _, reward, terminated, _, info = env.step(1)
    assert (reward, terminated, info["is_success"]) == (1.0, False, False)


def test_env_step_is_the_pure_step():
    env = gym.make("symseed/SafariCar-v0")
    rng = np.random.default_rng(0)
    for _ in range(50):
        p, v = rng.uniform(-1.2, 2.4), rng.uniform(-0.07, 0.07)
        a = int(rng.integers(3))
        env.reset(options={"state": (p, v)})
        _, reward, terminated, _, _ = env.step(a)
        assert (*get_state(env), reward, terminated) == safari_car.step(p, v, a)


def test_default_start_is_the_left_valley_at_rest():
    env = gym.make("symseed/SafariCar-v0")
    for seed in range(20):
        env.reset(seed=seed)
        p, v = get_state(env)
        assert -0.6 <= p <= -0.4 and v == 0.0


def test_energy_pumping_reaches_the_summit_within_the_cap():
    env = gym.make("symseed/SafariCar-v0")
    env.reset(options={"state": (-0.5, 0.0)})
    for t in range(1, 501):  # noqa: B007 (t: read after the loop)
        _, _, terminated, truncated, info = env.step(2 if get_state(env)[1] >= 0 else 0)
        if terminated or truncated:
            break
    assert info["is_success"] and t == 154


EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "safari.py"


@pytest.mark.skipif(not EXAMPLE.exists(), reason="examples/safari.py is not in this checkout")
def test_the_example_file_is_the_package_step():
    """One source: the example's step is the environment's (same semantics by identity)."""
    spec = importlib.util.spec_from_file_location("_safari_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.step is safari_car.step
    assert (module.F, module.G) == (safari_car.F, safari_car.G) == (0.001, 0.0025)
