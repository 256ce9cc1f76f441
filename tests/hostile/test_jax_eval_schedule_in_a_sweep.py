"""Hostile: ``symseed train --impl jax`` refuses an ``eval_every`` below one training iteration
(n_envs x n_steps steps), but a sweep file asking the same passed ``symseed experiment
--dry-run`` and started: every such run then failed at run time (exit 1, a failed run in the
manifest). The sweep now checks an ``impl: jax`` cell as the run would, before any work: one
line, exit 2, nothing written; one iteration exactly is accepted."""

from __future__ import annotations

from pathlib import Path

import pytest

from symseed.cli import main

pytest.importorskip("rejax")

SWEEP = """\
name: jax-schedule
runs: 1
seed: 0
p_seeds: [0.0]
defaults:
  budget_steps: 1024
  eval_unit: steps
grid:
- envs: [CartPole-v1]
  algos: [ppo]
  impl: jax
  hyperparams: {{n_envs: 2, n_steps: 64}}
  eval_every: {every}
"""


def _dry_run(tmp_path: Path, every: int) -> tuple[int, Path]:
    sweep = tmp_path / f"sweep-{every}.yaml"
    sweep.write_text(SWEEP.format(every=every))
    out = tmp_path / f"out-{every}"
    return main(["experiment", str(sweep), "--dry-run", "--out", str(out)]), out


def test_below_one_iteration_is_refused_before_work(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out = _dry_run(tmp_path, 127)
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert err.startswith("symseed: error: grid[0] (CartPole-v1, ppo): impl 'jax' ppo: "
                          "eval_every 127 steps is below one training iteration of 128 steps")
    assert not out.exists()


def test_one_iteration_exactly_and_zero_are_accepted(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for every in (128, 0):
        code, _ = _dry_run(tmp_path, every)
        assert code == 0, capsys.readouterr().err
