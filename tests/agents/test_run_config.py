"""RunConfig / RunResult as plain data, run() as a pure function of its config."""

from __future__ import annotations

import pytest

from symseed.agents import ALGOS, PAPER_PAIRS, RunConfig, RunResult, default_config, run
from symseed.errors import UsageError


def test_algos_and_pairs():
    assert ALGOS == ("q-learning", "cat-rl", "dqn", "ppo", "a2c", "sac", "td3")
    assert len(set(PAPER_PAIRS)) == len(PAPER_PAIRS)
    assert {a for _, a in PAPER_PAIRS} == set(ALGOS)
    for env, algo in PAPER_PAIRS:  # SAC / TD3 only where the action is continuous
        if algo in ("sac", "td3"):
            assert env in ("symseed/BrakingCarContinuous-v0", "Pendulum-v1",
                           "MountainCarContinuous-v0")


@pytest.mark.parametrize(("env_id", "algo"), PAPER_PAIRS)
def test_default_config_round_trips(env_id, algo):
    c = default_config(env_id, algo)
    assert RunConfig.from_dict(c.to_dict()) == c
    assert RunConfig.from_yaml(c.to_yaml()) == c


def test_unknown_key_is_named():
    d = default_config("symseed/SafariCar-v0", "q-learning").to_dict()
    d["alhpa"] = 1
    with pytest.raises(UsageError, match="unknown run config key 'alhpa'"):
        RunConfig.from_dict(d)


@pytest.mark.parametrize(("noise", "message"), [
    (0.0, "noise must be a positive number"), (float("nan"), "noise must be a positive number"),
    (True, "noise must be a positive number"), (1e308, "noise must be at most 100 "),
])
def test_noise_out_of_range_is_refused_as_by_symseed_seeds(noise, message):
    d = default_config("symseed/SafariCar-v0", "q-learning").to_dict()
    d["noise"] = noise
    with pytest.raises(UsageError, match=message):
        RunConfig.from_dict(d)
    d["noise"] = 100.0
    assert RunConfig.from_dict(d).noise == 100.0


def test_exactly_one_budget():
    with pytest.raises(UsageError, match="exactly one budget"):
        RunConfig("symseed/SafariCar-v0", "q-learning", budget_steps=10, episodes=10)
    c = default_config("symseed/SafariCar-v0", "q-learning", budget_steps=1000)
    assert c.episodes is None and c.budget_steps == 1000


def test_hyperparams_override_yaml():
    c = default_config("symseed/SafariCar-v0", "q-learning", hyperparams={"alpha": 0.3})
    assert c.hyperparams["alpha"] == 0.3 and c.hyperparams["grid"] == [60, 40]


def _strip_wall(r: RunResult) -> dict:
    d = r.to_json()
    d["summary"].pop("wall_seconds")
    return d


@pytest.mark.parametrize("env_id", ["symseed/SafariCar-v0", "symseed/OfficeWorld1-v0"])
def test_run_is_a_pure_function_of_its_config(env_id, tmp_path):
    c = default_config(env_id, "q-learning", episodes=40, eval_every=20, seed=4,
                       hyperparams={"batch": 20})  # eval_every >= the lockstep batch
    a, b = run(c), run(c)
    assert _strip_wall(a) == _strip_wall(b)
    a.save(tmp_path)
    assert _strip_wall(RunResult.load(tmp_path)) == _strip_wall(a)
    other = run(c.replace(seed=5))
    assert other.train != a.train


def test_run_records_every_metric():
    c = default_config("symseed/SafariCar-v0", "q-learning", episodes=64, eval_every=32,
                       hyperparams={"batch": 8})
    r = run(c)
    t, s = r.train, r.summary
    assert len(t["episode_reward"]) == 64 == s["episodes"]
    assert t["episode_end_step"] == sorted(t["episode_end_step"])
    assert all(x == -1 for x in t["episode_start"])  # p_seed = 0: every start is uniform
    assert s["train_success_rate"] == sum(t["episode_success"]) / 64
    assert s["max_train_reward"] == max(t["episode_reward"])
    assert [(e["episode"], e["protocol"]) for e in r.eval] == [
        (32, "paper10"), (32, "standard"), (64, "paper10"), (64, "standard")]
    assert s["final_standard_success"] == r.eval[-1]["success_rate"]
    v = r.visits
    assert v["grid"]["bins"] == [360, 140]
    assert v["max_freq"] == max(v["counts"]) and v["distinct"] == len(v["cells"])
    assert sum(v["counts"]) == s["env_steps"] + 64  # every step and every start state


@pytest.fixture(scope="module")
def safari_seeds_file(tmp_path_factory, seed_cache):
    from symseed.seeding import seeds_for_env

    path = tmp_path_factory.mktemp("seeds") / "safari.json"
    seeds_for_env("symseed/SafariCar-v0", cache_dir=seed_cache).save(path)
    return str(path)


@pytest.mark.parametrize("algo", ["q-learning", "cat-rl"])
def test_p_seed_zero_is_the_same_uniform_baseline_for_every_seed_set(algo, safari_seeds_file):
    base = default_config("symseed/SafariCar-v0", algo, episodes=30, eval_every=15, p_seed=0.0,
                          hyperparams={"batch": 8})
    plain = run(base)
    with_file = run(base.replace(seeds_file=safari_seeds_file))
    other_k = run(base.replace(k=3, method="walk"))
    for r in (with_file, other_k):
        assert (r.train, r.eval, r.visits) == (plain.train, plain.eval, plain.visits)
    assert with_file.seeds["partitions"] > 0 and plain.seeds["partitions"] == 0


def test_p_seed_one_starts_every_episode_from_a_seed(safari_seeds_file):
    from symseed.seeding import SeedSet

    c = default_config("symseed/SafariCar-v0", "q-learning", episodes=40, p_seed=1.0,
                       seeds_file=safari_seeds_file)
    r = run(c)
    pids = set(SeedSet.load(safari_seeds_file).partition_ids)
    assert r.train["episode_start"] and set(r.train["episode_start"]) <= pids
    mixed = run(c.replace(p_seed=0.5, episodes=200))
    share = sum(x >= 0 for x in mixed.train["episode_start"]) / 200
    assert 0.35 < share < 0.65


def test_seed_file_of_another_env_is_refused(safari_seeds_file, tmp_path, capsys):
    from symseed.cli import main

    out = tmp_path / "out"
    rc = main(["train", "--env", "symseed/BrakingCar-v0", "--algo", "q-learning", "--p-seed",
               "0.5", "--seed", "0", "--episodes", "5", "--seeds", safari_seeds_file,
               "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "symseed/SafariCar-v0" in err[0], err
    assert not out.exists()


def test_cli_trains_from_a_seed_file(safari_seeds_file, tmp_path):
    from symseed.cli import main
    from symseed.seeding import SeedSet

    out = tmp_path / "run"
    assert main(["train", "--env", "symseed/SafariCar-v0", "--algo", "cat-rl", "--p-seed", "1",
                 "--seed", "2", "--episodes", "10", "--seeds", safari_seeds_file,
                 "--out", str(out), "--no-progress"]) == 0
    r = RunResult.load(out)
    seeds = SeedSet.load(safari_seeds_file)
    assert r.config.seeds_file == safari_seeds_file
    assert r.seeds["partitions"] == len(seeds.partition_ids)
    assert set(r.train["episode_start"]) <= set(seeds.partition_ids)


def test_symseed_train_from_python(tmp_path):
    import symseed

    r = symseed.train("symseed/OfficeWorld2-v0", "q-learning", episodes=8, seed=3,
                      out=tmp_path / "r", eval_every=4,
                      hyperparams={"batch": 4})
    assert isinstance(r, RunResult) and r.summary["episodes"] == 8
    assert RunResult.load(tmp_path / "r").train == r.train
    with pytest.raises(UsageError, match="p_seed must be a probability"):
        symseed.train("symseed/OfficeWorld2-v0", "q-learning", episodes=8, p_seed=2.0)


def test_import_symseed_does_not_import_torch():
    import subprocess
    import sys

    code = ("import sys, symseed, symseed.agents; "
            "print(any(m in sys.modules for m in ('torch', 'stable_baselines3')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_session_evaluation_schedule():
    from symseed.agents.learner import Session

    from agent_toys import make_task

    calls = []
    s = Session(make_task("chain"), budget_steps=None, episodes=10, eval_every=3,
                eval_unit="episodes",
                evaluate=lambda learner, ep, st: calls.append((ep, st)) or [])
    for _ in range(7):  # episodes 1..7, then one check: marks 3 and 6 both passed
        s.add_steps(2)
        s.end_episode(0.0, 2, False, -1)
    s.maybe_evaluate(None)
    assert calls == [(6, 14)]
    s.maybe_evaluate(None)
    assert calls == [(6, 14)]  # nothing new is due
    for _ in range(2):
        s.end_episode(0.0, 1, False, -1)
        s.maybe_evaluate(None)
    assert calls == [(6, 14), (9, 14)]
    s.end_episode(0.0, 1, False, -1)
    s.finish(None)
    assert calls == [(6, 14), (9, 14), (10, 14)]
    s.finish(None)  # the closing evaluation is not repeated at the same point
    assert len(calls) == 3



def test_a_configs_seed_file_is_checked_before_work_and_read_from_the_working_directory(
        safari_seeds_file, tmp_path, monkeypatch, capsys):
    """`train --config` and a sweep file read a relative seeds_file from the working directory
    (as the command that wrote a run's config.yaml or the committed sweeps name them); one that
    is not there is one line naming where it was looked for, exit 2, before any work."""
    import shutil

    from symseed.cli import main
    from symseed.experiments import SweepConfig, expand

    root = tmp_path / "project"
    (root / "configs").mkdir(parents=True)
    shutil.copy(safari_seeds_file, root / "seeds.json")
    run_yaml = root / "configs" / "run.yaml"
    run_yaml.write_text("env_id: symseed/SafariCar-v0\nalgo: q-learning\nepisodes: 10\n"
                        "p_seed: 1.0\nseeds_file: seeds.json\n")
    sweep_yaml = root / "configs" / "sweep.yaml"
    sweep_yaml.write_text(
        "name: s\nruns: 1\np_seeds: [1.0]\ndefaults: {seeds_file: seeds.json}\n"
        "grid: [{envs: [symseed/SafariCar-v0], algos: [q-learning], episodes: 10}]\n")
    monkeypatch.chdir(root)
    assert main(["train", "--config", str(run_yaml), "--out", "run", "--no-progress"]) == 0
    assert RunResult.load(root / "run").config.seeds_file == "seeds.json"
    (spec,) = expand(SweepConfig.load(sweep_yaml))
    assert spec.config["seeds_file"] == "seeds.json"

    monkeypatch.chdir(root / "configs")
    assert main(["train", "--config", str(run_yaml), "--out", "again", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "seeds_file 'seeds.json': no such file (a relative path is read " \
        f"from the working directory, {str(root / 'configs')!r})" in err[0], err
    assert not (root / "configs" / "again").exists()
    with pytest.raises(UsageError, match=r"defaults: seeds_file 'seeds.json': no such file"):
        SweepConfig.load(sweep_yaml)


def test_the_commit_is_read_once_per_process(monkeypatch):
    """A checkout that moves on while a sweep's worker lives does not rename the worker's
    later runs: the commit is the one the process saw first."""
    import subprocess

    from symseed.agents import runinfo

    heads = iter(["a" * 40, "b" * 40])

    def fake_run(cmd, **kw):
        out = next(heads) if "rev-parse" in cmd else ""
        return subprocess.CompletedProcess(cmd, 0, stdout=out, stderr="")

    runinfo.source_commit.cache_clear()
    monkeypatch.setattr(subprocess, "run", fake_run)
    try:
        assert runinfo.source_commit() == "a" * 40
        assert runinfo.source_commit() == "a" * 40  # HEAD moved to b...: still a
        assert runinfo.versions()["commit"] == "a" * 40
    finally:
        runinfo.source_commit.cache_clear()
