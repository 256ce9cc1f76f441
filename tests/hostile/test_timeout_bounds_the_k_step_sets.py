"""Issue 17, class 6: ``seeds --horizon K --timeout T`` bounded only the partitioning: the
k-step composition after it ran to the end (MountainCar-v0, ``--horizon 3 --timeout 5``: 38 s).
The time limit now bounds the whole command: from Python, what is not built, decided or
sampled by the deadline is not (``timed_out``, pieces unknown, deeper depths not composed); the
command then stops in one line, exit 1, and writes nothing (as ``train --timeout``)."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.errors import FileFormatError
from symseed.partitioning import Partitioning
from symseed.seeding import SeedSet, make_horizon_seeds
from symseed.seeding.horizon import TIMED_OUT


@pytest.fixture(scope="module")
def safari(tmp_path_factory: pytest.TempPathFactory) -> Partitioning:
    path = tmp_path_factory.mktemp("part") / "p.json"
    assert main(["partition", "--env", "symseed/SafariCar-v0", "--json", str(path),
                 "--quiet"]) == 0
    return Partitioning.from_json(json.loads(path.read_text()))


def test_a_passed_deadline_decides_nothing(safari: Partitioning) -> None:
    seeds = make_horizon_seeds(safari, 3, per_piece=0, deadline=time.monotonic())
    report = seeds.sampler["horizon"]
    assert report["timed_out"] is True and report["complete"] is False
    assert report["levels"] == []  # not even the transitions were built: no depth composed
    assert len(seeds) == 0
    SeedSet.from_json(seeds.to_json())  # what it writes reads back


def test_pieces_left_at_the_deadline_are_unknown(safari: Partitioning,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """The deadline passes once the transitions are built (the clock is the test's)."""
    from symseed.seeding import horizon

    now = [0.0]
    built = horizon.transitions_of

    def transitions_then_late(*args: Any) -> Any:
        out = built(*args)
        now[0] = 10.0
        return out

    monkeypatch.setattr(horizon, "transitions_of", transitions_then_late)
    monkeypatch.setattr(horizon.time, "monotonic", lambda: now[0])
    report = make_horizon_seeds(safari, 3, per_piece=0, deadline=5.0).sampler["horizon"]
    assert report["timed_out"] is True and report["complete"] is False
    assert [level["k"] for level in report["levels"]] == [1]  # depths 2, 3 not composed
    assert report["levels"][0]["unknown"] == report["levels"][0]["pieces"] > 0
    assert {u["reason"] for u in report["unknown"]} == {TIMED_OUT}


def test_without_a_deadline_nothing_changes(safari: Partitioning) -> None:
    report = make_horizon_seeds(safari, 1, per_piece=0).sampler["horizon"]
    assert report["timed_out"] is False and report["complete"] is True


def test_a_file_claiming_complete_after_a_timeout_is_refused(safari: Partitioning) -> None:
    doc = make_horizon_seeds(safari, 2, per_piece=0, deadline=time.monotonic()).to_json()
    doc["sampler"]["horizon"]["unknown"] = []
    doc["sampler"]["horizon"]["complete"] = True
    with pytest.raises(FileFormatError, match="complete cannot be true when timed_out is"):
        SeedSet.from_json(doc)


def test_the_command_stops_at_its_timeout_and_writes_nothing(tmp_path: Path,
                                                              capsys: Any) -> None:
    code = main(["seeds", "--env", "symseed/SafariCar-v0", "--horizon", "3", "--timeout", "0.5",
                 "--quiet", "--json", str(tmp_path / "s.json")])
    assert code == 1
    err = capsys.readouterr().err.strip().splitlines()
    # where it was at 0.5 s depends on the machine's speed; the line says what it was doing
    assert len(err) == 1 and re.fullmatch(r"symseed: stopped at --timeout 0\.5 s while .+; "
                                          r"nothing written", err[0]), err
    assert not (tmp_path / "s.json").exists()
