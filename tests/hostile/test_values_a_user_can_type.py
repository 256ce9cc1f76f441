"""Issue 17, class 5: values a user can type get one line and exit 2, before any work and with
nothing written (each of these was a traceback, a silent run, a listing
without end or a message that could not be followed)."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main


def _refused(argv: list[str], tmp_path: Path, capsys: Any, fragment: str) -> None:
    before = sorted(os.listdir(tmp_path))
    code = main(argv)
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, (out, err)
    assert len(lines) == 1 and lines[0].startswith("symseed: error: "), err
    assert fragment in lines[0], lines[0]
    assert sorted(os.listdir(tmp_path)) == before, "a refused command must write nothing"


def test_seeds_per_partition_beyond_memory_is_refused(tmp_path: Path, capsys: Any) -> None:
    """--k 1000000000 was a MemoryError traceback after the partitioning."""
    _refused(["seeds", "--env", "symseed/SafariCar-v0", "--k", "1000000000",
              "--json", str(tmp_path / "s.json"), "--no-progress"], tmp_path, capsys,
             "k (seeds per partition) must be at most 100,000, got 1000000000")


@pytest.mark.parametrize("command", ["seeds", "train"])
def test_negative_seed_is_refused(command: str, tmp_path: Path, capsys: Any) -> None:
    """--seed -1 was numpy's "expected non-negative integer" traceback."""
    if command == "seeds":
        argv = ["seeds", "--env", "symseed/SafariCar-v0", "--seed", "-1",
                "--json", str(tmp_path / "s.json")]
        fragment = "--seed takes a whole number >= 0, got '-1'"
    else:
        argv = ["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed",
                "0", "--episodes", "10", "--seed", "-1", "--out", str(tmp_path / "run"),
                "--no-progress"]
        fragment = "seed must be a whole number >= 0, got -1"
    _refused(argv, tmp_path, capsys, fragment)


def test_runs_per_cell_beyond_any_sweep_is_refused(tmp_path: Path, capsys: Any) -> None:
    """``runs: 100000000`` (a typo) made ``--dry-run`` list runs for ever."""
    cfg = tmp_path / "sw.yaml"
    cfg.write_text('{"name": "r", "runs": 100000000, "p_seeds": [0.0], "grid": [{"envs": '
                   '["symseed/BrakingCar-v0"], "algos": ["q-learning"], "episodes": 64}]}')
    _refused(["experiment", str(cfg), "--dry-run"], tmp_path, capsys,
             "key 'runs' must be at most 10,000 (runs per cell), got 100000000")


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None,
                    reason="needs the [plot] extra (matplotlib)")
def test_plot_of_a_one_variable_state_says_why(tmp_path: Path, capsys: Any) -> None:
    """FrozenLake's ``s``: "choose two with --x NAME --y NAME" of a state that has one."""
    part = tmp_path / "p.json"
    assert main(["partition", "--env", "FrozenLake-v1", "--state-attr", "s",
                 "--json", str(part), "--quiet"]) == 0
    capsys.readouterr()
    for extra in ([], ["--x", "s", "--y", "s"]):
        _refused(["plot", str(part), "--out", str(tmp_path / "p.png"), *extra], tmp_path,
                 capsys, "the state has 1 symbolic variable (s): a plot needs two (its axes)")


@pytest.mark.parametrize(("flag", "argv"), [
    ("--hyper", ["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed",
                 "0", "--episodes", "64", "--seed", "0", "--no-progress"]),
    ("--strategy-option", ["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning",
                           "--p-seed", "0.5", "--episodes", "64", "--seed", "0",
                           "--strategy", "learning-progress", "--no-progress"]),
    ("--env-kwarg", ["train", "--env", "symseed/OfficeWorld1-v0", "--algo", "q-learning",
                     "--p-seed", "0", "--episodes", "64", "--seed", "0", "--no-progress"]),
    ("--env-kwarg", ["partition", "--env", "symseed/OfficeWorld1-v0", "--quiet"]),
    ("--env-kwarg", ["seeds", "--env", "symseed/OfficeWorld1-v0", "--quiet"]),
])
def test_a_key_given_twice_is_refused(flag: str, argv: list[str], tmp_path: Path,
                                      capsys: Any) -> None:
    """``--hyper alpha=0.1 --hyper alpha=0.2`` (a key of a repeatable KEY=VALUE flag given
    twice) trained with the last one and exit 0, as did ``--strategy-option`` and
    ``--env-kwarg``, where ``--state x=... --state x=...`` and a YAML key given twice are
    refused."""
    key, a, b = {"--hyper": ("alpha", "0.1", "0.2"), "--strategy-option": ("staleness", "0.1",
                                                                           "0.5"),
                 "--env-kwarg": ("slip", "0", "0.1")}[flag]
    out = (["--out", str(tmp_path / "run")] if argv[0] == "train"
           else ["--json", str(tmp_path / "o.json")])
    _refused([*argv, *out, flag, f"{key}={a}", flag, f"{key}={b}"], tmp_path, capsys,
             f"{flag} gives {key!r} twice ('{key}={a}' and '{key}={b}'): give it once")


def test_evaluation_episodes_beyond_memory_are_refused(tmp_path: Path, capsys: Any) -> None:
    """``--eval-episodes 1000000000`` reset the environment a billion times to collect the
    standard protocol's start states (held in a list) before the first episode trained: a run
    that never ended, then ran out of memory."""
    _refused(["train", "--env", "symseed/BrakingCar-v0", "--algo", "q-learning", "--p-seed",
              "0", "--episodes", "64", "--seed", "0", "--eval-episodes", "1000000000",
              "--out", str(tmp_path / "run"), "--no-progress"], tmp_path, capsys,
             "eval_episodes must be a whole number in 1..100,000 (the standard protocol's "
             "episodes at every evaluation point), got 1000000000")
