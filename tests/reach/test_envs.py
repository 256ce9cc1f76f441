"""Environments analysed as they are: third-party styles (state in attributes), Gymnasium's
toy-text environments and slippery Office World (random draws as inputs). Each partitions
completely; every witness (draws included) replays to its partition; uniform samples of the
state, every action and the draws never take an unlisted path."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

import symseed
from symseed.cli import main
from symseed.errors import UsageError

from checks import check_partitioning

TP = "examples.third_party_envs:"

#: (env id, state_attr, env kwargs, partitions, draws): the README's table rows
ENVS = [
    (TP + "TupleGrid-v0", "agent_pos", {}, 144, 0),
    (TP + "ArrayGrid-v0", "_agent_location,_target_location", {}, 32, 0),
    (TP + "TableGrid-v0", "s", {}, 320, 2),
    (TP + "Puck-v0", "pos,vel", {}, 45, 0),
    ("FrozenLake-v1", "s", {}, 152, 1),
    ("CliffWalking-v1", "s", {}, 192, 1),
    ("CliffWalkingSlippery-v1", "s", {}, 576, 1),
    ("symseed/OfficeWorld1-v0", None, {"slip": 0.2}, 516, 2),
]
SLOW_ENVS = [
    ("Taxi-v4", "s", {}, 3000, 1),
    ("symseed/OfficeWorld2-v0", None, {"slip": 0.2}, 507, 2),
    ("symseed/OfficeWorld3-v0", None, {"slip": 0.2}, 546, 2),
]


@pytest.fixture(autouse=True)
def _repo_root(monkeypatch):
    import pathlib

    monkeypatch.chdir(pathlib.Path(__file__).resolve().parents[2])


def _check(env_id, attr, kwargs, count, draws, samples):
    r = symseed.partition_env(env_id, state_attr=attr, env_kwargs=kwargs)
    assert len(r.partitions) == count
    assert len(r.draws) == draws
    check_partitioning(r, samples=samples)
    return r


@pytest.mark.parametrize("env_id,attr,kwargs,count,draws", ENVS, ids=[e[0] for e in ENVS])
def test_env_partitions_completely_as_it_is(env_id, attr, kwargs, count, draws):
    _check(env_id, attr, kwargs, count, draws, samples=40)


@pytest.mark.slow
@pytest.mark.parametrize("env_id,attr,kwargs,count,draws", SLOW_ENVS, ids=[e[0] for e in SLOW_ENVS])
def test_env_partitions_completely_as_it_is_slow(env_id, attr, kwargs, count, draws):
    _check(env_id, attr, kwargs, count, draws, samples=100)


def test_taxi_two_actions():
    """Taxi's step draws through a categorical sample even though every move is certain: one
    draw, which no condition constrains; every (state, action) is one partition."""
    r = symseed.partition_env("Taxi-v4", state_attr="s", action={"a": [0, 4]})
    assert len(r.partitions) == 1000 and len(r.draws) == 1
    assert all(p.condition == f"s == {p.witness['s']}" for p in r.partitions)
    assert all(r.draws[0].name in p.witness for p in r.partitions)
    check_partitioning(r, samples=20)


def test_frozen_lake_conditions_name_the_slip_draw():
    r = symseed.partition_env("FrozenLake-v1", state_attr="s", action={"a": [1]})
    d = r.draws[0].name
    assert d.startswith("draw0_random_utils_L")
    p = next(p for p in r.partitions if p.witness["s"] == 0 and p.returns[0] == 4)  # slip down
    third = "0.33333333333333337"
    # the draw's support decides the last comparison of the sampler (u < 1.0): not a decision
    assert not any("< 1.0" in q.condition for q in r.partitions)
    assert p.condition in (f"s == 0 && {d} >= {third} && {d} < 0.6666666666666667",
                           f"s == 0 && {d} < {third}")
    # the witness's draw value, fed back by the plain gymnasium env, takes the same transition
    env = gym.make("FrozenLake-v1").unwrapped
    env.reset(seed=0)
    env.s = p.witness["s"]

    class Fixed:
        def random(self):
            return p.witness[d]
    env._np_random = Fixed()
    assert env.step(1)[0] == p.returns[0]


def test_state_attr_variables_and_bounds_from_the_observation_space():
    r = symseed.partition_env(TP + "ArrayGrid-v0", state_attr=["_agent_location", "_target_location"],
                              max_paths=1)
    assert [(v.name, v.type, v.low, v.high) for v in r.state] == [
        ("_agent_location[0]", "int", 0, 4), ("_agent_location[1]", "int", 0, 4),
        ("_target_location[0]", "int", 0, 4), ("_target_location[1]", "int", 0, 4)]
    r = symseed.partition_env(TP + "TupleGrid-v0", state_attr="agent_pos", max_paths=1)
    assert [(v.name, v.low, v.high) for v in r.state] == [("agent_pos[0]", 0, 5), ("agent_pos[1]", 0, 5)]


def test_state_attr_errors_name_the_variable(tmp_path, capsys):
    with pytest.raises(UsageError, match=r"no attribute 'nope'.*attributes holding numbers: .*agent_pos"):
        symseed.partition_env(TP + "TupleGrid-v0", state_attr="nope")
    with pytest.raises(UsageError, match=r"'size' of .* has no bounds: the observation space Dict.* "
                                         r"does not describe env.unwrapped.size; give them with "
                                         r"`state` size=LO..HI"):
        symseed.partition_env(TP + "ArrayGrid-v0", state_attr="_agent_location,size")
    # a Tuple space describes one attribute, not two: both are given
    r = symseed.partition_env(TP + "TupleGrid-v0", state_attr="agent_pos,goal",
                              state={"agent_pos[0]": range(0, 6), "agent_pos[1]": range(0, 6),
                                     "goal[0]": range(5, 6), "goal[1]": range(5, 6)})
    assert r.complete and len(r.partitions) == 144
    with pytest.raises(UsageError, match=r"holds integers; give `state` agent_pos\[0\]=LO..HI"):
        symseed.partition_env(TP + "TupleGrid-v0", state_attr="agent_pos", state={"agent_pos[0]": (0.0, 5.0)})
    out = tmp_path / "x.json"
    code = main(["partition", "--env", "Blackjack-v1", "--json", str(out), "--quiet"])
    assert code == 2 and not out.exists()
    assert "--state-attr" in capsys.readouterr().err
    # the toy-text ids have a default: s (symseed.envs.default_state_attrs)
    code = main(["partition", "--env", "FrozenLake-v1", "--action", "a=0", "--json", str(out),
                 "--quiet"])
    assert code == 0 and json.loads(out.read_text())["target"] == "--env FrozenLake-v1 --state-attr s"


def test_cli_state_attr_and_draws_in_json(tmp_path):
    out = tmp_path / "fl.json"
    code = main(["partition", "--env", "FrozenLake-v1", "--state-attr", "s", "--action", "a=0",
                 "--json", str(out), "--quiet"])
    j = json.loads(out.read_text())
    assert code == 0 and len(j["partitions"]) == 38
    assert [d["name"] for d in j["draws"]] == ["draw0_random_utils_L8"]
    assert all("draw0_random_utils_L8" in p["witness"] for p in j["partitions"])
    assert j["target"] == "--env FrozenLake-v1 --state-attr s"


class _Choosy(gym.Env):
    """Draws with every modelled Generator method."""

    def __init__(self):
        self.observation_space = gym.spaces.Discrete(3)
        self.action_space = gym.spaces.Discrete(1)
        self.s = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.s, {}

    def step(self, a):
        k = self.np_random.choice([10, 20, 30], p=[0.5, 0.0, 0.5])  # never 20
        u = self.np_random.uniform(-1.0, 1.0)
        n = self.np_random.integers(1, 3, endpoint=True)
        return int(self.s + k + n), (1 if u > 0.5 else 0), False, False, {}


def test_every_generator_method_is_an_input_over_its_support():
    import math

    gym.register(id="symseed-test/Choosy-v0", entry_point=_Choosy)
    r = symseed.partition_env("symseed-test/Choosy-v0", state_attr="s")
    sup = {v.name.split("_")[1]: (v.type, v.low, v.high) for v in r.draws}
    assert sup == {"choice": ("int", 0, 1), "uniform": ("real", -1.0, math.nextafter(1.0, -1.0)),
                   "integers": ("int", 1, 3)}
    # choice: its two values; int(s + k + n): the five sums for each k; u: either side of 0.5
    assert len(r.partitions) == 2 * 5 * 2
    ks = {p.returns[0] - p.witness["s"] - p.witness[next(n for n in p.witness if "integers" in n)]
          for p in r.partitions}
    assert ks == {10, 30}
    check_partitioning(r, samples=30)
