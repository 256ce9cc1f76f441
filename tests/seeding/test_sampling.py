"""make_seeds: every seed in bounds and on its partition's path; the samplers' rules."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import symseed
from symseed.core import terms as T
from symseed.envs import state_spec
from symseed.errors import UsageError
from symseed.seeding import SeedSet, make_seeds
from symseed.seeding.condition import Condition, is_zero_measure, literals_of, parse_smtlib
from symseed.seeding.make import seeds_for_env

from seeding_cache import partitioning_of

HERE = Path(__file__).parent
SAFARI = "symseed/SafariCar-v0"
OFFICE = "symseed/OfficeWorld1-v0"


def zero_measure_partitioning():
    from zero_measure_step import step

    return symseed.partition(step, state={"p": (0.0, 1.0), "v": (-0.5, 0.5)}, action={"a": [0, 1]},
                             label=f"{HERE / 'zero_measure_step.py'}:step")


def assert_seeds_replay(seeds: SeedSet, partitioning, env_id: str | None) -> None:
    """The property: every seed is inside the bounds and its run takes its partition's path
    (checked with the engine's own classifier, not the sampler's replayer)."""
    classifier = partitioning.classifier()
    by_id = {p.id: p for p in partitioning.partitions}
    for s in seeds.seeds:
        if env_id is not None:
            state_spec(env_id).validate(dict(s.state), env_id)  # raises outside the bounds
        point = {**s.state, **(s.action or {})}
        got = classifier.classify(point, by_id[s.partition].action)
        assert got is by_id[s.partition], (s, got)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 8), method=st.sampled_from(["noise", "walk"]),
       noise=st.sampled_from([None, 0.01, 0.2]))
def test_every_seed_in_bounds_and_replays_to_its_partition(tmp_path_factory, seed, k, method, noise):
    part = partitioning_of(SAFARI)
    seeds = make_seeds(part, k=k, method=method, noise=None if method == "walk" else noise,
                       seed=seed, env_id=SAFARI)
    path = tmp_path_factory.mktemp("s") / "seeds.json"
    seeds.save(path)
    loaded = SeedSet.load(path)  # the property is about the file
    assert loaded == seeds
    assert_seeds_replay(loaded, part, SAFARI)
    assert loaded.sampler["replay_mismatches"] == 0
    assert set(loaded.partition_ids) == {p.id for p in part.partitions}
    assert all(len(loaded.seeds_of(pid)) <= k + 1 for pid in loaded.partition_ids)


@pytest.mark.parametrize("method", ["noise", "walk"])
def test_integer_lattice_seeds_replay(method):
    part = partitioning_of(OFFICE)
    seeds = make_seeds(part, k=5, method=method, seed=3, env_id=OFFICE)
    assert_seeds_replay(seeds, part, OFFICE)
    assert all(isinstance(v, int) for s in seeds.seeds for v in s.state.values())
    assert len(seeds) > len(part.partitions)  # the samplers add states beyond the witnesses


def test_continuous_action_seeds_carry_their_action():
    env_id = "symseed/BrakingCarContinuous-v0"
    part = partitioning_of(env_id)
    seeds = make_seeds(part, k=6, seed=1, env_id=env_id)
    assert_seeds_replay(seeds, part, env_id)
    assert all(set(s.action) == {"u"} for s in seeds.seeds)
    for p in part.partitions:  # (whether the engine reports one delta-sat here varies)
        w = [s for s in seeds.seeds_of(p.id) if s.origin == "witness"]
        assert len(w) == 1 and w[0].delta_sat == (p.status == "delta-sat")
        assert dict(w[0].state) == {n: p.witness[n] for n in ("v", "p")}


def test_a_delta_sat_witness_is_kept_as_it_is_and_marked(safari):
    data = safari.to_json()
    data["partitions"][5] = {**data["partitions"][5], "status": "delta-sat", "delta": 1e-12}
    seeds = make_seeds(data, k=4, seed=0)
    w = [s for s in seeds.seeds_of(5) if s.origin == "witness"]
    assert len(w) == 1 and w[0].delta_sat and dict(w[0].state) == dict(safari.partitions[5].witness)
    assert not any(s.delta_sat for s in seeds.seeds if s.partition != 5)
    assert seeds.sampler["delta_sat"] == 1
    assert SeedSet.from_json(seeds.to_json()) == seeds  # the mark survives the file


def test_zero_measure_partitions_keep_their_witness_alone():
    part = zero_measure_partitioning()
    seeds = make_seeds(part, k=10, seed=0)
    zero = [p for p in part.partitions
            if is_zero_measure(list(p.literals), {"p", "v"})]
    # p == 0.6 for both actions; p + v == 1 for both (decided before `a == 1`)
    assert len(zero) == 4
    for p in zero:
        only = seeds.seeds_of(p.id)
        assert len(only) == 1 and only[0].origin == "witness"
        assert dict(only[0].state) == dict(p.witness)
    assert seeds.sampler["zero_measure"] == 4
    assert_seeds_replay(seeds, part, None)
    others = [p for p in part.partitions if p not in zero]
    assert all(len(seeds.seeds_of(p.id)) > 1 for p in others)


@pytest.mark.parametrize("method", ["noise", "walk"])
def test_same_seed_same_seeds_other_seed_other_seeds(method):
    part = partitioning_of(SAFARI)
    a = make_seeds(part, k=3, method=method, seed=11)
    b = make_seeds(part, k=3, method=method, seed=11)
    c = make_seeds(part, k=3, method=method, seed=12)
    assert a.to_json() == b.to_json()
    assert a.to_json()["seeds"] != c.to_json()["seeds"]


def test_from_json_partitioning_gives_the_same_seeds_as_in_memory():
    part = partitioning_of(SAFARI)
    a = make_seeds(part, k=4, seed=5)
    b = make_seeds(part.to_json(), k=4, seed=5)  # conditions parsed back, target loaded again
    assert a.to_json() == b.to_json()
    assert b.env_id == SAFARI


def test_noise_stops_at_k_accepted_or_k_rejected():
    from symseed.seeding.samplers import Box, noise

    box = Box(("x",), np.array([0.0]), np.array([1.0]), np.array([False]))
    rng = np.random.default_rng(0)
    acc, drawn = noise(np.array([0.5]), box, lambda x: np.ones(len(x), bool), k=7, scale=0.01, rng=rng)
    assert len(acc) == 7 and drawn == 7
    acc, drawn = noise(np.array([0.5]), box, lambda x: np.zeros(len(x), bool), k=7, scale=0.01, rng=rng)
    assert len(acc) == 0 and drawn == 7
    half = lambda x: x[:, 0] > 0.5  # noqa: E731
    acc, drawn = noise(np.array([0.5]), box, half, k=7, scale=0.1, rng=rng)
    assert (len(acc) == 7) or (drawn - len(acc) == 7)
    assert np.all(acc[:, 0] > 0.5)


def test_walk_spreads_uniformly_over_a_thin_partition():
    """Hit-and-run keeps the uniform distribution on the partition: on a thin diagonal band
    the chains' states are spread along the whole band (a noise scale would have to be tuned)."""
    from scipy import stats

    from symseed.seeding.samplers import Box, walk

    box = Box(("x", "y"), np.array([0.0, 0.0]), np.array([1.0, 1.0]), np.array([False, False]))
    band = lambda z: np.abs(z[:, 0] - z[:, 1]) < 0.01  # noqa: E731
    rng = np.random.default_rng(1)
    x, _ = walk(np.array([0.1, 0.1]), box, band, k=400, steps=60, rng=rng)
    assert band(x).all()
    assert stats.kstest(x[:, 0], "uniform").pvalue > 0.001


def test_smtlib_parses_back_to_the_same_terms(safari):
    sorts = {"p": "real", "v": "real"}
    for p in safari.partitions:
        t = parse_smtlib(p.smtlib, sorts)
        assert t is T.conjunction(list(p.literals))  # hash-consed: the very same term


def test_condition_matches_the_partition_at_its_witness(safari):
    for p in safari.partitions:
        cond = Condition(literals_of(p))
        pts = {k: np.array([v]) for k, v in p.witness.items()}
        assert cond(pts)[0]


@pytest.mark.parametrize("kwargs, message", [
    ({"k": 0}, r"k \(seeds per partition\) must be a positive integer, got 0"),
    ({"k": -3}, "must be a positive integer"),
    ({"k": 2.5}, "must be a positive integer"),
    ({"method": "mcmc"}, "unknown sampling method 'mcmc'"),
    ({"noise": -0.1}, "noise must be a positive number"),
    ({"noise": 1e308}, "noise must be at most 100 "),
    ({"method": "walk", "noise": 0.1}, "the walk method has no noise scale"),
])
def test_bad_sampler_options_are_refused(safari, kwargs, message):
    with pytest.raises(UsageError, match=message):
        make_seeds(safari, **kwargs)


def test_a_partitioning_without_partitions_is_refused(safari):
    empty = {**safari.to_json(), "partitions": []}
    with pytest.raises(UsageError, match="has no partitions"):
        make_seeds(empty)


def test_seeds_for_env_caches_on_disk(tmp_path):
    a = seeds_for_env("symseed/BrakingCar-v0", k=3, cache_dir=tmp_path)
    files = list(tmp_path.glob("seeds-*.json"))
    assert len(files) == 1 and a.sampler["cache_key"] in files[0].name
    b = seeds_for_env("symseed/BrakingCar-v0", k=3, cache_dir=tmp_path)
    assert b.to_json() == a.to_json()
    seeds_for_env("symseed/BrakingCar-v0", k=4, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("seeds-*.json"))) == 2  # another key for another k
    with pytest.raises(UsageError, match="no state bounds"):
        seeds_for_env("NoSuchEnv-v9", cache_dir=tmp_path)


def test_zero_measure_is_an_equality_of_smooth_real_terms_only():
    x, y, n = T.mk_var("x", T.REAL), T.mk_var("y", T.REAL), T.mk_var("n", T.INT)
    c = T.mk_const(0.5)
    reals = {"x", "y"}
    assert is_zero_measure([T.mk_cmp("eq", T.mk_add(x, y), c)], reals)
    assert is_zero_measure([T.mk_cmp("le", x, c), T.mk_cmp("eq", T.mk_fn("cos", x), c)], reals)
    assert not is_zero_measure([T.mk_cmp("eq", T.mk_round("float32", x), c)], reals)  # an interval
    assert not is_zero_measure([T.mk_cmp("eq", T.mk_to_real(T.mk_floor(x)), c)], reals)
    assert not is_zero_measure([T.mk_cmp("eq", n, T.mk_const(3))], reals)  # the integer lattice
    assert not is_zero_measure([T.mk_cmp("ne", x, c), T.mk_cmp("lt", y, c)], reals)
