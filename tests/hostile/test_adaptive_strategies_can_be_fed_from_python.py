"""Hostile: docs/strategies.md says ``SymSeedReset(env, seeds, strategy=...)`` takes an adaptive
strategy, which "learns only from what is passed to ``wrapper.distribution.observe(tasks,
successes)``", but a reset said only the partition (``info["symseed"]``), not the task it drew
from: a k-step piece is not its partition (pieces of every depth share partitions), so no
caller could feed the curriculum, and it never opened a depth. A reset now says its task in
``info["symseed_task"]`` (-1: the base, or a state given with the options), the index
``observe`` takes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401  (registers the environments)
from symseed.cli import main
from symseed.seeding import SeedSet, SymSeedReset

SAFARI = "symseed/SafariCar-v0"


@pytest.fixture(scope="module")
def kstep(tmp_path_factory: pytest.TempPathFactory) -> SeedSet:
    path = tmp_path_factory.mktemp("kstep") / "k2.json"
    assert main(["seeds", "--env", SAFARI, "--horizon", "2", "--k", "1", "--json", str(path),
                 "--quiet"]) == 0
    return SeedSet.load(path)


def test_the_k_step_curriculum_opens_from_the_wrappers_resets(kstep: SeedSet) -> None:
    env = SymSeedReset(gym.make(SAFARI), kstep, p_seed=0.5, strategy="k-step",
                       strategy_options={"window": 5, "expand_at": 1.0})
    seeded = env.distribution.seeded
    assert seeded is not None and seeded.depth == 1
    tasks = []
    for i in range(40):
        info = env.reset(seed=i)[1]
        task = info["symseed_task"]
        if info["symseed"] == "uniform":
            assert task == -1
        else:
            assert seeded.tasks[task].partition == info["symseed"]
        tasks.append(task)
    assert any(t >= 0 for t in tasks) and -1 in tasks
    env.distribution.observe(np.array(tasks), np.ones(len(tasks), dtype=bool))
    assert seeded.depth == 2 and seeded.expansions


def test_a_given_state_is_no_task(kstep: SeedSet) -> None:
    env = SymSeedReset(gym.make(SAFARI), kstep, p_seed=1.0, strategy="k-step")
    info = env.reset(seed=0, options={"state": (0.0, 0.0)})[1]
    assert info["symseed"] == "given" and info["symseed_task"] == -1
