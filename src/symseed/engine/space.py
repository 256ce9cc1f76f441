"""The input space of one exploration: the symbolic variables (state, action, and the random
draws met so far), their bounds as a box for the numeric searches and as literals for the
solver, and points moved into it (a start, a solver's model, a clamp)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from fractions import Fraction
from math import isfinite, isnan  # unpatched: an analysis patches math.* with its models

from symseed.core import terms as T
from symseed.engine.concolic import Point
from symseed.engine.literals import Bounds
from symseed.engine.spec import Var
from symseed.solvers import numeric


class InputSpace:
    """The box of ``symbolic`` (a list the runner extends with the draws it meets: call
    :meth:`refresh` after)."""

    def __init__(self, symbolic: list[Var]) -> None:
        self.symbolic = symbolic
        self.refresh()

    def refresh(self) -> None:
        """Recompute the box and bound literals from the variables."""
        self.box = numeric.Box(
            tuple(v.name for v in self.symbolic),
            tuple(_low(v) for v in self.symbolic),
            tuple(_high(v) for v in self.symbolic),
            tuple(v.type == "int" for v in self.symbolic),
        )
        self.bounds = self._bound_literals()
        self.box_bounds: Bounds = {n: (lo, hi) for n, lo, hi in zip(self.box.names, self.box.low, self.box.high)}
        #: id of a node of the explorer's tree (it lives as long as the space) -> the variable
        #: bounds that the simple literals (``x <= c``) of its prefix leave
        self.prefix_boxes: dict[int, Bounds] = {}

    def _bound_literals(self) -> list[T.Term]:
        out = []
        for v in self.symbolic:
            sort = T.INT if v.type == "int" else T.REAL
            x = T.mk_var(v.name, sort)
            lo: int | float = _ilow(v) if v.type == "int" else _low(v)
            hi: int | float = _ihigh(v) if v.type == "int" else _high(v)
            out.append(T.mk_cmp("ge", x, T.mk_const(lo)))
            out.append(T.mk_cmp("le", x, T.mk_const(hi)))
        return [b for b in out if not b.is_const]

    def initial_point(self) -> Point:
        pt: Point = {}
        for v in self.symbolic:
            if v.type == "int":
                pt[v.name] = (_ilow(v) + _ihigh(v)) // 2
            else:
                pt[v.name] = numeric.midpoint(_low(v), _high(v))
        return pt

    def inside(self, point: Point) -> Point:
        """The point with every variable moved into its bounds (and finite): witnesses lie in
        their bounds, always."""
        out = dict(point)
        for v in self.symbolic:
            if v.name not in out:  # a draw the point does not give: its default
                continue
            x = out[v.name]
            if v.type == "int":
                out[v.name] = min(max(int(x), _ilow(v)), _ihigh(v))
            else:
                lo, hi = _low(v), _high(v)
                x = float(x)
                out[v.name] = numeric.midpoint(lo, hi) if isnan(x) else min(max(x, lo), hi)
        return out

    def check_inside(self, point: Point) -> None:
        for v in self.symbolic:
            if v.name not in point:  # a draw not made on this path
                continue
            x = point[v.name]
            ok = (_ilow(v) <= x <= _ihigh(v)) if v.type == "int" else (
                isfinite(x) and _low(v) <= x <= _high(v))
            if not ok:  # an engine bug: never report such a witness
                raise AssertionError(f"internal error: witness {v.name}={x!r} outside its bounds "
                                     f"[{v.low!r}, {v.high!r}]")

    def point_from_model(self, model: Mapping[str, Fraction | int | bool]) -> Point:
        """A solver's model as a point of the box (variables it leaves out: the start's)."""
        pt: Point = {}
        for v in self.symbolic:
            val = model.get(v.name)
            if val is None:
                pt[v.name] = self.initial_point()[v.name]
            elif v.type == "int":
                pt[v.name] = min(max(int(val), _ilow(v)), _ihigh(v))
            else:
                try:
                    x = float(Fraction(val))
                except OverflowError:
                    x = math.inf if Fraction(val) > 0 else -math.inf
                pt[v.name] = min(max(x, _low(v)), _high(v))
        return pt


def _low(v: Var) -> float:
    assert v.low is not None  # a symbolic variable has bounds
    return float(v.low)


def _high(v: Var) -> float:
    assert v.high is not None
    return float(v.high)


def _ilow(v: Var) -> int:
    assert v.low is not None
    return int(v.low)


def _ihigh(v: Var) -> int:
    assert v.high is not None
    return int(v.high)
