"""Issue 17, hostile pass: values a run config took that its own files cannot hold.
``--hyper "policy_kwargs={'net_arch': [64], 'log_std_init': 1e400}"`` (inf) trained the whole
run, then the write of run.json failed with a traceback (``ValueError: Out of range float values
are not JSON compliant``), exit 1, and left an empty ``--out`` folder; so did a NaN, ``1j`` or a
YAML date in a ``--config`` file. SAC's ``target_entropy=nan`` was torch's ValueError traceback
at the first step; ``normalize_advantage=5`` trained as true. Each is now one line before any
work, and a run whose files cannot be made leaves no folder."""

from __future__ import annotations

import datetime
import math
from pathlib import Path

import pytest

from symseed.agents.config import RunConfig, default_config
from symseed.agents.result import RunResult
from symseed.agents.run import check_hyperparams_of
from symseed.errors import UsageError


@pytest.mark.parametrize(("field", "value", "message"), [
    ("hyperparams", {"policy_kwargs": {"net_arch": [64], "log_std_init": math.inf}},
     "hyperparams.policy_kwargs.log_std_init must be a finite number, got inf"),
    ("hyperparams", {"q_init": math.nan}, "hyperparams.q_init must be a finite number, got nan"),
    ("hyperparams", {"x": 1j}, "hyperparams.x must be plain data (a number, text, a list or a "
                               "mapping), got 1j (complex)"),
    ("hyperparams", {"x": datetime.date(2020, 1, 1)}, "got datetime.date(2020, 1, 1) (date)"),
    ("hyperparams", {"policy_kwargs": {1: 2}}, "hyperparams.policy_kwargs has the key 1: keys "
                                               "must be text"),
    ("env_kwargs", {"slip": [0.1, -math.inf]}, "env_kwargs.slip[1] must be a finite number"),
    ("strategy_options", {"expand_at": math.nan}, "strategy_options.expand_at must be a finite"),
])
def test_a_value_the_run_files_cannot_hold_is_refused(field: str, value: object,
                                                      message: str) -> None:
    data = {"env_id": "symseed/SafariCar-v0", "algo": "q-learning", "episodes": 64,
            "p_seed": 0.5, field: value}
    with pytest.raises(UsageError) as e:
        RunConfig.from_dict(data)
    assert message in str(e.value), str(e.value)


def test_plain_values_still_pass() -> None:
    config = RunConfig.from_dict({"env_id": "CartPole-v1", "algo": "ppo", "budget_steps": 200,
                                  "hyperparams": {"policy_kwargs": {"net_arch": {"pi": [8],
                                                                                 "vf": [8]}},
                                                  "learning_rate": "lin_0.001",
                                                  "clip_range_vf": None, "gamma": 0.99}})
    assert RunConfig.from_yaml(config.to_yaml()) == config


@pytest.mark.parametrize(("algo", "env", "hyper", "message"), [
    ("sac", "Pendulum-v1", {"target_entropy": "nan"},  # --hyper target_entropy=nan: text
     "sac: hyperparameter 'target_entropy' must be 'auto' or a finite number, got 'nan'"),
    ("sac", "Pendulum-v1", {"target_entropy": "high"}, "'target_entropy' must be 'auto'"),
    ("ppo", "CartPole-v1", {"normalize_advantage": 5},
     "ppo: hyperparameter 'normalize_advantage' must be true or false, got 5"),
    ("a2c", "CartPole-v1", {"use_rms_prop": "yes"}, "'use_rms_prop' must be true or false"),
])
def test_deep_settings_of_the_wrong_kind(algo: str, env: str, hyper: dict[str, object],
                                         message: str) -> None:
    with pytest.raises(UsageError) as e:
        check_hyperparams_of(default_config(env, algo, hyperparams=hyper))
    assert message in str(e.value), str(e.value)


def test_a_run_whose_files_cannot_be_made_leaves_no_folder(tmp_path: Path) -> None:
    config = default_config("symseed/SafariCar-v0", "q-learning", episodes=64)
    result = RunResult(config, {}, {}, {}, [], {}, {"final": math.nan})  # not JSON
    with pytest.raises(ValueError, match="not JSON compliant"):
        result.save(tmp_path / "run")
    assert list(tmp_path.iterdir()) == []


def test_a_seed_the_learners_cannot_take_is_refused() -> None:
    """``--seed 10**26`` (or a sweep's ``seed`` that large) was SB3's "bad hyperparameter: Seed
    must be between 0 and 2**32 - 1" after the environment was made, and an OverflowError
    traceback for the JAX learners; q-learning took it."""
    default_config("CartPole-v1", "ppo", seed=2**32 - 1)
    for algo in ("ppo", "q-learning"):
        with pytest.raises(UsageError, match=r"^seed must be at most 4,294,967,295 \(2\*\*32 - 1"):
            default_config("CartPole-v1", algo, seed=2**32)


def test_a_sweep_seed_past_the_limit_is_refused_when_loaded(tmp_path: Path) -> None:
    from symseed.experiments.config import SweepConfig, SweepConfigError, expand

    path = tmp_path / "s.yaml"
    path.write_text(f"name: s\nruns: 2\nseed: {2**32 - 1}\np_seeds: [0]\n"
                    "defaults: {episodes: 64}\n"
                    "grid:\n  - envs: [symseed/SafariCar-v0]\n    algos: [q-learning]\n")
    with pytest.raises(SweepConfigError, match="seed must be at most 4,294,967,295"):
        expand(SweepConfig.load(path))  # its second run's seed is 2**32


def test_hyperparams_that_are_not_a_mapping_say_so() -> None:
    """A sweep's ``hyperparams: [1, 2]`` said "cannot convert dictionary update sequence
    element #0 to a sequence"."""
    with pytest.raises(UsageError, match=r"^hyperparams must be a mapping, got \[1, 2\]$"):
        default_config("symseed/SafariCar-v0", "q-learning", hyperparams=[1, 2])


@pytest.mark.parametrize(("options", "message"), [
    ({"max_paths": -5}, "partition_options: max_paths must be at least 1, got -5"),
    ({"bogus": 1}, "partition_options: unknown option 'bogus'; known: max_paths, timeout, "),
    ({"timeout": "soon"}, "partition_options: a value has the wrong type"),
])
def test_partition_options_are_checked_with_the_config(options: dict[str, object],
                                                       message: str) -> None:
    """A run config's ``partition_options: {max_paths: -5}`` passed every check and failed when
    the seed set was computed, as "max_paths must be at least 1, got -5" (naming no field)."""
    with pytest.raises(UsageError) as e:
        default_config("symseed/SafariCar-v0", "q-learning", p_seed=0.5,
                       partition_options=options)
    assert str(e.value).startswith(message), str(e.value)
