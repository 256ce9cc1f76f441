"""Picklable tasks for the sweep tests (imported by spawned workers by module name)."""

from __future__ import annotations

from typing import Any

from symseed.experiments.runner import agents_task


def fails_once_at_safari_p05_s1(config: dict[str, Any]) -> dict[str, Any]:
    """The real run, except that one run raises (a crashing learner)."""
    if (config["env_id"], config["p_seed"], config["seed"]) == ("symseed/SafariCar-v0", 0.5, 1):
        raise RuntimeError("boom: a learner crashed")
    return agents_task(config)
