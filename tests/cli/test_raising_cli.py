"""Raising paths on the command line: the summary lists them first, ``--fail-on-raise`` makes
them exit 1, the JSON carries ``raises`` and reads back, and ``symseed seeds`` leaves them out
unless ``--include-raising`` (saying how many and why)."""

from __future__ import annotations

import json

import pytest

from symseed import Partitioning, SeedSet
from symseed.cli import main

from symseed_testkit import REPO, check_schema, line_of

GRID = ["examples/raising.py:grid_step", "--state", "x=0..4", "--state", "y=0..4",
        "--action", "a=0,1,2,3"]
CHECKED = ["examples/raising.py:checked_step", "--state", "p=-1:1", "--state", "v=-0.07:0.07",
           "--action", "a=0,1,2"]
SAFARI = ["examples/safari.py:step", "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07",
          "--action", "a=0,1,2"]
SOURCE = (REPO / "examples" / "raising.py").read_text()
GRID_LINE = line_of(SOURCE, "cost = ROW_COST[nx] + COL_COST[ny]")
ASSERT_LINE = line_of(SOURCE, "assert abs(v) <= SPEED_LIMIT")


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


def cli(argv, capsys):
    code = main([*argv, "--no-progress"])
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- partition


def test_the_summary_lists_the_raising_partitions_first(capsys):
    code, out, err = cli(["partition", *GRID], capsys)
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == (f"6 partitions raise IndexError at examples/raising.py:{GRID_LINE} "
                        "(ids 20, 25, 30, 35, 40, 45)")
    assert lines[1] == "88 partitions of examples/raising.py:grid_step"
    assert "\n88 partitions (6 raise), " in out
    assert "raises IndexError: tuple index out of range" in out  # the partition's own row


def test_one_line_per_place_that_raises(capsys):
    code, out, _ = cli(["partition", *CHECKED], capsys)
    assert code == 0
    assert out.splitlines()[0] == (f"2 partitions raise AssertionError at "
                                   f"examples/raising.py:{ASSERT_LINE} (ids 1, 5)")


@pytest.mark.parametrize("argv,code", [
    (["partition", *GRID], 0),
    (["partition", *GRID, "--fail-on-raise"], 1),
    (["partition", *SAFARI, "--fail-on-raise"], 0),  # nothing raises: complete is complete
    (["partition", *CHECKED, "--fail-on-raise", "--max-paths", "2"], 1),  # raises and truncated
    (["partition", *GRID, "--fail-on-raise", "--state", "x=0:4"], 2),  # bad input stays 2
], ids=["raising", "fail-on-raise", "fail-on-raise, none raise", "raising and truncated", "bad"])
def test_exit_codes(capsys, argv, code):
    got, out, err = cli([*argv, "--quiet"], capsys)
    assert got == code, err
    assert out == ""
    if code == 1 and "--fail-on-raise" in argv:
        assert err.splitlines()[-1].startswith("symseed: --fail-on-raise: ")
        assert " raise" in err.splitlines()[-1]
    if code == 2:
        assert err.startswith("symseed: error: ") and len(err.splitlines()) == 1


def test_fail_on_raise_names_where(capsys):
    code, _, err = cli(["partition", *GRID, "--fail-on-raise", "--quiet"], capsys)
    assert code == 1
    assert err == (f"symseed: --fail-on-raise: 6 partitions raise IndexError at "
                   f"examples/raising.py:{GRID_LINE} (ids 20, 25, 30, 35, 40, 45)\n")


def test_json_carries_raises_and_reads_back(capsys, tmp_path):
    path = tmp_path / "grid.json"
    code, _, _ = cli(["partition", *GRID, "--json", str(path), "--quiet"], capsys)
    assert code == 0
    j = json.loads(path.read_text())
    check_schema(j, target="examples/raising.py:grid_step")
    raising = [p for p in j["partitions"] if "raises" in p]
    assert [p["id"] for p in raising] == [20, 25, 30, 35, 40, 45]
    assert all(p["raises"] == {"type": "IndexError", "message": "tuple index out of range",
                               "file": "examples/raising.py", "line": GRID_LINE}
               and p["returns"] is None for p in raising)
    assert raising[0]["witness"] == {"x": 4, "y": 0} and raising[0]["action"] == {"a": 0}
    back = Partitioning.read(path)
    assert back.to_json() == j
    assert [p.id for p in back.raising] == [20, 25, 30, 35, 40, 45]
    assert back.raising[0].raises.site == f"IndexError at examples/raising.py:{GRID_LINE}"


def test_json_to_stdout_is_the_json_alone(capsys):
    code, out, err = cli(["partition", *CHECKED, "--json", "-"], capsys)
    assert code == 0 and err == ""
    j = json.loads(out)
    assert [p["raises"]["message"] for p in j["partitions"] if "raises" in p] == [
        "speed over the limit"] * 2


# --------------------------------------------------------------------------- seeds


def _seeds(capsys, tmp_path, *extra):
    path = tmp_path / "seeds.json"
    code, out, err = cli(["seeds", *GRID, "--k", "2", "--json", str(path), *extra], capsys)
    return code, out, err, (json.loads(path.read_text()) if path.exists() else None)


def test_seeds_leave_out_raising_partitions_and_say_so(capsys, tmp_path):
    code, out, err, j = _seeds(capsys, tmp_path)
    assert code == 0, err
    raising = {p["id"] for p in j["partitioning"]["partitions"] if "raises" in p}
    assert len(raising) == 6
    assert {s["partition"] for s in j["seeds"]}.isdisjoint(raising)
    assert {s["partition"] for s in j["seeds"]} == set(range(88)) - raising
    assert j["sampler"]["raising_excluded"] == 6 and j["sampler"]["include_raising"] is False
    lines = out.splitlines()
    assert lines[0].startswith(f"{len(j['seeds'])} seeds for 82 of 88 partitions ")
    assert lines[2] == ("6 partitions raise and got no seeds (an episode would start where the "
                        "step raises; --include-raising seeds them):")
    assert lines[3] == (f"  6 partitions raise IndexError at examples/raising.py:{GRID_LINE} "
                        "(ids 20, 25, 30, 35, 40, 45)")
    seeds = SeedSet.load(tmp_path / "seeds.json")
    assert set(seeds.partition_ids) == set(range(88)) - raising


def test_include_raising_seeds_them(capsys, tmp_path):
    code, out, err, j = _seeds(capsys, tmp_path, "--include-raising")
    assert code == 0, err
    assert {s["partition"] for s in j["seeds"]} == set(range(88))
    assert j["sampler"]["raising_excluded"] == 0 and j["sampler"]["include_raising"] is True
    assert "6 partitions raise, seeded as asked (--include-raising):" in out.splitlines()


def test_seeds_from_a_file_with_raising_partitions(capsys, tmp_path):
    part = tmp_path / "grid.json"
    assert cli(["partition", *GRID, "--json", str(part), "--quiet"], capsys)[0] == 0
    out_path = tmp_path / "seeds.json"
    code, _, err = cli(["seeds", "examples/raising.py:grid_step", "--from", str(part), "--k", "1",
                        "--json", str(out_path), "--quiet"], capsys)
    assert code == 0, err
    j = json.loads(out_path.read_text())
    assert j["sampler"]["raising_excluded"] == 6
    code, _, err = cli(["seeds", "examples/raising.py:grid_step", "--from", str(part), "--k", "1",
                        "--quiet", "--fail-on-raise"], capsys)
    assert code == 1 and "symseed: --fail-on-raise: 6 partitions raise IndexError" in err


def test_seeds_of_a_step_that_always_raises_exit_2(capsys, tmp_path):
    src = tmp_path / "always.py"
    src.write_text("def step(x):\n    raise RuntimeError('never works')\n")
    code, out, err = cli(["seeds", f"{src}:step", "--state", "x=0:1", "--quiet"], capsys)
    assert code == 2 and out == ""
    assert err == (f"symseed: error: the only partition of '{src}:step' raises: nothing to seed "
                   "from (--include-raising seeds them anyway)\n")
    assert cli(["seeds", f"{src}:step", "--state", "x=0:1", "--quiet", "--include-raising"],
               capsys)[0] == 0
