"""SymSeedReset: env checker, forced states, reproducibility, vector envs, SB3."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import symseed
from symseed.envs import CLASSIC_IDS, ENV_IDS, get_state
from symseed.seeding import SeedSet, SymSeedReset

from seeding_cache import seeds_of

SAFARI = "symseed/SafariCar-v0"
FAST_IDS = [e for e in ENV_IDS + CLASSIC_IDS if e != "Acrobot-v1"]  # Acrobot: partition is minutes


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped version")
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
@pytest.mark.parametrize("env_id", FAST_IDS)
def test_check_env_passes_and_resets_are_seeded(env_id):
    seeds = seeds_of(env_id, k=3)
    env = SymSeedReset(gym.make(env_id).unwrapped, seeds, p_seed=0.5)
    check_env(env, skip_render_check=True)
    wrapped = SymSeedReset(gym.make(env_id), seeds, p_seed=1.0)
    for i in range(30):
        obs, info = wrapped.reset(seed=i if i % 10 == 0 else None)
        assert wrapped.observation_space.contains(obs)
        pid = info["symseed"]
        assert isinstance(pid, int)
        state = get_state(wrapped)
        assert any(np.allclose(state, row) for row in seeds.states_of(pid))


def test_acrobot_adapter_with_a_hand_made_seed_set():
    env_id = "Acrobot-v1"
    part = {"schema": "symseed.partitioning/1", "target": "--env Acrobot-v1",
            "state": [{"name": n, "type": "real", "low": lo, "high": hi} for n, lo, hi in
                      zip(symseed.envs.state_spec(env_id).names, symseed.envs.state_spec(env_id).low,
                          symseed.envs.state_spec(env_id).high)],
            "action": [{"name": "a", "type": "int", "values": [0, 1, 2]}],
            "partitions": [{"id": 0, "action": {"a": 0}, "condition": "true", "smtlib": "(assert true)",
                            "status": "sat", "delta": 0.0,
                            "witness": {"theta1": 0.1, "theta2": 0.2, "theta1_dot": 0.0, "theta2_dot": 0.0},
                            "returns": []}],
            "unknown": [], "infeasible": 0, "truncated": False, "stats": {}}
    from symseed.seeding import Seed

    seeds = SeedSet(part, (Seed(0, part["partitions"][0]["witness"], "witness"),), env_id)
    env = SymSeedReset(gym.make(env_id), seeds, p_seed=1.0)
    obs, info = env.reset(seed=0)
    assert info["symseed"] == 0 and np.allclose(get_state(env), (0.1, 0.2, 0.0, 0.0))


def test_options_state_still_forces_the_state(safari_seeds):
    env = SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=1.0)
    obs, info = env.reset(seed=1, options={"state": (0.25, 0.01)})
    assert info["symseed"] == "given" and get_state(env) == (0.25, 0.01)
    cart = SymSeedReset(gym.make("CartPole-v1"), seeds_of("CartPole-v1", k=3), p_seed=1.0)
    obs, info = cart.reset(options={"state": (0.1, 0.0, 0.05, 0.0)})
    assert info["symseed"] == "given" and np.allclose(obs, (0.1, 0.0, 0.05, 0.0))


def test_reset_seed_is_reproducible(safari_seeds):
    a = SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=0.5)
    b = SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=0.5)
    ra = [a.reset(seed=7)] + [a.reset() for _ in range(20)]
    rb = [b.reset(seed=7)] + [b.reset() for _ in range(20)]
    for (oa, ia), (ob, ib) in zip(ra, rb):
        assert np.array_equal(oa, ob) and ia == ib
    assert len({ia["symseed"] for _, ia in ra}) > 2


def test_seed_file_path_is_accepted(tmp_path, safari_seeds):
    path = tmp_path / "seeds.json"
    safari_seeds.save(path)
    env = SymSeedReset(gym.make(SAFARI), str(path), p_seed=1.0)
    assert isinstance(env.reset(seed=0)[1]["symseed"], int)


def test_sync_vector_env_autoresets_are_seeded_and_p_seed_is_settable(safari_seeds):
    n = 3
    venv = gym.vector.SyncVectorEnv(
        [lambda: SymSeedReset(gym.make(SAFARI, max_episode_steps=5), safari_seeds, p_seed=1.0)
         for _ in range(n)])
    obs, infos = venv.reset(seed=0)
    assert all(isinstance(x, (int, np.integer)) for x in infos["symseed"])
    autoresets = 0
    rng = np.random.default_rng(0)
    for _ in range(60):
        obs, rew, term, trunc, infos = venv.step(rng.integers(3, size=n))
        if "symseed" in infos:  # next-step autoreset: the reset's info arrives here
            mask = infos["_symseed"]
            autoresets += int(mask.sum())
            assert all(isinstance(int(x), int) and x != -1 for x in infos["symseed"][mask])
    assert autoresets >= 20  # episodes of 5 steps: every 6th step of each env resets
    venv.set_attr("p_seed", 0.0)
    assert venv.get_attr("p_seed") == (0.0, 0.0, 0.0)
    obs, infos = venv.reset()
    assert list(infos["symseed"]) == ["uniform"] * n
    venv.call("set_p_seed", 1.0)
    assert venv.get_attr("p_seed") == (1.0, 1.0, 1.0)
    venv.close()


_AUTORESET = {"next-step": gym.vector.AutoresetMode.NEXT_STEP,
              "same-step": gym.vector.AutoresetMode.SAME_STEP,
              "disabled": gym.vector.AutoresetMode.DISABLED}


def _vector_sources(venv, steps: int, manual_reset: bool) -> list:
    """Every ``info["symseed"]`` a vector env reports over ``steps`` random steps."""
    sources = []

    def collect(infos):
        if "symseed" in infos:
            sources.extend(infos["symseed"][infos["_symseed"]].tolist())

    _, infos = venv.reset(seed=0)
    collect(infos)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        _, _, term, trunc, infos = venv.step(
            rng.integers(venv.single_action_space.n, size=venv.num_envs))
        collect(infos)
        done = term | trunc
        if manual_reset and done.any():
            _, infos = venv.reset(options={"reset_mask": done})
            collect(infos)
    return sources


@pytest.mark.parametrize("vector", ["sync", "async"])
@pytest.mark.parametrize("mode", list(_AUTORESET))
@pytest.mark.parametrize("env_id", ["CartPole-v1", SAFARI])
@pytest.mark.parametrize("base", ["uniform", "standard"])
def test_vector_envs_mix_partition_ids_and_base_starts(vector, mode, env_id, base):
    """Regression: with p_seed < 1 a vector env batched the first reset's int partition id into
    an integer array, and the next base start's "uniform" crashed it (every autoreset mode)."""
    seeds = seeds_of(env_id, k=3)
    cls = gym.vector.SyncVectorEnv if vector == "sync" else gym.vector.AsyncVectorEnv
    venv = cls([lambda: SymSeedReset(gym.make(env_id, max_episode_steps=4), seeds, p_seed=0.5,
                                     base=base) for _ in range(3)],
               autoreset_mode=_AUTORESET[mode])
    try:
        sources = _vector_sources(venv, 40, manual_reset=mode == "disabled")
    finally:
        venv.close()
    ids = [s for s in sources if not isinstance(s, str)]
    assert set(sources) - set(ids) == {base}
    assert ids and all(isinstance(s, int) and s in seeds.partition_ids for s in ids)
    assert len(sources) >= 3 * 8  # episodes of at most 4 steps: 8 or more resets per env


def test_stable_baselines3_make_vec_env_every_reset_seeded(safari_seeds):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_util import make_vec_env

    n = 2
    venv = make_vec_env(SAFARI, n_envs=n, seed=0, wrapper_class=SymSeedReset,
                        wrapper_kwargs={"seeds": safari_seeds, "p_seed": 1.0},
                        env_kwargs={"max_episode_steps": 7})  # many autoresets
    venv.reset()
    assert all(isinstance(info["symseed"], int) for info in venv.reset_infos)
    autoresets = 0
    rng = np.random.default_rng(0)
    for _ in range(400):
        _obs, _rew, dones, _infos = venv.step(rng.integers(3, size=n))
        for i in np.flatnonzero(dones):
            autoresets += 1
            assert isinstance(venv.reset_infos[i]["symseed"], int)
    assert autoresets >= 80  # 400 steps of 7-step episodes in 2 envs
    venv.env_method("set_p_seed", 0.0)
    assert venv.get_attr("p_seed") == [0.0] * n
    venv.reset()
    assert [info["symseed"] for info in venv.reset_infos] == ["uniform"] * n
    venv.close()


def test_the_unwrapped_env_keeps_its_own_start_distribution(safari_seeds):
    """The wrapper draws through the env's start-state hook only during its own resets."""
    env = SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=1.0)
    env.reset(seed=0)
    assert env.unwrapped.start_sampler is None
    for i in range(20):
        env.unwrapped.reset(seed=i)
        p, v = get_state(env)
        assert -0.6 <= p <= -0.4 and v == 0.0  # SafariCarEnv's own start: the left valley
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"bogus": 1})
    assert env.unwrapped.start_sampler is None


@pytest.mark.parametrize("env_id", ["CartPole-v1", SAFARI])
def test_at_p1_the_base_changes_no_reset_and_no_step(env_id):
    """What lets a sweep derive a 100% run of one base from the other's (base_acts): the
    wrapper (SB3's path) gives the same starts, episodes and random draws for both bases."""
    seeds = seeds_of(env_id, k=3)
    traces = []
    for base in ("uniform", "standard"):
        env = SymSeedReset(gym.make(env_id, max_episode_steps=5), seeds, p_seed=1.0, base=base)
        env.action_space.seed(0)
        trace = []
        for i in range(40):
            obs, info = env.reset(seed=7 if i == 0 else None)
            trace.append((tuple(np.ravel(obs)), info["symseed"]))
            done = False
            while not done:
                obs, r, term, trunc, _ = env.step(env.action_space.sample())
                trace.append((tuple(np.ravel(obs)), float(r)))
                done = term or trunc
        traces.append(trace)
    assert traces[0] == traces[1]
    assert len({src for _, src in traces[0] if isinstance(src, int)}) >= 2
