"""Seeds and raising partitions: left out by default (counted in the sampler), seeded on
request, and then every seed of a raising partition raises when the step is run from it."""

from __future__ import annotations

from pathlib import Path

import pytest

import symseed
from symseed.errors import UsageError
from symseed.seeding import SeedSet, make_seeds

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _repo_on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(REPO))  # examples.raising


def checked_step():
    from examples.raising import checked_step as step

    return step


def partitioning():
    return symseed.partition(checked_step(), state={"p": (-1.0, 1.0), "v": (-0.07, 0.07)},
                             action={"a": [0, 1, 2]})


def test_raising_partitions_get_no_seeds_by_default():
    r = partitioning()
    raising = {p.id for p in r.raising}
    assert len(raising) == 2
    seeds = make_seeds(r, k=5, seed=0)
    assert seeds.sampler["raising_excluded"] == 2 and seeds.sampler["include_raising"] is False
    assert set(seeds.partition_ids) == {p.id for p in r.partitions} - raising
    assert SeedSet.from_json(seeds.to_json()).sampler["raising_excluded"] == 2


def test_included_raising_seeds_raise_when_run():
    r = partitioning()
    seeds = make_seeds(r, k=20, seed=0, include_raising=True)
    assert seeds.sampler["raising_excluded"] == 0 and seeds.sampler["replay_mismatches"] == 0
    step = checked_step()
    by_id = {p.id: p for p in r.partitions}
    raising_seeds = [s for s in seeds.seeds if by_id[s.partition].raises is not None]
    assert len({s.origin for s in raising_seeds}) == 2  # the witnesses and sampled states
    for s in raising_seeds:
        a = by_id[s.partition].action["a"]
        with pytest.raises(AssertionError, match="speed over the limit"):
            step(s.state["p"], s.state["v"], a)
    for s in seeds.seeds:
        if by_id[s.partition].raises is None:
            step(s.state["p"], s.state["v"], by_id[s.partition].action["a"])  # returns


def test_a_partitioning_whose_paths_all_raise_has_nothing_to_seed():
    def always(x):
        raise RuntimeError("never works")

    r = symseed.partition(always, state={"x": (0.0, 1.0)})
    with pytest.raises(UsageError, match="raises: nothing to seed from"):
        make_seeds(r)
    assert len(make_seeds(r, k=3, include_raising=True).partition_ids) == 1



def test_coverage_counts_the_raising_partitions_hit():
    from symseed.seeding import coverage

    r = partitioning()
    seeds = make_seeds(r, k=5, seed=0, include_raising=True)
    raising = {p.id for p in r.raising}
    states = [dict(s.state) for s in seeds.seeds if s.partition in raising]
    cov = coverage(r, states)
    assert cov.raising_total == 2 and cov.raising_hit == 2
    assert "raising 2/2" in cov.line() and cov.to_json()["raising_hit"] == 2
    plain = [dict(s.state) for s in seeds.seeds if s.partition not in raising][:3]
    assert coverage(r, plain).raising_total == 2


def test_seeds_for_env_passes_include_raising_and_keys_the_cache_by_it(tmp_path):
    from symseed.seeding import seeds_for_env
    from symseed.seeding.make import cache_key

    with pytest.raises(UsageError, match="include_raising must be True or False"):
        seeds_for_env("symseed/BrakingCar-v0", cache_dir=tmp_path, include_raising="yes")
    a = seeds_for_env("symseed/BrakingCar-v0", k=3, cache_dir=tmp_path)
    b = seeds_for_env("symseed/BrakingCar-v0", k=3, cache_dir=tmp_path, include_raising=True)
    assert a.sampler["include_raising"] is False and b.sampler["include_raising"] is True
    assert a.sampler["cache_key"] != b.sampler["cache_key"]
    assert a.sampler["cache_key"] == cache_key("symseed/BrakingCar-v0", {}, 3, "noise", 0.05, 0)
