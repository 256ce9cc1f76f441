"""Symbolic terms: a small hash-consed expression DAG over reals, integers and booleans.

Terms are immutable and interned, so structurally equal terms are the same object: comparing two
terms is ``is``, and every term has a stable integer ``id`` within a session (used by the solver
worker to receive each node once). Float constants are kept as exact rationals.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any

from symseed.core import ops
from symseed.core.term_graph import (
    BOOL as BOOL,
    INT as INT,
    REAL as REAL,
    ConstValue as ConstValue,
    InfixPrinter as InfixPrinter,
    Term as Term,
    Text as Text,
    fmt_const as fmt_const,
    postorder as postorder,
    size as size,
    to_infix as to_infix,
)
from symseed.core.term_output import (
    LINEAR_NAME_CHARS as LINEAR_NAME_CHARS,
    LINEAR_OUTPUT_CHARS as LINEAR_OUTPUT_CHARS,
    SmtWriter as SmtWriter,
    linear_names as linear_names,
    shared_subterms as shared_subterms,
    to_smtlib as to_smtlib,
)

#: Unary real functions the engine knows (abstracted by the solvers, see :mod:`symseed.core.ops`).
TRANSCENDENTAL = ops.names("fn")
#: Functions encoded exactly (algebraically) rather than abstracted.
ALGEBRAIC = ops.names("algebraic")
#: Rounding to a narrower float format (numpy float32/float16 arrays): abstracted by its
#: relative error bound, evaluated exactly.
ROUNDING = ops.names("round")


_TABLE: dict[tuple[Any, ...], Term] = {}
_NODES: list[Term] = []


#: (op, id of a, id of b) -> mk_cmp's result, and id of a -> mk_not's: a run builds the same
#: comparisons over and over (every run of a path), and these skip the folding and the key
_CMP_MEMO: dict[tuple[str, int, int], Term] = {}
_NOT_MEMO: dict[int, Term] = {}
#: (op, id of a, float) -> mk_cmp_float's result
_CMP_FLOAT_MEMO: dict[tuple[str, int, float], Term] = {}
#: (op, id of a, int) -> mk_cmp_int's result (apart from the floats': 1 and 1.0 are one key)
_CMP_INT_MEMO: dict[tuple[str, int, int], Term] = {}
#: (op, id of a, id of b) -> the result of mk_add, mk_sub, mk_mul, mk_idiv or mk_mod (folded), as
#: for mk_cmp
_ARITH_MEMO: dict[tuple[str, int, int], Term] = {}


def reset_table() -> None:
    """Forget every interned term (call between independent analyses to free memory)."""
    _TABLE.clear()
    _NODES.clear()
    _CONST_CACHE.clear()
    _CMP_MEMO.clear()
    _NOT_MEMO.clear()
    _CMP_FLOAT_MEMO.clear()
    _CMP_INT_MEMO.clear()
    _ARITH_INT_MEMO.clear()
    _ARITH_MEMO.clear()
    _VAR_MEMO.clear()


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


_VAR_MEMO: dict[tuple[str, str], Term] = {}


def mk_var(name: str, sort: str) -> Term:
    t = _VAR_MEMO.get((name, sort))
    if t is None:
        t = _VAR_MEMO[(name, sort)] = _intern("var", (name,), sort)
    return t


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
        return _intern("const", (int(value),), INT)  # type: ignore[call-overload]  # or a numpy integer
    if isinstance(value, Fraction):
        return _intern("const", (value,), REAL)
    f = float(value)  # type: ignore[arg-type]  # a number here; float() refuses the rest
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


def _memo(op: str, a: Term, b: Term, make: Callable[[Term, Term], Term]) -> Term:
    """``make(a, b)``, made once per (op, a, b): terms are interned, so ids name them."""
    key = (op, a.id, b.id)
    t = _ARITH_MEMO.get(key)
    if t is None:
        t = _ARITH_MEMO[key] = make(a, b)
    return t


def _memo_arith(op: str, a: Term, b: Term, unit: int, unit_on_left: bool) -> Term:
    return _memo(op, a, b, lambda x, y: _arith(op, x, y, unit, unit_on_left=unit_on_left))


def mk_add(a: Term, b: Term) -> Term:
    t = _ARITH_MEMO.get(("add", a.id, b.id))  # (:func:`_memo_arith`, without its calls)
    return _memo_arith("add", a, b, 0, True) if t is None else t


def mk_sub(a: Term, b: Term) -> Term:
    t = _ARITH_MEMO.get(("sub", a.id, b.id))
    return _memo_arith("sub", a, b, 0, False) if t is None else t


def mk_mul(a: Term, b: Term) -> Term:
    t = _ARITH_MEMO.get(("mul", a.id, b.id))
    return _memo_arith("mul", a, b, 1, True) if t is None else t


#: (op, id of a, int, whether the int is on the left) -> mk_arith_int's result
_ARITH_INT_MEMO: dict[tuple[str, int, int, bool], Term] = {}
_ARITH_MAKERS: dict[str, Callable[[Term, Term], Term]] = {"add": mk_add, "sub": mk_sub,
                                                          "mul": mk_mul}


def mk_arith_int(op: str, a: Term, value: int, left: bool) -> Term:
    """``mk_add``, ``mk_sub`` or ``mk_mul`` (``op``) of ``a`` and ``mk_const(value)`` for a
    Python int ``value`` (not a bool), the constant on the left if ``left`` (``x + 1``,
    ``1 - x``)."""
    key = (op, a.id, value, left)
    t = _ARITH_INT_MEMO.get(key)
    if t is None:
        c = mk_const(value)
        make = _ARITH_MAKERS[op]
        t = _ARITH_INT_MEMO[key] = make(c, a) if left else make(a, c)
    return t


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
    return _memo("idiv", a, b, _mk_idiv)


def _mk_idiv(a: Term, b: Term) -> Term:
    a, b = _as_num(a), _as_num(b)
    if a.sort == INT and b.sort == INT:
        return _intern("idiv", (a, b), INT)
    return mk_to_real(mk_floor(mk_div(a, b)))


def mk_mod(a: Term, b: Term) -> Term:
    """Python modulo ``a % b`` (result has the sign of ``b``)."""
    return _memo("mod", a, b, _mk_mod)


def _mk_mod(a: Term, b: Term) -> Term:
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


#: mk_cmp_int's and mk_arith_int's memos, read in place by the proxies' operators (no call when
#: the term is made already)
CMP_INT_MEMO = _CMP_INT_MEMO
ARITH_INT_MEMO = _ARITH_INT_MEMO


def mk_cmp_int(op: str, a: Term, value: int) -> Term:
    """``mk_cmp(op, a, mk_const(value))`` for a Python int ``value`` (not a bool: a program's
    ``i < self.width``)."""
    key = (op, a.id, value)
    t = _CMP_INT_MEMO.get(key)
    if t is None:
        t = _CMP_INT_MEMO[key] = mk_cmp(op, a, mk_const(value))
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
    return _junction("and", a, b, True)


def mk_or(a: Term, b: Term) -> Term:
    return _junction("or", a, b, False)


def _junction(op: str, a: Term, b: Term, unit: bool) -> Term:
    """``a op b``, folded where an operand is constant: the ``unit`` (True for and, False for
    or) gives the other operand, the other constant absorbs it."""
    if a.is_const:
        return b if bool(a.value) is unit else a
    if b.is_const:
        return a if bool(b.value) is unit else b
    return _intern(op, (a, b), BOOL)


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


def conjunction(lits: list[Term]) -> Term:
    out = mk_const(True)
    for lit in lits:
        out = mk_and(out, lit)
    return out
