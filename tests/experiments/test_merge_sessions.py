"""tools/merge_sessions.py: the sessions of sweeps run in slices elsewhere join the committed
manifest once each, withdrawn ones stay out, and the total wall time is their sum."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "merge_sessions.py"


def _tool() -> Any:
    spec = importlib.util.spec_from_file_location("merge_sessions", TOOL)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _session(start: str, only: str, done: int, wall: float) -> dict[str, Any]:
    return {"start": start, "commit": "c" * 40, "runs_done": done, "wall_seconds": wall,
            "records": "/elsewhere/records",
            "command": ["symseed", "experiment", "--preset", "pb", "--only", only]}


def _manifest(path: Path, sessions: list[dict[str, Any]], name: str = "pb") -> Path:
    path.write_text(json.dumps({"schema": "symseed.sweep/1", "name": name,
                                "sessions": sessions}))
    return path


def test_sessions_are_added_once_without_withdrawn_ones_and_the_total_is_their_sum(
        tmp_path: Path) -> None:
    tool = _tool()
    target = _manifest(tmp_path / "manifest.json", [
        _session("2026-01-01T00:00:00Z", "*a*", 10, 100.0),
        _session("2026-01-02T00:00:00Z", "*old*", 10, 50.0)])
    src = _manifest(tmp_path / "src.json", [
        _session("2026-01-03T00:00:00Z", "*b*", 5, 20.5),
        _session("2026-01-04T00:00:00Z", "*withdrawn*", 5, 7.0),
        _session("2026-01-05T00:00:00Z", "*failed*", 0, 3.0)])
    argv = [str(target), str(src), "--skip-only", "*withdrawn*", "--drop", "2026-01-02T00:00:00Z"]
    assert tool.main(argv) == 0
    first = json.loads(target.read_text())
    assert [s["start"] for s in first["sessions"]] == ["2026-01-01T00:00:00Z",
                                                       "2026-01-03T00:00:00Z"]
    assert "records" not in first["sessions"][1] and first["wall_seconds_total"] == 120.5
    assert tool.main([str(target), str(src), "--skip-only", "*withdrawn*"]) == 0
    assert json.loads(target.read_text()) == first  # nothing added twice


def test_a_manifest_of_another_sweep_or_an_unknown_drop_is_refused(tmp_path: Path) -> None:
    tool = _tool()
    target = _manifest(tmp_path / "manifest.json", [_session("t0", "*a*", 1, 1.0)])
    before = target.read_text()
    other = _manifest(tmp_path / "other.json", [_session("t1", "*b*", 1, 1.0)], name="other")
    with pytest.raises(SystemExit, match="a manifest of sweep 'other', not 'pb'"):
        tool.main([str(target), str(other)])
    with pytest.raises(SystemExit, match="--drop t9: no session started then"):
        tool.main([str(target), str(target), "--drop", "t9"])
    assert target.read_text() == before
