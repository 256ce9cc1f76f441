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

import ast
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from symseed.cli import main

from symseed_testkit import REPO, smt_holds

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


def run_block(code: str, line: int) -> tuple[dict, list]:
    """Runs ``code`` in a fresh namespace; returns the namespace and the value of each of its
    top-level expression statements, in order (what a REPL would show)."""
    tree = ast.parse(code, f"README.md:{line}")
    for i, stmt in enumerate(tree.body):
        if isinstance(stmt, ast.Expr):
            call = ast.Call(ast.Attribute(ast.Name("__readme_values__", ast.Load()), "append",
                                          ast.Load()), [stmt.value], [])
            tree.body[i] = ast.copy_location(ast.Expr(call), stmt)
    ast.fix_missing_locations(tree)
    ns: dict = {"__name__": "__readme__", "__readme_values__": []}
    exec(compile(tree, f"README.md:{line}", "exec"), ns)
    return ns, ns.pop("__readme_values__")


def _partition_block(ns: dict, out: str, values: list) -> None:
    r = ns["r"]
    assert r.partitions and not r.unknown and not r.truncated
    lines = out.splitlines()
    assert len(lines) == len(r.partitions) + 1, out
    for part, text in zip(r.partitions, lines):
        assert text.startswith(f"{part.id} {part.action} {part.status} {part.witness} "), text
        assert text.endswith(f" {part.condition}"), text
    assert lines[-1] == f"0 {r.infeasible} False symseed.partitioning/1"
    # the last line's value: the partition (p, v) = (0.1, 0.0) under a = 1 takes, the only
    # partition of that action whose condition holds there
    got = values[-1]
    point = {"p": 0.1, "v": 0.0}
    holding = [q for q in r.partitions if q.action == {"a": 1} and smt_holds(q.smtlib, point)]
    assert holding == [got]


def _seeds_block(ns: dict, out: str, values: list) -> None:
    from symseed.seeding import SeedSet

    seeds, env, info = ns["seeds"], ns["env"], ns["info"]
    assert len(seeds) > len(seeds.partition_ids) > 0
    assert info["symseed"] == "uniform" or info["symseed"] in seeds.partition_ids
    assert env.p_seed == 0.5
    forced_obs, forced_info = values[0]  # env.reset(options={"state": (0.1, 0.0)})
    assert forced_obs.tolist() == np.float32([0.1, 0.0]).tolist()
    assert forced_info["symseed"] == "given"
    m = re.fullmatch(r"coverage: (\d+)/(\d+) partitions hit \(.*\), zero-measure \d+/\d+",
                     values[1])
    assert m is not None, values[1]
    # the two states under each of the three actions: six partitions (p <= 0.6 and p > 0.6 take
    # different branches), out of all of Safari Car's
    assert int(m.group(1)) == 6 and int(m.group(2)) == len(seeds.partition_ids)
    again = SeedSet.load("safari_seeds.json")  # saved by the block, into the current folder
    assert again.to_json() == seeds.to_json() and values[-1].to_json() == seeds.to_json()


def _train_block(ns: dict, out: str, values: list) -> None:
    result = ns["result"]
    assert result.config.algo == "cat-rl" and result.config.p_seed == 0.3
    assert len(result.train["episode_reward"]) == 2000
    success, last_eval, distinct = values[-1]
    assert 0.0 <= success <= 1.0 and last_eval == result.eval[-1] and distinct > 0


#: what each Python block of the README must print and return, by a line of its code
EXPECT = {"r = symseed.partition(step,": _partition_block,
          "seeds = seeds_for_env(": _seeds_block,
          "result = symseed.train(": _train_block}


@pytest.mark.parametrize("code,line", PYTHON, ids=[f"line{l}" for _, l in PYTHON])
def test_readme_python_block(code, line, monkeypatch, tmp_path, capsys):
    """Runs in a fresh namespace from an empty folder: it may use only what it imports. Then
    what it printed and the values of its expression lines are what the README says."""
    checks = [check for key, check in EXPECT.items() if key in code]
    assert len(checks) == 1, f"README.md:{line}: a Python block without its expectation in EXPECT"
    monkeypatch.chdir(tmp_path)
    ns, values = run_block(code, line)
    checks[0](ns, capsys.readouterr().out, values)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A folder with the README's example files, where shell lines may write their outputs."""
    d = tmp_path_factory.mktemp("readme")
    shutil.copytree(REPO / "examples", d / "examples")
    return d


def _table_row(argv: list[str]) -> dict[str, str]:
    """The environment table's row for a README line: ``--env ID [options]``, or the Safari Car
    example file (the paper's equations, the step of ``symseed/SafariCar-v0``, over its bounds)."""
    rest = [a for a in argv[2:]]
    if "--json" in rest:
        i = rest.index("--json")
        del rest[i:i + 2]
    if rest[0] == "--env":
        key = " ".join(rest[1:])
    else:
        assert rest[0] == "examples/safari.py:step", f"no table row for {argv}"
        key = "symseed/SafariCar-v0"
    rows = [row for row in TABLE if _env_id(row) == key]
    assert len(rows) == 1, f"the environment table has no row {key!r} for {' '.join(argv)}"
    return rows[0]


@pytest.mark.parametrize("cmd,line", SHELL, ids=[f"line{l}" for _, l in SHELL])
def test_readme_shell_line(cmd, line, workdir):
    """The line exits 0 and finds the partitions the README's environment table states."""
    argv = shlex.split(cmd)
    exe = Path(sys.executable).with_name("symseed")
    proc = subprocess.run([str(exe), *argv[1:], "--no-progress"], cwd=workdir, capture_output=True,
                          text=True, timeout=300, env=dict(os.environ, COLUMNS="100"))
    assert proc.returncode == 0, (cmd, proc.stderr[-2000:])
    row = _table_row(argv)
    want = [int(row[col]) for col in ("partitions", "infeasible branches", "unknown")]
    # the summary line, the output's last (in the table and the narrow layout alike)
    m = re.search(r"^(\d+) partitions, (\d+) infeasible branches, (\d+) unknown;", proc.stdout,
                  re.M)
    assert m is not None, proc.stdout[-2000:]
    assert [int(g) for g in m.groups()] == want, (cmd, m.group(0))
    if "--json" in argv:
        j = json.loads((workdir / argv[argv.index("--json") + 1]).read_text())
        assert j["schema"] == "symseed.partitioning/1"
        assert [len(j["partitions"]), j["infeasible"], len(j["unknown"])] == want
        assert not j["truncated"]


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
#: the columns checked against today's output, each in every row (the table's "formerly rounding
#: unverified" is history, not checked)
COLUMNS = {"partitions": lambda j: len(j["partitions"]),
           "infeasible branches": lambda j: j["infeasible"],
           "unknown": lambda j: len(j["unknown"])}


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
    got = {col: f(j) for col, f in COLUMNS.items()}
    want = {col: int(row[col]) for col in COLUMNS}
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
