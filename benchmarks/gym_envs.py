"""Gymnasium CartPole-v1, MountainCar-v0, Pendulum-v1, unmodified, through ``env_target`` +
``run_analysis`` (benchmarks/README.md, "Gymnasium rows"). Part of ``run.py``."""

from __future__ import annotations

import statistics
from typing import Any

from benchlib import log, result_counts, summary, timed, warm_then_timed

import symseed
from symseed.partitioning import run_analysis
from symseed.targets import env_target

ENVS = ["CartPole-v1", "MountainCar-v0", "Pendulum-v1"]


def bench_env(env_id: str, n: int) -> dict[str, Any]:
    t_load, t = timed(lambda: env_target(env_id))

    def once():
        return run_analysis(t.call, t.state, t.action, symseed.Options(), t.label, t.module_globals)

    times, results = warm_then_timed(once, n)
    last = results[-1]
    log(f"env {env_id}: {statistics.median(times):.3f} s, {len(last.partitions)} partitions")
    return {"env": env_id, "load_s": t_load, "n": n, "warmup": 1, **summary(times),
            **result_counts(last),
            "state": [v.to_json() for v in t.state], "action": [v.to_json() for v in t.action],
            "solver_calls_per_run": [r.stats.solver_calls for r in results],
            "partitions_per_run": [len(r.partitions) for r in results]}
