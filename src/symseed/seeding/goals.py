"""What a k-step seed's plan must reach (``--goal``), and how deep plans go (``--horizon``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from symseed.errors import UsageError

#: the deepest plan a k-step seed may carry (:mod:`symseed.seeding.horizon`): composed path
#: conditions grow with every step (deeper goals need backward boxes, not implemented)
MAX_HORIZON = 5
#: the goals ``--goal`` names (besides ``reward>X``)
GOALS = ("success", "terminated")


@dataclass(frozen=True)
class Goal:
    """What a plan must reach: the step's ``terminated``, its success (``info["is_success"]``
    where the step gives it, else ``terminated``), or a reward above ``threshold``."""

    kind: str
    threshold: float | None = None

    @property
    def text(self) -> str:
        return f"reward>{self.threshold!r}" if self.kind == "reward" else self.kind


def parse_goal(text: Any) -> Goal:
    """``success``, ``terminated`` or ``reward>X`` (X a finite number); UsageError otherwise."""
    if not isinstance(text, str):
        raise UsageError(f"the goal must be success, terminated or reward>X, got {text!r}")
    if text in GOALS:
        return Goal(text)
    head, sep, rest = text.partition(">")
    if head.strip() == "reward" and sep:
        try:
            x = float(rest)
        except ValueError:
            x = math.nan
        if math.isfinite(x):
            return Goal("reward", x)
    raise UsageError(f"unknown goal {text!r}: use success, terminated or reward>X (X a finite "
                     "number, e.g. reward>100)")


def check_horizon(k: Any) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= MAX_HORIZON:
        raise UsageError(f"the horizon must be a whole number from 1 to {MAX_HORIZON} (deeper "
                         f"goals need backward boxes, not implemented), got {k!r}")
    return int(k)


#: the deepest plan of a backward k-step seed (:mod:`symseed.seeding.backward`): sets over a
#: grid of boxes, each plan found forward and replayed
MAX_BACKWARD_HORIZON = 1000


def check_backward_horizon(k: Any) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or \
            not 1 <= k <= MAX_BACKWARD_HORIZON:
        raise UsageError(f"the horizon of backward k-step seeds must be a whole number from 1 "
                         f"to {MAX_BACKWARD_HORIZON}, got {k!r}")
    return int(k)
