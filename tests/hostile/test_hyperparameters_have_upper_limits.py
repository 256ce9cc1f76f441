"""Issue 17: hyperparameters had lower limits only. A typo took the memory or the hours:
``policy_kwargs={'net_arch': [6400000]}`` (a 6.4 M-unit layer, torch's allocator), ``n_epochs``
or ``gradient_steps`` of 10^9 (a run that repeats one update for days), ``batch_size`` of 10^12,
a tabular ``batch`` of 10^8 lockstep episodes (10^8 environments). Each is now refused before any
work, in one line naming the hyperparameter, its limit and the value, whether it comes from
``--hyper``, a ``--config`` file or a sweep file (one check: ``check_hyperparams_of``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from symseed.agents.config import default_config
from symseed.agents.run import check_hyperparams_of
from symseed.errors import UsageError

CASES = [
    ("CartPole-v1", "ppo", {"policy_kwargs": {"net_arch": [6400000]}},
     "ppo: hyperparameter policy_kwargs.net_arch must have layers at most 10,000 wide, got "
     "[6400000]"),
    ("CartPole-v1", "ppo", {"policy_kwargs": {"net_arch": {"pi": [64], "vf": [64] * 101}}},
     "must have at most 100 hidden layers (101 given)"),
    ("CartPole-v1", "dqn", {"policy_kwargs": {"net_arch": [10000, 10000, 10000]}},
     "must have at most 100,000,000 weights between its hidden layers (200,000,000 given)"),
    ("CartPole-v1", "ppo", {"n_epochs": 10**9},
     "ppo: hyperparameter 'n_epochs' must be a whole number in 1..1,000, got 1000000000"),
    ("Pendulum-v1", "sac", {"gradient_steps": 10**9},
     "sac: hyperparameter 'gradient_steps' must be a whole number in 1..1,000, or -1, got "
     "1000000000"),
    ("CartPole-v1", "dqn", {"batch_size": 10**12},
     "dqn: hyperparameter 'batch_size' must be a whole number in 1..1,000,000, got "
     "1000000000000"),
    ("Pendulum-v1", "td3", {"policy_delay": 0},
     "td3: hyperparameter 'policy_delay' must be a whole number in 1..1,000, got 0"),
    ("symseed/SafariCar-v0", "q-learning", {"batch": 10**8},
     "q-learning: hyperparameter 'batch' must be a whole number in 1..4,096, got 100000000"),
    ("symseed/SafariCar-v0", "cat-rl", {"batch": 5000},
     "cat-rl: hyperparameter 'batch' must be a whole number in 1..4,096, got 5000"),
]


@pytest.mark.parametrize(("env", "algo", "hyper", "message"), CASES,
                         ids=[c[3][:40] for c in CASES])
def test_absurd_values_are_refused_naming_the_limit(env: str, algo: str, hyper: dict[str, object],
                                                    message: str) -> None:
    with pytest.raises(UsageError) as e:
        check_hyperparams_of(default_config(env, algo, hyperparams=hyper))
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_the_jax_learners_share_the_limits() -> None:
    with pytest.raises(UsageError, match=r"^impl 'jax' ppo: hyperparameter policy_kwargs"
                                         r"\.net_arch must have layers at most 10,000 wide"):
        check_hyperparams_of(default_config("CartPole-v1", "ppo", impl="jax",
                                            hyperparams={"policy_kwargs":
                                                         {"net_arch": [6400000]}}))


def test_the_limits_themselves_are_accepted() -> None:
    check_hyperparams_of(default_config("CartPole-v1", "ppo", hyperparams={
        "n_epochs": 1000, "n_steps": 1000, "batch_size": 1000,
        "policy_kwargs": {"net_arch": [10000, 10000]}}))
    check_hyperparams_of(default_config("Pendulum-v1", "sac", hyperparams={
        "gradient_steps": 1000}))
    check_hyperparams_of(default_config("symseed/SafariCar-v0", "q-learning", eval_every=4096,
                                        hyperparams={"batch": 4096}))


def test_a_config_file_goes_through_the_same_check(tmp_path: Path) -> None:
    from symseed.cli.train import config_from_file

    path = tmp_path / "c.yaml"
    path.write_text("env_id: CartPole-v1\nalgo: ppo\nbudget_steps: 200\nhyperparams:\n"
                    "  policy_kwargs: {net_arch: [6400000]}\n")
    with pytest.raises(UsageError, match="net_arch must have layers at most 10,000 wide"):
        check_hyperparams_of(config_from_file(str(path)))


def test_a_sweep_file_goes_through_the_same_check(tmp_path: Path) -> None:
    from symseed.experiments.config import SweepConfig, SweepConfigError, expand

    path = tmp_path / "s.yaml"
    path.write_text("name: s\nruns: 1\np_seeds: [0]\ndefaults: {budget_steps: 200}\ngrid:\n"
                    "  - envs: [CartPole-v1]\n    algos: [ppo]\n"
                    "    hyperparams: {n_epochs: 1000000000}\n")
    with pytest.raises(SweepConfigError, match=r"grid\[0\] \(CartPole-v1, ppo\): ppo: "
                                               r"hyperparameter 'n_epochs' must be a whole "
                                               r"number in 1\.\.1,000"):
        expand(SweepConfig.load(path))
