"""Python's garbage collector while an analysis runs.

An analysis allocates much that lives as long as it does (a deep program's decision tree has a
node and a dict or two per decision), and every collection walks what is still alive
again. So the objects older than the analysis are frozen for it (``gc.freeze``, undone after:
:func:`older_objects_frozen`); the youngest generation is collected every
:data:`YOUNG_THRESHOLD` allocations, not 700; and during the box pass of the enumeration mode
(:func:`in_batches`) nothing is collected automatically: a full collection every
:data:`BATCH` runs and at the end takes what the runs left, then what survives is frozen too,
so that it is walked once. Nothing is collected that would not be otherwise, only later (at most
:data:`BATCH` runs later). Left alone when the collector is disabled or something else froze
objects already.
"""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator

#: allocations between two collections of the youngest generation during an analysis
YOUNG_THRESHOLD = 10_000
#: runs of the box pass between two collections
BATCH = 256

#: whether the running analysis froze the objects older than it (and unfreezes them after)
_owned = [False]


@contextlib.contextmanager
def older_objects_frozen() -> Iterator[None]:
    """The objects that exist before the analysis left out of the collector's full collections
    while it runs, and the youngest generation collected less often."""
    if not gc.isenabled() or gc.get_freeze_count() or _owned[0]:
        yield
        return
    threshold = gc.get_threshold()
    gc.freeze()
    gc.set_threshold(max(threshold[0], YOUNG_THRESHOLD), *threshold[1:])
    _owned[0] = True
    try:
        yield
    finally:
        _owned[0] = False
        gc.set_threshold(*threshold)
        gc.unfreeze()


class Batches:
    """Counts the runs of a box pass: every :data:`BATCH`, a collection (:meth:`ran`)."""

    def __init__(self, active: bool) -> None:
        self.active = active
        self.runs = 0

    def ran(self) -> None:
        self.runs += 1
        if self.active and self.runs % BATCH == 0:
            _collect_and_freeze()


@contextlib.contextmanager
def in_batches() -> Iterator[Batches]:
    """No automatic collection while the box pass runs (within :func:`older_objects_frozen`,
    with the collector on): a full collection every :data:`BATCH` runs (``Batches.ran``) and at
    the end, what survives frozen."""
    active = _owned[0] and gc.isenabled()
    if active:
        gc.disable()
    try:
        yield Batches(active)
        if active:
            _collect_and_freeze()
    finally:
        if active:
            gc.enable()


def _collect_and_freeze() -> None:
    """Collect what is not frozen (what the analysis made since the last time), then freeze
    what survives."""
    gc.collect()
    gc.freeze()
