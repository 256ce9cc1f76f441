"""Issue 17, classes 3 and 6: run files get the umask's mode, a link or another run in --out is
refused before any training, and a full disk is one line with nothing left behind."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.errors import UsageError
from symseed.io import atomic_write

TRAIN = ["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed", "0",
         "--episodes", "20", "--eval-every", "0", "--no-progress"]


def _train(out: Path, seed: int) -> int:
    return main([*TRAIN, "--seed", str(seed), "--out", str(out)])


@pytest.fixture
def umask_027() -> Any:
    old = os.umask(0o027)
    yield
    os.umask(old)


def test_run_files_get_the_umask_mode(tmp_path: Path, umask_027: Any, capsys: Any) -> None:
    """They were 0600 (mkstemp's mode) whatever the umask."""
    out = tmp_path / "run"
    assert _train(out, 1) == 0
    for name in ("run.json", "config.yaml"):
        assert stat.S_IMODE(os.stat(out / name).st_mode) == 0o640, name
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o750


def test_a_replaced_run_file_keeps_its_mode(tmp_path: Path) -> None:
    path = tmp_path / "f.json"
    path.write_text("old")
    os.chmod(path, 0o604)
    atomic_write(path, "new")
    assert path.read_text() == "new" and stat.S_IMODE(os.stat(path).st_mode) == 0o604


def test_out_holding_another_run_is_refused_before_training(tmp_path: Path,
                                                            capsys: Any) -> None:
    """`train --out` over a folder holding a different run overwrote it."""
    out = tmp_path / "run"
    assert _train(out, 1) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    assert _train(out, 2) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds a different run" in err[0], err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _train(out, 1) == 0  # the same run again: same results, allowed
    assert {p.name: p.read_bytes() for p in out.iterdir()}["config.yaml"] == before["config.yaml"]


def test_a_symlinked_run_file_is_refused_not_replaced(tmp_path: Path, capsys: Any) -> None:
    """A symlinked run.json was replaced by a file after training."""
    out = tmp_path / "run"
    out.mkdir()
    target = tmp_path / "elsewhere.json"
    target.write_text("mine")
    (out / "run.json").symlink_to(target)
    assert _train(out, 1) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a symbolic link" in err[0], err
    assert (out / "run.json").is_symlink() and target.read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == ["run.json"]


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EDQUOT, errno.EROFS])
def test_a_full_disk_is_one_line_and_leaves_nothing(tmp_path: Path, monkeypatch: Any,
                                                    code: int) -> None:
    path = tmp_path / "f.json"
    path.write_text("old")

    def failing_replace(src: Any, dst: Any) -> None:
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(UsageError, match=rf"file '.*f\.json' could not be written: "
                                         rf"{os.strerror(code)}$"):
        atomic_write(path, "new")
    assert path.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["f.json"]
