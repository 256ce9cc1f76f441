"""`symseed partition --env ID` on every symseed environment: soundness and completeness.

Soundness: every witness, run again, takes its own partition's path. Completeness: uniform random
states (x every action) never take a path outside the partitions.
"""

from __future__ import annotations

import numpy as np
import pytest

import symseed
import symseed.errors
from symseed.envs import ENV_IDS, state_spec
from symseed.partitioning import run_analysis
from symseed.targets import env_target

#: uniform states (x every action) per environment: the full count with the slow tests, a third
#: of it in the default suite
SAMPLES = 1500
QUICK_SAMPLES = 500
#: (partitions, infeasible branches) of every symseed environment under default options, as in
#: the README's environment table (tests/cli/test_readme.py checks the table itself)
COUNTS = {"symseed/SafariCar-v0": (42, 62), "symseed/BrakingCar-v0": (25, 2),
          "symseed/BrakingCarContinuous-v0": (4, 3), "symseed/OfficeWorld1-v0": (172, 231),
          "symseed/OfficeWorld2-v0": (169, 227), "symseed/OfficeWorld3-v0": (182, 427)}


def _partition(env_id: str, **options):
    t = env_target(env_id)
    return run_analysis(t.call, t.state, t.action, symseed.Options(**options), t.label,
                        t.module_globals)


def _uniform(env_id: str, n: int, rng: np.random.Generator):
    spec = state_spec(env_id)
    cols = []
    for lo, hi, is_int in zip(spec.low, spec.high, spec.integer):
        cols.append(rng.integers(int(lo), int(hi) + 1, n) if is_int else rng.uniform(lo, hi, n))
    for i in range(n):
        yield {name: (int(c[i]) if is_int else float(c[i]))
               for name, c, is_int in zip(spec.names, cols, spec.integer)}


def _actions(r, rng):
    enumerated = [v for v in r.action if not v.symbolic]
    symbolic = [v for v in r.action if v.symbolic]
    combos = [dict(zip([v.name for v in enumerated], vals)) for vals in
              __import__("itertools").product(*(v.values for v in enumerated))] or [{}]
    for combo in combos:
        a = dict(combo)
        for v in symbolic:
            a[v.name] = float(rng.uniform(v.low, v.high))
        yield a


@pytest.fixture(scope="module", params=ENV_IDS)
def partitioned(request):
    return request.param, _partition(request.param)


def test_every_symseed_env_partitions_completely(partitioned):
    env_id, r = partitioned
    assert r.complete, [u.reason for u in r.unknown]
    assert (len(r.partitions), r.infeasible) == COUNTS[env_id]
    assert {v.name for v in r.state} == set(state_spec(env_id).names)


def test_every_witness_replays_to_its_partition(partitioned):
    env_id, r = partitioned
    c = r.classifier()
    for p in r.partitions:
        point = {k: p.witness[k] for k in r.state_names}
        action = {**p.action, **{k: v for k, v in p.witness.items() if k not in r.state_names}}
        assert c.classify(point, action) is p, (env_id, p.id, p.condition)


@pytest.mark.parametrize("n", [pytest.param(QUICK_SAMPLES, id="quick"),
                               pytest.param(SAMPLES, id="full", marks=pytest.mark.slow)])
def test_random_states_take_no_path_outside_the_partitions(partitioned, n):
    env_id, r = partitioned
    rng = np.random.default_rng(7)
    c = r.classifier()
    missed = []
    for point in _uniform(env_id, n, rng):
        for action in _actions(r, rng):
            state_action = {k: v for k, v in action.items() if k in {a.name for a in r.action if a.symbolic}}
            got = c.classify({**point, **state_action}, action)
            if got is None:
                missed.append((point, action))
    assert not missed, missed[:3]


def test_office_world_partitions_with_its_deterministic_configuration():
    r = _partition("symseed/OfficeWorld1-v0")
    assert r.target == "--env symseed/OfficeWorld1-v0 (slip=0.0)"


def test_a_stochastic_step_partitions_with_its_draws_as_inputs():
    """The slip (env.np_random.random(), .integers(2)) is two inputs; the other generator
    methods are still refused at their line (tests/reach/test_envs.py checks completeness)."""
    t = env_target("symseed/OfficeWorld1-v0", env_kwargs={"slip": 0.2})
    r = run_analysis(t.call, t.state, t.action, symseed.Options(), t.label, t.module_globals)
    assert r.complete and len(r.partitions) == 3 * 172  # no slip, or either perpendicular move
    assert [v.name for v in r.draws] == ["draw0_random_office_world_L144",
                                         "draw1_integers_office_world_L145"]
    assert all("draw0_random_office_world_L144" in p.witness for p in r.partitions)


def test_acrobot_runs_through_gymnasium_rk4_soundly():
    """Acrobot-v1 integrates with RK4 over numpy arrays: heavy, so only a bounded run here."""
    t = env_target("Acrobot-v1")
    r = run_analysis(t.call, t.state, t.action, symseed.Options(max_paths=6, solver_timeout=1.0),
                     t.label, t.module_globals)
    assert r.truncated and len(r.partitions) == 6
    c = r.classifier()
    for p in r.partitions:
        assert c.classify(p.witness, p.action) is p
