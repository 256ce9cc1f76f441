"""symseed: symbolic state seeding for reinforcement learning.

Partition an environment's step function into its feasible execution paths, solve each path
condition for a concrete state, and start episodes from those states.
"""

from __future__ import annotations

from symseed.engine.spec import Options, Var
from symseed.envs import register as _register_envs
from symseed.partitioning import Partition, Partitioning, UnknownPath, partition
from symseed.seeding import SeedSet, SymSeedReset, coverage

__version__ = "0.1.0"

__all__ = ["partition", "Partitioning", "Partition", "UnknownPath", "Var", "Options", "SeedSet",
           "SymSeedReset", "coverage", "__version__"]

_register_envs()
