"""Sampling first (``Options.sample_first``): off, automatic (the default) and up to 100,000
runs before the solver, on Safari, the Gymnasium rows and both scaling families, interleaved
(benchmarks/README.md, "Sampling first"). Part of ``run.py``."""

from __future__ import annotations

import statistics
from collections.abc import Callable
from typing import Any

from benchlib import GeneratedModules, fmt_s, log, timed
from gym_envs import ENVS
from safari_api import SAFARI_ACTION, SAFARI_STATE, load_safari
from scaling import FAMILIES

import symseed
from symseed.partitioning import run_analysis
from symseed.targets import env_target

SAMPLE_COUNTS: tuple[int | None, ...] = (0, None, 100_000)  # off, automatic (the default), before the solver


def bench_sampling(mods: GeneratedModules, n: int, kmax: int) -> dict[str, Any]:
    """``Options(sample_first=N)``: off (0), automatic (None, the default) and up to 100,000
    runs before the solver, on the same targets, interleaved in the same run: median wall time,
    partitions (must not change), solver calls, runs."""
    targets: list[tuple[str, Callable[[symseed.Options], Any]]] = []
    step = load_safari()
    targets.append(("Safari Car", lambda o: symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION, options=o)))
    for env_id in ENVS:
        t = env_target(env_id)
        targets.append((env_id, lambda o, t=t: run_analysis(t.call, t.state, t.action, o, t.label, t.module_globals)))
    for family in FAMILIES:
        src, state = FAMILIES[family][0](kmax)
        fn = mods.load(f"_symseed_bench_sample_{family}_{kmax}", src)
        targets.append((f"{family} k={kmax}", lambda o, fn=fn, state=state: symseed.partition(fn, state=state, options=o)))
    rows = []
    for label, run in targets:
        times: dict[int | None, list[float]] = {c: [] for c in SAMPLE_COUNTS}
        last: dict[int | None, Any] = {}
        for c in SAMPLE_COUNTS:
            run(symseed.Options(sample_first=c))  # warm-up
        for _ in range(n):
            for c in SAMPLE_COUNTS:
                dt, r = timed(lambda c=c, run=run: run(symseed.Options(sample_first=c)))
                times[c].append(dt)
                last[c] = r
        base = statistics.median(times[0])  # sampling off
        row = {"target": label, "by_samples": {}}
        for c in SAMPLE_COUNTS:
            r = last[c]
            med = statistics.median(times[c])
            row["by_samples"][str(c)] = {"median_s": med, "vs_no_sampling": med / base,
                                         "partitions": len(r.partitions), "unknown": len(r.unknown),
                                         "solver_calls": r.stats.solver_calls, "concolic_runs": r.stats.runs}
        row["same_partitions"] = len({(len(last[c].partitions), len(last[c].unknown)) for c in SAMPLE_COUNTS}) == 1
        rows.append(row)
        log(f"sampling {label}: " + ", ".join(f"{c}: {statistics.median(times[c]):.3f} s" for c in SAMPLE_COUNTS))
    return {"counts": list(SAMPLE_COUNTS), "n": n, "rows": rows}


def markdown(res: dict[str, Any]) -> list[str]:
    """The table (none without the section)."""
    L: list[str] = []
    sp = res.get("sampling")
    if sp:
        counts = sp["counts"]
        L.append(f"Sampling first (`Options(sample_first=N)`): off (0), automatic (None, the default: once 64 paths "
                 f"are known) and up to 100,000 runs before the solver, interleaved in the same run "
                 f"(median of {sp['n']} after a warm-up; × = time / time with sampling off):")
        L.append("")
        names = {"0": "off", "None": "auto (default)", "100000": "first"}
        L.append("| Target | " + " | ".join(f"{names.get(str(c), c)}: time (×), calls, runs" for c in counts) + " | Same partitions |")
        L.append("|---|" + "---:|" * len(counts) + "---|")
        for row in sp["rows"]:
            cells = []
            for c in counts:
                b = row["by_samples"][str(c)]
                cells.append(f"{fmt_s(b['median_s'])} ({b['vs_no_sampling']:.2f}), {b['solver_calls']:,}, {b['concolic_runs']:,}")
            L.append(f"| {row['target']} | " + " | ".join(cells) + f" | {'yes' if row['same_partitions'] else 'NO'} |")
        L.append("")
    return L
