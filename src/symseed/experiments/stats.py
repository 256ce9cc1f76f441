"""Interval estimates over runs: bootstrap means, differences, probability of improvement.

Everything uses :func:`scipy.stats.bootstrap` (percentile intervals, a fixed random generator,
so a report is reproducible). Two groups of runs (a mixture and the 0% baseline) are resampled
independently, each within its own group: the stratified bootstrap of Agarwal et al. (2021,
"Deep RL at the edge of the statistical precipice"), with (env, algo, ratio) as the strata.
With 5 runs an interval is wide; that is the honest answer, and verdicts come from it. Below
:data:`MIN_INTERVAL_RUNS` runs in a group there is no interval (a bootstrap over two runs has
three possible means, and its percentile interval can exclude 0 by chance), so no verdict either.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

N_RESAMPLES = 4000
RNG_SEED = 12345
#: the fewest runs in each group for an interval (and so a verdict)
MIN_INTERVAL_RUNS = 3


@dataclass(frozen=True)
class Estimate:
    """A point estimate with a confidence interval ``[low, high]`` at ``level``."""

    value: float
    low: float
    high: float
    level: float = 0.95
    n: int = 0

    def fmt(self, digits: int = 2) -> str:
        if not np.isfinite(self.value):
            return "n/a"
        f = f"{{:.{digits}f}}"
        if not (np.isfinite(self.low) and np.isfinite(self.high)):
            return f"{f.format(self.value)} [n={self.n}: no interval]"
        return f"{f.format(self.value)} [{f.format(self.low)}, {f.format(self.high)}]"

    def to_dict(self) -> dict[str, float]:
        return {"value": self.value, "low": self.low, "high": self.high, "level": self.level,
                "n": self.n}


NAN = Estimate(float("nan"), float("nan"), float("nan"), 0.95, 0)


def _clean(x: Sequence[float] | np.ndarray) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    finite: np.ndarray = a[np.isfinite(a)]
    return finite


def _rng() -> np.random.Generator:
    return np.random.default_rng(RNG_SEED)


def mean_ci(x: Sequence[float] | np.ndarray, level: float = 0.95) -> Estimate:
    """The mean of ``x`` with a percentile bootstrap interval (a point when all values agree)."""
    a = _clean(x)
    if a.size == 0:
        return NAN
    m = float(a.mean())
    if a.size < MIN_INTERVAL_RUNS:
        return Estimate(m, float("nan"), float("nan"), level, int(a.size))
    if np.all(a == a[0]):
        return Estimate(m, m, m, level, int(a.size))
    r = stats.bootstrap((a,), np.mean, confidence_level=level, n_resamples=N_RESAMPLES,
                        method="percentile", vectorized=True, rng=_rng())
    return Estimate(m, float(r.confidence_interval.low), float(r.confidence_interval.high),
                    level, int(a.size))


def iqm(a: np.ndarray, axis: int = -1) -> np.ndarray:
    """The interquartile mean: the mean of the middle 50% of runs (scipy's 25% trimmed mean,
    Agarwal et al. 2021), robust to a few outlying runs."""
    return np.asarray(stats.trim_mean(a, 0.25, axis=axis))


def iqm_ci(x: Sequence[float] | np.ndarray, level: float = 0.95) -> Estimate:
    """The interquartile mean of ``x`` with a percentile bootstrap interval."""
    a = _clean(x)
    if a.size == 0:
        return NAN
    m = float(iqm(a))
    if a.size < MIN_INTERVAL_RUNS:
        return Estimate(m, float("nan"), float("nan"), level, int(a.size))
    if np.all(a == a[0]):
        return Estimate(m, m, m, level, int(a.size))
    r = stats.bootstrap((a,), iqm, confidence_level=level, n_resamples=N_RESAMPLES,
                        method="percentile", vectorized=True, rng=_rng())
    return Estimate(m, float(r.confidence_interval.low), float(r.confidence_interval.high),
                    level, int(a.size))


def _diff(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    d: np.ndarray = np.mean(a, axis=axis) - np.mean(b, axis=axis)
    return d


def diff_ci(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray,
            level: float = 0.95) -> Estimate:
    """mean(x) - mean(y), each group resampled on its own (stratified bootstrap)."""
    a, b = _clean(x), _clean(y)
    if a.size == 0 or b.size == 0:
        return NAN
    d = float(a.mean() - b.mean())
    if min(a.size, b.size) < MIN_INTERVAL_RUNS:
        return Estimate(d, float("nan"), float("nan"), level, int(min(a.size, b.size)))
    if np.all(a == a[0]) and np.all(b == b[0]):
        return Estimate(d, d, d, level, int(min(a.size, b.size)))
    r = stats.bootstrap((a, b), _diff, confidence_level=level, n_resamples=N_RESAMPLES,
                        method="percentile", vectorized=True, paired=False, rng=_rng())
    return Estimate(d, float(r.confidence_interval.low), float(r.confidence_interval.high),
                    level, int(min(a.size, b.size)))


def _poi(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    a = np.moveaxis(np.asarray(a), axis, -1)
    b = np.moveaxis(np.asarray(b), axis, -1)
    gt = (a[..., :, None] > b[..., None, :]).mean(axis=(-2, -1))
    eq = (a[..., :, None] == b[..., None, :]).mean(axis=(-2, -1))
    p: np.ndarray = gt + 0.5 * eq
    return p


def prob_improvement(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray,
                     level: float = 0.95) -> Estimate:
    """P(X > Y) + P(X = Y)/2 for a run X of group x and a run Y of group y (Mann-Whitney
    U / (n m)), with a stratified bootstrap interval."""
    a, b = _clean(x), _clean(y)
    if a.size == 0 or b.size == 0:
        return NAN
    p = float(_poi(a, b))
    if min(a.size, b.size) < MIN_INTERVAL_RUNS:
        return Estimate(p, float("nan"), float("nan"), level, int(min(a.size, b.size)))
    if np.all(a == a[0]) and np.all(b == b[0]):
        return Estimate(p, p, p, level, int(min(a.size, b.size)))
    r = stats.bootstrap((a, b), _poi, confidence_level=level, n_resamples=N_RESAMPLES,
                        method="percentile", vectorized=True, paired=False, rng=_rng())
    return Estimate(p, float(r.confidence_interval.low), float(r.confidence_interval.high),
                    level, int(min(a.size, b.size)))


def curve_band(values: np.ndarray, level: float = 0.95) -> tuple[np.ndarray, np.ndarray,
                                                                  np.ndarray]:
    """Mean and bootstrap band over runs of a (runs, points) array, point by point."""
    v = np.asarray(values, dtype=float)
    mean = np.nanmean(v, axis=0)
    if v.shape[0] < MIN_INTERVAL_RUNS:
        return mean, mean.copy(), mean.copy()
    rng = _rng()
    idx = rng.integers(0, v.shape[0], size=(N_RESAMPLES // 4, v.shape[0]))
    boot = np.nanmean(v[idx], axis=1)  # (resamples, points)
    alpha = (1 - level) / 2
    return mean, np.nanquantile(boot, alpha, axis=0), np.nanquantile(boot, 1 - alpha, axis=0)


SUPPORTED, NOT_SUPPORTED, INCONCLUSIVE = "supported", "not supported", "inconclusive"


def verdict_greater(d: Estimate) -> str:
    """'supported' when the whole interval of a difference lies above 0, 'not supported' when it
    lies at or below 0 (no improvement, or a loss), else 'inconclusive'."""
    if not (np.isfinite(d.value) and np.isfinite(d.low) and np.isfinite(d.high)):
        return INCONCLUSIVE
    if d.low > 0:
        return SUPPORTED
    if d.high <= 0:
        return NOT_SUPPORTED
    return INCONCLUSIVE
