"""The bounds of a variable: one type and one validator, for the analysis' variables
(:class:`symseed.Var`) and an environment's state variables (:class:`symseed.envs.StateSpec`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from symseed.errors import BoundsError


@dataclass(frozen=True)
class Bounds:
    """The closed range ``[low, high]`` of a real or integer variable (ints when ``integer``).
    Build it with :func:`check_bounds`, which validates."""

    low: float | int
    high: float | int
    integer: bool = False

    def contains(self, x: float | int) -> bool:
        """Is ``x`` (a finite number) inside the range? (False for NaN.)"""
        return bool(self.low <= x <= self.high)


def check_bounds(name: str, low: Any, high: Any, integer: bool) -> Bounds:
    """The bounds of variable ``name``, or :class:`~symseed.errors.BoundsError` saying what is
    wrong (its ``problem`` names which check failed): a missing end, an end that is not finite,
    ``low > high``, or integer bounds that are not whole numbers."""
    for side, v in (("low", low), ("high", high)):
        if v is None:
            raise BoundsError(f"Bounds are required, got no {side} bound for {name!r}", "required")
        if not math.isfinite(float(v)):
            raise BoundsError(f"Bounds must be finite, got {side}={float(v)!r} for {name!r}", "finite")
    if low > high:
        raise BoundsError(f"Bounds are inverted, got low={low!r} > high={high!r} for {name!r}", "inverted")
    if integer:
        if int(low) != low or int(high) != high:
            raise BoundsError(f"Integer bounds must be whole numbers, got {low!r}..{high!r} for {name!r}",
                            "whole")
        return Bounds(int(low), int(high), True)
    return Bounds(float(low), float(high), False)
