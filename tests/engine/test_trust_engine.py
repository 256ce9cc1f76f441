"""Regressions of issue 6 (engine half): no wrong answer under default options, every fault
contained. Each test failed on main before the fix it guards."""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

import pytest
import z3

import symseed
from symseed.core import terms as T
from symseed.errors import UnsupportedConstruct


def _replays_on_its_path(r, f) -> None:
    cl = r.classifier()
    for p in r.partitions:
        assert cl.classify(dict(p.witness)) is p
        assert f(**p.witness) == p.returns


# --------------------------------------------------------------------------- float rounding


def round_trip(x):
    if (x + 0.1) - 0.1 != x:  # false over the reals, true in float64 for most x in [-1, 1]
        return 1
    return 0


def square_round_trip(x):
    if x * x * 0.7 / 0.7 != x * x:
        return 1
    return 0


@pytest.mark.parametrize("f", [round_trip, square_round_trip])
def test_branch_feasible_only_in_float64_is_found_by_default(f):
    r = symseed.partition(f, state={"x": (-1.0, 1.0)})
    assert r.complete
    assert sorted(p.returns for p in r.partitions) == [0, 1]
    assert r.stats.rounding_unverified == 0
    _replays_on_its_path(r, f)


def test_assume_real_arithmetic_is_the_explicit_fast_opt_in():
    r = symseed.partition(round_trip, state={"x": (-1.0, 1.0)}, assume_real_arithmetic=True)
    # the shadows' model happens to replay here, or the branch is counted, never silently both
    assert len(r.partitions) + r.stats.rounding_unverified == 2


def clipped_position(p, v):
    v2 = v - 0.001
    if v2 < 0.0:
        if p + v2 > 0.6:  # p <= 0.6: infeasible over the reals and (rounding is monotone) in floats
            return 2
        return 1
    return 0


def braking(v, p):
    if v - 10.0 > 0.0:
        if p + v * 2.0 - 10.0 < 10.0:  # needs v <= 10 over the reals; in float64 too (bit-exact)
            return 2
        return 1
    return 0


@pytest.mark.parametrize("f, state, infeasible", [
    (clipped_position, {"p": (-1.2, 0.6), "v": (-0.07, 0.07)}, 1),
    (braking, {"v": (0.0, 15.0), "p": (0.0, 10.0)}, 1),
])
def test_branch_infeasible_in_float64_is_proved_not_assumed(f, state, infeasible):
    r = symseed.partition(f, state=state)
    assert r.complete and r.infeasible == infeasible
    assert r.stats.rounding_unverified == 0


# --------------------------------------------------------------------------- swallowed signals


def swallows_refusal(x):
    try:
        y = math.frexp(x)[0]  # refused: it would drop the symbolic value
    except:  # noqa: E722
        y = 0.0
    return y


def swallows_refusal_base(x):
    try:
        return {x: 1}[x]  # hashing a symbolic real: refused
    except BaseException:
        return 0


@pytest.mark.parametrize("f, line", [(swallows_refusal, "y = math.frexp(x)[0]"),
                                     (swallows_refusal_base, "return {x: 1}[x]")])
def test_refusal_swallowed_by_the_step_is_still_a_refusal(f, line):
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(f, state={"x": (-1.0, 1.0)})
    src = Path(__file__).read_text().splitlines()
    assert e.value.filename == __file__ and line in src[e.value.lineno - 1]


def swallows_depth_cut(x):
    n = 0
    try:
        while x > 0:
            x = x - 0.25
            n += 1
    except BaseException:
        return -1
    return n


def test_depth_cut_swallowed_by_the_step_is_unknown_not_a_path():
    r = symseed.partition(swallows_depth_cut, state={"x": (-1.0, 10.0)}, max_depth=5)
    assert not r.complete
    assert all(p.returns != -1 for p in r.partitions)
    assert sorted(p.returns for p in r.partitions) == [0, 1, 2, 3, 4]
    # x > 0 decided true 5 times, then the 6th decision either way: two cut subtrees
    assert [u.reason for u in r.unknown] == ["path cut: more than 5 decisions on one path"] * 2


# --------------------------------------------------------------------------- bounds


def near_max(x):
    if x > 1.5e308:
        return 1
    return 0


def test_witnesses_stay_inside_bounds_near_the_float64_limit():
    hi = 1.7976931348623157e308
    r = symseed.partition(near_max, state={"x": (1e308, hi)})
    assert r.complete and sorted(p.returns for p in r.partitions) == [0, 1]
    for p in r.partitions:
        assert math.isfinite(p.witness["x"]) and 1e308 <= p.witness["x"] <= hi


def test_witnesses_stay_inside_bounds_across_the_whole_float64_range():
    hi = 1.7976931348623157e308
    r = symseed.partition(lambda x: 1 if x * 0.5 > 1e307 else 0, state={"x": (-hi, hi)})
    assert r.complete and len(r.partitions) == 2
    for p in r.partitions:
        assert math.isfinite(p.witness["x"]) and -hi <= p.witness["x"] <= hi


# --------------------------------------------------------------------------- deadline


def spins(x):
    if x > 0.5:
        while True:  # never returns, and swallows what it can
            try:  # noqa: SIM105 (the step function's own try, as a user's would be)
                pass
            except Exception:
                pass
    return 0


def test_timeout_interrupts_a_step_that_never_returns():
    t0 = time.monotonic()
    r = symseed.partition(spins, state={"x": (-1.0, 1.0)}, timeout=1.5)
    assert time.monotonic() - t0 < 1.5 + 5  # generous: the documented slack is about 1 s
    assert [p.returns for p in r.partitions] == [0]
    assert r.truncated and not r.complete
    assert [u.condition for u in r.unknown] == ["x > 0.5"]
    assert "interrupted at the deadline" in r.unknown[0].reason


def spins_swallowing_everything(x):
    if x > 0.5:
        while True:
            try:
                while True:
                    pass
            except BaseException:  # swallows the deadline signal too: it is raised again
                pass
    return 0


def test_timeout_interrupts_a_step_that_swallows_the_deadline_signal():
    t0 = time.monotonic()
    r = symseed.partition(spins_swallowing_everything, state={"x": (-1.0, 1.0)}, timeout=1.0)
    assert time.monotonic() - t0 < 1.0 + 5
    assert r.truncated and [u.condition for u in r.unknown] == ["x > 0.5"]


def slow_many_paths(x):
    time.sleep(0.2)
    return int(x * 8)  # one pinned value per integer part: 16 paths


def test_timeout_bounds_a_slow_step_with_many_paths():
    t0 = time.monotonic()
    r = symseed.partition(slow_many_paths, state={"x": (-1.0, 1.0)}, timeout=1.5)
    assert time.monotonic() - t0 < 1.5 + 5
    assert r.truncated and 0 < len(r.partitions) < 15


# --------------------------------------------------------------------------- output size


def loop_300(x):
    for i in range(300):
        x = x + 0.001
        if x > 5.0:
            return i
    return -1


def int_loop_300(n):
    for i in range(300):
        n = n + 3
        if n > 10**6:
            return i
    return -1


def _check_linear_output(r, var: str, full_at_least: int, json_below: int) -> None:
    assert r.complete and len(r.partitions) == 1
    full = len(r.partitions[0].condition)  # the self-contained infix text is quadratic
    j = r.to_json()
    text = json.dumps(j)
    assert full > full_at_least and len(text) < json_below, (full, len(text))
    defs = j["definitions"]
    seen: set[str] = set()
    for name, body in defs.items():  # each definition uses variables and earlier names only
        assert T_names(body) <= seen | {var}, name
        seen.add(name)
    assert T_names(j["partitions"][0]["condition"]) <= seen | {var}
    smt = j["partitions"][0]["smtlib"]
    assert smt.count("(define-fun ") > 10 and smt.rstrip().endswith(")")
    s = z3.Solver()
    s.from_string(f"(declare-const {var} {'Int' if var == 'n' else 'Real'})\n" + smt)
    assert s.check() == z3.sat


@pytest.mark.slow
def test_output_of_a_300_step_integer_loop_path_is_linear():
    r = symseed.partition(int_loop_300, state={"n": range(0, 100)})
    _check_linear_output(r, "n", 150_000, 60_000)


def test_printing_a_300_step_loop_condition_is_linear():
    x = T.mk_var("x", T.REAL)
    lits = []
    for _ in range(300):
        x = T.mk_add(x, T.mk_const(0.001))
        lits.append(T.mk_cmp("le", x, T.mk_const(5.0)))
    cond = T.conjunction(lits)
    smt = T.to_smtlib(cond)
    assert len(smt) < 100_000  # written out in full: about 2.8 MB
    s = z3.Solver()
    s.from_string("(declare-const x Real)\n" + smt)
    assert s.check() == z3.sat
    shared = T.linear_names(lits)
    names = {t.id: f"e{i + 1}" for i, t in enumerate(shared)}
    text = " && ".join(T.to_infix(l, names) for l in lits)
    text += "".join(T.to_infix(t, {k: v for k, v in names.items() if k != t.id}) for t in shared)
    assert len(text) < 60_000 < len(" && ".join(T.to_infix(l) for l in lits))


@pytest.mark.slow
def test_output_of_a_300_step_float_loop_path_is_linear():
    r = symseed.partition(loop_300, state={"x": (0.0, 1.0)}, assume_real_arithmetic=True)
    _check_linear_output(r, "x", 300_000, 120_000)


def T_names(text: str) -> set[str]:
    return set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", text)) - {"true", "false"}


def test_small_output_stays_self_contained():
    r = symseed.partition(clipped_position, state={"p": (-1.2, 0.6), "v": (-0.07, 0.07)})
    j = r.to_json()
    assert "definitions" not in j
    assert all(p["smtlib"].startswith("(assert ") for p in j["partitions"])


# --------------------------------------------------------------------------- engine limits


def long_chain(x):
    for _ in range(1200):
        x = x * 1.0001 + 0.001
    if x > 0.5:
        return 1
    return 0


def test_a_chain_of_1200_operations_is_followed():
    r = symseed.partition(long_chain, state={"x": (-1.0, 1.0)})
    assert sorted(p.returns for p in r.partitions) == [0, 1]
    assert all(p.status == "sat" for p in r.partitions)


def grid(r, c):
    if (r & 3) == 1 and (c >> 1) == 2 and (r | 4) != 5 and (c ^ 1) > 2 and (r << 2) < 20 and ~r < -2:
        return 1
    if (r & 10) == (c & -3):
        return 2
    return 0


def test_bitwise_operators_on_symbolic_integers_are_exact():
    r = symseed.partition(grid, state={"r": range(-8, 10), "c": range(-8, 10)})
    assert r.complete
    cl = r.classifier()
    keys = set()
    for a in range(-8, 10):
        for b in range(-8, 10):
            p = cl.classify({"r": a, "c": b})
            assert p is not None and p.returns == grid(a, b)
            keys.add(p.id)
    assert keys == {p.id for p in r.partitions}  # every partition is reached by some input


def two_symbolic_masks(r, c):
    return r & c


def test_bitwise_of_two_symbolic_integers_is_refused_at_its_line():
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(two_symbolic_masks, state={"r": range(0, 4), "c": range(0, 4)})
    assert "bitwise & of two symbolic integers" in str(e.value)
    assert e.value.lineno == two_symbolic_masks.__code__.co_firstlineno + 1


# --------------------------------------------------------------------------- repeated literals


def twice(x):
    if min(x, 0.5) > 0.2 and min(x, 0.5) > 0.2:
        return 1
    return 0


def test_repeated_literals_are_dropped():
    r = symseed.partition(twice, state={"x": (-1.0, 1.0)})
    for p in r.partitions:
        lits = p.condition.split(" && ")
        assert len(lits) == len(set(lits)), p.condition
    assert sorted(p.condition for p in r.partitions) == sorted(
        ["x <= 0.5 && x > 0.2", "x <= 0.5 && x <= 0.2", "x > 0.5"])


def deep_and(x):
    c = x > 0.0
    for i in range(3000):
        c = c & (x > i * 1e-4)
    if c:
        return 1
    return 0


def test_a_condition_nested_3000_deep_is_followed():
    r = symseed.partition(deep_and, state={"x": (-1.0, 1.0)})
    assert r.complete and sorted(p.returns for p in r.partitions) == [0, 1]
