"""Issue 16: an error of the library names the library's parameter (`out`, `workers`), not a
flag a library caller has no use for; the command line's one-line error names the flag
(``symseed.cli._common.FLAGS``). The message is one text: ``str()`` for Python, the flags put
in by the CLI's printer."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

import symseed
from symseed.cli import main
from symseed.cli._common import FLAGS
from symseed.errors import UsageError
from symseed.experiments.backends import LocalBackend, make_backend

SRC = Path(symseed.__file__).parent


def test_the_library_names_the_parameter_the_cli_its_flag() -> None:
    with pytest.raises(UsageError) as e:
        LocalBackend(0)
    assert str(e.value) == "`workers` must be at least 1, got 0"
    assert e.value.params == ("workers",)
    assert e.value.worded(FLAGS) == "--workers must be at least 1, got 0"
    with pytest.raises(UsageError) as e:
        make_backend("slurm", 1)
    assert e.value.worded(FLAGS) == "--backend must be 'local' or 'ray', got 'slurm'"


def test_only_the_parameters_the_error_names_are_worded_as_flags() -> None:
    """A message that quotes another's (a --config file's fields) keeps its names: only the
    error's own ``params`` become flags, and a parameter the table lacks stays as it is."""
    inner = UsageError("give `budget_steps`, not `episodes`", param=("budget_steps", "episodes"))
    outer = UsageError(f"--config 'c.yaml': {inner}")
    assert outer.worded(FLAGS) == "--config 'c.yaml': give `budget_steps`, not `episodes`"
    assert inner.worded(FLAGS) == "give --budget, not --episodes"
    assert inner.worded({"episodes": "-n"}) == "give `budget_steps`, not -n"


def test_the_cli_prints_the_flag(capsys: Any) -> None:
    assert main(["experiment", "--preset", "nope"]) == 2
    assert capsys.readouterr().err.startswith("symseed: error: --preset: unknown preset 'nope'; "
                                              "known: ")


def test_every_parameter_an_error_names_has_a_flag() -> None:
    """Each ``param=`` of the library's errors is in the CLI's table, and no error of the
    library opens with a flag (as ``UsageError(f"--out ...")`` did)."""
    named, flagged = set(), []
    for f in SRC.rglob("*.py"):
        if f.parent.name == "cli":
            continue
        text = f.read_text()
        if "param=" in text:
            for group in re.findall(r"param=(\([^)]*\)|\"\w+\")", text):
                named.update(re.findall(r"\"(\w+)\"", group))
        if "--" in text:
            flagged += [f"{f.name}: {m}" for m in re.findall(r"Error\(\s*f?\"--[\w-]+", text)]
    assert named and named <= set(FLAGS), sorted(named - set(FLAGS))
    assert flagged == []
