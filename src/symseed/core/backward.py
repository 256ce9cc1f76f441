"""The backward (HC4) rules of the operations, each written once over an interval algebra.

A backward rule narrows an operation's operands by what is known of its result: from
``n = a + b`` with ``n`` in ``N``, ``a`` lies in ``N - b`` and ``b`` in ``N - a``; from a
comparison ``a < b`` that holds, ``a`` lies below ``b``'s upper end. A rule is
written here once, as a function of an :class:`Algebra` (the interval primitives its ends are
computed with), and instantiated by the op table (:mod:`symseed.core.ops`) over two algebras:

* the scalar one (:data:`symseed.core.ops.SCALAR`: plain ``(lo, hi)`` floats, ends widened
  outward by a relative 1e-9 and 1e-300), the one-box propagation of
  :func:`symseed.solvers.intervals.contract`, ``Op.backward_scalar``;
* the vectorised one (:data:`symseed.core.enclosures.VECTOR`: ``(lo, hi)`` numpy arrays over many
  boxes, ends rounded outward by ulps), the branch and prune of :mod:`symseed.solvers.icp`,
  ``Op.backward``.

Each primitive encloses the real result of its operation on any values of its intervals, and
is never NaN (the whole line where a corner would be: ``inf - inf``, a divisor interval holding
0), so a rule never drops a real solution; ``unround`` widens a result's interval to the exact values a
float64 run may have rounded into it, so it never drops a float64 run either. An arithmetic rule
takes the result's interval then the operands' and returns the operands' intervals met with
what it learnt (an operand it learns nothing of is returned unchanged); a comparison's rule takes
the operands' intervals and whether both are integers (a strict bound then moves by one), for
the comparison holding.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

E = TypeVar("E")
#: an interval: its (lo, hi) ends (floats, or arrays of ends, one per box)
I = tuple[E, E]
#: a rule instantiated over one algebra: (result, operands...) -> the operands narrowed
Contractor = Callable[..., tuple[Any, ...]]
#: a rule as written: an algebra -> its contractor over that algebra
Rule = Callable[["Algebra[Any]"], Contractor]


@dataclass(frozen=True)
class Algebra(Generic[E]):
    """The interval primitives a rule is written with, over intervals with ends of type ``E``."""

    name: str
    add: Callable[[I[E], I[E]], I[E]]
    sub: Callable[[I[E], I[E]], I[E]]
    mul: Callable[[I[E], I[E]], I[E]]
    #: the whole line where the divisor's interval holds 0
    div: Callable[[I[E], I[E]], I[E]]
    neg: Callable[[I[E]], I[E]]
    meet: Callable[[I[E], I[E]], I[E]]
    #: a float64 result's interval -> one that holds the exact value it was rounded from
    unround: Callable[[I[E]], I[E]]
    #: does the interval hold 0 (a bool, or a mask over the boxes)
    zero_in: Callable[[I[E]], Any]
    #: ``x`` where the condition holds, else ``y``
    pick: Callable[[Any, I[E], I[E]], I[E]]
    whole: I[E]
    #: the bound ``x < e`` puts on ``x`` (``before``; ``after`` for ``x > e``): the next float
    #: down from ``e`` where only float64 values count, ``e`` itself where reals count too (no
    #: real is the greatest below ``e``: the closed bound is the tightest sound one)
    before: Callable[[E], E]
    after: Callable[[E], E]


def to_real(A: Algebra[E]) -> Contractor:
    """n = a (an integer seen as a real)."""
    meet = A.meet

    def back(n: I[E], a: I[E]) -> tuple[I[E]]:
        return (meet(a, n),)
    return back


def neg(A: Algebra[E]) -> Contractor:
    """n = -a: a in -n (exact)."""
    meet, minus = A.meet, A.neg

    def back(n: I[E], a: I[E]) -> tuple[I[E]]:
        return (meet(a, minus(n)),)
    return back


def _commutative(inverse: str) -> Rule:
    """n = a . b for a commutative ``.`` whose inverse is ``inverse``: a in n inverse b, likewise b."""

    def rule(A: Algebra[E]) -> Contractor:
        meet, inv, unround = A.meet, getattr(A, inverse), A.unround

        def back(n: I[E], a: I[E], b: I[E]) -> tuple[I[E], I[E]]:
            w = unround(n)
            return meet(a, inv(w, b)), meet(b, inv(w, a))
        return back
    return rule


#: n = a + b: a in n - b, b in n - a
add = _commutative("sub")
#: n = a * b: a in n / b where b does not hold 0 (else the whole line: nothing learnt), likewise b
mul = _commutative("div")


def sub(A: Algebra[E]) -> Contractor:
    """n = a - b: a in n + b, b in a - n."""
    meet, plus, minus, unround = A.meet, A.add, A.sub, A.unround

    def back(n: I[E], a: I[E], b: I[E]) -> tuple[I[E], I[E]]:
        w = unround(n)
        return meet(a, plus(w, b)), meet(b, minus(a, w))
    return back


def div(A: Algebra[E]) -> Contractor:
    """n = a / b: a in n * b where b does not hold 0 (else nothing is learnt)."""
    meet, times, unround, zero_in, pick, whole = A.meet, A.mul, A.unround, A.zero_in, A.pick, A.whole

    def back(n: I[E], a: I[E], b: I[E]) -> tuple[I[E], I[E]]:
        w = unround(n)
        return meet(a, pick(zero_in(b), whole, times(w, b))), b
    return back


# --------------------------------------------------------------------------- comparisons


def _minus_one(e: Any) -> Any:
    return e - 1


def _plus_one(e: Any) -> Any:
    return e + 1


def _strict(A: Algebra[E], ints: bool) -> tuple[Callable[[Any], Any], Callable[[Any], Any]]:
    if ints:
        return _minus_one, _plus_one
    return A.before, A.after


def lt(A: Algebra[E]) -> Contractor:
    """a < b holds: a below b's upper end, b above a's lower end."""
    meet, whole = A.meet, A.whole

    def back(a: I[E], b: I[E], ints: bool) -> tuple[I[E], I[E]]:
        before, after = _strict(A, ints)
        return meet(a, (whole[0], before(b[1]))), meet(b, (after(a[0]), whole[1]))
    return back


def le(A: Algebra[E]) -> Contractor:
    """a <= b holds."""
    meet, whole = A.meet, A.whole

    def back(a: I[E], b: I[E], ints: bool) -> tuple[I[E], I[E]]:
        return meet(a, (whole[0], b[1])), meet(b, (a[0], whole[1]))
    return back


def eq(A: Algebra[E]) -> Contractor:
    """a == b holds: both in their meet."""
    meet = A.meet

    def back(a: I[E], b: I[E], ints: bool) -> tuple[I[E], I[E]]:
        both = meet(a, b)
        return both, both
    return back


def _flipped(rule: Rule) -> Rule:
    """The rule of ``a > b`` from that of ``b < a`` (likewise ``>=``)."""

    def flipped(A: Algebra[E]) -> Contractor:
        back = rule(A)

        def swapped(a: I[E], b: I[E], ints: bool) -> tuple[I[E], I[E]]:
            nb, na = back(b, a, ints)
            return na, nb
        return swapped
    return flipped


gt = _flipped(lt)
ge = _flipped(le)
