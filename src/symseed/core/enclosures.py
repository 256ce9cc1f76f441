"""Rigorous interval enclosures of the term operations, vectorised over many boxes at once.

Every function takes and returns float64 arrays of lower and upper ends. The result encloses
both the exact real result of the operation on any values inside the argument intervals and the
value a float64 (or, for ``float32``/``float16`` nodes, narrower) run of the program computes:
ends are floats, so an interval that holds the exact result also holds its rounding to nearest.
Ends are rounded outward: sums and differences exactly (TwoSum tells when the float sum is
exact), products and quotients by one ulp (``np.nextafter``), library functions (``cos``,
``exp``, ...) by four ulps of the result, which covers the error of the math libraries numpy and
Python use (at most a few ulps; float32 ``cos`` of numpy's SIMD code 1.5 ulps).

NaN: an operation that may yield NaN (``0 * inf``, ``inf - inf``, a division by an interval
that holds 0, ``log`` or ``sqrt`` outside the domain, ``cos(inf)``) gives the whole line
``[-inf, inf]``; no comparison is ever refuted on it, so a float64 run that meets NaN (where
every comparison is false) is never excluded. Operations without an enclosure here give the
whole line too: sound, only weaker.

Which function is which op's enclosure (``enclosure``) and rounding (``rounders``) is said in the
op table, :mod:`symseed.core.ops`; its backward contraction (``backward``) is its rule of
:mod:`symseed.core.backward` over :data:`VECTOR`, the primitives of this module.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from symseed.core.backward import Algebra

Arr = np.ndarray
INF = math.inf
_TWO_PI = 2 * math.pi  # float64 nearest 2*pi; the tests of extremum points below allow slack


def down(x: Arr) -> Arr:
    out: Arr = np.nextafter(x, -INF)
    return out


def up(x: Arr) -> Arr:
    out: Arr = np.nextafter(x, INF)
    return out


def _fix_nan(lo: Arr, hi: Arr) -> tuple[Arr, Arr]:
    bad = np.isnan(lo) | np.isnan(hi)
    if bad.any():
        lo = np.where(bad, -INF, lo)
        hi = np.where(bad, INF, hi)
    return lo, hi


def sum_down(a: Arr, b: Arr) -> Arr:
    """The largest float <= a + b (exact real sum): the float sum, one ulp lower when TwoSum
    says it was rounded up (or overflowed)."""
    s = a + b
    bb = s - a
    err = (a - (s - bb)) + (b - bb)
    return np.where(err >= 0, s, down(s))


def sum_up(a: Arr, b: Arr) -> Arr:
    s = a + b
    bb = s - a
    err = (a - (s - bb)) + (b - bb)
    return np.where(err <= 0, s, up(s))


def i_add(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr]:
    return _fix_nan(sum_down(al, bl), sum_up(ah, bh))


def i_sub(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr]:
    return _fix_nan(sum_down(al, -bh), sum_up(ah, -bl))


def i_neg(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    return -ah, -al


def i_mul(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr]:
    p1, p2, p3, p4 = al * bl, al * bh, ah * bl, ah * bh
    lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))  # NaN (0 * inf) propagates
    hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
    return _fix_nan(down(lo), up(hi))


def i_div(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr]:
    zero = (bl <= 0) & (bh >= 0)
    q1, q2, q3, q4 = al / bl, al / bh, ah / bl, ah / bh
    lo = np.minimum(np.minimum(q1, q2), np.minimum(q3, q4))
    hi = np.maximum(np.maximum(q1, q2), np.maximum(q3, q4))
    lo, hi = _fix_nan(down(lo), up(hi))
    return np.where(zero, -INF, lo), np.where(zero, INF, hi)


def i_pow(al: Arr, ah: Arr, n: int) -> tuple[Arr, Arr]:
    pl, ph = al ** n, ah ** n
    if n % 2 == 1:
        lo, hi = pl, ph
    else:
        lo = np.where(al >= 0, pl, np.where(ah <= 0, ph, 0.0))
        hi = np.maximum(pl, ph)
    return _fix_nan(down(down(lo)), up(up(hi)))


def _widen_fn(lo: Arr, hi: Arr, k: int = 4) -> tuple[Arr, Arr]:
    """Outward by k ulps of the result: library functions are not correctly rounded."""
    return lo - k * np.spacing(np.abs(lo)), hi + k * np.spacing(np.abs(hi))


def _periodic(al: Arr, ah: Arr, f: Callable[[Arr], Arr], peak: float) -> tuple[Arr, Arr]:
    """cos (peak 0) or sin (peak pi/2): 1 at peak + 2k*pi, -1 at peak + pi + 2k*pi."""
    fl, fh = f(al), f(ah)
    lo, hi = _widen_fn(np.minimum(fl, fh), np.maximum(fl, fh))
    slack = 1e-9 * (1.0 + np.abs(al) + np.abs(ah))  # errors of the extremum tests: generous
    k = np.ceil((al - peak - slack) / _TWO_PI)
    has_max = k * _TWO_PI + peak <= ah + slack
    k = np.ceil((al - peak - math.pi - slack) / _TWO_PI)
    has_min = k * _TWO_PI + peak + math.pi <= ah + slack
    lo = np.where(has_min, -1.0, np.maximum(lo, -1.0))
    hi = np.where(has_max, 1.0, np.minimum(hi, 1.0))
    wide = ~(ah - al < 6.0)  # over a period (or inf, nan): the whole range
    lo, hi = np.where(wide, -1.0, lo), np.where(wide, 1.0, hi)
    finite = np.isfinite(al) & np.isfinite(ah)  # cos(inf) is NaN
    return np.where(finite, lo, -INF), np.where(finite, hi, INF)


def i_cos(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    return _periodic(al, ah, np.cos, 0.0)


def i_sin(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    return _periodic(al, ah, np.sin, math.pi / 2)


def _monotone(f: Callable[[Arr], Arr]) -> Callable[[Arr, Arr], tuple[Arr, Arr]]:
    def enc(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
        return _fix_nan(*_widen_fn(f(al), f(ah)))
    return enc


def i_exp(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    lo, hi = _monotone(np.exp)(al, ah)
    return np.maximum(lo, 0.0), hi


def i_log(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    lo, hi = _monotone(np.log)(np.maximum(al, 0.0), ah)
    bad = ~(al > 0)
    return np.where(bad, -INF, lo), np.where(bad, INF, hi)


def i_sqrt(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    lo, hi = np.sqrt(np.maximum(al, 0.0)), np.sqrt(np.maximum(ah, 0.0))
    bad = ~(al >= 0)
    return np.where(bad, -INF, np.maximum(down(lo), 0.0)), np.where(bad, INF, up(hi))


def i_tan(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    lo, hi = _monotone(np.tan)(al, ah)
    slack = 1e-9 * (1.0 + np.abs(al) + np.abs(ah))
    k = np.ceil((al - math.pi / 2 - slack) / math.pi)
    pole = (k * math.pi + math.pi / 2 <= ah + slack) | ~np.isfinite(al) | ~np.isfinite(ah)
    return np.where(pole, -INF, lo), np.where(pole, INF, hi)


def i_atan(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    lo, hi = _monotone(np.arctan)(al, ah)
    return np.maximum(lo, -2.0), np.minimum(hi, 2.0)


def i_tanh(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    lo, hi = _monotone(np.tanh)(al, ah)
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)


def i_floor(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
    return np.floor(al), np.floor(ah)


#: integers up to this magnitude are floats exactly; beyond it the integer enclosures give the
#: whole line
_EXACT_INTEGERS = 2.0 ** 53


def _integer_operands(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    """Integer operands' intervals with their ends moved inward to integers (the values are
    integers: sound), and where the integer enclosures apply: every end finite and exact, and
    the divisor's interval without 0 (a // 0 and a % 0 raise: no value to enclose)."""
    al, ah, bl, bh = np.ceil(al), np.floor(ah), np.ceil(bl), np.floor(bh)
    with np.errstate(invalid="ignore"):
        exact = np.all([np.abs(x) <= _EXACT_INTEGERS for x in (al, ah, bl, bh)], axis=0)
    return al, ah, bl, bh, exact & ~((bl <= 0) & (bh >= 0))


def i_idiv(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr]:
    """Python's ``a // b`` on integers (the op's terms are integer-sorted: a real ``//`` is
    ``floor(a / b)``). With ``b`` of one sign, ``a / b`` is monotone in each operand, so its
    extremes are at the box's corners, and so are those of its floor; ``floor_divide`` of
    integer floats below 2**53 is exact."""
    al, ah, bl, bh, ok = _integer_operands(al, ah, bl, bh)
    with np.errstate(all="ignore"):
        q = [np.floor_divide(x, y) for x in (al, ah) for y in (bl, bh)]
    lo, hi = np.minimum.reduce(q), np.maximum.reduce(q)
    return np.where(ok, lo, -INF), np.where(ok, hi, INF)


def i_mod(al: Arr, ah: Arr, bl: Arr, bh: Arr) -> tuple[Arr, Arr]:
    """Python's ``a % b`` on integers (integer-sorted terms, as for :func:`i_idiv`): in
    ``[0, b - 1]`` for ``b > 0`` and ``[b + 1, 0]`` for ``b < 0``; exactly ``[al - b q, ah - b q]``
    where ``b`` is one value and ``a // b`` one quotient ``q`` over the box (``a % b`` grows with
    ``a`` between multiples of ``b``)."""
    al, ah, bl, bh, ok = _integer_operands(al, ah, bl, bh)
    positive = bl > 0
    lo, hi = np.where(positive, 0.0, bl + 1.0), np.where(positive, bh - 1.0, 0.0)
    with np.errstate(all="ignore"):  # (infinite ends: the whole line below)
        ql, qh = np.floor_divide(al, bl), np.floor_divide(ah, bl)
        within = (bl == bh) & (ql == qh)
        lo, hi = np.where(within, al - bl * ql, lo), np.where(within, ah - bl * ql, hi)
    return np.where(ok, lo, -INF), np.where(ok, hi, INF)


def rounder(dtype: type) -> tuple[Callable[..., Any], Callable[..., Any], Callable[..., Any]]:
    def rnd(al: Arr, ah: Arr, widen: bool = False) -> tuple[Arr, Arr]:
        with np.errstate(over="ignore"):
            lo: Arr = al.astype(dtype)  # to nearest: monotone
            hi: Arr = ah.astype(dtype)
        if widen:  # the narrow format's own library function: a few ulps of its own
            for _ in range(4):
                lo, hi = np.nextafter(lo, dtype(-INF)), np.nextafter(hi, dtype(INF))
        return lo.astype(np.float64), hi.astype(np.float64)

    def inward(al: Arr, ah: Arr) -> tuple[Arr, Arr]:
        """The narrowest interval with ends in the format inside [al, ah] (a value of this
        format in [al, ah] stays in it)."""
        with np.errstate(over="ignore"):
            lo: Arr = al.astype(dtype)
            hi: Arr = ah.astype(dtype)
        lo = np.where(lo.astype(np.float64) < al, np.nextafter(lo, dtype(INF)), lo)
        hi = np.where(hi.astype(np.float64) > ah, np.nextafter(hi, dtype(-INF)), hi)
        return lo.astype(np.float64), hi.astype(np.float64)

    def preimage(yl: Arr, yh: Arr) -> tuple[Arr, Arr]:
        """Reals that round into [yl, yh] lie within one ulp of the format outside it."""
        with np.errstate(over="ignore"):
            lo: Arr = yl.astype(dtype)
            hi: Arr = yh.astype(dtype)
        return (np.nextafter(lo, dtype(-INF)).astype(np.float64),
                np.nextafter(hi, dtype(INF)).astype(np.float64))

    return rnd, inward, preimage


# --------------------------------------------------------------------------- backward (HC4)
# The algebra the backward rules (symseed.core.backward) are instantiated over for branch and
# prune: an interval is a (lo, hi) pair of arrays, one end per box.

Pair = tuple[Arr, Arr]


def _binary(f: Callable[[Arr, Arr, Arr, Arr], Pair]) -> Callable[[Pair, Pair], Pair]:
    def g(x: Pair, y: Pair) -> Pair:
        return f(x[0], x[1], y[0], y[1])
    return g


def _meet(x: Pair, y: Pair) -> Pair:
    return np.maximum(x[0], y[0]), np.minimum(x[1], y[1])


def _unround(x: Pair) -> Pair:
    """A float64 result's interval -> one that holds the exact value (one ulp out)."""
    return down(x[0]), up(x[1])


def _zero_in(x: Pair) -> Arr:
    return (x[0] <= 0) & (x[1] >= 0)


def _pick(c: Arr, x: Pair, y: Pair) -> Pair:
    return np.where(c, x[0], y[0]), np.where(c, x[1], y[1])


VECTOR: Algebra[Arr] = Algebra(
    "vector", add=_binary(i_add), sub=_binary(i_sub), mul=_binary(i_mul), div=_binary(i_div),
    neg=lambda x: i_neg(x[0], x[1]), meet=_meet, unround=_unround, zero_in=_zero_in, pick=_pick,
    whole=(np.array(-INF), np.array(INF)), before=down, after=up)
