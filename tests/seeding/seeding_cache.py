"""Shared, session-cached partitionings and seed sets (each computed once per test process)."""

from __future__ import annotations

import functools

from symseed.seeding import make_seeds
from symseed.partitioning import partition_env


@functools.lru_cache(maxsize=None)
def partitioning_of(env_id: str):
    return partition_env(env_id)


@functools.lru_cache(maxsize=None)
def seeds_of(env_id: str, method: str = "noise", k: int = 20, seed: int = 0):
    return make_seeds(partitioning_of(env_id), k=k, method=method, seed=seed, env_id=env_id)
