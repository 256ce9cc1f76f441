"""The mixture: 1/N per partition at p_seed = 1, uniform at 0, the ratio in between."""

from __future__ import annotations

import json
import math
import re

import gymnasium as gym
import numpy as np
import pytest
from scipy import stats

import symseed
from symseed.envs import is_terminal, state_spec
from symseed.errors import UsageError
from symseed.seeding import Seed, SeedSet, StartDistribution, SymSeedReset, uniform_state
from symseed.seeding.condition import Condition, is_zero_measure, literals_of

from seeding_cache import partitioning_of, seeds_of

SAFARI = "symseed/SafariCar-v0"
RESETS = 10_000


def resets(env_id: str, seeds, p_seed: float, n: int = RESETS, seed: int = 2024):
    env = SymSeedReset(gym.make(env_id), seeds, p_seed=p_seed)
    obs, info = env.reset(seed=seed)
    sources, states = [info["symseed"]], [symseed.envs.get_state(env)]
    for _ in range(n - 1):
        obs, info = env.reset()
        sources.append(info["symseed"])
        states.append(symseed.envs.get_state(env))
    return sources, np.array(states, dtype=float)


def test_p_seed_1_hits_every_partition_with_frequency_1_over_n(safari_seeds):
    sources, states = resets(SAFARI, safari_seeds, 1.0)
    dist = StartDistribution(SAFARI, safari_seeds, 1.0)
    pids = dist.partitions
    assert "uniform" not in sources
    counts = np.array([sources.count(pid) for pid in pids])
    assert counts.sum() == RESETS and (counts > 0).all()
    chi2 = stats.chisquare(counts)  # H0: every partition 1/N
    assert chi2.pvalue > 0.001, (chi2, counts)
    # and every state really is a seed of the partition it is reported for
    for src, st in zip(sources[:500], states[:500]):
        assert any(np.allclose(st, row) for row in safari_seeds.states_of(src))


def test_p_seed_0_is_uniform_over_the_bounds_and_never_zero_measure():
    env_id = "MountainCar-v0"  # has zero-measure partitions (Safari Car has none)
    part = partitioning_of(env_id)
    seeds = seeds_of(env_id)
    sources, states = resets(env_id, seeds, 0.0)
    assert set(sources) == {"uniform"}
    spec = state_spec(env_id)
    # uniform over the non-terminal states: the goal (position >= 0.5, velocity >= 0) is
    # redrawn, so below zero velocity both coordinates are uniform over their bounds
    assert not any(is_terminal(env_id, tuple(s)) for s in states)
    below = states[states[:, 1] < 0]
    assert abs(len(below) / RESETS - 0.5 / (1 - 0.5 * 0.1 / 1.8)) < 0.02
    for i, (lo, hi) in enumerate(zip(spec.low, (spec.high[0], 0.0))):
        assert stats.kstest((below[:, i] - lo) / (hi - lo), "uniform").pvalue > 0.001
    sorts = {"position": "real", "velocity": "real"}
    zero = [p for p in part.partitions if is_zero_measure(literals_of(p), set(sorts))]
    assert zero
    pts = {"position": states[:, 0], "velocity": states[:, 1]}
    for p in zero:
        assert not Condition(literals_of(p))(pts).any()
    # and the seeds do start episodes there at p_seed = 1
    seeded, _ = resets(env_id, seeds, 1.0, n=2000)
    assert {p.id for p in zero} & set(seeded)


@pytest.mark.parametrize("p_seed", [0.3, 0.7])
def test_the_ratio_holds(safari_seeds, p_seed):
    """(and at 0 Safari Car's uniform states are uniform over the whole box: its only terminal
    states, p = 2.4, have measure zero)"""
    sources, _ = resets(SAFARI, safari_seeds, p_seed)
    seeded = sum(s != "uniform" for s in sources)
    assert stats.binomtest(seeded, RESETS, p_seed).pvalue > 0.001


def test_p_seed_0_safari_uniform_over_the_box(safari_seeds):
    sources, states = resets(SAFARI, safari_seeds, 0.0)
    assert set(sources) == {"uniform"}
    spec = state_spec(SAFARI)
    for i, (lo, hi) in enumerate(zip(spec.low, spec.high)):
        assert stats.kstest((states[:, i] - lo) / (hi - lo), "uniform").pvalue > 0.001


def test_terminal_states_never_start_an_episode():
    env_id = "symseed/BrakingCar-v0"
    seeds = seeds_of(env_id)
    terminal = [s for s in seeds.seeds if is_terminal(env_id, tuple(s.state.values()))]
    assert terminal, "Braking Car has seeds at v = 0 (stopped) or p = 10 (crashed)"
    dist = StartDistribution(env_id, seeds, 0.5)
    rng = np.random.default_rng(0)
    for _ in range(3000):
        st, _src = dist.sample(rng)
        assert not is_terminal(env_id, st)
    # a partition whose seeds are all terminal is set aside, the others stay 1/N
    only_terminal = {s.partition for s in terminal} - {
        s.partition for s in seeds.seeds if not is_terminal(env_id, tuple(s.state.values()))}
    assert set(dist.excluded) == only_terminal
    assert set(dist.partitions) == set(seeds.partition_ids) - only_terminal


def test_uniform_state_on_integer_lattice():
    spec = state_spec("symseed/OfficeWorld1-v0")
    rng = np.random.default_rng(0)
    xs = np.array([uniform_state(spec, rng) for _ in range(6000)])
    assert all(type(v) is int for v in uniform_state(spec, rng))
    assert xs[:, 0].min() == 0 and xs[:, 0].max() == 26
    counts = np.bincount(xs[:, 0].astype(int), minlength=27)
    assert stats.chisquare(counts).pvalue > 0.001
    assert set(xs[:, 2]) == {0, 1}


@pytest.mark.parametrize("bad", [-0.1, 1.5, math.nan, True, "0.5"])
def test_p_seed_outside_0_1_is_refused(safari_seeds, bad):
    with pytest.raises(UsageError, match="p_seed must be"):
        StartDistribution(SAFARI, safari_seeds, bad)
    env = SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=0.5)
    with pytest.raises(UsageError, match="p_seed must be"):
        env.p_seed = bad
    assert env.p_seed == 0.5


def test_p_seed_above_0_needs_seeds():
    with pytest.raises(UsageError, match="needs seeds"):
        StartDistribution(SAFARI, None, 0.2)
    assert StartDistribution(SAFARI, None, 0.0).sample(np.random.default_rng(0))[1] == "uniform"


def test_a_seed_file_for_another_environment_is_refused(safari_seeds):
    with pytest.raises(UsageError, match="for environment 'symseed/SafariCar-v0', not 'MountainCar-v0'"):
        StartDistribution("MountainCar-v0", safari_seeds, 0.5)


def test_missing_variable_and_out_of_bounds_values_are_refused(safari_seeds):
    part = safari_seeds.partitioning.to_json()
    missing = SeedSet(part, (Seed(0, {"p": 0.0}, "witness"),))
    with pytest.raises(UsageError, match="no value for state variable 'v'"):
        missing.validate(SAFARI)
    outside = SeedSet(part, (Seed(0, {"p": 3.0, "v": 0.0}, "noise"),))
    with pytest.raises(UsageError, match=r"'p' = 3.0 .* outside its bounds \[-1.2, 2.4\]"):
        outside.validate(SAFARI)
    # p renamed x throughout (a reader checks that the conditions and witnesses name the
    # partitioning's variables)
    renamed = json.loads(re.sub(r"\bp\b", "x", json.dumps(part)))
    with pytest.raises(UsageError, match="no variable 'p'"):
        SeedSet(renamed, (Seed(0, {"x": 0.0, "v": 0.0}, "witness"),)).validate(SAFARI)
