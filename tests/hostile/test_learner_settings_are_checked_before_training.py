"""Issue 17, classes 2 and 5: settings of the deep learners and of the environment got a Python
traceback (``learning_rate=-1``: torch's ValueError; ``n_steps=0``, ``batch_size=1``: SB3's
AssertionError; ``n_envs=0``: an IndexError; ``n_envs=x``: int()'s ValueError; ``slip=2``: the
constructor's ValueError), took the memory (``grid=[100000000, 40]``: an 89 GiB Q-table), or
trained nonsense with exit 0 (``gamma=5`` on SB3; a negative learning rate on the JAX learners,
gradient ascent). Each is now one line, exit 2, before any seed is computed or file written."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

import pytest

from symseed.agents.config import RunConfig, default_config
from symseed.agents.run import check_hyperparams_of
from symseed.cli import main
from symseed.errors import UsageError
from symseed.experiments import preset
from symseed.experiments.config import expand


def _train(tmp_path: Path, capsys: Any, *extra: str, env: str = "CartPole-v1",
           algo: str = "ppo") -> str:
    out = tmp_path / "run"
    budget = ["--budget", "200"] if algo not in ("q-learning", "cat-rl") else ["--episodes", "64"]
    assert main(["train", "--env", env, "--algo", algo, "--p-seed", "0", *budget, "--seed", "0",
                 "--out", str(out), "--no-progress", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert not out.exists()
    return err[0]


@pytest.mark.parametrize(("hyper", "message"), [
    ("learning_rate=-1", "ppo: hyperparameter 'learning_rate' must be a positive number or "
                         "'lin_<positive number>', got -1"),
    ("learning_rate='lin_-3'", "'learning_rate' must be a positive number"),
    ("gamma=5", "ppo: hyperparameter 'gamma' must be a discount in [0, 1], got 5"),
    ("n_steps=0", "ppo: hyperparameter 'n_steps' must be a positive whole number, got 0"),
    ("n_envs=0", "ppo: hyperparameter 'n_envs' must be a whole number in 1..4,096, got 0"),
    ("n_envs=x", "'n_envs' must be a whole number in 1..4,096, got 'x'"),
    ("n_envs=1e9", "'n_envs' must be a whole number in 1..4,096, got 1000000000.0"),
    ("policy=os.system", "ppo: hyperparameter 'policy' must be one of MlpPolicy, CnnPolicy, "
                         "MultiInputPolicy, got 'os.system'"),
])
def test_sb3_hyperparameters_outside_their_range(hyper: str, message: str, tmp_path: Path,
                                                 capsys: Any) -> None:
    line = _train(tmp_path, capsys, "--hyper", hyper)
    assert line == f"symseed: error: {message}" or message in line, line


def test_jax_learning_rate_is_checked_too(tmp_path: Path, capsys: Any) -> None:
    line = _train(tmp_path, capsys, "--impl", "jax", "--hyper", "learning_rate=-1")
    assert line == ("symseed: error: impl 'jax' ppo: hyperparameter 'learning_rate' must be a "
                    "positive number or 'lin_<positive number>', got -1"), line


@pytest.mark.skipif(importlib.util.find_spec("stable_baselines3") is None,
                    reason="needs the [rl] extra")
def test_sb3s_own_assertions_are_one_line(tmp_path: Path, capsys: Any) -> None:
    line = _train(tmp_path, capsys, "--hyper", "batch_size=1")
    assert line.startswith("symseed: error: ppo: bad hyperparameter: `batch_size` must be "
                           "greater than 1"), line


def test_an_env_kwarg_the_constructor_refuses(tmp_path: Path, capsys: Any) -> None:
    line = _train(tmp_path, capsys, "--env-kwarg", "slip=2", env="symseed/OfficeWorld1-v0",
                  algo="q-learning")
    assert line == ("symseed: error: cannot make environment 'symseed/OfficeWorld1-v0' with "
                    "env_kwargs {'slip': 2}: ValueError: OfficeWorld1-v0: slip must be a "
                    "probability in [0, 1], got 2"), line


@pytest.mark.parametrize(("algo", "hyper", "message"), [
    ("q-learning", "grid=[100000000,40]", "q-learning: hyperparameter grid [100000000, 40] "
     "makes 4,000,000,000 cells (100000000 x 40), more than the 10,000,000 a learner may hold "
     "in memory: give fewer bins"),
    ("cat-rl", "lattice=100000", "cat-rl: hyperparameter lattice [100000, 100000] makes "
     "10,000,000,000 cells"),
    ("q-learning", "grid=[1,2,3]", "q-learning: hyperparameter grid: 3 bins for the 2 state "
     "variables (p, v): give one count, or one per variable"),
])
def test_tabular_grids_that_cannot_be_held(algo: str, hyper: str, message: str,
                                           tmp_path: Path, capsys: Any) -> None:
    line = _train(tmp_path, capsys, "--hyper", hyper, env="symseed/SafariCar-v0", algo=algo)
    assert line.startswith(f"symseed: error: {message}"), line


def test_every_package_and_preset_setting_is_in_range() -> None:
    cells = {}
    for name in ("paper-quick", "paper-budget", "paper-full", "demo"):
        for spec in expand(preset(name)):
            c = spec.config
            cells[json.dumps([c["env_id"], c["algo"], c["impl"], c["hyperparams"],
                              c["eval_every"], c["eval_unit"]], sort_keys=True)] = c
    for c in cells.values():
        check_hyperparams_of(RunConfig.from_dict(dict(c)))


def test_schedules_and_sac_entropy_forms_are_accepted() -> None:
    for hp in ({"learning_rate": "lin_0.001", "clip_range": "lin_0.2"},):
        check_hyperparams_of(default_config("CartPole-v1", "ppo", hyperparams=hp))
    for ent in ("auto", "auto_0.1", 0.0):
        check_hyperparams_of(default_config("Pendulum-v1", "sac", hyperparams={"ent_coef": ent}))
    with pytest.raises(UsageError, match="'ent_coef' must be a number >= 0"):
        check_hyperparams_of(default_config("Pendulum-v1", "sac",
                                            hyperparams={"ent_coef": "auto_-1"}))
    check_hyperparams_of(default_config("Pendulum-v1", "sac",
                                        hyperparams={"train_freq": [1, "episode"],
                                                     "gradient_steps": -1}))


@pytest.mark.parametrize("impl", ["sb3", "jax"])
@pytest.mark.parametrize("net_arch", ["{'pi': 64, 'vf': 64}", "{'pi': [0], 'vf': [0]}", "[-3]",
                                      "[True]", "{}"])
def test_net_arch_is_positive_whole_numbers(impl: str, net_arch: str, tmp_path: Path,
                                            capsys: Any) -> None:
    """Layer sizes that are not lists of positive whole numbers were a TypeError (``{'pi': 64}``),
    torch's RuntimeError (``[-3]``), a ZeroDivisionError inside JAX (``{'pi': [0], ...}``) or a
    one-unit network trained with exit 0 (``[True]``)."""
    line = _train(tmp_path, capsys, "--impl", impl, "--hyper",
                  f"policy_kwargs={{'net_arch': {net_arch}}}")
    assert "hyperparameter policy_kwargs.net_arch must be a list of positive whole numbers" \
        in line and line.startswith("symseed: error: "), line


@pytest.mark.parametrize("impl", ["sb3", "jax"])
@pytest.mark.parametrize(("algo", "hyper", "message"), [
    ("ppo", ["n_steps=1000000000"], "hyperparameters n_envs x n_steps (the rollout held at once) "
     "must be at most 1,000,000 steps, got 8 x 1000000000"),
    ("a2c", ["n_envs=4096", "n_steps=1000"], "got 4096 x 1000"),
    ("dqn", ["buffer_size=1000000000000"], "hyperparameter 'buffer_size' must be a whole number "
     "in 1..10,000,000, got 1000000000000"),
])
def test_buffers_beyond_memory_are_refused(impl: str, algo: str, hyper: list[str],
                                           message: str, tmp_path: Path, capsys: Any) -> None:
    """A rollout or replay buffer of 10^9 steps was numpy's MemoryError (SB3) or XLA's
    "Out of memory allocating 2048000000000 bytes" (JAX), each a traceback."""
    extra = [a for h in hyper for a in ("--hyper", h)]
    line = _train(tmp_path, capsys, "--impl", impl, *extra, algo=algo)
    assert message in line and line.startswith("symseed: error: "), line


def test_the_jax_learners_check_their_ranges_from_python() -> None:
    """``symseed.agents.run`` of an impl 'jax' config went straight to the JAX learners, which
    trained a negative learning rate by gradient ascent."""
    from symseed.agents.jax.train import check_jax_config

    with pytest.raises(UsageError, match="'learning_rate' must be a positive number"):
        check_jax_config(default_config("CartPole-v1", "ppo", impl="jax", budget_steps=200,
                                        eval_unit="steps",
                                        hyperparams={"learning_rate": -1}))


@pytest.mark.parametrize(("field", "value", "says"), [
    ("hyperparams", {"alpha": "x"}, "hyperparameter 'alpha' must be a learning rate in (0, 1], "
                                    "got 'x'"),
    ("env_id", "Nope-v0", "no state bounds for environment id 'Nope-v0'"),
])
def test_a_config_file_s_bad_field_names_the_file(field: str, value: Any, says: str,
                                                  tmp_path: Path, capsys: Any) -> None:
    """A --config file's bad hyperparameter or environment was refused without naming the
    file (the line read as if a flag were wrong)."""
    data = default_config("symseed/BrakingCar-v0", "q-learning", p_seed=0.0, episodes=8,
                          seed=0).to_dict()
    data[field] = value
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps(data))
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "run"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"symseed: error: --config {str(cfg)!r}: "), err
    assert says in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.json"]
