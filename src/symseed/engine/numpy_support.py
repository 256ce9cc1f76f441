"""numpy's override protocols for concolic values, and the patches that let proxies live in arrays.

Scalar ufuncs (``np.cos(x)``, ``np.maximum(x, 0.07)``, comparisons with numpy scalars) arrive
through ``__array_ufunc__``; ``np.clip`` and ``np.where`` through ``__array_function__``. Arrays of
proxies are numpy object arrays, whose element loops call the proxies' own operators.
"""

from __future__ import annotations

import contextlib
import operator
from collections.abc import Callable
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from symseed.core import terms as T
from symseed.engine import tracer
from symseed.engine.proxy import (
    Concolic,
    SymBool,
    SymNum,
    _check_nonzero,
    _cmp,
    _parts,
    _pow,
    _split,
    const_proxy,
    fn_op,
    is_symbolic,
    register_numpy_protocol,
    sqrt_op,
    wrap,
)
from symseed.engine.tracer import branch, unsupported


def _choose(cond_term: T.Term, cond_c: bool, if_true: tuple[Any, T.Term],
            if_false: tuple[Any, T.Term], conc: Any) -> Concolic:
    """A piecewise value: one decision, then the chosen side's term (with numpy's concrete)."""
    if branch(cond_term, bool(cond_c)):
        return wrap(conc, if_true[1])
    return wrap(conc, if_false[1])


def _maximum(ufunc: np.ufunc, a: Any, b: Any) -> Concolic:
    (ca, ta), (cb, tb) = _parts(a), _parts(b)
    return _choose(T.mk_cmp("ge", ta, tb), ca >= cb, (ca, ta), (cb, tb), ufunc(ca, cb))


def _minimum(ufunc: np.ufunc, a: Any, b: Any) -> Concolic:
    (ca, ta), (cb, tb) = _parts(a), _parts(b)
    return _choose(T.mk_cmp("le", ta, tb), ca <= cb, (ca, ta), (cb, tb), ufunc(ca, cb))


def _absolute(ufunc: np.ufunc, a: Any) -> Concolic:
    ca, ta = _parts(a)
    return _choose(T.mk_cmp("lt", ta, T.mk_const(0)), ca < 0, (None, T.mk_neg(ta)), (None, ta), ufunc(ca))


def _clip(x: Any, lo: Any, hi: Any, conc: Any) -> Concolic:
    # np.clip's operands are not all checked before (array_function passes array bounds on):
    # one that _split cannot read raises TypeError where it is unpacked, as it always has
    cx, tx = cast("tuple[Any, T.Term]", _split(x))
    if lo is not None:
        clo, tlo = cast("tuple[Any, T.Term]", _split(lo))
        if branch(T.mk_cmp("lt", tx, tlo), bool(cx < clo)):
            return wrap(conc, T.mk_to_real(tlo) if tx.sort == T.REAL else tlo)
    if hi is not None:
        chi, thi = cast("tuple[Any, T.Term]", _split(hi))
        if branch(T.mk_cmp("gt", tx, thi), bool(cx > chi)):
            return wrap(conc, T.mk_to_real(thi) if tx.sort == T.REAL else thi)
    return wrap(conc, tx)


def _sign(ufunc: np.ufunc, a: Any) -> Any:
    ca, ta = _parts(a)
    zero = T.mk_const(0)
    if branch(T.mk_cmp("gt", ta, zero), bool(ca > 0)):
        return ufunc(ca)
    if branch(T.mk_cmp("lt", ta, zero), bool(ca < 0)):
        return ufunc(ca)
    return ufunc(ca)


def _arith2(mk: Callable[[T.Term, T.Term], T.Term]) -> Callable[[np.ufunc, Any, Any], Concolic]:
    def f(ufunc: np.ufunc, a: Any, b: Any) -> Concolic:
        (ca, ta), (cb, tb) = _parts(a), _parts(b)
        return wrap(ufunc(ca, cb), mk(ta, tb))
    return f


def _div_like(mk: Callable[[T.Term, T.Term], T.Term]) -> Callable[[np.ufunc, Any, Any], Concolic]:
    def f(ufunc: np.ufunc, a: Any, b: Any) -> Concolic:
        (ca, ta), (cb, tb) = _parts(a), _parts(b)
        if not tb.is_const:
            _check_nonzero(tb, cb)
        return wrap(ufunc(ca, cb), mk(ta, tb))
    return f


def _fn(name: str, domain: tuple[str, str] | None = None) -> Callable[[np.ufunc, Any], Any]:
    def f(ufunc: np.ufunc, a: Any) -> Any:
        return fn_op(name, a, ufunc, domain=domain)
    return f


def _cmp_u(op: str) -> Callable[[np.ufunc, Any, Any], Concolic | bool]:
    def f(ufunc: np.ufunc, a: Any, b: Any) -> Concolic | bool:
        return _cmp(op, a, b)
    return f


def _bool2(mk: Callable[[T.Term, T.Term], T.Term], conc: Callable[[bool, bool], bool]
           ) -> Callable[[np.ufunc, Any, Any], Concolic]:
    def f(ufunc: np.ufunc, a: Any, b: Any) -> Concolic:
        (ca, ta), (cb, tb) = _parts(a), _parts(b)
        ta = ta if ta.sort == T.BOOL else T.mk_cmp("ne", ta, T.mk_const(0))
        tb = tb if tb.sort == T.BOOL else T.mk_cmp("ne", tb, T.mk_const(0))
        return wrap(np.bool_(conc(bool(ca), bool(cb))), mk(ta, tb))
    return f


def _not(ufunc: np.ufunc, a: Any) -> Concolic:
    ca, ta = _parts(a)
    ta = ta if ta.sort == T.BOOL else T.mk_cmp("ne", ta, T.mk_const(0))
    return wrap(np.bool_(not ca), T.mk_not(ta))


def _floor_real(ufunc: np.ufunc, a: Any) -> Concolic:
    ca, ta = _parts(a)
    return wrap(ufunc(ca), T.mk_to_real(T.mk_floor(ta)))


def _ceil_real(ufunc: np.ufunc, a: Any) -> Concolic:
    ca, ta = _parts(a)
    return wrap(ufunc(ca), T.mk_to_real(T.mk_neg(T.mk_floor(T.mk_neg(ta)))))


def _power(ufunc: np.ufunc, a: Any, b: Any) -> Concolic:
    r = _pow(a, b)
    return r


def _square(ufunc: np.ufunc, a: Any) -> Concolic:
    ca, ta = _parts(a)
    return wrap(ufunc(ca), T.mk_mul(ta, ta))


_UFUNCS: dict[Any, Callable[..., Any]] = {
    np.add: _arith2(T.mk_add),
    np.subtract: _arith2(T.mk_sub),
    np.multiply: _arith2(T.mk_mul),
    np.true_divide: _div_like(T.mk_div),
    np.floor_divide: _div_like(T.mk_idiv),
    np.remainder: _div_like(T.mk_mod),
    np.negative: lambda u, a: wrap(u(_parts(a)[0]), T.mk_neg(_parts(a)[1])),
    np.positive: lambda u, a: a,
    np.power: _power,
    np.square: _square,
    np.sqrt: lambda u, a: sqrt_op(a, conc_fn=u, domain_error=None),
    np.cos: _fn("cos"),
    np.sin: _fn("sin"),
    np.tan: _fn("tan"),
    np.exp: _fn("exp"),
    np.log: _fn("log", domain=("gt", "log of a non-positive value")),
    np.arctan: _fn("atan"),
    np.tanh: _fn("tanh"),
    np.absolute: _absolute,
    np.fabs: _absolute,
    np.maximum: _maximum,
    np.fmax: _maximum,
    np.minimum: _minimum,
    np.fmin: _minimum,
    np.less: _cmp_u("lt"),
    np.less_equal: _cmp_u("le"),
    np.greater: _cmp_u("gt"),
    np.greater_equal: _cmp_u("ge"),
    np.equal: _cmp_u("eq"),
    np.not_equal: _cmp_u("ne"),
    np.logical_and: _bool2(T.mk_and, lambda x, y: x and y),
    np.logical_or: _bool2(T.mk_or, lambda x, y: x or y),
    np.logical_not: _not,
    np.floor: _floor_real,
    np.ceil: _ceil_real,
    np.sign: _sign,
}
_CLIP_UFUNC = getattr(np, "_core", np).umath.clip if hasattr(getattr(np, "_core", np), "umath") else None


_COMPARISONS = {np.less, np.less_equal, np.greater, np.greater_equal, np.equal, np.not_equal}


def _has_array(inputs: tuple[Any, ...]) -> bool:
    return any(isinstance(i, (np.ndarray, list, tuple)) and np.ndim(i) > 0 for i in inputs)


def _unwrap0d(x: Any) -> Any:
    if isinstance(x, np.ndarray) and x.ndim == 0:
        return x[()]
    return x


_to_const_proxies = np.frompyfunc(const_proxy, 1, 1)


def object_array(x: Any) -> npt.NDArray[np.object_]:
    """An object array of ``x`` whose plain numbers are constant proxies."""
    arr: npt.NDArray[np.object_] = _ORIG["array"](x, dtype=object)
    if arr.ndim == 0:
        out = np.empty((), dtype=object)
        out[()] = const_proxy(arr[()])
        return out
    proxies: npt.NDArray[np.object_] = _to_const_proxies(arr).astype(object, copy=False)
    return proxies


def _as_object(x: Any) -> Any:
    if isinstance(x, (np.ndarray, list, tuple)):
        return object_array(x)
    if is_symbolic(x):
        a = np.empty((), dtype=object)
        a[()] = x
        return a
    return x


_COMPARE_OPS: dict[Any, Callable[[Any, Any], Any]] = {
    np.less: operator.lt, np.less_equal: operator.le, np.greater: operator.gt,
    np.greater_equal: operator.ge, np.equal: operator.eq, np.not_equal: operator.ne}


def _compare_plain_array(ufunc: np.ufunc, inputs: tuple[Any, ...]) -> Any:
    """A comparison of an array of plain numbers with one proxy (``np.cumsum(p) > u``, the
    categorical samplers'), element by element as numpy's object loop compares the array's
    elements as constant proxies with it (:func:`_as_object`), without building the object
    arrays; None for other operands."""
    if len(inputs) != 2:
        return None
    a, b = inputs
    if type(a) is np.ndarray and a.dtype.kind in "biuf" and isinstance(b, (SymNum, SymBool)):
        arr, proxy, first = a, b, True
    elif type(b) is np.ndarray and b.dtype.kind in "biuf" and isinstance(a, (SymNum, SymBool)):
        arr, proxy, first = b, a, False
    else:
        return None
    op = _COMPARE_OPS[ufunc]
    out = _ORIG["empty"](arr.size, dtype=object)
    for i, x in enumerate(arr.ravel().tolist()):
        e = const_proxy(x)
        out[i] = op(e, proxy) if first else op(proxy, e)
    return out.reshape(arr.shape)


def array_ufunc(ufunc: np.ufunc, method: str, inputs: tuple[Any, ...],
                kwargs: dict[str, Any]) -> Any:
    if method != "__call__" or kwargs.get("out") is not None:
        raise unsupported(f"numpy {ufunc.__name__}.{method} on symbolic values")
    if _has_array(inputs):
        kwargs = {k: v for k, v in kwargs.items() if k != "dtype"}
        if ufunc in _COMPARISONS:  # elementwise symbolic booleans, not decided one by one here
            if not kwargs:
                got = _compare_plain_array(ufunc, inputs)
                if got is not None:
                    return got
            kwargs["dtype"] = object
        return ufunc(*[_as_object(i) for i in inputs], **kwargs)
    inputs = tuple(_unwrap0d(i) for i in inputs)
    parts = [p for p in map(_split, inputs) if p is not None]
    if len(parts) != len(inputs):
        return NotImplemented
    if _CLIP_UFUNC is not None and ufunc is _CLIP_UFUNC:
        x, lo, hi = inputs
        return _clip(x, lo, hi, ufunc(*[c for c, _ in parts]))
    handler = _UFUNCS.get(ufunc)
    if handler is None:
        raise unsupported(f"numpy.{ufunc.__name__} on a symbolic value")
    return handler(ufunc, *inputs)


def array_function(func: Callable[..., Any], args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    name = getattr(func, "__name__", str(func))
    if name == "clip" and not _has_array(args[:1]):
        a = args[0]
        lo: Any = args[1] if len(args) > 1 else kwargs.get("a_min", kwargs.get("min"))
        hi: Any = args[2] if len(args) > 2 else kwargs.get("a_max", kwargs.get("max"))
        conc = np.clip(*(x.c if is_symbolic(x) else x for x in (a, lo, hi)))
        return _clip(a, lo, hi, conc)
    if name == "where" and len(args) == 3 and not _has_array(args):
        cond, x, y = args
        cc = cond.c if is_symbolic(cond) else cond
        xc = x.c if is_symbolic(x) else x
        yc = y.c if is_symbolic(y) else y
        if bool(cond):
            return x if is_symbolic(x) else np.where(cc, xc, yc)
        return y if is_symbolic(y) else np.where(cc, xc, yc)
    impl = getattr(func, "_implementation", None)
    if impl is None:
        raise unsupported(f"numpy.{name} on a symbolic value")
    return impl(*args, **kwargs)


register_numpy_protocol(array_ufunc, array_function)


# --------------------------------------------------------------------------- patches

orig_array = np.array
_ORIG = {name: getattr(np, name) for name in ("array", "asarray", "asanyarray", "ascontiguousarray",
                                              "zeros", "ones", "empty", "full", "zeros_like",
                                              "ones_like", "empty_like", "full_like")}


#: types that hold no proxy (:func:`_contains_symbolic` answers for them at once)
_PLAIN_SCALARS = frozenset({int, float, bool, type(None), str, np.int64, np.float64, np.bool_})


def _contains_symbolic(x: Any, depth: int = 0) -> bool:
    tx = type(x)
    if tx in _PLAIN_SCALARS:
        return False
    if is_symbolic(x):
        return True
    if depth > 4:
        return False
    if isinstance(x, np.ndarray):
        return x.dtype.kind == "O" and any(is_symbolic(e) for e in x.flat)
    if isinstance(x, (list, tuple)):
        return any(type(e) not in _PLAIN_SCALARS and _contains_symbolic(e, depth + 1) for e in x)
    return False


def _float_like(dtype: Any) -> bool:
    if dtype is None:
        return True
    try:
        return np.dtype(dtype).kind in "fc"
    except TypeError:
        return False


def _narrow_float(dtype: Any) -> str | None:
    """"float32"/"float16" when converting to that dtype rounds float64 values."""
    try:
        d = np.dtype(dtype)
    except TypeError:
        return None
    if d.kind == "f" and d.itemsize < 8:
        name: str = d.name
        return name
    return None


def round_to(fmt: str, x: Any) -> Any:
    """``x`` stored into an array of the narrower float format ``fmt``."""
    if isinstance(x, SymNum):
        return SymNum(getattr(np, fmt)(x.c), T.mk_round(fmt, x.t))
    return x


def _conversion(name: str) -> Callable[..., Any]:
    orig = _ORIG[name]

    def f(obj: Any, *args: Any, **kwargs: Any) -> Any:
        if tracer.current() is not None and _contains_symbolic(obj):
            arr = object_array(obj)
            dtype = args[0] if args else kwargs.get("dtype")
            fmt = _narrow_float(dtype) if dtype is not None else None
            if fmt is not None:
                arr = np.frompyfunc(lambda e: round_to(fmt, e), 1, 1)(arr).astype(object, copy=False) \
                    if arr.ndim else arr
            return arr
        return orig(obj, *args, **kwargs)

    f.__name__ = name
    f.__wrapped__ = orig  # type: ignore[attr-defined]  # inspect.unwrap's link; a function takes it
    return f


def _plain_dtype(dtype: Any) -> bool:
    """Whether an array of ``dtype`` holds no proxy: neither float-like nor object."""
    try:
        got = _PLAIN_DTYPES.get(dtype)
    except TypeError:  # (unhashable)
        got = None
    if got is None:
        got = not _float_like(dtype) and not (isinstance(dtype, np.dtype) and dtype == np.dtype(object))
        with contextlib.suppress(TypeError):
            _PLAIN_DTYPES[dtype] = got
    return got


_PLAIN_DTYPES: dict[Any, bool] = {}


def _creation(name: str, dtype_pos: int) -> Callable[..., Any]:
    orig = _ORIG[name]
    fill = {"zeros": 0.0, "ones": 1.0, "zeros_like": 0.0, "ones_like": 1.0}
    like = name.endswith("_like")

    def f(*call_args: Any, **kwargs: Any) -> Any:
        if tracer.current() is None:
            return orig(*call_args, **kwargs)
        args = list(call_args)
        dtype = args[dtype_pos] if len(args) > dtype_pos else kwargs.get("dtype")
        if like and dtype is None:
            proto = args[0] if args else kwargs.get("a", kwargs.get("prototype"))
            dtype = getattr(proto, "dtype", None)
        if _plain_dtype(dtype):
            return orig(*args, **kwargs)
        if dtype is not None and _narrow_float(dtype) is not None:
            raise unsupported(
                f"np.{name}(..., dtype={np.dtype(dtype).name}) inside the step function: storing "
                "symbolic values into it would round them unseen (build the array from its "
                f"values with np.array(values, dtype={np.dtype(dtype).name}) instead, which is modelled)")
        if len(args) > dtype_pos:
            args[dtype_pos] = object
        else:
            kwargs["dtype"] = object
        out = orig(*args, **kwargs)
        if name in fill:
            out[...] = const_proxy(fill[name])
        elif name in ("full", "full_like"):
            out[...] = const_proxy(args[1] if len(args) > 1 else kwargs["fill_value"])
        return out

    f.__name__ = name
    f.__wrapped__ = orig  # type: ignore[attr-defined]  # inspect.unwrap's link; a function takes it
    return f


_NP_PATCHES = {
    "array": _conversion("array"),
    "asarray": _conversion("asarray"),
    "asanyarray": _conversion("asanyarray"),
    "ascontiguousarray": _conversion("ascontiguousarray"),
    "zeros": _creation("zeros", 1),
    "ones": _creation("ones", 1),
    "empty": _creation("empty", 1),
    "full": _creation("full", 2),
    "zeros_like": _creation("zeros_like", 1),
    "ones_like": _creation("ones_like", 1),
    "empty_like": _creation("empty_like", 1),
    "full_like": _creation("full_like", 2),
}


__all__ = ["array_ufunc", "array_function", "SymNum", "SymBool"]
