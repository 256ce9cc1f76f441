"""Translation of term node tables to z3, with transcendental functions abstracted.

Runs inside the solver worker process. ``cos(t)`` becomes a fresh real in [-1, 1] (with
sin^2 + cos^2 = 1 when both appear on the same argument), ``exp(t)`` a positive real, and so on:
a sound over-approximation, so UNSAT is a proof of infeasibility while a model still has to be
validated by running the program. ``sqrt`` and ``floor`` are encoded exactly (``sqrt`` on
its domain: of a negative argument nothing is said).
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import z3
from z3.z3 import _to_expr_ref

from symseed.core import ops
from symseed.solvers.nodes import Arg, Args, Node, OpsTable, WireModel

if TYPE_CHECKING:
    from symseed.solvers.float_shadow import _Shadows


class Z3Translator:
    def __init__(self, ctx: z3.Context) -> None:
        self.ctx = ctx
        self.expr: dict[int, Any] = {}
        self.ops: OpsTable = {}
        self.vars: dict[str, Any] = {}
        self.var_sort: dict[str, str] = {}
        self.var_decls: dict[str, Any] = {}
        self.axioms: dict[int, list[Any]] = {}  # abstracted node id -> side conditions
        self.abstract_ids: dict[int, frozenset[int]] = {}  # node id -> abstracted nodes below it
        self.fn_by_arg: dict[tuple[str, int], int] = {}
        #: built by symseed.solvers.float_shadow on first use
        self.float_shadows: _Shadows | None = None

    def add_nodes(self, nodes: list[Node]) -> None:
        for nid, op, sort, args in nodes:
            self.ops[nid] = (op, args)
            self.expr[nid] = self._build(nid, op, sort, args)
            below: set[int] = set()
            for a in args:
                if a[0] == "t":
                    below |= self.abstract_ids.get(a[1], frozenset())
            if nid in self.axioms:
                below.add(nid)
            self.abstract_ids[nid] = frozenset(below)

    def _sortval(self, sort: str) -> Any:
        return {"Real": z3.RealSort(self.ctx), "Int": z3.IntSort(self.ctx),
                "Bool": z3.BoolSort(self.ctx)}[sort]

    def _real(self, e: Any) -> Any:
        if z3.is_int(e):
            return z3.ToReal(e)
        return e

    def _build(self, nid: int, op: str, sort: str, args: Args) -> Any:
        ctx = self.ctx
        if op == "var":
            name = args[0][1]
            v = z3.Const(name, self._sortval(sort))
            self.vars[name] = v
            self.var_sort[name] = sort
            self.var_decls[name] = v.decl().ast
            return v
        if op == "const":
            val = args[0][1]
            if sort == "Bool":
                return z3.BoolVal(bool(val), ctx)
            if sort == "Int":
                return z3.IntVal(int(val), ctx)
            num, den = val
            return z3.RealVal(Fraction(num, den), ctx) if den != 1 else z3.RealVal(num, ctx)
        xs = [self.expr[a[1]] for a in args if a[0] == "t"]
        return Z3_FORMS[op](self, nid, sort, args, xs)

    def const_int(self, arg: Arg) -> int:
        """The value of an integer constant operand (a ``("t", id)`` of a const node)."""
        return int(self.ops[arg[1]][1][0][1])

    def num2(self, sort: str, a: Any, b: Any) -> tuple[Any, Any]:
        return (self._real(a), self._real(b)) if sort == "Real" else (a, b)


_Build = Callable[[Z3Translator, int, str, Args, list[Any]], Any]


def _arith(f: Callable[[Any, Any], Any]) -> _Build:
    return lambda tr, nid, sort, args, xs: f(*tr.num2(sort, *xs))


def _pow(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
    out = xs[0]
    for _ in range(tr.const_int(args[1]) - 1):
        out = out * xs[0]
    return out


def _int_div(op: str) -> _Build:
    def f(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
        a, b = xs
        bop = tr.ops[args[1][1]]
        if bop[0] == "const" and int(bop[1][0][1]) > 0:  # SMT-LIB div/mod agree with Python's
            return a / b if op == "idiv" else a % b
        q = z3.ToInt(z3.ToReal(a) / z3.ToReal(b))
        return q if op == "idiv" else a - b * q
    return f


def _ite(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
    c, a, b = xs
    if sort == "Real":
        a, b = tr._real(a), tr._real(b)
    return z3.If(c, a, b)


def _cmp(f: Callable[[Any, Any], Any]) -> _Build:
    def build(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
        a, b = xs
        if not z3.is_bool(a) and (z3.is_real(a) or z3.is_real(b)):
            a, b = tr._real(a), tr._real(b)
        return f(a, b)
    return build


def sqrt_axiom(s: Any, x: Any) -> Any:
    """What ``s = sqrt(x)`` says, asserted wherever the term occurs: only under ``x >= 0``.
    Unguarded, ``s * s == x`` would assert ``x >= 0`` for the whole query, also where the
    sqrt sits in a disjunct or an ``ite`` arm that the solution does not take."""
    return z3.Implies(x >= 0, z3.And(s >= 0, s * s == x))


def _sqrt(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
    s = z3.Real(f"sqrt!{nid}", tr.ctx)
    tr.axioms[nid] = [sqrt_axiom(s, tr._real(xs[0]))]
    return s


def _round(op: str) -> _Build:
    rel, tiny = ops.OPS[op].rounding[:2]  # type: ignore[index]  # ops.names("round") all set it

    def f(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
        r = z3.Real(f"{op}!{nid}", tr.ctx)
        x = tr._real(xs[0])
        err = z3.RealVal(Fraction(rel), tr.ctx) * z3.If(x >= 0, x, -x) + z3.RealVal(Fraction(tiny), tr.ctx)
        tr.axioms[nid] = [r - x <= err, x - r <= err]
        return r
    return f


def _abstract(op: str) -> _Build:
    """A fresh real confined to the function's image (sin^2 + cos^2 = 1 on a shared argument)."""
    image = ops.OPS[op].image

    def f(tr: Z3Translator, nid: int, sort: str, args: Args, xs: list[Any]) -> Any:
        v = z3.Real(f"{op}!{nid}", tr.ctx)
        ax: list[Any] = []
        if image is not None and image.lo is not None:
            lo = z3.RealVal(image.lo, tr.ctx)
            ax.append(v > lo if image.open_lo else v >= lo)
        if image is not None and image.hi is not None:
            hi = z3.RealVal(image.hi, tr.ctx)
            ax.append(v < hi if image.open_hi else v <= hi)
        arg_id = args[0][1]
        if op in ("cos", "sin"):
            other = tr.fn_by_arg.get(("sin" if op == "cos" else "cos", arg_id))
            if other is not None:
                ax.append(v * v + tr.expr[other] * tr.expr[other] == 1)
            tr.fn_by_arg[(op, arg_id)] = nid
        tr.axioms[nid] = ax
        return v
    return f


#: z3's form of every op of :data:`symseed.core.ops.OPS` (keyed by the same names)
Z3_FORMS: dict[str, _Build] = {
    "add": _arith(lambda a, b: a + b),
    "sub": _arith(lambda a, b: a - b),
    "mul": _arith(lambda a, b: a * b),
    "div": lambda tr, nid, sort, args, xs: tr._real(xs[0]) / tr._real(xs[1]),
    "neg": lambda tr, nid, sort, args, xs: -xs[0],
    "pow": _pow,
    "to_real": lambda tr, nid, sort, args, xs: z3.ToReal(xs[0]),
    "floor": lambda tr, nid, sort, args, xs: z3.ToInt(tr._real(xs[0])),
    "idiv": _int_div("idiv"),
    "mod": _int_div("mod"),
    "ite": _ite,
    "lt": _cmp(lambda a, b: a < b),
    "le": _cmp(lambda a, b: a <= b),
    "gt": _cmp(lambda a, b: a > b),
    "ge": _cmp(lambda a, b: a >= b),
    "eq": _cmp(lambda a, b: a == b),
    "ne": _cmp(lambda a, b: a != b),
    "not": lambda tr, nid, sort, args, xs: z3.Not(xs[0]),
    "and": lambda tr, nid, sort, args, xs: z3.And(xs[0], xs[1]),
    "or": lambda tr, nid, sort, args, xs: z3.Or(xs[0], xs[1]),
    "sqrt": _sqrt,
    **{op: _round(op) for op in ops.names("round")},
    **{op: _abstract(op) for op in ops.names("fn")},
}


def model_values(model: z3.ModelRef, tr: Z3Translator) -> WireModel:
    """Input variable values as exact ``(num, den)`` pairs (reals) or ints. Variables the model
    leaves free are absent (any value of theirs will do). Uses z3's C API directly: on small
    problems the Python wrappers cost more than the query itself."""
    import sys

    limit = sys.get_int_max_str_digits() if hasattr(sys, "get_int_max_str_digits") else None
    if limit:  # exact models of deep products have long numerals
        sys.set_int_max_str_digits(0)
    try:
        return _model_values(model, tr)
    finally:
        if limit:
            sys.set_int_max_str_digits(limit)


def _model_values(model: z3.ModelRef, tr: Z3Translator) -> WireModel:
    from z3 import z3core as C

    ctx = tr.ctx.ref()
    m = model.model
    out: WireModel = {}
    for name, decl in tr.var_decls.items():
        if not C.Z3_model_has_interp(ctx, m, decl):
            continue
        a = C.Z3_model_get_const_interp(ctx, m, decl)
        sort = tr.var_sort[name]
        if sort == "Bool":
            out[name] = C.Z3_get_bool_value(ctx, a) == 1
        elif C.Z3_is_numeral_ast(ctx, a):
            fr = Fraction(C.Z3_get_numeral_string(ctx, a))
            out[name] = int(fr) if sort == "Int" else (fr.numerator, fr.denominator)
        else:  # algebraic number: a close rational
            fr = Fraction(_to_expr_ref(a, tr.ctx).approx(40).as_fraction())
            out[name] = (fr.numerator, fr.denominator)
    return out
