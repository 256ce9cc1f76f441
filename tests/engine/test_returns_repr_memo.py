"""The repr memo of ``to_json`` (arrays inside returned objects) must give each array its own
repr: arrays with equal bytes and shape but different structured (or void) dtypes share
``dtype.str`` (``|V8``), so a memo keyed by it prints one array's fields for another."""

from __future__ import annotations

import numpy as np

from symseed.partitioning.paths import PathText, jsonable

ARRAYS = [
    np.zeros(2, dtype=[("a", "<i4"), ("b", "<i4")]),
    np.zeros(2, dtype=[("x", "<f4"), ("y", "<f4")]),
    np.zeros(2, dtype="V8"),
]


def test_structured_arrays_with_equal_bytes_keep_their_own_repr():
    text = PathText()
    got = [text.returns({"k": a}) for a in ARRAYS]
    assert got == [jsonable({"k": a}) for a in ARRAYS] == [repr({"k": a}) for a in ARRAYS]


def test_a_deeply_nested_list_in_a_dict_is_printed_as_repr_prints_it():
    """``repr`` of a dict holding a list nested 400 deep works; the memo's walk must too."""
    nested: list = [0]
    for _ in range(400):
        nested = [nested]
    assert PathText().returns({"n": nested}) == repr({"n": nested})
