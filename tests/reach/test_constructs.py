"""One test per construct that issue 10 makes symbolic: conversions, the rest of ``math``, numpy's
counterparts, random draws; each partitions completely, its conditions hold on uniform samples,
and the symbolic run returns what the plain run returns (its terms evaluate to those values)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

import symseed
from symseed.errors import UnsupportedConstruct

import reach_helper
from checks import check_partitioning


def f_float_branch(x):
    y = float(x) * 2.0
    return 1 if y > 1.0 else 0


def f_float_of_int(n):
    return 1 if float(n) / 4.0 > 0.5 else 0


def f_np_float64(x):
    return np.float64(x) + 1.0 if x < 0.3 else np.float64(x)


def f_np_float32_branch(x):
    # float32 rounding: reals just below 0.5 round up to 0.5 in float32
    return 1 if np.float32(x) >= np.float32(0.5) else 0


def f_item(x):
    return 1 if np.float64(x).item() > 0.25 else 0


def f_int_trunc(x):
    return (10, 20, 30, 40)[int(x)]


def f_int_trunc_negative(x):
    return int(x) * 3


def f_isfinite(x):
    if not math.isfinite(x) or math.isnan(x) or math.isinf(x):
        return -1
    return 1 if x > 0 else 0


def f_atan2(y, x):
    a = math.atan2(y, x)
    return (1 if a > 1.0 else 0), a


def f_hypot(x, y):
    d = math.hypot(x, y)
    return (1 if d < 0.5 else 0), d


def f_copysign(x, y):
    c = math.copysign(x, y)
    return (1 if c > 0.25 else 0), c


def f_np_arctan2(y, x):
    return 1 if np.arctan2(y, x) < -2.0 else 0


def f_np_hypot(x, y):
    return 1 if np.hypot(x, y) > 0.8 else 0


def f_np_sign(x):
    return int(np.sign(x)) + 1


def f_other_module(y, x):
    """The models reach callees in other modules (``from math import atan2``, ``float``)."""
    h = reach_helper.heading(y, x)
    d = reach_helper.distance(x, y)
    return (1 if h > 0.5 else 0) + (2 if d < 0.7 else 0)


def f_other_module_float32(x):
    return 1 if reach_helper.as_float32(x) > 0.1 else 0


R = (-1.0, 1.0)
CASES = [
    (f_float_branch, {"x": R}, 2),
    (f_float_of_int, {"n": range(0, 5)}, 2),
    (f_np_float64, {"x": R}, 2),
    (f_np_float32_branch, {"x": (0.49999, 0.50001)}, 2),
    (f_item, {"x": R}, 2),
    (f_int_trunc, {"x": (0.0, 3.999)}, 4),
    (f_int_trunc_negative, {"x": (-2.5, 1.5)}, 4),  # int() truncates: -2, -1, 0 (from -1, 1), 1
    (f_isfinite, {"x": R}, 2),
    (f_atan2, {"y": R, "x": R}, None),
    (f_hypot, {"x": R, "y": R}, 2),
    (f_copysign, {"x": R, "y": R}, None),
    (f_np_arctan2, {"y": R, "x": R}, None),
    (f_np_hypot, {"x": R, "y": R}, 2),
    (f_np_sign, {"x": R}, 3),
    (f_other_module, {"y": R, "x": R}, None),
    (f_other_module_float32, {"x": R}, 2),
]


@pytest.mark.parametrize("fn,state,count", CASES, ids=[c[0].__name__ for c in CASES])
def test_construct_is_symbolic_and_agrees_with_the_plain_run(fn, state, count):
    r = symseed.partition(fn, state=state)
    if count is not None:
        assert len(r.partitions) == count, [p.condition for p in r.partitions]
    check_partitioning(r, samples=60, plain=fn)


def test_float_conversion_feeding_a_branch_is_partitioned_exactly():
    r = symseed.partition(f_float_branch, state={"x": (-1.0, 1.0)})
    assert sorted(p.condition for p in r.partitions) == ["x * 2.0 <= 1.0", "x * 2.0 > 1.0"]
    assert sorted(p.returns for p in r.partitions) == [0, 1]


def test_float32_rounding_is_modelled_in_a_branch():
    """np.float32(x) >= 0.5 holds for reals a little below 0.5 (they round up): the partition's
    witness may lie below 0.5, and no sample near the boundary is misclassified."""
    r = symseed.partition(f_np_float32_branch, state={"x": (0.4999999, 0.5000001)})
    assert r.complete and len(r.partitions) == 2
    c = r.classifier()
    for x in np.linspace(0.4999999, 0.5000001, 201):
        p = c.classify({"x": float(x)})
        assert p is not None and p.returns == f_np_float32_branch(float(x)), x


def test_int_of_a_real_decides_each_integer_value():
    r = symseed.partition(f_int_trunc, state={"x": (0.0, 3.999)})
    assert sorted(p.returns for p in r.partitions) == [10, 20, 30, 40]


def test_atan2_quadrants():
    r = symseed.partition(f_atan2, state={"y": R, "x": R})
    # x > 0; x < 0 and y >= 0; x < 0 and y < 0; x == 0 and y > 0 / y < 0 / y == 0 (zero measure)
    assert r.complete
    on_axis = sorted(p.witness["y"] for p in r.partitions if p.witness["x"] == 0.0)
    assert len(r.partitions) == 7 and len(on_axis) == 3 and on_axis[1] == 0.0
    check_partitioning(r, samples=100, plain=f_atan2)


def test_copysign_of_negative_zero_is_refused_not_guessed():
    def f(x, y):
        return math.copysign(x, y - y) > 0  # y - y is +0.0 always: fine

    r = symseed.partition(f, state={"x": R, "y": R})
    assert r.complete

    def g(x, y):
        return math.copysign(x, -(y * 0.0)) > 0  # -0.0 for y >= 0

    with pytest.raises(UnsupportedConstruct, match="negative zero"):
        symseed.partition(g, state={"x": R, "y": (0.0, 1.0)})


# --------------------------------------------------------------------------- random draws


def f_random_module(x):
    if random.random() < 0.25:
        return x + 1.0
    return x


def f_random_choice(n):
    k = random.randint(0, 2)
    return n + k


def test_random_random_is_an_input():
    r = symseed.partition(f_random_module, state={"x": R})
    assert len(r.partitions) == 2 and len(r.draws) == 1
    d = r.draws[0]
    assert d.name.startswith("draw0_random_test_constructs_L") and (d.low, d.high) == (0.0, math.nextafter(1.0, 0.0))
    conds = sorted(p.condition for p in r.partitions)
    assert conds == [f"{d.name} < 0.25", f"{d.name} >= 0.25"]
    for p in r.partitions:  # the witness gives the draw; replay feeds it back
        assert d.name in p.witness
        assert (p.witness[d.name] < 0.25) == (p.returns == p.witness["x"] + 1.0)
    check_partitioning(r, samples=100)


def test_randint_is_an_integer_input_decided_value_by_value():
    r = symseed.partition(f_random_choice, state={"n": range(0, 3)})
    assert r.complete
    assert [v.type for v in r.draws] == ["int"] and (r.draws[0].low, r.draws[0].high) == (0, 2)
    check_partitioning(r, samples=50)


def test_plain_random_is_untouched_outside_an_analysis():
    random.seed(3)
    a = random.random()
    symseed.partition(f_random_module, state={"x": R})
    random.seed(3)
    assert random.random() == a and random.random is not None


def f_draw_against_state(x):
    if random.random() < x:
        return 1
    return 0


def test_seeds_of_a_partitioning_with_draws_keep_their_witness_draws():
    from symseed.seeding import make_seeds

    r = symseed.partition(f_draw_against_state, state={"x": (0.0, 1.0)})
    assert len(r.partitions) == 2 and r.complete
    seeds = make_seeds(r, k=8, seed=0)
    assert len(seeds.seeds) > len(r.partitions)
    c = r.classifier()
    d = r.draws[0].name
    for s in seeds.seeds:  # each seed, with its partition's witness draw, stays on the path
        p = r.partitions[s.partition]
        assert c.classify({**s.state, d: p.witness[d]}) is p
