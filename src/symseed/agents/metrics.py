"""What every run records while it trains, the same for every strategy and algorithm.

* :class:`TrainLog`: per training episode its accumulated reward, length, success
  (``info["is_success"]``), where it started (a partition id, or -1 for a uniform start) and the
  environment step at which it ended.
* :class:`VisitCounter`: how often each cell of the environment's visit grid was entered (the
  start state of every episode and the state after every step), for the columns of the paper's
  Table I (distinct states, max / mean / std of the visit frequencies) and the heatmaps of Fig. 7.

The visit grids (:data:`VISIT_GRIDS`) are fixed per environment and independent of the
learner's own discretisation, so every algorithm is counted on the same cells:

=================================  ==============================================================
environment                        cells (bins over the state bounds of ``symseed.envs.state_spec``)
=================================  ==============================================================
symseed/SafariCar-v0               p: 360 (0.01 wide), v: 140 (0.001)
symseed/BrakingCar(Continuous)-v0  v: 150 (0.1 m/s), p: 100 (0.1 m)
symseed/OfficeWorld1/2/3-v0        the integer lattice itself: 27 x 27 x 2 x 2
CartPole-v1                        x: 24 (0.2), x_dot: 20 (0.3), theta: 21 (0.02 rad),
                                   theta_dot: 20 (0.35)
Pendulum-v1                        theta: 64 (angle normalised into [-pi, pi)), theta_dot: 64
MountainCar(Continuous)-v0         position: 180 (0.01), velocity: 140 (0.001)
Acrobot-v1                         16 per variable
toy-text ids (FrozenLake, ...)     the integer lattice itself: one cell per state s
other ids                          20 bins per real variable, the lattice for integer ones
=================================  ==============================================================

Values outside the bounds are counted in the nearest edge cell (only Pendulum's unwrapped angle
leaves its bounds, and it is wrapped instead).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.envs.spec import StateSpec
from symseed.errors import UsageError


@dataclass(frozen=True)
class Grid:
    """Equal-width bins over [low, high] per variable (``wrap``: periodic, e.g. an angle)."""

    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    bins: tuple[int, ...]
    wrap: tuple[bool, ...] = ()
    _any_wrap: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.wrap:
            object.__setattr__(self, "wrap", (False,) * len(self.names))
        if not (len(self.names) == len(self.low) == len(self.high) == len(self.bins)
                == len(self.wrap)):
            raise ValueError("Grid: names, low, high, bins and wrap must have the same length")
        if any(b < 1 for b in self.bins):
            raise ValueError(f"Grid: bins must be >= 1, got {self.bins}")
        object.__setattr__(self, "_any_wrap", bool(any(self.wrap)))

    @property
    def size(self) -> int:
        return int(np.prod(self.bins))

    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(low, cells per unit, largest cell index, strides, wrap), computed once."""
        cache = self.__dict__.get("_cache")
        if cache is None:
            low = np.array(self.low, dtype=np.float64)
            width = np.array(self.high, dtype=np.float64) - low
            bins = np.array(self.bins, dtype=np.int64)
            strides = np.r_[np.cumprod(bins[::-1])[::-1][1:], 1].astype(np.int64)
            scale = bins / np.where(width > 0, width, 1.0)
            cache = (low, scale, (bins - 1).astype(np.float64), strides,
                     np.array(self.wrap, dtype=bool))
            object.__setattr__(self, "_cache", cache)
        return cache

    def _scaled(self, states: np.ndarray) -> np.ndarray:
        """The states (B, d) in cell units from ``low``, wrapped and clamped to the cells."""
        low, scale, top, _, wrap = self._arrays()
        u: np.ndarray = (np.asarray(states, dtype=np.float64) - low) * scale
        if self._any_wrap:
            u = np.where(wrap, np.mod(u, top + 1), u)
        np.maximum(u, 0.0, out=u)
        np.minimum(u, top, out=u)
        return u

    def cell_coords(self, states: np.ndarray) -> np.ndarray:
        """Integer cell coordinates (B, d) of states (B, d)."""
        # truncation: floor of the non-negative cell coordinate
        cells: np.ndarray = self._scaled(states).astype(np.int64)
        return cells

    def flat(self, states: np.ndarray) -> np.ndarray:
        """Flat cell indices (B,) of states (B, d)."""
        # the cell coordinates (as cell_coords) dotted with the strides, in exact integers
        flat: np.ndarray = self._scaled(states).astype(np.int64) @ self._arrays()[3]
        return flat

    def to_json(self) -> dict[str, Any]:
        return {"names": list(self.names), "low": list(self.low), "high": list(self.high),
                "bins": list(self.bins)}


#: the most cells a learner's grid may have: a tabular learner holds a value per cell and
#: action (10 million cells of 3 actions: 240 MB), CAT-RL a leaf index per cell
MAX_GRID_CELLS = 10_000_000


def lattice_or_bins(spec: StateSpec, real_bins: int | list[int] | tuple[int, ...],
                    what: str = "grid") -> Grid:
    """A grid over a state spec: integer variables on their lattice, real ones in bins
    (UsageError naming ``what``, the hyperparameter, for a count per variable that does not
    match the state, or more than :data:`MAX_GRID_CELLS` cells)."""
    if isinstance(real_bins, int):
        real_bins = [real_bins] * len(spec.names)
    if len(real_bins) != len(spec.names):
        raise UsageError(f"{what}: {len(real_bins)} bins for the {len(spec.names)} state "
                         f"variables ({', '.join(spec.names)}): give one count, or one per "
                         "variable")
    bins, low, high = [], [], []
    for lo, hi, is_int, b in zip(spec.low, spec.high, spec.integer, real_bins, strict=True):
        if is_int:  # cells centred on the integers lo..hi
            low.append(lo - 0.5)
            high.append(hi + 0.5)
            bins.append(int(hi - lo + 1))
        else:
            low.append(float(lo))
            high.append(float(hi))
            bins.append(int(b))
    cells = math.prod(bins)
    if cells > MAX_GRID_CELLS:
        raise UsageError(f"{what} {list(real_bins)} makes {cells:,} cells ({' x '.join(map(str, bins))}), "
                         f"more than the {MAX_GRID_CELLS:,} a learner may hold in memory: give "
                         "fewer bins")
    return Grid(spec.names, tuple(low), tuple(high), tuple(bins))


_VISIT_BINS: dict[str, tuple[int, ...]] = {
    "symseed/SafariCar-v0": (360, 140),
    "symseed/BrakingCar-v0": (150, 100),
    "symseed/BrakingCarContinuous-v0": (150, 100),
    "CartPole-v1": (24, 20, 21, 20),
    "Pendulum-v1": (64, 64),
    "MountainCar-v0": (180, 140),
    "MountainCarContinuous-v0": (180, 140),
    "Acrobot-v1": (16, 16, 16, 16),
}
_WRAP: dict[str, tuple[bool, ...]] = {"Pendulum-v1": (True, False)}

#: the documented visit grid of each environment id (see the module docstring)
VISIT_GRIDS = _VISIT_BINS


def visit_grid(env_id: str, spec: StateSpec) -> Grid:
    """The visit grid of an environment (:data:`VISIT_GRIDS`; 20 bins per real variable else)."""
    grid = lattice_or_bins(spec, list(_VISIT_BINS.get(env_id, (20,) * len(spec.names))))
    wrap = _WRAP.get(env_id)
    if wrap:
        grid = Grid(grid.names, grid.low, grid.high, grid.bins, wrap)
    return grid


class VisitCounter:
    """Counts of visited grid cells (dense, buffered: adding is a copy into a buffer)."""

    _BUFFER = 1 << 14

    def __init__(self, grid: Grid) -> None:
        self.grid = grid
        self.counts = np.zeros(grid.size, dtype=np.int64)
        # the states themselves are buffered, and their cells found a buffer at a time
        self._buf = np.empty((self._BUFFER, len(grid.names)), dtype=np.float64)
        self._n = 0

    def add(self, states: np.ndarray) -> None:
        """Count states (B, d)."""
        n = len(states)
        if n == 0:
            return
        if self._n + n > self._BUFFER:
            self._flush()
            if n > self._BUFFER:
                self.counts += np.bincount(self.grid.flat(states), minlength=self.grid.size)
                return
        self._buf[self._n:self._n + n] = states
        self._n += n

    def add_one(self, state: Sequence[float]) -> None:
        self.add(np.asarray(state, dtype=np.float64).reshape(1, -1))

    def _flush(self) -> None:
        if self._n:
            cells = self.grid.flat(self._buf[: self._n])
            self.counts += np.bincount(cells, minlength=self.grid.size)
            self._n = 0

    def dense(self) -> np.ndarray:
        """The count of every cell (flat, the grid's order)."""
        self._flush()
        return self.counts

    def to_json(self) -> dict[str, Any]:
        """The ``visits`` entry of ``symseed.run/1``: stats over visited cells, sparse counts."""
        self._flush()
        nz = np.flatnonzero(self.counts)
        freq = self.counts[nz]
        coords = np.stack(np.unravel_index(nz, self.grid.bins), axis=1) if len(nz) else \
            np.zeros((0, len(self.grid.bins)), dtype=np.int64)
        return {
            "grid": self.grid.to_json(),
            "distinct": int(len(nz)),
            "max_freq": int(freq.max()) if len(freq) else 0,
            "mean_freq": float(freq.mean()) if len(freq) else 0.0,
            "std_freq": float(freq.std()) if len(freq) else 0.0,
            "cells": coords.tolist(),
            "counts": freq.tolist(),
        }


@dataclass
class TrainLog:
    """Per-episode training records (plain lists, in the order the episodes ended)."""

    episode_reward: list[float] = field(default_factory=list)
    episode_length: list[int] = field(default_factory=list)
    episode_success: list[bool] = field(default_factory=list)
    episode_start: list[int] = field(default_factory=list)
    episode_end_step: list[int] = field(default_factory=list)

    def add(self, reward: float, length: int, success: bool, start: int, end_step: int) -> None:
        self.episode_reward.append(float(reward))
        self.episode_length.append(int(length))
        self.episode_success.append(bool(success))
        self.episode_start.append(int(start))
        self.episode_end_step.append(int(end_step))

    def __len__(self) -> int:
        return len(self.episode_reward)

    def to_json(self) -> dict[str, list[Any]]:
        for r in self.episode_reward:
            if not math.isfinite(r):
                raise ValueError(f"non-finite episode reward {r!r}")
        return {
            "episode_reward": list(self.episode_reward),
            "episode_length": list(self.episode_length),
            "episode_success": list(self.episode_success),
            "episode_start": list(self.episode_start),
            "episode_end_step": list(self.episode_end_step),
        }


def start_code(source: int | str | None) -> int:
    """A reset's ``info["symseed"]`` as recorded: the partition id, or -1 for a start of the
    base (``"uniform"`` or ``"standard"``)."""
    if source is None or source in ("uniform", "standard"):
        return -1
    return int(source)
