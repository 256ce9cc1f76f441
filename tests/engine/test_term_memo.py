"""The memoised term constructors (``mk_cmp``, ``mk_not``, ``mk_cmp_float``) give exactly the
terms the plain constructors give, and forget them with the table (ids restart)."""

from __future__ import annotations

from fractions import Fraction

from hypothesis import given, settings, strategies as st

from symseed.core import terms as T

_OPS = ["lt", "le", "gt", "ge", "eq", "ne"]


@settings(max_examples=60, deadline=None)
@given(op=st.sampled_from(_OPS), c=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False))
def test_float_comparison_is_the_comparison_with_the_constant(op: str, c: float) -> None:
    x = T.mk_var("x_memo", T.REAL)
    t = T.mk_cmp_float(op, x, c)
    assert t is T.mk_cmp(op, x, T.mk_const(c)) is T.mk_cmp_float(op, x, c)
    assert (t.op, t.args[0], t.args[1].value) == (op, x, Fraction(c))
    assert T.mk_not(t) is T.mk_not(t) and T.mk_not(T.mk_not(t)) is t


def test_memos_are_cleared_with_the_table() -> None:
    old_nodes = list(T._NODES)
    old_table = dict(T._TABLE)
    try:
        T.reset_table()
        x = T.mk_var("x", T.REAL)
        a = T.mk_cmp_float("le", x, 0.5)
        T.reset_table()
        y = T.mk_var("y", T.REAL)  # takes x's id in the new table
        b = T.mk_cmp_float("le", y, 0.5)
        assert y.id == x.id and b.args[0] is y and a.args[0] is x
        assert T.node(b.id) is b and T.mk_not(b).args[0] is y
    finally:  # the other tests' interned terms stay valid
        T.reset_table()
        T._NODES.extend(old_nodes)
        T._TABLE.update(old_table)
