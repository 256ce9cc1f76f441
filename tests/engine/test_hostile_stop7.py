"""Hostile tests of the time shares of ``partition(timeout=...)`` (each enumerated action gets an
equal share of the time left; explorers cut short resume to the deadline)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import symseed

STATE = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}
ACTION = {"a": [0, 1, 2]}


def coupled(x, y, a):
    for _ in range(5):
        x = x + 0.3 * math.sin(y * 3 + a) * x
        y = y - 0.2 * math.cos(x * 2 - a)
        if x * y > 0.3:
            return 1
    if y > x:
        return 2
    return 0


def _document(r: symseed.Partitioning) -> dict:
    doc = r.to_json()
    doc["stats"].pop("seconds")
    return doc


@pytest.mark.slow  # ~9 s: two analyses of ~4 s
def test_a_complete_run_under_a_timeout_is_the_run_without_one():
    """The contract: same inputs, the same document except ``stats.seconds``. A timeout long
    enough for the whole analysis must not change it. Here (the whole run takes ~4 s, the first
    share is 5/3 s) action 0's share ends during its first solver query, which is asked again on
    resuming (stats differ), and actions 1 and 2 run their queries after a different history
    of the shared solver process: their models, so their witnesses, differ (action 2, never
    interrupted, gets 6 of its 7 witnesses changed; so does dropping action 0 without any
    timeout). Which witnesses come out depends on where the wall clock cuts the shares."""
    whole = symseed.partition(coupled, STATE, ACTION)
    assert whole.complete
    timed = symseed.partition(coupled, STATE, ACTION, timeout=5.0 * max(1.0, whole.stats.seconds / 3.9))
    assert timed.complete
    assert _document(timed) == _document(whole)


def overflow_check(x, y):
    if math.isinf(x * y):
        return 1
    return 0


def overflow_check_np(x, y):
    if np.isfinite(np.float64(x) * y):
        return 0
    return 1


@pytest.mark.parametrize("step", [overflow_check, overflow_check_np])
def test_an_overflow_check_on_a_box_where_the_value_overflows_is_not_complete(step):
    """x * y overflows to inf on most of this box (|x y| > 1.8e308), where the step returns 1
    and the engine refuses to follow the run (overflow is not modelled). The analysis must not
    call itself complete with the one path ``true -> 0``: it must refuse (UnsupportedConstruct)
    or leave the overflowing inputs unknown."""
    with np.errstate(over="ignore"):
        assert step(1e300, 1e300) == 1
    try:
        r = symseed.partition(step, {"x": (-1e300, 1e300), "y": (-1e300, 1e300)}, timeout=20)
    except symseed.errors.UnsupportedConstruct as e:
        assert "overflow" in str(e)
        return
    assert not r.complete, [(p.condition, p.returns) for p in r.partitions]


def test_interval_propagation_keeps_float64_runs_whose_value_overflowed():
    """On this box x * y overflows to inf in every float64 run, so ``x * y > 0`` holds
    everywhere (``decide`` says so). The scalar backward rule of ``mul`` unrounded the result's
    interval [inf, inf] to itself (the exact product is any real above the largest float):
    ``contract`` then called the box empty, i.e. no float64 run on this path."""
    from symseed.core import terms as T
    from symseed.solvers import intervals

    x, y = T.mk_var("x", "Real"), T.mk_var("y", "Real")
    box = {"x": (1e200, 1e300), "y": (1e200, 1e300)}
    lit = T.mk_cmp("gt", T.mk_mul(x, y), T.mk_const(0))
    assert 1e200 * 1e200 > 0
    assert intervals.decide(lit, box) is True
    got = intervals.contract([lit], box)
    assert got is not None
    assert got["x"][0] <= 1e200 and got["x"][1] >= 1e300


def test_the_scalar_mul_rule_learns_nothing_from_an_operand_that_overflowed():
    """n = a * b with a run's a = inf (an intermediate that overflowed): n = inf for every
    positive b, so b must keep its whole interval (it was narrowed to [0, 1e-300])."""
    from symseed.core import ops

    a, b = math.inf, 2.1766725000471646e-253
    assert a * b == math.inf
    (_, (lo, hi)) = ops.OPS["mul"].backward_scalar((math.inf, math.inf), (math.inf, math.inf),
                                                   (0.0, 1.975583503462988e280))
    assert lo <= b <= hi


@pytest.mark.parametrize("step", [overflow_check, overflow_check_np])
def test_an_overflow_check_where_nothing_overflows_stays_complete(step):
    """The finiteness branches are infeasible on a box where x * y cannot overflow: one path,
    complete (nothing refused)."""
    r = symseed.partition(step, {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}, timeout=20)
    assert r.complete
    assert [p.returns for p in r.partitions] == [0]
