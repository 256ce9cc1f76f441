"""Symbolic models of numpy functions added beyond the array protocols of ``numpy_support``:
scalar conversions (``np.float64(x)``, ``np.float32(x)``), ufuncs (``np.arctan2``, ``np.hypot``,
``np.copysign``, ``np.isfinite``/``isnan``/``isinf``), and ``np.argmax``/``np.argmin`` of arrays
holding symbolic values (the categorical samplers' ``np.argmax(cumsum > u)``).

Ufunc models go into :data:`UFUNCS` (merged into ``numpy_support``'s table); functions replaced
on the numpy module into :data:`PATCHES`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.engine import numpy_support as nps
from symseed.engine.libimpl.mathlib import (
    atan2_model,
    copysign,
    finite_on_path,
    hypot_model,
)
from symseed.engine.proxy import SymBool, SymNum, _parts, _split, is_symbolic
from symseed.engine.tracer import unsupported

# --------------------------------------------------------------------------- scalar types


class _ScalarMeta(type):
    """The metaclass of a stand-in for a scalar type: instances and subclasses are the real
    type's, calling it on a symbolic value applies the model, on anything else the real type."""

    _base: type
    _model: Callable[[Any], Any]

    def __instancecheck__(cls, x: Any) -> bool:
        return isinstance(x, cls._base)

    def __subclasscheck__(cls, c: type) -> bool:
        return issubclass(c, cls._base)

    def __call__(cls, *args: Any, **kwargs: Any) -> Any:
        if len(args) == 1 and not kwargs and is_symbolic(args[0]):
            return cls._model(args[0])
        return cls._base(*args, **kwargs)

    def __repr__(cls) -> str:
        return repr(cls._base)


def to_float64(x: Any, kind: type = np.float64) -> Any:
    """float64 conversion of a concolic value: the value is unchanged (float64 already, or an
    integer within the box), its concrete part takes the type ``kind``."""
    c, t = _parts(x)
    if t.sort == T.BOOL:
        t = T.mk_ite(t, T.mk_const(1.0), T.mk_const(0.0))
    return SymNum(kind(c), T.mk_to_real(t))


def to_float32(x: Any) -> Any:
    c, t = _parts(x)
    if t.sort == T.BOOL:
        t = T.mk_ite(t, T.mk_const(1.0), T.mk_const(0.0))
    return SymNum(np.float32(c), T.mk_round("float32", t))


def _scalar_type(name: str, base: type, model: Callable[[Any], Any]) -> type:
    # a subclass of np.float64 (or np.float32): numpy takes it for that dtype (np.zeros(2, dtype=it))
    parent = base if base is not float else np.float64
    return _ScalarMeta(name, (parent,), {"_base": base, "_model": staticmethod(model),
                                         "__module__": "numpy"})


Float64 = _scalar_type("float64", np.float64, to_float64)
Float32 = _scalar_type("float32", np.float32, to_float32)
#: the builtin ``float``, shadowed in the globals of analysed modules: float(x) stays symbolic
BuiltinFloat = _scalar_type("float", float, lambda x: to_float64(x, float))


# --------------------------------------------------------------------------- ufuncs


def _finite_ufunc(answer: bool) -> Callable[[np.ufunc, Any], np.bool_]:
    def f(ufunc: np.ufunc, a: Any) -> np.bool_:
        c = _parts(a)[0]
        if not np.isfinite(c):
            raise unsupported(f"numpy.{ufunc.__name__} of a symbolic value that overflowed to "
                              f"{float(c)!r} (overflow is not modelled)")
        finite_on_path(_parts(a)[1])
        return np.bool_(answer)
    return f


UFUNCS: dict[Any, Callable[..., Any]] = {
    np.arctan2: lambda u, y, x: atan2_model(y, x, u),
    np.hypot: lambda u, a, b: hypot_model((a, b), u),
    np.copysign: lambda u, a, b: np.float64(0) + copysign(a, b),
    np.isfinite: _finite_ufunc(True),
    np.isnan: _finite_ufunc(False),
    np.isinf: _finite_ufunc(False),
}


# --------------------------------------------------------------------------- argmax / argmin

ORIG = {"argmax": np.argmax, "argmin": np.argmin}


def _truth(e: Any) -> Any:
    s = _split(e)
    if s is None:
        return None
    return s


def _certain(e: Any) -> bool:
    """Whether ``e`` is a comparison of a random draw with a constant that the draw's support
    decides true (``u < 1.0`` for ``u = random()`` in [0, 1)): no decision to record."""
    from symseed.engine.libimpl import randomlib

    src = randomlib.current()
    if (not isinstance(e, SymBool) or not e.c or src is None
            or e.t.op not in ("lt", "le", "gt", "ge")):
        return False
    a, b = e.t.args
    op = e.t.op
    if b.op == "var" and a.is_const:  # c op x  ->  x op' c
        a, b, op = b, a, {"lt": "gt", "le": "ge", "gt": "lt", "ge": "le"}[op]
    if a.op != "var" or not b.is_const:
        return False
    v = src.registry.get(a.args[0])
    if v is None:
        return False
    c = b.value
    return bool({"lt": v.high < c, "le": v.high <= c, "gt": v.low > c, "ge": v.low >= c}[op])


def _arg_extreme(name: str, better: Callable[[Any, Any], Any]) -> Callable[..., Any]:
    orig = ORIG[name]

    def f(a: Any, axis: Any = None, out: Any = None, **kwargs: Any) -> Any:
        if type(a) is np.ndarray:
            if a.dtype.kind != "O":  # (plain values)
                return orig(a, axis=axis, out=out, **kwargs)
            if axis is None and out is None and not kwargs and a.size == 1:
                return np.intp(0)  # one element: index 0, whatever it holds
        if (axis is not None or out is not None or kwargs or not isinstance(a, (np.ndarray, list, tuple))
                or not nps._contains_symbolic(a)):
            return orig(a, axis=axis, out=out, **kwargs)
        items = list(nps.object_array(a).ravel())
        if len(items) <= 1:  # one element: index 0, whatever it holds
            return orig(nps.orig_array([0.0] * len(items)))
        if name == "argmax" and all(isinstance(e, (SymBool, bool, np.bool_)) for e in items):
            for i, e in enumerate(items):  # the first true element (argmax of booleans)
                if _certain(e) or bool(e):
                    return np.intp(i)
            return np.intp(0)
        best, idx = items[0], 0
        for i, e in enumerate(items[1:], 1):
            if bool(better(e, best)):  # strictly: the first of equal extremes wins
                best, idx = e, i
        return np.intp(idx)
    f.__name__ = name
    f.__wrapped__ = orig  # type: ignore[attr-defined]  # inspect.unwrap's link; a function takes it
    return f


MODELS: dict[str, Callable[..., Any]] = {
    "float64": Float64,
    "float32": Float32,
    "double": Float64,
    "single": Float32,
    "argmax": _arg_extreme("argmax", lambda e, best: e > best),
    "argmin": _arg_extreme("argmin", lambda e, best: e < best),
}
_MODEL_ORIG = {"float64": np.float64, "float32": np.float32, "double": np.double,
               "single": np.single, **ORIG}

PATCHES = [(np, name, MODELS[name], _MODEL_ORIG[name]) for name in MODELS]
