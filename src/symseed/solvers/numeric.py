"""Numeric search for points on a path condition (in the spirit of XSat): minimise the summed
distance-to-satisfaction over the variable box, by vectorised sampling and then local search.

It proposes candidates only; the explorer keeps a candidate only if running the program on it
follows the path.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from symseed.core import terms as T
from symseed.solvers.compiled import violation_fn


@dataclass(frozen=True)
class Box:
    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    integer: tuple[bool, ...]


def midpoint(lo: float, hi: float) -> float:
    """The middle of [lo, hi], computed without overflow (lo + hi can exceed the float range)."""
    m = lo / 2 + hi / 2
    return min(max(m, lo), hi)


def _sample(box: Box, rng: np.random.Generator, n: int, center: Mapping[str, float] | None,
            scale: float) -> dict[str, np.ndarray]:
    """Points in the box (never outside it, never inf or nan, even for bounds near the float64
    limit, where ``hi - lo`` overflows)."""
    pts: dict[str, np.ndarray] = {}
    with np.errstate(all="ignore"):
        for name, lo, hi, is_int in zip(box.names, box.low, box.high, box.integer):
            span = hi - lo  # inf near the float64 limit: then scaled halves
            if center is not None and name in center:
                sd = scale * span + 1e-300 if math.isfinite(span) else 2 * scale * (hi / 2 - lo / 2)
                x = float(center[name]) + rng.normal(0.0, sd, n)
            else:
                u = rng.uniform(0.0, 1.0, n)
                x = lo + span * u if math.isfinite(span) else lo * (1 - u) + hi * u
            x = np.clip(np.nan_to_num(x, nan=midpoint(lo, hi), posinf=hi, neginf=lo), lo, hi)
            pts[name] = np.clip(np.rint(x), lo, hi).astype(np.int64) if is_int else x
    return pts


def candidates(lits: Sequence[T.Term], box: Box, rng: np.random.Generator,
               hint: Mapping[str, float] | None = None, rounds: int = 4,
               batch: int = 4096, local: int = 2,
               stop: Callable[[], bool] | None = None) -> Iterator[dict[str, float | int]]:
    """Points likely to satisfy ``lits``, best first: sampled points with zero violation, then
    the results of local minimisation from the best samples. ``stop()`` true ends the search
    (checked between batches and during local minimisation)."""
    stop = stop or (lambda: False)
    lits = list(lits)
    batch_fn = violation_fn(lits)
    names = box.names
    best: list[tuple[float, dict[str, float | int]]] = []
    yielded = 0
    for r in range(rounds):
        if stop():
            return
        if hint is not None and r % 2 == 1:
            pts = _sample(box, rng, batch, hint, scale=10.0 ** -(r + 1))
        else:
            pts = _sample(box, rng, batch, None, 1.0)
        score = batch_fn(pts)
        order = np.argsort(score, kind="stable")
        for i in order[:8]:
            p = {k: (int(v[i]) if box.integer[j] else float(v[i])) for j, (k, v) in enumerate(pts.items())}
            if score[i] == 0.0 and yielded < 16:
                yielded += 1
                yield p
            best.append((float(score[i]), p))
    best.sort(key=lambda sp: sp[0])
    real_idx = [j for j, is_int in enumerate(box.integer) if not is_int]
    if not real_idx:
        return
    from scipy.optimize import minimize  # imported on first use: it costs ~0.5 s
    lo = np.array([box.low[j] for j in real_idx])
    hi = np.array([box.high[j] for j in real_idx])
    one_fn = violation_fn(lits, scalar=True)
    for _score, p in best[:local]:
        fixed = dict(p)

        # called only by this iteration's minimize, below: it sees this start's values
        def f(x: np.ndarray) -> float:
            if stop():
                raise _Stop
            x = np.clip(x, lo, hi)
            pt = dict(fixed)  # noqa: B023
            for j, xv in zip(real_idx, x.tolist()):
                pt[names[j]] = xv
            return one_fn(pt)

        x0 = np.array([p[names[j]] for j in real_idx], dtype=float)
        try:
            with np.errstate(all="ignore"):
                res = minimize(f, x0, method="Nelder-Mead",
                               options={"xatol": 1e-15, "fatol": 0.0, "maxiter": 150 * len(real_idx)})
        except _Stop:
            return
        x = np.clip(np.nan_to_num(res.x, nan=0.0), lo, hi)
        q = dict(fixed)
        for j, xv in zip(real_idx, x):
            q[names[j]] = float(xv)
        yield q


class _Stop(Exception):
    pass


def float_neighbours(point: Mapping[str, float | int], box: Box, rng: np.random.Generator,
                     count: int = 12) -> Iterator[dict[str, float | int]]:
    """The point moved by a few units in the last place, variable by variable and jointly."""
    reals = [(j, n) for j, n in enumerate(box.names) if not box.integer[j] and n in point]
    for steps in (1, 2, 4, 16, 256):
        for j, name in reals:
            for direction in (1.0, -1.0):
                q = dict(point)
                x = float(point[name])
                for _ in range(steps):
                    x = math.nextafter(x, direction * math.inf)
                q[name] = min(max(x, box.low[j]), box.high[j])
                yield q
    for _ in range(count):
        q = dict(point)
        for j, name in reals:
            x = float(point[name])
            k = int(rng.integers(-64, 65))
            for _ in range(abs(k)):
                x = math.nextafter(x, math.copysign(math.inf, k))
            q[name] = min(max(x, box.low[j]), box.high[j])
        yield q


def focused(lits: Sequence[T.Term], box: Box, rng: np.random.Generator,
            starts: Sequence[Mapping[str, float | int]] = (), batch: int = 4096, rounds: int = 10,
            elite: int = 256, patience: int = 2, stop: Callable[[], bool] | None = None
            ) -> Iterator[dict[str, float | int]]:
    """Points likely to satisfy ``lits``, for thin regions that uniform sampling misses: a
    cross-entropy search over the box (vectorised, through the compiled condition). The first
    population mixes uniform points, points near the box's faces (where clipped and wrapped
    values live) and points around ``starts`` (e.g. witnesses of runs that share most of the
    path) at several scales; each later one is drawn around the best points so far, with their
    spread. Zero-violation points are yielded as found, at most 4 per round; the search ends
    after ``rounds`` rounds, or ``patience`` in a row that did not lower the best violation by 1%."""
    stop = stop or (lambda: False)
    fn = violation_fn(list(lits))
    names = box.names
    lo, hi = np.array(box.low, dtype=float), np.array(box.high, dtype=float)
    ints = np.array(box.integer, dtype=bool)
    d = len(names)
    # the search runs in the unit cube (z), mapped onto the box without overflow near the
    # float64 limits (where hi - lo is inf)
    with np.errstate(all="ignore"):
        half = np.where(hi > lo, hi / 2 - lo / 2, 1.0)
        s = np.array([[float(p[n]) for n in names] for p in starts], dtype=float).reshape(-1, d)
        s = np.clip((s / 2 - lo / 2) / half, 0.0, 1.0)

    def points(z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        z = np.clip(np.nan_to_num(z, nan=0.5), 0.0, 1.0)
        x: npt.NDArray[np.float64] = np.clip(lo * (1 - z) + hi * z, lo, hi)
        if ints.any():
            x[:, ints] = np.clip(np.rint(x[:, ints]), lo[ints], hi[ints])
        return x

    q = batch // 4
    z = rng.uniform(0.0, 1.0, (batch, d))
    # near the faces, per variable: the low one, the high one or anywhere, at depths from 1e-4
    # to 0.2 of the width (log-uniform); corners where several variables are extreme included
    face = slice(q, 3 * q) if len(s) else slice(q, batch)
    m = z[face].shape[0]
    edge = 10.0 ** rng.uniform(-4.0, math.log10(0.2), (m, d))
    side = rng.choice(3, size=(m, d), p=[0.375, 0.375, 0.25])
    z[face] = np.where(side == 0, edge, np.where(side == 1, 1.0 - edge, z[face]))
    if len(s):
        k = batch - 3 * q
        c = s[rng.integers(0, len(s), k)]
        scale = 10.0 ** -rng.integers(1, 7, (k, 1)).astype(float)
        z[3 * q:] = c + rng.normal(0.0, 1.0, (k, d)) * scale
    best_z = np.empty((0, d))
    best_v = np.empty(0)
    stale = 0
    for _ in range(rounds):
        if stop():
            return
        z = np.clip(np.nan_to_num(z, nan=0.5), 0.0, 1.0)
        x = points(z)
        v = fn({n: x[:, j] for j, n in enumerate(names)})
        hits = np.flatnonzero(v == 0.0)
        for i in hits[:4]:
            yield {n: (int(x[i, j]) if ints[j] else float(x[i, j])) for j, n in enumerate(names)}
        if len(hits):
            return
        allz, allv = np.vstack([best_z, z]), np.concatenate([best_v, v])
        order = np.argsort(allv, kind="stable")[:elite]
        improved = not len(best_v) or allv[order[0]] < best_v[0] * 0.99  # by 1% at least
        best_z, best_v = allz[order], allv[order]
        stale = 0 if improved else stale + 1
        if stale >= patience or not np.isfinite(best_v[0]):
            return
        sd = np.maximum(best_z.std(axis=0), 1e-12)
        c = best_z[rng.integers(0, len(best_z), batch)]
        shrink = 10.0 ** -rng.integers(0, 4, (batch, 1)).astype(float)
        z = c + rng.normal(0.0, 1.0, (batch, d)) * sd * shrink
