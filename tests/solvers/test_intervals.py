"""Interval enclosures and contraction: sound for the reals and for float64 runs alike."""

from __future__ import annotations

import mpmath
import numpy as np
from hypothesis import given, settings, strategies as st

from symseed.core import terms as T
from symseed.solvers import intervals
from symseed.solvers.evaluate import _values

x = T.mk_var("ix", T.REAL)
y = T.mk_var("iy", T.REAL)
BOX = {"ix": (-2.0, 3.0), "iy": (0.25, 1.5)}
CONSTS = [0.1, 0.7, 1.8, 3.0, -0.45]


def c(v: float) -> T.Term:
    return T.mk_const(v)


def _term(draw, depth: int) -> T.Term:
    if depth == 0 or draw(st.booleans()):
        return draw(st.sampled_from([x, y, c(draw(st.sampled_from(CONSTS)))]))
    op = draw(st.sampled_from(["add", "sub", "mul", "div", "neg", "cos", "sin"]))
    a = _term(draw, depth - 1)
    if op in ("cos", "sin"):
        return T.mk_fn(op, a)
    if op == "neg":
        return T.mk_neg(a)
    b = _term(draw, depth - 1)
    if op == "div":
        b = T.mk_add(T.mk_mul(b, b), c(0.5))  # never 0
    return {"add": T.mk_add, "sub": T.mk_sub, "mul": T.mk_mul, "div": T.mk_div}[op](a, b)


@st.composite
def literals(draw):
    out = []
    for _ in range(draw(st.integers(1, 3))):
        t = _term(draw, 3)
        op = draw(st.sampled_from(["lt", "le", "gt", "ge"]))
        lit = T.mk_cmp(op, t, c(draw(st.sampled_from(CONSTS))))
        if not lit.is_const and lit.variables():
            out.append(lit)
    return out


def _holds_float(lits, pts):
    with np.errstate(all="ignore"):
        val = _values(lits, pts, is_np=True)
    n = len(pts["ix"])
    return np.logical_and.reduce([np.broadcast_to(np.asarray(val[l.id], dtype=bool), (n,)) for l in lits])


def _holds_real(lits, px, py):
    with mpmath.workdps(40):
        val = _values(lits, {"ix": mpmath.mpf(px), "iy": mpmath.mpf(py)}, is_np=False)
    return all(bool(val[l.id]) for l in lits)


@settings(max_examples=60, deadline=None)
@given(literals(), st.integers(0, 2**31))
def test_contraction_keeps_every_point_that_satisfies_the_literals(lits, seed):
    if not lits:
        return
    rng = np.random.default_rng(seed)
    pts = {"ix": rng.uniform(*BOX["ix"], 400), "iy": rng.uniform(*BOX["iy"], 400)}
    # points exactly on the literals' thresholds are where rounding matters most
    pts["ix"][:20] = [0.1, 0.7, 1.8, 3.0, -0.45] * 4
    got = intervals.contract(lits, BOX)
    ok = _holds_float(lits, pts)
    for i in np.flatnonzero(ok):
        px, py = float(pts["ix"][i]), float(pts["iy"][i])
        assert got is not None, (lits, px, py)
        assert got["ix"][0] <= px <= got["ix"][1] and got["iy"][0] <= py <= got["iy"][1]
    for i in range(0, 400, 40):  # the exact (real) semantics too, on a few points
        px, py = float(pts["ix"][i]), float(pts["iy"][i])
        if _holds_real(lits, px, py):
            assert got is not None and got["ix"][0] <= px <= got["ix"][1]
    for lit in lits:  # decide: never "false" where the literal holds, never "true" where not
        verdict = intervals.decide(lit, BOX)
        one = _holds_float([lit], pts)
        if verdict is False:
            assert not one.any()
        if verdict is True:
            assert one.all()


def test_contraction_proves_what_the_solver_needed_refinement_for():
    # Safari Car: p > 0.6 and the clamped velocity v' > 0.07, then p + 0.07 >= 2.4 (needs the
    # range of cos(3 (p - 1.8)) over p in [2.33, 2.4])
    p, v = T.mk_var("p", T.REAL), T.mk_var("v", T.REAL)
    vn = T.mk_sub(T.mk_sub(v, c(0.001)), T.mk_mul(c(0.0025), T.mk_fn("cos", T.mk_mul(c(3.0), T.mk_sub(p, c(1.8))))))
    lits = [T.mk_cmp("gt", p, c(0.6)), T.mk_cmp("gt", vn, c(0.07)), T.mk_cmp("ge", T.mk_add(p, c(0.07)), c(2.4))]
    box = {"p": (-1.2, 2.4), "v": (-0.07, 0.07)}
    assert intervals.contract(lits, box) is None
    # without the last literal the path is feasible: the box stays non-empty and keeps v > 0.0685
    got = intervals.contract(lits[:2], box)
    assert got is not None and 0.0684 < got["v"][0] < 0.07 and got["p"][0] == 0.6  # exact bounds stay exact


def test_contraction_rounds_integer_bounds_inward_and_sees_empty_integer_ranges():
    k = T.mk_var("ik", T.INT)
    box = {"ik": (0.0, 10.0)}
    got = intervals.contract([T.mk_cmp("gt", T.mk_mul(k, T.mk_const(2)), T.mk_const(7))], box)
    assert got is not None and got["ik"] == (4, 10)
    both = [T.mk_cmp("gt", k, T.mk_const(3)), T.mk_cmp("lt", T.mk_mul(k, T.mk_const(2)), T.mk_const(8))]
    assert intervals.contract(both, box) is None


k = T.mk_var("ik", T.INT)
j = T.mk_var("ij", T.INT)
INT_BOX = {"ik": (-3.0, 4.0), "ij": (1.0, 6.0)}


def test_an_integer_term_s_enclosure_has_integer_ends():
    """Issue 18: the enclosures' outward widening gave x - 1 over x in [1, 6] the lower end
    -5e-324, so the bound check x - 1 < 0 was never refuted without a solver."""
    below = T.mk_cmp("lt", T.mk_sub(j, T.mk_const(1)), T.mk_const(0))
    assert intervals.enclosures([below], INT_BOX)[below.args[0].id] == (0.0, 5.0)
    assert intervals.decide(below, INT_BOX) is False
    assert intervals.decide(T.mk_cmp("le", T.mk_mul(j, T.mk_const(5)), T.mk_const(30)), INT_BOX) is True


@st.composite
def int_literals(draw):
    def term(depth: int) -> T.Term:
        if depth == 0 or draw(st.booleans()):
            return draw(st.sampled_from([k, j, T.mk_const(draw(st.integers(-4, 7)))]))
        op = draw(st.sampled_from(["add", "sub", "mul", "neg", "idiv", "mod", "floor"]))
        a = term(depth - 1)
        if op == "neg":
            return T.mk_neg(a)
        if op == "floor":  # a real quotient, floored: an integer term of real operands
            return T.mk_floor(T.mk_div(a, T.mk_const(draw(st.sampled_from([2, 3, -4])))))
        b = T.mk_const(draw(st.sampled_from([2, 3, -4]))) if op in ("idiv", "mod") else term(depth - 1)
        return {"add": T.mk_add, "sub": T.mk_sub, "mul": T.mk_mul, "idiv": T.mk_idiv, "mod": T.mk_mod}[op](a, b)

    t = term(3)
    return T.mk_cmp(draw(st.sampled_from(["lt", "le", "gt", "ge", "eq", "ne"])), t,
                    T.mk_const(draw(st.integers(-6, 9))))


@settings(max_examples=150, deadline=None)
@given(int_literals())
def test_decide_is_right_on_integer_literals_at_every_point_of_an_integer_box(lit):
    if lit.is_const:
        return
    verdict = intervals.decide(lit, INT_BOX)
    truth = {bool(_values([lit], {"ik": a, "ij": b}, is_np=False)[lit.id])
             for a in range(-3, 5) for b in range(1, 7)}
    if verdict is not None:
        assert truth == {verdict}, (T.to_infix(lit), verdict, truth)
