"""Errors of the Python API: their classes, their message texts, and where they point.

Unsupported constructs must raise UnsupportedConstruct naming the user's file and line (computed
here from the source written), never a wrong answer; a step that raises on some states has a
raising partition there (tests/engine/test_raising.py), while a raise the plain program does not
make is symseed's failure; a non-deterministic step gives NondeterminismError.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import symseed
from symseed import Options, Var
from symseed.engine.raises import Raised
from symseed.errors import (
    BoundsError,
    EngineLimitError,
    NondeterminismError,
    StepFunctionError,
    SymseedError,
    TargetError,
    UnsupportedConstruct,
    UsageError,
)
from symseed.targets import load_function

from symseed_testkit import REPO, line_of, module_from_source


def one(x):
    return 1 if x > 0 else 0


def two(x, y):
    return 1 if x > y else 0


# --------------------------------------------------------------------------- the hierarchy


def test_error_hierarchy():
    assert issubclass(BoundsError, UsageError) and issubclass(TargetError, UsageError)
    for cls in (UsageError, UnsupportedConstruct, StepFunctionError, NondeterminismError):
        assert issubclass(cls, SymseedError) and issubclass(cls, Exception)


# --------------------------------------------------------------------------- bounds


@pytest.mark.parametrize("bounds,message", [
    ((-math.inf, 1.0), "Bounds must be finite, got low=-inf for 'x'"),
    ((0.0, math.inf), "Bounds must be finite, got high=inf for 'x'"),
    ((math.nan, 1.0), "Bounds must be finite, got low=nan for 'x'"),
    ((-1.0, math.nan), "Bounds must be finite, got high=nan for 'x'"),
    ((1.0, -1.0), "Bounds are inverted, got low=1.0 > high=-1.0 for 'x'"),
])
def test_bad_real_bounds(bounds, message):
    with pytest.raises(BoundsError) as e:
        symseed.partition(one, state={"x": bounds})
    assert str(e.value) == message


def test_bounds_of_an_action_are_checked_too():
    def f(x, u):
        return x + u
    with pytest.raises(BoundsError) as e:
        symseed.partition(f, state={"x": (0.0, 1.0)}, action={"u": (-math.inf, 0.0)})
    assert str(e.value) == "Bounds must be finite, got low=-inf for 'u'"


@pytest.mark.parametrize("kwargs,message", [
    ({"state": {"x": range(3, 3)}},
     "An integer state variable needs a non-empty range with step 1, got range(3, 3) for 'x'"),
    ({"state": {"x": range(0, 10, 2)}},
     "An integer state variable needs a non-empty range with step 1, got range(0, 10, 2) for 'x'"),
    ({"state": {"x": "0:1"}},
     "A state variable is (low, high), range(a, b) or a list of values, got '0:1' for 'x'"),
    ({"state": {"x": (0.0, 1.0, 2.0)}},
     "A state variable is (low, high), range(a, b) or a list of values, got (0.0, 1.0, 2.0) for 'x'"),
    ({"state": {}}, "partition needs at least one state or action variable"),
    ({"state": [Var("x", "real", 0, 1), Var("x", "real", 0, 1)]},
     "Variable names must be unique, got 'x' twice"),
    ({"state": {"x": (0.0, 1.0)}, "max_paths": 0}, "max_paths must be at least 1, got 0"),
    ({"state": {"x": (0.0, 1.0)}, "timeout": -1.0},
     "timeout must be positive, finite seconds (None for no limit), got -1.0"),
    ({"state": {"x": (0.0, 1.0)}, "options": Options(), "max_paths": 3},
     "pass either options= or individual option keywords, not both"),
])
def test_usage_errors_of_partition(kwargs, message):
    with pytest.raises(UsageError) as e:
        symseed.partition(one, **kwargs)
    assert str(e.value) == message


@pytest.mark.parametrize("args,kwargs,error,message", [
    (("k", "int", 0.5, 3), {}, BoundsError,
     "Integer bounds must be whole numbers, got 0.5..3 for 'k'"),
    (("x", "real", 0.0, None), {}, BoundsError, "Bounds are required, got no high bound for 'x'"),
    (("x", "real", 2, 1), {}, BoundsError, "Bounds are inverted, got low=2 > high=1 for 'x'"),
    (("2x", "real", 0, 1), {}, UsageError,
     "Variable names must be identifiers (or indexed ones such as pos[0]), got '2x'"),
    (("x", "float", 0, 1), {}, UsageError,
     "Variable type must be 'real' or 'int', got 'float' for 'x'"),
    (("a", "int"), {"values": ()}, UsageError,
     "An enumerated variable needs at least one value, got none for 'a'"),
])
def test_bad_variables(args, kwargs, error, message):
    """Bad bounds, names and types, refused by ``Var`` itself."""
    with pytest.raises(error) as e:
        Var(*args, **kwargs)
    assert str(e.value) == message


# --------------------------------------------------------------------------- arity and targets


def test_too_many_variables_names_the_parameters():
    with pytest.raises(TargetError) as e:
        symseed.partition(one, state={"x": (0.0, 1.0), "y": (0.0, 1.0)})
    msg = str(e.value)
    assert "one" in msg and "takes 1 positional parameter(s) (x)" in msg
    assert "but 2 variable(s) were declared" in msg


def test_too_few_variables_names_the_parameters():
    with pytest.raises(TargetError) as e:
        symseed.partition(two, state={"x": (0.0, 1.0)})
    msg = str(e.value)
    assert "takes 2 positional parameter(s) (x, y)" in msg and "but 1 variable(s)" in msg


def test_arity_counts_action_variables():
    with pytest.raises(TargetError) as e:
        symseed.partition(two, state={"x": (0.0, 1.0), "y": (0.0, 1.0)}, action={"a": [0, 1]})
    assert "(x, y)" in str(e.value) and "but 3 variable(s)" in str(e.value)


def test_arity_accepts_defaults_and_varargs():
    def with_default(x, y=0.5):
        return 1 if x > y else 0

    def star(*args):
        return 1 if args[0] > 0.5 else 0

    assert len(symseed.partition(with_default, state={"x": (0.0, 1.0)}).partitions) == 2
    assert len(symseed.partition(star, state={"x": (0.0, 1.0)}).partitions) == 2


@pytest.mark.parametrize("spec,message", [
    ("no_such_module_xyz:step",
     "Target module not found: 'no_such_module_xyz' (No module named 'no_such_module_xyz')"),
    ("examples/no_such_file.py:step", "Target file not found: 'examples/no_such_file.py'"),
    ("examples/safari.py:no_such_step", "'examples/safari.py' has no function 'no_such_step'"),
    ("math:no_such_step", "'math' has no function 'no_such_step'"),
    ("examples/safari.py", "A target is 'package.module:function' or 'path/to/file.py:function', "
                           "got 'examples/safari.py'"),
    ("examples/safari.py:F", "'examples/safari.py:F' is not callable (got float)"),
    ("./README.md:step",
     f"Target file {str(REPO / 'README.md')!r} is not Python source (a name ending in .py)"),
])
def test_bad_target(spec, message, monkeypatch):
    monkeypatch.chdir(REPO)
    with pytest.raises(TargetError) as e:
        load_function(spec)
    assert str(e.value) == message


def test_target_file_that_fails_to_import(tmp_path):
    path = tmp_path / "broken.py"
    path.write_text("x = 1 / 0\n\ndef step(x):\n    return x\n")
    with pytest.raises(TargetError) as e:
        load_function(f"{path}:step")
    assert str(e.value) == f"Importing {str(path)!r} raised ZeroDivisionError: division by zero"


def test_module_target_loads(monkeypatch):
    # package.module:function resolves from the working directory too
    monkeypatch.chdir(REPO)
    fn = load_function("examples.safari:step")
    loaded = sys.modules["examples.safari"]  # imported from the working directory
    assert Path(loaded.__file__).resolve() == REPO / "examples" / "safari.py"
    assert fn is loaded.step and fn.__name__ == "step"


# --------------------------------------------------------------------------- a step that raises


RAISES = '''\
import math
import sys
from pathlib import Path


def helper(x):
    raise ValueError("boom at the far side")


def step(x):
    if x > 0.5:
        return helper(x)
    return 0
'''


def test_step_that_raises_on_some_states_is_a_raising_partition(tmp_path):
    mod = module_from_source(tmp_path, RAISES, "raises_mod")
    r = symseed.partition(mod.step, state={"x": (0.0, 1.0)})
    assert r.complete and len(r.partitions) == 2
    (bad,) = r.raising
    assert bad.raises == Raised("ValueError", "boom at the far side", mod.__file__,
                                line_of(RAISES, "raise ValueError"))  # the innermost frame
    assert bad.condition == "x > 0.5" and bad.returns is None
    assert bad.witness["x"] > 0.5
    with pytest.raises(ValueError, match="boom at the far side"):
        mod.step(bad.witness["x"])  # the witness really raises
    (good,) = [p for p in r.partitions if p.raises is None]
    assert good.condition == "x <= 0.5" and good.returns == 0


def test_step_that_raises_on_the_initial_point():
    def bad(x):
        return [1, 2][5]
    r = symseed.partition(bad, state={"x": (0.0, 1.0)})
    (p,) = r.partitions
    assert p.condition == "true" and p.raises is not None
    assert (p.raises.type, p.raises.message) == ("IndexError", "list index out of range")
    assert p.raises.line == bad.__code__.co_firstlineno + 1


def test_step_that_raises_only_when_replayed_with_plain_floats():
    def picky(x):
        if isinstance(x, float):
            raise RuntimeError("a plain float!")
        return 0
    with pytest.raises(StepFunctionError) as e:
        symseed.partition(picky, state={"x": (0.0, 1.0)})
    msg = str(e.value)
    assert "when replayed on its witness" in msg
    assert "RuntimeError: a plain float!" in msg


def test_step_that_raises_only_under_the_engine_is_symseeds_failure():
    """Only what the step itself raises is a raising path: a raise the plain program does not
    make at the witness refuses the analysis."""
    def proxy_shy(x):
        if not isinstance(x, float):
            raise RuntimeError("not a plain float")
        return 0
    with pytest.raises(EngineLimitError, match=r"to a raise of RuntimeError at .*test_errors.py:"
                                               r"\d+ on the state \(x=0.5\), but run on plain "
                                               "values it returned"):
        symseed.partition(proxy_shy, state={"x": (0.0, 1.0)})


def test_step_that_raises_another_type_when_plain_is_symseeds_failure():
    def two_faced(x):
        raise (KeyError if isinstance(x, float) else LookupError)("either")
    with pytest.raises(EngineLimitError, match=r"a raise of LookupError .* but run on plain "
                                               r"values it raised KeyError at "):
        symseed.partition(two_faced, state={"x": (0.0, 1.0)})


def test_symseeds_own_error_inside_a_run_is_not_a_raising_path():
    def calls_symseed(x):
        raise UsageError("symseed's own error")
    with pytest.raises(UsageError, match="^symseed's own error$"):
        symseed.partition(calls_symseed, state={"x": (0.0, 1.0)})


def test_division_by_a_symbolic_zero_is_a_raising_path():
    def div(x, y):
        return x / y
    r = symseed.partition(div, state={"x": (-1.0, 1.0), "y": (-1.0, 1.0)})
    assert r.complete
    (p,) = r.raising
    assert p.raises.type == "ZeroDivisionError" and p.witness["y"] == 0.0
    assert p.condition == "y == 0"


# --------------------------------------------------------------------------- unsupported constructs


UNSUPPORTED = [
    # (name, body line, the text that marks the offending line, words of the message)
    # float(x), np.float32(x) and math.isfinite(x) are modelled now (tests/reach/test_constructs.py)
    ("frexp", "return math.frexp(x)", "math.frexp(x)", "conversion of a symbolic real to a plain float"),
    ("hash", "return hash(x)", "hash(x)", "hashing a symbolic real"),
    ("dict_key", "return {x: 1}", "{x: 1}", "hashing a symbolic real"),
    ("set_member", "return 1 if x in {0.25, 0.5} else 0", "in {0.25", "hashing a symbolic real"),
    ("np_float16", "return np.float16(x) * 2", "np.float16(x)", "conversion of a symbolic real"),
    ("isfinite_overflow", "return math.isfinite(np.exp(x * 10000.0))", "math.isfinite(",
     "overflowed to inf (overflow is not modelled)"),
    ("complex", "return complex(x)", "complex(x)", "complex"),
    ("sym_exponent", "return 2.0 ** x", "2.0 ** x", "symbolic exponent"),
    ("round_digits", "return round(x, 2)", "round(x, 2)", "round() with ndigits"),
    ("astype_f32", "return np.array([x, 0.0]).astype(np.float32)", "astype", "conversion of a symbolic real"),
]


def _unsupported_source(body: str) -> str:
    return ("import math\nimport numpy as np\n\nK = 3\n\n\n"
            "def step(x):\n"
            "    y = x * 2\n"
            "    if y > 0.5:\n"
            "        y = y - 1\n"
            f"    {body}\n")


@pytest.mark.parametrize("name,body,needle,words", UNSUPPORTED, ids=[u[0] for u in UNSUPPORTED])
def test_unsupported_construct_points_at_the_users_line(tmp_path, name, body, needle, words):
    src = _unsupported_source(body)
    mod = module_from_source(tmp_path, src, f"unsupported_{name}")
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(mod.step, state={"x": (0.0, 1.0)})
    err = e.value
    assert err.filename == mod.__file__
    assert err.lineno == line_of(src, needle)
    assert str(err).startswith(f"unsupported construct at {mod.__file__}:{err.lineno}: ")
    assert words in str(err)


HELPER = '''\
import numpy as np


def to_plain(v):
    return np.float16(v)


def step(p, v):
    p = p + v
    return to_plain(p), v
'''


def test_unsupported_construct_inside_a_helper_points_at_the_helper(tmp_path):
    mod = module_from_source(tmp_path, HELPER, "unsupported_helper")
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(mod.step, state={"p": (0.0, 1.0), "v": (-0.1, 0.1)})
    assert (e.value.filename, e.value.lineno) == (mod.__file__, line_of(HELPER, "np.float16(v)"))


SWALLOW = '''\
import math
import sys
from pathlib import Path


def step(x):
    try:
        return math.frexp(x)[0]
    except Exception:
        return 0.0
'''


def test_step_cannot_swallow_an_unsupported_construct(tmp_path):
    mod = module_from_source(tmp_path, SWALLOW, "unsupported_swallow")
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(mod.step, state={"x": (0.0, 1.0)})
    assert e.value.lineno == line_of(SWALLOW, "return math.frexp(x)")


def test_int_variables_may_be_converted_and_hashed():
    # a symbolic *integer* has finitely many values: float(k) is fine (the real case is not)
    def f(k):
        return float(k) * 0.5
    r = symseed.partition(f, state={"k": range(0, 3)})
    assert r.partitions and not r.unknown


# --------------------------------------------------------------------------- non-determinism


CALLS = [0]


def counter_step(x):
    CALLS[0] += 1
    if CALLS[0] % 2:
        if x > 0.5:
            return 1
    elif x > 0.3:
        return 2
    return 0


_RNG = np.random.default_rng()


def random_step(x):
    # a generator of its own (not env.np_random, not the random module: those draws are inputs)
    if x > _RNG.random():
        return 1
    return 0


HISTORY: list = []


def leaky_step(x):
    HISTORY.append(1)
    if len(HISTORY) > 2:  # noqa: SIM102 (a step function: two branches, one per line)
        if x > 0.75:
            return 2
    if x > 0.5:
        return 1
    return 0


@pytest.mark.parametrize("fn", [counter_step, random_step, leaky_step],
                         ids=["global_counter", "random", "leaky_global_list"])
def test_non_deterministic_step(fn):
    CALLS[0] = 0
    HISTORY.clear()
    with pytest.raises(NondeterminismError) as e:
        symseed.partition(fn, state={"x": (0.0, 1.0)})
    assert str(e.value).startswith("the step function is not deterministic")


def test_classifier_of_a_json_loaded_result_is_refused():
    # classifier() needs the step function; a Partitioning built without one refuses politely
    import dataclasses

    r = symseed.partition(one, state={"x": (0.0, 1.0)})
    bare = dataclasses.replace(r, _call=None)
    with pytest.raises(UsageError):
        bare.classifier()


def k_times_x(k, x):
    return 1 if k * x > 0.5 else 0


def test_enumerated_state_variable_is_analysed():
    r = symseed.partition(k_times_x, state={"k": [0, 1], "x": (0.0, 1.0)})
    assert r.complete
    assert sorted((p.witness["k"], p.returns) for p in r.partitions) == [(0, 0), (1, 0), (1, 1)]
    for p in r.partitions:
        assert p.returns == k_times_x(p.witness["k"], p.witness["x"])


# --------------------------------------------------------------------------- refused or right

REFUSED_OR_RIGHT = '''\
import math
import sys
from pathlib import Path
import numpy as np


def str_sign(x):
    return 1 if str(x).startswith("-") else 0


def fstring(x):
    return 1 if f"{x:.0f}" == "1" else 0


def repr_sign(x):
    return 1 if repr(x).startswith("-") else 0


def str_int(k):
    return 1 if str(k) == "2" else 0


def hypot(x, y):
    return 1 if math.hypot(x, y) > 0.5 else 0


def atan2(x, y):
    return 1 if math.atan2(y, x) > 0.5 else 0


def copysign(x):
    return 1 if math.copysign(1.0, x) > 0 else 0


def isclose(x):
    return 1 if math.isclose(x, 0.5, abs_tol=0.1) else 0


def fmod(x):
    return 1 if math.fmod(x, 0.5) > 0.2 else 0


def np_isnan(x):
    return 1 if np.isnan(x) or x > 0.5 else 0


def np_arctan2(x, y):
    return 1 if np.arctan2(y, x) > 0.5 else 0


def sorted_first(x, y):
    return 1 if sorted([x, y])[0] > 0 else 0


def min_key(x, y):
    return 1 if min([x, y], key=lambda t: -t) > 0 else 0


def divmod_rest(k):
    return 1 if divmod(k, 3)[1] == 1 else 0


def bool_sum(x):
    return 1 if (x > 0) + (x > 0.5) == 1 else 0


def int_of_real(x):
    return 1 if int(x * 3) == 1 else 0


def trunc(x):
    return 1 if math.trunc(x * 3) == 1 else 0


def max_of_list(x, y):
    return 1 if max([x, y, 0.3]) == 0.3 else 0


def np_argmax(x, y):
    return int(np.argmax(np.array([x, y])))


def negative_index(k):
    return [0, 1, 1, 0, 1][-k]


def dict_get(k):
    return {0: 1, 2: 1}.get(k, 0)


def slice_len(k):
    return len([1, 2, 3, 4][:k]) % 2
'''

_X = {"x": (-1.0, 1.0)}
_XY = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}
REFUSED = None  # the expected outcome of a construct the engine refuses at its line
REFUSED_CASES = [
    # (function, variables, REFUSED or the sorted returns of its partitions)
    # text of a symbolic real is refused; of an integer, decided value by value
    ("str_sign", _X, REFUSED), ("fstring", _X, REFUSED), ("repr_sign", _X, REFUSED),
    ("str_int", {"k": range(0, 5)}, [0, 0, 0, 0, 1]),
    # modelled since issue 10 (symseed.engine.libimpl): partitioned, by quadrant for atan2
    ("hypot", _XY, [0, 1]), ("atan2", _XY, [0, 0, 0, 0, 1, 1, 1]), ("copysign", _X, [0, 1]),
    ("isclose", _X, REFUSED), ("fmod", _X, REFUSED), ("np_isnan", _X, [0, 1]),
    ("np_arctan2", _XY, [0, 0, 0, 0, 1, 1, 1]),
    ("sorted_first", _XY, [0, 0, 1, 1]), ("min_key", _XY, [0, 0, 1, 1]),
    ("divmod_rest", {"k": range(-4, 5)}, [0, 1]), ("bool_sum", _X, [0, 1]),
    ("int_of_real", _X, [0, 0, 0, 0, 0, 0, 1]), ("trunc", _X, [0, 1]),
    ("max_of_list", _XY, [0, 0, 1, 1, 1, 1]), ("np_argmax", _XY, [0, 1]),
    ("negative_index", {"k": range(1, 6)}, [0, 0, 1, 1, 1]),
    ("dict_get", {"k": range(0, 4)}, [0, 0, 1, 1]), ("slice_len", {"k": range(0, 5)}, [0, 0, 0, 1, 1]),
]


@pytest.fixture(scope="module")
def refused_mod(tmp_path_factory):
    return module_from_source(tmp_path_factory.mktemp("refused"), REFUSED_OR_RIGHT, "refused_or_right")


@pytest.mark.parametrize("name,state,expected", REFUSED_CASES, ids=[c[0] for c in REFUSED_CASES])
def test_construct_is_refused_at_its_line_or_partitioned_right(refused_mod, name, state, expected):
    """Each function returns 1 or 0 by one branch. Refused ones raise UnsupportedConstruct at
    the function's line; the others are partitioned completely (into the pinned partitions) and
    every sampled input is classified into a partition that returns what the plain program
    returns there."""
    import numpy as np

    fn = getattr(refused_mod, name)
    if expected is REFUSED:
        with pytest.raises(UnsupportedConstruct) as e:
            symseed.partition(fn, state=state)
        assert e.value.filename == refused_mod.__file__
        assert e.value.lineno == fn.__code__.co_firstlineno + 1
        return
    r = symseed.partition(fn, state=state)
    assert r.complete
    assert sorted(p.returns for p in r.partitions) == expected
    c = r.classifier()
    rng = np.random.default_rng(0)
    for _ in range(300):
        pt = {v.name: (float(rng.uniform(v.low, v.high)) if v.type == "real"
                       else int(rng.integers(v.low, v.high + 1))) for v in r.state}
        got = c.classify(pt)
        assert got is not None and got != "unknown", pt
        assert got.returns == fn(**pt), (pt, got.condition)


@pytest.mark.parametrize("kwargs,message", [
    ({"solver_timeout": math.inf}, "solver_timeout must be positive seconds, at most 1000, got inf"),
    ({"solver_timeout": 1e12}, "solver_timeout must be positive seconds, at most 1000, got 1000000000000.0"),
    ({"solver_timeout": 0.0}, "solver_timeout must be positive seconds, at most 1000, got 0.0"),
    ({"cvc5_timeout": math.nan}, "cvc5_timeout must be positive seconds, at most 1000, got nan"),
    ({"timeout": math.inf}, "timeout must be positive, finite seconds (None for no limit), got inf"),
    ({"seed": -1}, "seed must be a whole number >= 0, got -1"),
    ({"seed": 1.5}, "seed must be a whole number >= 0, got 1.5"),
    ({"numeric_rounds": -2}, "numeric_rounds must be a whole number >= 0, got -2"),
])
def test_options_refuse_what_the_cli_refuses(kwargs, message):
    with pytest.raises(UsageError) as err:
        Options(**kwargs)
    assert str(err.value) == message
