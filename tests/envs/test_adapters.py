"""State adapters for the five classic-control ids, and the SuccessInfo wrapper."""

from __future__ import annotations

import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401
from symseed.envs import CLASSIC_IDS, SuccessInfo, adapter_for, get_state, set_state
from symseed.errors import EnvStateError, UsageError

STATES = {
    "CartPole-v1": (0.5, -1.25, 0.1, 2.0),
    "Pendulum-v1": (2.0, -3.5),
    "MountainCar-v0": (-0.9, 0.031),
    "MountainCarContinuous-v0": (0.1, -0.0625),
    "Acrobot-v1": (1.0, -2.5, 3.0, -20.0),
}


def test_the_five_classic_ids():
    assert set(CLASSIC_IDS) == set(STATES)


@pytest.mark.parametrize("env_id", sorted(STATES))
def test_set_then_get_round_trips(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    state = STATES[env_id]
    obs = set_state(env, state)
    assert get_state(env) == state
    assert env.unwrapped.state.dtype == np.float64
    assert env.unwrapped.state.tolist() == list(state)
    assert obs.dtype == np.float32 and obs in env.observation_space
    # the environment steps on from the set state
    env.step(env.action_space.sample())
    assert get_state(env) != state


@pytest.mark.parametrize(
    ("env_id", "expected_obs"),
    [
        ("CartPole-v1", [0.5, -1.25, 0.1, 2.0]),
        ("Pendulum-v1", [math.cos(2.0), math.sin(2.0), -3.5]),
        ("MountainCar-v0", [-0.9, 0.031]),
        ("MountainCarContinuous-v0", [0.1, -0.0625]),
        ("Acrobot-v1", [math.cos(1.0), math.sin(1.0), math.cos(-2.5), math.sin(-2.5), 3.0, -20.0]),
    ],
)
def test_set_state_returns_the_observation_of_the_state(env_id, expected_obs):
    env = gym.make(env_id)
    env.reset(seed=0)
    obs = set_state(env, STATES[env_id])
    assert obs.tolist() == np.array(expected_obs, dtype=np.float32).tolist()


def test_pendulum_observation_is_cos_sin_thetadot_not_the_state():
    env = gym.make("Pendulum-v1")
    env.reset(seed=0)
    obs = set_state(env, (-math.pi / 2, 0.75))
    assert obs.tolist() == pytest.approx([0.0, -1.0, 0.75], abs=1e-7)
    assert get_state(env) == (-math.pi / 2, 0.75)


def test_cartpole_steps_beyond_terminated_is_cleared():
    env = gym.make("CartPole-v1")
    env.reset(seed=0)
    set_state(env, (2.39, 2.0, 0.0, 0.0))
    _, reward, terminated, _, _ = env.step(1)  # x: 2.39 + 0.02 * 2.0 > 2.4
    assert terminated and reward == 1.0
    assert env.unwrapped.steps_beyond_terminated == 0
    set_state(env, (0.0, 0.0, 0.0, 0.0))
    assert env.unwrapped.steps_beyond_terminated is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "step() after terminated" warning
        _, reward, terminated, _, _ = env.unwrapped.step(1)
    assert reward == 1.0 and not terminated


def test_mountain_car_reaches_the_goal_from_a_set_state():
    env = SuccessInfo(gym.make("MountainCar-v0"))
    env.reset(seed=0)
    set_state(env, (0.49, 0.07))
    _, _, terminated, _, info = env.step(2)
    assert terminated and info["is_success"] is True


@pytest.mark.parametrize(
    ("env_id", "state", "message"),
    [
        ("CartPole-v1", (0.0, 0.0, 0.3, 0.0),
         "CartPole-v1: state variable 'theta' = 0.3 is outside "
         "[-0.20943951023931953, 0.20943951023931953]"),
        ("CartPole-v1", (0.0, 4.0, 0.0, 0.0),
         "CartPole-v1: state variable 'x_dot' = 4.0 is outside [-3.0, 3.0]"),
        ("Pendulum-v1", (0.0, 0.0, 0.0),
         "Pendulum-v1: state must have 2 values (theta, theta_dot), got 3: (0.0, 0.0, 0.0)"),
        ("Pendulum-v1", (4.0, 0.0),
         "Pendulum-v1: state variable 'theta' = 4.0 is outside "
         "[-3.141592653589793, 3.141592653589793]"),
        ("MountainCar-v0", (0.7, 0.0),
         "MountainCar-v0: state variable 'position' = 0.7 is outside [-1.2, 0.6]"),
        ("MountainCarContinuous-v0", (0.0, -0.08),
         "MountainCarContinuous-v0: state variable 'velocity' = -0.08 is outside [-0.07, 0.07]"),
        ("Acrobot-v1", (0.0, 0.0, 0.0, 30.0),
         "Acrobot-v1: state variable 'theta2_dot' = 30.0 is outside "
         "[-28.274333882308138, 28.274333882308138]"),
    ],
)
def test_set_state_validates(env_id, state, message):
    env = gym.make(env_id)
    env.reset(seed=0)
    before = get_state(env)
    with pytest.raises(EnvStateError, match=f"^{re.escape(message)}$"):
        set_state(env, state)
    assert get_state(env) == before  # untouched


def test_no_adapter_for_other_envs():
    env = gym.make("Blackjack-v1")
    with pytest.raises(UsageError, match="no state adapter for BlackjackEnv; adapters exist for "
                                         "CartPole-v1.*, FrozenLake-v1, .*Taxi-v4$"):
        set_state(env, (0,))


def test_get_state_before_reset():
    with pytest.raises(EnvStateError, match="CartPole-v1: the environment has no state yet"):
        get_state(gym.make("CartPole-v1"))


# -- success signals ---------------------------------------------------------------------------


def test_cartpole_success_is_surviving_to_the_time_limit():
    env = SuccessInfo(gym.make("CartPole-v1", max_episode_steps=5))
    env.reset(seed=0)
    infos = [env.step(i % 2)[4] for i in range(5)]
    assert [i["is_success"] for i in infos] == [False, False, False, False, True]
    env.reset(seed=0)
    set_state(env, (2.39, 2.0, 0.0, 0.0))
    _, _, terminated, _, info = env.step(1)
    assert terminated and info["is_success"] is False


def test_pendulum_success_is_upright_at_the_end():
    adapter = adapter_for(gym.make("Pendulum-v1"))
    env = SuccessInfo(gym.make("Pendulum-v1", max_episode_steps=1))
    env.reset(seed=0)
    set_state(env, (0.0, 0.0))
    _, _, _, truncated, info = env.step(np.array([0.0], np.float32))
    assert truncated and info["is_success"] is True
    env.reset(seed=0)
    set_state(env, (math.pi, 0.0))
    assert env.step(np.array([0.0], np.float32))[4]["is_success"] is False
    # theta is normalised: two turns from upright is upright; spinning fast is not a success
    unwrapped = env.unwrapped
    unwrapped.state = np.array([4 * math.pi + 0.05, 0.5])
    assert adapter.is_success(env, False, True) is True
    unwrapped.state = np.array([0.05, 2.0])
    assert adapter.is_success(env, False, True) is False
    assert adapter.is_success(env, False, False) is False


def test_acrobot_success_is_termination():
    adapter = adapter_for(gym.make("Acrobot-v1"))
    assert adapter.is_success(None, True, False) is True
    assert adapter.is_success(None, False, True) is False


def test_success_info_passes_symseed_envs_through():
    env = SuccessInfo(gym.make("symseed/BrakingCar-v0"))
    env.reset(options={"state": (4.0, 0.0)})
    assert env.step(2)[4] == {"is_success": True}
