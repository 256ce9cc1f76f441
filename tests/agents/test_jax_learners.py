"""The JAX learners (symseed.agents.jax): they learn a tiny task (the greedy policy is optimal
from every state), a run's records are the same alone and in a batch, the RunResult has both
evaluation protocols at the schedule and reads back, bad input is a one-line UsageError, and a
sweep groups its impl-jax runs by cell."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

pytest.importorskip("jax")
pytest.importorskip("rejax")

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
from flax import struct  # noqa: E402
from gymnax.environments import environment, spaces  # noqa: E402

from symseed.agents import RunConfig, RunResult, default_config, run  # noqa: E402
from symseed.agents.jax.ports import Port  # noqa: E402
from symseed.agents.jax.train import RunInput, plan_chunks, train_runs  # noqa: E402
from symseed.agents.metrics import lattice_or_bins  # noqa: E402
from symseed.envs.spec import StateSpec  # noqa: E402
from symseed.errors import UsageError  # noqa: E402

# -- a chain of N cells: actions 0 left / 1 right, 10 at the right end (terminal), -1 a step;
# observed one-hot ---------------------------------------------------------------------------
N = 6


@struct.dataclass
class ChainState(environment.EnvState):
    x: jax.Array
    time: int


@struct.dataclass
class ChainParams(environment.EnvParams):
    max_steps_in_episode: int = 50
    base: int = 0  # 0: uniform over the non-terminal cells, 1: cell 0


class Chain(environment.Environment):
    def step_env(self, key: Any, state: Any, action: Any, params: Any) -> Any:
        x = jnp.clip(state.x + jnp.where(action == 1, 1, -1), 0, N - 1)
        goal = x == N - 1
        time = state.time + 1
        done = jnp.logical_or(goal, time >= params.max_steps_in_episode)
        new = ChainState(x=x, time=time)
        return self.get_obs(new), new, jnp.where(goal, 10.0, -1.0), done, {"is_success": goal}

    def reset_env(self, key: Any, params: Any) -> Any:
        x = jnp.where(params.base == 0, jax.random.randint(key, (), 0, N - 1), 0)
        state = ChainState(x=x.astype(jnp.int32), time=0)
        return self.get_obs(state), state

    def get_obs(self, state: Any, params: Any = None, key: Any = None) -> Any:
        # one-hot: with flax's zero bias init, an MLP is linear in a non-negative scalar input
        return jax.nn.one_hot(state.x, N, dtype=jnp.float32)

    def action_space(self, params: Any = None) -> Any:
        return spaces.Discrete(2)

    def observation_space(self, params: Any) -> Any:
        return spaces.Box(0.0, 1.0, (N,), jnp.float32)

    @property
    def default_params(self) -> Any:
        return ChainParams()


def chain_port() -> Port:
    env = Chain()

    def reset_to(key: Any, params: Any, s: Any) -> Any:
        state = ChainState(x=jnp.asarray(s[0]).astype(jnp.int32), time=0)
        return env.get_obs(state), state

    return Port("test/Chain", env, ChainParams(), 1, lambda p, code: p.replace(base=code),
                reset_to, lambda s: jnp.stack([s.x]).astype(jnp.float32),
                lambda info, s, done: jnp.logical_and(done, info["is_success"]))


CHAIN_GRID = lattice_or_bins(StateSpec(("x",), (0,), (N - 1,), (True,)), 1)
STATES = np.arange(N - 1, dtype=np.float64)[:, None]  # every non-terminal cell
OPTIMAL = np.mean([10.0 - (N - 2 - x) for x in range(N - 1)])  # right, right, ... from each
NET = {"net_arch": [32]}
CHAIN = {
    "ppo": ({"n_envs": 4, "n_steps": 32, "batch_size": 64, "n_epochs": 4, "learning_rate": 3e-3,
             "gamma": 0.9, "policy_kwargs": NET}, 4096),
    "a2c": ({"n_envs": 4, "n_steps": 8, "learning_rate": 3e-3, "gamma": 0.9,
             "policy_kwargs": NET}, 4096),
    "dqn": ({"learning_starts": 200, "train_freq": 4, "exploration_fraction": 0.3,
             "learning_rate": 1e-3, "target_update_interval": 100, "batch_size": 32,
             "policy_kwargs": NET, "gamma": 0.9}, 3000),
}


def chain_runs(algo: str, runs: list[RunInput], steps: int | None = None) -> Any:
    hyper, learn_steps = CHAIN[algo]
    steps = steps or learn_steps
    return train_runs(chain_port(), algo, hyper, steps, steps // 2,
                      {"paper10": STATES, "standard": STATES}, runs, CHAIN_GRID)


@pytest.mark.parametrize("algo", [a if a == "ppo" else pytest.param(a, marks=pytest.mark.slow)
                                  for a in sorted(CHAIN)])  # the others: ./run slow (6-minute suite)
def test_learns_the_chain(algo):
    out = chain_runs(algo, [RunInput(0, 0.0, "uniform", []), RunInput(1, 0.0, "standard", [])])
    for evals in out.evals:
        final = [e for e in evals if e["step"] == out.steps]
        assert {e["protocol"] for e in final} == {"paper10", "standard"}
        for e in final:  # greedy from every cell: straight to the right end
            assert e["mean_reward"] == pytest.approx(OPTIMAL), (algo, e)
            assert e["success_rate"] == 1.0
    assert all(len(t["episode_reward"]) > 0 for t in out.train)


PARTS = [(3, [(1.0,), (2.0,)]), (7, [(4.0,)])]
BATCH_STEPS = 512
MIXED = [RunInput(0, 0.0, "uniform", []), RunInput(1, 0.5, "standard", PARTS),
         RunInput(2, 1.0, "uniform", PARTS)]


@pytest.mark.slow  # in ./run slow: the default suite stays under CI's 6 minutes
def test_batch_equals_each_run_alone():
    """A run's records are bitwise the same alone and in a cell wider than LANES, in the first
    group and in the second (a cell trains in groups of LANES runs, a lone run fills one
    group); starts follow each run's p_seed and base."""
    from symseed.agents.jax.train import LANES

    cell = [MIXED[j % 3] for j in range(LANES + 3)]
    last_in_first = max(j for j in range(LANES) if j % 3 == 1)  # MIXED[1], group 0
    in_second = min(j for j in range(LANES, LANES + 3) if j % 3 == 2)  # MIXED[2], group 1
    # equality needs no learning: 512 steps (4 PPO iterations, two evaluations, ~70 episodes a
    # run) instead of the 4096 that learn the chain; the time left is mostly the compiles
    batch = chain_runs("ppo", cell, BATCH_STEPS)
    assert len(batch.train) == len(cell)
    for i, at in ((1, last_in_first), (2, in_second)):
        alone = chain_runs("ppo", [MIXED[i]], BATCH_STEPS)
        assert alone.train[0] == batch.train[at]
        assert alone.evals[0] == batch.evals[at]
        assert alone.visits[0] == batch.visits[at]
    starts = [np.array(t["episode_start"]) for t in batch.train]
    assert set(starts[0]) == {-1}
    assert set(starts[2]) <= {3, 7} and len(set(starts[2])) == 2
    assert {-1, 3, 7} == set(starts[1])
    # the standard base of run 1 starts at cell 0: its base episodes are the longest ones
    ends = np.array(batch.train[1]["episode_end_step"])
    assert (np.diff(ends) >= 0).all() and ends[-1] <= batch.steps


@pytest.mark.slow
def test_cartpole_ppo_run_is_the_same_alone_and_in_a_wide_cell():
    """Regression: XLA compiles a vmapped program differently at widths of 8 and more, and
    CartPole PPO turned those last bits into another learning curve, so a run trained in a cell
    of 80 could not be re-done alone (summary.episodes 386 in its cell, 382 alone). Every
    program now runs LANES runs."""
    from symseed.agents.jax import train_batch

    def cfg(seed: int, p: float = 0.0, base: str = "standard") -> RunConfig:
        return default_config("CartPole-v1", "ppo", impl="jax", budget_steps=20480,
                              eval_every=10240, eval_episodes=3, base=base, p_seed=p, seed=seed)

    r = cfg(7)
    others = [cfg(s, 0.5 if s % 2 else 0.0, "uniform" if s % 3 else "standard")
              for s in range(1, 11)]
    alone = train_batch([r])[0]
    for cell, at in ((others[:3] + [r] + others[3:], 3), (others[:9] + [r], 9)):
        inside = train_batch(cell)[at]
        assert inside.train == alone.train and inside.eval == alone.eval
        assert inside.visits == alone.visits


@pytest.mark.slow  # in ./run slow: the default suite stays under CI's 6 minutes
def test_ppo_batch_size_above_the_rollout_is_one_minibatch_of_the_rollout():
    """SB3 samples a rollout smaller than batch_size as one minibatch (zoo MountainCarContinuous
    PPO: n_steps 8, batch_size 256); the JAX mapping refused it."""
    small = {**CHAIN["ppo"][0], "n_envs": 1, "n_steps": 8, "n_epochs": 2}
    runs = [RunInput(0, 0.0, "uniform", [])]
    outs = [train_runs(chain_port(), "ppo", {**small, "batch_size": b}, 256, 128,
                       {"paper10": STATES, "standard": STATES}, runs, CHAIN_GRID)
            for b in (256, 8)]
    assert outs[0].train == outs[1].train and outs[0].evals == outs[1].evals


def test_plan_chunks_follows_the_schedule():
    chunks = plan_chunks(budget=1000, iteration=256, eval_every=300, max_iterations=100)
    assert [(c.iterations, c.mark, c.evaluate) for c in chunks] == [
        (2, 300, True), (1, 600, True), (1, 900, True)]
    chunks = plan_chunks(budget=1024, iteration=256, eval_every=0, max_iterations=3)
    assert [(c.iterations, c.evaluate) for c in chunks] == [(3, False), (1, True)]


# -- RunConfig level: CartPole -----------------------------------------------------------------
SMALL_PPO = {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1}


@pytest.fixture(scope="module")
def cartpole_result() -> RunResult:
    config = default_config("CartPole-v1", "ppo", impl="jax", budget_steps=512, eval_every=256,
                            eval_episodes=3, base="standard", hyperparams=SMALL_PPO)
    return run(config)


def test_run_result_has_both_protocols_at_the_schedule(cartpole_result, tmp_path):
    r = cartpole_result
    assert [(e["step"], e["protocol"], e["n"]) for e in r.eval] == [
        (256, "paper10", 10), (256, "standard", 3), (512, "paper10", 10), (512, "standard", 3)]
    assert r.summary["env_steps"] == 512 and r.summary["episodes"] == len(r.train["episode_reward"])
    assert r.versions["jax"] and r.versions["rejax"]
    assert r.visits["distinct"] > 0 and sum(r.visits["counts"]) >= 512
    assert set(r.train["episode_start"]) == {-1}
    back = RunResult.load(r.save(tmp_path / "run"))
    assert back.to_json() == r.to_json()
    assert back.config.impl == "jax" and back.config.hyperparams["n_steps"] == 64


@pytest.mark.parametrize("make", [
    lambda: RunConfig("CartPole-v1", "q-learning", impl="jax", budget_steps=100),
    lambda: run(default_config("symseed/OfficeWorld1-v0", "ppo", impl="jax", budget_steps=100)),
    lambda: run(default_config("CartPole-v1", "ppo", impl="jax", episodes=10)),
    lambda: run(default_config("CartPole-v1", "ppo", impl="jax", budget_steps=100,
                               hyperparams={"n_steps": 10, "batch_size": 4, "n_envs": 1})),
    lambda: run(default_config("CartPole-v1", "dqn", impl="jax", budget_steps=100,
                               hyperparams={"not_a_knob": 1})),
    lambda: run(default_config("CartPole-v1", "sac", impl="jax", budget_steps=100)),
], ids=["q-learning", "no-port", "episodes", "batch-size", "unknown-hyper", "sac-discrete"])
def test_bad_input_is_a_one_line_usage_error(make):
    with pytest.raises(UsageError) as e:
        make()
    assert "\n" not in str(e.value)


def test_sweep_groups_jax_runs_by_cell():
    from symseed.experiments import batched
    from symseed.experiments.config import SweepConfig, expand

    sweep = SweepConfig.from_dict({
        "name": "t", "runs": 2, "p_seeds": [0.0, 0.5],
        "grid": [{"envs": ["CartPole-v1"], "algos": ["ppo"], "impl": "jax", "budget_steps": 512,
                  "eval_unit": "steps", "eval_every": 256},
                 {"envs": ["CartPole-v1"], "algos": ["dqn"], "budget_steps": 100,
                  "eval_unit": "steps", "eval_every": 50}]})
    specs = expand(sweep)
    items, groups = batched.group_items(specs)
    assert len(items) == 1 + 4  # one cell of four jax runs, four sb3 runs
    (key, runs), = groups.items()
    assert key.startswith(batched.GROUP_PREFIX) and len(runs) == 4
    fake = {"__jax_batch__": [{"run": s.run_id} for s in runs]}
    assert [rid for rid, _ in batched.unpack(key, fake, groups)] == [s.run_id for s in runs]
    err = RuntimeError("boom")
    assert all(r is err for _, r in batched.unpack(key, err, groups))


def test_a_wide_cell_is_one_item_per_program_of_lanes_runs():
    """A cell of 40 runs: items of 16, 16 and 8 (the programs it runs), saved as each ends."""
    from symseed.agents.jax.train import LANES
    from symseed.experiments import batched
    from symseed.experiments.config import SweepConfig, expand

    sweep = SweepConfig.from_dict({
        "name": "t", "runs": 10, "p_seeds": [0.0, 0.2, 0.5, 1.0],
        "grid": [{"envs": ["CartPole-v1"], "algos": ["ppo"], "impl": "jax", "budget_steps": 512,
                  "eval_unit": "steps", "eval_every": 256}]})
    specs = expand(sweep)
    items, groups = batched.group_items(specs)
    assert [len(r) for r in groups.values()] == [LANES, LANES, 40 - 2 * LANES]
    assert [s.run_id for r in groups.values() for s in r] == [s.run_id for s in specs]
    assert [k for k, _ in items] == list(groups)


@struct.dataclass
class _State:
    rng: Any
    w: Any
    buffer: Any
    step: Any


def _update(ts: _State) -> _State:
    rng, k = jax.random.split(ts.rng)
    i = jax.random.randint(k, (), 0, ts.buffer.shape[0])
    return ts.replace(rng=rng, w=ts.w * 0.5 + ts.buffer[i])


def test_gated_updates_equal_the_cond_over_the_whole_state_under_vmap():
    from symseed.agents.jax.algos import gated_updates

    lanes = 4
    ts = _State(jax.random.split(jax.random.PRNGKey(0), lanes), jnp.ones((lanes, 3)),
                jax.random.normal(jax.random.PRNGKey(1), (lanes, 50, 3)),
                jnp.array([0, 5, 10, 20]))

    def whole(ts: _State) -> _State:
        return jax.lax.cond(ts.step > 7, lambda s: jax.lax.fori_loop(
            0, 3, lambda _, x: _update(x), s), lambda s: s, ts)

    def gated(ts: _State) -> _State:
        return gated_updates(ts.step > 7, 3, _update, ts, ("rng", "w"))

    a, b = jax.jit(jax.vmap(whole))(ts), jax.jit(jax.vmap(gated))(ts)
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    assert not np.array_equal(np.asarray(b.w[2]), np.asarray(ts.w[2]))  # updated past 7
    np.testing.assert_array_equal(np.asarray(b.w[:2]), np.asarray(ts.w[:2]))  # not before


def test_gated_updates_refuse_an_update_that_changes_an_uncarried_field():
    from symseed.agents.jax.algos import gated_updates

    ts = _State(jax.random.PRNGKey(0), jnp.ones(3), jnp.zeros((5, 3)), jnp.array(9))
    with pytest.raises(AssertionError, match="'w'"):
        gated_updates(ts.step > 7, 2, _update, ts, ("rng",))


def test_dqn_epsilon_follows_sb3_when_the_exploration_lasts_under_one_step():
    """exploration_fraction x budget below one step: optax's linear schedule over 0 steps held
    eps_start (all actions random) for the whole run; SB3 takes eps_end after step 0."""
    from symseed.agents.jax.hyperparams import build

    port = chain_port()

    def eps(fraction: float, budget: int) -> list[float]:
        algo = build("dqn", port.env, port.params, {"exploration_fraction": fraction,
                                                   "exploration_initial_eps": 1.0,
                                                   "exploration_final_eps": 0.05}, budget)
        return [float(algo.epsilon_schedule(jnp.asarray(t))) for t in (0, 1, 50, 99)]

    assert eps(0.0, 100) == pytest.approx([1.0, 0.05, 0.05, 0.05])
    assert eps(0.001, 100) == pytest.approx([1.0, 0.05, 0.05, 0.05])
    assert eps(0.5, 100) == pytest.approx([1.0, 1.0 - 0.95 / 50, 0.05, 0.05])  # unchanged


def test_an_eval_schedule_finer_than_one_iteration_is_refused():
    """eval_every below n_envs x n_steps collapsed several evaluations into one, silently."""
    config = default_config("CartPole-v1", "ppo", impl="jax", budget_steps=1024, eval_every=100,
                            hyperparams=SMALL_PPO)
    with pytest.raises(UsageError, match=r"eval_every 100 steps is below one training "
                                         r"iteration of 128 steps \(n_envs x n_steps\)"):
        run(config)
    from symseed.agents.jax.train import check_jax_config

    check_jax_config(config.replace(eval_every=128))


# -- checkpoints -------------------------------------------------------------------------------
@pytest.mark.slow  # three compiles; the file format's checks are in test_jax_checkpoint.py
def test_a_group_killed_after_a_chunk_resumes_to_the_same_records(tmp_path):
    """The group stops past its deadline after its first chunk, with a checkpoint; a new call
    resumes from it and ends with the records of a group that never stopped."""
    import time

    from symseed.errors import TimeLimitReached

    hyper, _ = CHAIN["ppo"]
    steps = 2048
    runs = [RunInput(0, 0.5, "standard", PARTS), RunInput(1, 0.0, "uniform", [])]

    def train(**kw: Any) -> Any:
        return train_runs(chain_port(), "ppo", hyper, steps, steps // 4,
                          {"paper10": STATES, "standard": STATES}, runs, CHAIN_GRID, **kw)

    whole = train()
    with pytest.raises(TimeLimitReached):
        train(deadline=time.monotonic(), checkpoints=tmp_path, identity="t")
    (saved,) = tmp_path.iterdir()
    assert (saved / "meta.json").is_file()
    resumed = train(checkpoints=tmp_path, identity="t")
    assert resumed.train == whole.train and resumed.evals == whole.evals
    assert resumed.visits == whole.visits
    assert not any(tmp_path.iterdir())  # removed once the group ended
