"""Python's garbage collector while an analysis runs.

An analysis allocates much that lives as long as it does (a deep program's decision tree has a
node and a dict or two per decision), and every collection walks what is still alive
again. So the objects older than the analysis are frozen for it (``gc.freeze``, undone after:
:func:`older_objects_frozen`); the youngest generation is collected every
:data:`YOUNG_THRESHOLD` allocations, not 700; and during the box pass of the enumeration mode
(:func:`in_batches`) nothing is collected automatically: a full collection every
:data:`BATCH` runs (counted over the analysis's box passes) and at the end of a pass takes what
the runs left, then what survives is frozen too, so that it is walked once. The collection at
the end of a pass is left out (what it would walk frozen as it is) when the analysis's latest
collection found no garbage: the runs then leave none that reference counting does not free
(a deep program's tree is most of what a collection walks, and all of it lives). Nothing is
collected that would not be otherwise, only later (at most :data:`BATCH` runs later, or when
the analysis ends). Left alone when the collector is disabled or something else froze objects
already.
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
#: the running analysis's box-pass runs since its latest collection, and whether that
#: collection found garbage (True before the first)
_since = [0]
_garbage = [True]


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
    _since[0], _garbage[0] = 0, True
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
        _since[0] += 1
        if self.active and _since[0] >= BATCH:
            _collect_and_freeze()


@contextlib.contextmanager
def in_batches() -> Iterator[Batches]:
    """No automatic collection while the box pass runs (within :func:`older_objects_frozen`,
    with the collector on): a full collection every :data:`BATCH` runs (``Batches.ran``) and at
    the end unless the latest found no garbage, what survives frozen."""
    active = _owned[0] and gc.isenabled()
    if active:
        gc.disable()
    try:
        yield Batches(active)
        if active and _garbage[0]:
            _collect_and_freeze()
        elif active:
            gc.freeze()
    finally:
        if active:
            gc.enable()


def _collect_and_freeze() -> None:
    """Collect what is not frozen (what the analysis made since the last time), then freeze
    what survives."""
    _garbage[0] = gc.collect() > 0
    _since[0] = 0
    gc.freeze()
