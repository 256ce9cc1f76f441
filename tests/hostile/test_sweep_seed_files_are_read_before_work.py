"""Hostile: a sweep's ``seeds_file`` was checked before work only for being a file. A damaged
seed file (not a seed file at all, or a k-step seed edited to ``k: 0``), or the seed file of
another environment, passed ``symseed experiment --dry-run`` and the sweep started, each run
then failing (and the damaged k-step file broke the process pool: a traceback). The sweep now
reads each seed file once per environment as its runs will, before any work: one line, exit
2, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from symseed.cli import main

SWEEP = """\
name: seed-files
runs: 1
seed: 0
p_seeds: [0.5]
defaults:
  episodes: 64
  eval_every: 64
grid:
- envs: [{env}]
  algos: [q-learning]
  seeds_file: {seeds}
"""


@pytest.fixture(scope="module")
def safari_seeds(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("seeds") / "safari.json"
    assert main(["seeds", "--env", "symseed/SafariCar-v0", "--k", "1", "--json", str(path),
                 "--quiet"]) == 0
    return path


def _dry_run(tmp_path: Path, env: str, seeds: Path) -> tuple[int, Path]:
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(SWEEP.format(env=env, seeds=seeds))
    out = tmp_path / "out"
    return main(["experiment", str(sweep), "--dry-run", "--out", str(out)]), out


def test_a_damaged_seed_file_is_refused_before_work(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "symseed.seeds/1", "seeds": 3}')
    code, out = _dry_run(tmp_path, "symseed/SafariCar-v0", bad)
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert err.startswith("symseed: error: grid[0] (symseed/SafariCar-v0, q-learning): ")
    assert str(bad) in err
    assert not out.exists()


def test_another_environments_seed_file_is_refused_before_work(
        tmp_path: Path, safari_seeds: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out = _dry_run(tmp_path, "CartPole-v1", safari_seeds)
    err = capsys.readouterr().err
    assert code == 2
    assert err == ("symseed: error: grid[0] (CartPole-v1, q-learning): seed file "
                   f"{str(safari_seeds)!r}: the seeds are for "
                   "environment 'symseed/SafariCar-v0', not 'CartPole-v1': make them with "
                   "`symseed seeds --env CartPole-v1`\n")
    assert not out.exists()


def test_the_right_seed_file_passes(tmp_path: Path, safari_seeds: Path) -> None:
    code, _ = _dry_run(tmp_path, "symseed/SafariCar-v0", safari_seeds)
    assert code == 0
