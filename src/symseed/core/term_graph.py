"""The node of the term DAG: its sorts, its traversal and its readable (infix) text.

A :class:`Term` is made by the constructors of :mod:`symseed.core.terms` only (interned there);
this module holds what a node is and how it reads, so that the printers of
:mod:`symseed.core.term_output` can sit between the two.
"""

from __future__ import annotations

from collections.abc import Container, Iterable, Iterator, Mapping
from fractions import Fraction
from typing import Any, NoReturn

from symseed.core import ops

REAL = "Real"
INT = "Int"
BOOL = "Bool"

ConstValue = Fraction | int | bool


class Term:
    """A node of the expression DAG. Create terms through the ``mk_*`` functions only."""

    __slots__ = ("op", "args", "sort", "id", "_vars")

    op: str
    args: tuple[Any, ...]
    sort: str
    id: int

    def __init__(self, op: str, args: tuple[Any, ...], sort: str, id_: int) -> None:
        self.op = op
        self.args = args
        self.sort = sort
        self.id = id_
        self._vars: frozenset[str] | None = None

    def __repr__(self) -> str:
        return f"Term({to_infix(self)})"

    def __reduce__(self) -> NoReturn:  # terms travel to the solver worker as node tables, never pickled
        raise TypeError("Term objects are not picklable; send node tables instead")

    @property
    def is_const(self) -> bool:
        return self.op == "const"

    @property
    def value(self) -> ConstValue:
        assert self.op == "const"
        value: ConstValue = self.args[0]
        return value

    def variables(self) -> frozenset[str]:
        """Names of the variables this term depends on (iterative: terms can be deep)."""
        if self._vars is None:
            stack: list[tuple[Term, bool]] = [(self, False)]
            while stack:
                t, expanded = stack.pop()
                if t._vars is not None:
                    continue
                if t.op == "var":
                    t._vars = frozenset((t.args[0],))
                elif t.op == "const":
                    t._vars = _NO_VARS
                elif expanded:
                    kids = [a._vars for a in t.args if isinstance(a, Term)]
                    if len(kids) == 1:
                        t._vars = kids[0]
                    else:
                        acc: set[str] = set()
                        for k in kids:
                            acc |= k  # type: ignore[arg-type]  # set: children are done before their parent
                        t._vars = frozenset(acc)
                else:
                    stack.append((t, True))
                    stack.extend((a, False) for a in t.args if isinstance(a, Term) and a._vars is None)
        assert self._vars is not None
        return self._vars

    def children(self) -> Iterator[Term]:
        for a in self.args:
            if isinstance(a, Term):
                yield a


_NO_VARS: frozenset[str] = frozenset()


def postorder(roots: Iterable[Term], stop: Container[int] | None = None) -> list[Term]:
    """Every node reachable from ``roots``, children before parents, each once. Nodes whose id
    is in ``stop`` are listed but not descended into."""
    seen: set[int] = set()
    out: list[Term] = []
    stack: list[tuple[Term, bool]] = [(r, False) for r in reversed(list(roots))]
    while stack:
        t, expanded = stack.pop()
        if t.id in seen:
            continue
        if expanded or (stop is not None and t.id in stop):
            seen.add(t.id)
            out.append(t)
            continue
        stack.append((t, True))
        for c in t.children():
            if c.id not in seen:
                stack.append((c, False))
    return out


def size(t: Term) -> int:
    return len(postorder([t]))


def fmt_const(v: ConstValue) -> str:
    """Shortest readable text for a constant: floats as Python repr, other rationals as p/q."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    f = float(v)
    if Fraction(f) == v:
        r = repr(f)
        return r
    return f"{v.numerator}/{v.denominator}"


def to_infix(t: Term, names: Mapping[int, str] | None = None) -> str:
    """Readable infix text, e.g. ``p <= 0.6 && v + 0.001 - 0.0025 * cos(3 * p) > 0.07``.

    ``names`` maps term ids to short names printed in their place (see
    :func:`symseed.core.term_output.shared_subterms`); ``t`` itself is written out. To print
    many terms under the same names, :class:`InfixPrinter` makes each node's text once.
    """
    return InfixPrinter(names).text(t)


class InfixPrinter:
    """The infix text of many terms under one set of names (:func:`to_infix` of each), each
    node's text made once however many of the terms share it: printing every condition of a
    partitioning costs its distinct nodes plus its output, not a walk of each literal's graph."""

    __slots__ = ("_names", "_memo", "_done")

    def __init__(self, names: Mapping[int, str] | None = None) -> None:
        self._names: Mapping[int, str] = names or {}
        self._memo: dict[int, tuple[Text, int]] = {}
        self._done = _Either(self._memo, self._names)

    def text(self, t: Term) -> str:
        memo = self._memo
        if t.id in self._names:  # a named term printed as itself: its definition
            self._fill(t.children())
            return flat_text(_infix_node(t, memo)[0])
        if t.id not in memo:
            self._fill((t,))
        text, prec = memo[t.id]
        if not isinstance(text, str):  # one string from now on, copied whole where it recurs
            text = flat_text(text)
            memo[t.id] = (text, prec)
        return text

    def _fill(self, roots: Iterable[Term]) -> None:
        memo, names = self._memo, self._names
        for n in postorder([r for r in roots if r.id not in memo], self._done):
            if n.id not in memo:
                name = names.get(n.id)
                memo[n.id] = (name, 9) if name is not None else _infix_node(n, memo)


class _Either:
    """The ids in either of two containers (the nodes a printer need not descend into)."""

    __slots__ = ("a", "b")

    def __init__(self, a: Container[int], b: Container[int]) -> None:
        self.a, self.b = a, b

    def __contains__(self, i: object) -> bool:
        return i in self.a or i in self.b


#: printed text under construction: a string, or a tuple of pieces (joined once, by
#: :func:`flat_text`, so that a long chain of operations costs text linear in its length, not
#: quadratic as when each node's string copies its children's)
Text = str | tuple[Any, ...]


def flat_text(text: Text) -> str:
    out: list[str] = []
    stack = [text]
    while stack:
        x = stack.pop()
        if isinstance(x, str):
            out.append(x)
        else:
            stack.extend(reversed(x))
    return "".join(out)


def _paren(text: Text) -> Text:
    return ("(", text, ")")


def _infix_node(n: Term, memo: dict[int, tuple[Text, int]]) -> tuple[Text, int]:
    op = n.op
    if op == "add" and n.args[1].is_const and n.args[1].sort != BOOL and n.args[1].value < 0:
        ls, lp = memo[n.args[0].id]
        return ((ls if lp >= 4 else _paren(ls), " - ", fmt_const(-n.args[1].value)), 4)
    if op == "sub" and n.args[1].is_const and n.args[1].value < 0:
        ls, lp = memo[n.args[0].id]
        return ((ls if lp >= 4 else _paren(ls), " + ", fmt_const(-n.args[1].value)), 4)
    if op == "const":
        s = fmt_const(n.value)
        return (s, 9 if not s.startswith("-") else 6)
    if op == "var":
        return (n.args[0], 9)
    spec = ops.OPS[op]
    kids = [memo[c.id] for c in n.children()]
    if spec.style == "binary":
        (ls, lp), (rs, rp) = kids
        prec = spec.prec
        left = ls if lp >= prec else _paren(ls)
        right = rs if rp > prec or (rp == prec and spec.assoc) else _paren(rs)
        return ((left, f" {spec.infix} ", right), prec)
    if spec.style == "prefix":
        a, p = kids[0]
        return ((spec.infix, a if p >= spec.prec else _paren(a)), spec.prec)
    if spec.style == "pow":
        a, p = kids[0]
        return ((a if p >= 9 else _paren(a), spec.infix, kids[1][0]), spec.prec)
    if spec.style == "same":
        return kids[0]
    if spec.style == "ite":
        c, a, b = (k[0] for k in kids)
        return (("(", c, " ? ", a, " : ", b, ")"), 9)
    return ((spec.infix, _paren(kids[0][0])), 9)  # functions: cos, sin, floor, sqrt...
