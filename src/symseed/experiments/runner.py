"""Run a sweep: every run once, each in its own result folder, resumable at any point.

Layout of a results directory::

    OUT/sweep.yaml                 the sweep (as loaded; a different sweep in OUT is refused)
    OUT/runs/<run_id>/run.json     one RunResult (schema symseed.run/1) per finished run
    OUT/runs/<run_id>/config.yaml  its RunConfig
    OUT/results.parquet            the tidy table of every run (symseed.experiments.results)
    OUT/manifest.json              sessions (start, end, wall seconds, runs done), backend, command

A run's folder is written under a temporary name and renamed into place when complete, so a
folder that exists is a finished run: a sweep that is interrupted (Ctrl-C, a killed machine) and
started again skips the finished runs and repeats none, and loses only the runs in flight.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import yaml

from symseed.errors import UsageError
from symseed.experiments import batched
from symseed.experiments.backends import Backend, LocalBackend, Task
from symseed.experiments.config import RunSpec, SweepConfig, expand

SWEEP_FILE = "sweep.yaml"
RUNS_DIR = "runs"
RUN_FILE = "run.json"
TABLE_FILE = "results.parquet"
MANIFEST_FILE = "manifest.json"


def agents_task(config: dict[str, Any]) -> dict[str, Any]:
    """The default task: ``symseed.agents.run`` on the RunConfig, as a plain JSON dict."""
    from symseed.agents import RunConfig, run

    data = run(RunConfig.from_dict(config)).to_json()
    return json.loads(data) if isinstance(data, str) else dict(data)


@dataclass(frozen=True)
class SweepOutcome:
    out: Path
    total: int
    skipped: int
    done: int
    wall_seconds: float
    table: Path | None
    #: runs that raised (no result folder: a rerun retries them); see manifest.json
    failed: tuple[str, ...] = ()


def run_dir(out: Path, spec: RunSpec) -> Path:
    return out / RUNS_DIR / spec.run_id


def is_done(out: Path, spec: RunSpec) -> bool:
    return (run_dir(out, spec) / RUN_FILE).is_file()


def prepare(sweep: SweepConfig, out: str | Path) -> tuple[Path, list[RunSpec]]:
    """Check OUT against the sweep (before anything runs) and return it with the runs."""
    out = Path(out)
    specs = expand(sweep)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {str(out)!r} is a file, not a directory")
    sweep_file = out / SWEEP_FILE
    if sweep_file.is_file():
        try:
            existing = yaml.safe_load(sweep_file.read_text())
        except yaml.YAMLError:
            existing = None
        if existing != yaml.safe_load(sweep.to_yaml()):
            raise UsageError(
                f"--out {str(out)!r} holds the results of another sweep "
                f"({(existing or {}).get('name', '?') if isinstance(existing, dict) else '?'}); "
                "choose another --out or delete it")
    for spec in specs:
        f = run_dir(out, spec) / RUN_FILE
        if f.is_file():
            stored = _read_json(f).get("config")
            if stored != spec.config:
                raise UsageError(f"{str(f)!r} holds a run with another configuration than this "
                                 "sweep's; choose another --out or delete it")
    return out, specs


def run_sweep(
    sweep: SweepConfig,
    out: str | Path,
    *,
    backend: Backend | None = None,
    task: Task = agents_task,
    progress: bool | None = None,
    command: Sequence[str] | None = None,
    order: Callable[[RunSpec], float] | None = None,
    write_table: bool = True,
) -> SweepOutcome:
    """Run every unfinished run of the sweep into OUT and build the results table.

    A run that raises is reported (stderr, ``manifest.json``, :attr:`SweepOutcome.failed`) and
    left without a folder, so the next start retries it; the other runs go on.
    ``task`` maps a RunConfig dict to a RunResult JSON dict (default: :func:`agents_task`); it
    must be picklable (module level). ``order`` gives each run a cost: costlier runs start first,
    which keeps the pool busy to the end (it never changes results). ``progress``: a progress
    bar (default: when stderr is a terminal; otherwise one line per finished run).
    """
    out, specs = prepare(sweep, out)
    backend = backend or LocalBackend()
    (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    for stale in (out / RUNS_DIR).glob(".tmp-*"):
        shutil.rmtree(stale, ignore_errors=True)
    _atomic_write(out / SWEEP_FILE, sweep.to_yaml())
    pending = [s for s in specs if not is_done(out, s)]
    skipped = len(specs) - len(pending)
    if order is not None:
        pending.sort(key=order, reverse=True)
    by_id = {s.run_id: s for s in pending}
    started = time.time()
    session: dict[str, Any] = {"start": _now(), "commit": git_commit(), "backend": backend.name,
               "workers": backend.workers,
               "runs_total": len(specs), "runs_skipped": skipped, "runs_done": 0,
               "command": list(command) if command is not None else sys.argv}
    done = 0
    failed: list[dict[str, str]] = []
    session["failed"] = failed
    show = sys.stderr.isatty() if progress is None else progress
    try:
        with _Progress(len(specs), skipped, show) as bar:
            # impl: jax runs go as one item per cell (symseed.experiments.batched)
            items, groups = batched.group_items(pending)
            for key, item_result in backend.imap(batched.task_for(task), items):
                for rid, result in batched.unpack(key, item_result, groups):
                    if isinstance(result, BaseException):
                        failed.append({"run_id": rid,
                                       "error": f"{type(result).__name__}: {result}"})
                        bar.fail(rid, result)
                        continue
                    _save_run(out, by_id[rid], result)
                    done += 1
                    session["runs_done"] = done
                    bar.advance(rid, float(result.get("summary", {}).get("wall_seconds", 0.0)))
    finally:
        session["end"] = _now()
        session["wall_seconds"] = round(time.time() - started, 3)
        _append_session(out, sweep, session)
    table = None
    if write_table:
        table = _write_table(out)
    return SweepOutcome(out, len(specs), skipped, done, time.time() - started, table,
                        tuple(f["run_id"] for f in failed))


def _save_run(out: Path, spec: RunSpec, result: dict[str, Any]) -> None:
    final = run_dir(out, spec)
    if (final / RUN_FILE).is_file():
        return
    if result.get("config") != spec.config:
        raise RuntimeError(f"run {spec.run_id}: the result's config differs from the run's "
                           "(the task must return the RunResult of the config it was given)")
    tmp = Path(tempfile.mkdtemp(dir=out / RUNS_DIR, prefix=f".tmp-{spec.run_id}-"))
    public(tmp, directory=True)
    (tmp / RUN_FILE).write_text(json.dumps(result, indent=1, allow_nan=False) + "\n")
    (tmp / "config.yaml").write_text(yaml.safe_dump(dict(spec.config), sort_keys=True))
    if final.exists():  # a folder without run.json is not a finished run
        shutil.rmtree(final)
    os.replace(tmp, final)


def load_runs(out: str | Path) -> Iterator[tuple[RunSpec, dict[str, Any]]]:
    """The finished runs of the sweep in OUT, in the sweep's order."""
    out = Path(out)
    sweep_file = out / SWEEP_FILE
    if not sweep_file.is_file():
        raise UsageError(f"{str(out)!r} is not a sweep's results directory (no {SWEEP_FILE})")
    sweep = SweepConfig.from_dict(yaml.safe_load(sweep_file.read_text()), str(sweep_file))
    for spec in expand(sweep):
        f = run_dir(out, spec) / RUN_FILE
        if f.is_file():
            yield spec, _read_json(f)


def load_sweep(out: str | Path) -> SweepConfig:
    f = Path(out) / SWEEP_FILE
    if not f.is_file():
        raise UsageError(f"{str(out)!r} is not a sweep's results directory (no {SWEEP_FILE})")
    return SweepConfig.from_dict(yaml.safe_load(f.read_text()), str(f))


def _read_json(path: Path) -> dict[str, Any]:
    with open(path) as fh:
        data = json.load(fh)
    if not isinstance(data, dict):
        raise UsageError(f"{str(path)!r}: not a run result (schema symseed.run/1)")
    return data


def _append_session(out: Path, sweep: SweepConfig, session: dict[str, Any]) -> None:
    f = out / MANIFEST_FILE
    manifest: dict[str, Any] = {"schema": "symseed.sweep/1", "name": sweep.name, "sessions": []}
    if f.is_file():
        try:
            manifest = _read_json(f)
        except (ValueError, UsageError):
            pass
    manifest.setdefault("sessions", []).append(session)
    manifest["wall_seconds_total"] = round(
        sum(float(s.get("wall_seconds", 0.0)) for s in manifest["sessions"]), 3)
    _atomic_write(f, json.dumps(manifest, indent=1) + "\n")


def _umask() -> int:
    old = os.umask(0o022)
    os.umask(old)
    return old


def public(path: str | Path, directory: bool = False) -> None:
    """Give a file made by ``mkstemp``/``mkdtemp`` (mode 0600/0700) the usual mode under the
    umask, as ``open`` would."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}-")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    public(tmp)
    os.replace(tmp, path)


def git_commit() -> str | None:
    """The commit of the symseed source tree running this (``+dirty`` when ``src`` has
    uncommitted changes), or None outside a git checkout."""
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                              text=True, timeout=10, check=False).stdout.strip()
        if not head:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "."], cwd=here.parent,
                               capture_output=True, text=True, timeout=10, check=False).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("+dirty" if dirty.strip() else "")


def _now() -> str:
    return datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


class _Progress:
    """A rich progress bar on a terminal; one line per finished run otherwise (for logs)."""

    def __init__(self, total: int, skipped: int, bar: bool) -> None:
        self.total, self.skipped, self.bar = total, skipped, bar
        self.done = 0
        self.t0 = time.time()
        self._progress: Any = None

    def __enter__(self) -> _Progress:
        if self.bar:
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)

            self._progress = Progress(
                TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TextColumn("elapsed"),
                TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(),
                transient=False)
            self._progress.start()
            self._task = self._progress.add_task("runs", total=self.total, completed=self.skipped)
        else:
            print(f"sweep: {self.total} runs, {self.skipped} already done, "
                  f"{self.total - self.skipped} to run", file=sys.stderr, flush=True)
        return self

    def advance(self, run_id: str, seconds: float) -> None:
        self.done += 1
        if self._progress is not None:
            self._progress.advance(self._task)
            return
        elapsed = time.time() - self.t0
        left = self.total - self.skipped - self.done
        eta = elapsed / self.done * left
        print(f"[{self.skipped + self.done}/{self.total}] {run_id} ({seconds:.1f} s)  "
              f"elapsed {_hms(elapsed)}  left ~{_hms(eta)}", file=sys.stderr, flush=True)

    def fail(self, run_id: str, error: BaseException) -> None:
        self.done += 1
        msg = f"run {run_id} FAILED: {type(error).__name__}: {error}"
        if self._progress is not None:
            self._progress.advance(self._task)
            self._progress.console.print(msg)
        else:
            print(msg, file=sys.stderr, flush=True)

    def __exit__(self, *exc: Any) -> None:
        if self._progress is not None:
            self._progress.stop()


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}"


def write_table(out: str | Path) -> Path:
    """Build ``OUT/results.parquet`` from the finished runs of the sweep in OUT (atomically)."""
    import pyarrow.parquet as pq  # on first use: pyarrow costs a noticeable start-up

    from symseed.experiments.results import build_table
    out = Path(out)
    sweep = load_sweep(out)
    table = build_table(sweep.name, load_runs(out))
    table = table.replace_schema_metadata({"symseed.schema": "symseed.results/1",
                                           "sweep": sweep.to_yaml()})
    path = out / TABLE_FILE
    fd, tmp = tempfile.mkstemp(dir=out, prefix=".results-", suffix=".parquet")
    os.close(fd)
    pq.write_table(table, tmp)
    public(tmp)
    os.replace(tmp, path)
    return path


_write_table = write_table  # run_sweep's flag of the same name shadows it there
