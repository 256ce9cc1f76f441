"""Sweeps: local and Ray backends agree, an interrupted sweep resumes, finished runs are kept."""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest
import yaml

from symseed.errors import UsageError
from symseed.experiments import LocalBackend, SweepConfig, expand, run_sweep
from symseed.experiments.records import read_record, record_path
from symseed.experiments.results import without_wall_time
from symseed.experiments.runner import RUN_FILE, RUNS_DIR, git_commit

from sweep_tasks import tiny_sweep


def _group_gone(pgid: int, within: float) -> bool:
    """Whether every process of process group ``pgid`` has exited within ``within`` seconds."""
    end = time.time() + within
    while time.time() < end:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def _finished(runs: Path) -> list[Path]:
    """The run.json of every finished run (not of a run being written: ``.tmp-*`` folders)."""
    return [p for p in runs.glob("*/run.json") if not p.parent.name.startswith(".")]

def _table(out: Path) -> Any:
    return without_wall_time(pq.read_table(out / "results.parquet"))


def test_sweep_writes_every_run_and_a_tidy_table(uninterrupted: Path) -> None:
    specs = expand(SweepConfig.from_dict(tiny_sweep()))
    for s in specs:
        d = json.loads((uninterrupted / RUNS_DIR / s.run_id / RUN_FILE).read_text())
        assert d["schema"] == "symseed.run/1"
        assert d["config"] == s.config
    t = pq.read_table(uninterrupted / "results.parquet")
    assert set(t["run_id"].to_pylist()) == {s.run_id for s in specs}
    assert set(t["source"].to_pylist()) == {"eval", "final", "train_block", "summary"}
    assert set(t["base"].to_pylist()) == {"uniform"}
    assert set(t["protocol"].drop_null().to_pylist()) == {"paper10", "standard"}
    for col in ("version_symseed", "version_numpy", "version_gymnasium", "config"):
        assert None not in t[col].to_pylist()
    manifest = json.loads((uninterrupted / "manifest.json").read_text())
    assert manifest["sessions"][-1]["runs_done"] == len(specs)


def test_rerun_skips_everything(uninterrupted: Path, task: Any) -> None:
    before = {p: p.stat().st_mtime_ns for p in _finished(uninterrupted / RUNS_DIR)}
    outcome = run_sweep(SweepConfig.from_dict(tiny_sweep()), uninterrupted,
                        backend=LocalBackend(2), task=task, progress=False)
    assert (outcome.done, outcome.skipped) == (0, 8)
    assert {p: p.stat().st_mtime_ns for p in before} == before


def test_another_sweep_in_the_same_dir_is_refused(uninterrupted: Path, task: Any) -> None:
    other = tiny_sweep()
    other["runs"] = 3
    with pytest.raises(UsageError, match="another sweep"):
        run_sweep(SweepConfig.from_dict(other), uninterrupted, task=task, progress=False)


class _StopAfter:
    """A backend that is interrupted (Ctrl-C) after ``n`` runs have finished."""

    name = "local"

    def __init__(self, n: int) -> None:
        self.inner = LocalBackend(2)
        self.workers = 2
        self.n = n

    def imap(self, task: Any, items: Sequence[Any]) -> Iterator[Any]:
        for i, r in enumerate(self.inner.imap(task, items)):
            yield r
            if i + 1 == self.n:
                raise KeyboardInterrupt


def test_interrupted_sweep_resumes_each_run_exactly_once(tmp_path: Path, task: Any,
                                                         uninterrupted: Path) -> None:
    sweep = SweepConfig.from_dict(tiny_sweep())
    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep, tmp_path, backend=_StopAfter(3), task=task, progress=False)
    first = {p.parent.name: (p.stat().st_ino, p.stat().st_mtime_ns)
             for p in _finished(tmp_path / RUNS_DIR)}
    assert len(first) == 3
    outcome = run_sweep(sweep, tmp_path, backend=LocalBackend(2), task=task, progress=False)
    assert (outcome.done, outcome.skipped) == (5, 3)
    after = {p.parent.name: (p.stat().st_ino, p.stat().st_mtime_ns)
             for p in _finished(tmp_path / RUNS_DIR)}
    assert len(after) == 8 and all(after[k] == v for k, v in first.items())
    assert not list((tmp_path / RUNS_DIR).glob(".tmp-*"))
    sessions = json.loads((tmp_path / "manifest.json").read_text())["sessions"]
    assert [s["runs_done"] for s in sessions] == [3, 5]
    assert _table(tmp_path).equals(_table(uninterrupted))


def test_killed_sweep_resumes_from_the_command_line(tmp_path: Path, uninterrupted: Path) -> None:
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(yaml.safe_dump(tiny_sweep()))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "symseed.cli", "experiment", str(cfg), "--out", str(out),
           "--workers", "2", "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(_finished(out / RUNS_DIR))) < 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)  # the driver only: its workers must die with it
    proc.wait()
    assert _group_gone(proc.pid, within=10.0), "a worker outlived the killed sweep"
    first = {p.parent.name: p.stat().st_ino for p in _finished(out / RUNS_DIR)}
    assert 2 <= len(first) < 8
    time.sleep(0.5)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    after = {p.parent.name: p.stat().st_ino for p in _finished(out / RUNS_DIR)}
    assert len(after) == 8 and all(after[k] == v for k, v in first.items())
    sessions = json.loads((out / "manifest.json").read_text())["sessions"]
    assert sessions[-1]["runs_done"] == 8 - len(first)
    assert _table(out).equals(_table(uninterrupted))


@pytest.mark.slow  # in ./run slow: the default suite stays under CI's 6 minutes
@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed")
def test_ray_backend_gives_the_same_table(tmp_path: Path, uninterrupted: Path, task: Any) -> None:
    import ray

    from symseed.experiments import RayBackend

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        run_sweep(SweepConfig.from_dict(tiny_sweep()), tmp_path, backend=RayBackend(2),
                  task=task, progress=False)
    finally:
        ray.shutdown()
    assert _table(tmp_path).equals(_table(uninterrupted))


def test_a_failing_run_is_reported_and_retried_the_others_finish(tmp_path: Path,
                                                                 uninterrupted: Path) -> None:
    from symseed.experiments.runner import agents_task

    from sweep_tasks import fails_once_at_safari_p05_s1

    sweep = SweepConfig.from_dict(tiny_sweep())
    o = run_sweep(sweep, tmp_path, backend=LocalBackend(2), task=fails_once_at_safari_p05_s1,
                  progress=False)
    assert o.failed == ("symseed-SafariCar-v0__q-learning__uniform__p0.5__s1",)
    assert (o.done, o.skipped) == (7, 0)
    failed = json.loads((tmp_path / "manifest.json").read_text())["sessions"][-1]["failed"]
    assert failed[0]["run_id"] == o.failed[0] and "boom" in failed[0]["error"]
    o2 = run_sweep(sweep, tmp_path, backend=LocalBackend(2), task=agents_task, progress=False)
    assert (o2.done, o2.skipped, o2.failed) == (1, 7, ())
    assert _table(tmp_path).equals(_table(uninterrupted))


def test_records_alone_resume_a_sweep_on_a_fresh_machine(uninterrupted: Path, tmp_path: Path,
                                                         task: Any) -> None:
    """Only the records survive (committed); a new OUT counts their runs as done, runs
    nothing, and builds the same table from them."""
    sweep = SweepConfig.from_dict(tiny_sweep())
    records = tmp_path / "committed"
    for s in expand(sweep):
        rec = read_record(record_path(uninterrupted / "records", s.run_id), s.run_id)
        assert rec["config"] == s.config
        assert rec["commit"] == git_commit()
        assert sum(rec["train_blocks"]["episodes"]) == rec["summary"]["episodes"]
        (records / s.run_id).parent.mkdir(parents=True, exist_ok=True)
        (records / f"{s.run_id}.json.gz").write_bytes(
            record_path(uninterrupted / "records", s.run_id).read_bytes())
    fresh = tmp_path / "fresh"
    outcome = run_sweep(sweep, fresh, backend=LocalBackend(1), task=task, progress=False,
                        records=records)
    assert (outcome.done, outcome.skipped) == (0, len(expand(sweep)))
    assert not (fresh / RUNS_DIR).exists() or not any((fresh / RUNS_DIR).iterdir())
    assert _table(fresh).equals(_table(uninterrupted))


def test_a_damaged_record_is_refused_in_one_line(uninterrupted: Path, tmp_path: Path,
                                                 task: Any) -> None:
    sweep = SweepConfig.from_dict(tiny_sweep())
    records = tmp_path / "records"
    records.mkdir()
    first = expand(sweep)[0]
    (records / f"{first.run_id}.json.gz").write_bytes(b"\x1f\x8b not gzip")
    with pytest.raises(UsageError, match="damaged"):
        run_sweep(sweep, tmp_path / "out", backend=LocalBackend(1), task=task, progress=False,
                  records=records)
    assert not (tmp_path / "out" / RUNS_DIR).exists()


def test_bases_expand_to_runs_of_their_own() -> None:
    d = tiny_sweep()
    d["bases"] = ["uniform", "standard"]
    specs = expand(SweepConfig.from_dict(d))
    assert len(specs) == 16 and len({s.run_id for s in specs}) == 16
    assert {s.base for s in specs} == {"uniform", "standard"}
    assert all(f"__{s.base}__" in s.run_id and s.config["base"] == s.base for s in specs)
    d["bases"] = ["uniform", "reset"]
    with pytest.raises(UsageError, match="unknown base 'reset'"):
        SweepConfig.from_dict(d)


def test_real_records_validate_against_the_documented_schema(uninterrupted: Path) -> None:
    import gzip

    from jsonschema import Draft202012Validator

    schema = json.loads((Path(__file__).resolve().parents[2] / "docs" / "schemas" /
                         "record.schema.json").read_text())
    Draft202012Validator.check_schema(schema)
    v = Draft202012Validator(schema)
    files = sorted((uninterrupted / "records").glob("*.json.gz"))
    assert len(files) == len(expand(SweepConfig.from_dict(tiny_sweep())))
    for f in files:
        data = json.loads(gzip.decompress(f.read_bytes()))
        assert not list(v.iter_errors(data)), f
        assert data["visits"]["coarse"]["bins"][0] <= 40
    bad = dict(data, schema="symseed.run/1")
    assert list(v.iter_errors(bad))


def test_twins_at_p1_train_once_and_the_other_takes_their_results(tmp_path: Path,
                                                                  task: Any) -> None:
    d = tiny_sweep("twins")
    d.update(runs=1, p_seeds=[0.0, 1.0], bases=["uniform", "standard"], grid=d["grid"][:1])
    sweep = SweepConfig.from_dict(d)
    specs = {s.run_id: s for s in expand(sweep)}
    outcome = run_sweep(sweep, tmp_path / "a", backend=LocalBackend(1), task=task,
                        progress=False)
    assert (outcome.done, outcome.derived, outcome.skipped) == (3, 1, 0)
    recs = {rid: read_record(record_path(tmp_path / "a" / "records", rid), rid) for rid in specs}
    (mine,) = [r for r in recs.values() if "derived_from" in r]
    twin = recs[mine["derived_from"]]
    assert mine["config"] == specs[mine["run_id"]].config
    assert {mine["config"]["base"], twin["config"]["base"]} == {"uniform", "standard"}
    assert mine["config"]["p_seed"] == 1.0 and not (tmp_path / "a" / RUNS_DIR /
                                                    mine["run_id"]).exists()
    assert mine["summary"]["wall_seconds"] == 0.0
    manifest = json.loads((tmp_path / "a" / "manifest.json").read_text())
    assert manifest["sessions"][-1]["runs_derived"] == 1
    # the results are the ones its own training gives
    trained = task(dict(mine["config"]))
    assert trained["eval"] == mine["eval"]
    assert {k: v for k, v in trained["summary"].items() if not k.endswith("_seconds")} == \
        {k: v for k, v in mine["summary"].items() if not k.endswith("_seconds")}
    # a fresh machine with every record but the derived one writes it again, training nothing
    records = tmp_path / "committed"
    records.mkdir()
    for rid in specs:
        if rid != mine["run_id"]:
            (records / f"{rid}.json.gz").write_bytes(
                record_path(tmp_path / "a" / "records", rid).read_bytes())
    again = run_sweep(sweep, tmp_path / "b", backend=LocalBackend(1), task=task,
                      progress=False, records=records)
    assert (again.done, again.derived, again.skipped) == (0, 1, 3)
    assert read_record(record_path(records, mine["run_id"])) == mine
