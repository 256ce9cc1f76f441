"""Deep paths: a loop of L dependent decisions, L = 8..128 (..64 with --quick): solver calls
per decision and wall time against L (benchmarks/README.md, "Deep paths"). Part of
``run.py``."""

from __future__ import annotations

from typing import Any

from benchlib import LINEAR_SLOPE_MAX, GeneratedModules, fmt_s, log, loglog_fit, timed

import symseed


def source_deep(L: int) -> tuple[str, dict[str, tuple[float, float]]]:
    """One real variable, a loop of L dependent decisions: ``x = x + 0.01; if x > C[i]: n += 1``
    with thresholds that the loop crosses in order, so L + 1 feasible paths (each returns its
    own n) and, on every path, decisions that follow from the earlier ones."""
    cs = tuple(round(0.01 * (i + 1) + (i + 0.5) / L, 12) for i in range(L))
    lines = [f"C = {cs!r}", "", "def step(x):", "    n = 0", f"    for i in range({L}):",
             "        x = x + 0.01", "        if x > C[i]:", "            n += 1", "    return n"]
    return "\n".join(lines) + "\n", {"x": (0.0, 1.0)}


def bench_deep(Ls: list[int], mods: GeneratedModules) -> dict[str, Any]:
    rows = []
    for L in Ls:
        src, state = source_deep(L)
        fn = mods.load(f"_symseed_bench_deep_{L}", src)
        t, r = timed(lambda fn=fn, state=state: symseed.partition(fn, state=state))
        returns = sorted(p.returns for p in r.partitions)
        valid = (returns == list(range(L + 1)) and not r.unknown and not r.truncated
                 and all(p.status in ("sat", "delta-sat") for p in r.partitions))
        rows.append({"L": L, "paths": r.stats.paths, "unknown": len(r.unknown), "truncated": r.truncated,
                     "valid": valid, "seconds": t, "solver_calls": r.stats.solver_calls,
                     "calls_per_decision": r.stats.solver_calls / L, "concolic_runs": r.stats.runs,
                     "numeric_searches": r.stats.numeric_searches})
        log(f"deep L={L}: {r.stats.paths} paths, {r.stats.solver_calls} solver calls, {t:.3f} s"
            f"{'' if valid else '  INVALID'}")
    Lx = [row["L"] for row in rows]
    fit_calls = loglog_fit(Lx, [row["solver_calls"] for row in rows])
    fit_time = loglog_fit(Lx, [row["seconds"] for row in rows])
    big = [row for row in rows if row["L"] >= 32]
    fit_calls_big = loglog_fit([r_["L"] for r_ in big], [r_["solver_calls"] for r_ in big]) if len(big) >= 2 else None
    return {"description": "1 real variable, a loop of L dependent decisions `x = x + 0.01; if x > C[i]:` "
                           "(L + 1 paths, path length L)",
            "rows": rows, "fit_calls": fit_calls, "fit_calls_L_ge_32": fit_calls_big, "fit_time": fit_time,
            "all_valid": all(row["valid"] for row in rows),
            "calls_linear": (fit_calls_big or fit_calls)["slope"] <= LINEAR_SLOPE_MAX}


def markdown(res: dict[str, Any]) -> list[str]:
    """The table and fits (none without the section)."""
    L: list[str] = []
    dp = res.get("deep")
    if dp:
        L.append(f"Deep paths: {dp['description']}; every row checked: L + 1 partitions returning 0 … L, "
                 f"nothing unknown ({'all valid' if dp['all_valid'] else 'SOME INVALID'}). One run per row.")
        L.append("")
        L.append("| L | Paths | Solver calls | Calls per decision | Concolic runs | Wall time |")
        L.append("|---:|---:|---:|---:|---:|---:|")
        for row in dp["rows"]:
            L.append(f"| {row['L']} | {row['paths']:,} | {row['solver_calls']:,} | {row['calls_per_decision']:.2f} | "
                     f"{row['concolic_runs']:,} | {fmt_s(row['seconds'])} |")
        L.append("")
        fb = dp.get("fit_calls_L_ge_32")
        L.append(f"Log-log fit against L: solver calls slope {dp['fit_calls']['slope']:.2f} over all L (R² {dp['fit_calls']['r2']:.3f})"
                 + (f", {fb['slope']:.2f} over L ≥ 32 (R² {fb['r2']:.3f})" if fb else "")
                 + f" — {'linear' if dp['calls_linear'] else 'NOT linear'} (threshold {LINEAR_SLOPE_MAX}); wall time slope "
                 f"{dp['fit_time']['slope']:.2f} (R² {dp['fit_time']['r2']:.3f}: each of the L + 1 paths is a run of L "
                 "decisions, replayed to validate, so time grows as L²).")
        L.append("")
    return L
