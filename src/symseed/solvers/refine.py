"""Interval refinement of the transcendental abstraction (runs in the solver process).

For every abstracted ``f(arg)`` in a query, z3's optimiser bounds ``arg`` under the query's own
constraints; ``f`` is then confined to its range over that interval (the op's interval form in
:mod:`symseed.core.ops`, widened outward by a margin), and the query is checked again. Each real solution of the
original condition satisfies the added bounds, so UNSAT stays a proof.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import z3

from symseed.core import ops
from symseed.solvers.nodes import Verdict
from symseed.solvers.z3_backend import Z3Translator, model_values

_MARGIN = Fraction(1, 10**12)


def _range(op: str, lo: float, hi: float) -> tuple[float, float] | None:
    """Sound enclosure of op over [lo, hi] (None: no useful bound)."""
    r = ops.enclose(op, (lo, hi))
    return r if math.isfinite(r[0]) else None


def _exact(v: Any) -> Fraction | None:
    if z3.is_int_value(v):
        return Fraction(v.as_long())
    if z3.is_rational_value(v):
        exact: Fraction = v.as_fraction()
        return exact
    return None


def _value(h: Any, maximize: bool) -> Fraction | None:
    # (infinity, value, epsilon) coefficients: strict bounds give value -/+ epsilon; the closed
    # value is still a valid end of an enclosing interval
    inf_c, val, _eps = (h.upper_values() if maximize else h.lower_values())
    if _exact(z3.simplify(inf_c)) != 0:
        return None
    val = z3.simplify(val)
    if _exact(val) is not None:
        return _exact(val)
    if z3.is_algebraic_value(val):
        return Fraction(val.approx(20).as_fraction())
    return None


def _all_bounds(ctx: z3.Context, assertions: Any, exprs: list[Any], budget: float
                ) -> list[tuple[Fraction | None, Fraction | None]]:
    """[(min, max)] of every expression under ``assertions``, in one optimisation ("box"
    priority: each objective optimised independently). None where unbounded or unknown."""
    if not exprs:
        return []
    opt = z3.Optimize(ctx=ctx)
    opt.set("rlimit", max(int(budget), 1))
    opt.set(priority="box")
    opt.add(assertions)
    hs = [(opt.minimize(e), opt.maximize(e)) for e in exprs]
    if opt.check() != z3.sat:
        return [(None, None)] * len(exprs)
    return [(_value(lo, False), _value(hi, True)) for lo, hi in hs]


def refine_check(tr: Z3Translator, lit_ids: list[int], budget: float, rounds: int = 3) -> Verdict:
    base: list[Any] = [tr.expr[l] for l in lit_ids]
    abstracted = sorted({a for l in lit_ids for a in tr.abstract_ids.get(l, ())})
    for a in abstracted:
        base.extend(tr.axioms[a])
    fns = [(tr.ops[nid][0], tr.expr[nid], tr._real(tr.expr[tr.ops[nid][1][0][1]]))
           for nid in abstracted if ops.OPS[tr.ops[nid][0]].z3_approximate]
    return refine_loop(tr, base, fns, budget, rounds)


def refine_loop(tr: Z3Translator, base: list[Any], fns: list[tuple[str, Any, Any]],
                budget: float, rounds: int = 3) -> Verdict:
    """Check ``base`` with each ``(op, f, arg)`` narrowed to op's range over the interval that
    ``arg`` can take, repeated while the intervals tighten. Returns (status, model, reason)."""
    ctx = tr.ctx
    extra: dict[int, list[Any]] = {}
    per_call = max(budget / (2 * max(len(fns), 1) * rounds + 1), 50_000)
    s = z3.Solver(ctx=ctx)  # base once; each round's narrowed ranges in a push frame
    s.set("rlimit", int(per_call))
    s.add(base)
    r = s.check()
    for _ in range(rounds):
        if r == z3.unsat:
            return "unsat", {}, ""
        assertions = base + [c for cs in extra.values() for c in cs]
        tightened = False
        bounds = _all_bounds(ctx, assertions, [arg for _, _, arg in fns], per_call * 2)
        for i, (op, f, _arg) in enumerate(fns):
            lo, hi = bounds[i]
            if lo is None or hi is None:
                continue
            rng = _range(op, float(lo) - 1e-12, float(hi) + 1e-12)
            if rng is None:
                continue
            margin = 0 if ops.OPS[op].kind == "round" else _MARGIN  # monotone rounding: exact ends
            cs = [f >= Fraction(rng[0]) - margin]
            if math.isfinite(rng[1]):
                cs.append(f <= Fraction(rng[1]) + margin)
            if i not in extra or [str(c) for c in extra[i]] != [str(c) for c in cs]:
                tightened = True
            extra[i] = cs
        if not tightened:
            break
        s.pop() if s.num_scopes() else None
        s.push()
        s.add([c for cs in extra.values() for c in cs])
        r = s.check()
    if r == z3.unsat:
        return "unsat", {}, ""
    if r == z3.sat:
        return "sat", model_values(s.model(), tr), ""
    return "unknown", {}, f"z3 (refined): {s.reason_unknown()}"
