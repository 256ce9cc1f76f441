"""How many solver queries the engine spends: branches settled without the solver, deep loops
closed by one query per path, and the sampling-first pass (``Options(sample_first=N)``).

Query counts are deterministic (z3 runs under a resource limit, not a clock), so they are
asserted exactly or bounded; times never are (see benchmarks/).
"""

from __future__ import annotations

import math

import pytest

import symseed
from symseed.errors import UsageError
from symseed.targets import function_target

from symseed_testkit import SAFARI, SAFARI_ACTION, SAFARI_STATE, check_witnesses, classify_samples

SAFARI_STEP = function_target(f"{SAFARI}:step").function


def nested(x):
    if x > 0.5:
        if x < 0.2:  # infeasible: follows from x > 0.5 alone
            return 2
        return 1
    return 0


def test_a_branch_excluded_by_the_prefix_bounds_costs_no_query():
    r = symseed.partition(nested, state={"x": (0.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [0, 1]
    assert r.infeasible == 1
    assert r.stats.solver_calls == 1  # the only query: reaching x <= 0.5


def shifted(x, y):
    v = y - 0.001 - 0.0025 * math.cos(3 * (x - 1.8))
    if x > 0.6:  # noqa: SIM102 (a step function: nested branches, one per line)
        if v > 0.07:
            if x + 0.07 >= 2.4:  # needs the range of cos over x in [2.33, 2.4]: infeasible
                return 2
            return 1
    return 0


def test_interval_propagation_proves_what_needed_z3_refinement_and_float_shadows():
    r = symseed.partition(shifted, state={"x": (-1.2, 2.4), "y": (-0.07, 0.07)})
    check_witnesses(r, shifted)
    assert sorted(p.returns for p in r.partitions) == [0, 0, 1]  # x <= 0.6; v <= 0.07; v > 0.07
    assert r.infeasible == 1 and not r.unknown
    assert classify_samples(r, 300)["misses"] == []


def deep_loop(L):
    cs = [round(0.01 * (i + 1) + (i + 0.5) / L, 12) for i in range(L)]

    def step(x):
        n = 0
        for i in range(L):
            x = x + 0.01
            if x > cs[i]:
                n += 1
        return n

    return step


@pytest.mark.parametrize("L", [12, 40])
def test_a_loop_of_dependent_decisions_costs_a_few_queries_per_path_not_per_decision(L):
    step = deep_loop(L)
    r = symseed.partition(step, state={"x": (0.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == list(range(L + 1))
    assert not r.unknown and not r.truncated
    # L + 1 paths of L decisions: one query per decision would be L * (L + 1) / 2 or more
    assert r.stats.solver_calls <= 6 * L, r.stats.solver_calls


def tree(x):
    if x <= 0.5:
        if x <= 0.25:
            return 0
        return 1 if x <= 0.375 else 2
    if x <= 0.75:
        return 3
    return 4 if x == 1.0 else 5  # x == 1.0: zero measure, only the solver finds it


@pytest.mark.parametrize("n", [None, 0, 8, 64])
def test_sampling_first_finds_the_same_partitions_and_stays_deterministic(n):
    r = symseed.partition(tree, state={"x": (0.0, 1.0)}, sample_first=n)
    check_witnesses(r, tree)
    base = symseed.partition(tree, state={"x": (0.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [0, 1, 2, 3, 4, 5]
    assert [(p.id, p.path, p.returns) for p in r.partitions] == [(p.id, p.path, p.returns) for p in base.partitions]
    again = symseed.partition(tree, state={"x": (0.0, 1.0)}, sample_first=n)
    assert [dict(p.witness) for p in again.partitions] == [dict(p.witness) for p in r.partitions]
    if n:
        assert r.stats.solver_calls < base.stats.solver_calls  # the samples took some branches


def test_sampling_first_on_safari_keeps_every_partition():
    base = symseed.partition(SAFARI_STEP, state=SAFARI_STATE, action=SAFARI_ACTION)
    r = symseed.partition(SAFARI_STEP, state=SAFARI_STATE, action=SAFARI_ACTION, sample_first=64)
    assert [(dict(p.action), p.path) for p in r.partitions] == [(dict(p.action), p.path) for p in base.partitions]
    assert not r.unknown and len(r.partitions) == 42


def test_sample_first_must_not_be_negative():
    with pytest.raises(UsageError, match="sample_first"):
        symseed.Options(sample_first=-1)


def seven_bits(*xs):
    n = 0
    for i, x in enumerate(xs):
        if x > 0.1 * (i % 3):
            n += 2**i
    return n


def test_automatic_sampling_starts_only_once_a_function_shows_many_paths():
    state = {f"x{i}": (-1.0, 1.0) for i in range(7)}  # 128 paths, all of positive measure
    auto = symseed.partition(seven_bits, state=state)
    off = symseed.partition(seven_bits, state=state, sample_first=0)
    assert sorted(p.returns for p in auto.partitions) == list(range(128))
    assert [p.path for p in auto.partitions] == [p.path for p in off.partitions]
    assert off.stats.solver_calls == 127  # one query per path but the first
    assert auto.stats.solver_calls < 100  # samples found many of them
    # a function with few paths never samples: the same queries and runs as with sampling off
    few = symseed.partition(nested, state={"x": (0.0, 1.0)})
    few_off = symseed.partition(nested, state={"x": (0.0, 1.0)}, sample_first=0)
    assert (few.stats.solver_calls, few.stats.runs) == (few_off.stats.solver_calls, few_off.stats.runs)
