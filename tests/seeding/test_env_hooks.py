"""The per-environment terminal test and the fast path of state validation."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings, strategies as st

from symseed.envs import is_terminal, state_spec
from symseed.errors import EnvStateError, UsageError


@pytest.mark.parametrize("env_id, state, terminal", [
    ("symseed/SafariCar-v0", (2.4, 0.0), True),
    ("symseed/SafariCar-v0", (2.3999, 0.07), False),
    ("symseed/BrakingCar-v0", (0.0, 5.0), True),
    ("symseed/BrakingCar-v0", (3.0, 10.0), True),
    ("symseed/BrakingCar-v0", (3.0, 9.99), False),
    ("symseed/BrakingCarContinuous-v0", (0.0, 1.0), True),
    ("symseed/OfficeWorld1-v0", (15, 18, 1, 1), True),
    ("symseed/OfficeWorld1-v0", (15, 18, 1, 0), False),
    ("symseed/OfficeWorld1-v0", (26, 26, 1, 1), False),
    ("symseed/OfficeWorld2-v0", (26, 26, 1, 1), True),
    ("symseed/OfficeWorld3-v0", (26, 26, 1, 1), True),
    ("symseed/OfficeWorld3-v0", (15, 18, 1, 1), True),
    ("CartPole-v1", (2.4, 0.0, 0.2094, 0.0), False),
    ("MountainCar-v0", (0.5, 0.0), True),
    ("MountainCar-v0", (0.5, -0.001), False),
    ("MountainCarContinuous-v0", (0.45, 0.01), True),
    ("MountainCarContinuous-v0", (0.44, 0.01), False),
    ("Pendulum-v1", (0.0, 0.0), False),
    ("Acrobot-v1", (math.pi, 0.0, 0.0, 0.0), True),
    ("Acrobot-v1", (0.0, 0.0, 0.0, 0.0), False),
])
def test_is_terminal(env_id, state, terminal):
    assert is_terminal(env_id, state) is terminal


def test_is_terminal_of_an_unknown_id():
    with pytest.raises(UsageError, match="no state bounds"):
        is_terminal("Nope-v0", (0.0,))


def _outcome(spec, state):
    try:
        return spec.validate(state, "env")
    except EnvStateError as e:
        return type(e)


@settings(max_examples=200, deadline=None)
@given(env_id=st.sampled_from(["symseed/SafariCar-v0", "symseed/OfficeWorld1-v0"]),
       values=st.lists(st.one_of(st.floats(min_value=-30, max_value=30), st.just(math.nan), st.just(math.inf),

                                 st.integers(-3, 30), st.booleans()), min_size=2, max_size=4))
def test_fast_validation_agrees_with_the_general_path(env_id, values):
    spec = state_spec(env_id)
    fast, general = _outcome(spec, tuple(values)), _outcome(spec, list(values))
    assert fast == general
    if isinstance(fast, tuple):
        assert [type(x) for x in fast] == [type(x) for x in general]
