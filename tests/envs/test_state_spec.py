"""StateSpec, state_spec(env_id), and reset(options={"state": ...}) with its error messages."""

from __future__ import annotations

import dataclasses
import math
import re

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401
from symseed.envs import CLASSIC_IDS, ENV_IDS, StateSpec, get_state, set_state, state_spec
from symseed.errors import EnvStateError, UsageError

EXPECTED_BOUNDS = {
    "symseed/SafariCar-v0": (("p", "v"), (-1.2, -0.07), (2.4, 0.07), (False, False)),
    "symseed/BrakingCar-v0": (("v", "p"), (0.0, 0.0), (15.0, 10.0), (False, False)),
    "symseed/BrakingCarContinuous-v0": (("v", "p"), (0.0, 0.0), (15.0, 10.0), (False, False)),
    "symseed/OfficeWorld1-v0": (
        ("row", "col", "has_coffee", "has_mail"), (0, 0, 0, 0), (26, 26, 1, 1), (True,) * 4
    ),
    "symseed/OfficeWorld2-v0": (
        ("row", "col", "has_coffee", "has_mail"), (0, 0, 0, 0), (26, 26, 1, 1), (True,) * 4
    ),
    "symseed/OfficeWorld3-v0": (
        ("row", "col", "has_coffee", "has_mail"), (0, 0, 0, 0), (26, 26, 1, 1), (True,) * 4
    ),
    "CartPole-v1": (
        ("x", "x_dot", "theta", "theta_dot"),
        (-2.4, -3.0, -0.20943951023931953, -3.5),
        (2.4, 3.0, 0.20943951023931953, 3.5),
        (False,) * 4,
    ),
    "Pendulum-v1": (("theta", "theta_dot"), (-math.pi, -8.0), (math.pi, 8.0), (False, False)),
    "MountainCar-v0": (("position", "velocity"), (-1.2, -0.07), (0.6, 0.07), (False, False)),
    "MountainCarContinuous-v0": (
        ("position", "velocity"), (-1.2, -0.07), (0.6, 0.07), (False, False)
    ),
    "Acrobot-v1": (
        ("theta1", "theta2", "theta1_dot", "theta2_dot"),
        (-math.pi, -math.pi, -4 * math.pi, -9 * math.pi),
        (math.pi, math.pi, 4 * math.pi, 9 * math.pi),
        (False,) * 4,
    ),
}


@pytest.mark.parametrize("env_id", sorted(EXPECTED_BOUNDS))
def test_state_spec_bounds(env_id):
    spec = state_spec(env_id)
    assert (spec.names, spec.low, spec.high, spec.integer) == EXPECTED_BOUNDS[env_id]
    assert all(math.isfinite(x) for x in spec.low + spec.high)


def test_state_spec_covers_every_symseed_and_classic_id():
    assert set(EXPECTED_BOUNDS) == set(ENV_IDS) | set(CLASSIC_IDS)


@pytest.mark.parametrize("env_id", sorted(EXPECTED_BOUNDS))
def test_state_spec_matches_the_environment(env_id):
    """The spec's variables are the entries of env.unwrapped.state."""
    env = gym.make(env_id)
    env.reset(seed=0)
    assert len(env.unwrapped.state) == len(state_spec(env_id).names)
    if env_id in ENV_IDS:
        box = env.observation_space
        assert box.low.tolist() == pytest.approx(list(state_spec(env_id).low))
        assert box.high.tolist() == pytest.approx(list(state_spec(env_id).high))


def test_unknown_id_lists_the_known_ones():
    with pytest.raises(UsageError) as info:
        state_spec("LunarLander-v3")
    message = str(info.value)
    assert message.startswith("no state bounds for environment id 'LunarLander-v3'; known ids: ")
    for env_id in EXPECTED_BOUNDS:
        assert env_id in message


def test_state_spec_is_frozen_and_checked():
    spec = state_spec("symseed/SafariCar-v0")
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.low = (0.0, 0.0)
    with pytest.raises(ValueError, match="same length"):
        StateSpec(("a", "b"), (0.0,), (1.0, 1.0), (False, False))
    with pytest.raises(ValueError, match="finite"):
        StateSpec(("a",), (0.0,), (math.inf,), (False,))
    with pytest.raises(ValueError, match="finite with low <= high"):
        StateSpec(("a",), (1.0,), (0.0,), (False,))
    with pytest.raises(ValueError, match="integer bounds"):
        StateSpec(("a",), (0.5,), (2,), (True,))


# -- reset(options={"state": ...}) round trips --------------------------------------------------

ROUND_TRIPS = {
    "symseed/SafariCar-v0": (0.3, -0.02),
    "symseed/BrakingCar-v0": (7.5, 2.25),
    "symseed/BrakingCarContinuous-v0": (15.0, 0.0),
    "symseed/OfficeWorld1-v0": (26, 0, 1, 0),
    "symseed/OfficeWorld2-v0": (13, 13, 0, 1),
    "symseed/OfficeWorld3-v0": (0, 26, 1, 1),
}


@pytest.mark.parametrize("env_id", sorted(ROUND_TRIPS))
def test_reset_to_a_state_round_trips(env_id):
    state = ROUND_TRIPS[env_id]
    env = gym.make(env_id)
    obs, info = env.reset(seed=3, options={"state": state})
    assert info == {}
    assert get_state(env) == state
    assert env.unwrapped.state == state
    assert obs.dtype == np.float32
    assert obs.tolist() == pytest.approx(list(state), rel=1e-7)
    # a mapping from the variable names works too, and so does a numpy array
    names = state_spec(env_id).names
    env.reset(options={"state": dict(zip(names, state))})
    assert get_state(env) == state
    env.reset(options={"state": np.array(state)})
    assert get_state(env) == state
    assert all(type(x) is type(y) for x, y in zip(get_state(env), state))
    # without the option, the default start distribution is back
    env.reset(seed=3)
    assert get_state(env) != state


def test_reset_state_keeps_float_values_exact():
    env = gym.make("symseed/SafariCar-v0")
    env.reset(options={"state": (np.float64(0.1), 0.07)})
    assert get_state(env) == (0.1, 0.07)
    assert type(get_state(env)[0]) is float


def test_integer_variables_accept_integral_floats():
    env = gym.make("symseed/OfficeWorld1-v0")
    env.reset(options={"state": (3.0, 4.0, 0.0, 1.0)})
    state = get_state(env)
    assert state == (3, 4, 0, 1) and all(type(x) is int for x in state)


def test_set_state_mid_episode_returns_the_observation():
    env = gym.make("symseed/BrakingCar-v0")
    env.reset(seed=0)
    obs = set_state(env, (3.0, 5.0))
    assert obs.tolist() == [3.0, 5.0]
    _, reward, terminated, _, _ = env.step(3)  # a = -0.5: v = 2, p = 5 + 6 - 1 = 10 -> crash
    assert (get_state(env), reward, terminated) == ((0.0, 10.0), -100.0, True)


ERRORS = [
    ("symseed/SafariCar-v0", (0.0, 0.5),
     "SafariCar-v0: state variable 'v' = 0.5 is outside [-0.07, 0.07]"),
    ("symseed/SafariCar-v0", (-1.3, 0.0),
     "SafariCar-v0: state variable 'p' = -1.3 is outside [-1.2, 2.4]"),
    ("symseed/SafariCar-v0", (0.0, 0.0, 1.0),
     "SafariCar-v0: state must have 2 values (p, v), got 3: (0.0, 0.0, 1.0)"),
    ("symseed/SafariCar-v0", [[0.0, 0.0]],
     "SafariCar-v0: state must be a flat sequence of 2 values (p, v), got shape (1, 2): [[0.0, 0.0]]"),
    ("symseed/SafariCar-v0", 0.5,
     "SafariCar-v0: state must be a flat sequence of 2 values (p, v), got shape (): 0.5"),
    ("symseed/SafariCar-v0", (float("nan"), 0.0),
     "SafariCar-v0: state variable 'p' = nan is not a finite number"),
    ("symseed/SafariCar-v0", ("0.1", 0.0),
     "SafariCar-v0: state variable 'p' = '0.1' is not a real number"),
    ("symseed/SafariCar-v0", {"p": 0.0},
     "SafariCar-v0: state mapping has missing 'v'; expected 2 values (p, v)"),
    ("symseed/SafariCar-v0", {"p": 0.0, "v": 0.0, "x": 1.0},
     "SafariCar-v0: state mapping has unknown 'x'; expected 2 values (p, v)"),
    ("symseed/BrakingCar-v0", (16.0, 0.0),
     "BrakingCar-v0: state variable 'v' = 16.0 is outside [0.0, 15.0]"),
    ("symseed/BrakingCarContinuous-v0", (1.0, 10.5),
     "BrakingCarContinuous-v0: state variable 'p' = 10.5 is outside [0.0, 10.0]"),
    ("symseed/OfficeWorld1-v0", (27, 0, 0, 0),
     "OfficeWorld1-v0: state variable 'row' = 27 is outside [0, 26]"),
    ("symseed/OfficeWorld2-v0", (2, 1.5, 0, 0),
     "OfficeWorld2-v0: state variable 'col' = 1.5 is not an integer"),
    ("symseed/OfficeWorld3-v0", (2, 1, 0, 2),
     "OfficeWorld3-v0: state variable 'has_mail' = 2 is outside [0, 1]"),
    ("symseed/OfficeWorld3-v0", (2, 1, True, 0),
     "OfficeWorld3-v0: state variable 'has_coffee' = True is not a real number"),
]


@pytest.mark.parametrize(("env_id", "state", "message"), ERRORS)
def test_reset_rejects_bad_states_with_a_clear_message(env_id, state, message):
    env = gym.make(env_id)
    with pytest.raises(EnvStateError, match=f"^{re.escape(message)}$"):
        env.reset(options={"state": state})
    env.reset(seed=0)
    with pytest.raises(EnvStateError, match=f"^{re.escape(message)}$"):
        set_state(env, state)


def test_unknown_reset_options_are_refused():
    env = gym.make("symseed/SafariCar-v0")
    with pytest.raises(ValueError, match=r"SafariCar-v0: unknown reset options \['State'\]"):
        env.reset(options={"State": (0.0, 0.0)})


def test_get_state_before_reset_is_an_error():
    env = gym.make("symseed/SafariCar-v0")
    with pytest.raises(EnvStateError, match="SafariCar-v0: the environment has no state yet"):
        get_state(env)


@pytest.mark.parametrize("env_id", sorted(ROUND_TRIPS))
def test_states_stay_plain_python_numbers_inside_the_bounds(env_id):
    spec = state_spec(env_id)
    env = gym.make(env_id)
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(100):
        state = get_state(env)
        assert [type(x) for x in state] == [int if i else float for i in spec.integer]
        assert all(lo <= x <= hi for x, lo, hi in zip(state, spec.low, spec.high))
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
