"""The toy-text adapters (symseed/envs/toy_text.py): state round trip, terminal and success rules
against the environments' own transition tables and steps, the registered map enforced, and the
step analysed with state attribute s by default (partition counts, seeds)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import symseed
from symseed.envs import (
    TOY_TEXT_IDS,
    SuccessInfo,
    adapter_for,
    get_state,
    is_terminal,
    set_state,
    state_spec,
)
from symseed.envs.toy_text import CLIFF_CELLS, CLIFF_GOAL, TOY_TEXT_ADAPTERS
from symseed.errors import EnvStateError, UsageError

N_STATES = {"FrozenLake-v1": 16, "FrozenLake8x8-v1": 64, "CliffWalking-v1": 48,
            "CliffWalkingSlippery-v1": 48, "Taxi-v4": 500}


def test_every_toy_text_id_has_an_adapter_and_its_spec():
    assert set(TOY_TEXT_IDS) == set(N_STATES)
    for env_id, n in N_STATES.items():
        spec = state_spec(env_id)
        assert (spec.names, spec.low, spec.high, spec.integer) == (("s",), (0,), (n - 1,), (True,))
        assert gym.make(env_id).observation_space == gym.spaces.Discrete(n)


@pytest.mark.parametrize("env_id", TOY_TEXT_IDS)
def test_get_and_set_state_round_trip(env_id):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    assert get_state(env) == (obs,)
    for s in range(N_STATES[env_id]):
        env.unwrapped.lastaction = 1
        out = set_state(env, (s,))
        assert type(out) is int and out == s  # the observation the env gives: int(s)
        assert get_state(env) == (s,) and env.unwrapped.lastaction is None
    assert set_state(env, {"s": 3.0}) == 3
    for bad in ((-1,), (N_STATES[env_id],), (1.5,)):
        with pytest.raises(EnvStateError, match=f"^{env_id}: state variable 's'"):
            set_state(env, bad, bounds=False)  # every state is a cell: bounds checked always
    assert get_state(env) == (3,)


def _outcomes(env_id):
    """Every (s, a, p, s', reward, terminated) of the environment's own table."""
    u = gym.make(env_id).unwrapped
    return [(s, a, *o) for s in u.P for a in u.P[s] for o in u.P[s][a]]


@pytest.mark.parametrize("env_id", TOY_TEXT_IDS)
def test_terminal_states_are_where_episodes_end(env_id):
    """A transition from a non-terminal state terminates exactly when it enters a terminal
    state (CliffWalking's cliff: never entered, the fall returns to the start)."""
    starts = 0
    for s, _a, _p, s2, _r, done in _outcomes(env_id):
        if is_terminal(env_id, (s,)):
            continue
        starts += 1
        assert bool(done) == is_terminal(env_id, (int(s2),)), (s, s2, done)
        if env_id.startswith("CliffWalking"):
            assert int(s2) not in CLIFF_CELLS
    assert starts > 0


@pytest.mark.parametrize("env_id", TOY_TEXT_IDS)
def test_success_is_the_goal(env_id):
    adapter = TOY_TEXT_ADAPTERS[env_id]
    for s, _a, _p, s2, r, done in _outcomes(env_id):
        if is_terminal(env_id, (s,)) or not done:
            continue
        goal = int(s2) in adapter.success_cells
        if env_id.startswith("FrozenLake"):
            assert goal == (r == 1)  # the only reward is the goal's
        elif env_id.startswith("CliffWalking"):
            assert goal and int(s2) == CLIFF_GOAL  # only the goal terminates
        else:
            assert goal and r == 20  # Taxi: only the successful drop-off terminates


def test_success_info_follows_the_real_step():
    env = SuccessInfo(gym.make("FrozenLake-v1", is_slippery=False))
    env.reset(seed=0)
    set_state(env, (14,))
    *_, term, trunc, info = env.step(2)  # right, onto the goal
    assert term and info["is_success"] and get_state(env) == (15,)
    env.reset(seed=0)
    *_, term, trunc, info = env.step(1)  # down onto 4, then 8 ...
    assert not term and info["is_success"] is False
    set_state(env, (4,))
    *_, term, trunc, info = env.step(2)  # right, into the hole 5
    assert term and info["is_success"] is False
    env = SuccessInfo(gym.make("CliffWalking-v1", max_episode_steps=3))
    env.reset(seed=0)
    set_state(env, (35,))
    *_, term, _, info = env.step(2)
    assert term and info["is_success"]
    env.reset(seed=0)
    _, r, term, _, info = env.step(1)  # into the cliff: back to the start
    assert r == -100 and not term and get_state(env) == (36,)
    for _ in range(2):
        *_, term, trunc, info = env.step(0)
    assert trunc and not term and info["is_success"] is False


def test_taxi_reset_info_is_the_set_states():
    from symseed.seeding import SymSeedReset

    env = gym.make("Taxi-v4")
    env.reset(seed=0)
    wrapped = SymSeedReset(env, None, p_seed=0.0)
    obs, info = wrapped.reset(seed=0, options={"state": (0,)})
    assert obs == 0 and (info["action_mask"] == env.unwrapped.action_mask(0)).all()


def test_another_map_is_refused_by_name():
    with pytest.raises(UsageError, match=r"FrozenLake-v1 was made with another map \(8x8, "
                                         r"map_name '8x8'\) .*use FrozenLake8x8-v1"):
        get_state(gym.make("FrozenLake-v1", map_name="8x8"))
    with pytest.raises(UsageError, match=r"\(3x3\) .*a map of your own"):
        adapter_for(gym.make("FrozenLake8x8-v1", desc=["SFF", "FHF", "FFG"]))
    with pytest.raises(UsageError, match="fickle_passenger=True keeps state beyond s"):
        adapter_for(gym.make("Taxi-v4", fickle_passenger=True))
    # keyword arguments that keep the map are the id's
    assert adapter_for(gym.make("FrozenLake-v1", is_slippery=False)).env_id == "FrozenLake-v1"
    assert adapter_for(gym.make("FrozenLake-v1", desc=["SFFF", "FHFH", "FFFH", "HFFG"])
                       ).env_id == "FrozenLake-v1"
    # made without gym.make: the id whose registration it is
    from gymnasium.envs.toy_text import CliffWalkingEnv, FrozenLakeEnv

    assert adapter_for(FrozenLakeEnv(map_name="8x8")).env_id == "FrozenLake8x8-v1"
    assert adapter_for(CliffWalkingEnv(is_slippery=True)).env_id == "CliffWalkingSlippery-v1"


@pytest.mark.parametrize("env_id,partitions,seeded,states", [
    ("FrozenLake-v1", 152, 132, 11),         # slippery: 3 outcomes x 4 actions per cell
    ("CliffWalking-v1", 192, 148, 37),       # 4 actions per cell, the draw constrains nothing
])
def test_analysed_with_state_attr_s_and_seeded(env_id, partitions, seeded, states):
    """partition_env picks s; every (cell, action, outcome) is a partition, each seeded by its
    witness alone (s is fixed by the condition), and the seeds satisfy their partitions."""
    from symseed.seeding import StartDistribution, make_seeds

    part = symseed.partition_env(env_id)
    assert part.target == f"--env {env_id} --state-attr s"
    assert part.complete and not part.unknown and len(part.partitions) == partitions
    assert [v.name for v in part.draws] == ["draw0_random_utils_L8"]
    seeds = make_seeds(part, k=5)
    assert len(seeds.seeds) == partitions and {s.origin for s in seeds.seeds} == {"witness"}
    classifier = part.classifier()
    by_id = {p.id: p for p in part.partitions}
    for seed in seeds.seeds:
        p = by_id[seed.partition]
        draws = {k: v for k, v in p.witness.items() if k.startswith("draw")}
        assert classifier.partition_id({**seed.state, **draws}, p.action) == p.id
    dist = StartDistribution(env_id, seeds, p_seed=1.0)
    assert len(dist.partitions) == seeded
    drawn = {dist.sample(np.random.default_rng(i))[0] for i in range(400)}
    assert len(drawn) == states and not any(is_terminal(env_id, s) for s in drawn)


def test_env_kwargs_are_in_the_target_label():
    part = symseed.partition_env("FrozenLake-v1", env_kwargs={"is_slippery": False})
    assert part.target == "--env FrozenLake-v1 (is_slippery=False) --state-attr s"
    assert len(part.partitions) == 64 and part.complete
