"""Symbolic terms: a small hash-consed expression DAG over reals, integers and booleans.

Terms are immutable and interned, so structurally equal terms are the same object: comparing two
terms is ``is``, and every term has a stable integer ``id`` within a session (used by the solver
worker to receive each node once). Float constants are kept as exact rationals.
"""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Callable, Iterable, Iterator
from fractions import Fraction
from typing import Any, NoReturn

from symseed.core import ops

REAL = "Real"
INT = "Int"
BOOL = "Bool"

ConstValue = Fraction | int | bool

#: Unary real functions the engine knows (abstracted by the solvers, see :mod:`symseed.core.ops`).
TRANSCENDENTAL = ops.names("fn")
#: Functions encoded exactly (algebraically) rather than abstracted.
ALGEBRAIC = ops.names("algebraic")
#: Rounding to a narrower float format (numpy float32/float16 arrays): abstracted by its
#: relative error bound, evaluated exactly.
ROUNDING = ops.names("round")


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
                            acc |= k  # type: ignore[arg-type]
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
_TABLE: dict[tuple[Any, ...], Term] = {}
_NODES: list[Term] = []


#: (op, id of a, id of b) -> mk_cmp's result, and id of a -> mk_not's: a run builds the same
#: comparisons over and over (every run of a path), and these skip the folding and the key
_CMP_MEMO: dict[tuple[str, int, int], Term] = {}
_NOT_MEMO: dict[int, Term] = {}
#: (op, id of a, float) -> mk_cmp_float's result
_CMP_FLOAT_MEMO: dict[tuple[str, int, float], Term] = {}


def reset_table() -> None:
    """Forget every interned term (call between independent analyses to free memory)."""
    _TABLE.clear()
    _NODES.clear()
    _CONST_CACHE.clear()
    _CMP_MEMO.clear()
    _NOT_MEMO.clear()
    _CMP_FLOAT_MEMO.clear()


def node(i: int) -> Term:
    return _NODES[i]


def _intern(op: str, args: tuple[Any, ...], sort: str) -> Term:
    key = (op, sort) + tuple(a.id if isinstance(a, Term) else (type(a).__name__, a) for a in args)
    t = _TABLE.get(key)
    if t is None:
        t = Term(op, args, sort, len(_NODES))
        _NODES.append(t)  # first: ids stay unique even if an interrupt lands in between
        _TABLE[key] = t
    return t


# --------------------------------------------------------------------------- constructors


def mk_var(name: str, sort: str) -> Term:
    return _intern("var", (name,), sort)


_CONST_CACHE: dict[tuple[type, object], Term] = {}


def mk_const(value: object) -> Term:
    """A constant term from a Python/numpy bool, int or finite float (kept exactly)."""
    key = (type(value), value)
    try:
        return _CONST_CACHE[key]
    except (KeyError, TypeError):
        pass
    t = _mk_const(value)
    if len(_CONST_CACHE) < 100_000:
        with contextlib.suppress(TypeError):
            _CONST_CACHE[key] = t
    return t


def _mk_const(value: object) -> Term:
    if isinstance(value, (bool,)) or type(value).__name__ == "bool_":
        return _intern("const", (bool(value),), BOOL)
    if isinstance(value, int) or (hasattr(value, "dtype") and value.dtype.kind in "iu"):
        return _intern("const", (int(value),), INT)  # type: ignore[call-overload]
    if isinstance(value, Fraction):
        return _intern("const", (value,), REAL)
    f = float(value)  # type: ignore[arg-type]
    if not math.isfinite(f):
        raise ValueError(f"non-finite constant {f!r}")
    return _intern("const", (Fraction(f),), REAL)


TRUE = None  # set below
FALSE = None


def _num_sort(a: Term, b: Term) -> str:
    return INT if (a.sort == INT and b.sort == INT) else REAL


def _as_num(t: Term) -> Term:
    """Booleans used as numbers (``True + 1``) become 0/1 integers."""
    if t.sort == BOOL:
        return mk_ite(t, mk_const(1), mk_const(0))
    return t


def _fold(op: str, a: Term, b: Term) -> Term | None:
    """Exact folding of an operation on two constants (reals stay exact rationals)."""
    if not (a.is_const and b.is_const) or a.sort == BOOL or b.sort == BOOL:
        return None
    x, y = a.value, b.value
    if op == "div":
        return None if y == 0 else mk_const(Fraction(x) / Fraction(y))
    r = ops.OPS[op].exact(x, y)  # add, sub, mul: exact on ints and rationals
    if a.sort == INT and b.sort == INT:
        return mk_const(int(r))
    return mk_const(Fraction(r))


def _arith(op: str, a: Term, b: Term, unit: int, unit_on_left: bool) -> Term:
    """``a op b`` folded, with ``unit`` dropped on the right (and on the left if ``unit_on_left``)."""
    a, b = _as_num(a), _as_num(b)
    if (f := _fold(op, a, b)) is not None:
        return f
    sort = _num_sort(a, b)
    if b.is_const and b.value == unit:
        return a if a.sort == sort else mk_to_real(a)
    if unit_on_left and a.is_const and a.value == unit:
        return b if b.sort == sort else mk_to_real(b)
    return _intern(op, (a, b), sort)


def mk_add(a: Term, b: Term) -> Term:
    return _arith("add", a, b, 0, unit_on_left=True)


def mk_sub(a: Term, b: Term) -> Term:
    return _arith("sub", a, b, 0, unit_on_left=False)


def mk_mul(a: Term, b: Term) -> Term:
    return _arith("mul", a, b, 1, unit_on_left=True)


def mk_div(a: Term, b: Term) -> Term:
    """Real (true) division."""
    a, b = _as_num(a), _as_num(b)
    if (f := _fold("div", a, b)) is not None:
        return f
    if b.is_const and b.value == 1:
        return a if a.sort == REAL else mk_to_real(a)
    return _intern("div", (a, b), REAL)


def mk_neg(a: Term) -> Term:
    a = _as_num(a)
    if a.is_const:
        return mk_const(-a.value)
    if a.op == "neg":
        inner: Term = a.args[0]
        return inner
    return _intern("neg", (a,), a.sort)


def mk_pow(a: Term, n: int) -> Term:
    """``a ** n`` for a non-negative integer constant ``n``."""
    a = _as_num(a)
    if n == 1:
        return a
    if n == 0:
        return mk_const(1) if a.sort == INT else mk_const(1.0)
    return _intern("pow", (a, mk_const(n)), a.sort)


def mk_floor(a: Term) -> Term:
    """Floor of a real as an integer term (identity on integers)."""
    a = _as_num(a)
    if a.sort == INT:
        return a
    return _intern("floor", (a,), INT)


def mk_to_real(a: Term) -> Term:
    a = _as_num(a)
    if a.sort == REAL:
        return a
    if a.is_const:
        return mk_const(Fraction(a.value))
    return _intern("to_real", (a,), REAL)


def mk_idiv(a: Term, b: Term) -> Term:
    """Python floor division ``a // b``; integer when both are integers, else real-valued floor."""
    a, b = _as_num(a), _as_num(b)
    if a.sort == INT and b.sort == INT:
        return _intern("idiv", (a, b), INT)
    return mk_to_real(mk_floor(mk_div(a, b)))


def mk_mod(a: Term, b: Term) -> Term:
    """Python modulo ``a % b`` (result has the sign of ``b``)."""
    a, b = _as_num(a), _as_num(b)
    if a.sort == INT and b.sort == INT:
        return _intern("mod", (a, b), INT)
    return mk_sub(mk_to_real(a), mk_mul(mk_to_real(b), mk_to_real(mk_floor(mk_div(a, b)))))


def mk_fn(name: str, a: Term) -> Term:
    if name not in TRANSCENDENTAL and name not in ALGEBRAIC:
        raise ValueError(f"unknown function {name!r}")
    return _intern(name, (mk_to_real(a),), REAL)


def mk_round(fmt: str, a: Term) -> Term:
    """``a`` rounded to the float format ``fmt`` ("float32" or "float16")."""
    a = mk_to_real(a)
    if a.is_const:
        import numpy as np

        return mk_const(float(getattr(np, fmt)(float(a.value))))
    return _intern(fmt, (a,), REAL)


def mk_ite(c: Term, a: Term, b: Term) -> Term:
    if c.is_const:
        return a if c.value else b
    if a is b:
        return a
    sort = a.sort if a.sort == b.sort else REAL
    if sort == REAL:
        a, b = mk_to_real(a), mk_to_real(b)
    return _intern("ite", (c, a, b), sort)




def mk_cmp(op: str, a: Term, b: Term) -> Term:
    key = (op, a.id, b.id)
    t = _CMP_MEMO.get(key)
    if t is None:
        t = _CMP_MEMO[key] = _mk_cmp(op, a, b)
    return t


def mk_cmp_float(op: str, a: Term, value: float) -> Term:
    """``mk_cmp(op, a, mk_const(value))`` for a finite float ``value`` (a program's ``x <= 0.5``)."""
    key = (op, a.id, value)
    t = _CMP_FLOAT_MEMO.get(key)
    if t is None:
        t = _CMP_FLOAT_MEMO[key] = mk_cmp(op, a, mk_const(value))
    return t


def _mk_cmp(op: str, a: Term, b: Term) -> Term:
    a, b = _as_num(a), _as_num(b)
    spec = ops.OPS[op]
    if a.is_const and b.is_const:
        return mk_const(bool(spec.exact(a.value, b.value)))
    if a.is_const and not b.is_const:  # keep variables on the left: "p <= 0.6", not "0.6 >= p"
        a, b, op = b, a, spec.flipped or op
    return _intern(op, (a, b), BOOL)


def mk_bool_eq(a: Term, b: Term, negate: bool = False) -> Term:
    """Equality of two boolean terms."""
    t = _intern("eq", (a, b), BOOL)
    return mk_not(t) if negate else t


def mk_not(a: Term) -> Term:
    t = _NOT_MEMO.get(a.id)
    if t is None:
        t = _NOT_MEMO[a.id] = _mk_not(a)
    return t


def _mk_not(a: Term) -> Term:
    if a.is_const:
        return mk_const(not a.value)
    if a.op == "not":
        inner: Term = a.args[0]
        return inner
    negation = ops.OPS[a.op].negation if a.op in ops.OPS else None
    if negation is not None and a.args[0].sort != BOOL:
        return _intern(negation, a.args, BOOL)
    return _intern("not", (a,), BOOL)


def mk_and(a: Term, b: Term) -> Term:
    if a.is_const:
        return b if a.value else a
    if b.is_const:
        return a if b.value else b
    return _intern("and", (a, b), BOOL)


def mk_or(a: Term, b: Term) -> Term:
    if a.is_const:
        return a if a.value else b
    if b.is_const:
        return b if b.value else a
    return _intern("or", (a, b), BOOL)


def _mk_eq(a: Term, b: Term) -> Term:
    return mk_bool_eq(a, b) if a.sort == BOOL else mk_cmp("eq", a, b)


_MK: dict[str, Callable[..., Term]] = {
    "add": mk_add, "sub": mk_sub, "mul": mk_mul, "div": mk_div, "idiv": mk_idiv, "mod": mk_mod,
    "neg": mk_neg, "floor": mk_floor, "to_real": mk_to_real, "ite": mk_ite, "not": mk_not,
    "and": mk_and, "or": mk_or, "eq": _mk_eq, "pow": lambda a, n: mk_pow(a, int(n.value))}


def mk(op: str, *args: Term) -> Term:
    """The term ``op(*args)`` for any op of :data:`symseed.core.ops.OPS` (``pow``: a constant
    non-negative integer exponent), through the constructors above (folding, sorts)."""
    kind = ops.OPS[op].kind
    if kind in ("fn", "algebraic"):
        return mk_fn(op, *args)
    if kind == "round":
        return mk_round(op, *args)
    if op in _MK:
        return _MK[op](*args)
    return mk_cmp(op, *args)


def literal(t: Term, outcome: bool) -> Term:
    """The condition that a decision on ``t`` went ``outcome``."""
    return t if outcome else mk_not(t)


# --------------------------------------------------------------------------- traversal


def postorder(roots: Iterable[Term], stop: set[int] | None = None) -> list[Term]:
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


def is_nonlinear(t: Term) -> bool:
    """True when the term needs more than linear arithmetic (products of variables, functions...)."""
    for n in postorder([t]):
        if n.op in TRANSCENDENTAL or n.op in ALGEBRAIC or n.op in ROUNDING or n.op == "pow":
            return True
        if n.op == "mul" and not (n.args[0].is_const or n.args[1].is_const):
            return True
        if n.op == "div" and not n.args[1].is_const:
            return True
        if n.op in ("idiv", "mod") and not n.args[1].is_const:
            return True
    return False


def has_transcendental(t: Term) -> bool:
    return any(n.op in TRANSCENDENTAL for n in postorder([t]))


# --------------------------------------------------------------------------- printing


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


def to_infix(t: Term, names: dict[int, str] | None = None) -> str:
    """Readable infix text, e.g. ``p <= 0.6 && v + 0.001 - 0.0025 * cos(3 * p) > 0.07``.

    ``names`` maps term ids to short names printed in their place (see :func:`shared_subterms`).
    """
    memo: dict[int, tuple[Text, int]] = {}
    stop = {i for i in names if i != t.id} if names else None
    for n in postorder([t], stop):
        if stop is not None and n.id in stop:
            memo[n.id] = (names[n.id], 9)  # type: ignore[index]
        else:
            memo[n.id] = _infix_node(n, memo)
    return _flat(memo[t.id][0])


#: printed text under construction: a string, or a tuple of pieces (joined once, by
#: :func:`_flat`, so that a long chain of operations costs text linear in its length, not
#: quadratic as when each node's string copies its children's)
Text = str | tuple[Any, ...]


def _flat(text: Text) -> str:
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


def size(t: Term) -> int:
    return len(postorder([t]))


#: printed output (every root written out in full) longer than this many characters names its
#: shared subterms (:func:`linear_names`); shorter output stays self-contained
LINEAR_OUTPUT_CHARS = 100_000
#: ... and then every subterm used at least twice whose text is longer than this gets a name
LINEAR_NAME_CHARS = 60


def linear_names(roots: Iterable[Term], min_chars: int = LINEAR_NAME_CHARS,
                 max_output: int = LINEAR_OUTPUT_CHARS) -> list[Term]:
    """Subterms to print once under a name so that printing every root (each occurrence in
    ``roots`` counts) costs text linear in the size of their graph: none when the whole text,
    written out in full, stays under ``max_output`` characters; otherwise each node used at
    least twice whose inline text would exceed ``min_chars``. Children before parents."""
    roots = list(roots)
    order = postorder(roots)
    uses: dict[int, int] = {}
    for r in roots:
        uses[r.id] = uses.get(r.id, 0) + 1
    for n in order:
        for c in n.children():
            uses[c.id] = uses.get(c.id, 0) + 1
    full: dict[int, int] = {}  # text length written out in full (can be astronomically large)
    for n in order:
        full[n.id] = _own_len(n) + sum(full[c.id] for c in n.children())
    if sum(full[r.id] for r in roots) <= max_output:
        return []
    length: dict[int, int] = {}
    named: list[Term] = []
    for n in order:
        ln = _own_len(n) + sum(length[c.id] for c in n.children())
        if n.op not in ("var", "const") and uses.get(n.id, 0) >= 2 and ln > min_chars:
            named.append(n)
            ln = 6  # its name
        length[n.id] = ln
    return named


def _own_len(n: Term) -> int:
    """About how many characters ``n`` adds to printed text besides its children's."""
    if n.op == "const":
        return len(fmt_const(n.value))
    if n.op == "var":
        return len(n.args[0])
    return 4 + len(n.op)


def shared_subterms(lits: Iterable[Term], min_uses: int = 3, min_size: int = 5,
                    budget: int = 200_000) -> list[Term]:
    """Subterms worth a name in a table, in id order: arithmetic subterms that many of ``lits``
    share (readability), and every subterm that :func:`linear_names` needs (output size). The
    readability part is skipped when counting it would visit more than ``budget`` nodes."""
    lits = list(dict.fromkeys(lits))
    required = linear_names(lits)
    uses: dict[int, int] = {}
    by_id: dict[int, Term] = {}
    visited = 0
    for lit in lits:
        nodes = postorder([lit])
        visited += len(nodes)
        if visited > budget:
            uses, by_id = {}, {}
            break
        for n in nodes:
            if n.sort != BOOL and n.op not in ("var", "const", "to_real"):
                uses[n.id] = uses.get(n.id, 0) + 1
                by_id[n.id] = n
    sizes = {i: size(by_id[i]) for i, u in uses.items() if u >= min_uses}
    cands = [by_id[i] for i, sz in sizes.items() if sz >= min_size]
    cands.sort(key=lambda t: (-sizes[t.id], t.id))
    chosen: list[Term] = []
    covered: set[int] = set()
    for c in cands:  # skip terms only used inside an already named bigger one
        if c.id in covered and uses[c.id] <= max((uses[x.id] for x in chosen), default=0):
            continue
        chosen.append(c)
        covered |= {n.id for n in postorder([c])}
    out = {t.id: t for t in chosen}
    out.update((t.id, t) for t in required if t.sort != BOOL or t.op in ("and", "or", "not"))
    return sorted(out.values(), key=lambda t: t.id)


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


def _smt_const(v: ConstValue) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v) if v >= 0 else f"(- {-v})"
    neg = v < 0
    v = abs(v)
    num, den = v.numerator, v.denominator
    if den & (den - 1) == 0:  # a power of two: an exact finite decimal
        k = den.bit_length() - 1
        digits = num * 5**k
        s = str(digits).rjust(k + 1, "0")
        text = f"{s[:-k]}.{s[-k:]}" if k else f"{s}.0"
    else:
        text = f"(/ {num}.0 {den}.0)"
    return f"(- {text})" if neg else text


def to_smtlib(t: Term) -> str:
    """SMT-LIB 2 text of a boolean term as one ``(assert ...)``, preceded by a
    ``(define-fun e!N () Sort ...)`` for every shared subterm whose text is long
    (:func:`linear_names`), so that the text is linear in the size of the term graph.

    Transcendental functions use cvc5's names (``cos``, ``sin``, ``exp``, ...); Python's floor
    division and modulo of integers by positive constants coincide with SMT-LIB ``div``/``mod``.
    """
    named = {n.id for n in linear_names([t]) if n is not t}
    memo: dict[int, Text] = {}
    defs: list[str] = []
    for n in postorder([t]):
        _smt_node(n, memo)
        if n.id in named:
            name = f"e!{len(defs) + 1}"
            defs.append(f"(define-fun {name} () {n.sort} {_flat(memo[n.id])})")
            memo[n.id] = name
    return "".join(d + "\n" for d in defs) + "(assert " + _flat(memo[t.id]) + ")"


_HOLE = re.compile("\x00([0-9]+)\x00")


def _smt_node(n: Term, memo: dict[int, Text]) -> None:
    op = n.op
    if op == "const":
        memo[n.id] = _smt_const(n.value)
    elif op == "var":  # pos[0] is not a simple SMT-LIB symbol: quoted as |pos[0]|
        memo[n.id] = n.args[0] if n.args[0].isidentifier() else f"|{n.args[0]}|"
    else:
        spec = ops.OPS[op]
        kids = [memo[c.id] for c in n.children()]
        if spec.smt_text is not None:  # the op's own format, its operands put in its holes
            # (plain-string operands as themselves: pow reads its exponent's text)
            parts = _HOLE.split(spec.smt_text([k if isinstance(k, str) else f"\x00{i}\x00"
                                               for i, k in enumerate(kids)]))
            memo[n.id] = tuple(kids[int(x)] if i % 2 else x for i, x in enumerate(parts))
        else:
            pieces: list[Text] = [f"({spec.smtlib}"]
            for k in kids:
                pieces += [" ", k]
            memo[n.id] = (*pieces, ")")


def conjunction(lits: list[Term]) -> Term:
    out = mk_const(True)
    for lit in lits:
        out = mk_and(out, lit)
    return out
