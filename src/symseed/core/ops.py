"""The table of operations: every form of every operation of the term language, in one entry.

An entry (:class:`Op`) holds what each consumer needs of its operation:

* ``exact``: the value in exact / high-precision scalar arithmetic (Python ints and bools,
  mpmath reals; a witness's delta, :func:`symseed.solvers.evaluate.exact_delta`);
* ``vector``: the float64 value over numpy arrays (numeric search, the seeding filters), and
  ``source``, its spelling in generated numpy code (:class:`symseed.seeding.condition.Condition`
  compiles a path condition to straight-line code; an op without ``source`` is called as
  ``vector``);
* ``interval``: an enclosure of its values over boxes of its arguments (plain floats; use
  :func:`enclose`, which widens every end outward); ``rounded``: its float64 value with a
  rigorous bound on the error (a witness proved to hold without exact arithmetic);
* ``enclosure``: the vectorised enclosure over arrays of boxes (:mod:`symseed.core.enclosures`),
  and ``rule``: the backward (HC4) rule, written once over an interval algebra
  (:mod:`symseed.core.backward`) and instantiated from this entry over arrays of boxes
  (``backward``, the branch and prune of :mod:`symseed.solvers.icp`) and over one box of plain
  floats (``backward_scalar``, :func:`symseed.solvers.intervals.contract`);
* ``image``: the range of a function, what the solvers know of an abstracted result;
* ``infix`` / ``prec`` / ``style``: its spelling in readable text (:func:`symseed.core.terms.to_infix`),
  ``smtlib``: its SMT-LIB head (:func:`symseed.core.terms.to_smtlib` and its inverse
  :func:`symseed.seeding.condition.parse_smtlib`);
* ``z3`` (how z3 encodes it: exactly, by exact axioms on a fresh constant (``sqrt``, on its
  domain; axioms hold for any operands, since they are asserted wherever the node occurs), by its
  error bound (rounding), or abstracted to its ``image``), ``cvc5`` (does cvc5 encode it),
  ``ieee`` (does it have an exact IEEE 754 float64 counterpart, :mod:`symseed.solvers.fp_exact`).

The solver encodings themselves are not in this table: :mod:`symseed.solvers.z3_backend`,
:mod:`symseed.solvers.cvc5_backend` and :mod:`symseed.solvers.fp_exact` each own a dict of
builders keyed by these op names, and ``tests/solvers/test_op_table.py`` checks that each dict's
keys are exactly the ops the table says that backend encodes. Why: a solver encoding is not a
pure function of its operands (z3's ``sqrt`` adds axioms to the translator, ``cos`` pairs with a
``sin`` of the same argument, cvc5 needs its term manager), so it belongs with the translator's
state; and the core layer, imported by the concolic engine in every analysed process, must not
import z3 or cvc5 (50 ms and more, and cvc5 only in the solver child). Adding an op is one entry
here plus one builder per backend that encodes it, and the key-set test names any that is missing.
"""

from __future__ import annotations

import math
import operator
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from fractions import Fraction
from math import (  # unpatched (*)
    atan,
    ceil,
    cos,
    exp,
    floor,
    isfinite,
    isnan,
    log,
    sin,
    sqrt,
    tan,
    tanh,
)
from typing import Any, Literal

import mpmath
import numpy as np

from symseed.core import backward as BW, enclosures as E

# (*) bound at import: while an analysis runs, symseed.engine.libimpl replaces math.cos & co. on
# the math module with symbolic models (slower, though equal on plain floats)

Interval = tuple[float, float]
_INF = math.inf
_FULL: Interval = (-_INF, _INF)

Kind = Literal["arith", "compare", "bool", "fn", "algebraic", "round"]
Style = Literal["binary", "prefix", "call", "pow", "ite", "same"]
Z3Form = Literal["exact", "axioms", "bounded", "abstract"]


@dataclass(frozen=True)
class Image:
    """The range of a function: ``lo < f`` (``lo <= f`` when not ``open_lo``), likewise ``hi``;
    ``None``: unbounded on that side. Ends are exact rationals (solvers assert them as is)."""

    lo: Fraction | None
    hi: Fraction | None
    open_lo: bool = False
    open_hi: bool = False


@dataclass(frozen=True)
class Op:
    """One operation of the term language and all its forms (see the module docstring)."""

    name: str
    arity: int
    kind: Kind
    exact: Callable[..., Any]
    vector: Callable[..., Any]
    smtlib: str
    infix: str
    prec: int
    style: Style
    z3: Z3Form = "exact"
    cvc5: bool = True
    ieee: bool = False
    interval: Callable[..., Interval] | None = None
    source: str | None = None
    image: Image | None = None
    #: binary ops whose right operand needs no parentheses at equal precedence (``a + (b + c)``)
    assoc: bool = False
    #: float formats: (relative error, absolute error, exponent bits, significand bits)
    rounding: tuple[float, float, int, int] | None = None
    #: SMT-LIB text from the operands' texts, where it is not ``(smtlib operands...)``
    smt_text: Callable[[list[str]], str] | None = None
    #: the interval form's ends are exact (no rounding in computing them): not widened
    interval_exact: bool = False
    #: the float64 value on plain Python floats (one point at a time, where numpy's per-call cost
    #: would dominate), and its spelling in generated scalar code (None: called as ``scalar``)
    scalar: Callable[..., Any] | None = None
    scalar_source: str | None = None
    #: vectorised rigorous enclosure over arrays of boxes (:mod:`symseed.core.enclosures`, for
    #: branch and prune): ``(lo, hi)`` arrays per operand (``pow``: then its exponent; rounding:
    #: then whether the operand came from a library function) -> ``(lo, hi)``
    enclosure: Callable[..., tuple[Any, Any]] | None = None
    #: the backward (HC4) rule, written once over an interval algebra (:mod:`symseed.core.backward`)
    rule: BW.Rule | None = None
    #: rounding ops: (round, inward, preimage) over arrays (:func:`symseed.core.enclosures.rounder`)
    rounders: tuple[Callable[..., Any], Callable[..., Any], Callable[..., Any]] | None = None
    #: float64 evaluation with a rigorous running error bound: ``(value, error)`` pairs of the
    #: operands -> the pair of the result, ``|exact - value| <= error`` (ops without it: None)
    rounded: Callable[..., tuple[float, float]] | None = None
    #: comparisons: the comparison that is its negation (``lt`` -> ``ge``) and the one with its
    #: operands swapped (``lt`` -> ``gt``)
    negation: str | None = None
    flipped: str | None = None
    #: ``rule`` instantiated: over arrays of boxes (:data:`symseed.core.enclosures.VECTOR`) and
    #: over one box of plain floats (:data:`SCALAR`); intervals are ``(lo, hi)`` pairs:
    #: ``(result, operands...)`` -> the operands narrowed (comparisons, for the comparison
    #: holding: ``(a, b, both integers)`` -> ``a, b`` narrowed). None: no backward rule.
    backward: BW.Contractor | None = field(default=None, init=False, compare=False, repr=False)
    backward_scalar: BW.Contractor | None = field(default=None, init=False, compare=False,
                                                     repr=False)

    def __post_init__(self) -> None:
        if self.rule is not None:
            object.__setattr__(self, "backward", self.rule(E.VECTOR))
            object.__setattr__(self, "backward_scalar", self.rule(SCALAR))

    @property
    def z3_approximate(self) -> bool:
        """Does z3 see only an over-approximation (a model must be checked, refinement helps)?"""
        return self.z3 in ("bounded", "abstract")


# --------------------------------------------------------------------------- interval forms
#: every end computed in float arithmetic or by libm (within a few ulps) is widened outward by
#: this relative amount plus the least subnormal: sound for the real value of the operation
_REL = 2.0**-48


def _down(x: float) -> float:
    return x - abs(x) * _REL - 5e-324 if isfinite(x) else x


def _up(x: float) -> float:
    return x + abs(x) * _REL + 5e-324 if isfinite(x) else x


def enclose(name: str, *args: Interval) -> Interval:
    """A sound enclosure of ``name`` over the argument boxes ``args`` (``(-inf, inf)`` where the
    op has no interval form, or its evaluation overflows or leaves its domain)."""
    op = OPS[name]
    form = op.interval
    if form is None:
        return _FULL
    try:
        lo, hi = form(*args)
    except (OverflowError, ValueError, ZeroDivisionError):
        return _FULL
    if isnan(lo) or isnan(hi):
        return _FULL
    if op.interval_exact:
        return (float(lo), float(hi))
    return (_down(float(lo)), _up(float(hi)))


def _iv_add(x: Interval, y: Interval) -> Interval:
    return (x[0] + y[0], x[1] + y[1])


def _iv_sub(x: Interval, y: Interval) -> Interval:
    return (x[0] - y[1], x[1] - y[0])


def _corners(ps: list[float]) -> Interval:
    ps = [0.0 if isnan(p) else p for p in ps]  # 0 * inf: the finite side is 0
    return (min(ps), max(ps))


def _iv_mul(x: Interval, y: Interval) -> Interval:
    (a, b), (c, d) = x, y
    return _corners([a * c, a * d, b * c, b * d])


def _iv_div(x: Interval, y: Interval) -> Interval:
    (a, b), (c, d) = x, y
    if c <= 0 <= d:
        return _FULL
    return _corners([a / c, a / d, b / c, b / d])


#: the backward rules' outward widening of every end computed in float arithmetic: generous
_W = 1 + 1e-9


def widen(lo: float, hi: float) -> Interval:
    """``[lo, hi]`` widened outward by a relative 1e-9 and 1e-300 (NaN: the whole line)."""
    if lo != lo or hi != hi:
        return _FULL
    lo = lo * _W if lo < 0 else lo / _W
    hi = hi * _W if hi > 0 else hi / _W
    return (lo - 1e-300, hi + 1e-300)


def _widened(form: Callable[[Interval, Interval], Interval]) -> Callable[[Interval, Interval], Interval]:
    def f(x: Interval, y: Interval) -> Interval:
        lo, hi = form(x, y)
        return widen(lo, hi)
    return f


def _by_finite(form: Callable[[Interval, Interval], Interval]) -> Callable[[Interval, Interval], Interval]:
    """``form`` widened, where the rules use it to invert a product or a quotient by the other
    operand ``y``: a run whose ``y`` overflowed to +-inf says nothing of the operand sought
    (``inf * a`` is inf for any positive ``a``), so an infinite end of ``y`` gives the whole line."""
    def f(x: Interval, y: Interval) -> Interval:
        if math.isinf(y[0]) or math.isinf(y[1]):
            return _FULL
        lo, hi = form(x, y)
        return widen(lo, hi)
    return f


def _unround(x: Interval) -> Interval:
    """A float64 result's interval -> one that holds the exact value it was rounded from: an
    end at +-inf (the run overflowed) holds every real beyond the largest float."""
    top = sys.float_info.max
    return widen(top if x[0] == math.inf else x[0], -top if x[1] == -math.inf else x[1])


def _meet(x: Interval, y: Interval) -> Interval:
    return (x[0] if x[0] > y[0] else y[0], x[1] if x[1] < y[1] else y[1])


#: the algebra of the backward rules over one box of plain floats (``Op.backward_scalar``)
SCALAR: BW.Algebra[float] = BW.Algebra(
    "scalar", add=_widened(_iv_add), sub=_widened(_iv_sub), mul=_by_finite(_iv_mul),
    div=_by_finite(_iv_div), neg=lambda x: (-x[1], -x[0]), meet=_meet,
    unround=lambda x: _unround(x), zero_in=lambda x: x[0] <= 0 <= x[1],
    pick=lambda c, x, y: x if c else y, whole=_FULL, before=lambda e: e, after=lambda e: e)


def _iv_pow(x: Interval, k: Interval) -> Interval:
    a, b = x
    n = round(k[0])  # the exponent is a constant (its box a widened point)
    if n % 2 == 1:
        return (a**n, b**n)
    m = max(abs(a), abs(b)) ** n
    return (0.0 if a <= 0 <= b else min(abs(a), abs(b)) ** n, m)


def _iv_floor(x: Interval) -> Interval:
    return (floor(x[0]) if isfinite(x[0]) else x[0],
            floor(x[1]) if isfinite(x[1]) else x[1])


def _iv_idiv(x: Interval, y: Interval) -> Interval:
    return _iv_floor(_iv_div(x, y))


def _iv_mod(x: Interval, y: Interval) -> Interval:
    c, d = y
    if c > 0:
        return (0.0, d)
    if d < 0:
        return (c, 0.0)
    return _FULL


def _iv_ite(_c: Interval, x: Interval, y: Interval) -> Interval:
    return (min(x[0], y[0]), max(x[1], y[1]))


def _monotone(f: Callable[[float], float]) -> Callable[[Interval], Interval]:
    return lambda x: (f(x[0]), f(x[1]))


def _periodic(f: Callable[[float], float], phase: float) -> Callable[[Interval], Interval]:
    """cos (phase 0) and sin (phase pi/2): +-1 at ``phase + k pi``, monotone in between. An
    extremum that float rounding of ``k pi`` misses lies within an ulp of an end, where ``f``
    is within 1e-30 of it, far inside the widening."""

    def iv(x: Interval) -> Interval:
        lo, hi = x
        if not (isfinite(lo) and isfinite(hi)) or hi - lo >= 2 * math.pi:
            return (-1.0, 1.0)
        vals = [f(lo), f(hi)]
        k = ceil((lo - phase) / math.pi)
        while phase + k * math.pi <= hi:
            vals.append(1.0 if k % 2 == 0 else -1.0)
            k += 1
        return (max(min(vals), -1.0), min(max(vals), 1.0))

    return iv


def _iv_tan(x: Interval) -> Interval:
    lo, hi = x
    if not (isfinite(lo) and isfinite(hi)) or hi - lo >= math.pi:
        return _FULL
    if floor((lo - math.pi / 2) / math.pi) != floor((hi - math.pi / 2) / math.pi):
        return _FULL  # a pole inside (or within rounding of an end)
    return (tan(lo), tan(hi))


def _exp(x: float) -> float:
    return exp(x) if x < 709.0 else _INF


def _iv_log(x: Interval) -> Interval:
    lo, hi = x
    if hi <= 0:
        return _FULL  # outside the domain: the program raises there
    return (log(lo) if lo > 0 else -_INF, log(hi) if isfinite(hi) else _INF)


def _iv_sqrt(x: Interval) -> Interval:
    lo, hi = x
    if hi < 0:
        return _FULL
    return (sqrt(max(lo, 0.0)), sqrt(hi) if isfinite(hi) else _INF)


# --------------------------------------------------------------------------- numeric forms
#: the unit roundoff of float64, and the absolute error a rounding may add in the subnormal range
#: (an underflow: ``1e-200 * 1e-200`` is 0.0)
U = 2.0**-53
TINY = 2.0**-1074
Rounded = tuple[float, float]


def _r_sum(sign: float) -> Callable[[Rounded, Rounded], Rounded]:
    def f(x: Rounded, y: Rounded) -> Rounded:
        r = x[0] + sign * y[0]
        return (r, x[1] + y[1] + abs(r) * U + TINY)
    return f


def _r_mul(x: Rounded, y: Rounded) -> Rounded:
    (a, ea), (b, eb) = x, y
    r = a * b
    return (r, abs(a) * eb + abs(b) * ea + ea * eb + abs(r) * U + TINY)


def _r_pow(x: Rounded, k: Rounded) -> Rounded:
    a, ea = x
    r, e = a, ea
    for _ in range(int(k[0]) - 1):
        r2 = r * a
        e = abs(r) * ea + abs(a) * e + e * ea + abs(r2) * U + TINY
        r = r2
    return (r, e)



def _mp_round(fmt: str) -> Callable[[Any], Any]:
    t = getattr(np, fmt)
    return lambda x: mpmath.mpf(float(t(float(x))))


def _np_round(fmt: str) -> Callable[[Any], Any]:
    dtype = np.dtype(fmt)
    return lambda x: np.asarray(x, dtype=dtype).astype(np.float64)


def _np_pow(a: Any, k: Any) -> Any:
    return a ** int(k)


def _mp_to_real(x: Any) -> Any:
    return mpmath.mpf(x)


def _np_to_real(x: Any) -> Any:
    return x * 1.0


def _py_ite(c: Any, a: Any, b: Any) -> Any:
    return a if c else b


#: pi/2 rounded outward to ten decimals: the atan image
_HALF_PI_OUT = Fraction(15707963268, 10**10)


def _binary(name: str, py: Callable[[Any, Any], Any], np_src: str, smt: str, infix: str,
            prec: int, *, kind: Kind = "arith", np_fn: Callable[..., Any] | None = None,
            interval: Callable[..., Interval] | None = None, assoc: bool = False,
            ieee: bool = False, cvc5: bool = True, scalar_src: str | None = None) -> Op:
    return Op(name, 2, kind, exact=py, vector=np_fn or py, smtlib=smt, infix=infix, prec=prec,
              style="binary", interval=interval, source=np_src, assoc=assoc, ieee=ieee, cvc5=cvc5,
              scalar=py, scalar_source=scalar_src or np_src)


def _compare(name: str, py: Callable[[Any, Any], Any], symbol: str, smt: str, negation: str,
             flipped: str, rule: BW.Rule | None,
             smt_text: Callable[[list[str]], str] | None = None) -> Op:
    op = _binary(name, py, f"({{0}} {symbol} {{1}})", smt, symbol, 3, kind="compare", ieee=True)
    return replace(op, smt_text=smt_text, negation=negation, flipped=flipped, rule=rule)


def _fn(name: str, mp: Callable[[Any], Any], vec: Callable[[Any], Any], sc: Callable[[float], float],
        interval: Callable[[Interval], Interval], image: Image | None = None,
        cvc5: bool = True) -> Op:
    return Op(name, 1, "fn", exact=mp, vector=vec, smtlib=name, infix=name, prec=9, style="call",
              z3="abstract", cvc5=cvc5, interval=interval, image=image, scalar=sc,
              enclosure=getattr(E, f"i_{name}"))


def _round(name: str, rel: float, tiny: float, eb: int, sb: int) -> Op:
    """Rounding to a narrower float format: in SMT-LIB's floating-point theory, IEEE rounding to
    nearest-even; the solvers bound it by its relative error."""
    to_fmt = getattr(np, name)
    rounders = E.rounder(to_fmt)

    top = float(np.finfo(to_fmt).max)

    def rounded(x: float) -> float:
        if -top <= x <= top:  # in range: no overflow to silence (errstate costs 2 us a call)
            return float(to_fmt(x))
        with np.errstate(over="ignore"):  # beyond the format's range: +-inf, as numpy rounds
            return float(to_fmt(x))

    return Op(name, 1, "round", exact=_mp_round(name), vector=_np_round(name), smtlib="fp.to_real",
              infix=name, prec=9, style="call", z3="bounded", cvc5=False, ieee=True,
              interval=_monotone(rounded), interval_exact=True, scalar=rounded,
              enclosure=rounders[0], rounders=rounders,
              rounding=(rel, tiny, eb, sb),
              smt_text=lambda a: f"(fp.to_real ((_ to_fp {eb} {sb}) RNE {a[0]}))")


def _smt_pow(a: list[str]) -> str:  # a constant exponent: a product (SMT-LIB has no integer power)
    return "(* " + " ".join([a[0]] * int(a[1])) + ")"


def _exact_idiv(a: Any, b: Any) -> Any:
    """``a // b`` exactly: Python's on integers, the floor of the exact quotient otherwise (an
    operand may be an mpmath real, ``floor``'s exact value, which has no ``//``)."""
    if isinstance(a, int) and isinstance(b, int):
        return a // b
    return mpmath.floor(mpmath.mpf(a) / b)


_TABLE: list[Op] = [
    replace(_binary("add", operator.add, "({0} + {1})", "+", "+", 4, interval=_iv_add, assoc=True,
                    ieee=True), rounded=_r_sum(1.0), enclosure=E.i_add, rule=BW.add),
    replace(_binary("sub", operator.sub, "({0} - {1})", "-", "-", 4, interval=_iv_sub, ieee=True),
            rounded=_r_sum(-1.0), enclosure=E.i_sub, rule=BW.sub),
    replace(_binary("mul", operator.mul, "({0} * {1})", "*", "*", 5, interval=_iv_mul, assoc=True,
                    ieee=True), rounded=_r_mul, enclosure=E.i_mul, rule=BW.mul),
    replace(_binary("div", operator.truediv, "({0} / {1})", "/", "/", 5, interval=_iv_div, ieee=True),
            enclosure=E.i_div, rule=BW.div),
    replace(_binary("idiv", operator.floordiv, "np.floor_divide({0}, {1})", "div", "//", 5,
                    np_fn=np.floor_divide, interval=_iv_idiv, scalar_src="({0} // {1})"),
            exact=_exact_idiv, enclosure=E.i_idiv),
    replace(_binary("mod", operator.mod, "np.mod({0}, {1})", "mod", "%", 5, np_fn=np.mod,
                    interval=_iv_mod, scalar_src="({0} % {1})"), enclosure=E.i_mod),
    Op("neg", 1, "arith", exact=operator.neg, vector=operator.neg, smtlib="-", infix="-", prec=6,
       style="prefix", ieee=True, interval=lambda x: (-x[1], -x[0]), interval_exact=True,
       source="(-{0})", rounded=lambda x: (-x[0], x[1]), scalar=operator.neg, scalar_source="(-{0})",
       enclosure=E.i_neg, rule=BW.neg),
    Op("pow", 2, "arith", exact=_np_pow, vector=_np_pow, smtlib="*", infix="**", prec=7,
       style="pow", interval=_iv_pow, source="({0} ** {1})", smt_text=_smt_pow, rounded=_r_pow,
       scalar=_np_pow, scalar_source="({0} ** {1})", enclosure=E.i_pow),
    Op("floor", 1, "arith", exact=mpmath.floor, vector=np.floor, smtlib="to_int", infix="floor",
       prec=9, style="call", interval=_iv_floor, interval_exact=True, source="np.floor({0})",
       scalar=floor, enclosure=E.i_floor),
    Op("to_real", 1, "arith", exact=_mp_to_real, vector=_np_to_real, smtlib="to_real", infix="",
       prec=9, style="same", ieee=True, interval=lambda x: x, interval_exact=True, source="({0} * 1.0)",
       rounded=lambda x: x, scalar=float, scalar_source="float({0})", rule=BW.to_real),
    Op("ite", 3, "arith", exact=_py_ite, vector=np.where, smtlib="ite", infix="?", prec=9,
       style="ite", ieee=True, interval=_iv_ite, interval_exact=True, source="np.where({0}, {1}, {2})",
       scalar=_py_ite, scalar_source="({1} if {0} else {2})"),
    _compare("lt", operator.lt, "<", "<", "ge", "gt", BW.lt),
    _compare("le", operator.le, "<=", "<=", "gt", "ge", BW.le),
    _compare("gt", operator.gt, ">", ">", "le", "lt", BW.gt),
    _compare("ge", operator.ge, ">=", ">=", "lt", "le", BW.ge),
    _compare("eq", operator.eq, "==", "=", "ne", "eq", BW.eq),
    _compare("ne", operator.ne, "!=", "distinct", "eq", "ne", None, lambda a: f"(not (= {a[0]} {a[1]}))"),
    Op("not", 1, "bool", exact=operator.not_, vector=np.logical_not, smtlib="not", infix="!",
       prec=6, style="prefix", ieee=True, source="np.logical_not({0})", scalar=operator.not_,
       scalar_source="(not {0})"),
    _binary("and", lambda a, b: bool(a) and bool(b), "np.logical_and({0}, {1})", "and", "&&", 1,
            kind="bool", np_fn=np.logical_and, assoc=True, ieee=True, scalar_src="({0} and {1})"),
    _binary("or", lambda a, b: bool(a) or bool(b), "np.logical_or({0}, {1})", "or", "||", 0,
            kind="bool", np_fn=np.logical_or, assoc=True, ieee=True, scalar_src="({0} or {1})"),
    _fn("cos", mpmath.cos, np.cos, cos, _periodic(cos, 0.0), Image(Fraction(-1), Fraction(1))),
    _fn("sin", mpmath.sin, np.sin, sin, _periodic(sin, math.pi / 2), Image(Fraction(-1), Fraction(1))),
    _fn("tan", mpmath.tan, np.tan, tan, _iv_tan),
    _fn("exp", mpmath.exp, np.exp, exp, _monotone(_exp), Image(Fraction(0), None, open_lo=True)),
    _fn("log", mpmath.log, np.log, log, _iv_log, cvc5=False),
    _fn("atan", mpmath.atan, np.arctan, atan, _monotone(atan),
        Image(-_HALF_PI_OUT, _HALF_PI_OUT, open_lo=True, open_hi=True)),
    _fn("tanh", mpmath.tanh, np.tanh, tanh, _monotone(tanh),
        Image(Fraction(-1), Fraction(1), open_lo=True, open_hi=True), cvc5=False),
    Op("sqrt", 1, "algebraic", exact=mpmath.sqrt, vector=np.sqrt, smtlib="sqrt", infix="sqrt",
       prec=9, style="call", z3="axioms", ieee=True, interval=_iv_sqrt, scalar=sqrt, enclosure=E.i_sqrt,
       image=Image(Fraction(0), None)),
    _round("float32", 2.0**-24, 2.0**-149, 8, 24),
    _round("float16", 2.0**-11, 2.0**-24, 5, 11),
]

#: every operation by name (the leaves ``var`` and ``const`` are not operations)
OPS: dict[str, Op] = {op.name: op for op in _TABLE}
LEAVES = ("var", "const")


def names(*kinds: Kind) -> frozenset[str]:
    """The names of the ops of the given kinds."""
    return frozenset(op.name for op in _TABLE if op.kind in kinds)
