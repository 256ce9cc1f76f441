"""Issue 17: a FIFO given where symseed reads a file blocked the command at ``open`` until a
writer came (``seeds --from FIFO``, ``plot FIFO``, ``train --config FIFO``: killed by
``timeout`` after 8 s), or was called missing (``train --seeds FIFO``: "no such file";
``experiment FIFO``: "no such file"). Every reader goes through ``symseed.io.read_bytes``, which
refuses a directory, a named FIFO, a device or a socket before opening it, in one line; the
checks that come before a read say the same (``unreadable_reason``). A pipe a shell hands over
(``/dev/stdin``, ``<(...)``) is still read (tests/hostile/test_damaged_texts_are_one_line.py)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from symseed.errors import UsageError
from symseed.io import DocumentError, read_bytes, unreadable_reason

pytestmark = [pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here"),
              # a regression blocks at open: fail in seconds rather than hang the suite
              pytest.mark.timeout(30)]


@pytest.fixture
def fifo(tmp_path: Path) -> Path:
    path = tmp_path / "f.json"
    os.mkfifo(path)
    return path


def _seed_file(p: Path) -> Any:
    from symseed.seeding import SeedSet

    return SeedSet.load(p)


def _partitioning(p: Path) -> Any:
    from symseed.cli.seeds import _load_partitioning

    return _load_partitioning(str(p))


def _run_config(p: Path) -> Any:
    from symseed.cli.train import config_from_file

    return config_from_file(str(p))


def _sweep(p: Path) -> Any:
    from symseed.experiments.config import SweepConfig

    return SweepConfig.load(p)


def _run_json(p: Path) -> Any:
    from symseed.agents.result import RunResult

    os.rename(p, p.parent / "run.json")
    return RunResult.load(p.parent)


def _record(p: Path) -> Any:
    from symseed.experiments.records import read_record

    return read_record(p)


def _target(p: Path) -> Any:
    from symseed.targets import function_target

    os.rename(p, p.with_suffix(".py"))
    return function_target(f"{p.with_suffix('.py')}:step")


def _train_seeds(p: Path) -> Any:
    from symseed.cli import build_parser
    from symseed.cli.train import config_from_args

    args = build_parser().parse_args(["train", "--env", "symseed/SafariCar-v0", "--algo",
                                      "q-learning", "--p-seed", "1", "--episodes", "5",
                                      "--seed", "0", "--seeds", str(p)])
    return config_from_args(args)


READERS: dict[str, Callable[[Path], Any]] = {
    "seed file": _seed_file, "seeds --from": _partitioning, "--config": _run_config,
    "sweep file": _sweep, "run.json": _run_json, "run record": _record,
    "file.py target": _target, "train --seeds": _train_seeds,
}


@pytest.mark.parametrize("reader", sorted(READERS))
def test_a_fifo_is_refused_in_one_line(fifo: Path, reader: str) -> None:
    with pytest.raises(UsageError) as e:
        READERS[reader](fifo)
    message = str(e.value)
    assert "a FIFO, not a regular file" in message and "\n" not in message, message


def test_the_shared_reader_refuses_what_is_not_a_file(tmp_path: Path, fifo: Path) -> None:
    for path, says in ((fifo, "a FIFO, not a regular file"),
                       (tmp_path, "a directory, not a file"),
                       (Path("/dev/null"), "a device or socket, not a file")):
        assert unreadable_reason(path) == says
        with pytest.raises(DocumentError, match=says):
            read_bytes(path)
    link = tmp_path / "link.json"
    link.symlink_to(fifo)  # a link is followed: to what it points to
    assert unreadable_reason(link) == "a FIFO, not a regular file"
    regular = tmp_path / "r.json"
    regular.write_text("{}")
    link2 = tmp_path / "link2.json"
    link2.symlink_to(regular)
    assert unreadable_reason(link2) == "" and read_bytes(link2) == b"{}"
    assert unreadable_reason(tmp_path / "missing") == "no such file"
