"""Safari Car (``examples/safari.py:step``, all three actions) through ``symseed.partition``:
median/min/max wall time of N runs after one warm-up; partitions, unknown, solver calls
(benchmarks/README.md, "Safari Car"). Part of ``run.py``."""

from __future__ import annotations

import statistics
from collections.abc import Callable
from typing import Any

from benchlib import ROOT, log, result_counts, summary, warm_then_timed

import symseed
from symseed.targets import load_function

SAFARI_FILE = ROOT / "examples" / "safari.py"

SAFARI_STATE = {"p": (-1.2, 2.4), "v": (-0.07, 0.07)}
SAFARI_ACTION = {"a": [0, 1, 2]}
SAFARI_CLI_ARGS = ["--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07", "--action", "a=0,1,2"]

# Targets of the brief: Safari < 1 s (aim 0.3 s)
SAFARI_TARGET_S, SAFARI_AIM_S = 1.0, 0.3


def load_safari() -> Callable[..., Any]:
    return load_function(f"{SAFARI_FILE}:step")


def bench_safari(n: int) -> tuple[dict[str, Any], Any]:
    step = load_safari()

    def once():
        return symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION)

    log("safari: warm-up")
    times, results = warm_then_timed(once, n, lambda i, t, r: log(
        f"safari: run {i + 1}/{n}: {t:.3f} s, {len(r.partitions)} partitions, "
        f"{r.stats.solver_calls} solver calls"))
    last = results[-1]
    out = {
        "target": "examples/safari.py:step",
        "state": {k: list(v) for k, v in SAFARI_STATE.items()},
        "action": SAFARI_ACTION,
        "n": n,
        "warmup": 1,
        **summary(times),
        **result_counts(last),
        "partitions_per_run": [len(r.partitions) for r in results],
        "unknown_per_run": [len(r.unknown) for r in results],
        "solver_calls_per_run": [r.stats.solver_calls for r in results],
        "concolic_runs_per_run": [r.stats.runs for r in results],
        "partitions_per_s": len(last.partitions) / statistics.median(times),
        "target_s": SAFARI_TARGET_S,
        "aim_s": SAFARI_AIM_S,
        "meets_target": statistics.median(times) < SAFARI_TARGET_S,
        "meets_aim": statistics.median(times) <= SAFARI_AIM_S,
        "consistent": len({(len(r.partitions), len(r.unknown)) for r in results}) == 1,
    }
    return out, last
