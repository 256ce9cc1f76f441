"""A variable's proxy once its run pinned it (``P[s]``, ``grid[x]``: ``__index__`` or
``hash``), on a run with ``plain_pins`` (:attr:`~.concolic.ConcolicRunner.plain_pins`).

Every later condition on the variable alone is decided by the pin (:meth:`~.tracer.Run.branch`
records no decision on it), so the proxy computes plainly with plain operands: exactly the
concrete values a :class:`~.proxy.SymNum` computes (``conc`` of the operands, the same Python
or numpy operation), without their terms (Taxi's ``decode(s)`` after ``P[s]``: six terms a run
made for nothing). With a symbolic operand it is a ``SymNum``. The path (its decisions) is the
same; what can read differently is a later condition where a value the pin decided meets
another symbolic one (``3 < u`` where the terms would say ``s % 4 < u``; and since the class is
a subclass, Python asks it first in ``x < s``, giving ``s > x``): the same condition on the
path, whose pin says ``s == 123``.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from math import isfinite as _isfinite  # unpatched: an analysis patches math.* with its models
from typing import Any

import numpy as np

from symseed.engine import proxy
from symseed.engine.proxy import _CMP_CONC, SymNum

__all__ = ["PinnedNum"]


def _plain_operand(o: Any) -> bool:
    """Whether a pinned proxy computes with ``o`` plainly: a Python number (a finite float: a
    symbolic value meets an infinite constant unsupported, :func:`_split`)."""
    to = type(o)
    return (to is int or to is bool or to is np.int64
            or ((to is float or to is np.float64) and _isfinite(o)))


def _pinned_binary(name: str, conc: Callable[[Any, Any], Any], reflected: bool
                   ) -> Callable[[PinnedNum, Any], Any]:
    symbolic = getattr(SymNum, name)

    def op(self: PinnedNum, o: Any) -> Any:
        if _plain_operand(o):
            return conc(o, self.c) if reflected else conc(self.c, o)
        return symbolic(self, o)
    op.__name__ = name
    return op


class PinnedNum(SymNum):
    """An integer variable's proxy after its run pinned it to its value (see the module)."""

    __slots__ = ()

    def __bool__(self) -> bool:
        return bool(self.c != 0)

    def __index__(self) -> int:
        return int(self.c)

    def __int__(self) -> int:
        return int(self.c)

    def __hash__(self) -> int:
        return hash(int(self.c))

    def __float__(self) -> float:
        return float(int(self.c))

    def __neg__(self) -> Any:
        return -self.c

    def __abs__(self) -> Any:
        return abs(self.c)

    def _plain(self) -> int:
        return int(self.c)

    def _plain_for_text(self) -> Any:
        return int(self.c)


for _name, _conc in (("add", operator.add), ("sub", operator.sub), ("mul", operator.mul),
                     ("truediv", operator.truediv), ("floordiv", operator.floordiv),
                     ("mod", operator.mod)):
    setattr(PinnedNum, f"__{_name}__", _pinned_binary(f"__{_name}__", _conc, False))
    setattr(PinnedNum, f"__r{_name}__", _pinned_binary(f"__r{_name}__", _conc, True))
for _name in ("lt", "le", "gt", "ge", "eq", "ne"):
    setattr(PinnedNum, f"__{_name}__", _pinned_binary(f"__{_name}__", _CMP_CONC[_name], False))


proxy.PINNED[:] = [PinnedNum]
