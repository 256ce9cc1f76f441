"""Symbolic models of the ``math`` module: one entry per function in :data:`MODELS`.

Each model behaves exactly like the original on plain values (it calls it) and, given a
concolic value, returns a concolic value whose concrete part is the original's result and whose
term models it (piecewise functions record their decisions, like any branch).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from symseed.core import terms as T
from symseed.engine.proxy import _parts, _pow, _split, fn_op, is_symbolic, sqrt_op, wrap
from symseed.engine.tracer import branch, unsupported

ORIG: dict[str, Callable[..., Any]] = {
    n: getattr(math, n) for n in ("cos", "sin", "tan", "exp", "log", "sqrt", "atan", "tanh",
                                  "fabs", "pow", "atan2", "hypot", "copysign", "isfinite",
                                  "isnan", "isinf")}


# The models stand in for math's functions, whose results (a float, or a proxy of one) they
# return as the originals in ORIG do: typed Any, like what those return.

def _unary(name: str, term_name: str) -> Callable[..., Any]:
    orig = ORIG[name]

    def f(x: Any, *rest: Any) -> Any:
        if rest or not is_symbolic(x):
            return orig(x, *rest)
        return fn_op(term_name, x, orig)
    f.__name__ = name
    f.__wrapped__ = orig  # type: ignore[attr-defined]  # inspect.unwrap's link; a function takes it
    return f


def log(x: Any, base: Any = None) -> Any:
    if not is_symbolic(x) and not is_symbolic(base):
        return ORIG["log"](x) if base is None else ORIG["log"](x, base)
    r = fn_op("log", x, ORIG["log"], domain=("gt", "log of a non-positive value"),
              raise_domain=ValueError)
    if base is None:
        return r
    if is_symbolic(base):
        raise unsupported("math.log with a symbolic base")
    return r / ORIG["log"](base)


def sqrt(x: Any) -> Any:
    if not is_symbolic(x):
        return ORIG["sqrt"](x)
    return sqrt_op(x, conc_fn=ORIG["sqrt"], domain_error=ValueError)


def fabs(x: Any) -> Any:
    if not is_symbolic(x):
        return ORIG["fabs"](x)
    r = abs(x)
    return r * 1.0 if is_symbolic(r) else float(r)


def pow(x: Any, y: Any) -> Any:  # noqa: A001 - the model of math.pow
    if not is_symbolic(x) and not is_symbolic(y):
        return ORIG["pow"](x, y)
    r = _pow(x, y)
    if r is NotImplemented:
        raise unsupported("math.pow on these arguments")
    return r * 1.0 if is_symbolic(r) else float(r)


def _real(x: Any, fn: str) -> tuple[Any, T.Term]:
    s = _split(x)
    if s is None:
        raise TypeError(f"must be real number, not {type(x).__name__}")
    return s[0], T.mk_to_real(T._as_num(s[1]))


def atan2_model(y: Any, x: Any, conc: Callable[[Any, Any], Any]) -> Any:
    """atan2 by quadrant: atan(y/x), shifted by +-pi left of the y axis; +-pi/2 on it."""
    (cy, ty), (cx, tx) = _real(y, "atan2"), _real(x, "atan2")
    c = conc(cy, cx)
    zero = T.mk_const(0)
    if branch(T.mk_cmp("gt", tx, zero), bool(cx > 0)):
        return wrap(c, T.mk_fn("atan", T.mk_div(ty, tx)))
    if branch(T.mk_cmp("lt", tx, zero), bool(cx < 0)):
        base = T.mk_fn("atan", T.mk_div(ty, tx))
        if branch(T.mk_cmp("ge", ty, zero), bool(cy >= 0)):
            return wrap(c, T.mk_add(base, T.mk_const(math.pi)))
        return wrap(c, T.mk_sub(base, T.mk_const(math.pi)))
    # x == 0 (its sign, for x = -0.0, only matters when y == 0 as well)
    if branch(T.mk_cmp("gt", ty, zero), bool(cy > 0)):
        return wrap(c, T.mk_const(math.pi / 2))
    if branch(T.mk_cmp("lt", ty, zero), bool(cy < 0)):
        return wrap(c, T.mk_const(-math.pi / 2))
    return c  # both zero: a single point, whose value is the plain result


def atan2(y: Any, x: Any) -> Any:
    if not is_symbolic(y) and not is_symbolic(x):
        return ORIG["atan2"](y, x)
    return atan2_model(y, x, ORIG["atan2"])


def hypot_model(args: tuple[Any, ...], conc: Callable[..., Any]) -> Any:
    parts = [_real(a, "hypot") for a in args]
    c = conc(*(p[0] for p in parts))
    total = T.mk_const(0.0)
    for _, t in parts:
        total = T.mk_add(total, T.mk_mul(t, t))
    return wrap(c, T.mk_fn("sqrt", total))


def hypot(*args: Any) -> Any:
    if not any(is_symbolic(a) for a in args):
        return ORIG["hypot"](*args)
    return hypot_model(args, ORIG["hypot"])


def copysign(x: Any, y: Any) -> Any:
    if not is_symbolic(x) and not is_symbolic(y):
        return ORIG["copysign"](x, y)
    (cx, tx), (cy, ty) = _real(x, "copysign"), _real(y, "copysign")
    if cy == 0 and ORIG["copysign"](1.0, cy) < 0:
        raise unsupported("math.copysign by a symbolic value that is a negative zero (-0.0)")
    c = ORIG["copysign"](cx, cy)
    negative = branch(T.mk_cmp("lt", ty, T.mk_const(0)), bool(cy < 0))
    x_negative = branch(T.mk_cmp("lt", tx, T.mk_const(0)), bool(cx < 0))
    return wrap(c, T.mk_neg(tx) if negative != x_negative else tx)


def finite_on_path(t: Any) -> None:
    """A symbolic value found finite on this run: -max <= t <= max (float64's largest) joins the
    path condition, so that inputs where the same expression overflows (inf, then nan) make a
    branch of their own (the explorer meets it, and the run there is refused: overflow is not
    modelled) instead of being taken for this path."""
    if not isinstance(t, T.Term) or t.sort != T.REAL:
        return  # integers do not overflow
    top = T.mk_const(_FLOAT_MAX)
    branch(T.mk_cmp("le", t, top), True)
    branch(T.mk_cmp("ge", t, T.mk_neg(top)), True)


_FLOAT_MAX = 1.7976931348623157e308


def _finite_check(name: str, finite_answer: bool) -> Callable[[Any], Any]:
    orig = ORIG[name]

    def f(x: Any) -> Any:
        if not is_symbolic(x):
            return orig(x)
        c = _parts(x)[0]
        if not ORIG["isfinite"](c):
            raise unsupported(f"math.{name} of a symbolic value that overflowed to {float(c)!r} "
                              "(overflow is not modelled)")
        finite_on_path(_parts(x)[1])
        return finite_answer
    f.__name__ = name
    f.__wrapped__ = orig  # type: ignore[attr-defined]  # inspect.unwrap's link; a function takes it
    return f


#: math.NAME -> its model
MODELS: dict[str, Callable[..., Any]] = {
    "cos": _unary("cos", "cos"),
    "sin": _unary("sin", "sin"),
    "tan": _unary("tan", "tan"),
    "exp": _unary("exp", "exp"),
    "atan": _unary("atan", "atan"),
    "tanh": _unary("tanh", "tanh"),
    "log": log,
    "sqrt": sqrt,
    "fabs": fabs,
    "pow": pow,
    "atan2": atan2,
    "hypot": hypot,
    "copysign": copysign,
    "isfinite": _finite_check("isfinite", True),
    "isnan": _finite_check("isnan", False),
    "isinf": _finite_check("isinf", False),
}

PATCHES = [(math, name, MODELS[name], ORIG[name]) for name in MODELS]
