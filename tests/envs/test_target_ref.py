"""``TargetRef``: a partitioning's ``target`` label, written and read by one parser.

Every label symseed writes reads back to the same reference, and the reference writes the same
label; an ``--env`` label symseed would not write is refused by name."""

from __future__ import annotations

import keyword

import pytest
from hypothesis import given, settings, strategies as st

from symseed.errors import UsageError
from symseed.targets import TargetRef, env_target

ENV_IDS = st.from_regex(r"([a-z][a-z0-9_]{0,5}(\.[a-z]{1,4})?:)?([A-Za-z]{1,6}/)?[A-Z][A-Za-z0-9]{0,8}-v[0-9]",
                        fullmatch=True)
VALUES = st.one_of(st.booleans(), st.integers(-10**6, 10**6), st.none(),
                   st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=8))
NAMES = st.from_regex(r"[a-z_][a-z0-9_]{0,6}", fullmatch=True).filter(
    lambda n: not keyword.iskeyword(n))  # no environment takes a parameter named `or`


@given(ENV_IDS, st.dictionaries(NAMES, VALUES, max_size=3),
       st.one_of(st.none(), st.lists(NAMES, min_size=1, max_size=3)))
@settings(max_examples=200, deadline=None)
def test_environment_labels_round_trip(env_id, kwargs, attrs):
    ref = TargetRef("env", env_id, tuple(kwargs.items()), None if attrs is None else tuple(attrs))
    back = TargetRef.parse(ref.label)
    assert back == ref and back.label == ref.label and back.env_id == env_id


@pytest.mark.parametrize("label,kind", [
    ("examples/safari.py:step", "function"),
    ("symseed.envs.safari_car:step", "function"),
    ("my analysis", "text"),
])
def test_function_and_text_labels_are_themselves(label, kind):
    ref = TargetRef.parse(label)
    assert (ref.kind, ref.name, ref.label, ref.env_id) == (kind, label, label, None)


def test_the_labels_env_target_writes_read_back():
    t = env_target("symseed/OfficeWorld1-v0")
    assert t.label == "--env symseed/OfficeWorld1-v0 (slip=0.0)"
    ref = TargetRef.parse(t.label)
    assert (ref.env_id, ref.env_kwargs, ref.state_attrs) == ("symseed/OfficeWorld1-v0", (("slip", 0.0),), None)
    t = env_target("FrozenLake-v1", state_attrs=["s"])
    assert t.label == "--env FrozenLake-v1 --state-attr s"
    assert TargetRef.parse(t.label).state_attrs == ("s",)


@pytest.mark.parametrize("label", [
    "--env ", "--env Car-v0 (slip=", "--env Car-v0 (0.5)", "--env Car-v0 (slip=x)",
    "--env Car-v0 (slip=0.0) trailing", "--env Car v0",
])
def test_an_environment_label_symseed_would_not_write_is_refused(label):
    with pytest.raises(UsageError, match="target"):
        TargetRef.parse(label)


def test_a_keyword_is_no_environment_parameter() -> None:
    """Regression (Hypothesis): a label with the argument `or` was written and then could not be
    read back; no environment can take such an argument, so it is refused when made."""
    with pytest.raises(UsageError, match="'or' of 'A-v0' is not a Python parameter name"):
        TargetRef("env", "A-v0", (("or", None),))
