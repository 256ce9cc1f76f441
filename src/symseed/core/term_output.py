"""Long terms as text: the subterms to print once under a name (so that text stays linear in
the size of the term graph) and the SMT-LIB output, which names them."""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

from symseed.core import ops
from symseed.core.term_graph import (
    BOOL,
    ConstValue,
    Term,
    Text,
    flat_text,
    fmt_const,
    postorder,
    size,
)

#: printed output (every root written out in full) longer than this many characters names its
#: shared subterms (:func:`linear_names`); shorter output stays self-contained
LINEAR_OUTPUT_CHARS = 100_000
#: ... and then every subterm used at least twice whose text is longer than this gets a name
LINEAR_NAME_CHARS = 60
#: what a conjunction adds to the length of its two operands' text, as linear_names counts it
_AND_LEN = 4 + len("and")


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
            defs.append(f"(define-fun {name} () {n.sort} {flat_text(memo[n.id])})")
            memo[n.id] = name
    return "".join(d + "\n" for d in defs) + "(assert " + flat_text(memo[t.id]) + ")"


class SmtWriter:
    """:func:`to_smtlib` of many conjunctions, each node's text made once however many of them
    share it (the conditions of a partitioning share most of their literals)."""

    __slots__ = ("_memo", "_full")

    def __init__(self) -> None:
        self._memo: dict[int, Text] = {}
        self._full: dict[int, int] = {}  # text length written out in full, as linear_names counts

    def conjunction(self, lits: Sequence[Term]) -> str | None:
        """The text of the left-nested conjunction of ``lits`` (``(and (and l1 l2) l3)``, as
        :func:`symseed.core.terms.conjunction` makes it) without making its terms; None when
        that conjunction folds (no literals, a constant one) or its text needs names."""
        if not lits or any(l.is_const for l in lits):
            return None
        if sum(self._full_length(l) for l in lits) + _AND_LEN * (len(lits) - 1) > LINEAR_OUTPUT_CHARS:
            return None
        texts = [self._flat(l) for l in lits]
        return ("(assert " + "(and " * (len(texts) - 1) + texts[0]
                + "".join(f" {x})" for x in texts[1:]) + ")")

    def _flat(self, t: Term) -> str:
        memo = self._memo
        if t.id not in memo:
            for n in postorder([t], memo):
                if n.id not in memo:
                    _smt_node(n, memo)
        text = memo[t.id]
        if not isinstance(text, str):
            text = memo[t.id] = flat_text(text)
        return text

    def _full_length(self, t: Term) -> int:
        full = self._full
        if t.id not in full:
            for n in postorder([t], full):
                if n.id not in full:
                    full[n.id] = _own_len(n) + sum(full[c.id] for c in n.children())
        return full[t.id]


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
