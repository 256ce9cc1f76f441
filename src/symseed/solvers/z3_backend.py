"""Translation of term node tables to z3, with transcendental functions abstracted.

Runs inside the solver worker process. ``cos(t)`` becomes a fresh real in [-1, 1] (with
sin^2 + cos^2 = 1 when both appear on the same argument), ``exp(t)`` a positive real, and so on:
a sound over-approximation, so UNSAT is a proof of infeasibility while a model still has to be
validated by running the program. ``sqrt`` and ``floor`` are encoded exactly.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import z3
from z3.z3 import _to_expr_ref

# A node as it travels: (id, op, sort, args) with args ("t", id) | ("c", value) | ("n", name)
Node = tuple[int, str, str, tuple]

_ABSTRACT_RANGE = {"cos": (-1, 1), "sin": (-1, 1), "tanh": (-1, 1)}


class Z3Translator:
    def __init__(self, ctx: z3.Context) -> None:
        self.ctx = ctx
        self.expr: dict[int, Any] = {}
        self.ops: dict[int, tuple[str, tuple]] = {}
        self.vars: dict[str, Any] = {}
        self.var_sort: dict[str, str] = {}
        self.var_decls: dict[str, Any] = {}
        self.axioms: dict[int, list[Any]] = {}  # abstracted node id -> side conditions
        self.abstract_ids: dict[int, frozenset[int]] = {}  # node id -> abstracted nodes below it
        self.fn_by_arg: dict[tuple[str, int], int] = {}
        self.float_shadows: Any = None  # built by symseed.solvers.float_shadow on first use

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

    def _sortval(self, sort: str):
        return {"Real": z3.RealSort(self.ctx), "Int": z3.IntSort(self.ctx),
                "Bool": z3.BoolSort(self.ctx)}[sort]

    def _real(self, e):
        if z3.is_int(e):
            return z3.ToReal(e)
        return e

    def _build(self, nid: int, op: str, sort: str, args: tuple):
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

        def num2(a, b):
            if sort == "Real":
                return self._real(a), self._real(b)
            return a, b

        if op == "add":
            a, b = num2(*xs)
            return a + b
        if op == "sub":
            a, b = num2(*xs)
            return a - b
        if op == "mul":
            a, b = num2(*xs)
            return a * b
        if op == "div":
            return self._real(xs[0]) / self._real(xs[1])
        if op == "neg":
            return -xs[0]
        if op == "pow":
            base = xs[0]
            n = int(self.ops[args[1][1]][1][0][1])
            out = base
            for _ in range(n - 1):
                out = out * base
            return out
        if op == "to_real":
            return z3.ToReal(xs[0])
        if op == "floor":
            return z3.ToInt(self._real(xs[0]))
        if op in ("idiv", "mod"):
            a, b = xs
            bop = self.ops[args[1][1]]
            positive_const = bop[0] == "const" and int(bop[1][0][1]) > 0
            if positive_const:
                return a / b if op == "idiv" else a % b
            q = z3.ToInt(z3.ToReal(a) / z3.ToReal(b))
            return q if op == "idiv" else a - b * q
        if op == "ite":
            c, a, b = xs
            if sort == "Real":
                a, b = self._real(a), self._real(b)
            return z3.If(c, a, b)
        if op in ("lt", "le", "gt", "ge", "eq", "ne"):
            a, b = xs
            if z3.is_bool(a):
                return a == b if op == "eq" else a != b
            if z3.is_real(a) or z3.is_real(b):
                a, b = self._real(a), self._real(b)
            return {"lt": a < b, "le": a <= b, "gt": a > b, "ge": a >= b, "eq": a == b,
                    "ne": a != b}[op]
        if op == "not":
            return z3.Not(xs[0])
        if op == "and":
            return z3.And(xs[0], xs[1])
        if op == "or":
            return z3.Or(xs[0], xs[1])
        if op == "sqrt":
            s = z3.Real(f"sqrt!{nid}", ctx)
            self.axioms[nid] = [s >= 0, s * s == self._real(xs[0])]
            return s
        if op in ("float32", "float16"):
            rel, tiny = {"float32": (2.0**-24, 2.0**-149), "float16": (2.0**-11, 2.0**-24)}[op]
            r = z3.Real(f"{op}!{nid}", ctx)
            x = self._real(xs[0])
            err = z3.RealVal(Fraction(rel), ctx) * z3.If(x >= 0, x, -x) + z3.RealVal(Fraction(tiny), ctx)
            self.axioms[nid] = [r - x <= err, x - r <= err]
            return r
        # transcendental: abstract
        f = z3.Real(f"{op}!{nid}", ctx)
        ax: list[Any] = []
        if op in _ABSTRACT_RANGE:
            lo, hi = _ABSTRACT_RANGE[op]
            ax += [f >= lo, f <= hi] if op != "tanh" else [f > lo, f < hi]
        elif op == "exp":
            ax.append(f > 0)
        elif op == "atan":
            half_pi = z3.RealVal(Fraction(314159265358979, 200000000000000), ctx)
            ax += [f > -half_pi, f < half_pi]
        arg_id = args[0][1]
        if op in ("cos", "sin"):
            other = self.fn_by_arg.get(("sin" if op == "cos" else "cos", arg_id))
            if other is not None:
                ax.append(f * f + self.expr[other] * self.expr[other] == 1)
            self.fn_by_arg[(op, arg_id)] = nid
        self.axioms[nid] = ax
        return f


def model_values(model: z3.ModelRef, tr: Z3Translator) -> dict[str, Any]:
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


def _model_values(model: z3.ModelRef, tr: Z3Translator) -> dict[str, Any]:
    from z3 import z3core as C

    ctx = tr.ctx.ref()
    m = model.model
    out: dict[str, Any] = {}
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
