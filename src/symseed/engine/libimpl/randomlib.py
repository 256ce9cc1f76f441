"""Random draws inside a step function become inputs.

Every draw a step makes (``env.np_random.random()``, ``.uniform()``, ``.integers()``,
``.choice()``, and the module-level ``random.random()``, ``uniform``, ``randint``, ``choice``)
is a fresh symbolic variable over the draw's support, named after its order on the run and its
call site: ``draw0_random_frozen_lake_L326`` is the first draw of a run, made by ``random()`` at
line 326 of ``frozen_lake.py``. A path's condition then constrains the draws; its witness gives
them values, and replaying the witness feeds the same values back (symbolically or plainly).

The values a run's draws take come from the active :class:`DrawSource` (set by the explorer
around every run, plain replays included); a draw the point gives no value for takes the middle
of its support.
"""

from __future__ import annotations

import math
import os
import random as _random
from collections.abc import Sequence
from math import isfinite as _isfinite  # unpatched: an analysis patches math.* with its models
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.engine import tracer
from symseed.engine.proxy import SymNum, is_symbolic
from symseed.engine.spec import Var, VarType
from symseed.engine.tracer import unsupported

#: the largest float below 1.0: ``random()`` draws from [0, 1)
BELOW_ONE = math.nextafter(1.0, 0.0)
#: numpy's float64 type itself (an analysis patches ``np.float64`` with its model)
_FLOAT64 = np.float64


class DrawSource:
    """The values of one run's draws: ``values`` (by name), the draw variables met so far
    (``registry``, shared by the runs of one exploration), and the draws of this run, in order."""

    def __init__(self, values: dict[str, Any], symbolic: bool, registry: dict[str, Var]) -> None:
        self.values = values
        self.symbolic = symbolic
        self.registry = registry
        self.used: list[str] = []

    def draw(self, method: str, kind: VarType, low: Any, high: Any,
             at: tuple[str | None, int | None] | None = None) -> Any:
        """The run's next draw, named by its method and call site (``at``: the file and line
        of the call; None: the innermost frame outside the engine)."""
        fn, line = tracer.user_location()[:2] if at is None else at
        name = f"draw{len(self.used)}_{method}_{_stem(fn)}_L{line}"
        known = self.registry.get(name)
        if known is None:
            self.registry[name] = Var(name, kind, low, high)
        elif (known.type, known.low, known.high) != (kind, low, high):
            raise unsupported(f"the random draw {method}() whose support changes from path to "
                              f"path ([{known.low}, {known.high}], then [{low}, {high}])")
        value = self.values.get(name)
        if value is None:
            value = (int(low) + int(high)) // 2 if kind == "int" else 0.5 * (low + high)
        value = int(value) if kind == "int" else float(value)
        self.values[name] = value
        self.used.append(name)
        if not self.symbolic:
            return value
        return SymNum(value, T.mk_var(name, T.INT if kind == "int" else T.REAL))


_STEMS: dict[str | None, str] = {}


def _stem(fn: str | None) -> str:
    """The file name of a draw's call site as it appears in the draw's name."""
    got = _STEMS.get(fn)
    if got is None:
        stem = os.path.splitext(os.path.basename(fn or "unknown"))[0]
        got = _STEMS[fn] = "".join(ch if ch.isalnum() else "_" for ch in stem)
    return got


_SOURCE: DrawSource | None = None


def activate(source: DrawSource | None) -> DrawSource | None:
    """Make ``source`` the draws' source; returns the previous one."""
    global _SOURCE
    prev = _SOURCE
    _SOURCE = source
    return prev


def current() -> DrawSource | None:
    return _SOURCE


def _source(what: str) -> DrawSource:
    if _SOURCE is None:
        raise unsupported(f"{what} outside an analysed run")
    return _SOURCE


def _plain_bound(x: Any, what: str) -> Any:
    if is_symbolic(x):
        raise unsupported(f"a random draw ({what}) whose support depends on symbolic values")
    if isinstance(x, np.ndarray) and x.ndim == 0:
        x = x[()]
    if isinstance(x, np.generic):
        x = x.item()
    return x


def draw_real(method: str, low: float, high: float) -> Any:
    """A real draw over [low, high] (closed: give the largest float below an open end)."""
    low, high = float(_plain_bound(low, method)), float(_plain_bound(high, method))
    if not (_isfinite(low) and _isfinite(high)):
        raise unsupported(f"a random draw ({method}) over the non-finite range [{low}, {high}]")
    if low == high:
        return low
    if low > high:
        low, high = high, low
    return _source(f"{method}()").draw(method, "real", low, high)


def draw_int(method: str, low: int, high: int) -> Any:
    """An integer draw over [low, high] (closed)."""
    low, high = int(_plain_bound(low, method)), int(_plain_bound(high, method))
    if low > high:
        raise ValueError(f"{method}: empty range [{low}, {high}]")
    if low == high:
        return low
    return _source(f"{method}()").draw(method, "int", low, high)


def draw_index(method: str, n: int, p: Sequence[float] | None = None) -> int:
    """A categorical draw of an index below ``n`` (only where ``p`` is positive): an integer
    draw over the support, decided value by value (later code sees a plain index)."""
    if p is None:
        support = list(range(n))
    else:
        probs = [float(_plain_bound(q, method)) for q in np.asarray(p, dtype=object).ravel()]
        if len(probs) != n:
            raise ValueError(f"{method}: a and p must have the same size")
        support = [i for i, q in enumerate(probs) if q > 0]
    if not support:
        raise ValueError(f"{method}: no value with positive probability")
    k = draw_int(method, 0, len(support) - 1)
    if is_symbolic(k):
        tracer.pin(k.t, int(k.c))
        k = int(k.c)
    chosen: int = support[k]
    return chosen


def _no_size(method: str, size: Any) -> None:
    if size is not None:
        raise unsupported(f"a random draw {method}(size={size!r}) of several values at once")


class SymbolicGenerator:
    """Stands in for ``env.np_random`` (a ``numpy.random.Generator``) during analysis."""

    def __init__(self, owner: str) -> None:
        self._owner = owner

    def random(self, size: Any = None, dtype: Any = np.float64, out: Any = None) -> Any:
        if size is None and out is None and dtype is _FLOAT64:  # (draw_real's, in short)
            return _source("random()").draw("random", "real", 0.0, BELOW_ONE)
        _no_size("random", size if out is None else out)
        if np.dtype(dtype) != np.float64:
            raise unsupported(f"np_random.random(dtype={np.dtype(dtype).name})")
        return draw_real("random", 0.0, BELOW_ONE)

    def uniform(self, low: Any = 0.0, high: Any = 1.0, size: Any = None) -> Any:
        _no_size("uniform", size)
        lo, hi = float(_plain_bound(low, "uniform")), float(_plain_bound(high, "uniform"))
        if lo < hi:
            hi = math.nextafter(hi, lo)  # numpy draws from [low, high)
        return draw_real("uniform", lo, hi)

    def integers(self, low: Any, high: Any = None, size: Any = None, dtype: Any = np.int64,
                 endpoint: bool = False) -> Any:
        _no_size("integers", size)
        if high is None:
            low, high = 0, low
        lo, hi = int(_plain_bound(low, "integers")), int(_plain_bound(high, "integers"))
        if not endpoint:
            hi -= 1
        r = draw_int("integers", lo, hi)
        return r if is_symbolic(r) else np.dtype(dtype).type(r)

    def choice(self, a: Any, size: Any = None, replace: bool = True, p: Any = None,
               axis: int = 0, shuffle: bool = True) -> Any:
        _no_size("choice", size)
        a = _plain_bound(a, "choice")
        if isinstance(a, (int, np.integer)):
            return np.int64(draw_index("choice", int(a), p))
        arr = np.asarray(a)
        if arr.ndim == 0:
            raise ValueError("a must be a sequence or an integer, not a scalar")
        i = draw_index("choice", len(arr), p)
        return arr[i]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):  # introspection (copy, pickle, pytest), not a draw
            raise AttributeError(name)
        raise unsupported(f"{self._owner}'s step calls np_random.{name}(), which symseed does not "
                          "model as an input (random, uniform, integers and choice are modelled)")

    def __deepcopy__(self, memo: dict[int, Any]) -> SymbolicGenerator:
        return self


# --------------------------------------------------------------------------- module random

_ORIG = {n: getattr(_random, n) for n in ("random", "uniform", "randint", "choice")}


def _active() -> bool:
    return _SOURCE is not None


def py_random() -> Any:
    if not _active():
        return _ORIG["random"]()
    return draw_real("random", 0.0, BELOW_ONE)


def py_uniform(a: Any, b: Any) -> Any:
    if not _active():
        return _ORIG["uniform"](a, b)
    return draw_real("uniform", a, b)


def py_randint(a: Any, b: Any) -> Any:
    if not _active():
        return _ORIG["randint"](a, b)
    return draw_int("randint", a, b)


def py_choice(seq: Any) -> Any:
    if not _active():
        return _ORIG["choice"](seq)
    return seq[draw_index("choice", len(seq))]


#: (owner, attribute, replacement, original) for :func:`symseed.engine.libimpl.patched`
PATCHES = [(_random, "random", py_random, _ORIG["random"]),
           (_random, "uniform", py_uniform, _ORIG["uniform"]),
           (_random, "randint", py_randint, _ORIG["randint"]),
           (_random, "choice", py_choice, _ORIG["choice"])]
