"""Session fixtures of the seeding tests (the cache itself is in seeding_cache.py)."""

from __future__ import annotations

import pytest

from seeding_cache import partitioning_of, seeds_of


@pytest.fixture(scope="session")
def safari():
    return partitioning_of("symseed/SafariCar-v0")


@pytest.fixture(scope="session")
def safari_seeds():
    return seeds_of("symseed/SafariCar-v0")
