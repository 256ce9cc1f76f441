"""Registration, Gymnasium's checker and seeded determinism over every registered symseed id."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import symseed  # noqa: F401  (registers the environments)
from symseed.envs import ENV_IDS, register

REGISTERED = sorted(i for i in gym.registry if i.startswith("symseed/"))


def test_the_registered_ids_are_exactly_the_documented_ones():
    assert sorted(
        [
            "symseed/SafariCar-v0",
            "symseed/BrakingCar-v0",
            "symseed/BrakingCarContinuous-v0",
            "symseed/OfficeWorld1-v0",
            "symseed/OfficeWorld2-v0",
            "symseed/OfficeWorld3-v0",
        ]
    ) == REGISTERED
    assert sorted(ENV_IDS) == REGISTERED


def test_register_is_idempotent_and_silent():
    before = {i: gym.registry[i] for i in REGISTERED}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        register()
        register()
    assert {i: gym.registry[i] for i in REGISTERED} == before


@pytest.mark.parametrize(
    ("env_id", "cap"),
    [
        ("symseed/SafariCar-v0", 500),
        ("symseed/BrakingCar-v0", 200),
        ("symseed/BrakingCarContinuous-v0", 200),
        ("symseed/OfficeWorld1-v0", 500),
        ("symseed/OfficeWorld2-v0", 500),
        ("symseed/OfficeWorld3-v0", 500),
    ],
)
def test_episode_caps(env_id, cap):
    assert gym.spec(env_id).max_episode_steps == cap


@pytest.mark.parametrize("env_id", REGISTERED)
def test_check_env_passes_without_warnings(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def _rollout(env_id: str, seed: int, steps: int = 300, **kwargs):
    env = gym.make(env_id, **kwargs)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    trace = [obs.tolist()]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        trace.append((obs.tolist(), reward, terminated, truncated, sorted(info.items())))
        if terminated or truncated:
            obs, _ = env.reset()
            trace.append(obs.tolist())
    env.close()
    return trace


@pytest.mark.parametrize("env_id", REGISTERED)
def test_same_seed_same_rollout(env_id):
    first = _rollout(env_id, seed=7)
    assert first == _rollout(env_id, seed=7)
    assert first != _rollout(env_id, seed=8)


def test_office_world_slip_is_a_constructor_argument():
    env = gym.make("symseed/OfficeWorld1-v0", slip=0.0)
    assert env.unwrapped.slip == 0.0
    assert gym.make("symseed/OfficeWorld2-v0").unwrapped.slip == 0.2
    with pytest.raises(ValueError, match=r"OfficeWorld3-v0: slip must be a probability in \[0, 1\], got 1.5"):
        gym.make("symseed/OfficeWorld3-v0", slip=1.5)


@pytest.mark.parametrize("env_id", REGISTERED)
def test_every_step_reports_is_success(env_id):
    env = gym.make(env_id)
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(20):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        assert isinstance(info["is_success"], (bool, np.bool_))
        if terminated or truncated:
            break
