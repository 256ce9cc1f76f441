"""Shared checks of a partitioning: complete, every witness replays (draws included), uniform
samples of the state, the action and the random draws never take an unlisted path, and the
symbolic run agrees with the plain one."""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.engine.explorer import concrete
from symseed.solvers.evaluate import exact_delta


def _sample(v: Any, rng: np.random.Generator) -> Any:
    if v.type == "int":
        return int(rng.integers(int(v.low), int(v.high) + 1))
    return float(rng.uniform(v.low, v.high))


def combos(r) -> list[dict]:
    enumerated = [v for v in r.action + r.state if not v.symbolic]
    return [dict(zip([v.name for v in enumerated], vals))
            for vals in itertools.product(*(v.values for v in enumerated))] or [{}]


def check_partitioning(r, samples: int = 200, seed: int = 0,
                       plain: Callable[..., Any] | None = None) -> int:
    """Asserts completeness and soundness; returns the number of sampled runs."""
    assert r.complete, [u.reason for u in r.unknown][:3]
    c = r.classifier()
    draw_names = {v.name for v in r.draws}
    for p in r.partitions:
        assert set(p.witness) - set(r.state_names) - {v.name for v in r.action} <= draw_names
        assert c.classify(dict(p.witness), dict(p.action)) is p, (p.id, p.condition, p.witness)
    rng = np.random.default_rng(seed)
    symbolic = [v for v in r.state + r.action if v.symbolic] + list(r.draws)
    n = 0
    for _ in range(samples):
        point = {v.name: _sample(v, rng) for v in symbolic}
        for combo in combos(r):
            got = c.classify({**point, **combo}, combo)
            assert got is not None and got != "unknown", (point, combo)
            used = {k: point[k] for k in got.witness if k in point}
            holds, delta = exact_delta(list(got.literals), {**used, **combo})
            assert holds or delta < 1e-9, (got.condition, point, delta)
            n += 1
            if plain is not None:
                args = [({**point, **combo})[v.name] for v in r.state + r.action]
                _run, out, _cut = c.runner.run({**point, **combo})
                want = plain(*args)
                assert _same(concrete(out), want), (point, concrete(out), want)
                _terms_agree(out, {**point, **combo})
    return n


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a):
        return bool(np.isnan(b))
    return bool(a == b) and type(np.asarray(a).item()) is type(np.asarray(b).item())


def _terms_agree(out: Any, point: dict) -> None:
    """Each symbolic value returned: its term, evaluated exactly at the point, is its concrete
    value (to float64 accuracy)."""
    from symseed.engine.proxy import SymNum

    for x in (out if isinstance(out, (tuple, list)) else (out,)):
        if isinstance(x, SymNum) and x.t.variables():
            c = float(x.c)
            _holds, delta = exact_delta([T.mk_cmp("eq", x.t, T.mk_const(c))], point)
            assert delta <= 1e-12 * max(1.0, abs(c)), (T.to_infix(x.t), c, delta)
