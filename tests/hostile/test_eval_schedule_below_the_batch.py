"""Hostile: ``--eval-every`` below a tabular learner's lockstep batch (q-learning 64, cat-rl 8
episodes) was silently coarser than asked (one evaluation per lockstep step, labelled with the
last point passed). It is refused, before anything runs or is written, saying what to change;
in a sweep, at load, naming the grid entry."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.errors import UsageError


def _train(tmp_path: Path, algo: str, *extra: str) -> list[str]:
    return ["train", "--env", "symseed/OfficeWorld1-v0", "--algo", algo, "--p-seed", "0",
            "--seed", "0", "--episodes", "16", "--eval-unit", "episodes", "--out",
            str(tmp_path / "run"), "--no-progress", *extra]


@pytest.mark.parametrize("algo, every, batch", [("q-learning", "30", 64), ("cat-rl", "5", 8)])
def test_train_refuses_eval_every_below_the_batch(tmp_path: Path, capsys: Any, algo: str,
                                                  every: str, batch: int) -> None:
    code = main(_train(tmp_path, algo, "--eval-every", every))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1, err
    assert err[0].startswith("symseed: error: ") and f"batch of {batch} episodes" in err[0]
    assert f"--eval-every >= {batch}" in err[0] and f"--hyper batch=N with N <= {every}" in err[0]
    assert not (tmp_path / "run").exists()


def test_train_accepts_the_batch_lowered_to_the_schedule(tmp_path: Path, capsys: Any) -> None:
    code = main(_train(tmp_path, "q-learning", "--eval-every", "8", "--hyper", "batch=8",
                       "--eval-episodes", "2"))
    assert code == 0, capsys.readouterr().err
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert sorted({e["episode"] for e in run["eval"]}) == [8, 16]


@pytest.mark.parametrize("extra", [["--eval-every", "0"], ["--eval-every", "64"],
                                   ["--eval-every", "10", "--eval-unit", "steps"]])
def test_schedules_that_fit_are_not_refused(extra: list[str]) -> None:
    """Only at the end, at the batch, or in steps: accepted (checked without training)."""
    from symseed.agents import default_config
    from symseed.agents.run import check_hyperparams_of

    unit = extra[3] if len(extra) > 2 else "episodes"
    check_hyperparams_of(default_config("symseed/OfficeWorld1-v0", "q-learning", episodes=16,
                                        eval_every=int(extra[1]), eval_unit=unit))


def test_library_message_names_the_config_fields_not_flags() -> None:
    from symseed.agents import default_config
    from symseed.agents.run import check_hyperparams_of

    with pytest.raises(UsageError) as e:
        check_hyperparams_of(default_config("symseed/OfficeWorld1-v0", "q-learning",
                                            episodes=16, eval_every=30))
    assert "`eval_every` >= 64" in str(e.value)
    assert "`hyperparams` batch=N with N <= 30" in str(e.value)
    assert "--" not in str(e.value)


def test_config_file_is_refused_naming_the_file(tmp_path: Path, capsys: Any) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text("env_id: symseed/OfficeWorld1-v0\nalgo: q-learning\nepisodes: 16\n"
                   "eval_every: 30\n")
    code = main(["train", "--config", str(cfg), "--out", str(tmp_path / "run"),
                 "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and str(cfg) in err[0] and "`eval_every` >= 64" in err[0]
    assert not (tmp_path / "run").exists()


def test_sweep_is_refused_at_load_naming_the_entry(tmp_path: Path, capsys: Any) -> None:
    sweep = {"name": "ev", "runs": 1, "p_seeds": [0.0],
             "defaults": {"episodes": 16, "eval_every": 30, "eval_unit": "episodes"},
             "grid": [{"envs": ["symseed/OfficeWorld1-v0"], "algos": ["cat-rl"]},
                      {"envs": ["symseed/OfficeWorld1-v0"], "algos": ["q-learning"]}]}
    (tmp_path / "sw.yaml").write_text(json.dumps(sweep))
    out = tmp_path / "out"
    code = main(["experiment", str(tmp_path / "sw.yaml"), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "grid[1]" in err[0] and "q-learning" in err[0] and "`eval_every` >= 64" in err[0]
    assert not out.exists()


@pytest.mark.parametrize("preset", ["paper-quick", "paper-budget", "demo", "paper-full"])
def test_presets_fit_their_batches(preset: str) -> None:
    from importlib import resources

    from symseed.experiments import SweepConfig, expand

    path = resources.files("symseed.experiments").joinpath("presets", f"{preset}.yaml")
    assert expand(SweepConfig.load(str(path)))
