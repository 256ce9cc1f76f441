"""Finite state bounds, declared once per environment, and the validation of given states."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.core.bounds import Bounds, check_bounds
from symseed.errors import BoundsError, EnvStateError


@dataclass(frozen=True)
class StateSpec:
    """The state variables of an environment and their finite bounds.

    ``names[i]`` ranges over ``[low[i], high[i]]`` (both ends included); ``integer[i]`` says
    whether it takes only integer values (then ``low[i]`` and ``high[i]`` are ints). The order is
    the order of the entries of ``env.unwrapped.state``.
    """

    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    integer: tuple[bool, ...]
    #: each variable's :class:`~symseed.core.bounds.Bounds` (derived from the fields above)
    bounds: tuple[Bounds, ...] = field(init=False, repr=False, compare=False)
    #: int (every variable integer), float (every variable real) or None (mixed)
    _kind: type | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = tuple(self.names)
        n = len(names)
        if not (len(self.low) == len(self.high) == len(self.integer) == n):
            raise ValueError("StateSpec: names, low, high and integer must have the same length")
        if len(set(names)) != n:
            raise ValueError(f"StateSpec: duplicate variable names in {names}")
        integer = tuple(bool(i) for i in self.integer)
        bounds = []
        for name, lo, hi, is_int in zip(names, self.low, self.high, integer, strict=True):
            try:
                bounds.append(check_bounds(name, lo, hi, is_int))
            except BoundsError as e:
                headline = (f"integer variable {name!r} needs integer bounds" if e.problem == "whole"
                            else f"bounds of {name!r} must be finite with low <= high")
                raise ValueError(f"StateSpec: {headline} ({e})") from None
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "low", tuple(b.low for b in bounds))
        object.__setattr__(self, "high", tuple(b.high for b in bounds))
        object.__setattr__(self, "integer", integer)
        object.__setattr__(self, "bounds", tuple(bounds))
        kind = int if all(integer) else float if not any(integer) else None
        object.__setattr__(self, "_kind", kind)

    def validate(self, state: Any, env_name: str, *, bounds: bool = True
                 ) -> tuple[float | int, ...]:
        """Return ``state`` as a tuple of plain Python numbers, or raise :class:`EnvStateError`.

        ``state`` is a flat sequence (tuple, list, 1-d array) in the order of :attr:`names`, or a
        mapping from every name to its value. Integer variables accept integral floats (2.0).
        ``bounds=False``: a state the environment itself reached, which may lie past the bounds
        (CartPole's velocities are unbounded): finite numbers of the right kinds, any value.
        """
        if bounds and type(state) is tuple and len(state) == len(self.names):
            fast = self._validate_plain(state)
            if fast is not None:
                return fast
        expected = f"{len(self.names)} values ({', '.join(self.names)})"
        if isinstance(state, Mapping):
            missing = [n for n in self.names if n not in state]
            unknown = [k for k in state if k not in self.names]
            if missing or unknown:
                problems = []
                if missing:
                    problems.append(f"missing {', '.join(map(repr, missing))}")
                if unknown:
                    problems.append(f"unknown {', '.join(map(repr, unknown))}")
                raise EnvStateError(
                    f"{env_name}: state mapping has {'; '.join(problems)}; expected {expected}"
                )
            values = [state[n] for n in self.names]
        else:
            if isinstance(state, (str, bytes)):
                raise EnvStateError(f"{env_name}: state must be {expected}, got {state!r}")
            try:
                ndim = np.ndim(state)
            except ValueError:  # ragged nesting
                ndim = -1
            if ndim != 1:
                shape = np.shape(state) if ndim >= 0 else "ragged"
                raise EnvStateError(
                    f"{env_name}: state must be a flat sequence of {expected}, "
                    f"got shape {shape}: {state!r}"
                )
            values = list(state)
            if len(values) != len(self.names):
                raise EnvStateError(
                    f"{env_name}: state must have {expected}, got {len(values)}: {state!r}"
                )
        return tuple(self._check_value(env_name, i, x, bounds) for i, x in enumerate(values))

    def _validate_plain(self, state: tuple[Any, ...]) -> tuple[float | int, ...] | None:
        """The common case, fast (every reset of a seeded environment comes here): a tuple of
        Python floats/ints inside the bounds. None: anything else, for the general path."""
        kind = self._kind
        if kind is float:  # every variable real: Python floats inside the bounds pass as they are
            for x, lo, hi in zip(state, self.low, self.high):
                if type(x) is not float or not lo <= x <= hi:  # (NaN fails the comparison)
                    return None
            return state
        if kind is int:
            for x, lo, hi in zip(state, self.low, self.high):
                if type(x) is not int or not lo <= x <= hi:
                    return None
            return state
        out: list[float | int] = []
        for x, lo, hi, is_int in zip(state, self.low, self.high, self.integer):
            t = type(x)
            if t is not float and t is not int:
                return None
            if not lo <= x <= hi:  # also False for NaN
                return None
            if is_int:
                if t is float and x != int(x):
                    return None
                out.append(int(x))
            else:
                out.append(float(x))
        return tuple(out)

    def _check_value(self, env_name: str, i: int, x: Any, bounds: bool = True) -> float | int:
        name, lo, hi = self.names[i], self.low[i], self.high[i]
        where = f"{env_name}: state variable {name!r}"
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
            raise EnvStateError(f"{where} = {x!r} is not a real number")
        value: float | int = float(x)
        if not math.isfinite(value):
            raise EnvStateError(f"{where} = {value!r} is not a finite number")
        if self.integer[i]:
            if value != int(value):
                raise EnvStateError(f"{where} = {value!r} is not an integer")
            value = int(value)
        if bounds and not self.bounds[i].contains(value):
            raise EnvStateError(f"{where} = {value!r} is outside [{lo!r}, {hi!r}]")
        return value
