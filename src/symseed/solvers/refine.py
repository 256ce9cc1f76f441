"""Interval refinement of the transcendental abstraction (runs in the solver process).

For every abstracted ``f(arg)`` in a query, z3's optimiser bounds ``arg`` under the query's own
constraints; ``f`` is then confined to its exact range over that interval (computed with mpmath
and widened outward by a margin), and the query is checked again. Each real solution of the
original condition satisfies the added bounds, so UNSAT stays a proof.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import mpmath
import z3

from symseed.solvers.z3_backend import Z3Translator, model_values

_MARGIN = Fraction(1, 10**12)


def _range(op: str, lo: float, hi: float) -> tuple[float, float] | None:
    """Sound enclosure of op over [lo, hi] (None: no useful bound)."""
    with mpmath.workdps(30):
        if op in ("cos", "sin"):
            if hi - lo >= 2 * math.pi:
                return None
            iv = mpmath.iv.mpf([lo, hi])
            r = mpmath.iv.cos(iv) if op == "cos" else mpmath.iv.sin(iv)
            return float(r.a), float(r.b)
        if op == "exp":
            if hi > 700:
                return (float(mpmath.exp(lo)), math.inf) if lo < 700 else None
            return float(mpmath.exp(lo)), float(mpmath.exp(hi))
        if op == "atan":
            return float(mpmath.atan(lo)), float(mpmath.atan(hi))
        if op == "tanh":
            return float(mpmath.tanh(lo)), float(mpmath.tanh(hi))
        if op in ("float32", "float16"):  # monotone; widen by one unit of the format
            import numpy as np

            f = getattr(np, op)
            a, b = float(f(lo)), float(f(hi))
            return float(np.nextafter(f(a), f(-np.inf))), float(np.nextafter(f(b), f(np.inf)))
        if op == "log" and lo > 0:
            return float(mpmath.log(lo)), float(mpmath.log(hi))
    return None


def _exact(v: Any) -> Fraction | None:
    if z3.is_int_value(v):
        return Fraction(v.as_long())
    if z3.is_rational_value(v):
        return v.as_fraction()
    return None


def _bound(ctx: z3.Context, assertions: Any, expr: Any, maximize: bool, timeout_ms: int) -> Fraction | None:
    opt = z3.Optimize(ctx=ctx)
    opt.set("timeout", max(int(timeout_ms), 1))
    opt.add(assertions)
    h = opt.maximize(expr) if maximize else opt.minimize(expr)
    if opt.check() != z3.sat:
        return None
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


def refine_check(tr: Z3Translator, lit_ids: list[int], timeout_ms: float, rounds: int = 3):
    ctx = tr.ctx
    base: list[Any] = [tr.expr[l] for l in lit_ids]
    fns: list[int] = sorted({a for l in lit_ids for a in tr.abstract_ids.get(l, ())
                             if tr.ops[a][0] != "sqrt"})
    for a in sorted({a for l in lit_ids for a in tr.abstract_ids.get(l, ())}):
        base.extend(tr.axioms[a])
    extra: dict[int, list[Any]] = {}
    per_call = max(timeout_ms / (2 * max(len(fns), 1) * rounds + 1), 50)
    for _ in range(rounds):
        assertions = base + [c for cs in extra.values() for c in cs]
        s = z3.Solver(ctx=ctx)
        s.set("timeout", int(per_call))
        s.add(assertions)
        r = s.check()
        if r == z3.unsat:
            return "unsat", {}, ""
        tightened = False
        for nid in fns:
            op, args = tr.ops[nid]
            arg = tr._real(tr.expr[args[0][1]])
            lo = _bound(ctx, assertions, arg, False, per_call)
            hi = _bound(ctx, assertions, arg, True, per_call)
            if lo is None or hi is None:
                continue
            rng = _range(op, float(lo) - 1e-12, float(hi) + 1e-12)
            if rng is None:
                continue
            f = tr.expr[nid]
            cs = [f >= Fraction(rng[0]) - _MARGIN]
            if math.isfinite(rng[1]):
                cs.append(f <= Fraction(rng[1]) + _MARGIN)
            if nid not in extra or [str(c) for c in extra[nid]] != [str(c) for c in cs]:
                tightened = True
            extra[nid] = cs
        if not tightened:
            break
    assertions = base + [c for cs in extra.values() for c in cs]
    s = z3.Solver(ctx=ctx)
    s.set("timeout", int(per_call))
    s.add(assertions)
    r = s.check()
    if r == z3.unsat:
        return "unsat", {}, ""
    if r == z3.sat:
        return "sat", model_values(s.model(), tr), ""
    return "unknown", {}, f"z3 (refined): {s.reason_unknown()}"
