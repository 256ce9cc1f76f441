"""Scaling: generated step functions with exactly 2**k feasible paths, k = 4..12 (..10 with
--quick), in two families, each row against an in-process floor, with a log-log fit of time
against paths (benchmarks/README.md, "Scaling"). Part of ``run.py``."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

from benchlib import LINEAR_SLOPE_MAX, GeneratedModules, fmt_s, log, loglog_fit, summary, timed

import symseed

# Targets of the brief: scaling linear and >= 300 validated paths/s (aim 1,000).
MIN_PATHS_PER_S, AIM_PATHS_PER_S = 300.0, 1000.0


def source_independent(k: int) -> tuple[str, dict[str, tuple[float, float]]]:
    """k real variables, k independent branches: 2**k paths, every one feasible; the return value
    is the bitmask of taken branches, so the 2**k witnesses must return 2**k distinct values."""
    xs = [f"x{i}" for i in range(k)]
    lines = [f"def step({', '.join(xs)}):", "    n = 0"]
    for i in range(k):
        c = round(0.1 * (i % 5) - 0.2, 2)
        lines += [f"    if x{i} > {c!r}:", f"        n += {2 ** i}"]
    lines.append("    return n")
    return "\n".join(lines) + "\n", {x: (-1.0, 1.0) for x in xs}


def source_tree(k: int) -> tuple[str, dict[str, tuple[float, float]]]:
    """One real variable, a complete binary decision tree of depth k (thresholds at the dyadic
    midpoints of [0, 1]): 2**k paths, each leaf returns its own number."""
    lines = ["def step(x):"]
    leaf = [0]

    def rec(lo: float, hi: float, d: int, ind: int) -> None:
        pad = " " * ind
        if d == 0:
            lines.append(f"{pad}return {leaf[0]}")
            leaf[0] += 1
            return
        mid = (lo + hi) / 2
        lines.append(f"{pad}if x <= {mid!r}:")
        rec(lo, mid, d - 1, ind + 4)
        lines.append(f"{pad}else:")
        rec(mid, hi, d - 1, ind + 4)

    rec(0.0, 1.0, k, 4)
    return "\n".join(lines) + "\n", {"x": (0.0, 1.0)}


FAMILIES = {
    "independent": (source_independent, "k real variables, k sequential `if x_i > c_i:` (path length k)"),
    "tree": (source_tree, "1 real variable, nested binary decision tree of depth k (path length k)"),
}


def _decision(family: str, k: int, bits: tuple[bool, ...]) -> tuple[int, float]:
    """The i-th decision of a generated function given the earlier outcomes: (variable index,
    threshold c) of ``x > c`` (independent) or ``x <= c`` (tree; True: the ``<=`` side)."""
    i = len(bits)
    if family == "independent":
        return i, round(0.1 * (i % 5) - 0.2, 2)
    lo, hi = 0.0, 1.0
    for b in bits:
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if b else (mid, hi)
    return 0, (lo + hi) / 2


def floor_scaling(family: str, k: int, fn: Callable[..., Any], state: dict[str, tuple[float, float]]) -> float:
    """The in-process floor of a 2^k-path function: a DFS over its decisions that spends one z3
    push/add/check/model/pop per branch not yet taken, and one plain call of ``fn`` per path,
    with the decisions known in advance (no tracing, no validation). Seconds."""
    import z3

    names = list(state)
    ctx = z3.Context()
    xs = [z3.Real(n, ctx) for n in names]
    s = z3.Solver(ctx=ctx)
    for x, n in zip(xs, names):
        s.add(x >= state[n][0], x <= state[n][1])

    def lit(bits: tuple[bool, ...], b: bool) -> Any:
        vi, c = _decision(family, k, bits)
        cond = xs[vi] > c if family == "independent" else xs[vi] <= c
        return cond if b else z3.Not(cond)

    def takes(bits: tuple[bool, ...], point: list[float]) -> bool:
        vi, c = _decision(family, k, bits)
        return point[vi] > c if family == "independent" else point[vi] <= c

    paths = [0]

    def dfs(bits: tuple[bool, ...], point: list[float]) -> None:
        if len(bits) == k:
            return
        b = takes(bits, point)
        s.push()
        s.add(lit(bits, b))
        dfs(bits + (b,), point)
        s.pop()
        s.push()
        s.add(lit(bits, not b))
        assert s.check() == z3.sat
        m = s.model()
        other = list(point)
        for j, x in enumerate(xs):
            v = m.eval(x, model_completion=False)
            if z3.is_rational_value(v):
                other[j] = float(v.as_fraction())
        fn(*other)
        paths[0] += 1
        dfs(bits + (not b,), other)
        s.pop()

    t0 = time.perf_counter()
    start = [(lo + hi) / 2 for lo, hi in state.values()]
    fn(*start)
    paths[0] += 1
    dfs((), start)
    dt = time.perf_counter() - t0
    assert paths[0] == 2 ** k
    return dt


def bench_scaling(family: str, ks: list[int], mods: GeneratedModules) -> dict[str, Any]:
    gen, desc = FAMILIES[family]
    rows = []
    for k in ks:
        src, state = gen(k)
        fn = mods.load(f"_symseed_bench_{family}_{k}", src)
        reps = 3  # a single run of a large k is at the mercy of a moment of load
        times, r = [], None
        for _ in range(reps):
            t, r = timed(lambda fn=fn, state=state: symseed.partition(fn, state=state))
            times.append(t)
        assert r is not None
        expected = 2 ** k
        distinct_returns = len({repr(p.returns) for p in r.partitions})
        valid = (r.stats.paths == expected and len(r.partitions) == expected and not r.unknown
                 and not r.truncated and distinct_returns == expected
                 and all(p.status in ("sat", "delta-sat") for p in r.partitions))
        med = statistics.median(times)
        floor = statistics.median(floor_scaling(family, k, fn, state) for _ in range(reps))
        rows.append({"k": k, "floor_s": floor, "vs_floor": med / floor, "expected_paths": expected, "paths": r.stats.paths,
                     "unknown": len(r.unknown), "truncated": r.truncated,
                     "distinct_returns": distinct_returns, "valid": valid, "reps": reps,
                     **summary(times), "paths_per_s": r.stats.paths / med,
                     "us_per_path": med / r.stats.paths * 1e6,
                     "us_per_path_per_decision": med / r.stats.paths / k * 1e6,
                     "solver_calls": r.stats.solver_calls, "concolic_runs": r.stats.runs,
                     "numeric_searches": r.stats.numeric_searches, "cvc5_calls": r.stats.cvc5_calls})
        log(f"scaling {family} k={k}: {r.stats.paths}/{expected} paths in {med:.3f} s "
            f"({r.stats.paths / med:,.0f} paths/s){'' if valid else '  INVALID'}")
    xs = [row["paths"] for row in rows]
    ys = [row["median_s"] for row in rows]
    fit_all = loglog_fit(xs, ys)
    big = [row for row in rows if row["k"] >= 8]
    fit_big = loglog_fit([r_["paths"] for r_ in big], [r_["median_s"] for r_ in big]) if len(big) >= 2 else None
    min_pps_big = min((row["paths_per_s"] for row in big), default=None)
    slope = (fit_big or fit_all)["slope"]
    return {"family": family, "description": desc, "rows": rows, "fit_all": fit_all,
            "fit_k_ge_8": fit_big, "min_paths_per_s_k_ge_8": min_pps_big,
            "paths_per_s_at_max_k": rows[-1]["paths_per_s"],
            "all_valid": all(row["valid"] for row in rows),
            "linear": slope <= LINEAR_SLOPE_MAX,
            "meets_min_rate": min_pps_big is not None and min_pps_big >= MIN_PATHS_PER_S,
            "meets_aim_rate": min_pps_big is not None and min_pps_big >= AIM_PATHS_PER_S}


def markdown(res: dict[str, Any]) -> list[str]:
    """Each family's table and fit."""
    L: list[str] = []
    for sc in res["scaling"]:
        L.append(f"Scaling, `{sc['family']}`: {sc['description']}; every row checked: paths == 2^k, "
                 f"nothing unknown, 2^k distinct return values ({'all valid' if sc['all_valid'] else 'SOME INVALID'}).")
        L.append("")
        L.append("| k | Paths | Wall time | In-process floor | × floor | Paths/s | µs per path | µs per path per decision | Solver calls |")
        L.append("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for row in sc["rows"]:
            L.append(f"| {row['k']} | {row['paths']:,} | {fmt_s(row['median_s'])} | {fmt_s(row['floor_s'])} | "
                     f"{row['vs_floor']:.2f} | {row['paths_per_s']:,.0f} | "
                     f"{row['us_per_path']:,.0f} | {row['us_per_path_per_decision']:,.0f} | {row['solver_calls']:,} |")
        fb = sc["fit_k_ge_8"]
        L.append("")
        L.append(f"Log-log fit of time vs paths: slope {sc['fit_all']['slope']:.2f} over all k "
                 f"(R² {sc['fit_all']['r2']:.3f})"
                 + (f", {fb['slope']:.2f} over k ≥ 8 (R² {fb['r2']:.3f})" if fb else "")
                 + f" — {'linear' if sc['linear'] else 'NOT linear'} (threshold {LINEAR_SLOPE_MAX}); "
                 f"slowest rate at k ≥ 8: {sc['min_paths_per_s_k_ge_8']:,.0f} paths/s.")
        L.append("")
    return L
