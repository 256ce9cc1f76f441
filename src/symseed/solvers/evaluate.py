"""Evaluating terms at points: exactly (for a witness's delta) and vectorised (for numeric search)."""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from math import isfinite  # unpatched: an analysis patches math.* with its models
from typing import Any

import mpmath
import numpy as np
import numpy.typing as npt

from symseed.core import ops, terms as T

_MP_DPS = 60
_CMP = ops.names("compare")


def _values(roots: list[T.Term], env: Mapping[str, Any], is_np: bool,
            order: list[T.Term] | None = None) -> dict[int, Any]:
    """The value of every node below ``roots``: float64 over numpy arrays (``is_np``, each op's
    ``vector`` form) or exact (mpmath for reals, each op's ``exact`` form)."""
    val: dict[int, Any] = {}
    for n in (order if order is not None else T.postorder(roots)):
        op = n.op
        if op == "const":
            v = n.value
            if is_np:
                val[n.id] = float(v) if isinstance(v, Fraction) else v
            else:
                val[n.id] = mpmath.mpf(v.numerator) / v.denominator if isinstance(v, Fraction) else v
            continue
        if op == "var":
            val[n.id] = env[n.args[0]]
            continue
        spec = ops.OPS[op]
        f = spec.vector if is_np else spec.exact
        val[n.id] = f(*[val[c.id] for c in n.children()])
    return val


def _violation(t: T.Term, positive: bool, val: dict[int, Any], is_np: bool) -> Any:
    """How far the literal (t if positive else not t) is from holding: 0 where it holds (and for
    strict inequalities that hold with equality, which ``holds`` tells apart): a float64 array
    (``is_np``) or an mpmath number (untyped), like the values in ``val``. Iterative over
    the boolean structure (a step can build thousands of nested ``&``)."""
    memo: dict[tuple[int, bool], Any] = {}
    stack: list[tuple[T.Term, bool, bool]] = [(t, positive, False)]
    while stack:
        n, pos, expanded = stack.pop()
        key = (n.id, pos)
        if key in memo:
            continue
        op = n.op
        if op == "not":
            sub = (n.args[0].id, not pos)
            if expanded:
                memo[key] = memo[sub]
            else:
                stack.append((n, pos, True))
                stack.append((n.args[0], not pos, False))
        elif op in ("and", "or"):
            if expanded:
                a, b = memo[(n.args[0].id, pos)], memo[(n.args[1].id, pos)]
                conj = (op == "and") == pos
                if is_np:
                    memo[key] = np.maximum(a, b) if conj else np.minimum(a, b)
                else:
                    memo[key] = max(a, b) if conj else min(a, b)
            else:
                stack.append((n, pos, True))
                stack.extend((c, pos, False) for c in n.args)
        else:
            memo[key] = _leaf_violation(n, pos, val, is_np)
    return memo[(t.id, positive)]


def _leaf_violation(t: T.Term, positive: bool, val: dict[int, Any], is_np: bool) -> Any:
    op = t.op
    if op in _CMP and t.args[0].sort != T.BOOL:
        cop = op if positive else ops.OPS[op].negation
        a, b = val[t.args[0].id], val[t.args[1].id]
        d = a - b
        zero = 0.0
        if cop in ("lt", "le"):
            v = np.maximum(d, zero) if is_np else max(d, zero)
        elif cop in ("gt", "ge"):
            v = np.maximum(-d, zero) if is_np else max(-d, zero)
        elif cop == "eq":
            v = np.abs(d) if is_np else abs(d)
        else:  # ne: violated only on equality
            v = (d == 0) * 1.0 if is_np else (1.0 if d == 0 else 0.0)
        return v
    # a boolean-valued leaf (bool equality, ite of bools): 0/1
    h = val[t.id]
    if not positive:
        h = np.logical_not(h) if is_np else (not h)
    return (1.0 - np.asarray(h, dtype=float)) if is_np else (0.0 if h else 1.0)


_U = 2.0**-53


def _exact_difference(a: float, b: float, d: float) -> bool:
    """Whether the float ``d = a - b`` is the exact difference (TwoSum: its rounding error is 0)."""
    bb = d - a
    return (a - (d - bb)) + (-b - bb) == 0.0


def _certainly_true(lits: list[T.Term], point: Mapping[str, Any]) -> bool:
    """True when float evaluation with a rigorous running error bound proves every literal holds
    in exact arithmetic (polynomial literals far enough from their boundary); False when it
    cannot tell, and the caller evaluates exactly."""
    val: dict[int, tuple[float, float]] = {}
    try:
        for n in T.postorder(lits):
            op = n.op
            if op == "const":
                v = n.value
                if isinstance(v, bool):
                    val[n.id] = (float(v), 0.0)
                    continue
                f = float(v)
                exact = f.as_integer_ratio() == (v.numerator, v.denominator)
                val[n.id] = (f, 0.0 if exact else abs(f) * _U + ops.TINY)
            elif op == "var":
                x = point[n.args[0]]
                if isinstance(x, bool) or not isinstance(x, (int, float)):
                    return False
                f = float(x)
                val[n.id] = (f, 0.0 if f == x else abs(f) * _U + ops.TINY)
            elif op in ops.OPS and (rounded := ops.OPS[op].rounded) is not None:
                val[n.id] = rounded(*[val[c.id] for c in n.children()])
            elif op in ("lt", "le", "gt", "ge", "eq", "ne") and n.args[0].sort != T.BOOL:
                (a, ea), (b, eb) = val[n.args[0].id], val[n.args[1].id]
                d = a - b
                e = (ea + eb + abs(d) * _U) * (1 + 8 * _U) + 1e-300
                if not isfinite(d) or not isfinite(e):
                    return False
                if ea == 0 and eb == 0 and _exact_difference(a, b, d):
                    e = 0.0  # d is exact: compare it as it is
                if op == "lt" or op == "le":
                    sure = d + e < 0 or (e == 0.0 and (d < 0 if op == "lt" else d <= 0))
                elif op == "gt" or op == "ge":
                    sure = d - e > 0 or (e == 0.0 and (d > 0 if op == "gt" else d >= 0))
                else:
                    sure = (d == 0 if op == "eq" else d != 0) if e == 0.0 else (op == "ne" and abs(d) > e)
                val[n.id] = (1.0 if sure else 0.0, 0.0)
            else:  # division, functions, boolean structure: evaluated exactly by the caller
                return False
    except (KeyError, OverflowError, ValueError, ZeroDivisionError):
        return False
    return all(val[l.id][0] == 1.0 for l in lits)


def exact_delta(lits: list[T.Term], point: Mapping[str, Any]) -> tuple[bool, float]:
    """(holds exactly, delta) of the conjunction of ``lits`` at ``point`` in exact real
    arithmetic (60-digit mpmath for transcendental functions). ``delta`` is the largest amount
    by which a literal misses."""
    if _certainly_true(lits, point):
        return True, 0.0
    with mpmath.workdps(_MP_DPS):
        env = {k: (mpmath.mpf(v) if isinstance(v, float) else v) for k, v in point.items()}
        val = _values(lits, env, is_np=False)
        holds = all(bool(val[l.id]) for l in lits)
        delta = max((float(_violation(l, True, val, False)) for l in lits), default=0.0)
    return holds, delta


def batch_violation(lits: list[T.Term], points: Mapping[str, npt.NDArray[np.float64]],
                    order: list[T.Term] | None = None) -> npt.NDArray[np.float64]:
    """Summed violation of every literal at every point (float64, vectorised), by the literals'
    compiled function (:mod:`symseed.solvers.compiled`). ``order`` is accepted for callers that
    computed the literals' nodes; compilation needs no more."""
    from symseed.solvers.compiled import violation_fn

    return violation_fn(lits)(points)
