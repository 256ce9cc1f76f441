"""Seeding: from partitions to initial states, and the ``SymSeedReset`` wrapper.

    from symseed.seeding import Seed, SeedSet, make_seeds, seeds_for_env, StartDistribution, \
        uniform_state, SymSeedReset, coverage, Coverage

* :func:`make_seeds` turns a partitioning into a :class:`SeedSet` (witnesses, plus ``k`` states
  per partition sampled by ``noise`` or ``walk``, each confirmed by a replay of the step);
  :func:`seeds_for_env` partitions an environment and samples, cached on disk.
* :class:`StartDistribution` mixes seeds (probability ``p_seed``, a partition uniformly, then a
  seed) with uniform states over the bounds; :class:`SymSeedReset` applies it on every reset.
* :func:`coverage` counts the partitions a batch of states hits.
* :func:`make_horizon_seeds` (:mod:`symseed.seeding.horizon`): k-step seeds, states whose plan
  of k actions reaches a goal at step k and not before, computed backward from the partitions.
"""

from __future__ import annotations

from symseed.seeding.coverage import Coverage, coverage
from symseed.seeding.distribution import StartDistribution, uniform_state
from symseed.seeding.horizon import make_horizon_seeds
from symseed.seeding.make import DEFAULT_K, DEFAULT_NOISE, METHODS, make_seeds, seeds_for_env
from symseed.seeding.seedset import Seed, SeedSet
from symseed.seeding.wrapper import SymSeedReset

__all__ = [
    "DEFAULT_K",
    "DEFAULT_NOISE",
    "METHODS",
    "Coverage",
    "Seed",
    "SeedSet",
    "StartDistribution",
    "SymSeedReset",
    "coverage",
    "make_horizon_seeds",
    "make_seeds",
    "seeds_for_env",
    "uniform_state",
]
