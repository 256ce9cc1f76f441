"""TEMPORARY stand-in for symseed.agents (until the agents branch lands): the interface only."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.errors import UsageError

ALGOS = ("q-learning", "cat-rl", "dqn", "ppo", "a2c", "sac", "td3")
PAPER_PAIRS = (("symseed/SafariCar-v0", "q-learning"), ("symseed/OfficeWorld2-v0", "cat-rl"))


@dataclass(frozen=True)
class RunConfig:
    env_id: str
    algo: str
    p_seed: float = 0.0
    seed: int = 0
    episodes: int | None = 50
    budget_steps: int | None = None
    eval_every: int = 10
    eval_episodes: int = 3
    hyperparams: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunConfig:
        names = {f.name for f in dataclasses.fields(cls)}
        for k in d:
            if k not in names:
                raise UsageError(f"RunConfig: unknown key {k!r}")
        return cls(**d)


def default_config(env_id: str, algo: str, **overrides: Any) -> RunConfig:
    return RunConfig.from_dict({"env_id": env_id, "algo": algo, **overrides})


class _Result:
    def __init__(self, d: dict[str, Any]) -> None:
        self.d = d

    def to_json(self) -> dict[str, Any]:
        return self.d


def run(config: RunConfig, *, progress: bool = False, cache_dir: Any = None) -> _Result:
    key = json.dumps(config.to_dict(), sort_keys=True).encode()
    rng = np.random.default_rng(int(hashlib.sha256(key).hexdigest()[:8], 16))
    n = int(config.episodes or 20)
    rew = (rng.normal(size=n) + config.p_seed * 2).round(3).tolist()
    succ = (rng.random(n) < 0.2 + 0.5 * config.p_seed).tolist()
    lengths = rng.integers(1, 50, size=n).tolist()
    ends = np.cumsum(lengths).tolist()
    evals = []
    for ep in range(config.eval_every, n + 1, config.eval_every):
        for proto in ("paper10", "standard"):
            m = float(rng.normal() + config.p_seed)
            evals.append({"episode": ep, "step": int(ends[ep - 1]), "protocol": proto,
                          "mean_reward": m, "min_reward": m - 1, "max_reward": m + 1,
                          "success_rate": float(rng.random()), "n": 10})
    cells = [[int(i), int(j)] for i, j in rng.integers(0, 8, size=(10, 2))]
    return _Result({
        "schema": "symseed.run/1", "config": config.to_dict(),
        "versions": {"symseed": "0.1.0", "python": "3", "numpy": np.__version__,
                     "gymnasium": "x", "stable_baselines3": None, "torch": None},
        "seeds": {"partitions": 3, "seeds": 9, "cache_key": "k"},
        "train": {"episode_reward": rew, "episode_length": lengths, "episode_success": succ,
                  "episode_start": [-1] * n, "episode_end_step": ends},
        "eval": evals,
        "visits": {"grid": {"names": ["p", "v"], "low": [-1.2, -0.07], "high": [2.4, 0.07],
                            "bins": [8, 8]}, "distinct": 10, "max_freq": 5, "mean_freq": 2.0,
                   "std_freq": 1.0, "cells": cells, "counts": [3] * 10},
        "summary": {"episodes": n, "env_steps": int(ends[-1]), "wall_seconds": float(rng.random()),
                    "mean_train_reward": float(np.mean(rew)), "max_train_reward": max(rew),
                    "train_success_rate": float(np.mean(succ)),
                    "final_standard_mean_reward": 0.0, "final_standard_success": 0.0,
                    "final_paper10_mean_reward": 0.0, "final_paper10_success": 0.0},
    })


def fake_task(config: dict[str, Any]) -> dict[str, Any]:
    return run(RunConfig.from_dict(config)).to_json()
