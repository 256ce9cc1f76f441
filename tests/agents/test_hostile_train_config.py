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
