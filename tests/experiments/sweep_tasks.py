"""Picklable tasks for the sweep tests (imported by spawned workers by module name)."""

from __future__ import annotations

from typing import Any

from symseed.experiments.runner import agents_task


def fails_once_at_safari_p05_s1(config: dict[str, Any]) -> dict[str, Any]:
    """The real run, except that one run raises (a crashing learner)."""
    if (config["env_id"], config["p_seed"], config["seed"]) == ("symseed/SafariCar-v0", 0.5, 1):
        raise RuntimeError("boom: a learner crashed")
    return agents_task(config)


def tiny_sweep(name: str = "tiny") -> dict[str, Any]:
    """2 environments x 2 mixtures x 2 runs, budgets of a fraction of a second per run."""
    return {
        "name": name,
        "runs": 2,
        "seed": 0,
        "p_seeds": [0.0, 0.5],
        "defaults": {"episodes": 20, "eval_every": 10, "eval_episodes": 2,
                     "hyperparams": {"batch": 10}},  # eval_every >= the lockstep batch
        "grid": [
            {"envs": ["symseed/SafariCar-v0"], "algos": ["q-learning"]},
            {"envs": ["symseed/OfficeWorld1-v0"], "algos": ["q-learning"]},
        ],
    }
