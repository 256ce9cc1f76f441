"""Issue 17, hostile pass: ``symseed plot FILE --out /proc/p.png`` drew the whole picture and
only then failed to write it; ``--out ''`` was reported as ``got '.'``. The destination is now
checked before anything is drawn (a folder that cannot take a file, a link, a directory), and
the message gives the name as typed."""

from __future__ import annotations

from pathlib import Path

import pytest

import symseed
from symseed.errors import UsageError
from symseed.seeding import plot


def step(p: float, v: float) -> tuple[float, float]:
    return (p + v, v) if p > v else (p - v, -v)


@pytest.fixture(scope="module")
def part() -> symseed.Partitioning:
    return symseed.partition(step, state={"p": (-1.0, 1.0), "v": (-1.0, 1.0)})


@pytest.fixture
def no_drawing(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse() -> None:
        raise AssertionError("the picture was drawn before the destination was checked")

    monkeypatch.setattr(plot, "_matplotlib", refuse)


@pytest.mark.parametrize(("out", "says"), [
    ("/proc/p.png", "`out` '/proc/p.png' cannot be written: cannot create a file in '/proc'"),
    ("", "`out` must name a .png file, got ''"),
    ("LINK", "is a symbolic link"),
    ("DIR", "is a directory"),
])
def test_the_destination_is_refused_before_drawing(part: symseed.Partitioning, tmp_path: Path,
                                                   no_drawing: None, out: str,
                                                   says: str) -> None:
    (tmp_path / "d.png").mkdir()
    (tmp_path / "l.png").symlink_to(tmp_path / "elsewhere.png")
    out = {"LINK": str(tmp_path / "l.png"), "DIR": str(tmp_path / "d.png")}.get(out, out)
    with pytest.raises(UsageError) as e:
        plot.plot_partitions(part, out)
    assert says in str(e.value), str(e.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.png", "l.png"]
