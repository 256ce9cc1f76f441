"""Terms compiled once to straight-line Python code over the term DAG (each shared subterm
computed once), instead of interpreting them node by node on every evaluation.

Two targets, one generator: numpy arrays (a whole batch of points per call) and plain Python
floats (one point: local search calls the function thousands of times on single points, where
numpy's per-call overhead would dominate). Three products:

- :func:`values_fn`: the float64 values of some terms (:func:`symseed.solvers.evaluate`'s
  vectorised semantics: float constants as float64, float32 rounding as a cast);
- :func:`violation_fn`: the summed distance-to-satisfaction of a conjunction of literals (0 where
  every literal holds; non-finite violations count as 1e300), what numeric search minimises;
- :func:`predicate_fn`: whether the conjunction holds, point by point.

Each op's code is its op-table entry's (:data:`symseed.core.ops.OPS`): ``source`` /
``scalar_source`` inline, else a call of ``vector`` / ``scalar``.

Compiled functions are cached by their literals (terms are interned: the same literals are the
same objects), so a path condition met again costs a dictionary look-up.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from fractions import Fraction
from typing import Any, Literal, overload

import numpy as np
import numpy.typing as npt

from symseed.core import ops, terms as T

_COMPARE = ops.names("compare")
_ISFINITE = math.isfinite
_CACHE_SIZE = 512
_cache: OrderedDict[tuple[object, ...], Callable[..., Any]] = OrderedDict()


class _Gen:
    """Code for the nodes below some roots, one assignment per node, children first."""

    def __init__(self, roots: Sequence[T.Term], scalar: bool) -> None:
        self.scalar = scalar
        # isfinite bound at import: an analysis replaces math.* with symbolic models while it runs
        self.consts: dict[str, Any] = {"np": np, "f_isfinite": _ISFINITE}
        self.lines: list[str] = []
        for t in T.postorder(roots):
            self._node(t)

    def _node(self, t: T.Term) -> None:
        name, op = f"t{t.id}", t.op
        if op == "const":
            v = t.value
            f = float(v) if isinstance(v, Fraction) else v
            # numpy target: float64 scalars, so that constant / 0.0 is inf as over arrays (a
            # Python float raises); the scalar target's errors are caught by its caller
            self.consts[name] = np.float64(f) if isinstance(f, float) and not self.scalar else f
            return
        args = [f"t{c.id}" for c in t.children()]
        if op == "var":
            expr = f"env[{t.args[0]!r}]"
        else:  # the op's forms in symseed.core.ops: inline source, else a call of its function
            spec = ops.OPS[op]
            form = spec.scalar_source if self.scalar else spec.source
            if form is not None:
                expr = form.format(*args)
            else:
                self.consts[f"f_{op}"] = spec.scalar if self.scalar else spec.vector
                expr = f"f_{op}({', '.join(args)})"
        self.lines.append(f"    {name} = {expr}")

    def violation(self, lits: Sequence[T.Term]) -> list[str]:
        """Lines computing ``total``, the summed violation of ``lits``."""
        memo: dict[tuple[int, bool], str] = {}
        out: list[str] = []
        sc = self.scalar

        def viol(n: T.Term, pos: bool) -> str:
            key = (n.id, pos)
            if key in memo:
                return memo[key]
            op = n.op
            name = f"v{n.id}_{int(pos)}"
            if op == "not":
                memo[key] = viol(n.args[0], not pos)
                return memo[key]
            if op in ("and", "or"):
                a, b = viol(n.args[0], pos), viol(n.args[1], pos)
                conj = (op == "and") == pos
                fn = ("max" if conj else "min") if sc else ("np.maximum" if conj else "np.minimum")
                out.append(f"    {name} = {fn}({a}, {b})")
            elif op in _COMPARE and n.args[0].sort != T.BOOL:
                cop = op if pos else ops.OPS[op].negation
                d = f"(t{n.args[0].id} - t{n.args[1].id})"
                mx = "max" if sc else "np.maximum"
                ab = "abs" if sc else "np.abs"
                if cop in ("lt", "le"):
                    e = f"{mx}({d}, 0.0)"
                elif cop in ("gt", "ge"):
                    e = f"{mx}(-{d}, 0.0)"
                elif cop == "eq":
                    e = f"{ab}({d})"
                else:
                    e = f"(({d} == 0) * 1.0)"
                out.append(f"    {name} = {e}")
            else:  # a boolean-valued leaf: 0 when it has the wanted value, else 1
                h = f"t{n.id}" if pos else (f"(not t{n.id})" if sc else f"np.logical_not(t{n.id})")
                e = f"(0.0 if {h} else 1.0)" if sc else f"(1.0 - np.asarray({h}, dtype=float))"
                out.append(f"    {name} = {e}")
            memo[key] = name
            return name

        out.append("    total = 0.0" if sc else "    total = np.zeros(n)")
        for lit in lits:
            v = viol(lit, True)
            if sc:
                out.append(f"    total += {v} if f_isfinite({v}) else 1e300")
            else:
                out.append(f"    {v} = np.asarray({v}, dtype=float)")
                out.append(f"    total = total + np.where(np.isfinite({v}), {v}, 1e300)")
        return out

    def build(self, tail: list[str], fname: str = "_f") -> Callable[..., Any]:
        code = "\n".join([f"def {fname}(env, n):", *self.lines, *tail])
        exec(compile(code, "<compiled terms>", "exec"), self.consts)  # noqa: S102 - our own terms
        f: Callable[..., Any] = self.consts[fname]
        return f


def _cached(key: tuple[object, ...], make: Callable[[], Callable[..., Any]]) -> Callable[..., Any]:
    f = _cache.get(key)
    if f is None:
        f = make()
        _cache[key] = f
        if len(_cache) > _CACHE_SIZE:
            _cache.popitem(last=False)
    else:
        _cache.move_to_end(key)
    return f


#: a batch of points: variable name -> its values (one per point)
Points = Mapping[str, npt.NDArray[np.float64]]


@overload
def violation_fn(lits: Sequence[T.Term], scalar: Literal[False] = False
                 ) -> Callable[[Points], npt.NDArray[np.float64]]: ...
@overload
def violation_fn(lits: Sequence[T.Term], scalar: Literal[True]
                 ) -> Callable[[Mapping[str, float]], float]: ...
@overload
def violation_fn(lits: Sequence[T.Term], scalar: bool = False) -> Callable[[Any], Any]: ...
def violation_fn(lits: Sequence[T.Term], scalar: bool = False) -> Callable[[Any], Any]:
    """``f(points)``: the summed violation of ``lits`` at every point of ``points`` (name ->
    array; a float64 array out), or with ``scalar`` at one point (name -> float; a float out)."""
    lits = tuple(lits)

    def make() -> Callable[..., Any]:
        g = _Gen(lits, scalar)
        raw = g.build(g.violation(lits) + ["    return total"])
        if scalar:
            def one(point: Mapping[str, Any]) -> float:
                try:
                    with np.errstate(all="ignore"):
                        r = raw(point, 1)
                except (ArithmeticError, ValueError):  # 1/0, exp overflow, sqrt(-1), ...
                    return math.inf
                return r if r == r else math.inf
            return one

        def batch(points: Points) -> npt.NDArray[np.float64]:
            n = len(next(iter(points.values()))) if points else 1
            with np.errstate(all="ignore"):
                out: npt.NDArray[np.float64] = np.asarray(raw(points, n), dtype=float) * np.ones(n)
                return out
        return batch

    return _cached(("violation", scalar, lits), make)


def predicate_fn(lits: Sequence[T.Term]
                 ) -> Callable[[Points], npt.NDArray[np.bool_]]:
    """``f(points)``: whether every literal holds, point by point (float64 semantics)."""
    lits = tuple(lits)

    def make() -> Callable[..., Any]:
        g = _Gen(lits, scalar=False)
        tail = ["    out = np.ones(n, dtype=bool)", *(f"    out &= t{l.id}" for l in lits),
                "    return out"]
        raw = g.build(tail)

        def batch(points: Points) -> npt.NDArray[np.bool_]:
            n = len(next(iter(points.values()))) if points else 1
            with np.errstate(all="ignore"):
                out: npt.NDArray[np.bool_] = raw(points, n)
                return out
        return batch

    return _cached(("predicate", lits), make)


def values_fn(roots: Sequence[T.Term]) -> Callable[[Points], list[Any]]:
    """``f(points)``: the float64 values of ``roots`` (in order) at every point."""
    roots = tuple(roots)

    def make() -> Callable[..., Any]:
        g = _Gen(roots, scalar=False)
        raw = g.build(["    return [" + ", ".join(f"t{r.id}" for r in roots) + "]"])

        def batch(points: Points) -> list[Any]:
            n = len(next(iter(points.values()))) if points else 1
            with np.errstate(all="ignore"):
                values: list[Any] = raw(points, n)  # per root: an array, or a scalar for a constant
                return values
        return batch

    return _cached(("values", roots), make)
