"""Append the sessions of sweeps run elsewhere to a committed results folder's manifest.

The paper-budget grid runs in slices (``symseed experiment --only GLOB``) into sweep folders
that are not committed (run folders are too big); their records land in the committed records
folder, and this copies each slice's session (command, commit, start, end, runs done, wall
time) into ``docs/results/paper-budget/manifest.json``, so the report lists how every run was
made and the sweep's total wall time::

    python tools/merge_sessions.py docs/results/paper-budget/manifest.json \\
        /work/sweeps/pb-tab2/manifest.json /work/sweeps/pb-deep3/*/manifest.json \\
        [--skip-before 2026-12-23T16:03:00Z] [--skip-only GLOB ...] [--drop START ...]

A session already in the manifest (same start and command) is not added twice; sessions that
did no run, and sessions whose ``--only`` glob is given with ``--skip-only`` (runs withdrawn),
are left out; ``--drop START`` removes the manifest's own session that started then (its
runs withdrawn). ``wall_seconds_total`` is recomputed over the sessions. Written atomically.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

NOTE = ("run into /work/sweeps (run folders not committed) from a worktree pinned at this "
        "commit; records in docs/results/paper-budget/records")


def read_manifest(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"merge_sessions: {str(path)!r}: cannot be read ({type(e).__name__}: {e})")
    if not isinstance(data, dict) or data.get("schema") != "symseed.sweep/1" \
            or not isinstance(data.get("sessions"), list):
        sys.exit(f"merge_sessions: {str(path)!r}: not a sweep manifest (schema symseed.sweep/1)")
    return data


def only_glob(session: dict[str, Any]) -> str | None:
    cmd = session.get("command") or []
    return cmd[cmd.index("--only") + 1] if "--only" in cmd[:-1] else None


def merge(target: dict[str, Any], sources: list[dict[str, Any]], *, skip_before: str | None,
          skip_only: set[str], note: str, drop: set[str] = frozenset()) -> list[dict[str, Any]]:
    """Append the new sessions of ``sources`` to ``target`` (in place), after removing its own
    sessions that started at a time in ``drop``; return those added."""
    unknown = drop - {str(s.get("start")) for s in target["sessions"]}
    if unknown:
        sys.exit(f"merge_sessions: --drop {sorted(unknown)[0]}: no session started then")
    target["sessions"] = [s for s in target["sessions"] if str(s.get("start")) not in drop]
    seen = {(s.get("start"), tuple(s.get("command") or ())) for s in target["sessions"]}
    added = []
    for src in sources:
        if src.get("name") != target.get("name"):
            sys.exit(f"merge_sessions: a manifest of sweep {src.get('name')!r}, not "
                     f"{target.get('name')!r}")
        for s in src["sessions"]:
            key = (s.get("start"), tuple(s.get("command") or ()))
            if key in seen or not s.get("runs_done") or only_glob(s) in skip_only:
                continue
            if skip_before is not None and str(s.get("start")) < skip_before:
                continue
            entry = {k: v for k, v in s.items() if k != "records"}
            entry["note"] = note
            target["sessions"].append(entry)
            seen.add(key)
            added.append(entry)
    target["sessions"].sort(key=lambda s: str(s.get("start")))
    target["wall_seconds_total"] = round(sum(float(s.get("wall_seconds") or 0.0)
                                             for s in target["sessions"]), 1)
    return added


def write_atomic(path: Path, data: dict[str, Any]) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".manifest-", suffix=".json")
    with os.fdopen(fd, "w") as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("manifest", type=Path, help="the committed manifest.json to extend")
    ap.add_argument("sources", type=Path, nargs="+", help="sweep folders' manifest.json files")
    ap.add_argument("--skip-before", help="leave out sessions that started before this time")
    ap.add_argument("--skip-only", action="append", default=[],
                    help="leave out sessions of this --only glob (withdrawn runs; repeatable)")
    ap.add_argument("--drop", action="append", default=[],
                    help="remove the manifest's session that started at this time (repeatable)")
    ap.add_argument("--note", default=NOTE)
    args = ap.parse_args(argv)
    target = read_manifest(args.manifest)
    added = merge(target, [read_manifest(p) for p in args.sources],
                  skip_before=args.skip_before, skip_only=set(args.skip_only), note=args.note,
                  drop=set(args.drop))
    write_atomic(args.manifest, target)
    for s in added:
        print(f"added {s.get('start')} {only_glob(s)} ({s.get('runs_done')} runs, "
              f"{s.get('wall_seconds')} s)")
    print(f"{len(target['sessions'])} sessions, wall_seconds_total "
          f"{target['wall_seconds_total']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
