"""Issue 17, class 5: values a user can type get one line and exit 2, before any work and with
nothing written (each of these was a traceback or a silent run)."""

from __future__ import annotations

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
