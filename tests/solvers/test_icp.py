"""Interval constraint propagation (symseed.solvers.icp, .enclosures) and the term compiler
(symseed.solvers.compiled): golden answers on tiny conditions, enclosures that hold the float64
values, compiled functions that agree with the interpreter."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings, strategies as st

from symseed.core import enclosures as E, ops, terms as T
from symseed.solvers.compiled import predicate_fn, values_fn, violation_fn
from symseed.solvers.evaluate import _values, _violation
from symseed.solvers.icp import Search
from symseed.solvers.numeric import Box

X, Y = T.mk_var("x", T.REAL), T.mk_var("y", T.REAL)
BOX = Box(("x", "y"), (-3.0, -3.0), (3.0, 3.0), (False, False))
C = T.mk_const
F32 = lambda t: T.mk_round("float32", t)  # noqa: E731


def _run(lits, box=BOX, **kw):
    s = Search(lits, box, **kw)
    pts = list(s)
    return s.outcome, pts


def _holds(lits, pt):
    env = {k: np.array([v]) for k, v in pt.items()}
    return bool(predicate_fn(lits)(env)[0])


def test_refutes_what_z3_cannot_decide():
    """sin(x) * cos(y) > 1.0001: z3 abstracts sin and cos and finds a model; intervals refute
    it on the first box."""
    lit = T.mk_cmp("gt", T.mk_mul(T.mk_fn("sin", X), T.mk_fn("cos", Y)), C(1.0001))
    out, pts = _run([lit])
    assert out.status == "infeasible" and pts == [] and out.boxes == 1


def test_finds_a_witness_of_a_thin_feasible_condition():
    """sin(x) * cos(y) > 0.9999 holds only near (pi/2 + 2k pi, 2k pi): the first candidates
    (points of boxes where it holds everywhere, or samples inside the undecided boxes) satisfy
    it in float64; the delta-feasible boxes' midpoints come last."""
    lit = T.mk_cmp("gt", T.mk_mul(T.mk_fn("sin", X), T.mk_fn("cos", Y)), C(0.9999))
    out, pts = _run([lit], max_candidates=4)
    assert out.status == "open" and out.certain_boxes > 0
    assert len(pts) >= 4 and all(_holds([lit], p) for p in pts[:4])
    assert all(abs(p["x"] - math.pi / 2) < 0.02 and abs(p["y"]) < 0.02 for p in pts[:4])


def test_a_wrap_that_rounding_cannot_reach_is_refuted_exactly():
    """Gymnasium's wrap(): x > pi and then x - 2pi < -pi. Real-infeasible; in float64 the
    nearest x above pi gives x - 2pi = -pi + ulp exactly, so it is float-infeasible too, and
    proving it needs exact sums and strict comparisons on floats (HC4 on one box)."""
    e = T.mk_add(X, T.mk_mul(C(0.3), Y))
    lits = [T.mk_cmp("gt", e, C(math.pi)), T.mk_cmp("lt", T.mk_sub(e, C(2 * math.pi)), C(-math.pi))]
    assert _run(lits)[0].status == "infeasible"
    e32 = F32(T.mk_add(X, F32(T.mk_mul(C(0.3), Y))))  # the same in float32 arithmetic
    lits32 = [T.mk_cmp("gt", e32, C(math.pi)),
              T.mk_cmp("lt", F32(T.mk_sub(e32, C(2 * math.pi))), C(-math.pi))]
    assert _run(lits32)[0].status == "infeasible"


def test_a_float_rounding_path_is_not_refuted():
    """x * 0.7 / 0.7 != x over the reals never holds, yet a tenth of all float64 x in [-1, 1]
    take it: propagation must not prune those (it proves only float64-infeasibility)."""
    box = Box(("x",), (-1.0,), (1.0,), (False,))
    x = T.mk_var("x", T.REAL)
    lit = T.mk_cmp("ne", T.mk_div(T.mk_mul(x, C(0.7)), C(0.7)), x)
    out, pts = _run([lit], box, max_boxes=4000, probe_every=1)
    assert out.status != "infeasible"
    assert pts and all(p["x"] * 0.7 / 0.7 != p["x"] for p in pts[:3])  # found, and they do


def test_division_by_an_interval_holding_zero_is_never_refuted():
    """1 / x > 1e6 holds for tiny positive x: the box [-1, 1] divides by an interval with 0."""
    box = Box(("x",), (-1.0,), (1.0,), (False,))
    x = T.mk_var("x", T.REAL)
    lit = T.mk_cmp("gt", T.mk_div(C(1.0), x), C(1e6))
    out, pts = _run([lit], box, max_boxes=5000)
    assert out.status != "infeasible"
    assert any(_holds([lit], p) for p in pts)


def test_the_centred_form_prunes_sooner():
    """x * (1 - x) > 0.2501 on [0, 1] (its maximum is 0.25): both refute it; the centred
    form, quadratic in the width, with far fewer boxes."""
    box = Box(("x",), (0.0,), (1.0,), (False,))
    x = T.mk_var("x", T.REAL)
    lit = T.mk_cmp("gt", T.mk_mul(x, T.mk_sub(C(1.0), x)), C(0.2501))
    a, _ = _run([lit], box, centred=True)
    b, _ = _run([lit], box, centred=False)
    assert a.status == b.status == "infeasible"
    assert a.boxes * 3 < b.boxes


def test_integer_variables_are_split_on_integers():
    """k*k == 49 with k in -20..20: only k = +-7; x*x == 50 has no integer solution."""
    k = T.mk_var("k", T.INT)
    box = Box(("k",), (-20.0,), (20.0,), (True,))
    out, pts = _run([T.mk_cmp("eq", T.mk_mul(k, k), C(49))], box)
    assert sorted(p["k"] for p in pts) == [-7, 7]
    assert _run([T.mk_cmp("eq", T.mk_mul(k, k), C(50))], box)[0].status == "infeasible"


K = T.mk_var("k", T.INT)
GRID = Box(("k",), (0.0,), (26.0,), (True,))  # an Office World coordinate


def test_an_integer_modulo_refutes_what_its_range_excludes():
    """k % 3 != 0 and k - 1 < 0 on 0..26: only k = 0 is below 1, and 0 % 3 is 0 (Office
    World's move up: its next row k - 1 was not proven inside the bounds without an
    enclosure of %); k // 3 == 9 has no k in 0..26 either."""
    lits = [T.mk_cmp("ne", T.mk_mod(K, C(3)), C(0)), T.mk_cmp("lt", T.mk_sub(K, C(1)), C(0))]
    out, pts = _run(lits, GRID)
    assert out.status == "infeasible" and pts == [] and out.unsupported == ()
    assert _run([T.mk_cmp("eq", T.mk_idiv(K, C(3)), C(9))], GRID)[0].status == "infeasible"
    out, pts = _run([T.mk_cmp("eq", T.mk_mod(K, C(3)), C(2))], GRID, max_candidates=20)
    assert out.status == "open" and sorted({p["k"] for p in pts}) == list(range(2, 27, 3))


def test_an_integer_box_is_checked_again_after_rounding_to_integers():
    """k != 26 and k - 1 + 1 == 26: contraction leaves k within an ulp of 26, rounding to
    the integers makes it the point 26, where k != 26 fails: refuted (a regression: the
    point was kept as a delta-feasible box and its candidate never replayed)."""
    lits = [T.mk_cmp("ne", K, C(26)), T.mk_cmp("eq", T.mk_add(T.mk_sub(K, C(1)), C(1)), C(26))]
    out, pts = _run(lits, GRID)
    assert out.status == "infeasible" and pts == [] and out.tiny_boxes == 0


integers = st.integers(-40, 40)


@settings(max_examples=150, deadline=None)
@given(op=st.sampled_from(["idiv", "mod"]), a=integers, b=integers, c=integers, d=integers,
       s=st.floats(0, 1), t=st.floats(0, 1), r=st.sampled_from([0.0, 1e-9, 0.5]))
def test_integer_enclosures_hold_python_values(op, a, b, c, d, s, t, r):
    """Over integer boxes (ends a little off the integers too, as other enclosures leave
    them), // and % enclose Python's values; a divisor box holding 0 gives the whole line."""
    al, ah = min(a, b), max(a, b)
    bl, bh = min(c, d), max(c, d)
    x, y = round(al + (ah - al) * s), round(bl + (bh - bl) * t)
    lo, hi = getattr(E, f"i_{op}")(np.array([al - r]), np.array([ah + r]),
                                   np.array([bl - r]), np.array([bh + r]))
    if bl <= 0 <= bh:
        assert lo[0] == -math.inf and hi[0] == math.inf
    else:
        assert lo[0] <= (x // y if op == "idiv" else x % y) <= hi[0]
        if al == ah and bl == bh:  # a point: the value itself
            assert lo[0] == hi[0] == (x // y if op == "idiv" else x % y)


# --------------------------------------------------------------------------- enclosures

finite = st.floats(-50.0, 50.0, allow_nan=False)
UNARY = {"cos": np.cos, "sin": np.sin, "exp": np.exp, "sqrt": np.sqrt, "log": np.log,
         "atan": np.arctan, "tanh": np.tanh, "tan": np.tan, "floor": np.floor}
BINARY = {"add": np.add, "sub": np.subtract, "mul": np.multiply, "div": np.divide}


def _box(a, b):
    lo, hi = min(a, b), max(a, b)
    return np.array([lo]), np.array([hi])


@settings(max_examples=300, deadline=None)
@given(op=st.sampled_from(sorted(UNARY)), a=finite, b=finite, t=st.floats(0, 1))
def test_unary_enclosures_hold_the_float64_values(op, a, b, t):
    lo, hi = _box(a, b)
    x = np.clip(lo + (hi - lo) * t, lo, hi)
    with np.errstate(all="ignore"):
        v = UNARY[op](x)
        el, eh = getattr(E, f"i_{op}")(lo, hi)
    if np.isnan(v[0]):
        assert el[0] == -math.inf and eh[0] == math.inf  # NaN possible: the whole line
    else:
        assert el[0] <= v[0] <= eh[0]


@settings(max_examples=300, deadline=None)
@given(op=st.sampled_from(sorted(BINARY)), a=finite, b=finite, c=finite, d=finite,
       s=st.floats(0, 1), t=st.floats(0, 1))
def test_binary_enclosures_hold_the_float64_values(op, a, b, c, d, s, t):
    al, ah = _box(a, b)
    bl, bh = _box(c, d)
    x, y = np.clip(al + (ah - al) * s, al, ah), np.clip(bl + (bh - bl) * t, bl, bh)
    with np.errstate(all="ignore"):
        v = BINARY[op](x, y)
        el, eh = getattr(E, f"i_{op}")(al, ah, bl, bh)
    if np.isnan(v[0]):
        assert el[0] == -math.inf and eh[0] == math.inf
    else:
        assert el[0] <= v[0] <= eh[0]


@settings(max_examples=200, deadline=None)
@given(a=finite, b=finite, t=st.floats(0, 1), n=st.integers(2, 5))
def test_pow_and_float32_enclosures_hold_the_values(a, b, t, n):
    lo, hi = _box(a, b)
    x = np.clip(lo + (hi - lo) * t, lo, hi)
    el, eh = E.i_pow(lo, hi, n)
    assert el[0] <= x[0] ** n <= eh[0]
    rl, rh = ops.OPS["float32"].rounders[0](lo, hi)
    assert rl[0] <= float(np.float32(x[0])) <= rh[0]
    cl, ch = ops.OPS["float32"].rounders[0](*E.i_cos(rl, rh), True)  # float32(cos(float32(x)))
    assert cl[0] <= float(np.cos(np.float32(x[0]))) <= ch[0]  # numpy's own float32 cos


@settings(max_examples=200, deadline=None)
@given(a=finite, b=finite, c=finite)
def test_exact_sums_round_outward_only_when_inexact(a, b, c):
    from fractions import Fraction

    x, y = np.array([a]), np.array([b * c])
    lo, hi = E.sum_down(x, y)[0], E.sum_up(x, y)[0]
    exact = Fraction(float(x[0])) + Fraction(float(y[0]))
    assert Fraction(lo) <= exact <= Fraction(hi)
    assert (lo == hi) == (Fraction(float(x[0] + y[0])) == exact)


# --------------------------------------------------------------------------- the compiler

leaves = st.sampled_from([X, Y, C(0.5), C(2.0), C(-1.25)])


def _terms(depth):
    if depth == 0:
        return leaves
    sub = _terms(depth - 1)
    return st.one_of(
        leaves,
        st.builds(T.mk_add, sub, sub), st.builds(T.mk_sub, sub, sub),
        st.builds(T.mk_mul, sub, sub), st.builds(T.mk_div, sub, sub),
        st.builds(lambda a: T.mk_fn("cos", a), sub), st.builds(lambda a: T.mk_fn("exp", a), sub),
        st.builds(lambda a: T.mk_round("float32", a), sub),
        st.builds(lambda a: T.mk_pow(a, 2), sub), st.builds(T.mk_neg, sub))


@settings(max_examples=150, deadline=None)
@given(a=_terms(3), b=_terms(3), op=st.sampled_from(["lt", "le", "gt", "ge", "eq", "ne"]),
       neg=st.booleans())
def test_compiled_functions_agree_with_the_interpreter(a, b, op, neg):
    lit = T.mk_cmp(op, a, b)
    if lit.is_const:
        return
    # a constant divided by the constant 0 is no program's term (Python would have raised)
    assume(not any(n.op == "div" and n.args[1].is_const and n.args[1].value == 0
                   for n in T.postorder([lit])))
    if neg:
        lit = T.mk_or(T.mk_not(lit), T.mk_cmp("gt", X, Y))
    rng = np.random.default_rng(0)
    pts = {"x": rng.uniform(-3, 3, 64), "y": rng.uniform(-3, 3, 64)}
    with np.errstate(all="ignore"):
        val = _values([lit], pts, is_np=True)
        want = np.asarray(_violation(lit, True, val, True), dtype=float) * np.ones(64)
        want = np.where(np.isfinite(want), want, 1e300)
    got = violation_fn([lit])(pts)
    np.testing.assert_array_equal(got, want)
    one = violation_fn([lit], scalar=True)
    for i in range(0, 64, 8):  # plain floats: math instead of numpy, same up to rounding
        w, g = want[i], one({"x": float(pts["x"][i]), "y": float(pts["y"][i])})
        assert (g == 0) == (w == 0) or abs(g - w) <= 1e-9 * (1 + abs(w)) or w >= 1e300 or g == math.inf
    holds = predicate_fn([lit])(pts)
    np.testing.assert_array_equal(holds, np.asarray(val[lit.id], dtype=bool) * np.ones(64, bool))
    np.testing.assert_array_equal(values_fn([a])(pts)[0] * np.ones(64), val[a.id] * np.ones(64))


@settings(max_examples=150, deadline=None)
@given(a=_terms(3), b=_terms(2), op=st.sampled_from(["lt", "le", "gt", "ge", "eq"]),
       x0=st.floats(-3, 3), y0=st.floats(-3, 3), w=st.sampled_from([1e-6, 1e-3, 0.1, 1.0, 3.0]))
def test_pruning_and_contraction_keep_every_float64_solution(a, b, op, x0, y0, w):
    """Property of both pruning tests (HC4, centred form): a box they prune holds no float64
    point that satisfies the literal, and a contracted box keeps every such point."""
    from symseed.solvers.icp import centred, contractor

    lit = T.mk_cmp(op, a, b)
    if lit.is_const:
        return
    names = ("x", "y")
    lo = np.array([[x0], [y0]])
    hi = np.array([[x0 + w], [y0 + w]])
    rng = np.random.default_rng(0)
    pts = {"x": np.concatenate([rng.uniform(x0, x0 + w, 400), [x0, x0 + w]]),
           "y": np.concatenate([rng.uniform(y0, y0 + w, 400), [y0, y0 + w]])}
    sat = predicate_fn([lit])(pts)
    fn, _ = contractor([lit], names)
    with np.errstate(all="ignore"):
        alive, certain, nl, nh = fn(lo.copy(), hi.copy())
        keep = centred([lit], names)(lo.copy(), hi.copy())
    if sat.any():
        assert alive[0] and keep[0]
        for j, n in enumerate(names):
            assert np.all((pts[n][sat] >= nl[j, 0]) & (pts[n][sat] <= nh[j, 0]))
    if certain[0]:
        assert sat.all()


def test_a_box_where_an_operation_can_be_nan_is_not_certain():
    """cos(x) + exp(x / x) > x on [0, 1e-6]: every enclosure says true, but x = 0 makes x / x
    NaN and the comparison false there (a regression: the box was reported certain)."""
    from symseed.solvers.icp import contractor

    lit = T.mk_cmp("gt", T.mk_add(T.mk_fn("cos", X), T.mk_fn("exp", T.mk_div(X, X))), X)
    fn, _ = contractor([lit], ("x",))
    with np.errstate(all="ignore"):
        alive, certain, _, _ = fn(np.array([[0.0]]), np.array([[1e-6]]))
        _, away, _, _ = fn(np.array([[1e-7]]), np.array([[1e-6]]))
    assert alive[0] and not certain[0]
    assert away[0]  # without 0 in the box: certain
