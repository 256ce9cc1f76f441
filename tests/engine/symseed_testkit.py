"""Shared helpers of the engine and CLI tests: an independent SMT-LIB evaluator, the JSON schema
check of contract.md, uniform sampling inside the bounds, and loading step functions from source.

Nothing here uses the engine's own evaluator or solver: these are the oracles the engine is
checked against.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from collections.abc import Mapping, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

import mpmath
import numpy as np

from symseed.targets import import_file

REPO = Path(__file__).resolve().parents[2]
SAFARI = REPO / "examples" / "safari.py"
SAFARI_STATE = {"p": (-1.2, 2.4), "v": (-0.07, 0.07)}
SAFARI_ACTION = {"a": [0, 1, 2]}


# --------------------------------------------------------------------------- loading code


_counter = itertools.count()


def module_from_source(tmp_path: Path, source: str, name: str | None = None):
    """Write ``source`` to a fresh .py file under ``tmp_path`` and import it as a module (so that
    tracebacks and UnsupportedConstruct locations name a real file)."""
    name = name or f"symseed_test_mod_{next(_counter)}"
    path = Path(tmp_path) / f"{name}.py"
    path.write_text(source)
    return import_file(path, name)


def function_from_source(source: str, name: str = "step", filename: str = "<generated>"):
    """``exec`` the source into a fresh namespace; the function's ``__globals__`` is that
    namespace."""
    digest = hashlib.sha1(source.encode()).hexdigest()[:12]
    ns: dict[str, Any] = {"__name__": f"symseed_gen_{digest}"}
    exec(compile(source, filename, "exec"), ns)
    fn = ns[name]
    assert fn.__globals__ is ns
    return fn


def line_of(source: str, needle: str) -> int:
    """1-based number of the only line of ``source`` that contains ``needle``."""
    hits = [i + 1 for i, line in enumerate(source.splitlines()) if needle in line]
    assert len(hits) == 1, (needle, hits)
    return hits[0]


# --------------------------------------------------------------------------- SMT-LIB evaluation


_TOKEN = re.compile(r"\(|\)|[^\s()]+")


def _parse_sexpr(text: str) -> Any:
    tokens = _TOKEN.findall(text)
    pos = 0

    def parse() -> Any:
        nonlocal pos
        tok = tokens[pos]
        pos += 1
        if tok == "(":
            out = []
            while tokens[pos] != ")":
                out.append(parse())
            pos += 1
            return out
        assert tok != ")", text
        return tok

    expr = parse()
    assert pos == len(tokens), f"trailing tokens in {text!r}"
    return expr


def _num(tok: str) -> Any:
    if re.fullmatch(r"\d+", tok):
        return int(tok)
    if re.fullmatch(r"\d+\.\d+", tok):
        return Fraction(tok)
    raise ValueError(f"not a numeral: {tok!r}")


class _Transcendental(Exception):
    pass


_MP = {"cos": mpmath.cos, "sin": mpmath.sin, "tan": mpmath.tan, "exp": mpmath.exp,
       "log": mpmath.log, "atan": mpmath.atan, "arctan": mpmath.atan, "tanh": mpmath.tanh,
       "sqrt": mpmath.sqrt}


def _eval(e: Any, env: Mapping[str, Any], exact: bool) -> Any:
    if isinstance(e, str):
        if e == "true":
            return True
        if e == "false":
            return False
        if e in env:
            return env[e]
        v = _num(e)
        return v if exact else mpmath.mpf(v.numerator) / v.denominator if isinstance(v, Fraction) else mpmath.mpf(v)
    op, *args = e
    if isinstance(op, list):  # an indexed operator: ((_ to_fp eb sb) RNE x), rounding to a float
        assert op[:2] == ["_", "to_fp"] and args[0] == "RNE", e
        fmt = {("8", "24"): np.float32, ("11", "53"): np.float64, ("5", "11"): np.float16}[tuple(op[2:])]
        x = _eval(args[1], env, exact)
        r = float(fmt(float(x)))  # via float64: exact for float64 arguments
        return Fraction(r) if exact else mpmath.mpf(r)
    if op == "fp.to_real":
        return _eval(args[0], env, exact)
    if op == "and":
        return all(_eval(a, env, exact) for a in args)
    if op == "or":
        return any(_eval(a, env, exact) for a in args)
    if op == "not":
        return not _eval(args[0], env, exact)
    if op == "ite":
        return _eval(args[1], env, exact) if _eval(args[0], env, exact) else _eval(args[2], env, exact)
    xs = [_eval(a, env, exact) for a in args]
    if op == "+":
        return sum(xs[1:], xs[0])
    if op == "-":
        if len(xs) == 1:
            return -xs[0]
        out = xs[0]
        for x in xs[1:]:
            out = out - x
        return out
    if op == "*":
        out = xs[0]
        for x in xs[1:]:
            out = out * x
        return out
    if op == "/":
        if xs[1] == 0:
            return Fraction(0) if exact else mpmath.mpf(0)  # SMT-LIB: x/0 is unspecified; never on a path
        return (Fraction(xs[0]) / Fraction(xs[1])) if exact else xs[0] / xs[1]
    if op == "^":
        return xs[0] ** int(xs[1])
    if op == "div":
        a, b = int(xs[0]), int(xs[1])
        q = a // b if b > 0 else -(a // -b)  # SMT-LIB Euclidean division
        return q
    if op == "mod":
        a, b = int(xs[0]), int(xs[1])
        return a - b * (a // b if b > 0 else -(a // -b))
    if op == "to_real":
        return xs[0]
    if op == "to_int":
        return math.floor(xs[0]) if exact else int(mpmath.floor(xs[0]))
    if op in ("<", "<=", ">", ">=", "="):
        a, b = xs
        return {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b, "=": a == b}[op]
    if op in _MP:
        if exact:
            raise _Transcendental(op)
        return _MP[op](xs[0])
    if op == "float32":  # rounding to the nearest float32 (via float64: exact for float64 inputs)
        r = float(np.float32(float(xs[0])))
        return Fraction(r) if exact else mpmath.mpf(r)
    raise ValueError(f"unknown SMT-LIB operator {op!r}")


def smt_holds(smtlib: str, point: Mapping[str, Any]) -> bool:
    """Does ``(assert ...)`` hold at ``point`` in exact real arithmetic? Floats are taken as their
    exact rational values; transcendental functions are evaluated with 80-digit mpmath."""
    expr = _parse_sexpr(smtlib)
    assert isinstance(expr, list) and expr[0] == "assert" and len(expr) == 2, smtlib
    try:
        env = {k: (Fraction(v) if isinstance(v, float) else v) for k, v in point.items()}
        return bool(_eval(expr[1], env, exact=True))
    except _Transcendental:
        with mpmath.workdps(80):
            env = {k: (mpmath.mpf(v) if isinstance(v, float) else v) for k, v in point.items()}
            return bool(_eval(expr[1], env, exact=False))


def smt_parses(smtlib: str, sorts: Mapping[str, str]) -> None:
    """Parse ``smtlib`` with cvc5 (logic ALL) after declaring ``sorts`` ({name: "Real"|"Int"});
    raises on text that is not SMT-LIB 2 (an undeclared symbol, a syntax error, ...)."""
    import cvc5

    tm = cvc5.TermManager()
    slv = cvc5.Solver(tm)
    sm = cvc5.SymbolManager(tm)
    parser = cvc5.InputParser(slv, sm)
    text = ("(set-logic ALL)\n" + "".join(f"(declare-const {n} {s})\n" for n, s in sorts.items())
            + smtlib + "\n")
    parser.setStringInput(cvc5.InputLanguage.SMT_LIB_2_6, text, "partition")
    while True:
        cmd = parser.nextCommand()
        if cmd.isNull():
            break
        cmd.invoke(slv, sm)


def smt_sorts(result) -> dict[str, str]:
    return {v.name: ("Int" if v.type == "int" else "Real")
            for v in tuple(result.state) + tuple(result.action) if v.symbolic}


def smt_symbols(smtlib: str) -> set[str]:
    ops = {"assert", "and", "or", "not", "ite", "+", "-", "*", "/", "^", "div", "mod", "to_real",
           "to_int", "<", "<=", ">", ">=", "=", "true", "false", "float32", "fp.to_real", "_",
           "to_fp", "RNE", *_MP}
    out: set[str] = set()

    def walk(e: Any) -> None:
        if isinstance(e, list):
            for x in e:
                walk(x)
        elif e not in ops and not re.fullmatch(r"\d+(\.\d+)?", e):
            out.add(e)

    walk(_parse_sexpr(smtlib))
    return out


# --------------------------------------------------------------------------- sampling


def action_combos(action_vars: Sequence[Any]) -> list[dict[str, Any]]:
    """Every assignment of the enumerated action variables (``[{}]`` when there are none)."""
    en = [v for v in action_vars if not v.symbolic]
    return [dict(zip([v.name for v in en], combo)) for combo in itertools.product(*(v.values for v in en))]


def uniform_points(variables: Sequence[Any], n: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    """``n`` points drawn uniformly in the bounds of the symbolic ``variables`` (plain Python
    floats and ints)."""
    cols = {}
    for v in variables:
        if not v.symbolic:
            continue
        if v.type == "int":
            cols[v.name] = rng.integers(int(v.low), int(v.high) + 1, n).tolist()
        else:
            cols[v.name] = rng.uniform(float(v.low), float(v.high), n).tolist()
    return [{k: c[i] for k, c in cols.items()} for i in range(n)]


def classify_samples(result, n: int, seed: int = 0) -> dict[str, Any]:
    """Classify ``n`` uniform points (state and symbolic action) for every enumerated action.
    Returns counts and the first few misses (inputs whose path is not in the partitioning)."""
    rng = np.random.default_rng(seed)
    c = result.classifier()
    variables = tuple(result.state) + tuple(result.action)
    misses: list[tuple[dict, dict]] = []
    hit: dict[int, int] = {}
    unknown = 0
    for combo in action_combos(result.action):
        for pt in uniform_points(variables, n, rng):
            got = c.classify(pt, combo)
            if got is None:
                if len(misses) < 5:
                    misses.append((pt, combo))
            elif got == "unknown":
                unknown += 1
            else:
                assert dict(got.action) == combo
                hit[got.id] = hit.get(got.id, 0) + 1
    return {"misses": misses, "hit": hit, "unknown": unknown}


# --------------------------------------------------------------------------- the JSON contract


def _is_num(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def check_var_json(d: Any, where: str) -> None:
    assert isinstance(d, dict), where
    assert isinstance(d.get("name"), str) and d["name"].isidentifier(), (where, d)
    assert d.get("type") in ("real", "int"), (where, d)
    if "values" in d:
        assert set(d) == {"name", "type", "values"}, (where, d)
        assert isinstance(d["values"], list) and d["values"], (where, d)
        assert all(_is_num(x) for x in d["values"]), (where, d)
    else:
        assert set(d) == {"name", "type", "low", "high"}, (where, d)
        assert _is_num(d["low"]) and _is_num(d["high"]) and d["low"] <= d["high"], (where, d)
        if d["type"] == "int":
            assert isinstance(d["low"], int) and isinstance(d["high"], int), (where, d)
        else:
            assert isinstance(d["low"], float) and isinstance(d["high"], float), (where, d)


def check_returns_json(x: Any) -> None:
    if isinstance(x, list):
        for e in x:
            check_returns_json(e)
    else:
        assert x is None or isinstance(x, (bool, int, float, str)), x


def check_schema(j: Any, target: str | None = None) -> None:
    """The keys and types of ``symseed.partitioning/1`` (contract.md)."""
    assert isinstance(j, dict)
    text = json.dumps(j, allow_nan=False)  # strict JSON: no NaN/inf
    assert json.loads(text) == j
    assert set(j) == {"schema", "target", "state", "action", "partitions", "unknown", "infeasible",
                      "truncated", "stats"}, sorted(j)
    assert j["schema"] == "symseed.partitioning/1"
    assert isinstance(j["target"], str)
    if target is not None:
        assert j["target"] == target
    assert isinstance(j["state"], list) and isinstance(j["action"], list)
    for i, v in enumerate(j["state"]):
        check_var_json(v, f"state[{i}]")
    for i, v in enumerate(j["action"]):
        check_var_json(v, f"action[{i}]")
    names = [v["name"] for v in j["state"] + j["action"]]
    assert len(names) == len(set(names)), names
    enumerated = {v["name"]: v["values"] for v in j["action"] if "values" in v}
    symbolic = {v["name"]: v for v in j["state"] + j["action"] if "values" not in v}
    assert isinstance(j["partitions"], list)
    for k, p in enumerate(j["partitions"]):
        assert set(p) - {"raises"} == {"id", "action", "condition", "smtlib", "status", "delta",
                                       "witness", "returns"}, sorted(p)
        if "raises" in p:
            check_raises_json(p["raises"])
            assert p["returns"] is None, p  # a raising path returns nothing
        assert p["id"] == k  # ids are the positions
        assert isinstance(p["action"], dict) and set(p["action"]) == set(enumerated), p["action"]
        for name, val in p["action"].items():
            assert val in enumerated[name], (name, val)
        assert isinstance(p["condition"], str) and p["condition"]
        assert isinstance(p["smtlib"], str) and p["smtlib"].startswith("(assert ") and p["smtlib"].endswith(")")
        _parse_sexpr(p["smtlib"])  # balanced
        assert p["status"] in ("sat", "delta-sat")
        assert _is_num(p["delta"]) and p["delta"] >= 0
        if p["status"] == "sat":
            assert p["delta"] == 0
        else:
            assert p["delta"] > 0
        assert isinstance(p["witness"], dict) and set(p["witness"]) == set(symbolic), (p["witness"], symbolic)
        for name, val in p["witness"].items():
            v = symbolic[name]
            if v["type"] == "int":
                assert isinstance(val, int) and not isinstance(val, bool), (name, val)
            else:
                assert isinstance(val, float), (name, val)
            assert v["low"] <= val <= v["high"], (name, val, v)
        check_returns_json(p["returns"])
    assert isinstance(j["unknown"], list)
    for u in j["unknown"]:
        assert {"condition", "reason"} <= set(u), u
        assert isinstance(u["condition"], str) and isinstance(u["reason"], str) and u["reason"]
        if "action" in u:
            assert isinstance(u["action"], dict)
    assert isinstance(j["infeasible"], int) and not isinstance(j["infeasible"], bool) and j["infeasible"] >= 0
    assert isinstance(j["truncated"], bool)
    s = j["stats"]
    assert isinstance(s, dict) and {"paths", "solver_calls", "seconds"} <= set(s), s
    assert isinstance(s["paths"], int) and s["paths"] == len(j["partitions"])
    assert isinstance(s["solver_calls"], int) and s["solver_calls"] >= 0
    assert _is_num(s["seconds"]) and s["seconds"] >= 0


def check_raises_json(r: Any) -> None:
    """A raising partition's ``raises``: the exception's type and message, and where."""
    assert isinstance(r, dict) and set(r) == {"type", "message", "file", "line"}, r
    assert isinstance(r["type"], str) and r["type"], r
    assert isinstance(r["message"], str) and isinstance(r["file"], str) and r["file"], r
    assert isinstance(r["line"], int) and not isinstance(r["line"], bool) and r["line"] >= 1, r


def ending(fn: Any, args: Sequence[Any]) -> tuple[str, Any]:
    """How a plain run of ``fn(*args)`` ends: ("returns", what it returned, as plain data) or
    ("raises", the exception's type name)."""
    try:
        out = fn(*args)
    except Exception as e:  # noqa: BLE001 - the step's own exception is the answer
        return "raises", type(e).__qualname__
    return "returns", plain(out)


def partition_ending(p: Any) -> tuple[str, Any]:
    """How a partition says its path ends, in the terms of :func:`ending`."""
    if p.raises is not None:
        return "raises", p.raises.type
    return "returns", plain(p.returns)


def without_seconds(j: dict) -> dict:
    j = json.loads(json.dumps(j))
    j["stats"].pop("seconds", None)
    return j


# --------------------------------------------------------------------------- soundness


def plain(x: Any) -> Any:
    """A step's return value as plain JSON-like data (our own conversion, for comparison)."""
    if isinstance(x, np.ndarray):
        return plain(x.item()) if x.ndim == 0 else [plain(e) for e in x.tolist()]
    if isinstance(x, (tuple, list)):
        return [plain(e) for e in x]
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    return x


def check_witnesses(result, fn=None) -> None:
    """Every witness lies in the bounds, replays to its own partition, holds exactly when
    "sat", and (given the plain function ``fn``) ``returns`` is what a plain float run of the
    witness returns."""
    c = result.classifier()
    bounds = {v.name: v for v in tuple(result.state) + tuple(result.action) if v.symbolic}
    for p in result.partitions:
        assert set(p.witness) == set(bounds), (p.witness, bounds)
        for name, val in p.witness.items():
            v = bounds[name]
            if v.type == "int":
                assert isinstance(val, int), (p.id, name, val)
            assert v.low <= val <= v.high, (p.id, name, val, v)
        got = c.classify(dict(p.witness), dict(p.action))
        assert got is p, (p.id, p.witness, p.action, got)
        if p.status == "sat":
            assert p.delta == 0.0
            assert smt_holds(p.smtlib, p.witness), (p.id, p.condition, p.witness)
        else:
            assert p.status == "delta-sat" and p.delta > 0, (p.id, p.status, p.delta)
        if fn is not None:
            args = [p.witness[v.name] if v.symbolic else p.action[v.name]
                    for v in tuple(result.state) + tuple(result.action)]
            assert ending(fn, args) == partition_ending(p), (p.id, p.witness, p.returns, p.raises)
    paths = [(tuple(sorted(p.action.items())), p.path) for p in result.partitions]
    assert len(paths) == len(set(paths)), "two partitions share a path"
