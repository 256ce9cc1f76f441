"""symseed: symbolic state seeding for reinforcement learning.

Partition an environment's step function into its feasible execution paths, solve each path
condition for a concrete state, and start episodes from those states.
"""

from __future__ import annotations

from symseed.lifetime import quiet_interrupts_while_starting as _quiet_interrupts

_quiet_interrupts()  # the `symseed` command only: Ctrl-C while the modules below import

from typing import TYPE_CHECKING  # noqa: E402

from symseed.engine.raises import Raised  # noqa: E402
from symseed.engine.spec import Options, Var  # noqa: E402
from symseed.envs import register as _register_envs  # noqa: E402
from symseed.partitioning import Partition, Partitioning, UnknownPath, partition, partition_env  # noqa: E402
from symseed.seeding import SeedSet, SymSeedReset, coverage  # noqa: E402
from symseed.version import __version__  # noqa: E402

if TYPE_CHECKING:
    from symseed.agents.result import RunResult

__all__ = ["train", "partition", "partition_env", "Partitioning", "Partition", "Raised", "UnknownPath",
           "Var", "Options", "SeedSet", "SymSeedReset", "coverage", "__version__"]

_register_envs()


def train(env: str, algo: str, *, p_seed: float = 0.0, base: str = "uniform",
          budget: int | None = None,
          episodes: int | None = None, seed: int = 0, seeds: str | None = None,
          out: str | None = None, progress: bool = False, cache_dir: str | None = None,
          **config: object) -> RunResult:
    """Train ``algo`` on ``env`` with seeded starts (as ``symseed train``); return the RunResult.

    ``base``: where non-seeded episodes start (``uniform`` or ``standard``, the environment's
    own reset). ``budget`` is in environment steps, ``episodes`` in episodes (give one); ``seeds`` a
    ``symseed.seeds/1`` file (default: computed and cached); further keyword arguments are
    :class:`symseed.agents.RunConfig` fields (``hyperparams``, ``eval_every``, ...). With
    ``out``, run.json and config.yaml are written there. Imports the learners (and torch, for
    the SB3 algorithms) only when called.
    """
    from symseed.agents.run import train as _train

    return _train(env, algo, p_seed=p_seed, base=base, budget=budget, episodes=episodes, seed=seed,
                  seeds=seeds, out=out, progress=progress, cache_dir=cache_dir, **config)
