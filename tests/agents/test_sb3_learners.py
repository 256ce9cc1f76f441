"""Stable-Baselines3's learners learn the optimal policy of tiny tasks (assertions on the
greedy policy): DQN, PPO, A2C on the chain (always right), SAC, TD3 on the bandit (u = x/2)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from symseed.agents.sb3 import SB3Learner  # noqa: E402

from agent_toys import CHAIN_N, make_task, session_for  # noqa: E402

NET = {"net_arch": [32]}
CHAIN = {
    "dqn": ({"learning_starts": 200, "train_freq": 4, "exploration_fraction": 0.3,
             "learning_rate": 1e-3, "target_update_interval": 100, "batch_size": 32,
             "policy_kwargs": NET, "gamma": 0.9}, 2500),
    "ppo": ({"n_steps": 128, "batch_size": 64, "n_epochs": 4, "learning_rate": 3e-3,
             "gamma": 0.9, "policy_kwargs": NET}, 2048),
    "a2c": ({"n_steps": 16, "learning_rate": 3e-3, "gamma": 0.9, "policy_kwargs": NET}, 1600),
}
BANDIT = {
    "sac": ({"learning_starts": 100, "batch_size": 64, "learning_rate": 3e-3, "train_freq": 2,
             "policy_kwargs": {"net_arch": [32, 32]}}, 500),
    "td3": ({"learning_starts": 100, "batch_size": 64, "learning_rate": 3e-3, "train_freq": 2,
             "noise_type": "normal", "noise_std": 0.3,
             "policy_kwargs": {"net_arch": [32, 32]}}, 500),
}


def _trained(task_name, table, algo, seed=0):
    """The learner of ``algo`` trained on the toy task with its hyperparameters and steps."""
    task = make_task(task_name)
    hyper, steps = table[algo]
    learner = SB3Learner(task, hyper, seed=seed, algo=algo)
    session = session_for(task, steps=steps)
    learner.train(session)
    return learner, session, steps


@pytest.mark.parametrize("algo", sorted(CHAIN))
def test_learns_chain_policy(algo):
    learner, session, steps = _trained("chain", CHAIN, algo)
    x = np.arange(CHAIN_N - 1, dtype=np.float32)[:, None]
    assert learner.greedy(x, x / (CHAIN_N - 1)).tolist() == [1] * (CHAIN_N - 1)
    assert session.steps == steps and session.episodes_done > 0


@pytest.mark.parametrize("algo", sorted(BANDIT))
def test_learns_bandit_policy(algo):
    learner, session, steps = _trained("bandit", BANDIT, algo)
    x = np.linspace(-0.9, 0.9, 7, dtype=np.float32)[:, None]
    u = learner.greedy(x, x)[:, 0]
    assert np.abs(u - x[:, 0] / 2).max() < 0.15, u
    assert session.episodes_done == steps  # one step per episode


def test_bad_hyperparameter_is_a_usage_error():
    from symseed.errors import UsageError

    task = make_task("chain")
    with pytest.raises(UsageError, match="dqn: bad hyperparameter"):
        SB3Learner(task, {"no_such_option": 1}, seed=0, algo="dqn").train(
            session_for(task, steps=10))


def test_training_leaves_no_log_folder(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    task = make_task("chain")
    SB3Learner(task, {"n_steps": 16, "policy_kwargs": NET}, seed=0, algo="a2c").train(
        session_for(task, steps=32))
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("SB3-")] == []
