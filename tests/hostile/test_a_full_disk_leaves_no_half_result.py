"""Issue 17, class 3 (data loss, partial writes): a full disk part-way through a command left
half a result. ``train --out`` left a folder with config.yaml and no run.json; a sweep left its
run's ``.tmp-*`` folder with a truncated run.json and reported the manifest instead of the run
that failed; the results table failed with an OSError traceback and its temporary file left
behind; ``report`` replaced the figures it had written before the disk filled, leaving a report
half old and half new. Now each is one line, exit 2, and what was there before is unchanged."""

from __future__ import annotations

import errno
import json
import os
import shutil
from pathlib import Path
from typing import Any

import pytest

import symseed.agents.result as result_mod
import symseed.experiments.report as report_mod
import symseed.experiments.runner as runner_mod
from symseed.cli import main
from symseed.errors import UsageError

FULL = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
SWEEP = {"name": "fd", "runs": 1, "p_seeds": [0.0, 0.5],
         "defaults": {"episodes": 16, "eval_every": 8, "eval_episodes": 1,
                      "hyperparams": {"batch": 8}},
         "grid": [{"envs": ["symseed/BrakingCar-v0"], "algos": ["q-learning"]}]}


def _one_line(capsys: Any) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err)
    return err[-1]


def _tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def test_train_leaves_no_folder_with_half_a_run(tmp_path: Path, capsys: Any,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    real = result_mod.atomic_write

    def full_at_run_json(path: Any, data: Any, **kw: Any) -> None:
        if Path(path).name == "run.json":
            raise UsageError(f"--out: run file {str(path)!r} could not be written: "
                             f"{FULL.strerror}")
        real(path, data, **kw)

    monkeypatch.setattr(result_mod, "atomic_write", full_at_run_json)
    out = tmp_path / "new" / "run"
    assert main(["train", "--env", "symseed/BrakingCar-v0", "--algo", "q-learning",
                 "--p-seed", "0", "--episodes", "16", "--eval-every", "8", "--hyper", "batch=8",
                 "--seed", "0", "--out", str(out), "--no-progress"]) == 2
    assert "run.json' could not be written: No space left on device" in _one_line(capsys)
    assert not out.exists()  # its config.yaml alone was left, a folder with half a run


def test_a_sweep_leaves_no_temporary_run_folder_and_names_the_run(
        tmp_path: Path, capsys: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    real = Path.write_text

    def full_at_config(self: Path, *a: Any, **k: Any) -> int:  # after run.json was written
        if self.name == "config.yaml" and self.parent.name.startswith(".tmp-"):
            raise FULL
        return real(self, *a, **k)

    def full(*a: Any, **k: Any) -> None:
        raise FULL

    monkeypatch.setattr(Path, "write_text", full_at_config)
    monkeypatch.setattr(runner_mod, "_append_session", full)  # the manifest fails as well
    (tmp_path / "sw.yaml").write_text(json.dumps(SWEEP))
    out = tmp_path / "out"
    assert main(["experiment", str(tmp_path / "sw.yaml"), "--out", str(out), "--no-progress",
                 "--workers", "1"]) == 2
    line = _one_line(capsys)
    assert line.startswith("symseed: error: run symseed-BrakingCar-v0__q-learning__uniform__p")
    assert "cannot write its result ([Errno 28] No space left on device)" in line, line
    assert list((out / "runs").iterdir()) == []  # its .tmp-* folder, with half a run.json


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("sweep")
    (root / "sw.yaml").write_text(json.dumps(SWEEP))
    assert main(["experiment", str(root / "sw.yaml"), "--out", str(root / "out"),
                 "--no-progress", "--workers", "1"]) == 0
    assert main(["report", str(root / "out")]) == 0
    return root / "out"


@pytest.fixture
def results(swept: Path, tmp_path: Path) -> Path:
    out = tmp_path / "out"
    shutil.copytree(swept, out)
    return out


def test_the_results_table_is_one_line_and_leaves_no_temporary_file(
        results: Path, capsys: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    import pyarrow.parquet as pq

    def full(*a: Any, **k: Any) -> None:
        raise FULL

    monkeypatch.setattr(pq, "write_table", full)
    before = _tree(results)
    capsys.readouterr()
    assert main(["report", str(results)]) == 2
    line = _one_line(capsys)
    assert line == (f"symseed: error: results table {str(results / 'results.parquet')!r} could "
                    "not be written: No space left on device; the runs and their records are "
                    "kept: free space and run `symseed report` to build it"), line
    assert _tree(results) == before


def test_report_is_old_or_new_never_half_of_each(results: Path, capsys: Any,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    real = report_mod.atomic_write

    def full_at_summary(path: Any, data: Any, **kw: Any) -> None:  # after every figure
        if Path(path).name == "summary.md":
            raise UsageError(f"file {str(path)!r} could not be written: {FULL.strerror}")
        real(path, data, **kw)

    monkeypatch.setattr(report_mod, "atomic_write", full_at_summary)
    for f in (results / "report").iterdir():
        f.write_bytes(b"the earlier report's " + f.name.encode())
    before = _tree(results / "report")
    capsys.readouterr()
    assert main(["report", str(results)]) == 2
    line = _one_line(capsys)
    assert line == (f"symseed: error: file {str(results / 'report' / 'summary.md')!r} could not "
                    "be written: No space left on device; the earlier report, if any, is "
                    "unchanged"), line
    assert _tree(results / "report") == before  # and no staging folder is left


def test_a_replaced_report_file_keeps_its_mode(results: Path, capsys: Any) -> None:
    f = results / "report" / "report.md"
    os.chmod(f, 0o604)
    assert main(["report", str(results)]) == 0
    assert f.stat().st_mode & 0o777 == 0o604
    assert sorted(p.name for p in (results / "report").iterdir() if p.name.startswith("."))\
        == []


def test_a_new_report_folder_is_not_left_empty(results: Path, tmp_path: Path, capsys: Any,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    """Hostile pass: a report into a new --out on a full disk left that folder, empty."""
    def full(rd: Path, stage: Path, *a: Any) -> None:  # the first figure fails
        raise UsageError(f"file {str(stage / 'a.png')!r} could not be written: {FULL.strerror}")

    monkeypatch.setattr(report_mod, "_write_report", full)
    out = tmp_path / "new-report"
    capsys.readouterr()
    assert main(["report", str(results), "--out", str(out)]) == 2
    assert "could not be written: No space left on device" in _one_line(capsys)
    assert not out.exists()
