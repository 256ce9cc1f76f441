"""The backward (HC4) rules (symseed.core.backward): each written once, instantiated over the
scalar algebra (one box of floats, symseed.solvers.intervals) and the vectorised one (arrays of
boxes, symseed.solvers.icp) by the op table; both instantiations keep every float64 and every
real solution, and they agree up to their outward widenings."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
from hypothesis import assume, given, settings, strategies as st

from symseed.core import ops
from symseed.solvers import icp, intervals

RULED = sorted(n for n, op in ops.OPS.items() if op.rule is not None)
COMPARE = [n for n in RULED if ops.OPS[n].kind == "compare"]
ARITH = [n for n in RULED if n not in COMPARE]


def test_a_backward_rule_is_one_entry_and_both_contractors_use_it():
    """The op table's ``rule`` is the only place a backward rule is named: its ops are the ones
    with a vector and a scalar instantiation, and the ones the branch and prune and the one-box
    contraction call."""
    assert {"to_real", "neg", "add", "sub", "mul", "div"} <= set(ARITH)
    assert set(COMPARE) == {"lt", "le", "gt", "ge", "eq"}  # ne: no interval holds only ne's points
    for name, op in ops.OPS.items():
        assert (op.backward is not None) == (op.backward_scalar is not None) == (op.rule is not None), name
    assert set(intervals._BACKWARD) == set(ARITH) and set(intervals._COMPARE) == set(COMPARE)
    assert set(icp._OP_FORMS["B"]) == set(RULED)


def _exact(name: str, *args: Fraction) -> Fraction | None:
    try:
        r = ops.OPS[name].exact(*(int(a) if name == "to_real" else a for a in args))
    except ZeroDivisionError:
        return None
    if isinstance(r, mpmath.mpf):
        man, exp = r.man_exp
        return Fraction(man) * Fraction(2) ** exp
    return Fraction(r)


def _value(draw: st.DrawFn, integer: bool) -> float:
    if integer:
        return float(draw(st.integers(-1000, 1000)))
    return draw(st.one_of(
        st.floats(-1e6, 1e6, allow_nan=False),
        st.floats(-1e-3, 1e-3, allow_nan=False),
        st.sampled_from([0.0, 1.0, -1.0, 0.1, 3.0, 1e-200, -1e-200]),
    ))


@st.composite
def cases(draw: st.DrawFn) -> tuple:
    """An op with a rule, operand boxes, a point in them, and a result box around its float64
    value at that point (sometimes just that value)."""
    name = draw(st.sampled_from(ARITH))
    op = ops.OPS[name]
    integer = name == "to_real"
    boxes, point = [], []
    for _ in range(op.arity):
        lo, p, hi = sorted(_value(draw, integer) for _ in range(3))
        boxes.append((lo, hi))
        point.append(p)
    if name == "div":
        assume(point[1] != 0.0)
    v = float(op.scalar(*point))
    assume(math.isfinite(v))
    spread = draw(st.sampled_from([0.0, 1e-12, 1e-3, 1.0, 100.0]))
    n = (v - spread * draw(st.floats(0, 1)) * (1 + abs(v)), v + spread * draw(st.floats(0, 1)) * (1 + abs(v)))
    return name, n, boxes, point


def _scalar(name: str, n: tuple, boxes: list) -> list:
    return list(ops.OPS[name].backward_scalar(n, *boxes))


def _vector(name: str, n: tuple, boxes: list) -> list:
    arr = lambda x: (np.array([x[0]]), np.array([x[1]]))  # noqa: E731
    with np.errstate(all="ignore"):  # as the branch and prune runs it: x / 0 is inf, then whole
        got = ops.OPS[name].backward(arr(n), *[arr(b) for b in boxes])
    return [(float(lo[0]), float(hi[0])) for lo, hi in got]


@settings(max_examples=400, deadline=None)
@given(cases())
def test_both_instantiations_keep_every_float64_and_real_solution(case):
    name, n, boxes, point = case
    v = float(ops.OPS[name].scalar(*point))
    exact = _exact(name, *map(Fraction, point))
    assert n[0] <= v <= n[1]  # by construction: the float64 run's point is a solution
    for form in (_scalar, _vector):
        for (lo, hi), p in zip(form(name, n, boxes), point):
            assert lo <= p <= hi, (form.__name__, name, n, boxes, point)
    if exact is not None and _holds(n, exact):  # a real solution too
        for form in (_scalar, _vector):
            for iv, p in zip(form(name, n, boxes), point):
                assert _holds(iv, Fraction(p))


def _holds(iv: tuple, x: Fraction) -> bool:
    """lo <= x <= hi in exact arithmetic, for ends that may be infinite."""
    lo, hi = iv
    return (lo == -math.inf or Fraction(lo) <= x) and (hi == math.inf or x <= Fraction(hi))


@settings(max_examples=400, deadline=None)
@given(cases())
def test_the_scalar_and_vector_instantiations_agree_up_to_their_widening(case):
    """Over finite boxes the scalar form (ends widened by a relative 1e-9 and 1e-300) holds the
    vector one (ends rounded out by an ulp or so), and each end differs by at most that
    widening of the magnitudes involved."""
    name, n, boxes, _point = case
    s, v = _scalar(name, n, boxes), _vector(name, n, boxes)
    ends = [abs(e) for iv in (n, *boxes, *s, *v) for e in iv if math.isfinite(e)]
    # relative 1e-9 of the magnitudes, and the absolute 1e-300 grown by a division by the
    # smallest operand end
    divisor = min([abs(e) for b in boxes for e in b if e != 0.0] + [1.0])
    tol = 1e-8 * max(ends, default=0.0) + 1e-290 / divisor
    for (sl, sh), (vl, vh) in zip(s, v):
        assert sl <= vl and vh <= sh, (name, n, boxes, s, v)
        assert vl - sl <= tol and sh - vh <= tol, (name, n, boxes, s, v)


@st.composite
def comparisons(draw: st.DrawFn) -> tuple:
    """A comparison, both sides' boxes, and a point in them where it holds."""
    name = draw(st.sampled_from(COMPARE))
    integer = draw(st.booleans())
    boxes, point = [], []
    for _ in range(2):
        lo, p, hi = sorted(_value(draw, integer) for _ in range(3))
        boxes.append((lo, hi))
        point.append(p)
    assume(ops.OPS[name].scalar(*point))
    return name, integer, boxes, point


@settings(max_examples=300, deadline=None)
@given(comparisons())
def test_a_comparison_that_holds_keeps_every_point_where_it_holds_and_the_forms_agree(case):
    """Both forms keep the points (float64 values, or integers) where the comparison holds; the
    vector form, float64 only, moves a strict bound to the next float, the scalar one (also for
    the reals, where there is no next value) keeps it closed: at most one ulp apart."""
    name, integer, boxes, point = case
    s = ops.OPS[name].backward_scalar(*boxes, integer)
    arr = lambda x: (np.array([x[0]]), np.array([x[1]]))  # noqa: E731
    v = [(float(lo[0]), float(hi[0])) for lo, hi in ops.OPS[name].backward(*map(arr, boxes), integer)]
    for got in (s, v):
        for (lo, hi), p in zip(got, point):
            assert lo <= p <= hi, (name, boxes, point, got)
    for (sl, sh), (vl, vh) in zip(s, v):
        assert sl <= vl and vh <= sh
        assert vl - sl <= np.spacing(abs(sl)) and sh - vh <= np.spacing(abs(sh)), (name, boxes, s, v)
