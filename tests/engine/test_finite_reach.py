"""Goals over small integer boxes decided by evaluating the path condition at every point
(symseed.engine.finite_reach): the grid's verdict is Python's own, point by point, and the
analyses it decides ask no solver and stay complete."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import symseed
from symseed.core import terms as T
from symseed.engine.finite_reach import MAX_POINTS, ExactChecks, IntegerGrid, int_holds
from symseed.engine.space import InputSpace
from symseed.engine.spec import Var
from symseed.errors import NondeterminismError
from symseed.solvers.evaluate import _values

X, Y = T.mk_var("fx", T.INT), T.mk_var("fy", T.INT)
R = T.mk_var("fr", T.REAL)
RANGES = {"fx": (-3, 4), "fy": (1, 6)}


def grid(extra: tuple[Var, ...] = ()) -> IntegerGrid:
    return IntegerGrid(InputSpace([Var(n, "int", lo, hi) for n, (lo, hi) in RANGES.items()] + list(extra)))


def lit(op: str, a: T.Term, b: object) -> T.Term:
    return T.mk_cmp(op, a, b if isinstance(b, T.Term) else T.mk_const(b))


def test_a_bound_check_that_the_box_rules_out_is_false_at_every_point():
    g = grid()
    never = [lit("lt", T.mk_sub(Y, T.mk_const(1)), 0)]  # fy - 1 < 0 for fy in 1..6
    assert g.usable and g.size == 48 and g.exact(never)
    assert not g.holds(never).any()
    index = T.mk_add(T.mk_mul(Y, T.mk_const(8)), X)  # a flat grid's index, pinned, then another value
    at = g.holds([lit("eq", index, 18), lit("ne", X, 2)])
    assert not at.any()  # 8 fy + fx == 18 leaves fx == 2 only
    assert int(g.holds([lit("eq", index, 18)]).sum()) == 1


def test_real_arithmetic_and_inputs_outside_the_grid_are_left_to_the_solvers():
    g = grid((Var("fr", "real", 0.0, 1.0),))
    assert g.names == ("fx", "fy")
    assert not g.exact([lit("lt", T.mk_mul(T.mk_to_real(X), T.mk_const(0.5)), 1.0)])  # rounds
    assert not g.exact([lit("lt", R, 0.5)])
    assert g.exact([lit("lt", X, 2.5)])  # an integer against a float64 constant: exact


def test_values_beyond_int64_s_exact_range_are_not_decided():
    g = grid()
    big = lit("gt", T.mk_mul(T.mk_pow(X, 20), T.mk_pow(Y, 20)), 0)
    assert g.exact([big]) and g.holds([big]) is None


def test_a_box_above_the_limit_has_no_grid():
    side = int(MAX_POINTS**0.5) + 1
    space = InputSpace([Var("fx", "int", 0, side - 1), Var("fy", "int", 0, side - 1)])
    assert not IntegerGrid(space).usable


@st.composite
def int_literals(draw):
    def term(depth: int) -> T.Term:
        if depth == 0 or draw(st.booleans()):
            return draw(st.sampled_from([X, Y, T.mk_const(draw(st.integers(-5, 9)))]))
        op = draw(st.sampled_from(["add", "sub", "mul", "neg", "pow", "idiv", "mod", "ite"]))
        a = term(depth - 1)
        if op == "neg":
            return T.mk_neg(a)
        if op == "pow":
            return T.mk_pow(a, draw(st.integers(2, 3)))
        if op == "ite":
            return T.mk_ite(lit(draw(st.sampled_from(["lt", "ge"])), a, term(depth - 1)), a, term(depth - 1))
        b = term(depth - 1)
        return {"add": T.mk_add, "sub": T.mk_sub, "mul": T.mk_mul, "idiv": T.mk_idiv,
                "mod": T.mk_mod}[op](a, b)

    out = []
    for _ in range(draw(st.integers(1, 3))):
        c = draw(st.one_of(st.integers(-8, 12), st.sampled_from([0.5, 2.25, -1.5])))
        one = lit(draw(st.sampled_from(["lt", "le", "gt", "ge", "eq", "ne"])), term(3), c)
        out.append(T.mk_not(one) if draw(st.booleans()) else one)
    return [l for l in out if not l.is_const]


@settings(max_examples=200, deadline=None)
@given(int_literals())
def test_the_grid_s_mask_is_python_s_truth_at_every_point(lits):
    """Where the grid decides, its mask is what Python's own integers say at each point (a
    division by zero raises in Python: such a point takes no path, whatever the mask says)."""
    g = grid()
    assert g.exact(lits)
    mask = g.holds(lits)
    if mask is None:
        return
    for i, (a, b) in enumerate(itertools.product(range(-3, 5), range(1, 7))):
        assert (int(g.points["fx"][i]), int(g.points["fy"][i])) == (a, b)
        try:
            val = _values(lits, {"fx": a, "fy": b}, is_np=False)
        except ZeroDivisionError:
            continue
        assert bool(mask[i]) == all(bool(val[l.id]) for l in lits), (i, a, b, [T.to_infix(l) for l in lits])


@settings(max_examples=100, deadline=None)
@given(int_literals(), st.lists(st.booleans(), min_size=48, max_size=48))
def test_the_box_pass_s_mask_is_the_path_s_less_the_placed_points(lits, placed):
    """unplaced_mask stops at the first literal that leaves no point, yet gives what the whole
    mask less the placed points gives; where the whole mask cannot be told (a value beyond
    int64's exact range in a literal it never reached), it places nothing."""
    placed_arr = np.array(placed)
    whole = grid().path_mask(("p",), lits)
    got = grid().unplaced_mask(("p",), lits, placed_arr)
    if whole is not None:
        assert got is not None and (got == (whole & ~placed_arr)).all()
    elif got is not None:
        assert not got.any()


@settings(max_examples=40, deadline=None)
@given(int_literals())
def test_the_exact_check_at_one_point_is_python_s_truth_where_it_decides(lits):
    """int_holds (a witness's exact check) decides integer literals as Python's own integers do
    at the point, and leaves powers, real constants and divisions by zero undecided."""
    has_pow_or_real = any(n.op == "pow" or (n.op == "const" and not isinstance(n.value, int))
                          for n in T.postorder(lits))
    for a, b in itertools.product(range(-3, 5), range(1, 7)):
        got = int_holds(lits, {"fx": a, "fy": b})
        try:
            val = _values(lits, {"fx": a, "fy": b}, is_np=False)
        except ZeroDivisionError:
            assert got is None or got is False  # (False: an earlier literal already fails)
            continue
        truth = all(bool(val[l.id]) for l in lits)
        if has_pow_or_real:
            assert got is None or got is False
        else:
            assert got == truth, (a, b, [T.to_infix(l) for l in lits])


def test_the_exact_check_at_one_point_leaves_what_it_cannot_read():
    assert int_holds([lit("lt", X, 2)], {"fx": 1}) is True
    assert int_holds([lit("lt", X, 2)], {"fx": 1.0}) is None  # not an integer value
    assert int_holds([lit("lt", X, 2)], {}) is None
    assert int_holds([lit("eq", T.mk_idiv(X, Y), 1)], {"fx": 3, "fy": 0}) is None
    assert int_holds([lit("lt", T.mk_to_real(X), 2.5)], {"fx": 1}) is None


def test_the_shared_exact_checks_answer_as_int_holds_and_tell_1_from_1_0():
    checks = ExactChecks()
    lits = (lit("lt", X, 2), lit("ge", T.mk_add(X, Y), 0))
    for point in ({"fx": 1, "fy": 0}, {"fx": 1.0, "fy": 0}, {"fx": 3, "fy": 0}, {"fx": 1, "fy": 0}):
        assert checks(lits, point) is int_holds(lits, point)
    assert checks(lits, {"fx": 1, "fy": 0}) is True and checks(lits, {"fx": 1.0, "fy": 0}) is None


def _flat_grid_step(x, y, a):
    """A 4x4 room read through a flat list, MiniGrid's way: bound checks, an index pinned."""
    cells = [1, 1, 1, 1, 1, 0, 0, 1, 1, 0, 2, 1, 1, 1, 1, 1]  # 1 wall, 2 goal
    dx, dy = ((1, 0), (0, 1), (-1, 0), (0, -1))[a]
    fx, fy = x + dx, y + dy
    assert 0 <= fx < 4 and 0 <= fy < 4
    cell = cells[fy * 4 + fx]
    if cell == 1:
        return (x, y), 0.0
    return (fx, fy), (1.0 if cell == 2 else 0.0)


def test_a_flat_grid_world_is_partitioned_without_a_solver_and_completely():
    r = symseed.partition(_flat_grid_step, state={"x": range(1, 3), "y": range(1, 3)},
                          action={"a": [0, 1, 2, 3]})
    assert r.complete and not r.unknown and r.stats.solver_calls == 0
    classify = r.classifier().classify
    returns = set()
    for x, y, a in itertools.product(range(1, 3), range(1, 3), range(4)):
        got = classify({"x": x, "y": y, "a": a})
        assert got is not None and got != "unknown" and got.returns == _flat_grid_step(x, y, a)
        returns.add(got.id)
    assert len(r.partitions) == len(returns) == 16


def test_the_same_program_with_a_real_input_still_uses_the_solvers_and_is_complete():
    def step(x, y, s):
        out = _flat_grid_step(x, y, 0)
        return out, (1 if s * x > 1.5 else 0)

    r = symseed.partition(step, state={"x": range(1, 3), "y": range(1, 3), "s": (0.0, 1.0)})
    assert r.complete and not r.unknown and r.stats.solver_calls > 0
    rng = np.random.default_rng(0)
    classify = r.classifier().classify
    for x, y in itertools.product(range(1, 3), range(1, 3)):
        for s in rng.uniform(0.0, 1.0, 20):
            got = classify({"x": x, "y": y, "s": float(s)})
            assert got is not None and got.returns == step(x, y, float(s))


def _squares(x):
    return [i * i for i in range(40)][x]  # the index pinned: a path per input


def test_the_box_pass_replays_concolically_the_first_witness_and_one_in_16():
    """The run that finds a path in the box pass ran at its witness: the witness is replayed on
    plain values (the returns are the step's own) and concolically only for the pass's new
    paths 1, 16 and 32 (and the first run's, before the pass, as always)."""
    on = symseed.partition(_squares, state={"x": range(0, 40)}, mode="enumerate")
    off = symseed.partition(_squares, state={"x": range(0, 40)}, mode="enumerate", validate=False)
    assert on.complete and len(on.partitions) == 40 and on.stats.mode == "enumerated"
    assert on.stats.runs - off.stats.runs == 4
    assert sorted((p.witness["x"], p.returns) for p in on.partitions) == [(x, x * x) for x in range(40)]


_CALLS = [0]


def _flip_flop(x):
    _CALLS[0] += 1  # a step with a memory of its own: its path depends on the call
    if _CALLS[0] % 2:
        return 1 if x > 1 else 0
    return 2 if x > 2 else 0


def test_a_non_deterministic_step_is_still_refused_in_the_enumeration_mode():
    _CALLS[0] = 0
    with pytest.raises(NondeterminismError, match="not deterministic"):
        symseed.partition(_flip_flop, state={"x": range(0, 4)}, mode="enumerate")
