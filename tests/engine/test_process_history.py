"""An analysis' result depends on its inputs only, not on what the process analysed before
(the term table, the solvers' state and caches are per analysis)."""

from __future__ import annotations

import json
import math

import symseed

from symseed_testkit import without_seconds


def rounding(x, y):  # real-infeasible paths that only float shadows rule out
    if x * 0.7 / 0.7 != x:
        return 1
    if x + y > 0.6 and x <= 0.3 and y < 0.3:
        return 2
    return 3


def trig(p, v):
    if math.cos(3 * p) * 0.0025 + v > 0.01:
        return 0
    if p * p > 1.0:
        return 1
    return 2


def _json(fn, state) -> str:
    r = symseed.partition(fn, state=state, seed=0)
    return json.dumps(without_seconds(r.to_json()), sort_keys=True)


def test_same_json_after_other_analyses():
    rs, ts = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}, {"p": (-1.2, 0.6), "v": (-0.07, 0.07)}
    first = _json(rounding, rs)
    other = _json(trig, ts)
    again = [_json(rounding, rs), _json(rounding, rs)]
    assert again == [first, first]
    assert _json(trig, ts) == other
    assert '"status": "sat"' in first and '"status": "sat"' in other
