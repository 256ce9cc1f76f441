"""The explorer's interval hook (symseed.engine.interval_reach) end to end: a small RK-style step
whose path conditions are large and transcendental (so they go to sampling and branch and prune
before z3), with a wrap whose second turn no float64 run reaches."""

from __future__ import annotations

import math

import numpy as np

import symseed
from symseed.engine import interval_reach


def wrap(x, m, M):  # Gymnasium's acrobot.wrap
    diff = M - m
    while x > M:
        x = x - diff
    while x < m:
        x = x + diff
    return x


def step(th, w):
    """Sixteen explicit sub-steps of a pendulum, then the angle wrapped and the speed clipped."""
    dt = 0.0125
    for _ in range(16):
        a = -9.8 * math.sin(th) - 0.1 * w * math.cos(th)
        th, w = th + dt * w, w + dt * a
    th = wrap(th, -math.pi, math.pi)
    w = min(max(w, -8.0), 8.0)
    return th, w, math.cos(th) > 0.99


def test_large_transcendental_conditions_are_refuted_or_reached_by_intervals():
    assert interval_reach.wanted(_one_condition())
    r = symseed.partition(step, {"th": (-3.14159, 3.14159), "w": (-8.0, 8.0)})
    assert r.complete and not r.unknown
    # x > pi then x - 2pi > pi needs an angle past 3pi: refuted by intervals, never by z3
    assert r.infeasible >= 1 and r.stats.interval_refuted >= 1 and r.stats.solver_calls == 0
    c = r.classifier()
    for p in r.partitions:  # every witness replays in float64
        assert c.classify(p.witness) is p and p.status == "sat"
    rng = np.random.default_rng(0)  # uniform samples never take an unlisted path
    for th, w in zip(rng.uniform(-3.14159, 3.14159, 3000), rng.uniform(-8, 8, 3000)):
        assert c.classify({"th": float(th), "w": float(w)}) is not None


def _one_condition():
    from symseed.engine.concolic import ConcolicRunner, RunCount
    from symseed.engine.deadline import Interrupter
    from symseed.engine.libimpl import patched
    from symseed.engine.tracer import outcome_literal
    from symseed.partitioning import as_vars

    state = as_vars({"th": (-3.14159, 3.14159), "w": (-8.0, 8.0)}, "state")
    with patched([globals()]):
        runner = ConcolicRunner(lambda args: step(*args), state, (), {}, symseed.Options(),
                                RunCount(), Interrupter(None))
        run, _o, _c = runner.run({"th": 3.0, "w": 7.0})
    return list(dict.fromkeys(outcome_literal(a, b) for a, b in run.decisions))


def identity_sum(x):
    """sin^2 + cos^2 fourteen times: 14 everywhere, but over the whole box its enclosure is
    [0, 28], which propagation cannot narrow (the dependency problem); small boxes refute it."""
    s = 0.0
    for k in range(14):
        s = s + math.sin(x + k) ** 2 + math.cos(x + k) ** 2
    return 1 if s > 14.5 else 0


def test_a_branch_the_focused_search_leaves_open_is_refuted_by_the_retry(monkeypatch):
    """First attempt: the focused search, nothing found; second, once the other goals are
    decided: branch and prune, whose first box (HC4 over the whole box) cannot refute it but
    whose bisection does."""
    r = symseed.partition(identity_sum, {"x": (-3.0, 3.0)})
    assert r.complete and not r.unknown and len(r.partitions) == 1
    assert r.infeasible == 1 and r.stats.interval_refuted == 1 and r.stats.interval_searches == 1
    monkeypatch.setattr(interval_reach, "LEVELS", ((10, 2, 1),))  # the whole box only: unknown
    r = symseed.partition(identity_sum, {"x": (-3.0, 3.0)})
    assert not r.complete and len(r.unknown) == 1 and "whole box" in r.unknown[0].reason
