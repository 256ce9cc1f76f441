"""Sampling states inside one partition, starting from its witness.

Both samplers work on the partition's *box*: its symbolic variables (real and integer state
variables, and continuous action variables, which are part of a path condition) with their
bounds; enumerated variables stay at the partition's values. Candidates are checked in batches
by a vectorised :class:`~symseed.seeding.condition.Condition`; the caller replays what they
accept.

* :func:`noise` (the paper's method): Gaussian noise around the witness, scale ``noise`` times
  each variable's bound width; integers get the rounded noise (they stay on their lattice). The
  paper's stopping rule: candidates are taken in order until ``k`` are accepted or ``k``
  rejected (outside the bounds or the condition), so one batch of ``2k - 1`` decides it.
* :func:`walk`: ``k`` Markov chains started at the witness whose stationary distribution is
  uniform on the partition, no scale to choose. A real step is hit-and-run: a random direction
  (in coordinates scaled to the bounds), the chord of the bound box along it, and a point drawn
  uniformly on the chord and shrunk towards the current point until it lies in the partition
  (the shrinkage procedure of slice sampling, which keeps the uniform distribution invariant and
  moves along a long thin partition in one step). Half of the real steps take their direction
  from the ensemble (the difference of two other chains' states, as in differential-evolution
  MCMC), which lines up with a long thin partition once the chains have spread. An integer step
  is a Gibbs move: one integer coordinate is redrawn uniformly among the values of its line that
  stay in the partition.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: shrinkage iterations of one hit-and-run step before the chain stays where it is
MAX_SHRINK = 60
#: integer lines longer than this are sampled by a window of this many values around the point
MAX_LINE = 512


@dataclass(frozen=True)
class Box:
    """The symbolic variables of a partition: names, bounds and which are integers."""

    names: tuple[str, ...]
    low: np.ndarray
    high: np.ndarray
    integer: np.ndarray

    def inside(self, x: np.ndarray) -> np.ndarray:
        inside: np.ndarray = np.all((x >= self.low) & (x <= self.high), axis=1)
        return inside


Predicate = Callable[[np.ndarray], np.ndarray]  # (n, d) candidates -> (n,) accepted


def noise(x0: np.ndarray, box: Box, accept: Predicate, *, k: int, scale: float,
          rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """The accepted noisy states (in candidate order) and the number of candidates drawn."""
    n = 2 * k - 1
    width = box.high - box.low
    x = x0 + rng.normal(size=(n, len(x0))) * (scale * width)
    x = np.where(box.integer, np.rint(x), x)
    ok = box.inside(x)
    if ok.any():
        ok[ok] = accept(x[ok])
    acc, rej = np.cumsum(ok), np.cumsum(~ok)
    stop = int(np.argmax((acc >= k) | (rej >= k)))
    return x[: stop + 1][ok[: stop + 1]], stop + 1


def walk(x0: np.ndarray, box: Box, accept: Predicate, *, k: int, steps: int,
         rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """The states of ``k`` chains after ``steps`` moves each, and the candidates evaluated.

    ``x0``: the witness all chains start from, shape ``(d,)``; or the ``k`` chains' current
    states, shape ``(k, d)``, to continue them."""
    x0 = np.asarray(x0, dtype=np.float64)
    d = x0.shape[-1]
    x = x0.copy() if x0.ndim == 2 else np.tile(x0, (k, 1))
    width = box.high - box.low
    real = np.flatnonzero(~box.integer & (width > 0))
    ints = np.flatnonzero(box.integer & (width > 0))
    evaluated = 0
    if len(real) == 0 and len(ints) == 0:
        return x, 0
    for _ in range(steps):
        # a random scan: real hit-and-run or an integer Gibbs move, in proportion to dimensions
        if len(ints) == 0 or (len(real) > 0 and rng.random() < len(real) / (len(real) + len(ints))):
            evaluated += _hit_and_run(x, real, box, width, accept, rng)
        else:
            evaluated += _gibbs(x, int(rng.choice(ints)), box, accept, rng)
    assert x.shape == (k, d)
    return x, evaluated


def _hit_and_run(x: np.ndarray, dims: np.ndarray, box: Box, width: np.ndarray,
                 accept: Predicate, rng: np.random.Generator) -> int:
    m = len(x)
    z = (x[:, dims] - box.low[dims]) / width[dims]  # scaled to [0, 1]
    u = rng.normal(size=(m, len(dims)))
    if m >= 3 and rng.random() < 0.5:
        # an ensemble direction: the difference of two other chains (independent of this
        # chain's state, so the move keeps the uniform distribution); once the chains spread,
        # it points along the partition's long axes
        i = np.arange(m)
        a = (i + 1 + rng.integers(m - 1, size=m)) % m
        b = (a + 1 + rng.integers(m - 1, size=m)) % m
        b = np.where(b == i, (b + 1) % m, b)
        b = np.where(b == a, (b + 1) % m, b)
        diff = z[a] - z[b]
        usable = np.linalg.norm(diff, axis=1) > 1e-12
        u[usable] = diff[usable]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (0.0 - z) / u, (1.0 - z) / u
    lo = np.max(np.where(u != 0, np.minimum(t0, t1), -np.inf), axis=1)
    hi = np.min(np.where(u != 0, np.maximum(t0, t1), np.inf), axis=1)
    lo, hi = np.minimum(lo, 0.0), np.maximum(hi, 0.0)
    todo = np.arange(m)
    evaluated = 0
    for _ in range(MAX_SHRINK):
        if len(todo) == 0:
            break
        t = rng.uniform(lo[todo], hi[todo])
        cand = x[todo].copy()
        cand[:, dims] = box.low[dims] + np.clip(z[todo] + t[:, None] * u[todo], 0.0, 1.0) * width[dims]
        ok = box.inside(cand) & accept(cand)
        evaluated += len(todo)
        x[todo[ok]] = cand[ok]
        neg = t < 0
        lo[todo[~ok & neg]] = t[~ok & neg]
        hi[todo[~ok & ~neg]] = t[~ok & ~neg]
        todo = todo[~ok]
    return evaluated


def _gibbs(x: np.ndarray, j: int, box: Box, accept: Predicate, rng: np.random.Generator) -> int:
    m = len(x)
    lo, hi = int(box.low[j]), int(box.high[j])
    if hi - lo + 1 > MAX_LINE:  # a window around each point (symmetric, so still reversible)
        half = MAX_LINE // 2
        offsets = np.arange(-half, half + 1)
        values = x[:, j:j + 1] + offsets[None, :]
    else:
        values = np.tile(np.arange(lo, hi + 1, dtype=np.float64), (m, 1))
    nv = values.shape[1]
    cand = np.repeat(x, nv, axis=0)
    cand[:, j] = values.reshape(-1)
    ok = box.inside(cand)
    if ok.any():
        ok[ok] = accept(cand[ok])
    ok = ok.reshape(m, nv)
    ok |= values == x[:, j:j + 1]  # the current value always qualifies
    choice = np.array([rng.choice(np.flatnonzero(row)) for row in ok])
    x[:, j] = values[np.arange(m), choice]
    return int(m * nv)
