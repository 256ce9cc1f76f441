"""Golden values on tiny step functions: partition counts, conditions, witnesses and infeasible
counts derived by hand from the source, never copied from the engine's output.

Every analysis here is also checked for soundness (``check_witnesses``: the witness is in the
bounds, replays to its own partition, satisfies its condition exactly when "sat", and returns
what a plain float run returns) and, by uniform sampling, for completeness.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import symseed
from symseed import Var
from symseed.errors import UnsupportedConstruct
from symseed.targets import function_target

from symseed_testkit import (
    SAFARI_ACTION,
    SAFARI_STATE,
    check_schema,
    check_witnesses,
    classify_samples,
    smt_holds,
    smt_parses,
    smt_sorts,
)


def analyse(fn, samples: int = 500, **kw):
    """Partition, then check soundness and (by sampling) completeness."""
    r = symseed.partition(fn, **kw)
    check_witnesses(r, fn)
    check_schema(r.to_json())
    if not r.truncated:
        s = classify_samples(r, samples)
        assert s["misses"] == [], f"inputs whose path the partitioning missed: {s['misses']}"
    return r


def by_returns(r) -> dict:
    out: dict = {}
    for p in r.partitions:
        out.setdefault(p.returns, []).append(p)
    return out


# --------------------------------------------------------------------------- one branch


def sign(x):
    return 1 if x > 0 else 0


def test_one_comparison_gives_two_partitions_with_witnesses_on_their_sides():
    r = analyse(sign, state={"x": (-1.0, 1.0)})
    assert len(r.partitions) == 2
    assert r.infeasible == 0 and r.complete and not r.unknown
    pos, neg = by_returns(r)[1], by_returns(r)[0]
    assert len(pos) == len(neg) == 1
    assert 0 < pos[0].witness["x"] <= 1.0
    assert -1.0 <= neg[0].witness["x"] <= 0
    assert pos[0].condition == "x > 0"
    assert neg[0].condition == "x <= 0"
    assert [p.status for p in r.partitions] == ["sat", "sat"]
    # the SMT-LIB text means what the condition says
    assert smt_holds(pos[0].smtlib, {"x": 0.25}) and not smt_holds(pos[0].smtlib, {"x": 0.0})
    assert smt_holds(neg[0].smtlib, {"x": 0.0}) and not smt_holds(neg[0].smtlib, {"x": 1e-300})
    assert r.classifier().classify({"x": 0.3}) is pos[0]
    assert r.classifier().classify({"x": -0.3}) is neg[0]
    assert r.classifier().classify({"x": 0.0}) is neg[0]


def test_bounds_that_exclude_a_side_leave_one_partition_and_one_infeasible_branch():
    r = analyse(sign, state={"x": (0.25, 1.0)})
    assert len(r.partitions) == 1 and r.partitions[0].returns == 1
    assert r.infeasible == 1
    r = analyse(sign, state={"x": (-1.0, 0.0)})  # x > 0 is infeasible: 0 is the top bound
    assert len(r.partitions) == 1 and r.partitions[0].returns == 0
    assert r.infeasible == 1


def test_a_degenerate_interval_is_one_point():
    r = analyse(sign, state={"x": (0.5, 0.5)})
    assert [(p.returns, p.witness) for p in r.partitions] == [(1, {"x": 0.5})]


def eq_half(x):
    if x == 0.5:
        return 2
    return 0


def test_equality_branch_of_measure_zero_is_found():
    r = analyse(eq_half, state={"x": (-1.0, 1.0)})
    assert len(r.partitions) == 2 and r.complete
    hit = by_returns(r)[2][0]
    assert hit.witness == {"x": 0.5} and hit.status == "sat"
    assert hit.condition == "x == 0.5"
    miss = by_returns(r)[0][0]
    assert miss.witness["x"] != 0.5 and miss.condition == "x != 0.5"


def eq_sum(x, y):
    if x + 2 * y == 0.3:
        return 1
    return 0


def test_equality_on_a_line_in_two_variables_is_found():
    r = analyse(eq_sum, state={"x": (-1.0, 1.0), "y": (-1.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [0, 1]
    w = by_returns(r)[1][0].witness
    assert w["x"] + 2 * w["y"] == 0.3  # in float64, as the program computes it


def nested_infeasible(x):
    if x > 0.5:
        if x < 0.2:
            return 0
        return 1
    return 2


def test_nested_infeasible_combination_is_counted_not_partitioned():
    r = analyse(nested_infeasible, state={"x": (0.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [1, 2]
    assert r.infeasible == 1
    assert r.complete
    w1 = by_returns(r)[1][0].witness["x"]
    assert 0.5 < w1 <= 1.0


def nested3(x, y):
    if x > 0:
        if y > x:
            return 1
        elif y > -x:
            return 2
        else:
            return 3
    else:
        if x * y > 0.1:
            return 4
        return 5


def test_nested_chain_all_five_leaves():
    r = analyse(nested3, state={"x": (-1.0, 1.0), "y": (-1.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [1, 2, 3, 4, 5]
    assert r.infeasible == 0
    w = {p.returns: p.witness for p in r.partitions}
    assert w[1]["x"] > 0 and w[1]["y"] > w[1]["x"]
    assert w[2]["x"] > 0 and -w[2]["x"] < w[2]["y"] <= w[2]["x"]
    assert w[3]["x"] > 0 and w[3]["y"] <= -w[3]["x"]
    assert w[4]["x"] <= 0 and w[4]["x"] * w[4]["y"] > 0.1
    assert w[5]["x"] <= 0 and w[5]["x"] * w[5]["y"] <= 0.1


def and_or(x, y):
    return 1 if (x > 0 and y > 0) or x < -0.5 else 0


def test_short_circuit_and_or():
    # x > 0: (y > 0 -> 1) | (y <= 0, then x < -0.5 is infeasible -> 0); x <= 0: x < -0.5 or not
    r = analyse(and_or, state={"x": (-1.0, 1.0), "y": (-1.0, 1.0)})
    assert len(r.partitions) == 4
    assert r.infeasible == 1
    assert sorted(p.returns for p in r.partitions) == [0, 0, 1, 1]


def chained(x):
    return 1 if 0.2 <= x <= 0.4 else 0


def test_chained_comparison():
    r = analyse(chained, state={"x": (-1.0, 1.0)})
    assert len(r.partitions) == 3 and r.infeasible == 0
    assert sorted(p.returns for p in r.partitions) == [0, 0, 1]
    inside = by_returns(r)[1][0].witness["x"]
    assert 0.2 <= inside <= 0.4


def truthy(x):
    return 1 if x else 0


def test_truthiness_of_a_real_is_a_branch_on_zero():
    r = analyse(truthy, state={"x": (-1.0, 1.0)})
    assert len(r.partitions) == 2
    assert by_returns(r)[0][0].witness == {"x": 0.0}


def int_times_real(k, x):
    return 1 if k * x > 1.5 else 0


def test_int_and_real_mixing():
    r = analyse(int_times_real, state={"k": range(0, 4), "x": (-1.0, 1.0)})
    assert len(r.partitions) == 2
    w = by_returns(r)[1][0].witness
    assert isinstance(w["k"], int) and w["k"] in (2, 3) and w["k"] * w["x"] > 1.5


def int_mod(k):
    return 1 if k % 3 == 1 else 0


def test_integer_modulo_branch():
    r = analyse(int_mod, state={"k": range(-3, 4)})
    assert len(r.partitions) == 2
    assert by_returns(r)[1][0].witness["k"] in (-2, 1)


def safe_div(x, y):
    return 1 if x / y > 1 else 0


def test_division_by_a_positive_symbolic_denominator():
    # the y == 0 case is a branch of its own, infeasible over [0.5, 1]
    r = analyse(safe_div, state={"x": (-1.0, 1.0), "y": (0.5, 1.0)})
    assert len(r.partitions) == 2 and r.infeasible == 1
    w = by_returns(r)[1][0].witness
    assert w["x"] / w["y"] > 1


def sym_action(x, u):
    return 1 if x + u > 0.5 else 0


def test_continuous_action_is_symbolic_and_in_the_witness():
    r = analyse(sym_action, state={"x": (-1.0, 1.0)}, action={"u": (-1.0, 1.0)})
    assert len(r.partitions) == 2
    for p in r.partitions:
        assert set(p.witness) == {"x", "u"} and p.action == {}
    w = by_returns(r)[1][0].witness
    assert w["x"] + w["u"] > 0.5


def enum_action(x, a):
    return 1 if x + a > 0.5 else 0


def test_enumerated_action_one_exploration_per_value():
    # a = -0.5: x > 1.0 is infeasible on [-1, 1]; a = 0.5: both sides
    r = analyse(enum_action, state={"x": (-1.0, 1.0)}, action={"a": [-0.5, 0.5]})
    got = sorted((p.action["a"], p.returns) for p in r.partitions)
    assert got == [(-0.5, 0), (0.5, 0), (0.5, 1)]
    assert r.infeasible == 1


# --------------------------------------------------------------------------- piecewise functions


def f_min(x):
    return min(x, 0.5)


def f_max_min(x):
    return max(min(x, 0.5), -0.5)


def f_abs(x):
    return abs(x)


def f_abs_shift(x):
    return abs(x - 0.3)


def f_abs_sum(x, y):
    return abs(x) + abs(y)


def f_min3(x, y):
    return min(x, y, 0.5)


def f_max2(x, y):
    return max(x, y)


def f_np_clip(x):
    return np.clip(x, -0.5, 0.5)


def f_np_clip_sym(x, y):
    return np.clip(x, -y, y)


def f_np_abs(x):
    return np.abs(x)


def f_np_maximum(x):
    return np.maximum(x, 0.2)


def f_np_minimum(x):
    return np.minimum(x, 0.2)


def f_np_where(x):
    return np.where(x > 0.3, x, -x)


def f_fabs(x):
    return math.fabs(x)


X1 = {"x": (-1.0, 1.0)}
XY = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}

PIECEWISE = [
    # (function, state, partitions, infeasible): counted by hand from the pieces
    (f_min, X1, 2, 0),
    (f_min, {"x": (0.6, 1.0)}, 1, 1),
    (f_max_min, X1, 3, 0),
    (f_abs, X1, 2, 0),
    (f_abs_shift, {"x": (0.0, 1.0)}, 2, 0),
    (f_abs_sum, XY, 4, 0),
    (f_min3, XY, 4, 0),
    (f_max2, XY, 2, 0),
    (f_np_clip, X1, 3, 0),
    (f_np_clip, {"x": (-0.2, 0.2)}, 1, 2),
    (f_np_clip_sym, {"x": (-1.0, 1.0), "y": (0.1, 0.5)}, 3, 0),
    (f_np_abs, X1, 2, 0),
    (f_np_maximum, X1, 2, 0),
    (f_np_minimum, X1, 2, 0),
    (f_np_where, X1, 2, 0),
    (f_fabs, X1, 2, 0),
]


@pytest.mark.parametrize("fn,state,n,infeasible", PIECEWISE,
                         ids=[f"{f.__name__}-{'-'.join(f'{k}{v}' for k, v in s.items())}" for f, s, _, _ in PIECEWISE])
def test_piecewise_counts(fn, state, n, infeasible):
    r = analyse(fn, state=state)
    assert len(r.partitions) == n
    assert r.infeasible == infeasible
    assert r.complete


def test_clip_witnesses_are_on_their_pieces():
    r = analyse(f_np_clip, state=X1)
    vals = sorted(float(p.returns) for p in r.partitions)
    assert vals[0] == -0.5 and vals[2] == 0.5
    for p in r.partitions:
        x = p.witness["x"]
        want = -0.5 if x < -0.5 else 0.5 if x > 0.5 else x
        assert float(p.returns) == want


# --------------------------------------------------------------------------- math functions


MATH = [
    # (name, function, bounds, the exact set of x where it returns 1, as a predicate)
    ("g_sqrt", lambda x: 1 if math.sqrt(x) > 0.5 else 0, (0.0, 2.0), lambda x: x > 0.25),
    ("g_np_sqrt", lambda x: 1 if np.sqrt(x) > 0.5 else 0, (0.0, 2.0), lambda x: x > 0.25),
    ("g_exp", lambda x: 1 if math.exp(x) > 2 else 0, (-2.0, 2.0), lambda x: x > math.log(2)),
    ("g_log", lambda x: 1 if math.log(x) > 0 else 0, (0.5, 2.0), lambda x: x > 1),
    ("g_tan", lambda x: 1 if math.tan(x) > 0.5 else 0, (-1.0, 1.0), lambda x: x > math.atan(0.5)),
    ("g_sin", lambda x: 1 if math.sin(x) > 0.5 else 0, (-1.0, 1.0), lambda x: x > math.asin(0.5)),
    ("g_np_sin", lambda x: 1 if np.sin(x) > 0.5 else 0, (-1.0, 1.0), lambda x: x > math.asin(0.5)),
    ("g_cos", lambda x: 1 if math.cos(x) > 0.5 else 0, (-2.0, 2.0), lambda x: abs(x) < math.acos(0.5)),
    ("g_np_cos", lambda x: 1 if np.cos(x) > 0.5 else 0, (-2.0, 2.0), lambda x: abs(x) < math.acos(0.5)),
    ("g_square", lambda x: 1 if np.square(x) > 0.25 else 0, (-1.0, 1.0), lambda x: abs(x) > 0.5),
    ("g_floor", lambda x: 1 if math.floor(x) == 0 else 0, (-1.0, 2.0), lambda x: 0 <= x < 1),
    ("g_ceil", lambda x: 1 if math.ceil(x) > 0 else 0, (-1.0, 2.0), lambda x: x > 0),
    ("g_round", lambda x: 1 if round(x) == 1 else 0, (-1.0, 2.0), lambda x: 0.5 < x < 1.5),
    ("g_mod", lambda x: 1 if x % 0.5 < 0.25 else 0, (-1.0, 1.0), lambda x: (x % 0.5) < 0.25),
    ("g_floordiv", lambda x: 1 if x // 0.5 == 1 else 0, (-1.0, 1.0), lambda x: 0.5 <= x < 1.0),
    ("g_cubic", lambda x: 1 if x**3 - x > 0 else 0, (-2.0, 2.0), lambda x: -1 < x < 0 or x > 1),
    ("g_inverse", lambda x: 1 if x**-1 > 2 else 0, (0.1, 2.0), lambda x: x < 0.5),
    ("g_pi", lambda x: 1 if x > math.pi / 4 else 0, (-1.0, 1.0), lambda x: x > math.pi / 4),
]


#: the functions of MATH by name (each named so: test ids and reports name it)
G = {name: fn for name, fn, _, _ in MATH}
for _name, _fn in G.items():
    _fn.__name__ = _fn.__qualname__ = _name


@pytest.mark.parametrize("fn,bounds,ones", [row[1:] for row in MATH], ids=list(G))
def test_math_functions_two_outcomes_on_the_right_sides(fn, bounds, ones):
    r = analyse(fn, state={"x": bounds})
    assert sorted(p.returns for p in r.partitions) == [0, 1]
    for p in r.partitions:
        x = p.witness["x"]
        assert p.returns == (1 if ones(x) else 0), (p.condition, x)
    # the condition of every partition agrees with the plain program away from the boundary
    c = r.classifier()
    for x in np.linspace(bounds[0], bounds[1], 101).tolist():
        got = c.classify({"x": x})
        assert got is not None and got != "unknown"
        assert got.returns == fn(x)


def int_of_real(x):
    return 1 if int(x) == 0 else 0


def test_int_of_a_real_truncates_toward_zero():
    # int(x) == 0 exactly for -1 < x < 1; over [-1.5, 2] int(x) takes -1, 0, 1 and 2
    r = analyse(int_of_real, state={"x": (-1.5, 2.0)})
    assert sorted(p.returns for p in r.partitions) == [0, 0, 0, 1]
    assert sorted(int(p.witness["x"]) for p in r.partitions) == [-1, 0, 1, 2]
    for p in r.partitions:
        assert p.returns == (1 if -1 < p.witness["x"] < 1 else 0)


def f32_array(x):
    a = np.array([x, 1.0], dtype=np.float32)
    if a[0] > 0.5:
        return 1
    return 0


def f32_store(x):
    a = np.zeros(2, dtype=np.float32)
    a[0] = x
    if a[0] > 0.5:
        return 1
    return 0


def test_float32_array_rounding_is_modelled():
    r = symseed.partition(f32_array, state={"x": (-1.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [0, 1] and not r.unknown
    x = 0.5 + 2.0**-30  # float32(x) == 0.5: the program returns 0
    assert f32_array(x) == 0
    got = r.classifier().classify({"x": x})
    assert got is not None and got != "unknown"
    assert got.returns == 0, got.condition
    check_witnesses(r, f32_array)


def test_float32_store_into_a_float32_array_is_refused_at_its_line():
    """Storing into np.zeros(..., dtype=float32) would round unseen: refused where the array is
    made (np.array(values, dtype=float32) is modelled, above)."""
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(f32_store, state={"x": (-1.0, 1.0)})
    assert e.value.filename == __file__
    assert e.value.lineno == f32_store.__code__.co_firstlineno + 1
    assert "np.zeros(..., dtype=float32)" in str(e.value)


def np_scalar_left(y):
    return 1 if np.float64(0.25) < y else 0


def np_array_element_left(y):
    c = np.array([0.25, 1.0])
    return 1 if c[0] < y else 0


def np_clip_constant(y):
    return 1 if np.clip(0.3, 0.0, 1.0) < y else 0


def np_where_constant(y):
    return 1 if np.where(y > 0.5, 0.375, 0.25) < y else 0


@pytest.mark.parametrize("fn", [np_scalar_left, np_array_element_left, np_clip_constant,
                                np_where_constant])
def test_numpy_scalar_on_the_left_of_a_comparison(fn):
    # each returns 1 exactly for y > its constant (0.25, 0.25, 0.3, and 0.25 or 0.375)
    r = analyse(fn, state={"y": (0.0, 1.0)})
    assert sorted(p.returns for p in r.partitions)[0] == 0
    assert {p.returns for p in r.partitions} == {0, 1}


def tenths(k):
    return 1 if k * 0.1 == 0.30000000000000004 else 0


def test_path_feasible_only_through_float_rounding_is_not_lost():
    assert [tenths(k) for k in range(5)] == [0, 0, 0, 1, 0]  # the program, in float64
    r = symseed.partition(tenths, state={"k": range(0, 5)})
    got = r.classifier().classify({"k": 3})
    assert got is not None, "k=3 takes a path the partitioning missed"
    assert got != "unknown" and got.returns == 1 and not r.unknown  # found, not left unknown


@pytest.mark.parametrize("fn,state,n", [
    (sign, X1, 2), (nested3, XY, 5), (and_or, XY, 4),
    (int_times_real, {"k": range(0, 4), "x": (-1.0, 1.0)}, 2), (int_mod, {"k": range(-3, 4)}, 2),
    (safe_div, {"x": (-1.0, 1.0), "y": (0.5, 1.0)}, 2), (f_abs_sum, XY, 4), (f_np_clip, X1, 3),
    (G["g_cos"], {"x": (-2.0, 2.0)}, 2), (G["g_exp"], {"x": (-2.0, 2.0)}, 2), (G["g_sqrt"], {"x": (0.0, 2.0)}, 2),
    (G["g_floor"], {"x": (-1.0, 2.0)}, 2), (G["g_round"], {"x": (-1.0, 2.0)}, 2), (G["g_mod"], X1, 2),
    (G["g_floordiv"], X1, 2), (G["g_inverse"], {"x": (0.1, 2.0)}, 2), (G["g_cubic"], {"x": (-2.0, 2.0)}, 2),
    (f32_array, X1, 2),
], ids=lambda v: getattr(v, "__name__", None))
def test_smtlib_is_smtlib2_over_the_declared_variables(fn, state, n):
    # n: the partitions of fn (one per side of each comparison; the four sign cases of
    # abs(x) + abs(y), clip's three pieces, nested3's five returns), all of them found
    r = symseed.partition(fn, state=state)
    assert len(r.partitions) == n and not r.unknown and not r.truncated
    for p in r.partitions:
        smt_parses(p.smtlib, smt_sorts(r))
        # the text is the partition's condition: its exact witness satisfies it
        assert p.status == "sat" and smt_holds(p.smtlib, p.witness), (p.smtlib, p.witness)


# --------------------------------------------------------------------------- loops


def countdown(x):
    n = 0
    while x > 1:
        x -= 1
        n += 1
    return n


def test_while_loop_one_path_per_iteration_count():
    # x in [0, 3.5]: 0, 1, 2 or 3 iterations; a fourth (x - 3 > 1) is infeasible
    r = analyse(countdown, state={"x": (0.0, 3.5)})
    assert sorted(p.returns for p in r.partitions) == [0, 1, 2, 3]
    assert r.infeasible == 1
    for p in r.partitions:
        n, x = p.returns, p.witness["x"]
        assert (x <= 1) if n == 0 else (n < x <= n + 1)
    assert by_returns(r)[0][0].condition == "x <= 1"


def bounded_for(x):
    for _ in range(3):
        if x > 0.5:
            x = x - 0.4
    return x


def test_for_loop_with_a_branch_in_the_body():
    # paths FFF, TFF, TTF, TTT; after an F nothing changes, so F->T is infeasible (3 times)
    r = analyse(bounded_for, state={"x": (0.0, 2.0)})
    assert len(r.partitions) == 4 and r.infeasible == 3
    lengths = sorted(sum(p.path) for p in r.partitions)
    assert lengths == [0, 1, 2, 3]


def test_loop_deeper_than_max_depth_is_cut_and_reported():
    r = symseed.partition(countdown, state={"x": (0.0, 50.0)}, max_depth=5)
    assert r.unknown, "a path deeper than max_depth must be reported as unknown"
    assert not r.complete
    assert any("path cut" in u.reason for u in r.unknown)
    check_witnesses(r, countdown)
    assert sorted(p.returns for p in r.partitions) == [0, 1, 2, 3, 4]


# --------------------------------------------------------------------------- grids and walls


GRID = [10, 20, 30, 40]
GRID_T = (10, 20, 30, 40)
GRID2 = [[1, 2, 3], [4, 5, 6]]
WALLS_SET = {(0, 1), (1, 1)}
WALLS_LIST = [(0, 1), (1, 1)]
WALLS_TUPLE = ((0, 1), (1, 1))
TABLE = {0: "a", 1: "b", 2: "c"}


def grid_lookup(k):
    return GRID[k]


def grid_tuple_lookup(k):
    return GRID_T[k]


def grid2_lookup(row, col):
    return GRID2[row][col]


def in_walls_set(r, c):
    return (r, c) in WALLS_SET


def in_walls_list(r, c):
    return (r, c) in WALLS_LIST


def in_walls_tuple(r, c):
    return (r, c) in WALLS_TUPLE


def dict_lookup(k):
    return TABLE[k]


@pytest.mark.parametrize("fn", [grid_lookup, grid_tuple_lookup])
def test_symbolic_index_into_a_list_gives_one_partition_per_index(fn):
    r = analyse(fn, state={"k": range(0, 4)})
    assert sorted(p.returns for p in r.partitions) == [10, 20, 30, 40]
    for p in r.partitions:
        assert GRID[p.witness["k"]] == p.returns


def test_symbolic_two_level_index():
    r = analyse(grid2_lookup, state=[Var("row", "int", 0, 1), Var("col", "int", 0, 2)])
    assert sorted(p.returns for p in r.partitions) == [1, 2, 3, 4, 5, 6]


def test_symbolic_dict_key():
    r = analyse(dict_lookup, state={"k": range(0, 3)})
    assert sorted(p.returns for p in r.partitions) == ["a", "b", "c"]


def _check_walls(fn, walls):
    r = analyse(fn, state=[Var("r", "int", 0, 2), Var("c", "int", 0, 2)])
    # a path fixes the membership answer; 9 cells bound the number of paths
    assert 2 <= len(r.partitions) <= 9
    assert {p.returns for p in r.partitions} == {True, False}
    c = r.classifier()
    for row in range(3):
        for col in range(3):
            got = c.classify({"r": row, "c": col})
            assert got is not None and got != "unknown", (row, col)
            assert got.returns == ((row, col) in walls), (row, col, got.condition)
    for p in r.partitions:
        assert p.returns == ((p.witness["r"], p.witness["c"]) in walls)


@pytest.mark.parametrize("fn,walls", [(in_walls_list, WALLS_LIST), (in_walls_tuple, WALLS_TUPLE)],
                         ids=["list", "tuple"])
def test_membership_of_a_cell_in_a_sequence_of_walls(fn, walls):
    _check_walls(fn, walls)


def test_membership_of_a_cell_in_a_set_of_walls():
    _check_walls(in_walls_set, WALLS_SET)


# --------------------------------------------------------------------------- the paper's Fig. 3


def fig3(p, v, a):
    v += a + math.cos(3 * p)
    p += v
    r = 0
    if p == 0.5:
        r = 100
    return p, v, r


def test_fig3_zero_measure_path_is_found_for_every_action():
    # for each a in {-1, 0, 1}, p + v + a + cos(3p) == 0.5 has solutions in the box
    # (a=-1: p=0, v=0.5; a=0: p=0, v=-0.5; a=1: p=1, v~-0.51), so 2 paths per action
    r = analyse(fig3, state={"p": (-1.0, 1.0), "v": (-1.0, 1.0)}, action={"a": [-1, 0, 1]})
    assert len(r.partitions) == 6 and r.complete
    for a in (-1, 0, 1):
        mine = [p for p in r.partitions if p.action == {"a": a}]
        assert sorted(p.returns[2] for p in mine) == [0, 100]
        hit = next(p for p in mine if p.returns[2] == 100)
        # the witness really takes the branch, in float64
        assert fig3(hit.witness["p"], hit.witness["v"], a)[0] == 0.5
        assert "==" in hit.condition and "cos" in hit.condition
    # a = -1 has the exact solution p = 0, v = 0.5 (cos 0 = 1)
    hit = next(p for p in r.partitions if p.action == {"a": -1} and p.returns[2] == 100)
    assert hit.status in ("sat", "delta-sat")


# --------------------------------------------------------------------------- Safari Car


@pytest.fixture(scope="module")
def safari():
    fn = function_target("examples/safari.py:step").function
    return fn, symseed.partition(fn, state=SAFARI_STATE, action=SAFARI_ACTION)


def test_safari_every_witness_replays_and_nothing_is_unknown(safari):
    fn, r = safari
    assert not r.unknown and not r.truncated and r.complete
    check_witnesses(r, fn)
    check_schema(r.to_json())


def test_safari_all_actions_have_partitions(safari):
    _, r = safari
    assert {p.action["a"] for p in r.partitions} == {0, 1, 2}


def test_safari_goal_summit_and_wall_paths_are_present_for_every_action(safari):
    _, r = safari
    for a in (0, 1, 2):
        mine = [p for p in r.partitions if p.action["a"] == a]
        goal = [p for p in mine if p.returns[2] == 1000.0]
        assert goal, f"no p' = 2.4 path for a={a}"
        for p in goal:
            assert p.returns[0] == 2.4 and p.returns[3] is True
        summit = [p for p in mine if p.returns[2] == 1.0]
        assert summit and all(0.6 <= p.returns[0] <= 0.65 for p in summit)
        wall = [p for p in mine if p.returns[0] == -1.2]
        assert wall and all(p.returns[1] == 0.0 for p in wall)
    # the goal is reachable from just below 2.4 only through p + v' >= 2.4 (the clamp)
    assert any(p.returns[2] == 1000.0 and p.witness["p"] < 2.4 for p in r.partitions)


@pytest.mark.slow  # the default suite's tests/engine/test_completeness.py classifies uniform
# samples of the same step and bounds (and compares their outcomes with plain runs)
def test_safari_completeness_by_sampling(safari):
    _, r = safari
    s = classify_samples(r, 2000, seed=1)
    assert s["misses"] == [] and s["unknown"] == 0
