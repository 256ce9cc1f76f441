"""The evaluation of the tabular learners: both protocols rolled out together on dynamics that
draw no noise give exactly what one rollout per protocol gives."""

from __future__ import annotations

import numpy as np
import pytest

from symseed.agents import default_config
from symseed.agents.evaluation import Evaluator, paper_eval_states
from symseed.agents.run import make_task
from symseed.agents.tabular import QLearning


def _learner_with_random_q(env_id: str, seed: int) -> tuple[QLearning, Evaluator]:
    config = default_config(env_id, "q-learning", p_seed=0.0, episodes=10)
    task = make_task(config, None)
    learner = QLearning(task, config.hyperparams, seed)
    learner.q[:] = np.random.default_rng(seed).normal(size=learner.q.shape)
    return learner, Evaluator(task, paper_eval_states(env_id), 10)


@pytest.mark.parametrize("env_id", ["symseed/SafariCar-v0", "symseed/BrakingCar-v0",
                                    "CartPole-v1", "symseed/OfficeWorld1-v0"])
@pytest.mark.parametrize("seed", [0, 1])
def test_rolling_both_protocols_together_changes_nothing(env_id, seed, monkeypatch):
    learner, evaluator = _learner_with_random_q(env_id, seed)
    dyn = learner.task.dynamics
    assert dyn is not None and dyn.deterministic is (env_id != "symseed/OfficeWorld1-v0")
    together = evaluator(learner, 100, 1000)
    monkeypatch.setattr(dyn, "deterministic", False)
    apart = evaluator(learner, 100, 1000)
    assert together == apart
    assert [e["protocol"] for e in together] == ["paper10", "standard"]
    assert [e["n"] for e in together] == [len(evaluator.paper_states), 10]


def test_office_world_slip_is_noise_so_its_protocols_keep_their_own_seeds():
    """With the slip (the default), the protocols' episodes draw from their own fixed noise
    seeds: rolled out together they would meet other slips."""
    config = default_config("symseed/OfficeWorld2-v0", "q-learning", p_seed=0.0, episodes=10)
    dyn = make_task(config, None).dynamics
    assert dyn is not None and not dyn.deterministic
    slip_free = default_config("symseed/OfficeWorld2-v0", "q-learning", p_seed=0.0, episodes=10,
                               env_kwargs={"slip": 0.0})
    dyn0 = make_task(slip_free, None).dynamics
    assert dyn0 is not None and dyn0.deterministic
