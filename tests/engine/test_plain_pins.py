"""A variable pinned on a run computes plainly after (``engine.pinned``): Taxi's ``P[s]`` then
``decode(s)``. The path is the same as with every value's term kept (``plain_pins=False``, what
the k-step seeds' next states need); only values that the pin alone decides lose their terms."""

import numpy as np
import pytest

import symseed
from symseed.engine.concolic import PathRunner
from symseed.engine.pinned import PinnedNum
from symseed.engine.proxy import SymBool, SymNum
from symseed.engine.spec import Var

TABLE = {s: (s * 7) % 5 for s in range(8)}


def decode(s):
    row = TABLE[s]  # the pin: s takes its value
    out = [s % 4, s // 4, s * 2 - 1, 3 - s, s / 2, -s, abs(s - 5)]
    if s % 2 == 1:  # decided by the pin: no decision of the path
        out.append(row + 1)
    return s, out, s < 3, s == 5, hash(s), int(s), float(s)


def decode_and_compare(s, x):
    TABLE[s]
    return 1 if s + x > 4.5 else 0  # (a pinned variable with a symbolic one: a decision)


STATE = [Var("s", "int", 0, 7)]


def runs(fn, state, inputs, plain_pins):
    runner = PathRunner(lambda args: fn(*args), state, [], [fn.__globals__], plain_pins=plain_pins)
    return [runner.run(dict(i)) for i in inputs]


@pytest.mark.parametrize("s", [0, 1, 5, 6])
def test_after_the_pin_the_values_are_the_plain_programs_and_the_path_is_the_same(s):
    (plain, out, cut), = runs(decode, STATE, [{"s": s}], plain_pins=True)
    (kept, out_kept, _cut), = runs(decode, STATE, [{"s": s}], plain_pins=False)
    assert cut is None and plain.key == kept.key == (("=", s),)
    assert [lit for lit, _o in plain.decisions] == [lit for lit, _o in kept.decisions]
    me, values, less, equal, h, i, f = out
    assert isinstance(me, PinnedNum) and me.c == s  # the variable's own proxy, pinned
    want = decode(s)  # on a plain int
    assert values == want[1] and all(type(v) in (int, float) for v in values)
    assert (less, equal, h, i, f) == want[2:] and type(less) is bool and type(equal) is bool
    # the same values with every term kept
    assert [v.c if isinstance(v, SymNum) else v for v in out_kept[1]] == want[1]
    assert any(isinstance(v, SymNum) and v.t.variables() == {"s"} for v in out_kept[1])


def test_a_pinned_variable_meets_a_symbolic_one_as_a_symbolic_value():
    state = STATE + [Var("x", "real", 0.0, 4.0)]
    (run, out, _cut), = runs(decode_and_compare, state, [{"s": 3, "x": 2.0}], plain_pins=True)
    assert out == 1 and len(run.decisions) == 2
    term, outcome = run.decisions[1]
    assert term.variables() == {"s", "x"} and outcome is True


def test_the_partitions_of_a_table_step_are_the_same_either_way(monkeypatch):
    got = {}
    for plain_pins in (True, False):
        monkeypatch.setattr("symseed.engine.concolic.ConcolicRunner.plain_pins", plain_pins)
        r = symseed.partition(decode, state={"s": range(0, 8)})
        got[plain_pins] = [(p.condition, dict(p.witness), repr(p.returns)) for p in r.partitions]
    assert len(got[True]) == 8 and got[True] == got[False]


def test_a_pinned_proxy_in_an_array_comparison_stays_a_proxy():
    def step(s):
        TABLE[s]
        return np.array([1.0, 2.0]) > s  # numpy's loop compares the pinned proxy

    (run, out, _cut), = runs(step, STATE, [{"s": 1}], plain_pins=True)
    assert [bool(x.c) if isinstance(x, SymBool) else bool(x) for x in out] == [False, True]
