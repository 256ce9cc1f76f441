"""Hostile: strategy options a user can type (``--strategy-option``, ``strategy_options`` of a
config, ``SymSeedReset(..., strategy_options=...)``). ``new_starts=1000000000`` held the
reverse curriculum's first generation of walks in memory until the machine gave out (the run
never ended); ``r_min=0.9 r_max=0.1`` made no start ever good and trained with exit 0 on a
curriculum that silently took every start; options that are not a mapping were Python's
``dict()`` TypeError or ValueError. Each is one line naming the options, exit 2, nothing
written."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

import symseed  # noqa: F401  (registers the environments)
from symseed.cli import main
from symseed.errors import UsageError
from symseed.seeding import SymSeedReset
from symseed.seeding.strategies import parse_strategy

BRAKING = "symseed/BrakingCar-v0"


@pytest.fixture(scope="module")
def kstep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("kstep") / "k1.json"
    main(["seeds", "--env", BRAKING, "--horizon", "1", "--k", "1", "--json", str(path),
          "--quiet"])  # exit 1: some partitions may leave the bounds; the seeds are written
    assert path.is_file()
    return path


@pytest.mark.parametrize(("options", "message"), [
    (["new_starts=1000000000", "period=1"], "strategy options new_starts x walk_steps: the "
     "states a generation's walks visit, at most 10,000,000, got 1000000000 x 20"),
    (["new_starts=100000", "walk_steps=101"], "at most 10,000,000, got 100000 x 101"),
    (["r_min=0.9", "r_max=0.1"], "strategy options r_min and r_max: the success rates of a good "
     "start are [r_min, r_max], got r_min 0.9 above r_max 0.1"),
])
def test_reverse_curriculum_options_are_refused(kstep: Path, tmp_path: Path, capsys: Any,
                                                options: list[str], message: str) -> None:
    out = tmp_path / "run"
    argv = ["train", "--env", BRAKING, "--algo", "q-learning", "--p-seed", "0.5", "--episodes",
            "64", "--seed", "0", "--seeds", str(kstep), "--strategy", "reverse-curriculum",
            "--out", str(out), "--no-progress",
            *[a for o in options for a in ("--strategy-option", o)]]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"symseed: error: {message}"] or (len(err) == 1 and message in err[0]), err
    assert not out.exists()


def test_the_largest_generation_and_an_empty_band_are_taken() -> None:
    parse_strategy("reverse-curriculum", {"new_starts": 100_000, "walk_steps": 100})
    parse_strategy("reverse-curriculum", {"r_min": 0.5, "r_max": 0.5})


@pytest.mark.parametrize("options", [[1, 2], "abc", 3])
def test_options_that_are_not_a_mapping(kstep: Path, options: Any) -> None:
    with pytest.raises(UsageError, match="strategy_options must be a mapping, got"):
        SymSeedReset(gym.make(BRAKING), kstep, p_seed=0.5, strategy="fresh",
                     strategy_options=options)
    with pytest.raises(UsageError, match="strategy_options must be a mapping, got"):
        parse_strategy("fresh", options)


def test_a_config_file_with_them_is_one_line(kstep: Path, tmp_path: Path, capsys: Any) -> None:
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"env_id": BRAKING, "algo": "q-learning", "p_seed": 0.5,
                               "episodes": 64, "seeds_file": str(kstep),
                               "strategy": "reverse-curriculum",
                               "strategy_options": {"r_min": 1.0, "r_max": 0.0}}))
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "run"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(cfg) in err[0] and "r_min 1.0 above r_max 0.0" in err[0], err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(("fields", "says"), [
    ({"strategy": "frsh"}, "unknown strategy 'frsh'"),
    ({"strategy": "k-step", "strategy_options": {"expand_at": 2}}, "expand_at"),
    ({"strategy": "fresh", "strategy_options": {"bogus": 1}}, "unknown strategy option 'bogus'"),
    ({"strategy": "fresh", "strategy_options": [1]}, "strategy_options must be a mapping"),
])
def test_a_typo_is_refused_at_zero_percent_too(fields: dict[str, Any], says: str,
                                               tmp_path: Path, capsys: Any) -> None:
    """At 0% the strategy is dropped (no seed is drawn), and with it every check of it: a config
    file's ``strategy: frsh`` or a sweep entry's ``expand_at: 2`` at ``p_seeds: [0.0]`` ran with
    exit 0."""
    from symseed.agents.config import RunConfig

    with pytest.raises(UsageError, match=says):
        RunConfig.from_dict({"env_id": BRAKING, "algo": "q-learning", "p_seed": 0.0,
                             "episodes": 64, **fields})
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"env_id": BRAKING, "algo": "q-learning", "p_seed": 0.0,
                               "episodes": 64, **fields}))
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "run"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err
    assert not (tmp_path / "run").exists()
