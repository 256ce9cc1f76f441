"""SMT-LIB text back to terms: :func:`parse_smtlib` is the inverse of
:func:`symseed.core.terms.to_smtlib` (one ``(assert ...)``, after the ``(define-fun ...)`` of the
shared subterms of a large condition)."""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from symseed.core import ops, terms as T
from symseed.errors import UsageError

#: SMT-LIB heads of the ops that :func:`~symseed.core.terms.to_smtlib` writes as applications
#: (``-`` is both ``sub`` and ``neg``: told apart by the operand count; n-ary ones fold left)
_HEADS = {op.smtlib: op.name for op in ops.OPS.values()
          if op.smt_text is None and op.name not in ("neg", "pow")}
#: float formats by (exponent bits, significand bits), inside ``fp.to_real``
_FORMATS = {op.rounding[2:]: op.name for op in ops.OPS.values() if op.rounding is not None}


def _tokens(text: str) -> list[str]:
    return text.replace("(", " ( ").replace(")", " ) ").split()


def _sexpr(tokens: list[str], i: int) -> tuple[Any, int]:
    if tokens[i] == "(":
        out = []
        i += 1
        while tokens[i] != ")":
            item, i = _sexpr(tokens, i)
            out.append(item)
        return out, i + 1
    return tokens[i], i + 1


def parse_smtlib(text: str, sorts: Mapping[str, str]) -> T.Term:
    """The boolean term of the text :func:`~symseed.core.terms.to_smtlib` writes: one
    ``(assert ...)``, after a ``(define-fun NAME () SORT ...)`` per shared subterm.

    ``sorts`` maps each variable name to ``"real"`` or ``"int"``.
    """
    toks = _tokens(text)
    forms: list[Any] = []
    i = 0
    try:
        while i < len(toks):
            form, i = _sexpr(toks, i)
            forms.append(form)
    except IndexError:
        raise UsageError(f"unbalanced SMT-LIB condition: {text[:80]!r}") from None
    last = forms[-1] if forms else None
    if not (isinstance(last, list) and len(last) == 2 and last[0] == "assert"):
        raise UsageError(f"a partition's smtlib must be one (assert ...), got {text[:80]!r}")
    defined: dict[str, T.Term] = {}
    for d in forms[:-1]:
        if not (isinstance(d, list) and len(d) == 5 and d[0] == "define-fun"
                and isinstance(d[1], str) and d[2] == []):
            raise UsageError("a partition's smtlib is (define-fun NAME () SORT ...) forms, then "
                             f"one (assert ...), got {_flat(d)[:80]!r}")
        defined[d[1]] = _build(d[4], sorts, defined)
    return _build(last[1], sorts, defined)


def _flat(e: Any) -> str:
    return e if isinstance(e, str) else "(" + " ".join(_flat(x) for x in e) + ")"


def _build(e: Any, sorts: Mapping[str, str], defined: Mapping[str, T.Term]) -> T.Term:
    if isinstance(e, str):
        if e in defined:
            return defined[e]
        if len(e) > 2 and e[0] == e[-1] == "|":  # a quoted symbol: |pos[0]|
            e = e[1:-1]
        if e in ("true", "false"):
            return T.mk_const(e == "true")
        if e in sorts:
            return T.mk_var(e, T.INT if sorts[e] == "int" else T.REAL)
        try:
            return T.mk_const(int(e)) if e.lstrip("-").isdigit() else T.mk_const(Fraction(e))
        except ValueError:
            raise UsageError(f"unknown name {e!r} in a partition's smtlib (state and action "
                             f"variables: {', '.join(sorts)})") from None
    if not e:
        raise UsageError("empty expression in a partition's smtlib")
    head = e[0]
    if isinstance(head, list):  # ((_ to_fp 8 24) RNE x) inside fp.to_real
        raise UsageError(f"unsupported SMT-LIB expression {e!r}")
    if head == "fp.to_real":
        inner = e[1]
        eb, sb = int(inner[0][2]), int(inner[0][3])
        fmt = _FORMATS.get((eb, sb))
        if fmt is None:
            raise UsageError(f"unsupported float format ({eb}, {sb}) in a partition's smtlib")
        return T.mk_round(fmt, _build(inner[2], sorts, defined))
    args = [_build(a, sorts, defined) for a in e[1:]]
    if head == "-" and len(args) == 1:
        return T.mk_neg(args[0])
    name = _HEADS.get(head)
    if name is None:
        raise UsageError(f"unsupported SMT-LIB operator {head!r} in a partition's smtlib")
    if ops.OPS[name].arity != 2:
        return T.mk(name, *args)
    out = args[0]
    for a in args[1:]:
        out = T.mk(name, out, a)
    return out


def split_and(t: T.Term) -> list[T.Term]:
    """The conjuncts of a (nested) conjunction."""
    if t.op == "and":
        return split_and(t.args[0]) + split_and(t.args[1])
    if t.is_const and t.value is True:
        return []
    return [t]
