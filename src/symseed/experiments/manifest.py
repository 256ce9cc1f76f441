"""``OUT/manifest.json``: the sessions of a sweep (start, end, wall seconds, runs done,
backend, command), read back checked."""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime
from pathlib import Path
from typing import TypedDict

from symseed.errors import UsageError
from symseed.experiments.config import SweepConfig
from symseed.io import atomic_write, parse_json, read_text

MANIFEST_FILE = "manifest.json"


class SweepSession(TypedDict, total=False):
    """One session of a sweep in the manifest (a reader may rely on the types of the fields
    present: :func:`read_manifest` checks them)."""

    start: str
    end: str
    commit: str | None
    backend: str
    workers: int
    #: the records folder, relative to OUT (or absolute)
    records: str
    runs_total: int
    runs_skipped: int
    runs_done: int
    #: runs whose record was written from their twin's (records.derived_record)
    runs_derived: int
    wall_seconds: float
    note: str
    #: ``{"run_id", "error"}`` of each run that raised
    failed: list[dict[str, str]]
    command: list[str]


class Manifest(TypedDict, total=False):
    """``OUT/manifest.json``, schema ``symseed.sweep/1``."""

    schema: str
    name: str
    sessions: list[SweepSession]
    wall_seconds_total: float


def read_manifest(out: str | Path) -> Manifest | None:
    """OUT/manifest.json (None if there is none; UsageError if it is damaged)."""
    f = Path(out) / MANIFEST_FILE
    if not f.exists():
        return None
    try:
        data = parse_json(read_text(f))
    except (OSError, ValueError) as e:
        raise UsageError(f"{str(f)!r}: damaged ({type(e).__name__}: {e}); repair or delete "
                         "it") from None
    problem = _manifest_problem(data)
    if problem is not None:
        raise UsageError(f"{str(f)!r}: damaged (not a symseed.sweep/1 manifest: {problem}); "
                         "repair or delete it")
    manifest: Manifest = data
    return manifest


#: the fields of a manifest's session and the types a reader may rely on
_SESSION_FIELDS: dict[str, tuple[type, ...]] = {
    "start": (str,), "end": (str,), "commit": (str, type(None)), "backend": (str,),
    "workers": (int,), "records": (str,), "runs_total": (int,), "runs_skipped": (int,),
    "runs_done": (int,), "runs_derived": (int,), "wall_seconds": (int, float), "note": (str,), "failed": (list,),
}


def _manifest_problem(data: object) -> str | None:
    """What makes ``data`` no manifest (the fields the report and resumes read), or None."""
    if not isinstance(data, dict):
        return f"the document is a {type(data).__name__}, not an object"
    sessions = data.get("sessions", [])
    if not isinstance(sessions, list):
        return "sessions is not a list"
    total = data.get("wall_seconds_total", 0)
    if isinstance(total, bool) or not isinstance(total, (int, float)) or not math.isfinite(total):
        return f"wall_seconds_total is {total!r}, not a number"
    for i, s in enumerate(sessions):
        if not isinstance(s, dict):
            return f"sessions[{i}] is {s!r}, not an object"
        for key, types in _SESSION_FIELDS.items():
            v = s.get(key)
            if key in s and (isinstance(v, bool) or not isinstance(v, types)
                             or (isinstance(v, float) and not math.isfinite(v))):
                return f"sessions[{i}].{key} is {v!r}"
        command = s.get("command", [])
        if not isinstance(command, list) or not all(isinstance(c, str) for c in command):
            return f"sessions[{i}].command is not a list of text"
    return None


def append_session(out: Path, sweep: SweepConfig, session: SweepSession) -> None:
    f = out / MANIFEST_FILE
    manifest: Manifest = read_manifest(out) or {
        "schema": "symseed.sweep/1", "name": sweep.name, "sessions": []}
    manifest.setdefault("sessions", []).append(session)
    manifest["wall_seconds_total"] = round(
        sum(float(s.get("wall_seconds", 0.0)) for s in manifest["sessions"]), 3)
    atomic_write(f, json.dumps(manifest, indent=1) + "\n")


def utc_now() -> str:
    """The time now, as the manifest and the lock file write it."""
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
