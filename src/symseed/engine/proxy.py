"""Concolic values: a concrete value paired with a symbolic term.

``SymNum`` (reals and integers) and ``SymBool`` are deliberately *not* subclasses of ``float``,
``int`` or ``bool``: every place where Python or numpy needs a plain value (``__bool__``,
``__index__``, ``__float__``, ``__hash__``) is then a hook. At a hook the engine either records a
decision (a branch of the path) or, where no sound decision exists, raises an ``Unsupported``
signal naming the file and line: it never silently concretises.

The concrete part is always computed by the very operation the program asked for (``c1 + c2``,
``math.cos(c)``, ``np.cos(c)``), so the concrete run is bit-for-bit the program's own run.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Collection
from fractions import Fraction
from math import isfinite as _isfinite  # unpatched: an analysis patches math.* with its models
from typing import Any, Self, TypeAlias, TypeVar, cast

import numpy as np

from symseed.core import terms as T
from symseed.engine import tracer
from symseed.engine.bits import bitwise_term
from symseed.engine.tracer import branch, unsupported

#: a proxy: what arithmetic and comparisons on proxies give
Concolic: TypeAlias = "SymNum | SymBool"
_R = TypeVar("_R")
#: what the helpers of the binary operators below return for operands they do not handle:
#: ``NotImplemented`` (Python then asks the other operand). typeshed types it ``Any``; a dunder
#: may return it whatever its declared type, and these helpers are the dunders' bodies, so it is
#: typed as what they return.
_NOT_HANDLED = cast(Concolic, NotImplemented)

_NUMERIC = (int, float, np.integer, np.floating)
_BOOLS = (bool, np.bool_)


def _split(x: Any) -> tuple[Any, T.Term] | None:
    """(concrete, term) of a proxy or a plain number; None for anything else."""
    tx = type(x)
    if tx is SymNum or tx is SymBool:  # (the common cases first)
        return x.c, x.t
    if tx is int:
        return x, T.mk_const(x)
    if isinstance(x, (SymNum, SymBool)):
        return x.c, x.t
    if isinstance(x, np.ndarray) and x.ndim == 0:  # np.clip/np.where of plain numbers give these
        if x.dtype == object:
            return _split(x[()])
        if x.dtype.kind not in "biuf":
            return None
        x = x[()]
    if isinstance(x, _BOOLS):
        return x, T.mk_const(bool(x))
    if isinstance(x, _NUMERIC):
        if isinstance(x, (float, np.floating)) and not _isfinite(x):
            raise unsupported(f"arithmetic with the non-finite constant {float(x)!r}")
        return x, T.mk_const(x)
    return None


def _parts(x: Any) -> tuple[Any, T.Term]:
    """(concrete value, term) of a proxy or a number the protocol has accepted."""
    parts = _split(x)
    if parts is None:
        raise TypeError(f"not a number or a symbolic value: {x!r}")
    return parts


def wrap(c: Any, t: T.Term) -> Concolic:
    """A proxy for (c, t). Proxies of variable-free terms are harmless (no decision is ever
    recorded on them) and keep numpy's object loops working, which call methods on elements."""
    if t.sort == T.BOOL:
        return SymBool(c, t)
    if type(c) in _NARROW and t.op != _NARROW[type(c)] and t.variables():
        # numpy computed this in a narrower float (NEP 50: np.float32 * 0.5 is a float32)
        t = T.mk_round(_NARROW[type(c)], t)
    return SymNum(c, t)


_NARROW = {np.float32: "float32", np.float16: "float16"}


def is_symbolic(x: Any) -> bool:
    return isinstance(x, (SymNum, SymBool))


def _is_zero(c: Any) -> bool | np.bool_:
    zero: bool | np.bool_ = c == 0  # a numpy scalar's comparison gives a numpy bool
    return zero


def _check_nonzero(t: T.Term, c: Any) -> None:
    """Division by a symbolic value: the zero case is a path of its own."""
    if branch(T.mk_cmp("eq", t, T.mk_const(0)), bool(_is_zero(c))):
        raise ZeroDivisionError("division by zero (symbolic denominator)")


#: concrete parts with no narrower float to round to (:func:`wrap`): :func:`_arith`'s short way
_WIDE = frozenset({int, float, np.int64, np.float64})


def _plain_const(x: Any) -> T.Term | None:
    """The term :func:`_split` makes of a Python int or finite float (``i + 1``); else None."""
    tx = type(x)
    if tx is int or (tx is float and _isfinite(x)):
        return T.mk_const(x)
    return None


def _arith(a: Any, b: Any, conc: Callable[[Any, Any], Any],
           mk: Callable[[T.Term, T.Term], T.Term]) -> Concolic:
    # (what the general case below gives, without its calls: a proxy with a plain number)
    if type(a) is SymNum and type(a.c) in _WIDE:
        if type(b) is SymNum and type(b.c) in _WIDE:  # (two proxies: ``j * width + i``)
            return SymNum(conc(a.c, b.c), mk(a.t, b.t))
        tb = _plain_const(b)
        if tb is not None:
            return SymNum(conc(a.c, b), mk(a.t, tb))
    elif type(b) is SymNum and type(b.c) in _WIDE:
        ta = _plain_const(a)
        if ta is not None:
            return SymNum(conc(a, b.c), mk(ta, b.t))
    sa = _split(a)
    sb = _split(b)
    if sa is None or sb is None:
        return _NOT_HANDLED
    return wrap(conc(sa[0], sb[0]), mk(sa[1], sb[1]))


def _division(a: Any, b: Any, conc: Callable[[Any, Any], Any],
              mk: Callable[[T.Term, T.Term], T.Term]) -> Concolic:
    """``a / b``, ``a // b`` or ``a % b`` (``conc`` on the values, ``mk`` on the terms), after
    the decision that a symbolic denominator is not zero."""
    if type(a) is SymNum and type(a.c) in _WIDE:  # (a plain denominator: no decision, as below)
        tb = _plain_const(b)
        if tb is not None:
            return SymNum(conc(a.c, b), mk(a.t, tb))
    sa, sb = _split(a), _split(b)
    if sa is None or sb is None:
        return _NOT_HANDLED
    if not sb[1].is_const:
        _check_nonzero(sb[1], sb[0])
    return wrap(conc(sa[0], sb[0]), mk(sa[1], sb[1]))


def _truediv(a: Any, b: Any) -> Concolic:
    return _division(a, b, operator.truediv, T.mk_div)


def _floordiv(a: Any, b: Any) -> Concolic:
    return _division(a, b, operator.floordiv, T.mk_idiv)


def _mod(a: Any, b: Any) -> Concolic:
    return _division(a, b, operator.mod, T.mk_mod)


def _pow(a: Any, b: Any) -> Concolic:
    sa, sb = _split(a), _split(b)
    if sa is None or sb is None:
        return _NOT_HANDLED
    (ca, ta), (cb, tb) = sa, sb
    if not tb.is_const:
        raise unsupported("a power with a symbolic exponent")
    n = tb.value
    conc = ca**cb
    if isinstance(n, Fraction):
        if n.denominator == 1:
            n = int(n)
        elif n == Fraction(1, 2):
            return sqrt_op(a, conc_fn=lambda c: c**cb, domain_error=None)
        else:
            raise unsupported(f"a power with the non-integer exponent {float(n)!r}")
    if n >= 0:
        return wrap(conc, T.mk_pow(ta, n))
    _check_nonzero(ta, ca)
    return wrap(conc, T.mk_div(T.mk_const(1.0), T.mk_pow(ta, -n)))


def _int_operands(a: Any, b: Any, sym: str
                  ) -> tuple[tuple[Any, T.Term], tuple[Any, T.Term]] | None:
    """((ca, ta), (cb, tb)) of two integer operands of a bitwise operator; NotImplemented for
    operands that are not numbers (Python then raises the step's own TypeError) or not integers."""
    sa, sb = _split(a), _split(b)
    if sa is None or sb is None:
        return None
    for c, t in (sa, sb):
        if isinstance(c, _BOOLS):
            continue
        if t.sort != T.INT or not isinstance(c, (int, np.integer)):
            return None
    return sa, sb


def _bitwise(a: Any, b: Any, sym: str, conc: Callable[[Any, Any], Any]) -> Concolic:
    ops = _int_operands(a, b, sym)
    if ops is None:
        return _NOT_HANDLED
    (ca, ta), (cb, tb) = ops
    ta, tb = T._as_num(ta), T._as_num(tb)
    if not ta.variables() and not tb.variables():
        return wrap(conc(ca, cb), T.mk_const(int(conc(int(ca), int(cb)))))
    return wrap(conc(ca, cb), bitwise_term(sym, ta, tb, int(ca), int(cb)))


def _cmp(op: str, a: Any, b: Any) -> Concolic | bool:
    if type(a) is SymNum:
        tb = type(b)
        if tb is float and _isfinite(b):  # the usual ``x <= 0.5``
            return SymBool(bool(_CMP_CONC[op](a.c, b)), T.mk_cmp_float(op, a.t, b))
        if tb is int:  # ``i < self.width``
            return SymBool(bool(_CMP_CONC[op](a.c, b)), T.mk_cmp_int(op, a.t, b))
        if tb is SymNum:
            return SymBool(bool(_CMP_CONC[op](a.c, b.c)), T.mk_cmp(op, a.t, b.t))
    sa, sb = _split(a), _split(b)
    if sa is None or sb is None:
        if op == "eq":
            return False
        if op == "ne":
            return True
        return _NOT_HANDLED
    conc = _CMP_CONC[op](sa[0], sb[0])
    return wrap(bool(conc), T.mk_cmp(op, sa[1], sb[1]))


_cmp_int = T.mk_cmp_int
_arith_int = T.mk_arith_int
#: their memos, read in place by the operators of a proxy with a Python int (a call fewer for
#: each of the hundreds of comparisons and sums a run of grid code makes)
_CMP_INT_SEEN = T.CMP_INT_MEMO
_ARITH_INT_SEEN = T.ARITH_INT_MEMO

_CMP_CONC = {"lt": operator.lt, "le": operator.le, "gt": operator.gt, "ge": operator.ge,
             "eq": operator.eq, "ne": operator.ne}


def _trunc_term(t: T.Term) -> T.Term:
    if t.sort == T.INT:
        return t
    zero = T.mk_const(0.0)
    return T.mk_ite(T.mk_cmp("ge", t, zero), T.mk_floor(t), T.mk_neg(T.mk_floor(T.mk_neg(t))))


#: what a variable's proxy becomes once pinned (:class:`~.pinned.PinnedNum` registers itself)
PINNED: list[type[SymNum]] = []


def _pin(x: SymNum, t: T.Term, value: Any) -> None:
    """Record the multi-way decision "the integer ``t`` is ``value``" (``x``'s term, or one of
    it): later code sees a plain value; the explorer visits every other value ``t`` can take.
    A variable's proxy pinned on a run that asks for it becomes a ``PINNED`` one."""
    run = tracer._CURRENT  # (:func:`.tracer.pin`, without its call)
    if run is not None and run.pin(t, int(value)) and t is x.t and PINNED:
        x.__class__ = PINNED[0]


def _no_numpy_protocol(*_args: Any) -> Any:
    raise RuntimeError("symseed.engine.numpy_support was not imported (import symseed.engine)")


#: numpy's override protocols for proxies: :mod:`symseed.engine.numpy_support` (above this module,
#: which it imports) installs its handlers here with :func:`register_numpy_protocol` when it is
#: imported, and ``symseed.engine`` imports it, so the dependency runs one way.
_NUMPY_PROTOCOL: dict[str, Callable[..., Any]] = {"ufunc": _no_numpy_protocol,
                                                  "function": _no_numpy_protocol}


def register_numpy_protocol(ufunc: Callable[[Any, str, tuple[Any, ...], dict[str, Any]], Any],
                            function: Callable[[Any, tuple[Any, ...], dict[str, Any]], Any]) -> None:
    """Install the handlers of ``__array_ufunc__`` and ``__array_function__`` for proxies."""
    _NUMPY_PROTOCOL["ufunc"] = ufunc
    _NUMPY_PROTOCOL["function"] = function


class _Concolic:
    """What both kinds of proxy share: numpy's override protocols and plain formatting."""

    __slots__ = ("c", "t")
    __array_priority__ = 1000
    c: Any
    t: T.Term

    def __array_ufunc__(self, ufunc: np.ufunc, method: str, *inputs: Any, **kwargs: Any) -> Any:
        return _NUMPY_PROTOCOL["ufunc"](ufunc, method, inputs, kwargs)

    def __array_function__(self, func: Callable[..., Any], types: Collection[type],
                           args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        return _NUMPY_PROTOCOL["function"](func, args, kwargs)

    def _plain_for_text(self) -> Any:
        """The value that text of this proxy shows: an integer or boolean is decided (pinned)
        first, so the text is sound; the text of a symbolic real would silently fix it."""
        raise NotImplementedError

    def __format__(self, spec: str) -> str:
        return format(self._plain_for_text(), spec)

    def __str__(self) -> str:
        return str(self._plain_for_text())

    def __repr__(self) -> str:
        return repr(self._plain_for_text())

    def debug_repr(self) -> str:
        return f"{type(self).__name__}({self.c!r}, {T.to_infix(self.t)})"

    def item(self) -> Self:
        return self


class SymNum(_Concolic):
    """A real or integer concolic value."""

    __slots__ = ()

    def __init__(self, c: Any, t: T.Term) -> None:
        self.c = c
        self.t = t

    # arithmetic (with a Python int, as :func:`_arith` does, without its calls: grid code's
    # ``top + i``) ---------------------------------------------------------------------------
    def __add__(self, o: Any) -> Concolic:
        if type(o) is int and type(self.c) in _WIDE:
            t = _ARITH_INT_SEEN.get(("add", self.t.id, o, False))
            return SymNum(self.c + o, _arith_int("add", self.t, o, False) if t is None else t)
        return _arith(self, o, operator.add, T.mk_add)

    def __radd__(self, o: Any) -> Concolic:
        if type(o) is int and type(self.c) in _WIDE:
            t = _ARITH_INT_SEEN.get(("add", self.t.id, o, True))
            return SymNum(o + self.c, _arith_int("add", self.t, o, True) if t is None else t)
        return _arith(o, self, operator.add, T.mk_add)

    def __sub__(self, o: Any) -> Concolic:
        if type(o) is int and type(self.c) in _WIDE:
            t = _ARITH_INT_SEEN.get(("sub", self.t.id, o, False))
            return SymNum(self.c - o, _arith_int("sub", self.t, o, False) if t is None else t)
        return _arith(self, o, operator.sub, T.mk_sub)

    def __rsub__(self, o: Any) -> Concolic:
        if type(o) is int and type(self.c) in _WIDE:
            t = _ARITH_INT_SEEN.get(("sub", self.t.id, o, True))
            return SymNum(o - self.c, _arith_int("sub", self.t, o, True) if t is None else t)
        return _arith(o, self, operator.sub, T.mk_sub)

    def __mul__(self, o: Any) -> Concolic:
        if type(o) is int and type(self.c) in _WIDE:
            t = _ARITH_INT_SEEN.get(("mul", self.t.id, o, False))
            return SymNum(self.c * o, _arith_int("mul", self.t, o, False) if t is None else t)
        return _arith(self, o, operator.mul, T.mk_mul)

    def __rmul__(self, o: Any) -> Concolic:
        if type(o) is int and type(self.c) in _WIDE:
            t = _ARITH_INT_SEEN.get(("mul", self.t.id, o, True))
            return SymNum(o * self.c, _arith_int("mul", self.t, o, True) if t is None else t)
        return _arith(o, self, operator.mul, T.mk_mul)

    def __truediv__(self, o: Any) -> Concolic: return _truediv(self, o)
    def __rtruediv__(self, o: Any) -> Concolic: return _truediv(o, self)
    def __floordiv__(self, o: Any) -> Concolic: return _floordiv(self, o)
    def __rfloordiv__(self, o: Any) -> Concolic: return _floordiv(o, self)
    def __mod__(self, o: Any) -> Concolic: return _mod(self, o)
    def __rmod__(self, o: Any) -> Concolic: return _mod(o, self)
    def __divmod__(self, o: Any) -> tuple[Concolic, Concolic]: return (_floordiv(self, o), _mod(self, o))
    def __rdivmod__(self, o: Any) -> tuple[Concolic, Concolic]: return (_floordiv(o, self), _mod(o, self))

    def __pow__(self, o: Any, m: None = None) -> Concolic:
        if m is not None:
            raise unsupported("three-argument pow()")
        return _pow(self, o)

    def __rpow__(self, o: Any) -> Concolic: return _pow(o, self)

    # bitwise operators on integers (grid code): shifts and masks by constants, exactly
    def __and__(self, o: Any) -> Concolic: return _bitwise(self, o, "&", operator.and_)
    def __rand__(self, o: Any) -> Concolic: return _bitwise(o, self, "&", operator.and_)
    def __or__(self, o: Any) -> Concolic: return _bitwise(self, o, "|", operator.or_)
    def __ror__(self, o: Any) -> Concolic: return _bitwise(o, self, "|", operator.or_)
    def __xor__(self, o: Any) -> Concolic: return _bitwise(self, o, "^", operator.xor)
    def __rxor__(self, o: Any) -> Concolic: return _bitwise(o, self, "^", operator.xor)
    def __lshift__(self, o: Any) -> Concolic: return _bitwise(self, o, "<<", operator.lshift)
    def __rlshift__(self, o: Any) -> Concolic: return _bitwise(o, self, "<<", operator.lshift)
    def __rshift__(self, o: Any) -> Concolic: return _bitwise(self, o, ">>", operator.rshift)
    def __rrshift__(self, o: Any) -> Concolic: return _bitwise(o, self, ">>", operator.rshift)

    def __invert__(self) -> Concolic:
        if self.t.sort != T.INT:
            raise TypeError(f"bad operand type for unary ~: '{type(self.c).__name__}'")
        return wrap(~self.c, T.mk_sub(T.mk_neg(self.t), T.mk_const(1)))

    def __neg__(self) -> Concolic: return wrap(-self.c, T.mk_neg(self.t))
    def __pos__(self) -> Self: return self

    def __abs__(self) -> Concolic:
        # abs is piecewise: a decision, like every other piecewise function
        if branch(T.mk_cmp("lt", self.t, T.mk_const(0)), bool(self.c < 0)):
            return wrap(abs(self.c), T.mk_neg(self.t))
        return wrap(abs(self.c), self.t)

    # comparisons (with a Python int, as :func:`_cmp` does, without its calls: grid code's
    # ``0 <= i < self.width`` on every cell) --------------------------------------------------
    def __lt__(self, o: Any) -> Concolic | bool:
        if type(o) is int:
            t = _CMP_INT_SEEN.get(("lt", self.t.id, o))
            return SymBool(bool(self.c < o), _cmp_int("lt", self.t, o) if t is None else t)
        return _cmp("lt", self, o)

    def __le__(self, o: Any) -> Concolic | bool:
        if type(o) is int:
            t = _CMP_INT_SEEN.get(("le", self.t.id, o))
            return SymBool(bool(self.c <= o), _cmp_int("le", self.t, o) if t is None else t)
        return _cmp("le", self, o)

    def __gt__(self, o: Any) -> Concolic | bool:
        if type(o) is int:
            t = _CMP_INT_SEEN.get(("gt", self.t.id, o))
            return SymBool(bool(self.c > o), _cmp_int("gt", self.t, o) if t is None else t)
        return _cmp("gt", self, o)

    def __ge__(self, o: Any) -> Concolic | bool:
        if type(o) is int:
            t = _CMP_INT_SEEN.get(("ge", self.t.id, o))
            return SymBool(bool(self.c >= o), _cmp_int("ge", self.t, o) if t is None else t)
        return _cmp("ge", self, o)

    def __eq__(self, o: Any) -> Concolic | bool: return _cmp("eq", self, o)  # type: ignore[override]  # symbolic, as numpy's
    def __ne__(self, o: Any) -> Concolic | bool: return _cmp("ne", self, o)  # type: ignore[override]  # symbolic, as numpy's

    # the hooks where Python wants a plain value --------------------------------------------
    def __bool__(self) -> bool:
        return branch(T.mk_cmp("ne", self.t, T.mk_const(0)), bool(self.c != 0))

    def __index__(self) -> int:
        if self.t.sort != T.INT:
            raise TypeError(f"'{type(self.c).__name__}' object cannot be interpreted as an integer")
        c = int(self.c)
        _pin(self, self.t, c)
        return c

    def __int__(self) -> int:
        c = int(self.c)
        _pin(self, _trunc_term(self.t), c)
        return c

    def _plain(self) -> int | float | None:
        """The plain value where one can stand for the proxy: its value when no variable is
        in it, an integer's value pinned (a decision that it equals it); else None."""
        if not self.t.variables():
            value: int | float = self.c
            return value
        if self.t.sort == T.INT:
            c = int(self.c)
            _pin(self, self.t, c)
            return c
        return None

    def __float__(self) -> float:
        c = self._plain()
        if c is not None:
            return float(c)
        raise unsupported(
            "conversion of a symbolic real to a plain float (by a function symseed does not model, "
            "or a store into a float array) would silently drop its symbolic value (float(), "
            "np.float64(), np.float32() and math.isfinite are modelled: "
            "symseed.engine.libimpl)"
        )

    def __complex__(self) -> complex:
        raise unsupported("conversion of a symbolic value to complex")

    def __hash__(self) -> int:
        c = self._plain()
        if c is not None:
            return hash(c)
        raise unsupported("hashing a symbolic real (used as a dict key or set member)")

    def __round__(self, ndigits: int | None = None) -> Concolic:
        if ndigits is not None:
            raise unsupported("round() with ndigits on a symbolic value")
        if self.t.sort == T.INT:
            return self
        t = self.t
        half = T.mk_const(0.5)
        fl = T.mk_floor(t)
        frac = T.mk_sub(t, T.mk_to_real(fl))
        even = T.mk_cmp("eq", T.mk_mod(fl, T.mk_const(2)), T.mk_const(0))
        tie = T.mk_ite(even, fl, T.mk_add(fl, T.mk_const(1)))
        rt = T.mk_ite(T.mk_cmp("eq", frac, half), tie, T.mk_floor(T.mk_add(t, half)))
        return wrap(round(self.c), rt)

    def __trunc__(self) -> Concolic:
        return wrap(math.trunc(self.c), _trunc_term(self.t))

    def __floor__(self) -> Concolic:
        return wrap(math.floor(self.c), T.mk_floor(self.t))

    def __ceil__(self) -> Concolic:
        return wrap(math.ceil(self.c), T.mk_neg(T.mk_floor(T.mk_neg(self.t))))

    def _plain_for_text(self) -> Any:
        if not self.t.variables():
            return self.c
        if self.t.sort == T.INT:
            c = int(self.c)
            _pin(self, self.t, c)
            return c
        raise unsupported("str(), repr() or format() of a symbolic real: the text would silently "
                          "fix its value")

    # methods numpy's object loops call on elements of object arrays (np.cos(arr) -> x.cos())
    def cos(self) -> float | Concolic: return fn_op("cos", self, math.cos)
    def sin(self) -> float | Concolic: return fn_op("sin", self, math.sin)
    def tan(self) -> float | Concolic: return fn_op("tan", self, math.tan)
    def exp(self) -> float | Concolic: return fn_op("exp", self, math.exp)
    def log(self) -> float | Concolic: return fn_op("log", self, np.log, domain=("gt", "log of a non-positive value"))
    def arctan(self) -> float | Concolic: return fn_op("atan", self, math.atan)
    def tanh(self) -> float | Concolic: return fn_op("tanh", self, math.tanh)
    def sqrt(self) -> float | Concolic: return sqrt_op(self, conc_fn=np.sqrt, domain_error=None)

    @property
    def real(self) -> SymNum:
        return self

    @property
    def imag(self) -> float:
        return 0.0


class SymBool(_Concolic):
    """A boolean concolic value (a comparison's result)."""

    __slots__ = ()

    def __init__(self, c: bool, t: T.Term) -> None:
        self.c = c
        self.t = t

    def __bool__(self) -> bool:
        run = tracer._CURRENT  # (:func:`.tracer.branch`, without its call)
        if run is None:
            return bool(self.c)
        t, c = self.t, bool(self.c)
        vs = t._vars  # (:meth:`.tracer.Run.branch`'s usual cases without its call)
        if vs:
            fixed = run.fixed
            if fixed and vs <= fixed:  # (decided by a pin: no decision of its own)
                return c
            if len(run.decisions) < run.max_depth:
                run.decisions.append((t, c))
                return c
        return run.branch(t, c)

    def _num(self) -> SymNum:
        return SymNum(int(self.c), T.mk_ite(self.t, T.mk_const(1), T.mk_const(0)))

    def __and__(self, o: object) -> Concolic:
        so = _split(o)
        if so is None or so[1].sort != T.BOOL:
            return NotImplemented if so is None else self._num() & o
        return wrap(bool(self.c) and bool(so[0]), T.mk_and(self.t, so[1]))

    __rand__ = __and__

    def __or__(self, o: object) -> Concolic:
        so = _split(o)
        if so is None or so[1].sort != T.BOOL:
            return NotImplemented if so is None else self._num() | o
        return wrap(bool(self.c) or bool(so[0]), T.mk_or(self.t, so[1]))

    __ror__ = __or__

    def __xor__(self, o: object) -> Concolic:
        so = _split(o)
        if so is None or so[1].sort != T.BOOL:
            return NotImplemented
        return wrap(bool(self.c) != bool(so[0]), T.mk_bool_eq(self.t, so[1], negate=True))

    __rxor__ = __xor__

    def __invert__(self) -> Concolic:
        return wrap(not self.c, T.mk_not(self.t))

    def __eq__(self, o: object) -> Concolic | bool:  # type: ignore[override]  # symbolic, as numpy's
        so = _split(o)
        if so is None:
            return False
        if so[1].sort == T.BOOL:
            return wrap(bool(self.c) == bool(so[0]), T.mk_bool_eq(self.t, so[1]))
        return self._num() == o

    def __ne__(self, o: object) -> Concolic | bool:  # type: ignore[override]  # symbolic, as numpy's
        so = _split(o)
        if so is None:
            return True
        if so[1].sort == T.BOOL:
            return wrap(bool(self.c) != bool(so[0]), T.mk_bool_eq(self.t, so[1], negate=True))
        return self._num() != o

    def __hash__(self) -> int:
        return hash(bool(self))

    def __index__(self) -> int:
        return int(bool(self))

    def __int__(self) -> int:
        return int(bool(self))

    def __float__(self) -> float:
        return float(bool(self))

    # bools used as numbers
    def __add__(self, o: object) -> Concolic: return self._num() + o
    def __radd__(self, o: object) -> Concolic: return o + self._num()
    def __sub__(self, o: object) -> Concolic: return self._num() - o
    def __rsub__(self, o: object) -> Concolic: return o - self._num()
    def __mul__(self, o: object) -> Concolic: return self._num() * o
    def __rmul__(self, o: object) -> Concolic: return o * self._num()
    def __neg__(self) -> Concolic: return -self._num()
    def __lt__(self, o: object) -> Concolic | bool: return self._num() < o
    def __le__(self, o: object) -> Concolic | bool: return self._num() <= o
    def __gt__(self, o: object) -> Concolic | bool: return self._num() > o
    def __ge__(self, o: object) -> Concolic | bool: return self._num() >= o

    def _plain_for_text(self) -> Any:
        return bool(self)


# --------------------------------------------------------------------------- functions

_DOMAIN = {"gt": "gt", "ge": "ge"}


def fn_op(name: str, x: Any, conc_fn: Callable[[Any], _R], domain: tuple[str, str] | None = None,
          raise_domain: type[BaseException] | None = None) -> _R | Concolic:
    """Apply the unary function ``name`` (term) / ``conc_fn`` (concrete) to ``x``."""
    sx = _split(x)
    if sx is None:
        return conc_fn(x)
    c, t = sx
    if domain is not None:
        op, msg = domain
        ok = (c > 0) if op == "gt" else (c >= 0)
        if not branch(T.mk_cmp(op, t, T.mk_const(0)), bool(ok)):
            if raise_domain is not None:
                raise raise_domain("math domain error")
            raise unsupported(f"{msg} (numpy would return nan)")
    return wrap(conc_fn(c), T.mk_fn(name, t))


def sqrt_op(x: Any, conc_fn: Callable[[Any], _R], domain_error: type[BaseException] | None
            ) -> _R | Concolic:
    return fn_op("sqrt", x, conc_fn, domain=("ge", "sqrt of a negative value"),
                 raise_domain=domain_error)


def const_proxy(x: Any) -> Any:
    """A plain number as a proxy with a constant term, for use inside object arrays (numpy's
    object loops call methods such as ``x.cos()`` on every element)."""
    if isinstance(x, (SymNum, SymBool)) or not isinstance(x, _NUMERIC) or isinstance(x, _BOOLS):
        return x
    return SymNum(x, T.mk_const(x))


def make_var(name: str, sort: str, value: Any) -> Any:
    """A fresh symbolic input variable with concrete value ``value``."""
    t = T.mk_var(name, sort)
    if sort == T.INT:
        return SymNum(int(value), t)
    return SymNum(float(value), t)
