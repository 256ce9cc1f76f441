"""Properties of the partitioning of random branchy step functions.

Hypothesis writes small step functions as Python *source* (if/elif/else chains nested a few
levels, comparisons of linear and polynomial expressions with random constants, cos/sin,
min/max/abs/np.clip, reassignments and a bounded loop, every ``return`` tagged with a leaf label)
and the tests check, against oracles independent of the engine:

- soundness: every witness lies in the bounds, classifies to its own partition, satisfies its
  SMT-LIB condition exactly when "sat", and a plain float run of it returns what the partition says;
- completeness: uniform random inputs classify to a partition or "unknown", never None, and the
  leaf a plain run reaches is the leaf of that partition (so the set of leaves a plain run can
  reach is covered by the partitions);
- distinct partitions are distinct paths;
- determinism: a second analysis gives the same JSON (except stats.seconds);
- the JSON has the keys and types of contract.md.
"""

from __future__ import annotations

import ast
import json
import os
import re
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings, strategies as st

import symseed
from symseed import Var
from symseed.envs import safari_car
from symseed.errors import StepFunctionError

from symseed_testkit import (
    check_schema,
    check_witnesses,
    function_from_source,
    partition_ending,
    smt_holds,
    smt_parses,
    smt_sorts,
    uniform_points,
    without_seconds,
)

SETTINGS = dict(deadline=None, derandomize=True, database=None, print_blob=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
if os.environ.get("SYMSEED_TEST_NO_SHRINK"):  # report failing programs at once, unshrunk
    SETTINGS["phases"] = [Phase.explicit, Phase.generate]
SAMPLES = 2000


@dataclass
class Program:
    source: str
    variables: tuple[Var, ...]

    def __repr__(self) -> str:  # what hypothesis prints for a falsifying example
        bounds = ", ".join(f"{v.name}={'range' if v.type == 'int' else ''}({v.low}, {v.high})"
                           for v in self.variables)
        return f"Program[{bounds}]:\n{self.source}"

    def spec(self) -> dict:
        return {v.name: (range(int(v.low), int(v.high) + 1) if v.type == "int"
                         else (float(v.low), float(v.high))) for v in self.variables}


# --------------------------------------------------------------------------- the generator

# Constants: "dyadic" ones (multiples of 1/8) keep the program's float64 arithmetic on small
# values exact, so the float and the real reading of a condition agree; "decimal" ones (0.1, ...)
# are not exactly representable, and the program's rounding differs from exact arithmetic.
DYADIC = (0.25, -0.75, 1.125, 0.5, -1.375, 2.25, -0.125, 0.875, 1.625, -2.5, 3.0, -0.5, 1.0, 0.375,
          -3.25, 2.0)
DECIMAL = (0.3, -0.7, 1.1, 0.5, -1.3, 2.2, -0.2, 0.9, 1.7, -2.4, 0.1, -0.6, 1.4, 2.9, -3.1, 0.7)
FRACTIONS = (0.5, 0.25, 0.75, 0.1, 0.9, 0.4, 0.6, 0.0, 1.0, 0.33)


class _Gen:
    def __init__(self, draw, variables: list[Var], mode: str, cube: bool = True) -> None:
        self.draw = draw
        self.cube = cube
        self.vars = variables
        self.names = [v.name for v in variables]
        self.int_names = [v.name for v in variables if v.type == "int"]
        self.mode = mode
        self.leaves = 0
        self.loops = 0

    def const(self) -> str:
        return repr(self.draw(st.sampled_from(DYADIC if self.mode == "dyadic" else DECIMAL)))

    def inside(self) -> str:
        """A constant inside the bounds of some variable (so that both sides are likely feasible)."""
        v = self.draw(st.sampled_from(self.vars))
        x = float(v.low) + self.draw(st.sampled_from(FRACTIONS)) * (float(v.high) - float(v.low))
        q = 8 if self.mode == "dyadic" else 10
        return repr(round(x * q) / q)

    def var(self) -> str:
        return self.draw(st.sampled_from(self.names))

    def with_var(self) -> str:
        """An expression that depends on a variable."""
        if self.draw(st.booleans()):
            return self.var()
        return f"{self.const()} * {self.var()} + {self.const()}"

    def expr(self, depth: int = 0) -> str:
        d = self.draw
        kinds = ["var", "linear", "linear", "const"]
        if depth < 2:
            kinds += ["sum", "diff", "square", "product", "cube", "cos", "sin", "min", "max",
                      "abs", "clip", "div", "floor", "round", "mod", "np_max", "np_min", "where",
                      "sqrt", "exp", "np_cos", "np_square"]
            if not self.cube:
                kinds.remove("cube")
        return _EXPRS[d(st.sampled_from(kinds))](self, depth + 1)

    def cond(self) -> str:
        d = self.draw
        if self.int_names and d(st.integers(0, 9)) == 0:
            k = d(st.sampled_from(self.int_names))
            return f"{k} % {d(st.sampled_from([2, 3]))} == {d(st.sampled_from([0, 1]))}"
        op = d(st.sampled_from(["<", "<=", ">", ">=", "<", ">", "==", "!="]))
        left = self.expr()
        if not re.search(r"\b[xyz]\b", left):  # a condition on constants only is dead code
            left = self.with_var()
        right = self.expr() if d(st.integers(0, 2)) == 0 else self.inside()
        c = f"{left} {op} {right}"
        if d(st.integers(0, 5)) == 0:
            c = f"({c}) {d(st.sampled_from(['and', 'or']))} ({self.with_var()} > {self.inside()})"
        return c

    def leaf(self, ind: str) -> list[str]:
        self.leaves += 1
        return [f"{ind}return ({self.leaves}, {self.expr()})"]

    def block(self, ind: str, depth: int) -> list[str]:
        d = self.draw
        lines: list[str] = []
        if d(st.integers(0, 2)) == 0:
            lines.append(f"{ind}{self.var()} = {self.expr()}")
        if self.loops == 0 and depth == 0 and d(st.integers(0, 3)) == 0:
            self.loops += 1
            v = self.var()
            lines += [f"{ind}for _ in range({d(st.sampled_from([2, 3, 1]))}):",
                      f"{ind}    if {self.cond()}:",
                      f"{ind}        {v} = {v} - {self.draw(st.sampled_from(['0.5', '1.0', '0.25', '2.0']))}"]
        if depth >= 3 or self.leaves >= 8 or (depth > 0 and d(st.integers(0, 2)) == 0):
            return lines + self.leaf(ind)
        n = d(st.sampled_from([2, 1, 3]))
        for i in range(n):
            lines.append(f"{ind}{'if' if i == 0 else 'elif'} {self.cond()}:")
            lines += self.block(ind + "    ", depth + 1)
        if d(st.booleans()):
            lines.append(f"{ind}else:")
            lines += self.block(ind + "    ", depth + 1)
        else:
            lines += self.leaf(ind)  # fall through
        return lines


def _square(g: _Gen, n: int) -> str:
    v = g.var()
    return f"{v} * {v}"


def _div(g: _Gen, n: int) -> str:  # a denominator that cannot be zero
    v = g.var()
    return f"{g.expr(n)} / ({v} * {v} + 1.0)"


def _clip(g: _Gen, n: int) -> str:
    a, b = sorted([float(g.inside()), float(g.inside())])
    x = g.with_var() if g.draw(st.integers(0, 4)) else g.expr(n)  # may be constant
    return f"np.clip({x}, {a!r}, {b + 0.5!r})"


def _unary(fn: str) -> Callable[[_Gen, int], str]:
    return lambda g, n: f"{fn}({g.with_var()})"


def _binary(fn: str, var_first: bool) -> Callable[[_Gen, int], str]:
    """``fn`` of an expression with a variable and any expression (drawn in argument order)."""
    if var_first:
        return lambda g, n: f"{fn}({g.with_var()}, {g.expr(n)})"
    return lambda g, n: f"{fn}({g.expr(n)}, {g.with_var()})"


def _infix(op: str) -> Callable[[_Gen, int], str]:
    return lambda g, n: f"({g.expr(n)} {op} {g.expr(n)})"


#: kind -> an expression of that kind (``n``: the depth of its subexpressions), each drawing
#: what it needs from left to right
_EXPRS: dict[str, Callable[[_Gen, int], str]] = {
    "var": lambda g, n: g.var(),
    "const": lambda g, n: g.const(),
    "linear": lambda g, n: f"{g.const()} * {g.var()} + {g.const()}",
    "sum": _infix("+"),
    "diff": _infix("-"),
    "square": _square,
    "product": lambda g, n: f"{g.var()} * {g.var()}",
    "cube": lambda g, n: f"{g.var()} ** 3",
    "cos": lambda g, n: f"math.cos({g.const()} * {g.var()})",
    "sin": lambda g, n: f"math.sin({g.var()})",
    "min": _binary("min", True),
    "max": _binary("max", False),
    "abs": lambda g, n: f"abs({g.with_var()} - {g.inside()})",
    "clip": _clip,
    "div": _div,
    "floor": _unary("math.floor"),
    "round": _unary("round"),
    "mod": lambda g, n: f"{g.with_var()} % {g.draw(st.sampled_from(['2.0', '0.5', '1.5', '3']))}",
    "np_max": _binary("np.maximum", True),
    "np_min": _binary("np.minimum", False),
    "where": lambda g, n: f"np.where({g.with_var()} > {g.inside()}, {g.expr(n)}, {g.with_var()})",
    "sqrt": lambda g, n: f"math.sqrt(abs({g.with_var()}))",
    "exp": lambda g, n: f"math.exp({g.draw(st.sampled_from(['0.5', '-0.25', '0.125']))} * {g.var()})",
    "np_cos": _unary("np.cos"),
    "np_square": _unary("np.square"),
}


@st.composite
def programs(draw, mode: str = "dyadic", ints: bool = True, cube: bool = True) -> Program:
    """A random step function of 1-3 variables (reals, and integers when ``ints``); ``cube``:
    whether ``v ** 3`` may appear."""
    n = draw(st.sampled_from([2, 1, 3]))
    variables = []
    q = 4 if mode == "dyadic" else 10
    for name in ["x", "y", "z"][:n]:
        if ints and draw(st.integers(0, 3)) == 0:
            lo = draw(st.integers(-5, 5))
            variables.append(Var(name, "int", lo, lo + draw(st.sampled_from([4, 6, 2, 9, 0]))))
        else:
            lo = draw(st.integers(-3 * q, 3 * q)) / q
            width = draw(st.sampled_from([2.0, 3.5, 1.0, 5.0, 0.5, 4.0, 1.5]))
            variables.append(Var(name, "real", lo, lo + width))
    g = _Gen(draw, variables, mode, cube)
    body = g.block("    ", 0)
    src = ("import math\nimport numpy as np\n\n\n"
           f"def step({', '.join(v.name for v in variables)}):\n" + "\n".join(body) + "\n")
    return Program(src, tuple(variables))


# --------------------------------------------------------------------------- the checks


def _state_of(message: str) -> dict:
    """The state named by a StepFunctionError message: '... on the state (x=7, y=0.25)' or
    '... when replayed on its witness (x=7, y=0.25)'."""
    m = re.search(r"(?:state|witness) \(([^)]*)\)", message)
    assert m, message
    out = {}
    for item in m.group(1).split(", "):
        k, _, v = item.partition("=")
        out[k] = ast.literal_eval(v)
    return out


def _analyse(prog: Program):
    fn = function_from_source(prog.source)
    try:
        r = symseed.partition(fn, state=prog.spec(), max_paths=2000, timeout=20, seed=0)
    except StepFunctionError as e:
        # the engine's run returned where the plain run raised (a path that raises under the
        # engine too is a partition): legitimate only if the plain program raises on that
        # state (then reject the program); otherwise the engine is wrong
        state = _state_of(str(e).split("\n", 1)[0])
        try:
            fn(**state)
        except Exception:
            assume(False)
        raise
    return fn, r


def _check_complete(prog: Program, fn, r, n: int, seed: int) -> None:
    """Uniform points classify to a partition that ends as the plain run does: the first
    value it returns, or the type of what it raises."""
    rng = np.random.default_rng(seed)
    c = r.classifier()
    endings = {_first(partition_ending(p)) for p in r.partitions}
    for pt in uniform_points(prog.variables, n, rng):
        got = c.classify(pt)
        assert got is not None, f"{pt} takes a path the partitioning missed"
        end = _first(_run(fn, pt))
        if got != "unknown":
            assert _first(partition_ending(got)) == end, (pt, got.condition, got.returns, end)
        elif not r.unknown:
            raise AssertionError("classified unknown without unknown paths")
        if r.complete:
            assert end in endings, (pt, end, endings)


def _run(fn, pt: dict) -> tuple[str, object]:
    try:
        return "returns", fn(**pt)
    except Exception as e:  # noqa: BLE001 - the step's own exception is the answer
        return "raises", type(e).__qualname__


def _first(end: tuple[str, object]) -> tuple[str, object]:
    """The generated programs return (leaf, ...): the leaf names the path's end."""
    kind, value = end
    return (kind, value[0]) if kind == "returns" else end


def _check_all(prog: Program) -> None:
    fn, r = _analyse(prog)
    # (a) soundness, (c) distinct paths
    check_witnesses(r, fn)
    # (e) the JSON contract
    j = r.to_json()
    check_schema(j)
    assert [v["name"] for v in j["state"]] == [v.name for v in prog.variables]
    for p in j["partitions"]:
        if p["status"] == "sat":
            assert smt_holds(p["smtlib"], p["witness"])
    # (b) completeness
    if not r.truncated:
        _check_complete(prog, fn, r, SAMPLES, seed=len(prog.source))


# Each example classifies 2,000 uniform points: the two properties run their full 35 and 30
# examples with the slow tests, and 8 and 7 examples in the default suite (*_quick).
@pytest.mark.slow
@settings(max_examples=35, **SETTINGS)
@given(programs("dyadic", ints=True))
def test_random_programs_exact_constants(prog):
    """Constants exact in binary: the float64 run and the exact reading of a condition agree."""
    _check_all(prog)


@pytest.mark.slow
@settings(max_examples=30, **SETTINGS)
@given(programs("decimal", ints=True))
def test_random_programs_decimal_constants(prog):
    """Constants such as 0.1, 2.9: the program's rounding is not exact arithmetic."""
    _check_all(prog)


def with_examples(prop, strategy, n: int) -> None:
    """The Hypothesis property ``prop`` with a budget of ``n`` examples: the same function and
    settings, so the same derandomized seed (Hypothesis plans its draws by the budget: they are
    not the full run's first ``n``)."""
    settings(max_examples=n, **SETTINGS)(given(strategy)(prop.hypothesis.inner_test))()


def test_random_programs_exact_constants_quick():
    with_examples(test_random_programs_exact_constants, programs("dyadic", ints=True), 8)


def test_random_programs_decimal_constants_quick():
    with_examples(test_random_programs_decimal_constants, programs("decimal", ints=True), 7)


@settings(max_examples=20, **SETTINGS)
@given(programs("decimal", ints=True))
def test_random_programs_smtlib_parses(prog):
    """Every partition's smtlib is SMT-LIB 2 over the declared variables (cvc5 parses it)."""
    _fn, r = _analyse(prog)
    for p in r.partitions:
        smt_parses(p.smtlib, smt_sorts(r))


@settings(max_examples=20, **SETTINGS)
@given(programs("decimal", ints=True))
def test_random_programs_deterministic(prog):
    _fn, r1 = _analyse(prog)
    _fn, r2 = _analyse(prog)  # a fresh function object from the same source
    j1, j2 = without_seconds(r1.to_json()), without_seconds(r2.to_json())
    assert json.dumps(j1, sort_keys=True) == json.dumps(j2, sort_keys=True)
    assert [p.path for p in r1.partitions] == [p.path for p in r2.partitions]


# --------------------------------------------------------------------------- across processes

_RUNNER = """
import json, sys
sys.path.insert(0, {testdir!r})
import symseed
from symseed_testkit import function_from_source, without_seconds
fn = function_from_source({source!r})
r = symseed.partition(fn, state={spec}, action={action}, seed=0)
print(json.dumps(without_seconds(r.to_json()), sort_keys=True))
"""


def _fresh_json(source: str, spec: str, hashseed: int, action: str = "None") -> str:
    code = _RUNNER.format(testdir=str(Path(__file__).parent), source=source, spec=spec,
                          action=action)
    env = dict(os.environ, PYTHONHASHSEED=str(hashseed))
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_safari_same_json_in_fresh_processes():
    # the source of examples/safari.py's step (the package's, which that file imports)
    source = Path(safari_car.__file__).read_text()
    spec, action = "{'p': (-1.2, 2.4), 'v': (-0.07, 0.07)}", "{'a': [0, 1, 2]}"
    assert _fresh_json(source, spec, 1, action) == _fresh_json(source, spec, 2, action)


NONDET_PROGRAM = """\
import math
import numpy as np


def step(x, y, z):
    if round(x) >= math.exp(0.125 * x):
        if round(z) != math.exp(0.5 * z):
            if max(abs(z - 1.6), 0.3 * y + -0.7) > abs(-1.3 * z + 1.7 - 0.4):
                return (1, 0)
            elif (y * y <= np.square(x)) and (x > 2.5):
                return 2
            return (3, np.minimum((2.9 * y + 2.9 + 0.5 * x + 2.9), z))
        return 9
    return 10
"""


@pytest.mark.slow  # in ./run slow: the default suite stays under CI's 6 minutes
def test_same_json_in_fresh_processes():
    """This program (found by the determinism property) once gave other witnesses and run counts
    from one process to the next."""
    spec = "{'x': (0.3, 5.3), 'y': range(-5, 1), 'z': (-0.1, 3.4)}"
    outs = {_fresh_json(NONDET_PROGRAM, spec, seed) for seed in (1, 2)}
    assert len(outs) == 1


def test_generator_produces_branchy_programs():
    """The generator is not degenerate: it writes nested chains, loops and several leaves."""
    seen = {"elif": 0, "for _": 0, "math.cos": 0, "np.clip": 0, "min(": 0, "abs(": 0,
            "np.where": 0, " / (": 0, "round(": 0, " % ": 0, "** 3": 0}
    leaves = []

    @settings(max_examples=60, **SETTINGS)
    @given(programs("decimal"))
    def collect(prog):
        compile(prog.source, "<generated>", "exec")
        for k in seen:
            seen[k] += k in prog.source
        leaves.append(prog.source.count("return ("))

    collect()
    assert all(v > 0 for v in seen.values()), seen
    assert max(leaves) >= 5 and sum(leaves) / len(leaves) >= 2.5


MISSED_PATH_PROGRAM = """\
import math
import numpy as np


def step(x, y):
    x = np.square(0.25 * x + 3.0)
    for _ in range(2):
        if (x * y < 2.0) and (0.25 * x + 0.25 > 2.0):
            x = x - 0.5
    if (0.25 * x + 0.25 < 2.0) and (0.25 * x + 0.25 > 2.0):
        x = math.exp(0.5 * x)
        return (1, math.floor(0.25 * x + 0.25))
    elif (math.sqrt(abs(y)) + abs(x - 2.0)) < x:
        return (2, max(abs(x - 2.0), 0.875 * x + 0.25))
    return (3, x)
"""


def test_a_feasible_branch_found_by_the_properties_is_not_refuted():
    """Found by the exact-constants property (with another seed than the committed one): after
    x = (0.25 x + 3)^2, in [10.6, 14.1], the branch x * y >= 2 is taken for y above ~0.15 of
    [-1.75, 0.25]. The block query that closes a run's goals at once (any input leaving the path
    at one of them) held the sqrt(-y) of the y < 0 branch in one disjunct, and z3's sqrt axiom,
    asserted unguarded, made y <= 0 hold in all of them: the analysis reported only the two
    partitions with y * x < 2, complete. Now the third (both loop tests false) is found, and
    the partitions cover the box."""
    fn = function_from_source(MISSED_PATH_PROGRAM)
    r = symseed.partition(fn, state={"x": (1.0, 3.0), "y": (-1.75, 0.25)}, max_paths=2000,
                          timeout=20, seed=0)
    point = {"x": 2.776479860739671, "y": 0.17043614153699305}
    assert fn(**point)[0] == 2
    assert r.complete and not r.unknown and len(r.partitions) == 3
    classify = r.classifier().classify
    assert classify(point) is not None
    rng = np.random.default_rng(0)
    xs, ys = rng.uniform(1.0, 3.0, 300), rng.uniform(-1.75, 0.25, 300)
    assert all(classify({"x": float(a), "y": float(b)}) is not None for a, b in zip(xs, ys))
