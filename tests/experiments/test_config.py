"""Bad sweep configs are refused before anything runs, naming the offending key."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from symseed.cli import main
from symseed.experiments import SweepConfig, SweepConfigError, expand
from symseed.experiments.config import run_id

from sweep_tasks import tiny_sweep


def _with(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    d = copy.deepcopy(tiny_sweep())
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return d


BAD = [
    (("colour",), "blue", "'colour'"),                                   # unknown top-level key
    (("grid", 0, "algos"), ["q-learning", "sarsa"], "'sarsa'"),          # unknown algorithm
    (("grid", 1, "envs"), ["symseed/Nowhere-v0"], "'symseed/Nowhere-v0'"),  # unknown env
    (("p_seeds",), [0.0, 1.5], "1.5"),                                   # ratio outside [0, 1]
    (("p_seeds",), [-0.1, 0.5], "-0.1"),
    (("grid", 0, "p_seeds"), [0.2, 2], "grid[0]: key 'p_seeds'"),
    (("runs",), 0, "'runs'"),                                            # zero runs
    (("grid", 1, "runs"), 0, "grid[1]: key 'runs'"),
    (("grid",), [], "'grid'"),
    (("grid", 0, "p_seed"), 0.3, "'p_seed'"),                            # set by the sweep
    (("defaults", "no_such_field"), 3, "no_such_field"),                 # unknown RunConfig field
    (("grid", 0, "learning_rat"), 0.1, "learning_rat"),
]


@pytest.mark.parametrize("path,value,named", BAD, ids=[str(b[0]) + "=" + str(b[1]) for b in BAD])
def test_bad_config_refused_naming_the_key(path: tuple[Any, ...], value: Any, named: str) -> None:
    with pytest.raises(SweepConfigError) as e:
        SweepConfig.from_dict(_with(path, value))
    assert named in str(e.value)


def test_good_config_expands_to_every_run_once() -> None:
    specs = expand(SweepConfig.from_dict(tiny_sweep()))
    assert len(specs) == 2 * 2 * 2
    assert len({s.run_id for s in specs}) == 8
    assert {(s.env_id, s.p_seed, s.seed) for s in specs} == {
        (e, p, s) for e in ("symseed/SafariCar-v0", "symseed/OfficeWorld1-v0")
        for p in (0.0, 0.5) for s in (0, 1)}
    assert run_id("symseed/SafariCar-v0", "q-learning", 0.3, 2) == \
        "symseed-SafariCar-v0__q-learning__uniform__p0.3__s2"
    assert run_id("symseed/SafariCar-v0", "q-learning", 0.3, 2, "standard") == \
        "symseed-SafariCar-v0__q-learning__standard__p0.3__s2"
    # ratios that round alike keep their own ids
    assert run_id("CartPole-v1", "dqn", 0.125, 0) != run_id("CartPole-v1", "dqn", 0.12, 0)


def test_yaml_round_trip(tmp_path: Path) -> None:
    sweep = SweepConfig.from_dict(tiny_sweep())
    f = tmp_path / "s.yaml"
    f.write_text(sweep.to_yaml())
    assert SweepConfig.load(f) == sweep


@pytest.mark.parametrize("path,value,named", BAD[:7], ids=[str(b[0]) for b in BAD[:7]])
def test_cli_refuses_bad_config_and_writes_nothing(tmp_path: Path, path: tuple[Any, ...],
                                                   value: Any, named: str,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_with(path, value)))
    out = tmp_path / "out"
    rc = main(["experiment", str(f), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert named in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_missing_file_and_both_sources(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", str(tmp_path / "nope.yaml")]) == 2
    assert "nope.yaml" in capsys.readouterr().err
    assert main(["experiment", str(tmp_path / "x.yaml"), "--preset", "paper-quick"]) == 2
    assert main(["experiment", "--preset", "paper-slow"]) == 2
    assert "paper-slow" in capsys.readouterr().err
