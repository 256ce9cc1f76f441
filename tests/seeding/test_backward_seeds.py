"""Deep k-step seeds (``symseed seeds --horizon K --backward``, :mod:`symseed.seeding.backward`):
labels on a step known by hand, the labels' lower bound on the steps still needed, every plan
replayed on the real Gymnasium environments, determinism, and bad input refused in one line."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from plan_replay import replay_on_env

import symseed
from symseed.cli import main
from symseed.errors import UsageError
from symseed.partitioning import partition, partition_env
from symseed.seeding import SeedSet
from symseed.seeding.backward import Grid, abstraction, labels, make_backward_seeds, make_grid
from symseed.seeding.goals import parse_goal
from symseed.seeding.horizon import Step, _step_target

from horizon_toy import step as toy_step

REPO = Path(__file__).resolve().parents[2]
SAFARI = "symseed/SafariCar-v0"


@pytest.fixture(scope="module")
def toy_part():
    return partition(toy_step, state={"x": (0.0, 1.0)}, action={"a": [0, 1]})


def _labels(part: Any, cells: int, horizon: int) -> tuple[Grid, np.ndarray]:
    goal = parse_goal("success")
    step = Step(part, _step_target(part))
    transitions = [step.symbolic(p, goal) for p in part.partitions if p.raises is None]
    grid = make_grid(part, cells)
    return grid, labels(abstraction(transitions, grid), horizon)


def _label_at(grid: Grid, label: np.ndarray, values: tuple[float, ...]) -> int:
    idx = grid.index(values)
    assert idx is not None, values
    return int(label[grid.flat(idx)])


def _toy_steps(x: float) -> int:
    """The fewest steps from ``x`` to the toy's goal (x reaching 1): action 1 adds 0.25."""
    return 1 if x >= 0.75 else math.ceil((1.0 - x) / 0.25 - 1e-12) if x > 0 else 4


# --------------------------------------------------------------------------- the labels


def test_toy_labels_are_the_cells_that_images_meet(toy_part):
    """Five cells of width 0.2, action 1 adding 0.25: a cell's image meets two cells, and its
    label is one more than the least of theirs (by hand: [0, .2] -> [.25, .45] meets cells 1
    and 2, ...); cell 3 holds 0.75 .. 0.8, one step from the goal."""
    grid, label = _labels(toy_part, 5, 10)
    assert label.tolist() == [3, 2, 2, 1, 1]
    assert grid.index((0.4,)) == (2,) and grid.index((1.0,)) == (4,)
    assert grid.index((float(np.nextafter(0.4, 0.0)),)) == (1,)


def test_labels_never_exceed_the_steps_a_state_needs(toy_part):
    """The sets are over-approximate: on a grid that does not fit the step a cell's label may be
    below what some of its states need, never above."""
    grid, label = _labels(toy_part, 7, 10)
    xs = np.random.default_rng(0).uniform(0.0, 1.0, 500)
    got = [(_label_at(grid, label, (float(x),)), _toy_steps(float(x))) for x in xs]
    assert all(1 <= d <= need for d, need in got)
    assert any(d < need for d, need in got)  # this grid does not fit: over-approximate


def test_toy_plans_are_the_shortest_and_replay(toy_part):
    seeds = make_backward_seeds(toy_part, 10, cells=8, per_depth=6)
    report = seeds.sampler["horizon"]
    assert report["over_approximate"] and not report["complete"]
    assert sum(report["backward"]["cells_by_label"].values()) == 8
    assert seeds.seeds and {s.k for s in seeds.seeds} == {1, 2, 3, 4}
    for s in seeds.seeds:
        x = s.state["x"]
        assert s.k == _toy_steps(x) and s.origin == "backward"
        for a in s.plan:
            x, _r, done = toy_step(x, a["a"])
        assert done


def test_a_horizon_below_the_labels_drops_deeper_plans(toy_part):
    seeds = make_backward_seeds(toy_part, 2, cells=8, per_depth=6)
    assert {s.k for s in seeds.seeds} == {1, 2}
    _grid, label = _labels(toy_part, 8, 2)
    unlabelled = seeds.sampler["horizon"]["backward"]["unlabelled_cells"]
    assert unlabelled == int((label == 0).sum()) > 0 and label[0] == 0


# --------------------------------------------------------------------------- real environments


def _labels_bound_the_plans(env_id: str, part: Any, seeds: SeedSet, cells: int,
                            horizon: int) -> None:
    """Along every replayed plan, the label of each state's cell is at most the steps the plan
    still takes (the real property of an over-approximation: the labels are lower bounds), and
    it drops by at most one per step."""
    grid, label = _labels(part, cells, horizon)
    env = gym.make(env_id)
    try:
        for s in seeds.seeds:
            env.reset(seed=0)
            state = tuple(s.state[n] for n in seeds.state_names)
            symseed.envs.set_state(env, state)
            ranks = []
            for action in s.plan:
                ranks.append(_label_at(grid, label, tuple(float(x) for x in state)))
                env.step(int(action["a"]))
                state = tuple(env.unwrapped.state)
            assert all(1 <= d <= s.k - j for j, d in enumerate(ranks)), (s.state, ranks)
            assert all(a <= b + 1 for a, b in zip(ranks, ranks[1:])), ranks
    finally:
        env.close()


@pytest.fixture(scope="module")
def safari():
    part = partition_env(SAFARI)
    seeds = make_backward_seeds(part, 60, cells=16, per_depth=2, expansions=512, env_id=SAFARI)
    return part, SeedSet.from_json(json.loads(json.dumps(seeds.to_json())))


def test_safari_plans_replay_on_the_real_environment(safari):
    part, seeds = safari
    assert len(seeds.seeds) >= 4
    assert max(s.k for s in seeds.seeds) > 20  # far deeper than composed conditions go
    assert all(s.k == len(s.plan) == len(s.path) <= 60 for s in seeds.seeds)
    replay_on_env(SAFARI, seeds)
    _labels_bound_the_plans(SAFARI, part, seeds, 16, 60)


def test_safari_report_says_what_is_over_approximate(safari):
    _part, seeds = safari
    report = seeds.sampler["horizon"]
    assert report["over_approximate"] is True and report["complete"] is False
    assert seeds.sampler["method"] == "horizon" and seeds.sampler["replayed"] is True
    b = report["backward"]
    assert b["grid_cells"] == 256 and sum(b["cells_by_label"].values()) + \
        b["unlabelled_cells"] == 256
    assert sum(level["seeds"] for level in report["levels"]) == len(seeds.seeds)
    dropped = b["no_plan"] + b["replay_failures"]
    assert b["samples"] == len(seeds.seeds) + dropped


@pytest.mark.slow
def test_mountain_car_plans_replay_on_the_real_environment():
    part = partition_env("MountainCar-v0")
    seeds = make_backward_seeds(part, 200, cells=16, per_depth=1, env_id="MountainCar-v0")
    assert len(seeds.seeds) >= 4 and max(s.k for s in seeds.seeds) > 20
    replay_on_env("MountainCar-v0", seeds)
    _labels_bound_the_plans("MountainCar-v0", part, seeds, 16, 200)


# --------------------------------------------------------------------------- determinism


def test_same_inputs_same_file_another_seed_other_states(toy_part):
    a = make_backward_seeds(toy_part, 6, cells=8, per_depth=4, seed=3).to_json()
    b = make_backward_seeds(toy_part, 6, cells=8, per_depth=4, seed=3).to_json()
    c = make_backward_seeds(toy_part, 6, cells=8, per_depth=4, seed=4).to_json()
    assert json.dumps(a) == json.dumps(b)
    assert [s["state"] for s in a["seeds"]] != [s["state"] for s in c["seeds"]]


def test_a_past_deadline_stops_cleanly(toy_part):
    seeds = make_backward_seeds(toy_part, 6, cells=8, per_depth=4, deadline=time.monotonic())
    report = seeds.sampler["horizon"]
    assert report["timed_out"] and seeds.seeds == ()
    SeedSet.from_json(seeds.to_json())


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(("kwargs", "says"), [
    ({"horizon": 0}, "from 1 to 1000"),
    ({"horizon": 1001}, "from 1 to 1000"),
    ({"horizon": 3, "cells": 0}, "cells per dimension must be a whole number >= 1"),
    ({"horizon": 3, "cells": 2_000_000}, "more than 1,000,000: give fewer `cells`"),
    ({"horizon": 3, "per_depth": -1}, "states drawn per depth must be a whole number >= 0"),
    ({"horizon": 3, "goal": "win"}, "unknown goal 'win'"),
    ({"horizon": 3, "expansions": 0}, "the states a plan's search expands must be a whole"),
])
def test_bad_arguments_are_refused(toy_part, kwargs, says):
    with pytest.raises(UsageError, match=says):
        make_backward_seeds(toy_part, **kwargs)


def _toy_argv(tmp_path: Path, *extra: str) -> list[str]:
    return ["seeds", "tests/seeding/horizon_toy.py:step", "--state", "x=0:1", "--action",
            "a=0,1", "--json", str(tmp_path / "k.json"), *extra]


def test_cli_writes_a_backward_seed_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    code = main(_toy_argv(tmp_path, "--horizon", "8", "--backward", "--cells", "8",
                          "--per-depth", "3"))
    captured = capsys.readouterr()
    assert code == 1  # over-approximate sets: never complete
    assert captured.err.strip().splitlines() == [
        "symseed: incomplete k-step sets: the labelled sets are over-approximate (every kept "
        "seed's plan replayed)"]
    assert "8 cells" in captured.out and "seeds whose plan replays" in captured.out
    seeds = SeedSet.load(tmp_path / "k.json")
    assert {s.k for s in seeds.seeds} == {1, 2, 3, 4}


@pytest.mark.parametrize(("extra", "says"), [
    (["--horizon", "1001", "--backward"], "from 1 to 1000"),
    (["--horizon", "6"], "the horizon must be a whole number from 1 to 5"),
    (["--backward"], "--backward goes with --horizon K"),
    (["--horizon", "3", "--cells", "8"], "--cells goes with --horizon K --backward"),
    (["--horizon", "3", "--per-depth", "2"], "--per-depth goes with --horizon K --backward"),
    (["--horizon", "3", "--backward", "--cells", "0"], "--cells must be a whole number from 1"),
    (["--horizon", "3", "--backward", "--per-depth", "-1"], "--per-depth must be a whole"),
    (["--horizon", "3", "--backward", "--noise", "0.1"], "drop --noise"),
    (["--horizon", "3", "--backward", "--cells", "1001000"], "--cells must be a whole number"),
])
def test_cli_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, monkeypatch,
                                                         extra, says):
    monkeypatch.chdir(REPO)
    assert main(_toy_argv(tmp_path, *extra)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err
    assert not (tmp_path / "k.json").exists()


def test_cli_timeout_bounds_it(tmp_path, capsys, monkeypatch):
    """Past --timeout the command stops in one line, exit 1, and writes nothing."""
    monkeypatch.chdir(REPO)
    code = main(["seeds", "--env", SAFARI, "--horizon", "200", "--backward", "--cells", "512",
                 "--json", str(tmp_path / "k.json"), "--timeout", "2", "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1, err
    assert err[0].startswith("symseed: stopped at --timeout 2 s while ")
    assert err[0].endswith("; nothing written")
    assert not (tmp_path / "k.json").exists()


def test_a_deadline_cuts_a_plan_search_short(toy_part, monkeypatch):
    """A plan search the deadline stops is no draw (not a state without a plan): the grid is
    built, then the deadline passes (the test says when) and the report says timed_out."""
    from symseed.seeding.backward import Planner

    monkeypatch.setattr(Planner, "past", lambda self: True)
    seeds = make_backward_seeds(toy_part, 6, cells=8, per_depth=4,
                                deadline=time.monotonic() + 3600)
    report = seeds.sampler["horizon"]
    assert report["timed_out"] and not report["complete"]
    assert sum(report["backward"]["cells_by_label"].values()) > 0  # the grid was built
    assert report["backward"]["samples"] == 0 and report["backward"]["no_plan"] == 0
    assert len(seeds) == 0
    SeedSet.from_json(seeds.to_json())
