"""One bounds type and one validator (symseed.core.bounds) behind both symseed.Var and
StateSpec: they accept the same bounds, normalise them alike, and refuse with the same reason."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, strategies as st

from symseed import Var
from symseed.core.bounds import Bounds, check_bounds
from symseed.envs import StateSpec
from symseed.errors import BoundsError

_ends = st.one_of(st.integers(-5, 5), st.floats(-5, 5), st.sampled_from([math.inf, -math.inf, math.nan, 0.5]))


@given(lo=_ends, hi=_ends, integer=st.booleans())
def test_var_and_state_spec_share_one_validator(lo, hi, integer):
    try:
        b = check_bounds("x", lo, hi, integer)
    except BoundsError as e:
        with pytest.raises(BoundsError) as ve:
            Var("x", "int" if integer else "real", lo, hi)
        assert str(ve.value) == str(e) and ve.value.problem == e.problem
        with pytest.raises(ValueError) as se:
            StateSpec(("x",), (lo,), (hi,), (integer,))
        assert str(se.value).startswith("StateSpec: ") and str(se.value).endswith(f"({e})")
        return
    assert Var("x", "int" if integer else "real", lo, hi).bounds == b
    spec = StateSpec(("x",), (lo,), (hi,), (integer,))
    assert spec.bounds == (b,) and (spec.low[0], spec.high[0]) == (b.low, b.high)
    assert type(b.low) is (int if integer else float)


@pytest.mark.parametrize(("lo", "hi", "integer", "problem"), [
    (None, 1.0, False, "required"), (0.0, math.inf, False, "finite"), (math.nan, 1.0, False, "finite"),
    (1.0, 0.0, False, "inverted"), (0.5, 2, True, "whole"),
])
def test_each_problem_is_named(lo, hi, integer, problem):
    with pytest.raises(BoundsError) as e:
        check_bounds("x", lo, hi, integer)
    assert e.value.problem == problem


def test_contains_is_closed_and_refuses_nan():
    b = Bounds(-1.0, 2.0)
    assert b.contains(-1.0) and b.contains(2.0) and not b.contains(2.0000001)
    assert not b.contains(math.nan)


def test_an_enumerated_variable_has_no_bounds():
    with pytest.raises(ValueError, match="enumerated"):
        _ = Var("a", "int", values=(0, 1, 2)).bounds
