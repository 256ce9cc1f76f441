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

from symseed.core import ops
from symseed.solvers.nodes import Verdict
from symseed.solvers.z3_backend import Z3_FORMS, Z3Translator, model_values, sqrt_axiom

_U = Fraction(1, 2**53)
#: absolute error allowance of every rounding: 2^-1074 (the subnormal spacing) is the least that
#: is sound; a larger one is sound too and keeps the solver's rationals short (2^-1074 has a
#: 324-digit denominator, which made a 1,200-operation chain take minutes)
_TINY = Fraction(1, 2**300)
_ROUND = {op.name: (Fraction(op.rounding[0]), Fraction(op.rounding[1]))
          for op in ops.OPS.values() if op.rounding is not None}
#: what libm returns, whatever the rounding of the argument: the closure of the function's image
#: (float64 tanh reaches +-1, exp underflows to 0)
_RANGE = {op.name: (op.image.lo, op.image.hi) for op in ops.OPS.values()
          if op.kind == "fn" and op.image is not None}


class _Shadows:
    """Shadows of the translator's nodes, built once each: a node's shadow and its side
    conditions hold for every float64 execution, so they are asserted once, permanently, in an
    incremental solver; a query then only pushes its shadowed literals."""

    def __init__(self, tr: Z3Translator) -> None:
        self.tr = tr
        self.mags: dict[int, float] = {}
        self.ctx = tr.ctx
        self.expr: dict[int, Any] = {}
        self.side: list[Any] = []
        self.side_of: dict[int, list[Any]] = {}
        self.fn_of: dict[int, tuple[str, Any, Any]] = {}  # (op, shadow value, shadow argument)
        #: rounded nodes (float64 +, -, *, /): the exact operation on the operands' shadows
        self.exact_of: dict[int, tuple[Any, str]] = {}  # (exact value, float format)
        self.solver = z3.Solver(ctx=tr.ctx)
        self.asserted = 0
        #: literal id -> what rounding's monotonicity implies for it (``_monotone``), built once
        self.monotone: dict[int, list[Any]] = {}

    def _fresh(self, nid: int, tag: str) -> Any:
        return z3.Real(f"fl{tag}!{nid}", self.ctx)

    def _add_side(self, nid: int, cs: list[Any]) -> None:
        self.side.extend(cs)
        self.side_of.setdefault(nid, []).extend(cs)

    def _rounded(self, nid: int, exact: Any, rel: Fraction = _U, tiny: Fraction = _TINY) -> Any:
        s = self._fresh(nid, "")
        bound = self.mags.get(nid)
        if bound is not None:  # |exact| <= bound over the box: a constant error bound (linear)
            err = z3.RealVal(_pow2_above(rel * Fraction(bound) + tiny), self.ctx)
        else:
            mag = z3.If(exact >= 0, exact, -exact)
            err = z3.RealVal(rel, self.ctx) * mag + z3.RealVal(tiny, self.ctx)
        self._add_side(nid, [s - exact <= err, exact - s <= err])
        return s

    def build(self, nid: int) -> Any:
        """The shadow of node ``nid``, building what is missing below it children first
        (iteratively: terms can be thousands of operations deep)."""
        if nid in self.expr:
            return self.expr[nid]
        stack: list[tuple[int, bool]] = [(nid, False)]
        while stack:
            n, expanded = stack.pop()
            if n in self.expr:
                continue
            if expanded:
                self._build_one(n)
                continue
            stack.append((n, True))
            stack.extend((a[1], False) for a in self.tr.ops[n][1] if a[0] == "t" and a[1] not in self.expr)
        return self.expr[nid]

    def _build_one(self, nid: int) -> Any:
        tr = self.tr
        op, args = tr.ops[nid]
        real = tr.expr[nid]
        kids = [self.expr[a[1]] for a in args if a[0] == "t"]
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
            e = Z3_FORMS[op](tr, nid, "Int" if is_int else "Bool", args, kids)
        elif op in ("add", "sub", "mul", "div"):
            a, b = r(kids[0]), r(kids[1])
            exact = {"add": a + b, "sub": a - b, "mul": a * b, "div": a / b}[op]
            e = self._rounded(nid, exact)
            self.exact_of[nid] = (exact, "float64")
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
            self.exact_of[nid] = (r(kids[0]), op)
        elif op == "ite":
            c, a, b = kids
            e = z3.If(c, r(a), r(b))
        elif op == "sqrt":  # correctly rounded in IEEE 754
            s = self._fresh(nid, "sqrt")
            x = r(kids[0])
            self._add_side(nid, [sqrt_axiom(s, x)])  # (asserted for every query after)
            e = self._rounded(nid, s)
        else:  # transcendental of the float argument: its range, refined like the real query's
            s = self._fresh(nid, op)
            lo, hi = _RANGE.get(op, (None, None))
            self._add_side(nid, ([s >= lo] if lo is not None else []) + ([s <= hi] if hi is not None else []))
            self.fn_of[nid] = (op, s, r(kids[0]))
            e = s
        self.expr[nid] = e
        return e


def _pow2_above(x: Fraction) -> Fraction:
    """The least power of two >= x (> 0): a looser, still sound, bound with a short numeral."""
    import math

    _m, e = math.frexp(float(x))
    p = Fraction(2) ** e
    while p < x:
        p *= 2
    return p


def float_check(tr: Z3Translator, lit_ids: list[int], budget: float,
                mags: dict[int, float] | None = None) -> Verdict:
    """(status, model, reason) of the query over float shadows. The ranges of transcendental
    results are refined by interval bounds whose margins (1e-12) exceed libm's error."""
    from symseed.core import terms as T  # noqa: F401  (node ids only)
    from symseed.solvers.refine import refine_loop

    sh = getattr(tr, "float_shadows", None)  # the translator's own: never shared across analyses
    if sh is None:
        sh = tr.float_shadows = _Shadows(tr)
    for k, v in (mags or {}).items():
        if k not in sh.expr:  # a built shadow keeps the bound it was built with
            sh.mags[k] = v
    roots = [sh.build(l) for l in lit_ids]
    for l in lit_ids:
        mono = sh.monotone.get(l)
        if mono is None:
            mono = sh.monotone[l] = _monotone(sh, l)
        roots += mono
    s = sh.solver
    s.add(sh.side[sh.asserted:])
    sh.asserted = len(sh.side)
    s.set("rlimit", max(int(budget), 1))
    s.push()
    s.add(roots)
    r = s.check()
    model = model_values(s.model(), tr) if r == z3.sat else {}
    reason = s.reason_unknown() if r == z3.unknown else ""
    s.pop()
    if r == z3.unsat:
        return "unsat", {}, ""
    nodes = _below(tr, lit_ids)
    fns = [sh.fn_of[n] for n in nodes if n in sh.fn_of]
    if fns:
        side = [c for n in nodes for c in sh.side_of.get(n, ())]
        status, model2, reason2 = refine_loop(tr, side + roots, fns, budget)
        return status, model2, reason2.replace("refined", "float shadows")
    if r == z3.sat:
        return "sat", model, ""
    return "unknown", {}, f"z3 (float shadows): {reason}"


def _monotone(sh: _Shadows, lid: int) -> list[Any]:
    """What a literal ``fl(e) op c`` (``c`` a float64 constant) implies for the exact ``e``:
    rounding to nearest is monotone and leaves floats unchanged, so ``fl(e) > c`` needs
    ``e > c``, ``fl(e) <= c`` needs ``e`` below the midpoint between ``c`` and the next float,
    and so on. The error bounds alone lose this (``p + v > 0.6`` with ``p <= 0.6``, ``v < 0``)."""

    tr = sh.tr
    op, args = tr.ops[lid]
    if op not in ("lt", "le", "gt", "ge", "eq") or len(args) != 2 or args[0][0] != "t" or args[1][0] != "t":
        return []
    a, b = args[0][1], args[1][1]
    import numpy as np

    got = sh.exact_of.get(a)
    bop, bargs = tr.ops[b]
    if got is None or bop != "const" or isinstance(bargs[0][1], bool):
        return []
    exact, fmt = got
    v = bargs[0][1]
    c = Fraction(v[0], v[1]) if isinstance(v, tuple) else Fraction(v)
    ftype = getattr(np, fmt)
    with np.errstate(all="ignore"):
        f = ftype(float(c))
        if Fraction(float(f)) != c or not np.isfinite(f):  # c is not a value of the format
            return []
        down = np.nextafter(f, ftype(-np.inf))
        up = np.nextafter(f, ftype(np.inf))
    if not (np.isfinite(down) and np.isfinite(up)):
        return []
    lo = (Fraction(float(down)) + c) / 2  # below: rounds to c or less
    hi = (Fraction(float(up)) + c) / 2
    C, L, H = (z3.RealVal(x, sh.ctx) for x in (c, lo, hi))
    if op == "gt":
        return [exact > C]
    if op == "lt":
        return [exact < C]
    if op == "ge":
        return [exact >= L]
    if op == "le":
        return [exact <= H]
    return [exact >= L, exact <= H]


def _below(tr: Z3Translator, roots: list[int]) -> list[int]:
    seen: set[int] = set()
    stack = list(roots)
    while stack:
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        stack.extend(a[1] for a in tr.ops[n][1] if a[0] == "t")
    return sorted(seen)
