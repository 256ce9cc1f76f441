"""Issue 17, hostile pass: ``symseed experiment SWEEP --out /proc/x`` and ``symseed report DIR
--out /proc/x`` (or ``/sys/...``) passed their check (``os.access``, which says yes to root and
of virtual and read-only file systems) and ended in a ``FileNotFoundError`` / ``PermissionError``
traceback at ``mkdir``, exit 1. Both now use the check ``train --out`` uses (a probe file made
and removed): one line, exit 2, before any work."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main

SWEEP = ("name: tiny\nruns: 1\np_seeds: [0.0]\ndefaults: {episodes: 64, eval_every: 0}\n"
         "grid:\n  - envs: [symseed/SafariCar-v0]\n    algos: [q-learning]\n")


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc")
@pytest.mark.parametrize("command", ["experiment", "report", "experiment --records"])
def test_a_virtual_file_system_is_refused_in_one_line(command: str, tmp_path: Path,
                                                      capsys: Any) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text(SWEEP)
    argv = {"experiment": ["experiment", str(sweep), "--out", "/proc/symseed-x", "--workers", "1"],
            "experiment --records": ["experiment", str(sweep), "--out", str(tmp_path / "o"),
                                     "--records", "/proc/symseed-x", "--workers", "1"],
            "report": ["report", str(tmp_path / "results"), "--out", "/proc/symseed-x"]}[command]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["symseed: error: " + ("--records" if "records" in command else "--out")
                   + " '/proc/symseed-x' cannot be written: cannot create a file in '/proc' "
                   "(No such file or directory)"], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]
