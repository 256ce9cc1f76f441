"""Issue 17, hostile pass: a step function that calls ``sys.exit(3)`` on some path ended
``symseed partition`` (and ``seeds``) with exit code 3, no line, no JSON: SystemExit is no
Exception and went past every handler. It is now an unsupported construct at the step's line
(exit 2, one line, nothing written)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

import symseed
from symseed.cli import main
from symseed.errors import UnsupportedConstruct

STEP = '''import sys


def step(x):
    if x > 0.5:
        sys.exit(3)
    return x
'''


def exits(x: float) -> float:
    if x > 0.5:
        sys.exit(3)
    return x


def test_partition_refuses_a_step_that_exits() -> None:
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(exits, state={"x": (0.0, 1.0)})
    assert e.value.filename is not None and e.value.filename.endswith(Path(__file__).name)
    assert e.value.lineno == exits.__code__.co_firstlineno + 2
    assert "the step ends the program (SystemExit 3" in str(e.value)


def test_the_command_says_it_in_one_line(tmp_path: Path, capsys: Any) -> None:
    (tmp_path / "exiting.py").write_text(STEP)
    out = tmp_path / "p.json"
    assert main(["partition", f"{tmp_path / 'exiting.py'}:step", "--state", "x=0:1", "--quiet",
                 "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("symseed: error: unsupported construct at "), err
    assert err[0].endswith("exiting.py:6: the step ends the program (SystemExit 3: sys.exit() "
                           "or exit()); symseed cannot follow a run past it"), err
    assert not out.exists()
