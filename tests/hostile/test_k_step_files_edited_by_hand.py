"""Hostile: a k-step seed file whose depth 1 is gone (its seeds deleted by hand, or every one of
them a terminal state) reads as a valid seed file, and ``--strategy k-step`` opens depth 1 first:
the draw was an IndexError traceback (``k-step``) or a ZeroDivisionError (``k-step+learning-
progress``) on the first seeded episode, and a file missing a middle depth froze the curriculum
there for the whole run (exit 0). The expanding schedule now refuses a file whose depths do not
run 1, 2, ..., K, in one line, before training; ``schedule=fixed`` opens every depth at once and
takes it."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.errors import UsageError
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
def test_a_file_without_depth_one_is_refused(kstep: dict[str, Any], tmp_path: Path,
                                             capsys: Any, how: str, strategy: str) -> None:
    seeds = _edited(kstep, tmp_path, how)
    assert main(_train(tmp_path, seeds, "--strategy", strategy)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["symseed: error: strategy k-step (schedule expand) opens depth 1 first, then "
                   "one depth deeper at a time, but the seed file has no seed at k = 1 that is "
                   "not a terminal state (its depths: 2); give a complete k-step file (symseed "
                   "seeds --horizon K) or strategy option schedule=fixed"], err
    assert not (tmp_path / "run").exists()


def test_the_fixed_schedule_takes_it(kstep: dict[str, Any], tmp_path: Path,
                                     capsys: Any) -> None:
    seeds = _edited(kstep, tmp_path, "deleted")
    assert main(_train(tmp_path, seeds, "--strategy", "k-step+learning-progress",
                       "--strategy-option", "schedule=fixed")) == 0, capsys.readouterr().err
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert run["summary"]["strategy_depth"] == 2 and run["summary"]["strategy_observed"] > 0


def test_a_missing_middle_depth_is_refused(kstep: dict[str, Any]) -> None:
    """Depths 1 and 3: the curriculum opened depth 2, which no episode starts at, and stayed
    there (exit 0, depth 3 never drawn)."""
    seeds = SeedSet.from_json(kstep)
    deeper = tuple(dataclasses.replace(s, k=3, plan=(*(s.plan or ()), (s.plan or ())[-1]),
                                       path=(*(s.path or ()), (s.path or ())[-1]))
                   if s.k == 2 else s for s in seeds.seeds)
    gap = SeedSet(seeds.partitioning, deeper, seeds.env_id, {})
    with pytest.raises(UsageError, match=r"no seed at k = 2 .*\(its depths: 1, 3\)"):
        StartDistribution(SAFARI, gap, 0.5, strategy="k-step")
    StartDistribution(SAFARI, gap, 0.5, strategy="k-step", strategy_options={"schedule": "fixed"})
