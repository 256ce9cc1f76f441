"""The enumeration mode (symseed.engine.enumeration; Options.mode, --mode): over small integer
boxes every input is run or placed on its path, and the result is the symbolic mode's: the same
partitions (action, condition, returns), witnesses that take their paths, every input of the box
classified into a partition with the step's own returns. The automatic choice, the forcing
option and the summary and JSON fields."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import symseed
from symseed.cli import main
from symseed.engine import enumeration
from symseed.engine.spec import MAX_BOX, MAX_INPUTS, Var
from symseed.errors import UsageError
from symseed.partitioning import Partitioning

from checks import check_partitioning

DIRS = ((1, 0), (0, 1), (-1, 0), (0, -1))


class Room:
    """MiniGrid's empty room in small: walls around an n x n grid read through ``get`` with its
    bound assertions, the goal in the far corner, numpy position and direction vector."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.cells = [1 if i in (0, n - 1) or j in (0, n - 1) else 0 for j in range(n) for i in range(n)]
        self.cells[(n - 2) * n + n - 2] = 2

    def get(self, i, j):
        assert 0 <= i < self.n
        assert 0 <= j < self.n
        return self.cells[j * self.n + i]

    def step(self, x, y, d, a):
        pos = np.array((x, y))
        fwd = pos + np.array(DIRS[d])
        cell = self.get(*fwd)
        if a == 0:
            d = (d + 3) % 4
        elif a == 1:
            d = (d + 1) % 4
        elif cell != 1:
            pos = fwd
        return (int(pos[0]), int(pos[1]), int(d)), 1.0 if a == 2 and cell == 2 else 0.0

    def bounds(self):
        inner = range(1, self.n - 1)
        return {"x": inner, "y": inner, "d": range(4)}, {"a": [0, 1, 2]}


def same_partitions(a: Partitioning, b: Partitioning) -> bool:
    def rows(r):
        return sorted((sorted(p.action.items()), p.condition, repr(p.returns), repr(p.raises))
                      for p in r.partitions)
    return rows(a) == rows(b) and a.infeasible == b.infeasible


def every_input_classified(r: Partitioning, step, names: list[str], ranges: list[range]) -> None:
    classify = r.classifier().classify
    for values in itertools.product(*ranges):
        point = dict(zip(names, values))
        got = classify(point)
        assert got is not None and got != "unknown", point
        try:
            want = step(*values)
        except Exception as e:  # noqa: BLE001 - a raising path: the partition says which
            assert got.raises is not None and got.raises.type == type(e).__name__, point
        else:
            assert got.raises is None and got.returns == want, point


@pytest.mark.parametrize("n", [4, 6])
def test_a_grid_world_enumerated_gives_the_symbolic_partitions(n):
    room = Room(n)
    state, action = room.bounds()
    sym = symseed.partition(room.step, state=state, action=action, mode="symbolic")
    enum = symseed.partition(room.step, state=state, action=action)  # auto: enumerated
    assert enum.stats.mode == "enumerated" and sym.stats.mode == "symbolic"
    assert enum.stats.enumerated_inputs == (n - 2) ** 2 * 4 * 3
    assert enum.complete and sym.complete and enum.stats.solver_calls == 0
    assert same_partitions(sym, enum)
    check_partitioning(enum, samples=20)  # every witness replays to its partition
    every_input_classified(enum, lambda x, y, d, a: room.step(x, y, d, a), ["x", "y", "d", "a"],
                           [range(1, n - 1), range(1, n - 1), range(4), range(3)])


def test_the_tails_settled_at_once_are_the_goals_settled_one_by_one():
    """Without a deadline a complete pass settles its runs' tails at once (no node made for
    them); with one, every tail becomes nodes whose goals are settled one by one (between two
    of them the deadline could end exploring). The same partitions and infeasible branches."""
    room = Room(5)
    state, action = room.bounds()
    at_once = symseed.partition(room.step, state=state, action=action, mode="enumerate")
    one_by_one = symseed.partition(room.step, state=state, action=action, mode="enumerate",
                                   timeout=600)
    assert at_once.complete and one_by_one.complete and at_once.infeasible > 0
    assert same_partitions(at_once, one_by_one)
    assert [p.witness for p in at_once.partitions] == [p.witness for p in one_by_one.partitions]


@pytest.mark.parametrize("env_id,inputs,count", [("FrozenLake-v1", 64, 152), ("CliffWalking-v1", 192, 192)])
def test_toy_text_enumerated_gives_the_symbolic_partitions(env_id, inputs, count):
    """FrozenLake slips through a random draw: the states and actions are enumerated, the
    branches on the draw are reached by the strategies as before."""
    sym = symseed.partition_env(env_id, state_attr="s", mode="symbolic")
    enum = symseed.partition_env(env_id, state_attr="s")
    assert enum.stats.mode == "enumerated" and enum.stats.enumerated_inputs == inputs
    assert len(enum.partitions) == len(sym.partitions) == count
    assert same_partitions(sym, enum)
    check_partitioning(enum, samples=40)


def test_an_input_that_an_exact_condition_places_is_not_run():
    """A table with 2 paths over 4,096 points: two runs find them, the masks place the rest,
    and every branch no run took is infeasible without a solver."""
    def step(x, y):
        if 3 * x + y > 100:
            return 1
        return 0

    r = symseed.partition(step, state={"x": range(0, 64), "y": range(0, 64)})
    assert r.stats.mode == "enumerated" and r.stats.enumerated_inputs == 4096
    assert len(r.partitions) == 2 and r.complete and r.stats.solver_calls == 0
    assert r.stats.runs <= 2 + 2 + 1  # the first run, one a path, one replay each
    every_input_classified(r, step, ["x", "y"], [range(0, 64), range(0, 64)])


def test_the_path_budget_ends_the_pass_and_the_result_says_truncated():
    room = Room(5)
    state, action = room.bounds()
    r = symseed.partition(room.step, state=state, action=action, max_paths=5)
    assert r.truncated and not r.complete and len(r.partitions) == 5


# --------------------------------------------------------------------------- random programs


@st.composite
def programs(draw):
    """A nest of branches over two small integer inputs: comparisons of linear terms, a table
    read at a computed index (a multi-way decision), an integer division that may divide by
    zero (a raising path), and leaves that return a constant (what a path returns)."""
    def node(depth):
        kind = draw(st.sampled_from(["leaf", "cmp", "cmp", "table", "div"] if depth else ["leaf"]))
        if kind == "leaf":
            return ("leaf", draw(st.integers(-3, 3)))
        if kind == "table":
            return ("table", draw(st.lists(st.integers(0, 2), min_size=3, max_size=3)),
                    node(depth - 1), node(depth - 1))
        if kind == "div":
            return ("div", draw(st.integers(-2, 2)), node(depth - 1), node(depth - 1))
        return ("cmp", draw(st.integers(-3, 3)), draw(st.integers(-3, 3)),
                draw(st.sampled_from(["<", "<=", "==", "!="])), draw(st.integers(-6, 6)),
                node(depth - 1), node(depth - 1))
    return node(3)


def run_program(prog, x, y):
    kind = prog[0]
    if kind == "leaf":
        return prog[1]
    if kind == "table":
        cell = prog[1][(x + 2 * y) % 3]
        return run_program(prog[2] if cell == 1 else prog[3], x, y)
    if kind == "div":
        q = 12 // (x + prog[1])
        return run_program(prog[2] if q > 2 else prog[3], x, y)
    _, a, b, op, c, yes, no = prog
    v = a * x + b * y
    holds = {"<": v < c, "<=": v <= c, "==": v == c, "!=": v != c}[op]
    return run_program(yes if holds else no, x, y)


@settings(max_examples=40, deadline=None)
@given(programs())
def test_random_integer_programs_enumerated_match_the_symbolic_mode(prog):
    def step(x, y):
        return run_program(prog, x, y)

    state = {"x": range(-3, 4), "y": range(-2, 3)}
    sym = symseed.partition(step, state=state, mode="symbolic")
    enum = symseed.partition(step, state=state, mode="enumerate")
    assert enum.stats.mode == "enumerated" and enum.complete and sym.complete
    assert same_partitions(sym, enum)
    every_input_classified(enum, step, ["x", "y"], [range(-3, 4), range(-2, 3)])


# --------------------------------------------------------------------------- the choice


def test_auto_enumerates_integer_boxes_within_the_limits_only():
    ints = [Var("x", "int", 0, 63), Var("y", "int", 0, 63)]
    assert enumeration.why_not(ints, 1) is None and enumeration.box_size(ints) == MAX_BOX
    assert "real" in enumeration.why_not([*ints, Var("r", "real", 0.0, 1.0)], 1)
    assert "points" in enumeration.why_not([Var("x", "int", 0, MAX_BOX)], 1)
    assert "inputs" in enumeration.why_not(ints, MAX_INPUTS // MAX_BOX + 1)

    def step(x, r):
        return 1 if x + r > 2 else 0

    mixed = symseed.partition(step, state={"x": range(0, 4), "r": (0.0, 1.0)})
    assert mixed.stats.mode == "symbolic" and mixed.stats.enumerated_inputs == 0
    wide = symseed.partition(lambda x: 1 if x > 4000 else 0, state={"x": range(0, MAX_BOX + 1)})
    assert wide.stats.mode == "symbolic" and len(wide.partitions) == 2


def test_the_mode_can_be_forced_either_way():
    room = Room(4)
    state, action = room.bounds()
    r = symseed.partition(room.step, state=state, action=action, mode="symbolic")
    assert r.stats.mode == "symbolic" and r.stats.enumerated_inputs == 0
    with pytest.raises(UsageError, match="mode 'enumerate' does not apply: a state or action "
                                         "variable is real"):
        symseed.partition(lambda r: r > 0.5, state={"r": (0.0, 1.0)}, mode="enumerate")
    with pytest.raises(UsageError, match="mode must be one of auto, enumerate, symbolic"):
        symseed.partition(room.step, state=state, action=action, mode="fast")


def test_the_summary_and_the_json_say_which_mode_ran(tmp_path, capsys):
    out = tmp_path / "fl.json"
    code = main(["partition", "--env", "CliffWalking-v1", "--state-attr", "s", "--json", str(out)])
    text = " ".join(capsys.readouterr().out.split())  # (the console wraps the line)
    assert code == 0 and "enumerated 192 inputs (every path an input takes)" in text
    stats = json.loads(out.read_text())["stats"]
    assert stats["mode"] == "enumerated" and stats["enumerated_inputs"] == 192
    back = Partitioning.read(out)
    assert back.stats.mode == "enumerated" and back.stats.enumerated_inputs == 192
    code = main(["partition", "--env", "CliffWalking-v1", "--state-attr", "s", "--mode",
                 "symbolic", "--json", str(out)])
    assert code == 0 and "enumerated" not in capsys.readouterr().out
    assert json.loads(out.read_text())["stats"]["mode"] == "symbolic"


def test_auto_leaves_a_box_to_the_strategies_when_its_runs_stop_finding_paths():
    """Float arithmetic on the integers: the grid cannot evaluate the condition, so no point is
    placed and every run of the pass would find a known path; "auto" ends the pass after a
    batch, "enumerate" runs every point. Both are complete, with the same partitions."""
    def step(x, y):
        if x * 0.37 + y * 0.11 > 5.0:
            return 1
        return 0

    state = {"x": range(0, 64), "y": range(0, 64)}
    auto = symseed.partition(step, state=state)
    forced = symseed.partition(step, state=state, mode="enumerate")
    assert auto.stats.mode == "symbolic" and auto.stats.runs < 200
    assert forced.stats.mode == "enumerated" and forced.stats.runs > 4096
    assert auto.complete and forced.complete and same_partitions(auto, forced)
    every_input_classified(auto, step, ["x", "y"], [range(0, 64), range(0, 64)])


def test_masks_that_place_nothing_are_tried_at_doubling_distances(monkeypatch):
    """A box whose every path holds one point (Taxi's table): after the first masks place
    nothing, one is computed for the 32nd, 64th, 128th... new path only, and the pass still
    runs every point once."""
    calls = []
    real = enumeration.IntegerGrid.unplaced_mask

    def counted(self, key, lits, placed):
        calls.append(key)
        return real(self, key, lits, placed)

    monkeypatch.setattr(enumeration.IntegerGrid, "unplaced_mask", counted)
    r = symseed.partition(_one_point_a_path, state={"s": range(0, 300)}, mode="enumerate",
                          validate=False)
    # (the explorer's first run, in the middle of the box, is not run again by the pass)
    assert len(r.partitions) == 300 and r.complete and r.stats.runs == 300
    assert len(calls) == enumeration._TRIAL + 4  # the 32nd, 64th, 128th and 256th paths


_TABLE_300 = {s: s * 3 for s in range(300)}


def _one_point_a_path(s):
    return _TABLE_300[s]
