"""Bit-exact float64 check of a path condition (z3's floating-point theory; solver process).

The last resort for a branch that is infeasible over the reals, not refuted by the float shadows
(:mod:`symseed.solvers.float_shadow`) and not reached by numeric search: the condition is
re-encoded with IEEE 754 float64 operations rounding to nearest-even, exactly as the program
computes them. UNSAT proves that no float64 run takes the branch; a model is a float64 witness
candidate. Only terms whose every operation has an exact IEEE counterpart are encoded (+, -, *,
/, negation, sqrt, rounding to float32/float16, comparisons, boolean structure, ``ite``); anything
else (transcendental functions, floor, integer variables, powers, real modulo, constants that are
not float64 values) answers "unknown".
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import z3

from symseed.core import ops
from symseed.solvers.nodes import Args, Verdict, WireModel, children_first
from symseed.solvers.z3_backend import Z3Translator


class _NoEncoding(Exception):
    pass


_Build = Callable[[Z3Translator, Args, list[Any]], Any]


def _fp(kids: list[Any], what: str) -> None:
    if not all(z3.is_fp(k) for k in kids):
        raise _NoEncoding(what)


def _to_real(tr: Z3Translator, args: Args, kids: list[Any]) -> Any:
    sub = tr.ops[args[0][1]]
    if sub[0] == "const" and isinstance(sub[1][0][1], int) and abs(sub[1][0][1]) < 2**53:
        return z3.FPVal(float(sub[1][0][1]), fps=z3.Float64(tr.ctx), ctx=tr.ctx)
    raise _NoEncoding("an integer converted to a float")


def _rounded(f: Callable[..., Any], what: str) -> _Build:
    def build(tr: Z3Translator, args: Args, kids: list[Any]) -> Any:
        _fp(kids, what)
        return f(z3.RNE(tr.ctx), *kids, ctx=tr.ctx)
    return build


def _narrow(op: str) -> _Build:
    eb, sb = ops.OPS[op].rounding[2:]  # type: ignore[index]  # ops.names("round") all set it

    def build(tr: Z3Translator, args: Args, kids: list[Any]) -> Any:
        rne = z3.RNE(tr.ctx)
        narrow = z3.FPSort(eb, sb, ctx=tr.ctx)
        return z3.fpToFP(rne, z3.fpToFP(rne, kids[0], narrow, ctx=tr.ctx), z3.Float64(tr.ctx), ctx=tr.ctx)
    return build


def _compare(f: Callable[..., Any] | None, bool_eq: Callable[[Any, Any], Any] | None) -> _Build:
    def build(tr: Z3Translator, args: Args, kids: list[Any]) -> Any:
        a, b = kids
        if z3.is_bool(a):
            if bool_eq is None:
                raise _NoEncoding("an order on booleans")
            return bool_eq(a, b)
        if not (z3.is_fp(a) and z3.is_fp(b)):
            raise _NoEncoding(f"a comparison of {a.sort()} values")
        if f is None:  # ne
            return z3.Not(z3.fpEQ(a, b, ctx=tr.ctx), ctx=tr.ctx)
        return f(a, b, ctx=tr.ctx)
    return build


def _neg(tr: Z3Translator, args: Args, kids: list[Any]) -> Any:
    _fp(kids, "neg")
    return z3.fpNeg(kids[0], ctx=tr.ctx)


#: the exact float64 (IEEE 754, rounding to nearest-even) form of the ops whose ``ieee`` flag is
#: set in :data:`symseed.core.ops.OPS`, keyed by the same names
FP_FORMS: dict[str, _Build] = {
    "add": _rounded(z3.fpAdd, "add"), "sub": _rounded(z3.fpSub, "sub"),
    "mul": _rounded(z3.fpMul, "mul"), "div": _rounded(z3.fpDiv, "div"), "neg": _neg,
    "sqrt": lambda tr, args, kids: z3.fpSqrt(z3.RNE(tr.ctx), kids[0], ctx=tr.ctx),
    "to_real": _to_real,
    "ite": lambda tr, args, kids: z3.If(kids[0], kids[1], kids[2]),
    "lt": _compare(z3.fpLT, None), "le": _compare(z3.fpLEQ, None),
    "gt": _compare(z3.fpGT, None), "ge": _compare(z3.fpGEQ, None),
    "eq": _compare(z3.fpEQ, lambda a, b: a == b), "ne": _compare(None, lambda a, b: a != b),
    "not": lambda tr, args, kids: z3.Not(kids[0]),
    "and": lambda tr, args, kids: z3.And(kids[0], kids[1]),
    "or": lambda tr, args, kids: z3.Or(kids[0], kids[1]),
    **{op: _narrow(op) for op in ops.names("round")},
}


def fp_check(tr: Z3Translator, lit_ids: list[int], budget: float) -> Verdict:
    try:
        return _fp_check(tr, lit_ids, budget)
    except z3.Z3Exception as e:  # never take the solver process down
        return "unknown", {}, f"z3 (float64): {e}"


def _fp_check(tr: Z3Translator, lit_ids: list[int], budget: float) -> Verdict:
    ctx = tr.ctx
    f64 = z3.Float64(ctx)
    memo: dict[int, Any] = {}
    fvars: dict[str, Any] = {}

    def one(nid: int) -> Any:
        op, args = tr.ops[nid]
        kids = [memo[a[1]] for a in args if a[0] == "t"]
        real = tr.expr[nid]
        if op == "var":
            if not z3.is_real(real):
                raise _NoEncoding(f"{op} of sort {real.sort()}")
            name = args[0][1]
            v = z3.FP(name, f64)
            fvars[name] = v
            return v
        if op == "const":
            val = args[0][1]
            if isinstance(val, bool):
                return z3.BoolVal(val, ctx)
            c = Fraction(val[0], val[1]) if isinstance(val, tuple) else Fraction(val)
            f = float(c)
            if Fraction(f) != c:
                raise _NoEncoding("a constant that is not a float64 value")
            return z3.FPVal(f, fps=f64, ctx=ctx)
        form = FP_FORMS.get(op)
        if form is None:
            raise _NoEncoding(op)
        return form(tr, args, kids)

    try:
        def visit(nid: int) -> None:
            memo[nid] = one(nid)

        for root in lit_ids:
            children_first(tr.ops, root, memo, visit)
    except _NoEncoding as e:
        return "unknown", {}, f"no exact float64 encoding ({e})"
    s = z3.SolverFor("QF_FP", ctx=ctx)
    s.set("rlimit", max(int(budget), 1))
    s.add([memo[l] for l in lit_ids])
    r = s.check()
    if r == z3.unsat:
        return "unsat", {}, ""
    if r == z3.unknown:
        return "unknown", {}, f"z3 (float64): {s.reason_unknown()}"
    m = s.model()
    out: WireModel = {}
    for name, v in fvars.items():
        bits = z3.simplify(z3.fpToIEEEBV(m.eval(v, model_completion=True), ctx=ctx))
        x = struct.unpack("<d", struct.pack("<Q", bits.as_long()))[0]
        fr = Fraction(x) if x == x and abs(x) != float("inf") else None
        if fr is not None:
            out[name] = (fr.numerator, fr.denominator)
    return "sat", out, ""
