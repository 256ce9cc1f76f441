"""Hostile test of sweep files: a bad tabular hyperparameter is refused when the sweep is
loaded (one line naming the key), not by every run failing after the sweep started."""

from __future__ import annotations

import pytest

from symseed.experiments import SweepConfig
from symseed.experiments.config import SweepConfigError


@pytest.mark.parametrize("hyper, key", [({"alpha": "fast"}, "alpha"), ({"grid": "x"}, "grid"),
                                        ({"bogus": 1}, "bogus")])
def test_hostile_bad_tabular_hyperparameter_is_refused_at_load(hyper: dict, key: str) -> None:
    with pytest.raises(SweepConfigError, match=key):
        SweepConfig.from_dict({
            "name": "h", "runs": 1, "p_seeds": [0.0],
            "defaults": {"episodes": 10, "hyperparams": hyper},
            "grid": [{"envs": ["symseed/SafariCar-v0"], "algos": ["q-learning", "cat-rl"]}]})
