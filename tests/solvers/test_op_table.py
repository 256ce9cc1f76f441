"""The table of operations (symseed.core.ops): every op has every form it needs, the solver
backends encode exactly the ops the table says, and the forms agree with each other on samples."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import z3
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from symseed.core import ops, terms as T
from symseed.seeding.condition import Condition, parse_smtlib
from symseed.solvers import intervals
from symseed.solvers.cvc5_backend import CVC5_FORMS, check_cvc5
from symseed.solvers.evaluate import _values
from symseed.solvers.fp_exact import FP_FORMS
from symseed.solvers.worker import _encode_node
from symseed.solvers.z3_backend import Z3_FORMS, Z3Translator

NUMERIC_KINDS = ("arith", "fn", "algebraic", "round")


@pytest.mark.parametrize("name", sorted(ops.OPS))
def test_every_op_has_the_forms_its_kind_needs(name):
    op = ops.OPS[name]
    assert op.name == name and op.arity in (1, 2, 3)
    assert callable(op.exact) and callable(op.vector) and callable(op.scalar)
    assert op.smtlib and op.style in ("binary", "prefix", "call", "pow", "ite", "same")
    assert op.infix or op.style == "same"
    if op.kind in NUMERIC_KINDS:
        assert op.interval is not None, f"{name}: no interval enclosure"
    if op.kind == "round":
        assert op.rounding is not None and op.smt_text is not None
    if op.source is not None:
        assert op.source.count("{") == op.arity


def test_backends_encode_exactly_the_ops_the_table_lists():
    assert set(Z3_FORMS) == set(ops.OPS)
    assert set(CVC5_FORMS) == {n for n, op in ops.OPS.items() if op.cvc5}
    assert set(FP_FORMS) == {n for n, op in ops.OPS.items() if op.ieee}


def test_smtlib_heads_parse_back_to_their_ops():
    """Every op printed by to_smtlib reads back through parse_smtlib as the same op."""
    x, y = T.mk_var("x", T.REAL), T.mk_var("y", T.REAL)
    for name in ops.OPS:
        args = _args(name, x, y)
        t = T.mk(name, *args)
        lit = t if t.sort == T.BOOL else T.mk_cmp("le", t, T.mk_const(1.5))
        back = parse_smtlib(T.to_smtlib(lit), {"x": "real", "y": "real"})
        if name == "pow":  # written as a product
            assert T.to_infix(back) == "x * x * x <= 1.5"
        else:
            assert back is lit, name


def _args(name: str, x: T.Term, y: T.Term) -> list[T.Term]:
    op = ops.OPS[name]
    if name == "pow":
        return [x, T.mk_const(3)]
    if name == "ite":
        return [T.mk_cmp("lt", x, y), x, y]
    if op.kind == "bool":
        return [T.mk_cmp("lt", x, y), T.mk_cmp("gt", y, T.mk_const(0.5))][: op.arity]
    return [x, y][: op.arity]


# --------------------------------------------------------------------------- the forms agree

_NAMES = ["x", "y", "k"]
_reals = st.floats(-4, 4, allow_nan=False).map(lambda v: float(round(v, 3)))


@st.composite
def _term(draw, depth: int = 2) -> T.Term:
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        leaf = draw(st.sampled_from(_NAMES + ["c"]))
        if leaf == "c":
            return T.mk_const(draw(_reals))
        return T.mk_var(leaf, T.INT if leaf == "k" else T.REAL)
    name = draw(st.sampled_from(sorted(n for n, op in ops.OPS.items() if op.kind in NUMERIC_KINDS)))
    return _apply(draw, name, depth)


def _apply(draw, name: str, depth: int) -> T.Term:
    op = ops.OPS[name]
    sub = [draw(_term(depth - 1)) for _ in range(3)]
    if name == "pow":
        return T.mk_pow(sub[0], draw(st.integers(2, 3)))
    if name == "ite":
        return T.mk_ite(T.mk_cmp(draw(st.sampled_from(["lt", "ge"])), sub[0], sub[1]), sub[1], sub[2])
    if op.kind == "bool":
        cmps = [T.mk_cmp("lt", sub[0], sub[1]), T.mk_cmp("ge", sub[1], sub[2])]
        return T.mk(name, *cmps[: op.arity])
    return T.mk(name, *sub[: op.arity])


def _exact(t: T.Term, point: dict) -> mpmath.mpf | bool | int | None:
    """The exact value, or None where the term leaves its real domain at ``point``."""
    with mpmath.workdps(60):
        try:
            env = {k: mpmath.mpf(v) if isinstance(v, float) else v for k, v in point.items()}
            v = _values([t], env, is_np=False)[t.id]
        except (ValueError, ZeroDivisionError, OverflowError, TypeError):  # TypeError: complex
            return None
    if isinstance(v, mpmath.mpc) or (isinstance(v, mpmath.mpf) and not mpmath.isfinite(v)):
        return None
    return v


def _z3_agrees(t: T.Term, point: dict, value) -> bool:
    """Is the z3 form of ``t``, with the variables fixed to ``point``, consistent with
    ``value``? Abstracted functions are fixed to their exact values within 1e-12 (which must
    satisfy their image axioms); exactly encoded ops and axiomatised ones (sqrt, rounding) are z3's own."""
    nodes = T.postorder([t])
    tr = Z3Translator(z3.Context())
    tr.add_nodes([_encode_node(n) for n in nodes])
    s = z3.Solver(ctx=tr.ctx)
    s.set("timeout", 5000)
    for name, v in tr.vars.items():
        s.add(v == z3.RealVal(Fraction(point[name]), tr.ctx) if tr.var_sort[name] == "Real"
              else v == point[name])
    for n in nodes:
        s.add(tr.axioms.get(n.id, []))
        if ops.OPS.get(n.op) is not None and ops.OPS[n.op].z3 == "abstract":
            fv = Fraction(float(_exact(n, point)))  # within 1e-12: sin^2 + cos^2 = 1 stays satisfiable
            s.add(tr.expr[n.id] >= z3.RealVal(fv - Fraction(1, 10**12), tr.ctx),
                  tr.expr[n.id] <= z3.RealVal(fv + Fraction(1, 10**12), tr.ctx))
    e = tr.expr[t.id]
    if t.sort == T.BOOL:
        s.add(e == bool(value))
    else:
        e = z3.ToReal(e) if z3.is_int(e) else e
        tol = Fraction(1e-6) * (1 + abs(Fraction(float(value))))
        v = Fraction(float(value))
        s.add(e >= z3.RealVal(v - tol, tr.ctx), e <= z3.RealVal(v + tol, tr.ctx))
    return s.check() == z3.sat


def _cvc5_status(lits: list[T.Term]) -> str:
    nodes = [_encode_node(n) for n in T.postorder(lits)]
    table = {nid: (op, args) for nid, op, _sort, args in nodes}
    sorts = {args[0][1]: sort for _nid, op, sort, args in nodes if op == "var"}
    return check_cvc5(table, sorts, [lit.id for lit in lits], 100_000)[0]


def _cvc5_agrees(t: T.Term, point: dict, value) -> bool:
    """cvc5's form, exactly encoded ops only (its transcendental answers are not decisions):
    with the variables fixed to ``point``, ``t`` within 1e-6 of ``value`` is satisfiable and
    ``t`` beyond that is not (for a boolean ``t``: its value, and not its negation)."""
    fixed = [T.mk_cmp("eq", v, T.mk_const(point[v.args[0]])) for v in T.postorder([t]) if v.op == "var"]
    if t.sort == T.BOOL:
        near, far = T.literal(t, bool(value)), T.literal(t, not value)
        return _cvc5_status(fixed + [near]) == "sat" and _cvc5_status(fixed + [far]) == "unsat"
    v = Fraction(float(value))
    tol = Fraction(1e-6) * (1 + abs(v))
    lo, hi = T.mk_const(v - tol), T.mk_const(v + tol)
    return (_cvc5_status(fixed + [T.mk_cmp("ge", t, lo), T.mk_cmp("le", t, hi)]) == "sat"
            and _cvc5_status(fixed + [T.mk_cmp("gt", t, hi)]) == "unsat")


def _boxes(t: T.Term, point: dict, r: float) -> dict[int, tuple[float, float]]:
    box: dict[int, tuple[float, float]] = {}
    for n in T.postorder([t]):
        if n.op == "const":
            f = float(n.value)
            exact = isinstance(n.value, (bool, int)) or Fraction(f) == n.value
            box[n.id] = (f, f) if exact else (np.nextafter(f, -math.inf), np.nextafter(f, math.inf))
        elif n.op == "var":
            p = point[n.args[0]]
            box[n.id] = (p, p) if n.sort == T.INT else (p - r, p + r)
        elif n.sort != T.BOOL:
            box[n.id] = ops.enclose(n.op, *[box.get(c.id, (-math.inf, math.inf)) for c in n.children()])
    return box


@pytest.mark.parametrize("name", sorted(ops.OPS))
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data(), x=_reals, y=_reals, k=st.integers(-5, 5), r=st.sampled_from([0.0, 1e-3, 0.5]))
def test_forms_agree_on_samples(name, data, x, y, k, r):
    """At a point: the float64 vector form is the exact value to rounding, the z3 form (and the
    cvc5 form, where every op is encoded exactly) is consistent with it, the interval enclosure
    over a box around the point contains it, the compiled numpy condition and the SMT-LIB round
    trip say the same."""
    t = _apply(data.draw, name, 2)
    point = {"x": x, "y": y, "k": k}
    value = _exact(t, point)
    assume(value is not None and (isinstance(value, bool) or abs(value) < 1e8))
    nodes = T.postorder([t])
    assume(all(_exact(n, point) is not None for n in nodes))  # no intermediate leaves its domain
    if t.sort == T.BOOL:  # a decision only where it is not within rounding of its boundary
        assume(all(_margin(n, point) > 1e-6 for n in nodes if n.op in ops.names("compare")))
    # floor jumps at integers: float64 rounding of its argument may cross one (1 / 0.04 is 25.0 in
    # float64 and just below 25 exactly), so only points away from a jump compare
    assume(all(_step_margin(n, point) > 1e-9 for n in nodes if n.op in ("floor", "idiv", "mod")))
    arrays = {kk: np.array([v]) for kk, v in point.items()}
    with np.errstate(all="ignore"):
        vec = _values([t], arrays, is_np=True)[t.id]
    vec = np.asarray(vec).reshape(-1)[0]
    if t.sort == T.BOOL:
        assert bool(vec) == bool(value)
        assert bool(Condition([t])(arrays)[0]) == bool(value)
        back = parse_smtlib(T.to_smtlib(t), {"x": "real", "y": "real", "k": "int"})
        assert bool(_exact(back, point)) == bool(value)
    else:
        if not any(n.op in ("floor", "idiv", "mod", "float32", "float16") for n in nodes):
            assert float(vec) == pytest.approx(float(value), rel=1e-6, abs=1e-6)
        _assert_enclosures_hold(t, point, r, value)
        if all(n.op in ops.LEAVES or ops.OPS[n.op].scalar is not None for n in nodes):
            sc = _scalar(t, point)
            if sc is not None and not any(n.op in ("floor", "idiv", "mod", "float16") for n in nodes):
                assert sc == pytest.approx(float(value), rel=1e-6, abs=1e-6)
    assert _z3_agrees(t, point, value), (T.to_infix(t), point, value)
    if all(ops.OPS[n.op].cvc5 and ops.OPS[n.op].z3 == "exact" for n in nodes if n.op in ops.OPS):
        assert _cvc5_agrees(t, point, value), (T.to_infix(t), point, value)


def _assert_enclosures_hold(t: T.Term, point: dict, r: float, value) -> None:
    """The scalar enclosure and the vectorised one of ``t``'s op, over boxes of radius ``r``
    around the point, hold the exact value."""
    boxes = _boxes(t, point, r)
    lo, hi = boxes[t.id]
    assert lo <= value <= hi, (T.to_infix(t), point, (lo, hi), value)
    enc = ops.OPS[t.op].enclosure if t.op in ops.OPS else None
    if enc is not None:  # the vectorised rigorous form, over the same operand boxes
        kids = [np.array(b) for c in t.children() for b in boxes[c.id]]
        if t.op == "pow":
            kids = kids[:2] + [int(t.args[1].value)]
        elif t.op in ops.names("round"):
            kids = kids + [False]
        with np.errstate(all="ignore"):
            vl, vh = enc(*[k.reshape(1) if isinstance(k, np.ndarray) else k for k in kids])
        assert vl[0] <= value <= vh[0], (T.to_infix(t), point, (vl, vh), value)


def test_enclosures_hold_the_exact_value_at_an_inexact_constant():
    """Hypothesis found cos(23/14) (2.875 / 1.75, folded exactly) outside the vectorised
    enclosure over the constant's box when that box was the float nearest 23/14 alone: the
    enclosure was right for that float, the box did not hold the constant. cos(23/14) =
    -0.0719984664843513485, cos(float(23/14)) = -0.0719984664843512852, 4.6 ulps apart."""
    c = Fraction(23, 14)
    t = T.mk_fn("cos", T.mk_div(T.mk_const(2.875), T.mk_const(1.75)))
    assert t.args[0].value == c
    value = _exact(t, {})
    assert float(value) == -0.07199846648435135
    lo, hi = _boxes(t, {}, 0.0)[t.args[0].id]
    assert lo < c < hi and (lo, hi) == (np.nextafter(float(c), -1.0), np.nextafter(float(c), 2.0))
    _assert_enclosures_hold(t, {}, 0.0, value)
    elo, ehi = intervals.enclosures([t], {})[t.id]  # the engine's, whose constants are widened
    assert elo <= value <= ehi


def _scalar(t: T.Term, point: dict) -> float | None:
    """The value by the ``scalar`` forms (plain floats), None where one raises."""
    val: dict[int, object] = {}
    try:
        for n in T.postorder([t]):
            if n.op == "const":
                val[n.id] = float(n.value) if isinstance(n.value, Fraction) else n.value
            elif n.op == "var":
                val[n.id] = point[n.args[0]]
            else:
                val[n.id] = ops.OPS[n.op].scalar(*[val[c.id] for c in n.children()])
    except (ArithmeticError, ValueError):
        return None
    return float(val[t.id])  # type: ignore[arg-type]


def _margin(n: T.Term, point: dict) -> float:
    a, b = (_exact(c, point) for c in n.args)
    if isinstance(a, bool) or isinstance(b, bool):
        return math.inf
    return float(abs(a - b))


def _step_margin(n: T.Term, point: dict) -> float:
    """How far the quantity that ``n`` rounds down (floor's argument, a / b for idiv and mod) is
    from the nearest integer, relative to its size."""
    vals = [_exact(c, point) for c in n.args]
    if any(v is None or isinstance(v, bool) for v in vals):
        return math.inf
    with mpmath.workdps(60):
        q = vals[0] if n.op == "floor" else mpmath.mpf(vals[0]) / vals[1] if vals[1] != 0 else None
        if q is None:
            return math.inf
        return float(abs(q - mpmath.nint(q)) / (1 + abs(q)))


_ROUNDED = sorted(n for n, op in ops.OPS.items() if op.rounded is not None)


@st.composite
def _rounded_term(draw, depth: int = 3) -> T.Term:
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        leaf = draw(st.sampled_from(["x", "y", "c"]))
        return T.mk_const(draw(st.floats(-1e3, 1e3))) if leaf == "c" else T.mk_var(leaf, T.REAL)
    name = draw(st.sampled_from(_ROUNDED))
    if name == "pow":
        return T.mk_pow(draw(_rounded_term(depth - 1)), draw(st.integers(2, 4)))
    return T.mk(name, *[draw(_rounded_term(depth - 1)) for _ in range(ops.OPS[name].arity)])


@settings(max_examples=150, deadline=None)
@given(t=_rounded_term(), x=st.floats(-1e3, 1e3), y=st.floats(-1e3, 1e3))
def test_rounded_forms_bound_their_error(t, x, y):
    """Float64 evaluation with the ``rounded`` forms: the exact value lies within the bound."""
    point = {"x": x, "y": y}
    val: dict[int, tuple[float, float]] = {}
    for n in T.postorder([t]):
        if n.op == "const":
            f = float(n.value)
            val[n.id] = (f, 0.0 if Fraction(f) == n.value else abs(f) * ops.U + ops.TINY)
        elif n.op == "var":
            val[n.id] = (point[n.args[0]], 0.0)
        else:
            val[n.id] = ops.OPS[n.op].rounded(*[val[c.id] for c in n.children()])
    r, e = val[t.id]
    assume(math.isfinite(r) and math.isfinite(e))
    exact: dict[int, Fraction] = {}  # in rationals: these ops' exact forms keep them exact
    for n in T.postorder([t]):
        if n.op == "const":
            exact[n.id] = Fraction(n.value)
        elif n.op == "var":
            exact[n.id] = Fraction(point[n.args[0]])
        elif n.op == "to_real":
            exact[n.id] = exact[n.args[0].id]
        else:
            exact[n.id] = ops.OPS[n.op].exact(*[exact[c.id] for c in n.children()])
    assert abs(exact[t.id] - Fraction(r)) <= Fraction(e)


_WITH_SIDE = sorted(n for n, op in ops.OPS.items() if op.kind in NUMERIC_KINDS)


@pytest.mark.parametrize("name", _WITH_SIDE)
@settings(max_examples=10, deadline=None)
@given(x=st.floats(-4, 4), y=st.floats(-4, 4))
def test_side_conditions_leave_the_operands_free(name, x, y):
    """A node's side conditions (z3's axioms, the float shadows' bounds) are asserted for the
    whole query wherever the node occurs, also in a disjunct or an ``ite`` arm that the solution
    does not take: they must hold for any operand values, outside the op's domain too (an
    unguarded sqrt axiom made ``sqrt(-y)`` assert ``y <= 0`` and refuted a feasible branch)."""
    from symseed.solvers.float_shadow import _Shadows

    vx, vy = T.mk_var("x", T.REAL), T.mk_var("y", T.REAL)
    t = T.mk(name, *_args(name, vx, vy))
    tr = Z3Translator(z3.Context())
    tr.add_nodes([_encode_node(n) for n in T.postorder([t])])
    shadows = _Shadows(tr)
    shadows.build(t.id)
    fixed = [tr.vars[v] == z3.RealVal(Fraction(p), tr.ctx) for v, p in (("x", x), ("y", y))
             if v in tr.vars]
    s = z3.Solver(ctx=tr.ctx)
    s.set("timeout", 5000)
    s.add(fixed + [ax for axs in tr.axioms.values() for ax in axs] + shadows.side)
    assert s.check() == z3.sat, (name, x, y)


def test_exact_integer_division_of_floors_exact_value():
    """Found by the integer-box property: ``floor``'s exact value is an mpmath real, which has
    no ``//``, so evaluating ``-(floor(ik / 2) // 2) < 0`` at ik = -3 raised a TypeError."""
    import mpmath

    from symseed.core import ops, terms as T
    from symseed.solvers.evaluate import _values

    assert ops.OPS["idiv"].exact(mpmath.floor(mpmath.mpf(-3) / 2), 2) == -1
    assert ops.OPS["idiv"].exact(-7, 2) == -4 and isinstance(ops.OPS["idiv"].exact(-7, 2), int)
    ik = T.mk_var("ik", T.INT)
    lit = T.mk_cmp("lt", T.mk_neg(T.mk_idiv(T.mk_floor(T.mk_div(ik, T.mk_const(2))),
                                           T.mk_const(2))),
                  T.mk_const(0))
    assert _values([lit], {"ik": -3}, is_np=False)[lit.id] is False  # -(-2 // 2) = 1 > 0
