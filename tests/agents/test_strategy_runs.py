"""Runs with a seeding strategy: the config's rules, and tabular runs that use the strategy."""

from __future__ import annotations

import dataclasses
import gzip
import hashlib
import json
from pathlib import Path

import pytest

from symseed.agents import RunConfig, default_config, run
from symseed.errors import UsageError
from symseed.experiments import SweepConfig, expand
from symseed.experiments.config import run_id

BRAKING = "symseed/BrakingCar-v0"
RECORDS = Path(__file__).parents[2] / "docs/results/paper-budget/records"


def test_at_0_percent_the_strategy_is_the_papers_whatever_is_given():
    c = default_config(BRAKING, "q-learning", p_seed=0.0, strategy="fresh+learning-progress",
                       strategy_options={"staleness": 0.5})
    assert c.strategy == "symseed" and c.strategy_options == {}


def test_the_default_strategy_leaves_the_plain_config_as_it_was():
    """Records made before strategies existed still equal their sweep's configs."""
    rec = sorted(RECORDS.glob("symseed-BrakingCar-v0__q-learning__standard__p0.5__s*.json.gz"))[0]
    stored = json.loads(gzip.decompress(rec.read_bytes()))["config"]
    assert "strategy" not in stored
    assert RunConfig.from_dict(stored).to_dict() == stored
    c = default_config(BRAKING, "q-learning", p_seed=0.5, strategy="fresh")
    assert c.to_dict()["strategy"] == "fresh" and RunConfig.from_dict(c.to_dict()) == c


@pytest.mark.parametrize("changes, says", [
    ({"algo": "dqn", "impl": "jax", "strategy": "fresh"}, "impl jax draws its starts"),
    ({"strategy": "k-step"}, "needs seeds_file"),
    ({"strategy": "fresh", "strategy_options": {"window": 3}}, "applies to k-step"),
    ({"strategy": "sideways"}, "unknown strategy"),
    ({"strategy_options": [1]}, "strategy_options must be a mapping"),
])
def test_bad_strategies_are_refused_naming_the_field(changes, says):
    d = {"env_id": BRAKING, "algo": "q-learning", "p_seed": 0.5, "episodes": 10, **changes}
    with pytest.raises(UsageError, match=says):
        RunConfig.from_dict(d)


def test_run_ids_name_the_strategy_and_sweeps_share_the_0_percent():
    assert run_id(BRAKING, "q-learning", 0.5, 1, "standard", "fresh") == \
        "symseed-BrakingCar-v0__q-learning__standard__fresh__p0.5__s1"
    assert run_id(BRAKING, "q-learning", 0.5, 1, "standard") == \
        "symseed-BrakingCar-v0__q-learning__standard__p0.5__s1"
    sweep = SweepConfig.from_dict({
        "name": "strategies", "runs": 2, "p_seeds": [0.0, 0.5], "bases": ["standard"],
        "defaults": {"episodes": 128, "eval_every": 64},
        "grid": [{"envs": [BRAKING], "algos": ["q-learning"]},
                 {"envs": [BRAKING], "algos": ["q-learning"], "strategy": "fresh"},
                 {"envs": [BRAKING], "algos": ["q-learning"], "strategy": "learning-progress"}]})
    ids = [s.run_id for s in expand(sweep)]
    assert len(ids) == len(set(ids)) == 2 + 3 * 2
    assert sum("__p0.0__" in i for i in ids) == 2
    assert {s.strategy for s in expand(sweep)} == {"standard", "symseed", "fresh",
                                                   "learning-progress"}


@pytest.mark.parametrize("strategy", ["fresh", "learning-progress", "fresh+learning-progress"])
def test_a_tabular_run_uses_the_strategy_and_is_reproducible(strategy):
    c = default_config(BRAKING, "q-learning", p_seed=1.0, episodes=256, seed=3,
                       strategy=strategy, eval_every=128)
    a, b = run(c), run(c)
    starts = a.train["episode_start"]
    assert len(starts) == 256 and all(s >= 0 for s in starts)  # every episode seeded
    assert a.summary["strategy_tasks"] >= 2
    if "learning-progress" in strategy:
        assert a.summary["strategy_observed"] == 256  # every episode's outcome was observed
    assert a.train == b.train and a.eval == b.eval



MOUNTAIN_CAR_K5 = str(Path(__file__).parents[2]
                      / "docs/results/beyond-mountaincar/mountaincar_k5_seeds.json")
#: the two non-terminal k = 1 states of docs/results/beyond-mountaincar/mountaincar_k5_seeds.json
MOUNTAIN_CAR_GOALS = [((0.491267843050491, 0.03219571880492423), 2),
                      ((0.4768494175913736, 0.039323150611384215), 12)]


@pytest.mark.parametrize("strategy, walks", [
    ("reverse-curriculum", "GymDynamics"), ("reverse-curriculum+bandit", "GymDynamics"),
    ("fresh", None)])
def test_the_reverse_curriculum_walks_an_env_without_batched_dynamics(strategy, walks):
    """MountainCar-v0 has no batched dynamics: a Q-learning run's reverse curriculum was
    refused ("needs a tabular learner's task"), and with +bandit on every env. Its walks now
    step a Gymnasium copy, state by state; the toy-text ids keep their batched step."""
    import gymnasium as gym

    from symseed.agents.run import walk_dynamics

    c = default_config("MountainCar-v0", "q-learning", p_seed=0.5, strategy=strategy,
                       seeds_file=MOUNTAIN_CAR_K5)
    dyn = walk_dynamics(c, lambda: gym.make("MountainCar-v0"))
    assert (type(dyn).__name__ if dyn is not None else None) == walks
    assert walk_dynamics(dataclasses.replace(c, p_seed=0.0), lambda: gym.make("Taxi-v4")) is None
    taxi = dataclasses.replace(c, env_id="Taxi-v4")
    assert walk_dynamics(taxi, lambda: gym.make("Taxi-v4")).__class__.__name__ != "GymDynamics"


def test_mountain_car_walks_from_the_goal_only_reach_it_and_from_the_valley_they_spread():
    """The black-box baseline on MountainCar-v0 trains on its two given states: from each
    (0.48-0.49, velocity 0.03-0.04) every action reaches the flag next step. From the valley
    the same walks give new starts."""
    import gymnasium as gym
    import numpy as np

    from symseed.agents.run import walk_dynamics
    from symseed.envs import terminal_test
    from symseed.seeding.strategies import ReverseCurriculum, parse_strategy

    c = default_config("MountainCar-v0", "q-learning", p_seed=0.5,
                       strategy="reverse-curriculum", seeds_file=MOUNTAIN_CAR_K5)
    dyn = walk_dynamics(c, lambda: gym.make("MountainCar-v0"))
    assert dyn is not None
    opts = parse_strategy("reverse-curriculum", {"period": 5, "new_starts": 10,
                                                 "walk_steps": 5}).options
    rng = np.random.default_rng(0)
    for goals, generations in ((MOUNTAIN_CAR_GOALS, 0), ([((-0.5, 0.0), 0)], 2)):
        rc = ReverseCurriculum(goals, dyn, opts, terminal_test("MountainCar-v0"),
                               [False, False])
        for _ in range(10):
            rc.observe(rc.draw(rng)[2], False, rng)
        assert rc.generations == generations
        assert len(rc.states) == (2 if generations == 0 else 1 + 20)


class _Outcomes:
    """The part of a Session an SB3 recorder reports to."""

    def __init__(self, visit_grid):
        from symseed.agents.metrics import VisitCounter

        self.visits = VisitCounter(visit_grid)
        self.successes: list[bool] = []

    def add_steps(self, n):
        pass

    def end_episode(self, reward, length, success, start):
        self.successes.append(success)


@pytest.fixture(scope="module")
def mountain_car_k5():
    from symseed.seeding import SeedSet

    return SeedSet.load(MOUNTAIN_CAR_K5)


@pytest.mark.parametrize("strategy", ["learning-progress", "k-step", "reverse-curriculum"])
def test_an_sb3_training_env_tells_its_adaptive_strategy_every_episode(strategy,
                                                                       mountain_car_k5):
    """DQN, PPO, ... step ``task.make_train_env()``: its recorder passes each finished episode's
    task and success to that env's strategy, which the run's summary then reports (a strategy
    other than symseed was refused with SB3 before); the reverse curriculum gets its walks."""
    import numpy as np

    from symseed.agents.run import make_task
    from symseed.agents.sb3 import _Recorder

    c = default_config("MountainCar-v0", "dqn", p_seed=1.0, strategy=strategy,
                       seeds_file=MOUNTAIN_CAR_K5, seed=0)
    task = make_task(c, mountain_car_k5)
    session = _Outcomes(task.visit_grid)
    env = _Recorder(task.make_train_env(), session, task)
    assert env.starts is not None and env.starts.adaptive
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    while len(session.successes) < 12:
        _, _, term, trunc, _ = env.step(int(rng.integers(3)))
        if term or trunc:
            env.reset()
    stats = env.starts.stats()
    assert stats["observed"] == 12 and stats["strategy"] == strategy
    assert any(session.successes)  # seeds within 5 steps of the flag: some episodes reach it


#: a learning-progress run on Braking Car (256 episodes at 50%), hashed (episode starts,
#: successes, evaluations): as the code before option ``score`` made it (computed with it) at
#: the default score, and with ``score: td-error``
LP_RUN_SHA256 = {
    ("q-learning", "success"): "9535a53a20eead24b8ae816beaeea180291b7752f8675e83ac83c2dbc9f87810",
    ("cat-rl", "success"): "a368268f7c973e35a0444a3396e1c1daf8c8bf847e2cc41d01d6eaf96a308985",
    ("q-learning", "td-error"): "1353f44532a49f8befbfcd8dd45d337a8d9397c77bfe6ed71b118c9bfe068fcb",
    ("cat-rl", "td-error"): "3f0016edefe99ea2d39b6a7d4039e4ec88fb10c216eeebb91da2b5eff5812bcf",
}


def _lp_run(algo: str, score: str):
    c = default_config(BRAKING, algo, p_seed=0.5, episodes=256, seed=3,
                       strategy="learning-progress", eval_every=128,
                       strategy_options={} if score == "success" else {"score": score})
    a = run(c)
    digest = hashlib.sha256(json.dumps([a.train["episode_start"], a.train["episode_success"],
                                        a.eval]).encode()).hexdigest()
    return a, digest


@pytest.mark.parametrize("algo", ["q-learning", "cat-rl"])
def test_the_default_score_runs_as_before_and_td_error_changes_the_draws(algo):
    plain, before = _lp_run(algo, "success")
    assert before == LP_RUN_SHA256[(algo, "success")]
    assert "strategy_td_scored" not in plain.summary
    td, digest = _lp_run(algo, "td-error")
    assert digest == LP_RUN_SHA256[(algo, "td-error")] != before
    assert td.summary["strategy_td_scored"] == td.summary["strategy_tasks"]  # each was scored
    assert td.summary["strategy_observed"] > 0


@pytest.mark.parametrize("algo, impl", [("ppo", "sb3"), ("a2c", "sb3"), ("dqn", "jax")])
def test_the_td_error_score_is_refused_for_the_other_deep_learners(algo, impl):
    d = {"env_id": BRAKING, "algo": algo, "impl": impl, "p_seed": 0.5, "episodes": 10,
         "strategy": "learning-progress", "strategy_options": {"score": "td-error"}}
    with pytest.raises(UsageError) as e:
        RunConfig.from_dict(d)
    assert str(e.value) == (
        f"strategy option score 'td-error' needs each episode's TD errors, which only "
        f"q-learning, cat-rl and dqn (impl sb3) report; {algo} (impl {impl}) does not: use "
        "score 'success' (the default) or one of those learners")


def test_run_ids_and_cells_name_the_td_error_score():
    sweep = SweepConfig.from_dict({
        "name": "scores", "runs": 1, "p_seeds": [0.5], "bases": ["standard"],
        "defaults": {"episodes": 128, "eval_every": 64},
        "grid": [{"envs": [BRAKING], "algos": ["q-learning"], "strategy": "learning-progress"},
                 {"envs": [BRAKING], "algos": ["q-learning"], "strategy": "learning-progress",
                  "strategy_options": {"score": "td-error"}}]})
    specs = expand(sweep)
    assert [s.run_id for s in specs] == [
        "symseed-BrakingCar-v0__q-learning__standard__learning-progress__p0.5__s0",
        "symseed-BrakingCar-v0__q-learning__standard__learning-progress@td-error__p0.5__s0"]
    assert [s.strategy for s in specs] == ["learning-progress", "learning-progress@td-error"]


def test_an_sb3_recorder_tells_the_td_error_of_each_episodes_transitions():
    """With ``score: td-error`` the recorder keeps the episode's transitions and passes what
    its ``td_of`` (DQN's networks, :func:`symseed.agents.sb3.dqn_td_error`) makes of them."""

    from symseed.agents.run import make_task
    from symseed.agents.sb3 import _Recorder

    c = default_config(BRAKING, "dqn", p_seed=1.0, strategy="learning-progress",
                       strategy_options={"score": "td-error"}, seed=0)
    from symseed.seeding import seeds_for_env

    task = make_task(c, seeds_for_env(BRAKING, k=c.k))
    session = _Outcomes(task.visit_grid)
    env = _Recorder(task.make_train_env(), session, task)
    assert env.wants_td
    told: list[tuple] = []

    def td_of(obs, act, rew, nxt, term):
        told.append((obs.shape, act.tolist(), rew.tolist(), nxt.shape, term.tolist()))
        return float(len(told))

    env.td_of = td_of
    env.reset(seed=0)
    steps = 0
    while len(session.successes) < 30:
        _, _, term, trunc, _ = env.step(0)
        steps += 1
        if term or trunc:
            assert told[-1][1] == [0] * steps and told[-1][4][-1] == bool(term)
            assert told[-1][0] == told[-1][3] == (steps, len(task.spec.names))
            steps = 0
            env.reset()
    lp = env.starts.seeded._lp
    assert lp.td_set.sum() == min(30, len(lp.td_set))  # each episode scored its task
    assert sorted(lp.td[lp.td_set])[:3] == [1.0, 2.0, 3.0]  # the first ones: their own values


#: a DQN learning-progress run on Braking Car (80 episodes, all seeded), hashed (episode
#: starts, successes): as the code before option ``score`` made it, and with ``td-error``
DQN_LP_SHA256 = {"success": "33c049d90a93c1fb5f907533b71d7b139e02711e5d538620579614d4cddec4a0",
                 "td-error": "9dfe922b9a241d0482e4eb2f6b3d0163ebab0d3c6bcbc1094ad3e8448d85bcbc"}


@pytest.mark.slow  # SB3's first model of a process takes ~3 s to build
def test_dqn_scores_tasks_by_its_networks_td_errors():
    pytest.importorskip("stable_baselines3")
    out = {}
    for score in ("success", "td-error"):
        c = default_config(BRAKING, "dqn", p_seed=1.0, episodes=80, seed=1, eval_every=20,
                           strategy="learning-progress", hyperparams={"learning_starts": 50},
                           strategy_options={} if score == "success" else {"score": score})
        a = run(c)
        out[score] = hashlib.sha256(json.dumps([a.train["episode_start"],
                                                a.train["episode_success"]]).encode()).hexdigest()
        assert a.summary.get("strategy_td_scored") == (25 if score == "td-error" else None)
    assert out == DQN_LP_SHA256
