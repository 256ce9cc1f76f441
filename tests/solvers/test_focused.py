"""The focused search (symseed.solvers.numeric.focused): thin regions in a corner of the box,
which uniform sampling misses, are found; its points satisfy the condition; it is
deterministic; and it stops without a point where there is none."""

from __future__ import annotations

import numpy as np

from symseed.core import terms as T
from symseed.solvers.compiled import predicate_fn
from symseed.solvers.numeric import Box, _sample, focused

X, Y, Z = (T.mk_var(n, T.REAL) for n in "xyz")
BOX = Box(("x", "y", "z"), (-1.0, -1.0, -10.0), (1.0, 1.0, 10.0), (False, False, False))
C = T.mk_const


def _corner() -> list[T.Term]:
    """x > 0.999, y < -0.999, z > 9.99 and sin(3z) < -0.9 (it is about -0.99 there): a corner
    of 5e-4 x 5e-4 x 5e-4 of the box's widths, about 1e-10 of its volume."""
    return [T.mk_cmp("gt", X, C(0.999)), T.mk_cmp("lt", Y, C(-0.999)), T.mk_cmp("gt", Z, C(9.99)),
            T.mk_cmp("lt", T.mk_fn("sin", T.mk_mul(C(3.0), Z)), C(-0.9))]


def _holds(lits, pt) -> bool:
    return bool(predicate_fn(lits)({k: np.array([v]) for k, v in pt.items()})[0])


def test_uniform_sampling_misses_the_corner():
    lits = _corner()
    pts = _sample(BOX, np.random.default_rng(0), 100_000, None, 1.0)
    assert not predicate_fn(lits)(pts).any()


def test_finds_a_thin_corner_region_and_every_point_holds():
    lits = _corner()
    got = list(focused(lits, BOX, np.random.default_rng(0)))
    assert 1 <= len(got) <= 4
    assert all(_holds(lits, p) for p in got)
    assert all(p["x"] > 0.999 and p["y"] < -0.999 and p["z"] > 9.99 for p in got)


def test_the_same_seed_gives_the_same_points():
    lits = _corner()
    a = list(focused(lits, BOX, np.random.default_rng(7)))
    b = list(focused(lits, BOX, np.random.default_rng(7)))
    assert a == b and a


def test_starts_lead_into_a_region_away_from_the_faces():
    """A small ball around (0.3, -0.2, 1.234): from a start near it the search lands inside."""
    d2 = T.mk_add(T.mk_add(T.mk_mul(T.mk_sub(X, C(0.3)), T.mk_sub(X, C(0.3))),
                           T.mk_mul(T.mk_add(Y, C(0.2)), T.mk_add(Y, C(0.2)))),
                  T.mk_mul(T.mk_sub(Z, C(1.234)), T.mk_sub(Z, C(1.234))))
    lits = [T.mk_cmp("lt", d2, C(1e-8))]
    got = list(focused(lits, BOX, np.random.default_rng(0), starts=[{"x": 0.31, "y": -0.19, "z": 1.2}]))
    assert got and all(_holds(lits, p) for p in got)


def test_no_point_where_the_condition_is_empty():
    lits = [T.mk_cmp("gt", X, C(0.5)), T.mk_cmp("lt", X, C(0.25))]
    assert list(focused(lits, BOX, np.random.default_rng(0))) == []


def test_a_box_as_wide_as_the_float_range_gives_finite_points_inside_it():
    big = Box(("x",), (-1.7e308,), (1.7e308,), (False,))
    lits = [T.mk_cmp("gt", T.mk_fn("sin", X), C(0.9)), T.mk_cmp("gt", X, C(1e300))]
    got = list(focused(lits, big, np.random.default_rng(0)))
    assert got and all(1e300 < p["x"] <= 1.7e308 and _holds(lits, p) for p in got)


def test_integer_variables_stay_on_their_lattice():
    ib = Box(("x", "n"), (-1.0, 0.0), (1.0, 1000.0), (False, True))
    n = T.mk_var("n", T.INT)
    lits = [T.mk_cmp("gt", T.mk_mul(T.mk_to_real(n), X), C(999.0))]
    got = list(focused(lits, ib, np.random.default_rng(0)))
    assert got and all(isinstance(p["n"], int) and p["n"] * p["x"] > 999.0 for p in got)
