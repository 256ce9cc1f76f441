"""Bitwise operators (``&``, ``|``, ``^``, ``<<``, ``>>``) on symbolic integers, as arithmetic
terms: a constant mask's bits by floor division and modulo (two's-complement bits of negative
integers too), shifts by a constant as products and floor divisions."""

from __future__ import annotations

from symseed.core import terms as T
from symseed.engine.tracer import unsupported

#: a constant mask with more set bits than this is refused (each bit is one div/mod term)
MAX_MASK_BITS = 64


def and_const(t: T.Term, mask: int, sym: str) -> T.Term:
    """``t & mask`` for a constant ``mask``: bit i of ``t`` is ``(t // 2**i) % 2``."""
    if mask < 0:  # t & mask == t - (t & ~mask), ~mask >= 0
        return T.mk_sub(t, and_const(t, ~mask, sym))
    if bin(mask).count("1") > MAX_MASK_BITS:
        raise unsupported(f"bitwise {sym} of a symbolic integer with a mask of more than "
                          f"{MAX_MASK_BITS} set bits")
    if mask & (mask + 1) == 0:  # 2**k - 1: one modulo
        return T.mk_mod(t, T.mk_const(mask + 1)) if mask else T.mk_const(0)
    out = T.mk_const(0)
    i = 0
    while mask >> i:
        if (mask >> i) & 1:
            bit = T.mk_mod(T.mk_idiv(t, T.mk_const(2**i)) if i else t, T.mk_const(2))
            out = T.mk_add(out, T.mk_mul(T.mk_const(2**i), bit) if i else bit)
        i += 1
    return out


def bitwise_term(sym: str, ta: T.Term, tb: T.Term, ca: int, cb: int) -> T.Term:
    """The term of ``a sym b`` for integer terms ``ta``, ``tb`` (values ``ca``, ``cb``), at
    least one of them symbolic; what has no such term is refused."""
    if sym in ("<<", ">>"):
        if tb.variables():
            raise unsupported(f"a shift ({sym}) by a symbolic amount")
        if cb < 0:
            raise ValueError("negative shift count")
        return T.mk_mul(ta, T.mk_const(2**cb)) if sym == "<<" else T.mk_idiv(ta, T.mk_const(2**cb))
    if ta.variables() and tb.variables():
        raise unsupported(f"bitwise {sym} of two symbolic integers")
    (t, m) = (ta, cb) if ta.variables() else (tb, ca)
    land = and_const(t, m, sym)
    if sym == "&":
        return land
    if sym == "|":  # t | m == t + m - (t & m)
        return T.mk_sub(T.mk_add(t, T.mk_const(m)), land)
    return T.mk_sub(T.mk_add(t, T.mk_const(m)), T.mk_mul(T.mk_const(2), land))  # ^
