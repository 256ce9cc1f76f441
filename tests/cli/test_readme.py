"""The README as a test: every Python block runs as written, every ``symseed partition ...``
line of its shell blocks runs with the installed console script and exits 0, and the
environment table's counts are what ``symseed partition --env ID`` gives today.

Lines of other subcommands (``symseed train``, ``symseed experiment``, ...) can take minutes to
hours: their own tests cover them, not this file.

A block preceded by the line ``<!-- readme-test: skip (why) -->`` is not run (for a block that
needs a GPU or hours; none so far). ``./run ...`` lines are the project's entry points themselves
(CI runs ``./run tests``): they are not re-run from inside the test suite.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from symseed.cli import main

from symseed_testkit import REPO

README = (REPO / "README.md").read_text()
SKIP = "<!-- readme-test: skip"


def code_blocks(text: str) -> list[tuple[str, str, int]]:
    """(language, code, line number) of every fenced block not marked to skip."""
    out = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        lang, start = m.group(1), i + 1
        j = start
        while not lines[j].startswith("```"):
            j += 1
        prev = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        if not prev.startswith(SKIP):
            out.append((lang, "\n".join(lines[start:j]) + "\n", start + 1))
        i = j + 1
    return out


BLOCKS = code_blocks(README)
PYTHON = [(code, line) for lang, code, line in BLOCKS if lang == "python"]
SHELL = [(cmd.split("#", 1)[0].strip(), line) for lang, code, line in BLOCKS if lang in ("bash", "sh", "shell")
         for cmd in code.splitlines() if cmd.strip().startswith("symseed partition ")]


def test_the_readme_has_snippets_to_test():
    assert PYTHON and SHELL
    langs = {lang for lang, _, _ in BLOCKS}
    assert langs <= {"python", "bash", "sh", "shell", "", "json", "text"}, langs


@pytest.mark.parametrize("code,line", PYTHON, ids=[f"line{l}" for _, l in PYTHON])
def test_readme_python_block(code, line, monkeypatch, tmp_path):
    """Runs in a fresh namespace from an empty folder: it may use only what it imports."""
    monkeypatch.chdir(tmp_path)
    ns: dict = {"__name__": "__readme__"}
    exec(compile(code, f"README.md:{line}", "exec"), ns)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A folder with the README's example files, where shell lines may write their outputs."""
    d = tmp_path_factory.mktemp("readme")
    shutil.copytree(REPO / "examples", d / "examples")
    return d


@pytest.mark.parametrize("cmd,line", SHELL, ids=[f"line{l}" for _, l in SHELL])
def test_readme_shell_line(cmd, line, workdir):
    argv = shlex.split(cmd)
    exe = Path(sys.executable).with_name("symseed")
    proc = subprocess.run([str(exe), *argv[1:], "--no-progress"], cwd=workdir, capture_output=True,
                          text=True, timeout=300, env=dict(os.environ, COLUMNS="100"))
    assert proc.returncode == 0, (cmd, proc.stderr[-2000:])
    if "--json" in argv:
        out = workdir / argv[argv.index("--json") + 1]
        assert json.loads(out.read_text())["schema"] == "symseed.partitioning/1"
    else:
        assert "partitions of" in proc.stdout


# --------------------------------------------------------------------------- the environment table


def environment_table(text: str) -> list[dict[str, str]]:
    lines = text.splitlines()
    start = next(i for i, l in enumerate(lines)
                 if re.match(r"^\| environment \| partitions \|", l))
    header = [c.strip() for c in lines[start].strip("|").split("|")]
    rows = []
    for l in lines[start + 2:]:
        if not l.startswith("|"):
            break
        cells = [c.strip() for c in l.strip().strip("|").split("|")]
        rows.append(dict(zip(header, cells)))
    return rows


TABLE = environment_table(README)
COLUMNS = {"partitions": lambda j: len(j["partitions"]),
           "infeasible branches": lambda j: j["infeasible"],
           "unknown": lambda j: len(j["unknown"]),
           "rounding unverified": lambda j: j["stats"].get("rounding_unverified", 0)}


def _env_args(row: dict[str, str]) -> list[str]:
    """The row's ``--env`` id and the options after it (``FrozenLake-v1 --state-attr s``)."""
    return row["environment"].strip("`").split()


def _env_id(row: dict[str, str]) -> str:
    return " ".join(_env_args(row))


def _rows():
    for row in TABLE:
        if re.fullmatch(r"\d+", row["partitions"]):
            # rows with options and hundreds of partitions (slippery Office World, Taxi), and rows
            # that take 20 s or more, run with the slow tests; tests/reach checks those
            # environments by default
            slow = len(_env_args(row)) > 1 and int(row["partitions"]) >= 500
            slow |= float(row["time"].split()[0]) >= 20  # e.g. Acrobot with narrowed velocities
            marks = [pytest.mark.slow] if slow else []
            yield pytest.param(row, id=_env_id(row), marks=marks)
        else:  # e.g. Acrobot-v1: a timed-out run, not a count
            yield pytest.param(row, id=_env_id(row), marks=pytest.mark.skip(
                reason=f"not a count: {row['partitions']!r}"))


def test_the_table_lists_the_environments():
    ids = [_env_id(r) for r in TABLE]
    assert "symseed/SafariCar-v0" in ids and "CartPole-v1" in ids and len(ids) >= 10
    assert "partitions" in TABLE[0] and "infeasible branches" in TABLE[0] and "unknown" in TABLE[0]


@pytest.mark.parametrize("row", list(_rows()))
def test_readme_environment_table(row, tmp_path, monkeypatch):
    """``symseed partition --env ID`` (default options) gives the counts the README states."""
    monkeypatch.chdir(REPO)  # examples.third_party_envs:ID imports from the repository's root
    out = tmp_path / "env.json"
    code = main(["partition", "--env", *_env_args(row), "--json", str(out), "--quiet"])
    j = json.loads(out.read_text())
    got = {col: f(j) for col, f in COLUMNS.items() if col in row}
    want = {col: int(row[col]) for col in got}
    assert got == want
    assert code == (0 if not j["unknown"] and not j["truncated"] else 1)


def test_the_readme_headline_is_the_committed_evidence():
    """The README's headline tables are docs/results/paper-budget/headline.md as `symseed
    report` wrote it from the committed records: no number in them is typed by hand."""
    headline = (REPO / "docs" / "results" / "paper-budget" / "headline.md").read_text()
    m = re.search(r"<!-- headline: docs/results/paper-budget/headline.md -->\n(.*?)"
                  r"<!-- /headline -->", README, re.S)
    assert m is not None, "README lacks the headline markers"
    assert m.group(1).strip() == headline.strip()
