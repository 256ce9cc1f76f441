"""JAX learners of the deep algorithms (DQN, PPO, A2C, SAC, TD3) on the JAX ports of the
environments, every run of a cell in one jit-compiled, vmapped program.

    from symseed.agents.jax import run, train_batch
    results = train_batch([config.replace(seed=i) for i in range(16)])   # one program

Needs the ``[jax]`` extra (jax, rejax, gymnax). :mod:`.hyperparams` maps the SB3
hyperparameters of ``symseed/agents/configs/<algo>.yaml`` onto rejax (the mapping is in its
docstring) and :mod:`.algos` holds the rejax algorithms it configures;
:mod:`.ports` is the environment interface and the recording wrapper; :mod:`.train` the batched
program and its records (the same ``symseed.run/1`` results as the SB3 path).
"""

from __future__ import annotations

from symseed.agents.jax.train import JAX_ALGOS, cell_key, check_jax_config, run, train_batch

__all__ = ["JAX_ALGOS", "cell_key", "check_jax_config", "run", "train_batch"]
