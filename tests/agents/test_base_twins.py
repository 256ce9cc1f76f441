"""At p_seed = 1 with a fixed ratio the base never acts: two runs that differ only in ``base``
train identically on every implementation (what lets a sweep derive one from the other:
symseed.experiments.records.derived_record)."""

from __future__ import annotations

from typing import Any

import pytest

from symseed.agents import default_config, run
from symseed.seeding.distribution import base_acts

BRAKING = "symseed/BrakingCar-v0"
SMALL_PPO = {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1,
             "policy_kwargs": {"net_arch": [16]}}
CASES = [
    ("q-learning", "numpy", {"episodes": 192, "eval_every": 64}),
    ("cat-rl", "numpy", {"episodes": 128, "eval_every": 64}),
    # the deep ones in ./run slow (the wrapper's part of SB3's: tests/seeding/test_wrapper.py)
    pytest.param("ppo", "sb3", {"budget_steps": 512, "eval_every": 256, "eval_unit": "steps",
                                "hyperparams": SMALL_PPO}, marks=pytest.mark.slow),
    pytest.param("ppo", "jax", {"budget_steps": 512, "eval_every": 256, "eval_unit": "steps",
                                "hyperparams": SMALL_PPO}, marks=pytest.mark.slow),
]


def _without_wall(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if not k.endswith("_seconds")}


@pytest.mark.parametrize("algo,impl,budget", CASES)
def test_both_bases_train_identically_at_p1(algo, impl, budget):
    runs = {base: run(default_config(BRAKING, algo, impl=impl, p_seed=1.0, base=base, seed=2,
                                     eval_episodes=3, **budget))
            for base in ("uniform", "standard")}
    a, b = runs["uniform"], runs["standard"]
    assert a.train == b.train and a.eval == b.eval and a.visits == b.visits
    assert _without_wall(a.summary) == _without_wall(b.summary)
    assert set(a.train["episode_start"]) - {-1} and -1 not in set(a.train["episode_start"])


def test_below_p1_the_bases_differ():
    """The regression the twin rule must not hide: at 90% the base acts."""
    runs = [run(default_config(BRAKING, "q-learning", p_seed=0.9, base=base, seed=2,
                               episodes=192, eval_every=64, eval_episodes=3))
            for base in ("uniform", "standard")]
    assert runs[0].train != runs[1].train


def test_base_acts_below_one_and_with_a_bandit():
    assert base_acts(0.0) and base_acts(0.999)
    assert not base_acts(1.0) and not base_acts(1.0, "fresh+learning-progress")
    assert base_acts(1.0, "symseed+bandit")
