"""Run a sweep: every run once, each in its own result folder, resumable at any point.

Layout of a results directory::

    OUT/sweep.yaml                 the sweep (as loaded; a different sweep in OUT is refused)
    OUT/runs/<run_id>/run.json     one RunResult (schema symseed.run/1) per finished run
    OUT/runs/<run_id>/config.yaml  its RunConfig
    OUT/results.parquet            the tidy table of every run (symseed.experiments.results)
    OUT/manifest.json              sessions (start, end, wall seconds, runs done), backend, command
    OUT/checkpoints/<key>/         a JAX program in flight, saved every 10 minutes
                                   (symseed.agents.jax.checkpoint; removed when it ends)
    RECORDS/<run_id>.json.gz       the compact record of each finished run
                                   (symseed.experiments.records; RECORDS: --records, default
                                   OUT/records; meant to be committed)

A run's folder is written under a temporary name and renamed into place when complete, and its
record after it, so a folder or a record that exists is a finished run: a sweep that is
interrupted (Ctrl-C, a killed machine) and started again skips the finished runs and repeats
none, and loses only the runs in flight (a JAX program in flight, at most its last 10
minutes). On a fresh machine the committed records alone resume
the sweep; the results table is built from the records.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from symseed.errors import UsageError
from symseed.experiments import batched
from symseed.experiments.backends import Backend, LocalBackend, Task
from symseed.experiments.config import RunSpec, SweepConfig, expand
from symseed.experiments.lock import LOCK_FILE as LOCK_FILE, SweepLock
from symseed.experiments.manifest import (
    MANIFEST_FILE as MANIFEST_FILE,
    SweepSession,
    append_session as _append_session,
    read_manifest,
    utc_now,
)
from symseed.experiments.progress import RunProgress
from symseed.experiments.records import (
    check_record,
    compact_record,
    derived_record,
    read_record,
    record_path,
    write_record,
)
from symseed.io import (
    atomic_write,
    check_replaceable,
    check_writable_folder,
    load_yaml,
    make_public,
    parse_json,
    read_text,
    unreadable_reason,
)
from symseed.seeding.distribution import base_acts
from symseed.seeding.strategies import DEFAULT as DEFAULT_STRATEGY

if TYPE_CHECKING:
    import pyarrow as pa

SWEEP_FILE = "sweep.yaml"
RUNS_DIR = "runs"
RUN_FILE = "run.json"
TABLE_FILE = "results.parquet"
RECORDS_DIR = "records"
#: where the JAX programs of a sweep checkpoint themselves (symseed.agents.jax.checkpoint)
CHECKPOINTS_DIR = "checkpoints"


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
    #: runs whose record was written from their twin's instead of training (base_twins)
    derived: int = 0


def run_dir(out: Path, spec: RunSpec) -> Path:
    return out / RUNS_DIR / spec.run_id


def present(path: Path, what: str) -> bool:
    """Whether the file ``path`` of a sweep (a run's run.json, a record, sweep.yaml) is there;
    a folder, FIFO or device in its place is refused in one line (a sweep took such a run for
    one not done yet, and replaced its folder, whatever that folder held)."""
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):  # a file for a folder above: checked there
        return False
    except OSError:
        pass  # said below
    problem = unreadable_reason(path)
    if problem == "no such file":
        return False
    if problem:
        raise UsageError(f"{what} {str(path)!r}: {problem}; repair or delete it")
    return True


def records_dir(out: Path, records: str | Path | None) -> Path:
    return Path(records) if records is not None else out / RECORDS_DIR


def is_done(out: Path, spec: RunSpec, records: str | Path | None = None) -> bool:
    return present(run_dir(out, spec) / RUN_FILE, "run file") or \
        present(record_path(records_dir(out, records), spec.run_id), "run record")


def prepare(sweep: SweepConfig, out: str | Path, records: str | Path | None = None
            ) -> tuple[Path, list[RunSpec]]:
    """Check OUT (and the records folder) against the sweep before anything runs, and return
    OUT with the runs."""
    out = Path(out)
    specs = expand(sweep)
    rec = records_dir(out, records)
    if rec.exists() and not rec.is_dir():
        raise UsageError(f"`records` {str(rec)!r} is a file, not a directory", param="records")
    if out.exists() and not out.is_dir():
        raise UsageError(f"`out` {str(out)!r} is a file, not a directory", param="out")
    read_manifest(out)  # a damaged manifest is refused before anything runs (and kept)
    sweep_file = out / SWEEP_FILE
    if present(sweep_file, "sweep file"):
        try:
            existing = load_yaml(read_text(sweep_file))
        except (OSError, ValueError) as e:  # ValueError: empty, not UTF-8, not YAML (one line)
            raise UsageError(f"`out` {str(out)!r}: {str(sweep_file)!r} is damaged: "
                             f"{str(e).splitlines()[0] if str(e) else type(e).__name__}; "
                             "repair or delete it", param="out") from None
        if not isinstance(existing, dict):
            raise UsageError(f"`out` {str(out)!r}: {str(sweep_file)!r} is damaged: a sweep is "
                             f"a mapping, got {type(existing).__name__}; repair or delete it",
                             param="out")
        mine = yaml.safe_load(sweep.to_yaml())
        if existing != mine:
            name = existing.get("name", "?")
            where = _first_difference(existing, mine) if name == sweep.name else None
            what = f"({name})" if where is None else \
                f"({name} as its sweep.yaml defines it, which differs from this file at {where})"
            raise UsageError(f"`out` {str(out)!r} holds the results of another sweep {what}; "
                             "choose another `out` or delete it", param="out")
    for spec in specs:
        if run_dir(out, spec).is_file():  # a sweep would replace it (rmtree) as a half run
            raise UsageError(f"run folder {str(run_dir(out, spec))!r} is a file, not a folder; "
                             "repair or delete it")
        f = run_dir(out, spec) / RUN_FILE
        if present(f, "run file"):
            stored = _read_json(f).get("config")
            if stored != spec.config:
                raise UsageError(f"{str(f)!r} holds a run with another configuration than this "
                                 "sweep's; choose another `out` or delete it", param="out")
        r = record_path(rec, spec.run_id)
        if present(f, "run file") and not present(r, "run record"):
            _compact(spec, f)  # a damaged run folder is refused before anything runs
        if present(r, "run record") and read_record(r, spec.run_id)["config"] != spec.config:
            raise UsageError(f"{str(r)!r} holds a run with another configuration than this "
                             "sweep's; choose another `records` or delete it", param="records")
    return out, specs


def _first_difference(a: object, b: object, where: str = "") -> str | None:
    """The first key path (``grid[3].strategy_options``) at which two plain documents differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in [*a, *(k for k in b if k not in a)]:
            if a.get(k) != b.get(k):
                return _first_difference(a.get(k), b.get(k), f"{where}.{k}" if where else str(k))
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            if x != y:
                return _first_difference(x, y, f"{where}[{i}]")
        return None
    return where if a != b else None


def _check_writable(path: Path, param: str) -> None:
    """UsageError unless ``path``, the parameter ``param`` (``out``, ``records``), is, or can be
    made as, a folder that takes files (a probe file made and removed: ``os.access`` says yes to
    root, and of read-only and virtual file systems such as ``/proc``)."""
    check_writable_folder(path, f"`{param}`", param=param)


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
    records: str | Path | None = None,
    select: Callable[[RunSpec], bool] | None = None,
) -> SweepOutcome:
    """Run every unfinished run of the sweep into OUT and build the results table.

    A run that raises is reported (stderr, ``manifest.json``, :attr:`SweepOutcome.failed`) and
    left without a folder, so the next start retries it; the other runs go on.
    ``task`` maps a RunConfig dict to a RunResult JSON dict (default: :func:`agents_task`); it
    must be picklable (module level). ``order`` gives each run a cost: costlier runs start first,
    which keeps the pool busy to the end (it never changes results). ``progress``: a progress
    bar (default: when stderr is a terminal; otherwise one line per finished run).
    ``records``: the folder of the runs' compact records (default ``OUT/records``).
    ``select``: run only the runs it accepts (the table still covers every finished run).
    """
    out = Path(out)
    _check_writable(out, "out")  # here, not in prepare: a dry run only reads
    _check_writable(records_dir(out, records), "records")
    with SweepLock(out):
        return _run_sweep(sweep, out, backend=backend, task=task, progress=progress,
                          command=command, order=order, write_table=write_table,
                          records=records, select=select)


def _run_sweep(sweep: SweepConfig, out: Path, *, backend: Backend | None, task: Task,
               progress: bool | None, command: Sequence[str] | None,
               order: Callable[[RunSpec], float] | None, write_table: bool,
               records: str | Path | None, select: Callable[[RunSpec], bool] | None
               ) -> SweepOutcome:
    out, specs = prepare(sweep, out, records)  # again, now that no other sweep can write OUT
    rec = records_dir(out, records)
    _check_writable(rec, "records")
    backend = backend or LocalBackend()
    (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    for stale in (out / RUNS_DIR).glob(".tmp-*"):
        shutil.rmtree(stale, ignore_errors=True)
    atomic_write(out / SWEEP_FILE, sweep.to_yaml())
    commit = git_commit()
    for s in specs:  # a finished run of an earlier version without its record gets one now
        f = run_dir(out, s) / RUN_FILE
        if f.is_file() and not record_path(rec, s.run_id).is_file():
            write_record(rec, _compact(s, f))
    chosen = [s for s in specs if select is None or select(s)]
    todo = plan_runs(out, specs, chosen, rec)
    pending, skipped = list(todo.train), todo.skipped
    if order is not None:
        pending.sort(key=order, reverse=True)
    by_id = {s.run_id: s for s in pending}
    started = time.time()
    session: SweepSession = {"start": utc_now(), "commit": commit, "backend": backend.name,
               "workers": backend.workers, "records": os.path.relpath(rec, out),
               "runs_total": len(chosen), "runs_skipped": skipped, "runs_done": 0,
               "runs_derived": 0,
               "command": list(command) if command is not None else sys.argv}
    done = 0
    failed: list[dict[str, str]] = []
    session["failed"] = failed
    show = sys.stderr.isatty() if progress is None else progress
    finished = False
    try:
        with RunProgress(len(chosen), skipped, show) as bar:
            for s, twin in todo.ready:
                _write_derived(rec, s, twin)
                session["runs_derived"] += 1
                bar.derive(s.run_id, twin.run_id)
            # impl: jax runs go as one item per program of a cell (symseed.experiments.batched)
            items, groups = batched.group_items(pending, out / CHECKPOINTS_DIR)
            for key, item_result in backend.imap(batched.task_for(task), items):
                for rid, result in batched.unpack(key, item_result, groups):
                    if isinstance(result, BaseException):
                        failed.append({"run_id": rid,
                                       "error": f"{type(result).__name__}: {result}"})
                        bar.fail(rid, result)
                        continue
                    try:
                        _save_run(out, by_id[rid], result)
                        write_record(rec, compact_record(rid, result, commit))
                    except OSError as e:
                        raise _unwritable(rid, e) from None
                    done += 1
                    session["runs_done"] = done
                    bar.advance(rid, float(result.get("summary", {}).get("wall_seconds", 0.0)))
                    if (derived := todo.after.get(rid)) is not None:
                        _write_derived(rec, derived, by_id[rid])
                        session["runs_derived"] += 1
                        bar.derive(derived.run_id, rid)
        finished = True
    finally:
        session["end"] = utc_now()
        session["wall_seconds"] = round(time.time() - started, 3)
        try:
            _append_session(out, sweep, session)
        except (OSError, UsageError) as e:
            if finished:  # else the error that stopped the sweep is the one to report
                raise UsageError(f"cannot write {str(out / MANIFEST_FILE)!r} ({e})") from None
    table = None
    if write_table:
        table = _write_table(out, rec)
    return SweepOutcome(out, len(chosen), skipped, done, time.time() - started, table,
                        tuple(f["run_id"] for f in failed), session["runs_derived"])


@dataclass(frozen=True)
class RunPlan:
    """What a sweep session does with the chosen runs that are not done yet."""

    #: the runs to train
    train: tuple[RunSpec, ...]
    #: (run, twin): runs whose twin has its record, derived from it before anything trains
    ready: tuple[tuple[RunSpec, RunSpec], ...]
    #: run id -> its twin, derived when the run (in ``train``) finishes
    after: Mapping[str, RunSpec]
    #: the chosen runs already done
    skipped: int

    @property
    def derived_ids(self) -> set[str]:
        """The runs that take their twin's results instead of training."""
        return {s.run_id for s, _ in self.ready} | {s.run_id for s in self.after.values()}


def plan_runs(out: Path, specs: Sequence[RunSpec], chosen: Sequence[RunSpec],
              records: str | Path | None) -> RunPlan:
    """Which of the ``chosen`` runs of the sweep ``specs`` train and which take their twin's
    results (:func:`base_twins`): those whose twin has a record, and one of two twins that
    are both to run."""
    pending = [s for s in chosen if not is_done(out, s, records)]
    twins = base_twins(specs)
    ready = [(s, twins[s.run_id]) for s in pending
             if s.run_id in twins and is_done(out, twins[s.run_id], records)]
    waiting = {s.run_id for s in pending} - {s.run_id for s, _ in ready}
    after: dict[str, RunSpec] = {}
    for s in pending:
        t = twins.get(s.run_id)
        if s.run_id in waiting and t is not None and t.run_id in waiting:
            after[t.run_id] = s  # t trains, s takes its results
            waiting -= {s.run_id, t.run_id}
    derived = {s.run_id for s, _ in ready} | {s.run_id for s in after.values()}
    train = tuple(s for s in pending if s.run_id not in derived)
    return RunPlan(train, tuple(ready), after, len(chosen) - len(pending))


def base_twins(specs: Sequence[RunSpec]) -> dict[str, RunSpec]:
    """For each run whose base never acts (:func:`symseed.seeding.distribution.base_acts`),
    its twin: the run of the sweep with the same config but the other base."""
    by_rest: dict[str, list[RunSpec]] = {}
    for s in specs:
        if not base_acts(s.p_seed, str(s.config.get("strategy", DEFAULT_STRATEGY))):
            rest = json.dumps({**s.config, "base": None}, sort_keys=True, default=str)
            by_rest.setdefault(rest, []).append(s)
    return {a.run_id: b for group in by_rest.values() if len(group) == 2
            for a, b in (group, group[::-1])}


def _write_derived(rec: Path, spec: RunSpec, twin: RunSpec) -> None:
    try:
        write_record(rec, derived_record(read_record(record_path(rec, twin.run_id), twin.run_id),
                                         spec.run_id, dict(spec.config)))
    except OSError as e:
        raise _unwritable(spec.run_id, e) from None


def _unwritable(run_id: str, e: OSError) -> UsageError:
    return UsageError(f"run {run_id}: cannot write its result ({e}); the runs finished before "
                      "it are kept: free space and run the same command again")


def _save_run(out: Path, spec: RunSpec, result: dict[str, Any]) -> None:
    final = run_dir(out, spec)
    if (final / RUN_FILE).is_file():
        return
    if result.get("config") != spec.config:
        raise RuntimeError(f"run {spec.run_id}: the result's config differs from the run's "
                           "(the task must return the RunResult of the config it was given)")
    tmp = Path(tempfile.mkdtemp(dir=out / RUNS_DIR, prefix=f".tmp-{spec.run_id}-"))
    try:
        make_public(tmp, directory=True)
        (tmp / RUN_FILE).write_text(json.dumps(result, indent=1, allow_nan=False) + "\n")
        (tmp / "config.yaml").write_text(yaml.safe_dump(dict(spec.config), sort_keys=True))
        if final.exists():  # a folder without run.json is not a finished run
            shutil.rmtree(final)
        os.replace(tmp, final)
    except BaseException:  # a full disk, an interrupt: no half-written folder is left
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def load_runs(out: str | Path) -> Iterator[tuple[RunSpec, dict[str, Any]]]:
    """The finished runs of the sweep in OUT with their run folders, in the sweep's order."""
    out = Path(out)
    for spec in expand(load_sweep(out)):
        f = run_dir(out, spec) / RUN_FILE
        if present(f, "run file"):
            yield spec, _read_json(f)


def load_records(out: str | Path, records: str | Path | None = None
                 ) -> Iterator[tuple[RunSpec, dict[str, Any]]]:
    """The records of the finished runs of the sweep in OUT (validated), in the sweep's order;
    a run with a folder but no record yet is read from its folder and compacted. ``records``:
    default the sweep's own records folder (:func:`sweep_records`)."""
    out = Path(out)
    rec = sweep_records(out, records)
    if rec.exists() and not rec.is_dir():
        raise UsageError(f"`records` {str(rec)!r} is a file, not a directory", param="records")
    for spec in expand(load_sweep(out)):
        r = record_path(rec, spec.run_id)
        if present(r, "run record"):
            data = read_record(r, spec.run_id)
        elif present(run_dir(out, spec) / RUN_FILE, "run file"):
            data = _compact(spec, run_dir(out, spec) / RUN_FILE)
        else:
            continue
        if data["config"] != spec.config:
            raise UsageError(f"{str(r)!r} holds a run with another configuration than the "
                             f"sweep in {str(out)!r}")
        yield spec, data


def sweep_records(out: str | Path, records: str | Path | None = None) -> Path:
    """The records folder of the sweep in OUT: ``records`` if given, else the one its last
    session used (manifest.json), else OUT/records. A folder the manifest names that is gone is
    refused (UsageError): a table without those runs would be incomplete."""
    if records is not None:
        return Path(records)
    out = Path(out)
    default = out / RECORDS_DIR
    sessions = (read_manifest(out) or {}).get("sessions", [])
    named = [out / s["records"] for s in sessions if isinstance(s, dict)
             and isinstance(s.get("records"), str)]  # relative to OUT (or absolute)
    if not named or os.path.abspath(named[-1]) == os.path.abspath(default):
        return default
    if not named[-1].is_dir():
        raise UsageError(f"the sweep in {str(out)!r} keeps its records in {str(named[-1])!r} "
                         f"({MANIFEST_FILE}), which is not a directory here; pass `records` DIR",
                         param="records")
    return named[-1]


def load_sweep(out: str | Path) -> SweepConfig:
    f = Path(out) / SWEEP_FILE
    problem = unreadable_reason(f)
    if problem == "no such file" or unreadable_reason(out) == "no such file":
        raise UsageError(f"{str(out)!r} is not a sweep's results directory (no {SWEEP_FILE})")
    if problem:
        raise UsageError(f"{str(f)!r}: {problem}")
    try:
        data = load_yaml(read_text(f))
    except (OSError, ValueError) as e:  # ValueError: not UTF-8, not YAML (one line)
        raise UsageError(f"{str(f)!r}: damaged ({type(e).__name__}: "
                         f"{str(e).splitlines()[0] if str(e) else ''})") from None
    return SweepConfig.from_dict(data, str(f))


def _compact(spec: RunSpec, path: Path) -> dict[str, Any]:
    """The record of the finished run in ``path`` (its run.json), validated."""
    where = f"{str(path)!r}"
    try:
        data = compact_record(spec.run_id, _read_json(path), None)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        raise UsageError(f"{where}: damaged run result ({type(e).__name__}: {e})") from None
    return check_record(data, where, spec.run_id)


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = parse_json(read_text(path))
    except (OSError, ValueError) as e:  # ValueError: not UTF-8, not JSON, nested too deeply
        raise UsageError(f"{str(path)!r}: damaged ({type(e).__name__}: {e})") from None
    if not isinstance(data, dict):
        raise UsageError(f"{str(path)!r}: not a run result (schema symseed.run/1)")
    return data


def git_commit() -> str | None:
    """The commit of the symseed source tree running this (``+dirty`` when the package has
    uncommitted changes), or None outside a git checkout
    (:func:`symseed.agents.runinfo.source_commit`)."""
    from symseed.agents.runinfo import source_commit

    return source_commit()


def results_table(out: str | Path, records: str | Path | None = None) -> pa.Table:
    """The results table (a ``pyarrow.Table``) of the finished runs of the sweep in OUT, built
    from their records, not written anywhere."""
    from symseed.experiments.results import SCHEMA_TAG, build_table

    sweep = load_sweep(out)
    table = build_table(sweep.name, load_records(out, records))
    return table.replace_schema_metadata({"symseed.schema": SCHEMA_TAG,
                                          "sweep": sweep.to_yaml()})


def write_table(out: str | Path, records: str | Path | None = None,
                table: pa.Table | None = None) -> Path:
    """Write ``OUT/results.parquet`` (atomically): ``table``, else :func:`results_table`."""
    import pyarrow.parquet as pq  # on first use: pyarrow costs a noticeable start-up

    out = Path(out)
    if table is None:
        table = results_table(out, records)
    path = out / TABLE_FILE
    check_replaceable(path, "results table")
    try:
        fd, tmp = tempfile.mkstemp(dir=out, prefix=".results-", suffix=".parquet")
    except OSError as e:
        raise UsageError(f"results table {str(path)!r} could not be written: {e.strerror}"
                         ) from None
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        make_public(tmp)
        os.replace(tmp, path)
    except BaseException as e:  # a full disk, an interrupt: no half table, no temporary file
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise UsageError(f"results table {str(path)!r} could not be written: "
                             f"{e.strerror or e}; the runs and their records are kept: free "
                             "space and run `symseed report` to build it") from None
        raise
    return path


_write_table = write_table  # run_sweep's flag of the same name shadows it there
