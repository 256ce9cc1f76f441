"""Issue 17, class 2 (wrong answers): two sweeps started into one ``--out`` at once raced, a
resumed sweep mixed runs of two commits silently, and ``run.json`` recorded no commit. Now a
lock file on ``--out`` refuses a second sweep while the first runs (a lock left by a dead
process is taken over with a warning), every run.json and record carries its commit (``+dirty``
with uncommitted changes), and the report lists the commits when the runs come from several."""

from __future__ import annotations

import gzip
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import yaml

from symseed.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _sweep(name: str = "lk", runs: int = 1, episodes: int = 64) -> dict[str, Any]:
    return {"name": name, "runs": runs, "p_seeds": [0.0],
            "defaults": {"episodes": episodes, "eval_every": 0, "eval_episodes": 1,
                         "hyperparams": {"batch": 8}},
            "grid": [{"envs": ["symseed/BrakingCar-v0"], "algos": ["q-learning"]}]}


def _write(tmp_path: Path, sweep: dict[str, Any], name: str = "sw.yaml") -> Path:
    f = tmp_path / name
    f.write_text(json.dumps(sweep))
    return f


def _experiment(cfg: Path, out: Path, capsys: Any) -> tuple[int, list[str]]:
    code = main(["experiment", str(cfg), "--out", str(out), "--no-progress", "--workers", "1"])
    return code, capsys.readouterr().err.strip().splitlines()


def _lock(out: Path, pid: int, host: str | None = None) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    f = out / ".symseed-sweep.lock"
    f.write_text(json.dumps({"pid": pid, "host": host or socket.gethostname(),
                             "start": "2024-01-01T00:00:00Z", "command": ["symseed"]}))
    return f


def test_a_second_sweep_is_refused_while_the_first_runs(tmp_path: Path, capsys: Any) -> None:
    """Two real sweeps into one --out: the second (another sweep, started while the first
    runs) is refused in one line and writes nothing; the first finishes."""
    out = tmp_path / "out"
    first_cfg = _write(tmp_path, _sweep("first", runs=4, episodes=2000), "first.yaml")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    first = subprocess.Popen([sys.executable, "-m", "symseed.cli", "experiment", str(first_cfg),
                              "--out", str(out), "--no-progress", "--workers", "1"],
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = out / ".symseed-sweep.lock"
        deadline = time.time() + 120
        while not lock.exists() and first.poll() is None and time.time() < deadline:
            time.sleep(0.05)
        assert lock.exists(), "the first sweep never took its lock"
        assert json.loads(lock.read_text())["pid"] == first.pid
        for name in ("first", "second"):  # the same sweep again, and another one
            cfg = first_cfg if name == "first" else _write(tmp_path, _sweep("second"), "s.yaml")
            code, err = _experiment(cfg, out, capsys)
            if first.poll() is not None:
                pytest.skip("the first sweep ended before the second started (machine too fast)")
            assert code == 2, err
            assert len(err) == 1 and err[0].startswith("symseed: error: "), err
            # the same sweep: the lock; another one: its sweep.yaml, once written, or the lock
            assert (f"in use by another sweep (pid {first.pid}" in err[0]
                    or (name == "second" and "holds the results of another sweep" in err[0])
                    ), err[0]
    finally:
        _, first_err = first.communicate(timeout=600)
    assert first.returncode == 0, first_err
    assert not (out / ".symseed-sweep.lock").exists()  # released
    assert yaml.safe_load((out / "sweep.yaml").read_text())["name"] == "first"


def test_a_lock_held_by_a_live_process_is_refused(tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "out"
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    try:
        lock = _lock(out, holder.pid)
        code, err = _experiment(_write(tmp_path, _sweep()), out, capsys)
        assert code == 2 and len(err) == 1, err
        assert f"pid {holder.pid}" in err[0] and str(lock) in err[0]
        assert sorted(p.name for p in out.iterdir()) == [".symseed-sweep.lock"]  # nothing else
    finally:
        holder.kill()
        holder.wait()


def test_a_lock_on_another_host_is_refused(tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "out"
    _lock(out, 1, host="elsewhere.example")
    code, err = _experiment(_write(tmp_path, _sweep()), out, capsys)
    assert code == 2 and len(err) == 1 and "on host 'elsewhere.example'" in err[0], err


def test_a_stale_lock_of_a_dead_process_is_taken_over_with_a_warning(tmp_path: Path,
                                                                     capsys: Any) -> None:
    out = tmp_path / "out"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # reaped: the pid is free
    lock = _lock(out, dead.pid)
    code, err = _experiment(_write(tmp_path, _sweep()), out, capsys)
    assert code == 0, err
    assert any(line.startswith("symseed: warning: taking over the lock") and
               f"pid {dead.pid}" in line for line in err), err
    assert not lock.exists() and (out / "results.parquet").is_file()


def test_run_json_and_records_carry_the_commit(tmp_path: Path, capsys: Any) -> None:
    from symseed.agents.runinfo import source_commit

    out = tmp_path / "out"
    code, err = _experiment(_write(tmp_path, _sweep()), out, capsys)
    assert code == 0, err
    commit = source_commit()
    run = json.loads(next((out / "runs").glob("*/run.json")).read_text())
    assert run["versions"]["commit"] == commit
    rec = json.loads(gzip.decompress(next((out / "records").glob("*.json.gz")).read_bytes()))
    assert rec["commit"] == commit and rec["versions"]["commit"] == commit
    if commit is not None:
        sha, _, flag = commit.partition("+")
        assert len(sha) == 40 and flag in ("", "dirty")


def test_report_lists_the_commits_when_runs_come_from_several(tmp_path: Path,
                                                              capsys: Any) -> None:
    """A sweep resumed at another commit: the report says so, with the commits and counts."""
    pytest.importorskip("matplotlib")
    out = tmp_path / "out"
    code, err = _experiment(_write(tmp_path, _sweep(runs=3)), out, capsys)
    assert code == 0, err
    recs = sorted((out / "records").glob("*.json.gz"))
    data = json.loads(gzip.decompress(recs[0].read_bytes()))
    data["commit"] = "0" * 40  # as if this run was made by an older checkout
    recs[0].write_bytes(gzip.compress(json.dumps(data).encode()))
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    capsys.readouterr()
    md = (tmp_path / "rep" / "report.md").read_text()
    line = next(x for x in md.splitlines() if "different commits" in x)
    assert "2 different commits" in line and f"1 at `{'0' * 40}`" in line
    assert "2 at " in line
    single = tmp_path / "one"
    code, err = _experiment(_write(tmp_path, _sweep(name="one")), single, capsys)
    assert main(["report", str(single), "--out", str(tmp_path / "rep1")]) == 0
    capsys.readouterr()
    assert "all 1 runs were made at commit" in (tmp_path / "rep1" / "report.md").read_text()


def test_an_edited_sweep_of_the_same_name_says_where_it_differs(tmp_path: Path,
                                                                capsys: Any) -> None:
    """A sweep file edited after its first start (a strategy option changed) was refused as
    "the results of another sweep (lk)", naming the very sweep being run: now the line says
    where its sweep.yaml and the file differ."""
    out = tmp_path / "out"
    sweep = _sweep()
    assert _experiment(_write(tmp_path, sweep), out, capsys)[0] == 0
    sweep["grid"][0]["strategy"] = "fresh"
    sweep["grid"][0]["p_seeds"] = [0.5]
    code, err = _experiment(_write(tmp_path, sweep, "edited.yaml"), out, capsys)
    assert code == 2 and err == [
        f"symseed: error: --out {str(out)!r} holds the results of another sweep (lk as its "
        "sweep.yaml defines it, which differs from this file at grid[0].p_seeds); choose another "
        "--out or delete it"], err
    code, err = _experiment(_write(tmp_path, _sweep("other"), "other.yaml"), out, capsys)
    assert code == 2 and err == [f"symseed: error: --out {str(out)!r} holds the results of "
                                 "another sweep (lk); choose another --out or delete it"], err


@pytest.mark.parametrize("kind", ["directory", "FIFO"])
def test_a_lock_file_that_is_no_file_is_one_line(kind: str, tmp_path: Path, capsys: Any) -> None:
    """A FIFO as the lock file hung the sweep for ever (its read blocked); a folder got a
    warning ("damaged; taking the lock over") and then "another sweep took its lock file
    meanwhile", which none had."""
    out = tmp_path / "out"
    out.mkdir()
    lock = out / ".symseed-sweep.lock"
    lock.mkdir() if kind == "directory" else os.mkfifo(lock)
    code, err = _experiment(_write(tmp_path, _sweep()), out, capsys)
    assert code == 2
    assert err == [f"symseed: error: --out {str(out)!r}: the sweep's lock file {str(lock)!r} is "
                   f"a {kind}; delete it"], err
    assert sorted(p.name for p in out.iterdir()) == [".symseed-sweep.lock"]
