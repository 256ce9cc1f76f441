"""Text of many paths at once: a printer shared by every condition of a partitioning writes each
literal as a fresh printer per literal does (the former ``to_infix``), its SMT-LIB is
``to_smtlib`` of the conjunction, and the returns' arrays come from a memo without changing their
``repr``."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from symseed.core import ops, terms as T
from symseed.core.term_graph import _infix_node, flat_text
from symseed.partitioning.paths import PathText, _repr, jsonable

_CMPS = ["lt", "le", "gt", "ge", "eq", "ne"]
_ARITH = ["add", "sub", "mul", "neg", "floor", "cos", "ite", "idiv", "mod"]


def _reference_infix(t: T.Term, names: dict[int, str]) -> str:
    """The one-term printer that InfixPrinter replaced: a fresh walk of ``t`` per call, the
    named nodes below ``t`` by name."""
    memo: dict[int, tuple[T.Text, int]] = {}
    stop = {i for i in names if i != t.id}
    for n in T.postorder([t], stop):
        memo[n.id] = (names[n.id], 9) if n.id in stop else _infix_node(n, memo)
    return flat_text(memo[t.id][0])


@st.composite
def _arith(draw, depth: int = 3) -> T.Term:
    if depth == 0 or draw(st.integers(0, 4)) == 0:
        leaf = draw(st.sampled_from(["x", "y", "k", "c", "c"]))
        if leaf == "c":
            return T.mk_const(draw(st.sampled_from([0, 1, 2, -3, 0.5, -0.25, 0.1])))
        return T.mk_var(leaf, T.INT if leaf == "k" else T.REAL)
    op = draw(st.sampled_from(_ARITH))
    a, b, c = (draw(_arith(depth - 1)) for _ in range(3))
    if op == "ite":
        return T.mk_ite(T.mk_cmp("lt", a, b), b, c)
    if op in ("idiv", "mod"):
        k = T.mk_var("k", T.INT)
        return T.mk(op, T.mk_add(k, T.mk_floor(a)), T.mk_const(draw(st.integers(1, 5))))
    return T.mk(op, *[a, b][: ops.OPS[op].arity])


@st.composite
def _literal(draw) -> T.Term:
    t = T.mk_cmp(draw(st.sampled_from(_CMPS)), draw(_arith()), draw(_arith()))
    shape = draw(st.integers(0, 5))
    if shape == 0:
        return T.mk_not(t)
    if shape == 1:
        return T.mk_or(t, T.mk_cmp("gt", draw(_arith()), T.mk_const(0)))
    return t


_literals = st.lists(_literal(), min_size=1, max_size=12)


@settings(max_examples=80, deadline=None)
@given(lits=_literals, order=st.randoms(use_true_random=False))
def test_one_printer_writes_each_literal_as_a_fresh_printer_does(lits, order):
    shared = T.shared_subterms(lits, min_uses=2, min_size=2)
    names = {t.id: f"e{i + 1}" for i, t in enumerate(shared)}
    printer = T.InfixPrinter(names)
    terms = lits + shared
    shuffled = list(terms)
    order.shuffle(shuffled)
    texts = {t.id: printer.text(t) for t in shuffled}
    assert [texts[t.id] for t in terms] == [_reference_infix(t, names) for t in terms]
    assert [printer.text(t) for t in terms] == [texts[t.id] for t in terms]  # asked again
    assert [T.to_infix(t) for t in lits] == [_reference_infix(t, {}) for t in lits]


@settings(max_examples=80, deadline=None)
@given(lits=_literals)
def test_the_shared_writer_writes_to_smtlib_of_the_conjunction(lits):
    text = PathText()
    first = [text.smtlib(lits[:i]) for i in range(1, len(lits) + 1)]
    assert first == [T.to_smtlib(T.conjunction(lits[:i])) for i in range(1, len(lits) + 1)]
    assert text.smtlib(lits) == first[-1]


def test_a_conjunction_that_needs_names_or_folds_is_left_to_to_smtlib():
    x = T.mk_var("x", T.REAL)
    lits = []
    for _ in range(300):  # written out in full: about 2.8 MB, so it names its shared subterms
        x = T.mk_add(x, T.mk_const(0.001))
        lits.append(T.mk_cmp("le", x, T.mk_const(5.0)))
    writer = T.SmtWriter()
    assert writer.conjunction(lits) is None
    assert writer.conjunction([lits[0], T.mk_const(True)]) is None
    assert writer.conjunction([]) is None
    text = PathText()
    for ls in (lits, [lits[0], T.mk_const(True)], [lits[3], T.mk_const(False)], []):
        assert text.smtlib(ls) == T.to_smtlib(T.conjunction(ls))
    assert "(define-fun " in text.smtlib(lits)


_arrays = st.one_of(
    st.builds(lambda v, s: np.array(v, dtype=np.uint8).reshape(s),
              st.lists(st.integers(0, 255), min_size=6, max_size=6),
              st.sampled_from([(6,), (2, 3), (1, 2, 3)])),
    st.builds(lambda v: np.array(v), st.lists(st.floats(allow_nan=True), max_size=4)),
    st.builds(lambda v: np.array(v, dtype=np.int64), st.lists(st.integers(-5, 5), max_size=3)),
    st.just(np.array([[0.5, 1.0]], dtype=np.float32)),
)
_leaves = st.one_of(_arrays, st.integers(), st.floats(allow_nan=False), st.text(max_size=4),
                    st.booleans(), st.none(), st.just(np.int64(3)))
_values = st.recursive(_leaves, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.lists(inner, max_size=3).map(tuple),
    st.dictionaries(st.text(max_size=3), inner, max_size=3)), max_leaves=10)


@settings(max_examples=150, deadline=None)
@given(x=_values)
def test_the_repr_of_what_a_step_returns_is_python_s(x):
    reprs: dict = {}
    assert _repr(x, reprs) == repr(x)
    assert _repr(x, reprs) == repr(x)  # its arrays now from the memo
    assert jsonable(x, {}) == jsonable(x)


def test_arrays_equal_in_bytes_but_not_in_type_keep_their_own_text():
    reprs: dict = {}
    a = np.zeros(2, dtype=np.int64)
    b = np.zeros(2, dtype=np.float64)  # the same 16 zero bytes
    c = np.zeros((1, 2), dtype=np.int64)
    assert [_repr({"o": v}, reprs) for v in (a, b, c)] == [repr({"o": v}) for v in (a, b, c)]


def test_a_container_inside_itself_is_left_to_repr():
    loop: list = [1]
    loop.append(loop)
    obs = {"image": np.ones(2), "loop": loop}
    assert _repr(obs, {}) == repr(obs)
