"""Float-sound infeasibility: the path condition re-read with rounding slack (solver process).

The explorer reasons over the reals, but the program runs in float64: ``k * 0.1 == 0.30000000000000004``
is false over the reals for every integer k, yet true in float64 for k = 3. Before a branch is
declared infeasible, the query is checked again over *float shadows*: every arithmetic node gets a
value within one rounding error of the exact operation on its operands' shadows
(``|s - (a op b)| <= 2^-53 |a op b| + 2^-1074``), transcendental results are only known to lie
in their range, and equal terms share a shadow (a term is computed once). Any float64 execution
satisfies the shadowed query, so its UNSAT proves the branch infeasible for the real program too.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import z3

from symseed.solvers.z3_backend import Z3Translator, model_values

_U = Fraction(1, 2**53)
_TINY = Fraction(1, 2**1074)
_ROUND = {"float32": (Fraction(1, 2**24), Fraction(1, 2**149)), "float16": (Fraction(1, 2**11), Fraction(1, 2**24))}
_RANGE = {"cos": (-1, 1), "sin": (-1, 1), "tanh": (-1, 1)}


class _Shadows:
    def __init__(self, tr: Z3Translator) -> None:
        self.tr = tr
        self.ctx = tr.ctx
        self.expr: dict[int, Any] = {}
        self.side: list[Any] = []
        self.fns: list[tuple[str, Any, Any]] = []  # (op, shadow value, shadow argument)

    def _fresh(self, nid: int, tag: str) -> Any:
        return z3.Real(f"fl{tag}!{nid}", self.ctx)

    def _rounded(self, nid: int, exact: Any, rel: Fraction = _U, tiny: Fraction = _TINY) -> Any:
        s = self._fresh(nid, "")
        mag = z3.If(exact >= 0, exact, -exact)
        err = z3.RealVal(rel, self.ctx) * mag + z3.RealVal(tiny, self.ctx)
        self.side += [s - exact <= err, exact - s <= err]
        return s

    def build(self, nid: int) -> Any:
        if nid in self.expr:
            return self.expr[nid]
        tr = self.tr
        op, args = tr.ops[nid]
        real = tr.expr[nid]
        kids = [self.build(a[1]) for a in args if a[0] == "t"]
        is_int = z3.is_int(real) if z3.is_arith(real) else False

        def r(e: Any) -> Any:
            return z3.ToReal(e) if z3.is_int(e) else e

        if op in ("var", "const"):
            e = real
            if op == "const" and z3.is_rational_value(real) and not is_int:
                v = real.as_fraction()
                if Fraction(float(v)) != v:  # a folded rational the program computed in floats
                    e = self._rounded(nid, real)
        elif is_int and op == "pow":  # integer arithmetic is exact in Python
            e = kids[0]
            for _ in range(int(tr.ops[args[1][1]][1][0][1]) - 1):
                e = e * kids[0]
        elif is_int or z3.is_bool(real):
            # integer arithmetic is exact; booleans combine the shadowed comparisons
            e = _rebuild(op, kids)
        elif op in ("add", "sub", "mul", "div"):
            a, b = r(kids[0]), r(kids[1])
            exact = {"add": a + b, "sub": a - b, "mul": a * b, "div": a / b}[op]
            e = self._rounded(nid, exact)
        elif op == "neg":
            e = -kids[0]
        elif op == "to_real":
            e = r(kids[0])
        elif op == "pow":
            n = int(tr.ops[args[1][1]][1][0][1])
            base = r(kids[0])
            exact = base
            for _ in range(n - 1):
                exact = exact * base
            e = self._rounded(nid, exact, rel=_U * (n - 1) * Fraction(101, 100))
        elif op in ("float32", "float16"):
            rel, tiny = _ROUND[op]
            e = self._rounded(nid, r(kids[0]), rel, tiny)
        elif op == "ite":
            c, a, b = kids
            e = z3.If(c, r(a), r(b))
        elif op == "sqrt":  # correctly rounded in IEEE 754
            s = self._fresh(nid, "sqrt")
            x = r(kids[0])
            self.side += [s >= 0, s * s == x]
            e = self._rounded(nid, s)
        else:  # transcendental of the float argument: its range, refined like the real query's
            s = self._fresh(nid, op)
            if op in _RANGE:
                lo, hi = _RANGE[op]
                self.side += [s >= lo, s <= hi]
            elif op == "exp":
                self.side.append(s >= 0)
            self.fns.append((op, s, r(kids[0])))
            e = s
        self.expr[nid] = e
        return e


def _rebuild(op: str, kids: list[Any]) -> Any:
    def r(e: Any) -> Any:
        return z3.ToReal(e) if z3.is_int(e) else e

    if op == "add":
        return kids[0] + kids[1]
    if op == "sub":
        return kids[0] - kids[1]
    if op == "mul":
        return kids[0] * kids[1]
    if op == "neg":
        return -kids[0]
    if op == "floor":
        return z3.ToInt(r(kids[0]))
    if op in ("idiv", "mod"):
        a, b = kids
        if z3.is_int_value(b) and b.as_long() > 0:
            return a / b if op == "idiv" else a % b
        q = z3.ToInt(r(a) / r(b))
        return q if op == "idiv" else a - b * q
    if op == "ite":
        c, a, b = kids
        return z3.If(c, a, b)
    if op in ("lt", "le", "gt", "ge", "eq", "ne"):
        a, b = kids
        if z3.is_bool(a):
            return a == b if op == "eq" else a != b
        if (z3.is_real(a) or z3.is_real(b)):
            a, b = r(a), r(b)
        return {"lt": a < b, "le": a <= b, "gt": a > b, "ge": a >= b, "eq": a == b, "ne": a != b}[op]
    if op == "not":
        return z3.Not(kids[0])
    if op == "and":
        return z3.And(kids[0], kids[1])
    if op == "or":
        return z3.Or(kids[0], kids[1])
    raise ValueError(op)


def float_check(tr: Z3Translator, lit_ids: list[int], timeout_ms: float):
    """(status, model, reason) of the query over float shadows. The ranges of transcendental
    results are refined by interval bounds whose margins (1e-12) exceed libm's error."""
    from symseed.solvers.refine import refine_loop

    sh = _Shadows(tr)
    roots = [sh.build(l) for l in lit_ids]
    base = sh.side + roots
    if sh.fns:
        status, model, reason = refine_loop(tr, base, sh.fns, timeout_ms)
        return status, model, reason.replace("refined", "float shadows")
    s = z3.Solver(ctx=tr.ctx)
    s.set("timeout", max(int(timeout_ms), 1))
    s.add(base)
    r = s.check()
    if r == z3.unsat:
        return "unsat", {}, ""
    if r == z3.sat:
        return "sat", model_values(s.model(), tr), ""
    return "unknown", {}, f"z3 (float shadows): {s.reason_unknown()}"
