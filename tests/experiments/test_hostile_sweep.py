"""Hostile tests of ``symseed experiment``: an output or records folder that cannot be written,
and a full disk, are one line and exit 2, found before a run is spent where possible."""

from __future__ import annotations

import errno
import json
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main

SWEEP = {"name": "hz", "runs": 1, "p_seeds": [0.0],
         "defaults": {"episodes": 10, "eval_every": 5, "eval_episodes": 2,
                      "hyperparams": {"batch": 5}},
         "grid": [{"envs": ["symseed/SafariCar-v0"], "algos": ["q-learning"]}]}


@pytest.mark.parametrize("flag", ["--records", "--out"])
def test_hostile_a_folder_below_a_file_is_refused_before_any_run(tmp_path: Path, capsys: Any,
                                                                 flag: str) -> None:
    """``--records FILE/sub``: the first run ran, then writing its record raised
    NotADirectoryError (a traceback, the sweep aborted)."""
    (tmp_path / "sw.yaml").write_text(json.dumps(SWEEP))
    (tmp_path / "afile").write_text("x")
    argv = ["experiment", str(tmp_path / "sw.yaml"), "--out", str(tmp_path / "out"),
            "--no-progress", "--workers", "1"]
    if flag == "--out":
        argv[3] = str(tmp_path / "afile" / "sub")
    else:
        argv += ["--records", str(tmp_path / "afile" / "sub")]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and flag in err, err
    assert not (tmp_path / "out" / "runs").exists()


def test_hostile_a_full_disk_is_one_line_exit_2(tmp_path: Path, capsys: Any,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    """No space left when a finished run's record is written: an OSError traceback."""
    import symseed.experiments.runner as runner

    def full(*a: Any, **k: Any) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(runner, "write_record", full)
    (tmp_path / "sw.yaml").write_text(json.dumps(SWEEP))
    code = main(["experiment", str(tmp_path / "sw.yaml"), "--out", str(tmp_path / "out"),
                 "--no-progress", "--workers", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert "Traceback" not in "\n".join(err) and "No space left" in err[-1], err
