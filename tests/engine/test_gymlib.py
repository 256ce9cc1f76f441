"""``engine.libimpl.gymlib``: the model of Gymnasium toy text's ``categorical_sample`` stands in
for that function only, draws what the original draws under the original's name, returns its
index, and leaves every partition of a stochastic toy-text environment as the original gives."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

gym_utils = pytest.importorskip("gymnasium.envs.toy_text.utils")

import symseed  # noqa: E402
from symseed.engine.libimpl import gymlib, patched, randomlib  # noqa: E402

ORIG = gym_utils.categorical_sample


def _draw(fn: Any, probs: list[float], u: float) -> tuple[Any, dict[str, Any]]:
    registry: dict[str, Any] = {}
    name = "draw0_random_utils_L8"
    prev = randomlib.activate(randomlib.DrawSource({name: u}, False, registry))
    try:
        got = fn(probs, randomlib.SymbolicGenerator("test"))
    finally:
        randomlib.activate(prev)
    return got, registry


def test_it_models_gymnasiums_function_and_no_other():
    assert gymlib.model_of(ORIG) is not None
    scope: dict[str, Any] = {"np": np}
    exec(gymlib._REFERENCE.replace("> np_random", ">= np_random"), scope)  # noqa: S102
    assert gymlib.model_of(scope["categorical_sample"]) is None  # (another source)
    assert gymlib.model_of(len) is None


@pytest.mark.parametrize("probs", [[1.0], [0.2, 0.3, 0.5], [1 / 3, 1 / 3, 1 / 3]])
def test_on_plain_draws_it_returns_the_originals_index_and_names_the_draw_alike(probs):
    model = gymlib.model_of(ORIG)
    assert model is not None
    for u in (0.0, 0.1999, 0.2, 0.5, 0.75, randomlib.BELOW_ONE):
        want, want_reg = _draw(ORIG, probs, u)
        got, got_reg = _draw(model, probs, u)
        assert (type(got), got) == (type(want), want)
        assert got_reg == want_reg and list(got_reg) == ["draw0_random_utils_L8"]


def test_patched_routes_taxis_binding_through_the_model_and_restores_it():
    taxi = pytest.importorskip("gymnasium.envs.toy_text.taxi")
    orig = (ORIG,)  # (a module global bound to it, as ORIG is, is patched too)
    with patched([vars(taxi)]):
        assert taxi.categorical_sample is not orig[0] and ORIG is taxi.categorical_sample
        assert taxi.categorical_sample.__wrapped__ is orig[0]
        assert gym_utils.categorical_sample is taxi.categorical_sample
    assert taxi.categorical_sample is ORIG is orig[0] and gym_utils.categorical_sample is ORIG


def _digest(r: Any) -> list[str]:
    return sorted(json.dumps([p.to_json(), repr(p.path)], sort_keys=True, default=repr)
                  for p in r.partitions)


def test_slippery_frozenlake_partitions_are_the_originals(monkeypatch):
    def analyse() -> Any:
        return symseed.partition_env("FrozenLake-v1", state_attr="s", mode="enumerate",
                                     state={"s": range(0, 6)})

    modelled = analyse()
    monkeypatch.setattr(gymlib, "discover", lambda: [])
    monkeypatch.setattr("symseed.engine.libimpl._FOUND", [])
    original = analyse()
    assert modelled.complete and len(modelled.partitions) > 6  # (slips: several per input)
    assert _digest(modelled) == _digest(original)
