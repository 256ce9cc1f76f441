"""k-step seeds (``symseed seeds --horizon K``, :mod:`symseed.seeding.horizon`): golden sets on a
step known by hand, every plan replayed on the real Gymnasium environments, the seed file's
round trip through its typed reader, and bad input on the command line."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from plan_replay import replay_on_env

from symseed.cli import main
from symseed.errors import FileFormatError, UsageError
from symseed.partitioning import partition, partition_env
from symseed.seeding import SeedSet
from symseed.seeding.horizon import make_horizon_seeds, parse_goal

from horizon_toy import EXPECTED, step as toy_step

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def toy_part():
    return partition(toy_step, state={"x": (0.0, 1.0)}, action={"a": [0, 1]})


@pytest.fixture(scope="module")
def toy_seeds(toy_part):
    return make_horizon_seeds(toy_part, 3, "success", per_piece=8)


def _plan_key(seed) -> tuple[int, ...]:
    return tuple(int(a["a"]) for a in seed.plan)


def _inside(x: float, low: float, high: float, closed: bool) -> bool:
    return low <= x <= high if closed else low <= x < high


# --------------------------------------------------------------------------- golden


def test_toy_pieces_are_the_hand_computed_plans(toy_seeds):
    report = toy_seeds.sampler["horizon"]
    assert report["complete"] and report["unknown"] == [] and report["leaves_bounds"] == []
    for k in (1, 2, 3):
        plans = {_plan_key(s) for s in toy_seeds.seeds if s.k == k}
        assert plans == set(EXPECTED[k]), k
    assert [lv["feasible"] for lv in report["levels"]] == [2, 2, 4]


def test_toy_seeds_lie_in_the_hand_computed_sets(toy_seeds):
    for s in toy_seeds.seeds:
        low, high, closed = EXPECTED[s.k][_plan_key(s)]
        assert _inside(s.state["x"], low, high, closed), (s.k, s.plan, s.state)


def test_a_state_reached_only_through_a_zero_measure_partition_is_seeded(toy_seeds):
    """(0,) from x == 1: the partition a=0, x >= 1 is the single point x = 1 of the box."""
    zero = [s for s in toy_seeds.seeds if s.k == 1 and _plan_key(s) == (0,)]
    assert [s.state["x"] for s in zero] == [1.0]


def test_reward_goal_and_terminated_goal(toy_part):
    by_reward = make_horizon_seeds(toy_part, 2, "reward>0.5", per_piece=0)
    by_term = make_horizon_seeds(toy_part, 2, "terminated", per_piece=0)
    for got in (by_reward, by_term):
        assert {(s.k, _plan_key(s)) for s in got.seeds} == {
            (k, plan) for k in (1, 2) for plan in EXPECTED[k]}
    none = make_horizon_seeds(toy_part, 2, "reward>1.5", per_piece=0)
    assert none.seeds == () and none.sampler["horizon"]["complete"]


def test_same_inputs_and_seed_give_the_same_seed_set(toy_part, toy_seeds):
    again = make_horizon_seeds(toy_part, 3, "success", per_piece=8)
    assert again.to_json() == toy_seeds.to_json()
    other = make_horizon_seeds(toy_part, 3, "success", per_piece=8, seed=1)
    assert other.seeds != toy_seeds.seeds


def _toy_replay(state: float, plan) -> int | None:
    """The step at which the plan first reaches the goal (plain runs of the step)."""
    x = state
    for j, a in enumerate(plan, start=1):
        x, _reward, done = toy_step(x, int(a["a"]))
        if done:
            return j
    return None


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**16), noise=st.sampled_from([0.01, 0.05, 0.3]))
def test_property_every_plan_replays(toy_part, seed, noise):
    got = make_horizon_seeds(toy_part, 3, "success", per_piece=6, noise=noise, seed=seed)
    assert got.seeds
    for s in got.seeds:
        assert _toy_replay(s.state["x"], s.plan) == s.k


# --------------------------------------------------------------------------- real environments


def _env_seeds(env_id: str, horizon: int) -> SeedSet:
    seeds = make_horizon_seeds(partition_env(env_id), horizon, "success", per_piece=3)
    doc = json.loads(json.dumps(seeds.to_json()))
    return SeedSet.from_json(doc)  # what a file holds, through the typed reader


@pytest.mark.parametrize("env_id", ["symseed/SafariCar-v0", "MountainCar-v0"])
def test_plans_replay_on_the_real_environment(env_id):
    seeds = _env_seeds(env_id, 2)
    assert {s.k for s in seeds.seeds} == {1, 2}
    replay_on_env(env_id, seeds)


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["symseed/SafariCar-v0", "MountainCar-v0"])
def test_plans_replay_on_the_real_environment_to_depth_5(env_id):
    seeds = _env_seeds(env_id, 5)
    assert {s.k for s in seeds.seeds} == {1, 2, 3, 4, 5}
    replay_on_env(env_id, seeds)


#: the cells (row, col) of Office World 2 and 3 from which the far office (26, 26) is reached
#: holding coffee and mail in exactly k moves, at least (a move into a wall stays: every cell
#: of a depth is in the deeper ones too); k = 4 and 5 leave the corner room by its only door,
#: (25, 24)
OFFICE_CELLS = {
    1: {(25, 26), (26, 25), (26, 26)},
    2: {(24, 26), (25, 25), (26, 24)},
    3: {(24, 25), (25, 24)},
    4: {(24, 24), (25, 23)},
    5: {(24, 23), (25, 22), (26, 23)},
}


@pytest.mark.parametrize("name", ["officeworld2", "officeworld3"])
def test_committed_office_world_files_are_the_exact_sets_and_every_plan_replays(name):
    """docs/results/beyond-officeworld's k <= 5 files (symseed seeds --env
    symseed/OfficeWorld{2,3}-v0 --horizon 5): complete, and at each depth the cells within k
    moves of the office, holding both; every plan replays on the deterministic step."""
    seeds = SeedSet.load(REPO / f"docs/results/beyond-officeworld/{name}_k5_seeds.json")
    report = seeds.sampler["horizon"]
    assert report["complete"] and report["unknown"] == [] and report["leaves_bounds"] == []
    for k in range(1, 6):
        states = {tuple(s.state.values()) for s in seeds.seeds if s.k == k}
        want = set().union(*(OFFICE_CELLS[j] for j in range(1, k + 1)))
        assert states == {(r, c, 1, 1) for r, c in want}, k
    env_id = {"officeworld2": "symseed/OfficeWorld2-v0", "officeworld3": "symseed/OfficeWorld3-v0"}
    replay_on_env(env_id[name], seeds, slip=0.0)


@pytest.mark.slow
def test_office_world_k_step_sets_are_complete_and_match_the_committed_file():
    """Computed again to depth 3 (about 30 s of CPU): no piece unknown, no partition leaving the
    bounds (both needed the integer enclosures of // and % and the integer re-check of branch
    and prune), the same seeds as the committed file's k <= 3."""
    seeds = make_horizon_seeds(partition_env("symseed/OfficeWorld2-v0"), 3, "success",
                               per_piece=20)
    report = seeds.sampler["horizon"]
    assert report["complete"] and report["unknown"] == [] and report["leaves_bounds"] == []
    committed = SeedSet.load(REPO / "docs/results/beyond-officeworld/officeworld2_k5_seeds.json")
    key = lambda s: (s.k, tuple(s.state.values()), tuple(s.path or ()))  # noqa: E731
    assert sorted(map(key, seeds.seeds)) == sorted(key(s) for s in committed.seeds if s.k <= 3)


# --------------------------------------------------------------------------- the file


def test_round_trip_keeps_k_plan_and_path(toy_seeds):
    doc = json.loads(json.dumps(toy_seeds.to_json()))
    back = SeedSet.from_json(doc)
    assert back.seeds == toy_seeds.seeds
    assert back.to_json() == doc
    assert all(s.k == len(s.plan) == len(s.path) and s.path[0] == s.partition
               for s in back.seeds)


def _broken(toy_seeds, edit):
    doc = copy.deepcopy(toy_seeds.to_json())
    target = next(s for s in doc["seeds"] if s["k"] == 2)
    edit(target)
    return doc


@pytest.mark.parametrize(("edit", "says"), [
    (lambda s: s.update(k=1001), "k must be at most 1000"),
    (lambda s: s.update(k=6, plan=s["plan"] * 3, path=s["path"] * 3),
     "must be a k-step seed with k <= 3"),
    (lambda s: s.update(k=0), "must be an integer >= 1"),
    (lambda s: s["plan"].pop(), "plan has 1 entries, but k is 2"),
    (lambda s: s["path"].pop(), "path has 1 entries, but k is 2"),
    (lambda s: s.pop("plan"), "has k, path but no 'plan'"),
    (lambda s: s["path"].__setitem__(0, (s["partition"] + 1) % 4), "must be the seed's partition"),
    (lambda s: s["path"].__setitem__(1, 999), "names no partition"),
    (lambda s: s["plan"][1].update(a=1 - s["plan"][1]["a"]), "must be the action"),
    (lambda s: [s.pop(n) for n in ("k", "plan", "path")], "is 'solved' only on a k-step seed"),
])
def test_reader_refuses_a_bad_plan(toy_seeds, edit, says):
    doc = _broken(toy_seeds, lambda s: (s.update(origin="solved"), edit(s)))
    with pytest.raises(FileFormatError) as e:
        SeedSet.from_json(doc, "f.json")
    assert says in str(e.value), str(e.value)


@pytest.mark.parametrize(("edit", "says"), [
    (lambda h: h.update(horizon=6), "sampler.horizon.horizon must be at most 5"),
    (lambda h: h.update(horizon=2), "must be a k-step seed with k <= 2"),
    (lambda h: h.update(goal="win"), "sampler.horizon.goal is not valid (unknown goal 'win'"),
    (lambda h: h["unknown"].append({"k": 1, "path": [0], "plan": [{"a": 0}], "reason": "r"}),
     "cannot be true with unknown pieces"),
    (lambda h: h.update(leaves_bounds=[0], complete=True), "cannot be true with unknown"),
    (lambda h: h.update(complete=False) or h["unknown"].append(
        {"k": 2, "path": [0], "plan": [{"a": 0}], "reason": "r"}), "one path entry and plan"),
    (lambda h: h.pop("levels"), "sampler.horizon.levels is missing"),
])
def test_reader_refuses_a_bad_horizon_report(toy_seeds, edit, says):
    doc = copy.deepcopy(toy_seeds.to_json())
    edit(doc["sampler"]["horizon"])
    with pytest.raises(FileFormatError) as e:
        SeedSet.from_json(doc, "f.json")
    assert says in str(e.value), str(e.value)


def test_a_k_step_seed_file_validates_against_the_schema(toy_seeds):
    from jsonschema import Draft202012Validator
    from referencing import Registry, Resource

    schemas = [json.loads((REPO / "docs" / "schemas" / f"{n}.schema.json").read_text())
               for n in ("partitioning", "seeds")]
    registry = Registry().with_resources([(s["$id"], Resource.from_contents(s)) for s in schemas])
    validator = Draft202012Validator(schemas[1], registry=registry)
    doc = json.loads(json.dumps(toy_seeds.to_json()))
    assert [e.message for e in validator.iter_errors(doc)] == []
    doc["seeds"][0].pop("plan")
    assert validator.iter_errors(doc) and not validator.is_valid(doc)


# --------------------------------------------------------------------------- the command line


def _toy_argv(tmp_path: Path, *extra: str) -> list[str]:
    return ["seeds", "tests/seeding/horizon_toy.py:step", "--state", "x=0:1", "--action",
            "a=0,1", "--json", str(tmp_path / "k.json"), *extra]


def test_cli_writes_a_k_step_seed_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    assert main(_toy_argv(tmp_path, "--horizon", "3", "--k", "4")) == 0
    out = capsys.readouterr().out
    assert "k=3: " in out and "0 unknown" in out
    seeds = SeedSet.load(tmp_path / "k.json")
    assert {s.k for s in seeds.seeds} == {1, 2, 3}
    for s in seeds.seeds:
        assert _toy_replay(s.state["x"], s.plan) == s.k


def test_cli_from_a_saved_partitioning(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    part = tmp_path / "part.json"
    assert main(["partition", *_toy_argv(tmp_path)[1:-2], "--json", str(part), "--quiet"]) == 0
    assert main(["seeds", "tests/seeding/horizon_toy.py:step", "--from", str(part),
                 "--horizon", "2", "--json", str(tmp_path / "k.json"), "--quiet"]) == 0
    seeds = SeedSet.load(tmp_path / "k.json")
    assert {(s.k, _plan_key(s)) for s in seeds.seeds} == {
        (k, plan) for k in (1, 2) for plan in EXPECTED[k]}


@pytest.mark.parametrize(("extra", "says"), [
    (["--horizon", "0"], "the horizon must be a whole number from 1 to 5"),
    (["--horizon", "-3"], "the horizon must be a whole number from 1 to 5"),
    (["--horizon", "6"], "the horizon must be a whole number from 1 to 5"),
    (["--horizon", "2", "--goal", "win"], "unknown goal 'win'"),
    (["--horizon", "2", "--goal", "reward>inf"], "unknown goal 'reward>inf'"),
    (["--goal", "success"], "--goal goes with --horizon K"),
    (["--horizon", "2", "--method", "walk"], "drop --method walk"),
])
def test_cli_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, monkeypatch,
                                                         extra, says):
    monkeypatch.chdir(REPO)
    assert main(_toy_argv(tmp_path, *extra)) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "k.json").exists()


def test_pieces_neither_replayed_nor_refuted_are_listed_unknown_and_exit_1(
        tmp_path, capsys, monkeypatch):
    """With no plan allowed to replay, nothing is feasible: every piece branch and prune cannot
    refute is listed under unknown (and extended), none dropped; the command exits 1."""
    from symseed.seeding import horizon

    monkeypatch.setattr(horizon.Search, "replays", lambda self, state, piece: False)
    monkeypatch.chdir(REPO)
    assert main(_toy_argv(tmp_path, "--horizon", "2", "--quiet")) == 1
    assert "incomplete k-step sets: 4 pieces unknown" in capsys.readouterr().err
    report = SeedSet.load(tmp_path / "k.json").sampler["horizon"]
    assert not report["complete"]
    listed = {(u["k"], tuple(a["a"] for a in u["plan"])) for u in report["unknown"]}
    assert listed == {(k, plan) for k in (1, 2) for plan in EXPECTED[k]}
    assert [lv["unknown"] for lv in report["levels"]] == [2, 2]


def test_a_step_given_as_a_python_function_needs_no_import():
    def local_step(x, a):  # not importable by name: run as the partitioning holds it
        return toy_step(x, a)

    part = partition(local_step, state={"x": (0.0, 1.0)}, action={"a": [0, 1]})
    got = make_horizon_seeds(part, 2, per_piece=0)
    assert {(s.k, _plan_key(s)) for s in got.seeds} == {
        (k, plan) for k in (1, 2) for plan in EXPECTED[k]}


def _drifting_step(x, a):
    import random

    return x + 0.01 * random.random(), 1.0, a == 1  # no branch on the draw, but it moves x


def test_random_draws_and_continuous_actions_are_refused():
    with pytest.raises(UsageError, match="deterministic step"):
        make_horizon_seeds(partition_env("FrozenLake-v1", state_attr="s"), 1)
    part = partition(_drifting_step, state={"x": (0.0, 1.0)}, action={"a": [0, 1]})
    assert part.draws and len(part.partitions) == 2
    with pytest.raises(UsageError, match="next state or goal depends on a random draw"):
        make_horizon_seeds(part, 1)
    with pytest.raises(UsageError, match="enumerated"):
        make_horizon_seeds(partition(toy_step, state={"x": (0.0, 1.0)},
                                     action={"a": (0.0, 1.0)}), 1)
    with pytest.raises(UsageError, match="unknown goal"):
        parse_goal("reward<3")
