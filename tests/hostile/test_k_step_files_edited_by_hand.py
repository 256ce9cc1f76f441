"""Hostile: a k-step seed file whose depth 1 is gone (its seeds deleted by hand, or every one of
them a terminal state) reads as a valid seed file, and ``--strategy k-step`` opens depth 1 first:
the draw was an IndexError traceback (``k-step``) or a ZeroDivisionError (``k-step+learning-
progress``) on the first seeded episode, and a file missing a middle depth froze the curriculum
there for the whole run (exit 0). The expanding schedule now opens only depths that have seeds,
skipping the others (deep backward files have gaps in their plan lengths): a file without depth
1 starts at its shallowest depth, a missing middle depth is stepped over; ``schedule=fixed``
opens every depth at once."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from symseed.cli import main
from symseed.seeding import SeedSet, StartDistribution

SAFARI = "symseed/SafariCar-v0"


@pytest.fixture(scope="module")
def kstep(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    path = tmp_path_factory.mktemp("kstep") / "k2.json"
    assert main(["seeds", "--env", SAFARI, "--horizon", "2", "--k", "1", "--json", str(path),
                 "--quiet"]) == 0
    doc: dict[str, Any] = json.loads(path.read_text())
    return doc


def _edited(doc: dict[str, Any], tmp_path: Path, how: str) -> Path:
    doc = json.loads(json.dumps(doc))
    if how == "deleted":
        doc["seeds"] = [s for s in doc["seeds"] if s["k"] != 1]
    else:  # every k = 1 seed moved onto the summit, a terminal state inside the bounds
        for s in doc["seeds"]:
            if s["k"] == 1:
                s["state"]["p"] = 2.4
    path = tmp_path / f"{how}.json"
    path.write_text(json.dumps(doc))
    return path


def _train(tmp_path: Path, seeds: Path, *extra: str) -> list[str]:
    return ["train", "--env", SAFARI, "--algo", "q-learning", "--p-seed", "0.5", "--episodes",
            "64", "--eval-every", "64", "--eval-episodes", "2", "--seed", "0", "--seeds",
            str(seeds), "--out", str(tmp_path / "run"), "--no-progress", *extra]


@pytest.mark.parametrize("how", ["deleted", "terminal"])
@pytest.mark.parametrize("strategy", ["k-step", "k-step+learning-progress"])
def test_a_file_without_depth_one_starts_at_its_shallowest(kstep: dict[str, Any], tmp_path: Path,
                                                          capsys: Any, how: str,
                                                          strategy: str) -> None:
    seeds = _edited(kstep, tmp_path, how)
    assert main(_train(tmp_path, seeds, "--strategy", strategy)) == 0, capsys.readouterr().err
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert run["summary"]["strategy_depth"] == 2 and run["summary"]["strategy_observed"] > 0


def test_the_fixed_schedule_takes_it(kstep: dict[str, Any], tmp_path: Path,
                                     capsys: Any) -> None:
    seeds = _edited(kstep, tmp_path, "deleted")
    assert main(_train(tmp_path, seeds, "--strategy", "k-step+learning-progress",
                       "--strategy-option", "schedule=fixed")) == 0, capsys.readouterr().err
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert run["summary"]["strategy_depth"] == 2 and run["summary"]["strategy_observed"] > 0


def test_a_missing_middle_depth_is_stepped_over(kstep: dict[str, Any]) -> None:
    """Depths 1 and 3: the curriculum opened depth 2, which no episode starts at, and stayed
    there (exit 0, depth 3 never drawn). Now depth 3 opens once depth 1 is mastered."""
    seeds = SeedSet.from_json(kstep)
    deeper = tuple(dataclasses.replace(s, k=3, plan=(*(s.plan or ()), (s.plan or ())[-1]),
                                       path=(*(s.path or ()), (s.path or ())[-1]))
                   if s.k == 2 else s for s in seeds.seeds)
    gap = SeedSet(seeds.partitioning, deeper, seeds.env_id, {})
    d = StartDistribution(SAFARI, gap, 0.5, strategy="k-step",
                          strategy_options={"window": 5, "expand_at": 1.0})
    starts = d.seeded
    assert starts is not None and starts.depth == 1 and starts.present == [1, 3]
    rng = np.random.default_rng(0)
    tasks = np.array([starts.draw(rng)[2] for _ in range(5)])
    assert {starts.tasks[t].depth for t in tasks} == {1}
    starts.observe(tasks, np.ones(5, dtype=bool))
    assert starts.depth == 3 and starts.expansions == [(5, 3)]
    assert {starts.tasks[starts.draw(rng)[2]].depth for _ in range(200)} == {1, 3}
