"""Interval estimates: golden values on tiny samples, properties, verdict thresholds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from symseed.experiments.stats import (
    INCONCLUSIVE,
    NOT_SUPPORTED,
    SUPPORTED,
    Estimate,
    curve_band,
    diff_ci,
    mean_ci,
    prob_improvement,
    verdict_greater,
)


def test_constant_sample_is_a_point() -> None:
    e = mean_ci([3.0, 3.0, 3.0])
    assert (e.value, e.low, e.high, e.n) == (3.0, 3.0, 3.0, 3)


def test_mean_interval_golden() -> None:
    e = mean_ci([0.0, 1.0, 2.0, 3.0, 4.0])
    assert e.value == 2.0
    # percentile bootstrap of the mean of 0..4: roughly mean +- 1.96 * 1.26 (sd of the mean)
    assert 0.4 <= e.low <= 1.0 and 3.0 <= e.high <= 3.6
    assert mean_ci([0.0, 1.0, 2.0, 3.0, 4.0]) == e  # a fixed generator: reproducible


def test_probability_of_improvement_golden() -> None:
    assert prob_improvement([2, 3, 4], [0, 1, 1]).value == 1.0
    assert prob_improvement([0, 0], [1, 1]).value == 0.0
    assert prob_improvement([1, 2], [1, 2]).value == 0.5  # ties count half
    assert prob_improvement([1, 3], [2, 2]).value == 0.5


def test_difference_of_separated_groups_excludes_zero() -> None:
    d = diff_ci([10.0, 11.0, 12.0, 11.5, 10.5], [0.0, 1.0, 0.5, 1.5, 0.2])
    assert d.low > 5 and d.high < 15
    assert verdict_greater(d) == SUPPORTED
    assert verdict_greater(diff_ci([0.0, 1.0, 0.5], [10.0, 11.0, 12.0])) == NOT_SUPPORTED
    assert verdict_greater(diff_ci([0.0, 2.0, 1.0, 3.0], [1.0, 2.0, 0.0, 3.0])) == INCONCLUSIVE


def test_two_runs_a_group_give_no_interval_and_no_verdict() -> None:
    """Two runs far apart: a percentile bootstrap would exclude 0, but 2 runs decide nothing."""
    d = diff_ci([10.0, 11.0], [0.0, 1.0, 0.5])
    assert d.value == pytest.approx(10.5 - 0.5) and d.n == 2
    assert math.isnan(d.low) and math.isnan(d.high)
    assert verdict_greater(d) == INCONCLUSIVE
    assert d.fmt() == "10.00 [n=2: no interval]"
    for e in (mean_ci([3.0, 3.0]), prob_improvement([2.0, 3.0], [0.0, 0.0, 0.0])):
        assert e.n == 2 and math.isnan(e.low) and math.isnan(e.high)
    assert verdict_greater(diff_ci([10.0, 11.0, 12.0], [0.0, 1.0, 0.5])) == SUPPORTED


def test_verdict_thresholds() -> None:
    assert verdict_greater(Estimate(1.0, 0.1, 2.0)) == SUPPORTED
    assert verdict_greater(Estimate(0.0, 0.0, 0.0)) == NOT_SUPPORTED  # equal: no improvement
    assert verdict_greater(Estimate(-1.0, -2.0, 0.0)) == NOT_SUPPORTED
    assert verdict_greater(Estimate(0.5, -0.1, 1.0)) == INCONCLUSIVE
    assert verdict_greater(Estimate(float("nan"), float("nan"), float("nan"))) == INCONCLUSIVE


def test_wider_level_gives_a_wider_interval() -> None:
    x, y = [1.0, 2.0, 4.0, 3.0, 5.0], [0.0, 1.0, 3.0, 0.5, 1.0]
    a, b = diff_ci(x, y, level=0.95), diff_ci(x, y, level=0.99)
    assert b.low <= a.low and b.high >= a.high


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=8),
       st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=8))
def test_intervals_contain_their_estimate(x: list[float], y: list[float]) -> None:
    for e in (mean_ci(x), diff_ci(x, y), prob_improvement(x, y)):
        assert e.low - 1e-9 <= e.value <= e.high + 1e-9
    p = prob_improvement(x, y)
    assert 0.0 <= p.low <= p.high <= 1.0
    # swapping the groups mirrors the probability of improvement
    assert prob_improvement(y, x).value == pytest.approx(1.0 - p.value)


def test_curve_band_brackets_the_mean() -> None:
    v = np.array([[0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [2.0, 3.0, 4.0]])
    m, lo, hi = curve_band(v)
    assert m.tolist() == [1.0, 2.0, 3.0]
    assert np.all(lo <= m) and np.all(m <= hi) and np.all(hi - lo > 0)
