"""The analysis leaves Python's garbage collector as it found it: the objects older than the
analysis are frozen while it runs (``gc.freeze``) and unfrozen after, unless the collector is
off or something else froze objects already."""

import gc

import symseed


def step(x, a):
    if x + a > 3:
        return 1
    return 0


def partition():
    return symseed.partition(step, state={"x": range(0, 5)}, action={"a": [0, 1]},
                             mode="enumerate")


def test_nothing_stays_frozen_and_the_partitions_are_the_same_whatever_the_collector():
    assert gc.get_freeze_count() == 0
    plain = partition()
    assert gc.get_freeze_count() == 0 and gc.isenabled()
    gc.disable()
    try:
        off = partition()
        assert not gc.isenabled() and gc.get_freeze_count() == 0
    finally:
        gc.enable()
    keep = [object()]
    gc.freeze()  # someone else's: left alone
    try:
        frozen = gc.get_freeze_count()
        again = partition()
        assert gc.get_freeze_count() > frozen // 2  # still frozen (less what the run freed)
    finally:
        gc.unfreeze()
    del keep
    conds = [{(tuple(p.action.items()), p.condition) for p in r.partitions} for r in (plain, off, again)]
    assert conds[0] == conds[1] == conds[2] and len(conds[0]) >= 2


def cyclic_step(x, a):
    junk: list = []
    junk.append(junk)  # a cycle: only the collector frees it
    return step(x, a)


def full_collections(fn):
    """The full collections made while ``fn`` runs, and what each found."""
    found = []

    def seen(phase, info):
        if phase == "stop" and info["generation"] == 2:
            found.append(info["collected"])

    gc.callbacks.append(seen)
    try:
        fn()
    finally:
        gc.callbacks.remove(seen)
    return found


def test_a_pass_ends_with_a_collection_only_while_the_runs_leave_garbage():
    # two explorers (a = 0, 1), a box pass each: the first pass's collection finds nothing
    # in runs that leave no cycle, so the second pass freezes what it made without a walk
    assert full_collections(partition) == [0]
    both = full_collections(lambda: symseed.partition(
        cyclic_step, state={"x": range(0, 5)}, action={"a": [0, 1]}, mode="enumerate"))
    assert len(both) == 2 and all(n > 0 for n in both)
