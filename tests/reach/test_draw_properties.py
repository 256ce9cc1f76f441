"""Properties of random draws as inputs, on Gymnasium's own categorical sampler."""

from __future__ import annotations

import numpy as np
from gymnasium.envs.toy_text.utils import categorical_sample
from hypothesis import given, settings, strategies as st

import symseed
from symseed.engine.libimpl.randomlib import SymbolicGenerator

GEN = SymbolicGenerator("test")


class _Fixed:
    def __init__(self, u: float) -> None:
        self.u = u

    def random(self) -> float:
        return self.u


@settings(max_examples=20, deadline=None)
@given(st.lists(st.integers(0, 4), min_size=1, max_size=5).filter(lambda w: sum(w) > 0),
       st.integers(0, 2**31))
def test_categorical_sample_partitions_by_its_draw(weights, seed):
    p = [w / sum(weights) for w in weights]

    def step(k):
        return int(categorical_sample(p, GEN)) + 10 * k

    r = symseed.partition(step, state={"k": range(0, 1)})
    assert r.complete
    (d,) = r.draws
    got = {pt.returns for pt in r.partitions}
    positive = {i for i, q in enumerate(p) if q > 0}
    # every index of positive probability is a partition; index 0 may also come from the
    # sampler's own quirk (a draw at or above a cumulative sum that rounds below 1.0)
    assert positive <= got <= positive | {0}
    for pt in r.partitions:  # the witness's draw, fed to the plain sampler, gives the same index
        assert int(categorical_sample(p, _Fixed(pt.witness[d.name]))) == pt.returns
    c = r.classifier()
    rng = np.random.default_rng(seed)
    for u in rng.uniform(0.0, 1.0, 50):
        part = c.classify({"k": 0, d.name: float(u)})
        assert part is not None and part.returns == int(categorical_sample(p, _Fixed(float(u))))
