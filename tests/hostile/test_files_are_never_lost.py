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


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: Any) -> dict[str, bytes]:
    out = tmp_path_factory.mktemp("finished") / "run"
    assert _train(out, 1) == 0
    return {p.name: p.read_bytes() for p in out.iterdir()}


@pytest.mark.parametrize(("files", "says"), [
    ({"run.json": b""}, "run file '{out}/run.json' is damaged: empty (0 bytes)"),
    ({"config.yaml": b""}, "run file '{out}/config.yaml' is damaged: empty (0 bytes)"),
    ({"run.json": b'{"schema": "symseed.run/1", "con'}, "run file '{out}/run.json' is damaged: "
                                                        "Unterminated string"),
    ({"run.json": b'{"schema": "symseed.run/1", "config": 5}'},
     "run file '{out}/run.json' is damaged: a run config must be a mapping, got int"),
    ({"config.yaml": b"- 1\n"}, "run file '{out}/config.yaml' is damaged: a run config must be "
                                 "a mapping, got list"),
    ({"config.yaml": None}, "holds a different run ('{out}/run.json')"),  # only its run.json
])
def test_a_run_folder_that_cannot_be_read_is_kept(files: dict[str, bytes | None], says: str,
                                                  finished_run: dict[str, bytes],
                                                  tmp_path: Path, capsys: Any) -> None:
    """An empty run.json in --out was taken for "a different run" (or, with no config.yaml
    beside it, overwritten); a run.json of another run whose config.yaml was deleted was
    overwritten. The damaged file is named, and nothing is trained or written."""
    out = tmp_path / "run"
    out.mkdir()
    for name, data in {**finished_run, **files}.items():
        if data is not None:
            (out / name).write_bytes(data)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert _train(out, 2) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says.format(out=out) in err[0], err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_an_empty_run_json_of_the_same_run_is_kept(finished_run: dict[str, bytes],
                                                   tmp_path: Path, capsys: Any) -> None:
    """The same configuration again may replace a whole run, not an empty run.json (a disk
    that filled, a crash): that file is named, exit 2, nothing overwritten."""
    out = tmp_path / "run"
    out.mkdir()
    (out / "config.yaml").write_bytes(finished_run["config.yaml"])
    (out / "run.json").write_bytes(b"")
    assert _train(out, 1) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"symseed: error: --out {str(out)!r}: run file {str(out / 'run.json')!r} is "
                   "damaged: empty (0 bytes); it is kept: repair it, or remove that folder to "
                   "replace it"], err
    assert (out / "run.json").read_bytes() == b""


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
