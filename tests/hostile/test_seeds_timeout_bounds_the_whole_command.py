"""Issue 17: ``symseed seeds --timeout T`` bounded the partitioning alone: the sampling, the
replays of the coverage and the write ran on past it (Acrobot-v1 ``--timeout 10``: 27 s, and
a file written). The deadline now bounds the whole command: past it, one line saying what it
was doing, exit 1, nothing written (as ``train --timeout``), and ``seeds_for_env`` caches
nothing it was cut in.

The deadline is made to pass at a chosen point by a clock the test moves (``check_deadline``'s),
so that no assertion depends on how fast the machine is."""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any

import pytest

import symseed.errors
from symseed.cli import main
from symseed.errors import TimeLimitReached
from symseed.partitioning import Partitioning, partition_env
from symseed.seeding import coverage, make_seeds, seeds_for_env

ENV = "CartPole-v1"


@pytest.fixture(scope="module")
def cartpole() -> Partitioning:
    return partition_env(ENV)


class _Clock:
    """``time`` as :func:`symseed.errors.check_deadline` sees it: real until :meth:`jump`."""

    def __init__(self) -> None:
        self.ahead = 0.0

    def monotonic(self) -> float:
        return time.monotonic() + self.ahead

    def jump(self) -> None:
        self.ahead = 1e9


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> _Clock:
    c = _Clock()
    monkeypatch.setattr(symseed.errors, "time", c)
    return c


def _jump_after(monkeypatch: pytest.MonkeyPatch, clock: _Clock, owner: Any, name: str) -> None:
    """The deadline passes once ``owner.name`` returns."""
    real = getattr(owner, name)

    def late(*args: Any, **kwargs: Any) -> Any:
        out = real(*args, **kwargs)
        clock.jump()
        return out

    monkeypatch.setattr(owner, name, late)


def test_sampling_past_the_deadline_returns_nothing(cartpole: Partitioning) -> None:
    with pytest.raises(TimeLimitReached) as e:
        make_seeds(cartpole, k=2, deadline=time.monotonic())
    assert e.value.doing == f"sampling seeds (partition 1 of {len(cartpole.partitions)})"


def test_coverage_past_the_deadline_returns_nothing(cartpole: Partitioning) -> None:
    with pytest.raises(TimeLimitReached) as e:
        coverage(cartpole, [(0.0, 0.0, 0.0, 0.0)], deadline=time.monotonic(), doing="measuring")
    assert e.value.doing == "measuring (0 of 2 replays done)"  # 1 state x 2 actions


@pytest.mark.parametrize(("where", "doing"), [
    ("region_of", "sampling seeds (partition 1 of "),
    ("make_seeds", "computing the seed set (before caching it)"),
])
def test_a_seed_set_cut_by_the_deadline_is_not_cached(tmp_path: Path, clock: _Clock,
                                                      monkeypatch: pytest.MonkeyPatch,
                                                      where: str, doing: str) -> None:
    from symseed.seeding import make

    _jump_after(monkeypatch, clock, make, where)
    with pytest.raises(TimeLimitReached) as e:
        seeds_for_env(ENV, k=2, cache_dir=tmp_path, deadline=time.monotonic() + 3600)
    assert e.value.doing.startswith(doing), e.value.doing
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def part_file(tmp_path_factory: pytest.TempPathFactory, cartpole: Partitioning) -> Path:
    import json

    path = tmp_path_factory.mktemp("part") / "part.json"
    path.write_text(json.dumps(cartpole.to_json()))
    return path


@pytest.mark.parametrize(("module", "name", "doing"), [
    ("symseed.seeding.make", "region_of", "sampling seeds (partition "),
    ("symseed.cli.seeds", "_uniform_states", "measuring the coverage of as many uniform states"),
    # the seed set is read back before it is written: the clock jumps at the read-back
    ("symseed.seeding.seedset", "SeedSet.from_json", "about to write the seed file"),
])
def test_the_command_past_its_deadline_writes_nothing(tmp_path: Path, capsys: Any,
                                                      clock: _Clock, part_file: Path,
                                                      monkeypatch: pytest.MonkeyPatch,
                                                      module: str, name: str,
                                                      doing: str) -> None:
    import importlib

    owner: Any = importlib.import_module(module)
    *path, attr = name.split(".")
    for part in path:
        owner = getattr(owner, part)
    _jump_after(monkeypatch, clock, owner, attr)
    out = tmp_path / "seeds.json"
    out.write_text("kept\n")  # an earlier file: neither replaced nor removed
    code = main(["seeds", "--env", ENV, "--from", str(part_file), "--k", "2", "--timeout",
                 "600", "--quiet", "--json", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1, err
    assert err[0].startswith(f"symseed: stopped at --timeout 600 s while {doing}"), err
    assert err[0].endswith("; nothing written")
    assert out.read_text() == "kept\n"
    assert [p.name for p in tmp_path.iterdir()] == ["seeds.json"]  # no temporary file left


def test_a_partitioning_cut_by_the_timeout_is_not_seeded(tmp_path: Path, capsys: Any) -> None:
    """Acrobot-v1's partitioning takes far longer than 0.3 s: it is cut, and no seeds of it are
    made or written (the seeds of a cut partitioning came after the deadline)."""
    out = tmp_path / "seeds.json"
    code = main(["seeds", "--env", "Acrobot-v1", "--timeout", "0.3", "--quiet", "--json",
                 str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1, err
    assert re.fullmatch(r"symseed: stopped at --timeout 0\.3 s while (starting|partitioning "
                        r"\(\d+ partitions found\)); nothing written", err[0]), err
    assert not out.exists()
