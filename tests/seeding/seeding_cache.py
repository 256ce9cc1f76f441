"""Shared, session-cached partitionings and seed sets (each computed once per test process)."""

from __future__ import annotations

import functools

from symseed.partitioning import partition_env
from symseed.seeding import make_seeds


@functools.cache
def partitioning_of(env_id: str):
    return partition_env(env_id)


@functools.cache
def seeds_of(env_id: str, method: str = "noise", k: int = 20, seed: int = 0):
    return make_seeds(partitioning_of(env_id), k=k, method=method, seed=seed, env_id=env_id)
