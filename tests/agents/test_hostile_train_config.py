"""Hostile tests of ``symseed train --config FILE``: every bad field is one line, exit 2, and
nothing is written."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main

BASE = ("env_id: symseed/SafariCar-v0\nalgo: q-learning\nepisodes: 10\neval_every: 5\n"
        "eval_episodes: 2\n")


@pytest.mark.parametrize("extra, message", [
    ("p_seed: 0.5\nseeds_file: 5\n", "seeds_file"),
    ("seeds_file: [a.json]\n", "seeds_file"),
    ("hyperparams: {alpha: x}\n", "alpha"),
    ("hyperparams: {gamma: [1]}\n", "gamma"),
])
def test_hostile_config_field_of_the_wrong_type_is_one_line(extra: str, message: str,
                                                            tmp_path: Path, capsys: Any) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text(BASE + extra)
    out = tmp_path / "o"
    code = main(["train", "--config", str(cfg), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_hostile_hyper_flag_of_the_wrong_type_is_one_line(tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "o"
    code = main(["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed",
                 "0", "--seed", "0", "--episodes", "10", "--hyper", "epsilon_decay=fast",
                 "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1 and "epsilon_decay" in err[0], err
    assert not out.exists()


def test_hostile_default_out_differs_between_implementations() -> None:
    """Without --out, a run with --impl jax and the same run with SB3 wrote to one folder: the
    second silently replaced the first's run.json."""
    from symseed.agents import default_config
    from symseed.cli.train import _default_out

    sb3 = default_config("CartPole-v1", "dqn", budget_steps=100)
    jax = sb3.replace(impl="jax")
    assert _default_out(sb3) != _default_out(jax)
    assert _default_out(sb3) == _default_out(sb3.replace(impl="sb3"))


def test_hostile_numbers_as_yaml_text_still_work() -> None:
    """YAML 1.1 reads ``1e-3`` as text; the learners took float('1e-3') before the check."""
    from symseed.agents.tabular import HYPERPARAMS, check_hyperparams

    check_hyperparams("q-learning", {"alpha": "1e-3", "batch": 64.0, "grid": [60, 40]},
                      HYPERPARAMS)


@pytest.mark.parametrize("algo", ["q-learning", "cat-rl"])
@pytest.mark.parametrize("name, bad, good", [
    ("alpha", [-5, 0, 1.5], [1e-6, 0.1, 1]),
    ("gamma", [-0.1, 1.01], [0, 0.99, 1]),
    ("epsilon_start", [-1, 2], [0, 1]),
    ("epsilon_min", [-0.01, 1.5], [0, 0.05]),
    ("epsilon_decay", [0, -0.5, 1.001], [0.5, 1]),
])
def test_hostile_tabular_hyperparameter_out_of_range_is_refused(algo: str, name: str,
                                                                 bad: list, good: list) -> None:
    from symseed.agents import catrl, tabular
    from symseed.errors import UsageError

    known = tabular.HYPERPARAMS if algo == "q-learning" else catrl.HYPERPARAMS
    for v in good:
        tabular.check_hyperparams(algo, {name: v}, known)
    for v in bad:
        with pytest.raises(UsageError, match=rf"{algo}: hyperparameter '{name}' must be .*got {v}"):
            tabular.check_hyperparams(algo, {name: v}, known)


def test_hostile_negative_learning_rate_stops_train_before_any_output(tmp_path: Path,
                                                                      capsys: Any) -> None:
    out = tmp_path / "run"
    code = main(["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed", "0",
                 "--episodes", "10", "--seed", "1", "--hyper", "alpha=-5", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not out.exists()
    assert err == ["symseed: error: q-learning: hyperparameter 'alpha' must be a learning rate "
                   "in (0, 1], got -5"]
