"""The backward (HC4) rules of the operations, each written once over an interval algebra.

A backward rule narrows an operation's operands by what is known of its result: from
``n = a + b`` with ``n`` in ``N``, ``a`` lies in ``N - b`` and ``b`` in ``N - a``. A rule is
written here once, as a function of an :class:`Algebra` (the interval primitives its ends are
computed with), and instantiated by the op table (:mod:`symseed.core.ops`) over two algebras:

* the scalar one (:data:`symseed.core.ops.SCALAR`: plain ``(lo, hi)`` floats, ends widened
  outward by a relative 1e-9 and 1e-300), the one-box propagation of
  :func:`symseed.solvers.intervals.contract`, ``Op.backward_scalar``;
* the vectorised one (:data:`symseed.core.enclosures.VECTOR`: ``(lo, hi)`` numpy arrays over many
  boxes, ends rounded outward by ulps), the branch and prune of :mod:`symseed.solvers.icp`,
  ``Op.backward``.

Each primitive encloses the real result of its operation on any values of its intervals, and
gives the whole line where that could be NaN (``inf - inf``, a divisor interval holding 0), so a
rule never drops a real solution; ``unround`` widens a result's interval to the exact values a
float64 run may have rounded into it, so it never drops a float64 run either. A rule takes the
result's interval then the operands' and returns the operands' intervals met with what it
learnt (an operand it learns nothing of is returned unchanged).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Generic, TypeVar

I = TypeVar("I")
#: a rule instantiated over one algebra: (result, operands...) -> the operands narrowed
Contractor = Callable[..., tuple[Any, ...]]
#: a rule as written: an algebra -> its contractor over that algebra
Rule = Callable[["Algebra[Any]"], Contractor]


@dataclass(frozen=True)
class Algebra(Generic[I]):
    """The interval primitives a rule is written with, over intervals of type ``I``."""

    name: str
    add: Callable[[I, I], I]
    sub: Callable[[I, I], I]
    mul: Callable[[I, I], I]
    #: the whole line where the divisor's interval holds 0
    div: Callable[[I, I], I]
    neg: Callable[[I], I]
    meet: Callable[[I, I], I]
    #: a float64 result's interval -> one that holds the exact value it was rounded from
    unround: Callable[[I], I]
    #: does the interval hold 0 (a bool, or a mask over the boxes)
    zero_in: Callable[[I], Any]
    #: ``x`` where the condition holds, else ``y``
    pick: Callable[[Any, I, I], I]
    whole: I


def to_real(A: Algebra[I]) -> Contractor:
    """n = a (an integer seen as a real)."""
    meet = A.meet

    def back(n: I, a: I) -> tuple[I]:
        return (meet(a, n),)
    return back


def neg(A: Algebra[I]) -> Contractor:
    """n = -a: a in -n (exact)."""
    meet, minus = A.meet, A.neg

    def back(n: I, a: I) -> tuple[I]:
        return (meet(a, minus(n)),)
    return back


def _commutative(inverse: str) -> Rule:
    """n = a . b for a commutative ``.`` whose inverse is ``inverse``: a in n inverse b, likewise b."""

    def rule(A: Algebra[I]) -> Contractor:
        meet, inv, unround = A.meet, getattr(A, inverse), A.unround

        def back(n: I, a: I, b: I) -> tuple[I, I]:
            w = unround(n)
            return meet(a, inv(w, b)), meet(b, inv(w, a))
        return back
    return rule


#: n = a + b: a in n - b, b in n - a
add = _commutative("sub")
#: n = a * b: a in n / b where b does not hold 0 (else the whole line: nothing learnt), likewise b
mul = _commutative("div")


def sub(A: Algebra[I]) -> Contractor:
    """n = a - b: a in n + b, b in a - n."""
    meet, plus, minus, unround = A.meet, A.add, A.sub, A.unround

    def back(n: I, a: I, b: I) -> tuple[I, I]:
        w = unround(n)
        return meet(a, plus(w, b)), meet(b, minus(a, w))
    return back


def div(A: Algebra[I]) -> Contractor:
    """n = a / b: a in n * b where b does not hold 0 (else nothing is learnt)."""
    meet, times, unround, zero_in, pick, whole = A.meet, A.mul, A.unround, A.zero_in, A.pick, A.whole

    def back(n: I, a: I, b: I) -> tuple[I, I]:
        w = unround(n)
        return meet(a, pick(zero_in(b), whole, times(w, b))), b
    return back
