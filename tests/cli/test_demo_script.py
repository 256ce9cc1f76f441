"""`./run demo` is the README's main command: its symseed commands, read from the `run` script
itself, work as written (a regression: `seeds --from` without its target broke the demo once
`seeds --from` stopped importing what a file names). The partition, seeds and plot steps run
here; the replication sweep is checked with `--dry-run` (it takes minutes)."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

from symseed.cli import main

ROOT = Path(__file__).resolve().parents[2]


def demo_commands() -> list[list[str]]:
    """The symseed commands of the `demo)` case of `run`, continuation lines joined."""
    text = (ROOT / "run").read_text()
    body = text[text.index("  demo)\n"):]
    body = body[:body.index("    ;;\n")].replace("\\\n", " ")
    commands = []
    for line in body.splitlines():
        words = shlex.split(line.strip())
        if words and words[0] == "$VENV/bin/symseed":
            commands.append([w for w in words[1:] if w != "$@"])
    return commands


def test_the_demo_runs_the_whole_method():
    assert [c[0] for c in demo_commands()] == ["partition", "seeds", "plot", "experiment", "report"]


def test_the_demo_commands_work_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(ROOT)  # the commands name examples/safari.py relative to the checkout
    out = str(tmp_path)
    for words in demo_commands():
        args = [w.replace("$out", out) for w in words]
        if args[0] == "report":  # needs the replication's runs
            continue
        if args[0] == "experiment":
            args.append("--dry-run")
        assert main(args) == 0, (args, capsys.readouterr().err)
    assert (tmp_path / "safari_seeds.png").stat().st_size > 0
    assert '"target"' in (tmp_path / "safari_seeds.json").read_text()
