"""The acceptance check of k-step seed files, shared by the horizon and backward tests."""

from __future__ import annotations

import gymnasium as gym

import symseed
from symseed.seeding import SeedSet


def replay_on_env(env_id: str, seeds: SeedSet, **make_kwargs: object) -> None:
    """Reset the real environment (``gym.make(env_id, **make_kwargs)``), set each seed's state,
    take its plan's k actions: the goal (success) is reached at step k and not before."""
    env = gym.make(env_id, **make_kwargs)
    try:
        for s in seeds.seeds:
            env.reset(seed=0)
            symseed.envs.set_state(env, tuple(s.state[n] for n in seeds.state_names))
            reached = None
            for j, action in enumerate(s.plan or (), start=1):
                _obs, _r, terminated, _trunc, info = env.step(int(action["a"]))
                if info.get("is_success", terminated):
                    reached = j
                    break
            assert reached == s.k, (s.state, s.plan, reached)
    finally:
        env.close()
