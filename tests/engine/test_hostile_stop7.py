"""Hostile tests of the time shares of ``partition(timeout=...)`` (each enumerated action gets an
equal share of the time left; explorers cut short resume to the deadline)."""

from __future__ import annotations

import math

import pytest

import symseed

STATE = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}
ACTION = {"a": [0, 1, 2]}


def coupled(x, y, a):
    for _ in range(5):
        x = x + 0.3 * math.sin(y * 3 + a) * x
        y = y - 0.2 * math.cos(x * 2 - a)
        if x * y > 0.3:
            return 1
    if y > x:
        return 2
    return 0


def _document(r: symseed.Partitioning) -> dict:
    doc = r.to_json()
    doc["stats"].pop("seconds")
    return doc


@pytest.mark.slow  # ~9 s: two analyses of ~4 s
def test_a_complete_run_under_a_timeout_is_the_run_without_one():
    """The contract: same inputs, the same document except ``stats.seconds``. A timeout long
    enough for the whole analysis must not change it: the share of the first action ends in
    the middle of a goal here (the whole run takes ~4 s, the first share is 5/3 s), and the goal
    asked again on resuming gives other witnesses."""
    whole = symseed.partition(coupled, STATE, ACTION)
    assert whole.complete
    timed = symseed.partition(coupled, STATE, ACTION, timeout=5.0 * max(1.0, whole.stats.seconds / 3.9))
    assert timed.complete
    assert _document(timed) == _document(whole)
