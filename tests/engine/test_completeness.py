"""Completeness and soundness on real targets: Safari Car (examples/safari.py) and unmodified
Gymnasium classic-control environments (``--env``).

Uniform random states in the bounds (for every enumerated action; continuous actions sampled
too) must each classify to a partition or "unknown", never None (a path the partitioning
missed). Independently of the classifier, the path must agree with what the program does: the
outcome the step reports (reward, terminated) at the sample, run plainly, is the one of the
partition it was classified into, since these are decided by the path.

The default run uses a few thousand samples per target; ``-m slow`` runs 100,000 per target.
"""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np
import pytest

import symseed
from symseed import Options
from symseed.partitioning import run_analysis
from symseed.targets import env_target, function_target

from symseed_testkit import (
    SAFARI_ACTION,
    SAFARI_STATE,
    action_combos,
    check_schema,
    check_witnesses,
    plain,
    uniform_points,
)

ENVS = ["CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Pendulum-v1"]
TARGETS = ["safari", *ENVS]


class PlainEnv:
    """The unmodified environment stepped with plain values, as a user's code would."""

    def __init__(self, env_id: str, n_state: int) -> None:
        self.env = gym.make(env_id).unwrapped
        self.env.reset(seed=0)
        self.dtype = getattr(self.env.state, "dtype", np.float64)
        self.n = n_state
        self.space = self.env.action_space

    def __call__(self, *args):
        e = self.env
        e.state = np.array(args[: self.n], dtype=self.dtype)
        if hasattr(e, "steps_beyond_terminated"):
            e.steps_beyond_terminated = None
        act = args[self.n:]
        if isinstance(self.space, gym.spaces.Discrete):
            a = int(act[0])
        else:
            a = np.array(act, dtype=self.space.dtype)
        return e.step(a)


_CACHE: dict[str, tuple] = {}


def analysed(name: str):
    """(result, plain step function taking state then action values, outcome indices)."""
    if name not in _CACHE:
        if name == "safari":
            fn = function_target("examples/safari.py:step").function
            r = symseed.partition(fn, state=SAFARI_STATE, action=SAFARI_ACTION)
            _CACHE[name] = (r, fn, (2, 3))  # reward, done
        else:
            t = env_target(name)
            r = run_analysis(t.call, t.state, t.action, Options(), t.label, t.module_globals)
            # reward and terminated are decided by the path, except a continuous action's
            # reward, which varies with the action (-0.1 u^2, Pendulum's cost) within a path
            outcomes = (1, 2) if all(not v.symbolic for v in t.action) else (2,)
            _CACHE[name] = (r, PlainEnv(name, len(t.state)), outcomes)
    return _CACHE[name]


@pytest.fixture(scope="module", params=TARGETS)
def target(request):
    return request.param, *analysed(request.param)


def test_analysis_is_complete_and_well_formed(target):
    name, r, fn, _ = target
    assert not r.truncated
    assert not r.unknown, [(u.condition, u.reason) for u in r.unknown]
    assert r.partitions
    check_schema(r.to_json())
    for combo in action_combos(r.action):
        assert any(dict(p.action) == combo for p in r.partitions), combo


def test_every_witness_replays(target):
    """In the bounds, classifies to its own partition, holds exactly when "sat", and the
    unmodified code run on it returns what the partition says."""
    _, r, fn, _ = target
    check_witnesses(r, fn)


def sample_and_check(r, fn, outcome_idx, n: int, seed: int) -> dict:
    """Classify ``n`` uniform states (and continuous actions) for every enumerated action;
    compare the outcomes decided by the path with a plain run."""
    rng = np.random.default_rng(seed)
    c = r.classifier()
    variables = tuple(r.state) + tuple(r.action)
    names = [v.name for v in variables]
    misses, disagree, hit, unknown = [], [], set(), 0
    for combo in action_combos(r.action):
        for pt in uniform_points(variables, n, rng):
            got = c.classify(pt, combo)
            if got is None:
                misses.append((pt, combo))
                continue
            if got == "unknown":
                unknown += 1
                continue
            hit.add(got.id)
            args = [pt[k] if k in pt else combo[k] for k in names]
            out = fn(*args)
            for i in outcome_idx:
                if plain(out[i]) != plain(got.returns[i]):
                    disagree.append((pt, combo, i, plain(out[i]), got.id))
    return {"misses": misses[:5], "n_misses": len(misses), "disagree": disagree[:5],
            "n_disagree": len(disagree), "hit": hit, "unknown": unknown}


#: uniform samples per enumerated action in the default suite (a third to a half of what they
#: were: 100,000 of them run with the slow tests, test_uniform_samples_take_known_paths_100k)
SAMPLES = {"safari": 1000, "CartPole-v1": 1000, "MountainCar-v0": 1000,
           "MountainCarContinuous-v0": 2000, "Pendulum-v1": 2000}


def test_uniform_samples_take_known_paths(target):
    name, r, fn, outcome_idx = target
    s = sample_and_check(r, fn, outcome_idx, SAMPLES[name], seed=7)
    assert s["n_misses"] == 0, f"{s['n_misses']} samples on missed paths, e.g. {s['misses']}"
    assert s["n_disagree"] == 0, f"{s['n_disagree']} samples whose outcome is not their partition's: {s['disagree']}"
    if not r.unknown:
        assert s["unknown"] == 0
    assert s["hit"], "no sample reached any partition"


@pytest.mark.slow
@pytest.mark.parametrize("name", TARGETS)
def test_uniform_samples_take_known_paths_100k(name):
    r, fn, outcome_idx = analysed(name)
    combos = max(1, len(action_combos(r.action)))
    s = sample_and_check(r, fn, outcome_idx, 100_000 // combos, seed=11)
    assert s["n_misses"] == 0, f"{s['n_misses']} samples on missed paths, e.g. {s['misses']}"
    assert s["n_disagree"] == 0, s["disagree"]


# --------------------------------------------------------------------------- line traces


def _traced_lines(code, call) -> tuple:
    """The lines of ``code`` (the step's code object) that ``call()`` executes, in order."""
    lines: list[int] = []

    def tracer(frame, event, arg):
        if frame.f_code is code:
            if event == "line":
                lines.append(frame.f_lineno)
            return tracer
        return None

    old = sys.gettrace()
    sys.settrace(tracer)
    try:
        call()
    finally:
        sys.settrace(old)
    return tuple(lines)


def _step_code(name: str, fn):
    return fn.__code__ if name == "safari" else type(fn.env).step.__code__


def _lines_agree(name, r, fn, points) -> list:
    """Inputs where the engine's symbolic run of the step and a plain run execute different
    lines: there, the engine's model of the program is not what the program does."""
    c = r.classifier()
    code = _step_code(name, fn)
    names = [v.name for v in tuple(r.state) + tuple(r.action)]
    bad = []
    for pt, combo in points:
        symbolic = _traced_lines(code, lambda pt=pt, combo=combo: c.path(pt, combo))
        args = [pt[k] if k in pt else combo[k] for k in names]
        concrete = _traced_lines(code, lambda args=args: fn(*args))
        if symbolic != concrete:
            bad.append((pt, combo))
    return bad


@pytest.mark.parametrize("name", TARGETS)
def test_witnesses_run_the_same_lines_symbolically_and_plainly(name):
    """Run at its witness, the unmodified step (an env gets a float32 action as Gymnasium passes
    it) executes the lines the engine's symbolic run executes (branch outcomes agree)."""
    r, fn, _ = analysed(name)
    points = [(dict((k, v) for k, v in p.witness.items()), dict(p.action)) for p in r.partitions]
    bad = _lines_agree(name, r, fn, points)
    assert bad == [], bad


def test_samples_run_the_same_lines_symbolically_and_plainly(target):
    name, r, fn, _ = target
    rng = np.random.default_rng(3)
    variables = tuple(r.state) + tuple(r.action)
    points = [(pt, combo) for combo in action_combos(r.action)
              for pt in uniform_points(variables, 300, rng)]
    bad = _lines_agree(name, r, fn, points)
    assert bad == [], bad[:5]
