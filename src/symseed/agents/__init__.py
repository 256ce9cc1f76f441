"""Learners and one training run: tabular Q-learning, CAT-RL and Stable-Baselines3's DQN, PPO,
A2C, SAC and TD3, all measured the same way (:mod:`symseed.agents.metrics`,
:mod:`symseed.agents.evaluation`).

    from symseed.agents import default_config, run
    result = run(default_config("symseed/SafariCar-v0", "q-learning", p_seed=0.5, episodes=500))

The paper's "A3C" is asynchronous; Stable-Baselines3 has only its synchronous variant A2C, which
is what ``a2c`` runs. Nothing here imports torch until an SB3 algorithm is trained.
"""

from __future__ import annotations

from symseed.agents.config import ALGOS, PAPER_PAIRS, RunConfig, default_config
from symseed.agents.result import RunResult
from symseed.agents.run import run

__all__ = ["ALGOS", "PAPER_PAIRS", "RunConfig", "RunResult", "default_config", "run"]
