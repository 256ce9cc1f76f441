"""Paths on which the step raises are partitions marked ``raises`` (issue 18, part 1).

Golden values are derived from the source of examples/raising.py by hand; every raising witness
is run concretely through the plain code and must raise what its partition says; every input of
the finite boxes is enumerated to check that a run raises exactly when its partition says so.
Engine signals and symseed's own errors are never raising paths.
"""

from __future__ import annotations

import functools
import importlib
import itertools
import math
import random
import sys

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import symseed
from symseed.engine.raises import Raised, display_path, target_raise
from symseed.errors import FileFormatError, NondeterminismError, UnsupportedConstruct, UsageError

from symseed_testkit import (
    REPO,
    check_schema,
    check_witnesses,
    ending,
    line_of,
    module_from_source,
    partition_ending,
)

SOURCE = (REPO / "examples" / "raising.py").read_text()
SETTINGS = dict(deadline=None, derandomize=True, database=None)


@pytest.fixture(autouse=True)
def _repo_root(monkeypatch):
    monkeypatch.chdir(REPO)  # the raise's file is shown relative to the working directory
    monkeypatch.syspath_prepend(str(REPO))


def example():
    return importlib.import_module("examples.raising")


def how(end: tuple[str, object]) -> tuple[str, object]:
    """An ending without what was returned (inputs on one path return different values)."""
    return end if end[0] == "raises" else ("returns", None)


def raises_concretely(fn, args) -> str | None:
    """The type name of what the plain ``fn(*args)`` raises, None when it returns."""
    kind, what = ending(fn, args)
    return what if kind == "raises" else None


def check_raising(r, fn) -> None:
    """Every witness ends as its partition says (raising ones really raise), the JSON is
    valid and reads back to the same document."""
    check_witnesses(r, fn)
    j = r.to_json()
    check_schema(j)
    back = symseed.Partitioning.from_json(j)
    assert back.to_json() == j
    assert [p.raises for p in back.partitions] == [p.raises for p in r.partitions]


# --------------------------------------------------------------------------- a map edge


def grid_partitioning():
    return symseed.partition(example().grid_step, state={"x": range(0, 5), "y": range(0, 5)},
                             action={"a": [0, 1, 2, 3]})


def test_map_edge_index_error_golden():
    """Down (a=0) from row 4 reads ROW_COST[5] before any column: one path; right (a=1) from
    column 4 reads COL_COST[5] after pinning the row (5 rows): five paths. Up and left stop at
    the near walls and never raise."""
    r = grid_partitioning()
    assert r.complete
    line = line_of(SOURCE, "cost = ROW_COST[nx] + COL_COST[ny]")
    want = Raised("IndexError", "tuple index out of range", "examples/raising.py", line)
    assert {p.raises for p in r.raising} == {want}
    assert sorted((p.action["a"], p.witness["x"], p.witness["y"]) for p in r.raising) == (
        [(0, 4, 0)] + [(1, x, 4) for x in range(5)])
    down = next(p for p in r.raising if p.action["a"] == 0)
    assert down.condition == "x + 1 >= 0 && y >= 0 && x + 1 == 5"
    # every other path pins the new cell, 4 x 5 of them per action; up and left add one path
    # each for the near wall (decided before any cell is read)
    assert len(r.partitions) == 4 * 20 + 2 + 6
    check_raising(r, example().grid_step)


def test_map_edge_every_input_raises_exactly_when_its_partition_says():
    r = grid_partitioning()
    c = r.classifier()
    fn = example().grid_step
    for x, y, a in itertools.product(range(5), range(5), range(4)):
        p = c.classify({"x": x, "y": y}, {"a": a})
        assert isinstance(p, symseed.Partition), (x, y, a)
        assert how(ending(fn, (x, y, a))) == how(partition_ending(p)), (x, y, a, p.id)


# --------------------------------------------------------------------------- a thin slice


def test_zero_division_on_a_thin_slice_golden():
    fn = example().thin_slice
    r = symseed.partition(fn, state={"x": (0.0, 1.0), "y": (0.0, 1.0)})
    assert r.complete and len(r.partitions) == 2
    (bad,) = r.raising
    assert bad.condition == "x - y == 0" and bad.witness["x"] == bad.witness["y"]
    assert bad.raises == Raised("ZeroDivisionError", "float division by zero",
                                "examples/raising.py", line_of(SOURCE, "return 1.0 / (x - y)"))
    with pytest.raises(ZeroDivisionError):
        fn(bad.witness["x"], bad.witness["y"])
    check_raising(r, fn)


@settings(max_examples=60, **SETTINGS)
@given(x=st.floats(0.0, 1.0), y=st.floats(0.0, 1.0))
def test_thin_slice_points_classify_by_how_they_end(x, y):
    r = _thin_slice()
    for point in ({"x": x, "y": y}, {"x": x, "y": x}):  # the diagonal, which sampling misses
        p = r.classifier().classify(point)
        assert how(ending(example().thin_slice, tuple(point.values()))) == how(partition_ending(p))


@functools.cache
def _thin_slice():
    return symseed.partition(example().thin_slice, state={"x": (0.0, 1.0), "y": (0.0, 1.0)})


# --------------------------------------------------------------------------- an assert


def checked_partitioning():
    return symseed.partition(example().checked_step, state={"p": (-1.0, 1.0), "v": (-0.07, 0.07)},
                             action={"a": [0, 1, 2]})


def test_assert_in_the_step_golden():
    """Braking (a=0) below -0.06 and accelerating (a=2) above 0.06 break the limit; the
    others keep it (abs decides the sign first: two paths per action that keeps it)."""
    r = checked_partitioning()
    assert r.complete and len(r.partitions) == 8
    line = line_of(SOURCE, "assert abs(v) <= SPEED_LIMIT")
    want = Raised("AssertionError", "speed over the limit", "examples/raising.py", line)
    assert [(p.action["a"], p.raises) for p in r.raising] == [(0, want), (2, want)]
    brake = r.raising[0]
    assert brake.condition == "v - 0.01 < 0 && -(v - 0.01) > 0.07"
    assert brake.witness["v"] - 0.01 < -0.07
    check_raising(r, example().checked_step)


@settings(max_examples=80, **SETTINGS)
@given(v=st.floats(-0.07, 0.07), a=st.sampled_from([0, 1, 2]))
def test_assert_points_classify_by_how_they_end(v, a):
    r = _checked()
    p = r.classifier().classify({"p": 0.5, "v": v}, {"a": a})
    assert how(ending(example().checked_step, (0.5, v, a))) == how(partition_ending(p))


@functools.cache
def _checked():
    return checked_partitioning()


# --------------------------------------------------------------------------- a property


@settings(max_examples=25, **SETTINGS)
@given(n=st.integers(1, 6), high=st.integers(0, 8), offsets=st.sets(st.integers(-8, 8), min_size=1,
                                                                     max_size=3))
def test_table_lookups_raise_exactly_off_the_table(n, high, offsets):
    """``TABLE[x + d]`` for a table of ``n`` entries: every input raises exactly when its
    partition says so, and the raising partitions are the out-of-range indices met."""
    table = tuple(range(10, 10 + n))

    def step(x, d):
        return table[x + d]

    r = symseed.partition(step, state={"x": range(0, high + 1)}, action={"d": sorted(offsets)})
    assert r.complete
    c = r.classifier()
    for x, d in itertools.product(range(high + 1), offsets):
        assert how(ending(step, (x, d))) == how(partition_ending(c.classify({"x": x}, {"d": d})))
    off = {(d, x + d) for x, d in itertools.product(range(high + 1), offsets)
           if not -n <= x + d < n}
    assert {(p.action["d"], p.witness["x"] + p.action["d"]) for p in r.raising} == off
    check_witnesses(r, step)


# --------------------------------------------------------------------------- Gymnasium


def edge_grid():
    return symseed.partition_env("examples.raising:EdgeGrid-v0", state_attr="current_state")


def edge_grid_step(row: int, col: int, a: int):
    env = example().EdgeGrid()
    env.reset(seed=0)
    env.current_state = np.array([row, col], dtype=np.int32)
    return env.step(a)


def test_gymnasium_style_env_whose_box_overhangs_its_map():
    """Box(0, 4) over a 4 x 4 map: the states in row or column 4 that no move brings back onto
    the map raise IndexError at the treasure lookup; every input ends as its partition says."""
    r = edge_grid()
    assert r.complete
    line = line_of(SOURCE, "treasure = SEA[self.current_state[0], self.current_state[1]]")
    assert {p.raises for p in r.raising} == {
        Raised("IndexError", p.raises.message, "examples/raising.py", line) for p in r.raising}
    c = r.classifier()
    raising = set()
    for row, col, a in itertools.product(range(5), range(5), range(4)):
        p = c.classify({"current_state[0]": row, "current_state[1]": col}, {"a": a})
        assert isinstance(p, symseed.Partition), (row, col, a)
        plain = raises_concretely(edge_grid_step, (row, col, a))
        assert plain == (p.raises.type if p.raises else None), (row, col, a, p.id)
        if plain is not None:
            raising.add((row, col, a))
    # by hand: off the map and not moved back (up from row 4, left from column 4 move back)
    assert raising == {(row, col, a) for row, col, a in itertools.product(range(5), range(5), range(4))
                       if (row == 4 or col == 4) and not _moves_back(row, col, a)}
    for p in r.raising:  # each raising witness raises when the step is run at it
        with pytest.raises(IndexError):
            edge_grid_step(p.witness["current_state[0]"], p.witness["current_state[1]"],
                           p.action["a"])


def _moves_back(row: int, col: int, a: int) -> bool:
    dr, dc = ((-1, 0), (1, 0), (0, -1), (0, 1))[a]
    r2, c2 = row + dr, col + dc
    return 0 <= r2 < 4 and 0 <= c2 < 4 and example().SEA[r2, c2] != example().WALL


def test_frozen_lake_one_state_past_its_table_raises_key_error():
    r = symseed.partition_env("FrozenLake-v1", state_attr="s", state={"s": range(0, 17)})
    assert r.complete and len(r.partitions) == 152 + 4  # the 152 of tests/reach plus s == 16
    assert [(p.action["a"], p.condition) for p in r.raising] == [(a, "s == 16") for a in range(4)]
    for p in r.raising:
        assert p.raises.type == "KeyError"
        assert p.raises.file == "gymnasium/envs/toy_text/frozen_lake.py"
        env = gym.make("FrozenLake-v1").unwrapped
        env.reset(seed=0)
        env.s = p.witness["s"]
        with pytest.raises(KeyError):
            env.step(p.action["a"])


def test_cartpole_action_outside_its_space_raises_its_own_assert_and_nothing_else_changes():
    base = symseed.partition_env("CartPole-v1")
    r = symseed.partition_env("CartPole-v1", action={"a": [0, 1, 2]})
    (bad,) = r.raising
    assert (bad.action, bad.condition, bad.raises.type) == ({"a": 2}, "true", "AssertionError")
    assert bad.raises.file == "gymnasium/envs/classic_control/cartpole.py"
    same = [p for p in r.partitions if p.raises is None]
    assert [(p.action, p.condition, dict(p.witness)) for p in same] == [
        (p.action, p.condition, dict(p.witness)) for p in base.partitions]


CUSTOM = """\
class OffTheMap(Exception):
    pass


def step(x):
    if x > 3:
        raise OffTheMap(f"cell {x}")
    return x
"""


def test_an_exception_class_of_the_targets_own(tmp_path):
    """Its name is its ``__qualname__`` (the file says whose); formatting the integer into the
    message fixes its value, a decision like any other: one raising path per cell."""
    mod = module_from_source(tmp_path, CUSTOM, "custom_raise")
    r = symseed.partition(mod.step, state={"x": range(0, 6)})
    assert r.complete
    line = line_of(CUSTOM, "raise OffTheMap")
    assert [p.raises for p in r.raising] == [Raised("OffTheMap", f"cell {x}", mod.__file__, line)
                                             for x in (4, 5)]
    check_raising(r, mod.step)


# --------------------------------------------------------------------------- what does not count


def test_exceptions_the_step_catches_itself_are_not_raising_paths():
    def forgiving(x):
        try:
            return [1, 2][x]
        except IndexError:
            return -1
    r = symseed.partition(forgiving, state={"x": range(0, 4)})
    assert r.complete and not r.raising and sorted(p.returns for p in r.partitions) == [-1, -1, 1, 2]


def test_engine_signals_are_never_raising_paths():
    def loops(x):
        try:
            while x > 0:
                x = x - 1
        except Exception:  # cannot catch the engine's path cut
            return "caught"
        return x

    r = symseed.partition(loops, state={"x": (0.0, 10.0)}, max_depth=3)
    assert not r.raising and r.unknown and all("path cut" in u.reason for u in r.unknown)

    def hashes(x):
        try:
            return {x: 1}
        except Exception:  # cannot catch the engine's refusal either
            return None
    with pytest.raises(UnsupportedConstruct):
        symseed.partition(hashes, state={"x": (0.0, 1.0)})


def _raised_in(filename: str) -> BaseException:
    """An exception raised by code that claims to live in ``filename``, caught by code that
    claims to live in symseed's engine (as a concolic run catches the step's)."""
    engine_file = str(REPO / "src" / "symseed" / "engine" / "concolic.py")
    ns: dict = {}
    exec(compile("def catch(f):\n    try:\n        f()\n    except Exception as e:\n"
                 "        return e\n", engine_file, "exec"), ns)
    exec(compile("def raising():\n    raise KeyError('k')\n", filename, "exec"), ns)
    return ns["catch"](ns["raising"])


def test_symseeds_own_frames_are_not_the_targets():
    assert target_raise(_raised_in(str(REPO / "src" / "symseed" / "engine" / "proxy.py"))) is None
    env_file = REPO / "src" / "symseed" / "envs" / "safari_car.py"
    got = target_raise(_raised_in(str(env_file)))  # symseed's own environments are targets
    assert got == Raised("KeyError", "'k'", "symseed/envs/safari_car.py", 2)  # its module path
    assert target_raise(UsageError("symseed's own error")) is None


def test_a_raise_in_the_standard_library_points_at_the_targets_line():
    def picks(x):
        return random.choice([])  # raises IndexError inside random.py

    try:
        picks(0)
    except IndexError as e:
        got = target_raise(e)
    assert got is not None and got.type == "IndexError"
    assert (got.file, got.line) == (display_path(__file__), picks.__code__.co_firstlineno + 1)


def test_display_path_is_relative_to_the_working_directory_or_sys_path():
    assert display_path(str(REPO / "examples" / "raising.py")) == "examples/raising.py"
    assert display_path(gym.__file__) == "gymnasium/__init__.py"
    assert display_path("<string>") == "<string>"
    assert display_path(math.__file__ if hasattr(math, "__file__") else sys.executable)


def test_display_path_names_installed_modules_by_module_path_when_the_venv_is_in_the_cwd(
        tmp_path, monkeypatch):
    """In a clean clone the virtual environment is inside the working directory: a frame of
    Gymnasium's read '.venv/lib/python3.11/site-packages/gymnasium/...'."""
    site = tmp_path / "proj" / ".venv" / "lib" / "site-packages"
    (site / "pkg").mkdir(parents=True)
    (tmp_path / "proj" / "examples").mkdir()
    monkeypatch.chdir(tmp_path / "proj")
    monkeypatch.setattr(sys, "path", [str(tmp_path), "", str(tmp_path / "proj"), str(site)])
    assert display_path(str(site / "pkg" / "mod.py")) == "pkg/mod.py"
    assert display_path(str(tmp_path / "proj" / "examples" / "env.py")) == "examples/env.py"
    assert display_path("/elsewhere/env.py") == "/elsewhere/env.py"


def test_a_step_that_raises_only_sometimes_on_the_same_path_is_not_deterministic():
    calls = [0]

    def flaky(x):
        calls[0] += 1
        if calls[0] % 2:
            raise RuntimeError("odd call")
        return x

    with pytest.raises(NondeterminismError, match=r"replaying the witness \(x=0.5\) returned "
                                                  "where the run that found it raised RuntimeError"):
        symseed.partition(flaky, state={"x": (0.0, 1.0)})


# --------------------------------------------------------------------------- the JSON reader


def _raising_doc():
    return grid_partitioning().to_json()


@pytest.mark.parametrize("mutate,field", [
    (lambda p: p["raises"].pop("line"), "partitions[{i}].raises.line"),
    (lambda p: p["raises"].update(line=0), "partitions[{i}].raises.line"),
    (lambda p: p["raises"].update(type=""), "partitions[{i}].raises.type"),
    (lambda p: p["raises"].update(message=3), "partitions[{i}].raises.message"),
    (lambda p: p.update(raises="IndexError"), "partitions[{i}].raises"),
    (lambda p: p.update(returns=[1, 0, -2.0]), "partitions[{i}].returns"),
], ids=["no line", "line 0", "empty type", "message not text", "not an object", "returns"])
def test_the_reader_refuses_a_malformed_raise_naming_the_field(mutate, field):
    doc = _raising_doc()
    i = next(k for k, p in enumerate(doc["partitions"]) if "raises" in p)
    mutate(doc["partitions"][i])
    with pytest.raises(FileFormatError) as e:
        symseed.Partitioning.from_json(doc, "f.json")
    assert e.value.field == field.format(i=i)


def test_a_file_whose_raising_partition_returns_on_replay_is_not_of_this_code():
    doc = _raising_doc()
    i = next(k for k, p in enumerate(doc["partitions"]) if "raises" not in p)
    doc["partitions"][i]["raises"] = {"type": "IndexError", "message": "", "file": "f.py", "line": 1}
    doc["partitions"][i]["returns"] = None
    doc["target"] = "examples/raising.py:grid_step"
    part = symseed.Partitioning.from_json(doc)
    with pytest.raises(UsageError, match=rf"partition {i} .* raises IndexError at f.py:1, but its "
                                         "witness replayed returns"):
        part.classifier(load_target=True)
