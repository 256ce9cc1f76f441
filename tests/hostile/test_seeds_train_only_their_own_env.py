"""Issue 17, class 2 (wrong answers with exit 0): a seed file without ``env_id`` (the field is
optional) whose partitioning names another environment trained the asked one: Office World
2's seeds trained Office World 1 (same variables, same bounds) and exit 0. The partitioning's
own target is now checked too, by every consumer of ``SeedSet.validate`` (``train --seeds``,
``SymSeedReset``, the sweeps)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

import symseed  # registers the environments
from symseed.cli import main
from symseed.errors import UsageError
from symseed.seeding import SeedSet, SymSeedReset


@pytest.fixture(scope="module")
def office2(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    path = tmp_path_factory.mktemp("seeds") / "office2.json"
    assert main(["seeds", "--env", "symseed/OfficeWorld2-v0", "--k", "1", "--json", str(path),
                 "--quiet"]) == 0
    doc = json.loads(path.read_text())
    doc["env_id"] = None  # optional: files of older versions, or made from Python, lack it
    return doc


def test_train_refuses_seeds_of_another_env(office2: dict[str, Any], tmp_path: Path,
                                            capsys: Any) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps(office2))
    out = tmp_path / "run"
    assert main(["train", "--env", "symseed/OfficeWorld1-v0", "--algo", "q-learning",
                 "--p-seed", "0.5", "--episodes", "64", "--seed", "0", "--seeds", str(path),
                 "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"symseed: error: seed file {str(path)!r}: the seeds come from a "
                   "partitioning of environment "
                   "'symseed/OfficeWorld2-v0' (its target '--env symseed/OfficeWorld2-v0 "
                   "(slip=0.0)'), not of 'symseed/OfficeWorld1-v0': make them with `symseed "
                   "seeds --env symseed/OfficeWorld1-v0`"], err
    assert not out.exists()


def test_symseed_reset_refuses_them(office2: dict[str, Any]) -> None:
    seeds = SeedSet.from_json(office2)
    env = gym.make("symseed/OfficeWorld1-v0")
    with pytest.raises(UsageError, match="partitioning of environment 'symseed/OfficeWorld2-v0'"):
        SymSeedReset(env, seeds, p_seed=0.5)
    SymSeedReset(gym.make("symseed/OfficeWorld2-v0"), seeds, p_seed=0.5)  # its own: accepted


def test_a_module_prefixed_id_is_the_same_env(office2: dict[str, Any]) -> None:
    """``--env pkg.mod:Env-v0`` partitions the id ``Env-v0``."""
    doc = dict(office2, partitioning=dict(office2["partitioning"],
                                          target="--env symseed:symseed/OfficeWorld2-v0"))
    SeedSet.from_json(doc).validate("symseed/OfficeWorld2-v0")


def test_the_refusal_names_the_seed_file(tmp_path: Path) -> None:
    """Hostile pass: a seed file with no seeds said "the seed set for 'symseed/SafariCar-v0' has
    no seeds", naming no file (nor did the other checks of a seed file against its run)."""
    from symseed.seeding import make_seeds
    from symseed.seeding.seedset import load_seed_file

    doc = make_seeds(symseed.partition_env("symseed/SafariCar-v0", max_paths=2), k=1,
                     replay=False).to_json()
    doc["seeds"] = []
    path = tmp_path / "empty.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(UsageError, match=rf"^seed file {re.escape(repr(str(path)))}: the seed "
                                         r"set for 'symseed/SafariCar-v0' has no seeds$"):
        load_seed_file(path, "symseed/SafariCar-v0")
