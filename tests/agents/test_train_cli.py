"""``symseed train`` end to end on every (environment, algorithm) pair of the paper, tiny budgets,
and its refusals of bad input (one line, exit 2, nothing written)."""

from __future__ import annotations

import importlib.util
import json

import pytest

from symseed.agents import PAPER_PAIRS, RunResult
from symseed.agents.config import SB3_ALGOS
from symseed.agents.run import LEARNERS
from symseed.cli import main

#: the third-party packages each optional extra's learners import
EXTRA_PACKAGES = {"rl": ("stable_baselines3", "torch")}


def _extra_of(algo: str) -> str | None:
    """The optional extra the learner of ``algo`` needs (its module is in symseed either way)."""
    assert algo in LEARNERS, algo
    return "rl" if algo in SB3_ALGOS else None


def _pair(env_id: str, algo: str) -> object:
    """The pair as a test case, skipped when its learner's extra is not installed."""
    extra = _extra_of(algo)
    missing = [m for m in EXTRA_PACKAGES.get(extra or "", ())
               if importlib.util.find_spec(m) is None]
    marks = [pytest.mark.skip(reason=f"needs the [{extra}] extra ({', '.join(missing)} "
                                     "not installed)")] if missing else []
    return pytest.param(env_id, algo, id=f"{env_id}-{algo}", marks=marks)


#: hyperparameters that keep the SB3 runs tiny (the pairs' YAML values otherwise)
TINY_SB3 = ["--hyper", "n_envs=1", "--hyper", "learning_starts=50", "--hyper", "n_steps=32",
            "--hyper", "batch_size=32", "--hyper", "policy_kwargs={'net_arch': [16]}"]
TINY_OPTIONS = {"dqn": ["n_steps"], "sac": ["n_steps", "n_envs"], "td3": ["n_steps", "n_envs"],
                "ppo": ["learning_starts"], "a2c": ["learning_starts", "batch_size"]}


def _tiny(env_id: str, algo: str) -> list[str]:
    if algo not in SB3_ALGOS:
        return ["--episodes", "12", "--eval-every", "6", "--hyper", "batch=6"]
    # a scheduled evaluation where untrained episodes are short; else only the final one
    every = "64" if env_id == "CartPole-v1" else "0"
    drop = TINY_OPTIONS[algo]
    out = []
    for flag, kv in zip(TINY_SB3[::2], TINY_SB3[1::2]):
        if kv.split("=")[0] not in drop:
            out += [flag, kv]
    return ["--budget", "128", "--eval-every", every, "--eval-unit", "steps", "--eval-episodes",
            "2", *out]


PAIRS = [_pair(env_id, algo) for env_id, algo in PAPER_PAIRS]


@pytest.mark.parametrize(("env_id", "algo"), PAIRS)
def test_train_pair_end_to_end(env_id, algo, tmp_path, capsys, seed_cache):
    out = tmp_path / "run"
    rc = main(["train", "--env", env_id, "--algo", algo, "--p-seed", "0.5", "--seed", "1",
               "--out", str(out), "--no-progress", "--cache-dir", str(seed_cache),
               *_tiny(env_id, algo)])
    assert rc == 0, capsys.readouterr().err
    result = RunResult.load(out)
    assert result.config.env_id == env_id and result.config.algo == algo
    s = result.summary
    budget = result.config.episodes or result.config.budget_steps
    assert (s["episodes"] if result.config.episodes else s["env_steps"]) == budget
    assert s["env_steps"] >= sum(result.train["episode_length"])
    assert len(result.train["episode_reward"]) == s["episodes"]
    assert {e["protocol"] for e in result.eval} == {"paper10", "standard"}
    assert all(e["n"] == (10 if e["protocol"] == "paper10" else e["n"]) for e in result.eval)
    assert result.visits["distinct"] == len(result.visits["counts"]) > 0
    assert sum(result.visits["counts"]) >= s["env_steps"]
    assert (out / "config.yaml").read_text().startswith(f"env_id: {env_id}")
    data = json.loads((out / "run.json").read_text())
    assert data["schema"] == "symseed.run/1"
    assert RunResult.from_json(data) == result
    assert result.seeds["partitions"] > 0 and result.seeds["cache_key"]
    starts = result.train["episode_start"]
    assert all(x == -1 or x >= 0 for x in starts)


BAD = [
    (["--algo", "sarsa"], "unknown algorithm 'sarsa'"),
    (["--algo", "sac"], "does not fit symseed/SafariCar-v0"),
    (["--algo", "td3", "--env", "CartPole-v1"], "does not fit CartPole-v1"),
    (["--budget", "0"], "budget_steps must be a positive integer, got 0"),
    (["--budget", "-5"], "budget_steps must be a positive integer, got -5"),
    (["--episodes", "0"], "episodes must be a positive integer, got 0"),
    (["--p-seed", "1.5"], "p_seed must be a probability in [0, 1], got 1.5"),
    (["--p-seed", "-0.1"], "p_seed must be a probability in [0, 1], got -0.1"),
    (["--env", "NoSuchEnv-v0"], "no state bounds for environment id 'NoSuchEnv-v0'"),
    (["--seeds", "/nonexistent/seeds.json"], "--seeds: no such file"),
    (["--hyper", "alpah=0.1"], "unknown hyperparameter 'alpah'"),
    (["--hyper", "alpha"], "--hyper takes KEY=VALUE, got 'alpha'"),
    (["--hyper", "1x=2"], "--hyper needs a keyword before '='"),
    pytest.param(["--algo", "td3", "--env", "Pendulum-v1", "--impl", "jax", "--budget", "100",
                  "--hyper", "policy_kwargs=net_arch"],
                 "impl 'jax' td3: policy_kwargs must be a mapping such as",
                 marks=pytest.mark.skipif(importlib.util.find_spec("rejax") is None,
                                          reason="needs the [jax] extra"),
                 id="jax policy_kwargs not a mapping"),
    (["--impl", "jax"], "q-learning has no 'jax' implementation"),
    (["--config", "/nonexistent/config.yaml"], "--config: no such file"),
]


def _argv(extra: list[str], out) -> list[str]:
    flags = dict(zip(extra[::2], extra[1::2]))
    if "--config" in flags:
        return ["train", "--out", str(out), "--no-progress", *extra]
    base = {"--env": "symseed/SafariCar-v0", "--algo": "q-learning", "--p-seed": "0",
            "--seed": "0"}
    budget = [] if {"--budget", "--episodes"} & set(flags) else ["--episodes", "5"]
    base.update(flags)
    argv = ["train", "--out", str(out), "--no-progress", *budget]
    for k, v in base.items():
        argv += [k, v]
    return argv


@pytest.mark.parametrize(("extra", "message"), BAD,
                         ids=[b[1] if isinstance(b, tuple) else None for b in BAD])
def test_bad_input_one_line_exit_2_nothing_written(extra, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(_argv(extra, out)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_missing_rl_extra_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import now fails
    out = tmp_path / "out"
    rc = main(["train", "--env", "CartPole-v1", "--algo", "dqn", "--p-seed", "0", "--seed", "0",
               "--budget", "100", "--out", str(out), "--no-progress"])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs the [rl] extra" in err[0] and "pip install" in err[0]
    assert not out.exists()


def _final(run_dir) -> dict:
    s = dict(RunResult.load(run_dir).summary)
    s.pop("wall_seconds")
    return s


@pytest.mark.parametrize("base", ["uniform", "standard"])
def test_config_reruns_a_run_with_identical_metrics(base, tmp_path, capsys, seed_cache):
    """A run's config.yaml, and the same config as the JSON of a results table's config
    column, re-run it: identical final metrics, training records and evaluations."""
    first = tmp_path / "first"
    assert main(["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed",
                 "0.5", "--base", base, "--seed", "3", "--episodes", "300", "--eval-every",
                 "100", "--out", str(first), "--no-progress", "--cache-dir",
                 str(seed_cache)]) == 0
    again = tmp_path / "again"
    assert main(["train", "--config", str(first / "config.yaml"), "--out", str(again),
                 "--no-progress", "--cache-dir", str(seed_cache)]) == 0
    as_json = tmp_path / "config.json"
    as_json.write_text(json.dumps(RunResult.load(first).config.to_dict(), sort_keys=True))
    third = tmp_path / "third"
    assert main(["train", "--config", str(as_json), "--out", str(third), "--no-progress",
                 "--cache-dir", str(seed_cache)]) == 0
    a, b, c = (RunResult.load(d) for d in (first, again, third))
    assert a.config == b.config == c.config and a.config.base == base
    assert _final(first) == _final(again) == _final(third)
    assert a.train == b.train == c.train and a.eval == b.eval == c.eval
    starts = a.train["episode_start"]
    assert -1 in starts and any(x >= 0 for x in starts)  # both the base and the seeds started


def test_standard_base_starts_from_the_environments_own_reset(tmp_path, seed_cache):
    """p_seed 0 with the standard base: every training episode starts where Safari Car's own
    reset puts the car (the left valley at rest), none from a seed."""
    from symseed.agents import default_config, run

    cfg = default_config("symseed/SafariCar-v0", "q-learning", episodes=200, base="standard",
                         p_seed=0.0, eval_every=0)
    res = run(cfg, cache_dir=str(seed_cache))
    assert set(res.train["episode_start"]) == {-1}
    # visits include every start state: all starts lie in p in [-0.6, -0.4], v = 0
    import numpy as np

    from symseed.agents.run import DefaultStarts, SeedStarts, _make_env_factory
    from symseed.envs import get_state

    starts = SeedStarts("symseed/SafariCar-v0", None, 0.0, "standard",
                        DefaultStarts(_make_env_factory("symseed/SafariCar-v0", {}), get_state))
    rng = np.random.default_rng(0)
    drawn = np.array([starts.sample(rng)[0] for _ in range(500)])
    assert drawn[:, 0].min() >= -0.6 and drawn[:, 0].max() <= -0.4 and (drawn[:, 1] == 0).all()
    assert drawn[:, 0].std() > 0.05  # spread over the valley, not one point


def test_config_with_run_flags_is_refused(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("env_id: symseed/SafariCar-v0\nalgo: q-learning\nepisodes: 5\n")
    assert main(["train", "--config", str(cfg), "--p-seed", "0.5", "--out",
                 str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "drop --p-seed" in err[0]
    cfg.write_text("env_id: symseed/SafariCar-v0\nalgo: q-learning\nepisodes: 5\nbase: reset\n")
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "base must be one of uniform, standard" in err[0]
    assert not (tmp_path / "o").exists()


def test_timeout_stops_training_writes_nothing_and_exits_1(tmp_path, capsys, seed_cache):
    """--timeout bounds the whole command: a run far longer than it stops, one line on stderr
    saying where it was, no result folder, exit 1 (incomplete, not bad input)."""
    out = tmp_path / "run"  # no evaluation before the end: the deadline falls in training
    code = main(["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed",
                 "0", "--seed", "0", "--episodes", "50000000", "--eval-every", "0",
                 "--timeout", "1", "--out", str(out), "--no-progress", "--cache-dir",
                 str(seed_cache)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1, err
    assert err[0].startswith("symseed: stopped at --timeout 1 s while training (")
    assert err[0].endswith("steps done); nothing written")
    assert not out.exists()


@pytest.mark.parametrize("value", ["0", "-1", "nan", "soon"])
def test_timeout_takes_positive_seconds(tmp_path, capsys, value):
    assert main(["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning", "--p-seed",
                 "0", "--seed", "0", "--episodes", "10", f"--timeout={value}", "--out",
                 str(tmp_path / "run"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--timeout takes" in err[0], err


def test_a_seed_set_cut_short_by_the_deadline_is_neither_returned_nor_cached(tmp_path):
    import time

    from symseed.errors import TimeLimitReached
    from symseed.seeding import seeds_for_env

    with pytest.raises(TimeLimitReached) as e:
        seeds_for_env("symseed/SafariCar-v0", cache_dir=tmp_path, deadline=time.monotonic())
    assert e.value.doing == "computing the seed set"
    assert not list(tmp_path.iterdir())
    seeds_for_env("symseed/SafariCar-v0", cache_dir=tmp_path, deadline=time.monotonic() + 600)
    assert seeds_for_env("symseed/SafariCar-v0", cache_dir=tmp_path).seeds
    assert len(list(tmp_path.glob("seeds-*.json"))) == 1  # a deadline is not part of the key
