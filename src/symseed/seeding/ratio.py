"""The seeded ratio chosen by the data: a bandit over ``p_seed`` (issue 19, part 2).

Instead of sweeping the ratio, a run with a ``+bandit`` strategy chooses it online, block by
block, as a teacher chooses tasks for a student in Teacher-Student Curriculum Learning
(Matiisen et al. 2017, its online algorithm with Boltzmann choice), with learning progress as
the reward (Graves et al. 2017 rescale it as below).

* The arms are the ratios :data:`ARMS` (0, 0.1, ..., 0.9: at 1 no episode starts from the
  base, and the reward below is measured on the base).
* The first block runs at the run's ``p_seed``; every later block at a drawn arm. A block is
  ``bandit_block`` episodes (in the order they end).
* The reward of a block is the progress on the distribution the run trains for, its base: the
  success rate of the block's episodes that started from the base, less that of the last block
  that had such episodes. A block with none, and the first, give no reward.
* As Graves et al., raw progress is rescaled by the history of progress so far: to 0 at or
  below its 20th percentile, 1 at or above its 80th, linearly between (0.5 while they are
  equal).
* Each arm keeps a moving average ``Q`` of its rescaled rewards (rate ``bandit_rate``, from
  0.5); an arm is drawn uniformly with probability ``bandit_explore``, else from the softmax
  of ``Q / bandit_temperature``.

The options are entries of :data:`symseed.seeding.strategies.OPTIONS`, the same for every
environment; none was tuned.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

#: the ratios the bandit chooses among
ARMS: tuple[float, ...] = tuple(i / 10 for i in range(10))
#: the percentiles of past progress that map to rewards 0 and 1
LOW_PERCENTILE, HIGH_PERCENTILE = 20.0, 80.0


class RatioBandit:
    """A Boltzmann bandit over :data:`ARMS` with learning-progress rewards (module docstring)."""

    def __init__(self, p_seed: float, options: Mapping[str, Any]) -> None:
        self.block = int(options["bandit_block"])
        self.explore = float(options["bandit_explore"])
        self.temperature = float(options["bandit_temperature"])
        self.rate = float(options["bandit_rate"])
        self.p = float(p_seed)
        self.arm: int | None = None  # the arm of the current block (None: the first block)
        self.q = np.full(len(ARMS), 0.5)
        self.pulls = np.zeros(len(ARMS), dtype=np.int64)
        self.progress: list[float] = []
        self._episodes = 0
        self._wins = 0
        self._base = 0
        self._last_rate: float | None = None
        self._rng = np.random.default_rng(0)  # replaced by the run's at its first draw
        self.blocks = 0

    def probabilities(self) -> np.ndarray:
        z = (self.q - self.q.max()) / self.temperature
        soft = np.exp(z) / np.exp(z).sum()
        probs: np.ndarray = (1.0 - self.explore) * soft + self.explore / len(ARMS)
        return probs

    def use(self, rng: np.random.Generator) -> float:
        """The ratio of the next draw; ``rng`` (the run's) chooses the arms."""
        self._rng = rng
        return self.p

    def observe(self, from_base: np.ndarray, successes: np.ndarray) -> None:
        """Episodes that ended, in order: whether each started from the base, and succeeded."""
        for base, ok in zip(np.asarray(from_base).tolist(), np.asarray(successes).tolist()):
            self._episodes += 1
            if base:
                self._base += 1
                self._wins += bool(ok)
            if self._episodes == self.block:
                self._end_block()

    def _end_block(self) -> None:
        if self._base:
            rate = self._wins / self._base
            if self._last_rate is not None and self.arm is not None:
                self._reward(self.arm, rate - self._last_rate)
            self._last_rate = rate
        self._episodes = self._wins = self._base = 0
        self.blocks += 1
        c = np.cumsum(self.probabilities())
        self.arm = min(int(np.searchsorted(c, self._rng.random() * c[-1], side="right")),
                       len(ARMS) - 1)
        self.pulls[self.arm] += 1
        self.p = ARMS[self.arm]

    def _reward(self, arm: int, progress: float) -> None:
        self.progress.append(progress)
        lo, hi = np.percentile(self.progress, [LOW_PERCENTILE, HIGH_PERCENTILE])
        x = 0.5 if hi <= lo else float(np.clip((progress - lo) / (hi - lo), 0.0, 1.0))
        self.q[arm] += self.rate * (x - self.q[arm])

    def stats(self) -> dict[str, Any]:
        """What the bandit did, for the run's record."""
        n = int(self.pulls.sum())
        mean = float(np.dot(self.pulls, ARMS) / n) if n else self.p
        return {"ratio_blocks": self.blocks, "ratio_pulls": self.pulls.tolist(),
                "ratio_mean": mean,
                "ratio_final": [round(float(x), 6) for x in self.probabilities()]}
