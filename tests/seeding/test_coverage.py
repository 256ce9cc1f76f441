"""symseed.coverage: exact (replayed) partition hits, zero-measure ones counted apart."""

from __future__ import annotations

import numpy as np
import pytest

import symseed
from symseed.envs import state_spec
from symseed.errors import UsageError
from symseed.seeding import coverage, uniform_state
from symseed.seeding.coverage import zero_measure_ids

from seeding_cache import partitioning_of


def test_the_witnesses_with_their_actions_hit_every_partition_once(safari):
    states = [p.state(safari.state_names) for p in safari.partitions]
    actions = [dict(p.action) for p in safari.partitions]
    cov = coverage(safari, states, actions)
    assert (cov.hit, cov.total) == (42, 42)
    assert cov.counts == {p.id: 1 for p in safari.partitions}
    assert cov.line() == "coverage: 42/42 partitions hit (100.0%), zero-measure 0/0"
    assert symseed.coverage is coverage


def test_a_state_with_every_action_hits_one_partition_per_action(safari):
    cov = coverage(safari, [(0.0, 0.0)])
    assert cov.hit == 3 and sum(cov.counts.values()) == 3
    assert {safari.partitions[pid].action["a"] for pid in cov.counts} == {0, 1, 2}


def test_from_json_same_answer(safari):
    rng = np.random.default_rng(0)
    spec = state_spec("symseed/SafariCar-v0")
    states = [uniform_state(spec, rng) for _ in range(60)]
    assert coverage(safari, states) == coverage(safari.to_json(), states)


def test_uniform_states_never_hit_zero_measure_partitions_their_witnesses_do():
    part = partitioning_of("MountainCar-v0")
    zero = zero_measure_ids(part)
    assert len(zero) == 6
    rng = np.random.default_rng(1)
    spec = state_spec("MountainCar-v0")
    cov = coverage(part, np.array([uniform_state(spec, rng) for _ in range(150)]))
    assert cov.zero_measure_hit == 0 and cov.zero_measure_total == 6
    assert 0 < cov.hit < cov.total
    wit = [p for p in part.partitions if p.id in zero]
    cov = coverage(part, [p.state(part.state_names) for p in wit], [dict(p.action) for p in wit])
    assert cov.zero_measure_hit == 6 and cov.hit == 6


def test_bad_shapes_are_refused(safari):
    with pytest.raises(UsageError, match="must have 2 columns"):
        coverage(safari, np.zeros((3, 3)))
    with pytest.raises(UsageError, match="2 actions for 1 states"):
        coverage(safari, [(0.0, 0.0)], [0, 1])
    with pytest.raises(UsageError, match="no value for variable 'v'"):
        coverage(safari, [{"p": 0.0}])
