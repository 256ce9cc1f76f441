"""Hostile test: a seed file 'path' that is an integer is refused, not opened as a file
descriptor (``open(5)`` reads fd 5 and closes it: a RunConfig with ``seeds_file: 5`` closed
one of the process's descriptors, pytest's capture among them)."""

from __future__ import annotations

import contextlib
import os

import pytest

from symseed.errors import UsageError
from symseed.seeding import SeedSet


def test_hostile_an_integer_seed_file_is_refused_and_no_descriptor_closed() -> None:
    r, w = os.pipe()
    try:
        os.write(w, b"{}")
        os.close(w)  # the reader sees the end of the data (no hang)
        with pytest.raises(UsageError):
            SeedSet.load(r)  # type: ignore[arg-type]
        os.fstat(r)  # still open
    finally:
        for fd in (r, w):
            with contextlib.suppress(OSError):
                os.close(fd)
