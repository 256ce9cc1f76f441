"""Training on Gymnasium's toy-text ids: the batched table dynamics against the environments'
own step, seeded starts, both evaluation protocols, Q-learning solving the deterministic 4x4
FrozenLake, CliffWalking's episode cap, the k-step seeds of a step whose draw decides nothing,
and SB3's DQN on a Discrete observation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import symseed
from symseed.agents import default_config
from symseed.agents.run import DEFAULT_MAX_STEPS, make_task
from symseed.agents.toy_text import TransitionTableDynamics
from symseed.envs import TOY_TEXT_IDS, get_state, set_state
from symseed.errors import UsageError


class _Fixed:
    """A generator whose ``random()`` gives fixed values (what categorical_sample draws)."""

    def __init__(self, u):
        self.u = np.asarray(u, dtype=np.float64)

    def random(self, size=None):
        return self.u.copy() if size is not None else float(self.u[0])


@pytest.mark.parametrize("env_id", TOY_TEXT_IDS)
def test_table_dynamics_are_the_environments_step(env_id):
    """Every (state, action) at draws on both sides of each outcome's cumulative boundary."""
    dyn = TransitionTableDynamics.of(env_id)
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    n = env.observation_space.n
    rows = [(s, a) for s in range(n) for a in range(dyn.n_actions)]
    if env_id == "Taxi-v4":
        rows = rows[::7]
    s = np.array([[r[0]] for r in rows], dtype=np.float64)
    a = np.array([r[1] for r in rows])
    for u in (0.0, 0.1, 1 / 3 - 1e-12, 1 / 3 + 1e-12, 0.5, 2 / 3 + 1e-12, 0.9999999999999999):
        nxt, r, done, ok = dyn.step(s, a, _Fixed(np.full(len(rows), u)))
        for i, (si, ai) in enumerate(rows):
            env.s, env.np_random = si, _Fixed([u])
            s2, r2, d2, _, _ = env.step(ai)
            assert (nxt[i, 0], r[i], done[i]) == (s2, r2, d2), (si, ai, u)
            assert ok[i] == (d2 and s2 in symseed.envs.toy_text.TOY_TEXT_ADAPTERS[env_id]
                             .success_cells)
    assert dyn.deterministic == (env_id in ("CliffWalking-v1", "Taxi-v4"))


def test_q_learning_solves_the_deterministic_4x4_lake():
    """Golden: 300 episodes (the package defaults) find the goal from every evaluation start."""
    r = symseed.train("FrozenLake-v1", "q-learning", episodes=300, seed=0, base="standard",
                      env_kwargs={"is_slippery": False}, eval_every=0)
    assert r.summary["final_standard_success"] == 1.0
    assert r.summary["final_paper10_success"] == 1.0
    assert r.summary["final_standard_mean_reward"] == 1.0
    assert r.summary["env_steps"] == 2574
    assert {e["protocol"]: e["n"] for e in r.eval} == {"paper10": 10, "standard": 10}
    assert r.visits["grid"]["bins"] == [16]  # one cell per state


def test_seeded_episodes_start_at_the_seeds(seed_cache):
    from symseed.seeding import SymSeedReset, seeds_for_env

    seeds = seeds_for_env("FrozenLake-v1", cache_dir=seed_cache)
    states = {s.state["s"] for s in seeds.seeds}
    env = SymSeedReset(gym.make("FrozenLake-v1"), seeds, p_seed=1.0)
    for i in range(20):
        obs, info = env.reset(seed=i)
        pid = info["symseed"]
        assert obs == get_state(env)[0] and obs in states
        assert obs == seeds.seeds_of(pid)[0].state["s"]
    config = default_config("FrozenLake-v1", "q-learning", p_seed=0.5, base="standard",
                            episodes=64)
    task = make_task(config, seeds)
    drawn = [task.starts.sample(np.random.default_rng(i)) for i in range(50)]
    assert all((s[0] in states) if code >= 0 else s == (0,) for s, code in drawn)
    assert {code >= 0 for _, code in drawn} == {True, False}


def test_cliff_walking_episodes_are_capped():
    config = default_config("CliffWalking-v1", "q-learning", episodes=64)
    task = make_task(config, None)
    env = task.make_env()
    assert task.max_steps == DEFAULT_MAX_STEPS == env.spec.max_episode_steps
    r = symseed.train("CliffWalking-v1", "q-learning", episodes=4, seed=0, base="standard",
                      eval_every=0, hyperparams={"batch": 4})
    assert max(r.train["episode_length"]) == DEFAULT_MAX_STEPS  # the first, random episodes


def test_a_run_on_another_map_is_refused_before_training():
    with pytest.raises(UsageError, match="use FrozenLake8x8-v1"):
        symseed.train("FrozenLake-v1", "q-learning", episodes=64, env_kwargs={"map_name": "8x8"})


def test_k_step_seeds_of_a_step_whose_draw_decides_nothing(tmp_path):
    """CliffWalking-v1 draws its one outcome: no condition, next state or goal depends on the
    draw, so its plans replay; the slippery lake's draw picks the move: refused."""
    from symseed.seeding import make_horizon_seeds

    seeds = make_horizon_seeds(symseed.partition_env("CliffWalking-v1"), 2, per_piece=1,
                               env_id="CliffWalking-v1")
    by_k = {k: sorted((s.state["s"], s.plan[0]["a"]) for s in seeds.seeds if s.k == k)
            for k in (1, 2)}
    assert by_k[1] == [(35, 2), (46, 1), (47, 1), (47, 2)]  # 46, 47: terminal, set aside
    assert (23, 2) in by_k[2] and (34, 1) in by_k[2]
    path = tmp_path / "k2.json"
    seeds.save(path)
    r = symseed.train("CliffWalking-v1", "q-learning", p_seed=0.5, base="standard",
                      episodes=16, seed=0, seeds=str(path), strategy="k-step",
                      strategy_options={"schedule": "fixed"}, eval_every=0,
                      env_kwargs={"max_episode_steps": 50}, hyperparams={"batch": 16})
    assert {s for s in r.train["episode_start"]} - {-1}
    with pytest.raises(UsageError, match="that its paths depend on"):
        make_horizon_seeds(symseed.partition_env("FrozenLake-v1", action={"a": [0]}), 1)


@pytest.mark.slow  # SB3's first model of a process takes ~3 s to build
def test_dqn_trains_on_a_discrete_observation():
    pytest.importorskip("stable_baselines3")
    r = symseed.train("FrozenLake-v1", "dqn", p_seed=0.0, budget=200, seed=0, base="standard",
                      eval_every=0, hyperparams={"learning_starts": 50, "buffer_size": 1000})
    assert r.summary["env_steps"] == 200 and r.summary["episodes"] > 0
    assert {e["protocol"] for e in r.eval} == {"paper10", "standard"}
    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)
    assert set_state(env, (5,)) == 5


def test_sweeps_take_the_toy_text_ids():
    from symseed.experiments import SweepConfig, expand

    sweep = SweepConfig.from_dict({
        "name": "lakes", "runs": 1, "p_seeds": [0.0, 0.5], "bases": ["standard"],
        "defaults": {"episodes": 64}, "grid": [{"envs": list(TOY_TEXT_IDS),
                                                "algos": ["q-learning"]}]})
    assert {s.run_id for s in expand(sweep)} >= {
        "FrozenLake8x8-v1__q-learning__standard__p0.5__s0", "Taxi-v4__q-learning__standard__p0.0__s0"}
