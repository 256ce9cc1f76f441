"""Fixtures of the agents tests (the tiny tasks themselves are in agent_toys.py)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def seed_cache(tmp_path_factory):
    """One seed cache for the whole session: each environment is partitioned once."""
    return tmp_path_factory.mktemp("seed-cache")
