"""symseed benchmarks: speed, measured here and never in the tests.

    .venv/bin/python benchmarks/run.py [--quick] [--out benchmarks/results.json] [--cprofile]

One run measures, in this order and one thing at a time (nothing runs concurrently with a timed
section):

1. Safari Car (examples/safari.py:step, all three actions) through ``symseed.partition``:
   median/min/max wall time of N runs after one warm-up; partitions, unknown, solver calls.
2. The same analysis and the three classic-control environments through the ``symseed`` CLI as a
   subprocess (whole process: interpreter start, imports, analysis, table).
3. The baseline, CrossHair's ``crosshair cover --coverage_type=path`` on the same step function
   (benchmarks/crosshair_safari.py), as subprocesses: the inputs it produced, how many are out of
   bounds / NaN / inf, and how many distinct symseed partitions the in-bounds ones hit.
4. Scaling: generated step functions with exactly 2**k feasible paths, k = 4..12 (..10 with
   --quick), with a log-log fit of time against paths.
5. Gymnasium CartPole-v1, MountainCar-v0, Pendulum-v1 through ``env_target`` + ``run_analysis``.
6. Where the time goes: exclusive wall time per engine component (instrumented re-runs, not part of
   the timings above).

Prints Markdown tables and writes JSON (machine, package versions, date, git commit, every
number) plus the same Markdown next to it (``.md``). Each part is a file of its own, which this
one runs in turn: ``safari_api.py`` (1), ``cli_rows.py`` (2), ``crosshair_baseline.py`` (3),
``scaling.py``, ``deep_paths.py`` and ``sample_first.py`` (4), ``gym_envs.py`` (5),
``breakdown.py`` (6); ``benchlib.py`` holds what they share.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import breakdown
import crosshair_baseline
import deep_paths
import sample_first
import scaling
from benchlib import (
    HERE,
    Contention,
    GeneratedModules,
    bin_path,
    fmt_range,
    fmt_s,
    git_info,
    log,
    machine_info,
    package_versions,
    spread,
)
from breakdown import cprofile_top
from cli_rows import bench_cli
from crosshair_baseline import run_crosshair
from deep_paths import bench_deep
from gym_envs import ENVS, bench_env
from safari_api import SAFARI_ACTION, SAFARI_CLI_ARGS, SAFARI_STATE, bench_safari, load_safari
from sample_first import bench_sampling
from scaling import FAMILIES, bench_scaling, source_tree

import symseed
from symseed.partitioning import run_analysis
from symseed.targets import env_target

# --------------------------------------------------------------------------- Markdown


def markdown(res: dict[str, Any]) -> str:
    L: list[str] = []
    m, pk, g = res["machine"], res["packages"], res["git"]
    L.append(f"symseed benchmarks — {res['date'][:10]}, commit {str(g['commit'])[:10]}"
             f"{' (src modified)' if g.get('src_dirty') else ''}, {res['mode']} run, "
             f"{m['cores']} cores ({m['cpu']}), Python {m['python']}, z3 {pk['z3-solver']}, "
             f"cvc5 {pk['cvc5']}, CrossHair {pk['crosshair-tool'] or 'not installed'}.")
    L.append("")
    s = res["safari"]
    L.append("| Benchmark | Wall time: median (min–max) | Partitions | Unknown | Solver calls | Partitions/s | Target |")
    L.append("|---|---|---:|---:|---:|---:|---|")
    verdict = ("meets aim" if s["meets_aim"] else "meets target" if s["meets_target"] else "MISSES target")
    L.append(f"| Safari Car, `symseed.partition`, 3 actions (N={s['n']} after 1 warm-up) | {fmt_range(s)} | "
             f"{spread(s['partitions_per_run'])} | {spread(s['unknown_per_run'])} | {spread(s['solver_calls_per_run'])} | "
             f"{s['partitions_per_s']:,.0f} | < 1 s, aim 0.3 s: {verdict} |")
    for e in res["envs"]:
        L.append(f"| `{e['env']}` (`env_target` + `run_analysis`, N={e['n']}) | {fmt_range(e)} | "
                 f"{spread(e['partitions_per_run'])} | {e['unknown']} | {spread(e['solver_calls_per_run'])} | "
                 f"{e['partitions'] / e['median_s']:,.0f} | — |")
    for c in res["cli"]:
        parts = c.get("partitions", "?")
        L.append(f"| `{c['command']}` (whole process, N={c['n']}) | {fmt_range(c)} | {parts} | "
                 f"{c.get('unknown', '?')} | {c.get('stats', {}).get('solver_calls', '?')} | "
                 f"{(parts / c['median_s']) if isinstance(parts, int) else 0:,.0f} | — |")
    for sc in res["scaling"]:
        last = sc["rows"][-1]
        L.append(f"| Scaling `{sc['family']}`, k={last['k']}: 2^{last['k']} = {last['expected_paths']:,} paths | "
                 f"{fmt_s(last['median_s'])} | {last['paths']:,} | {last['unknown']} | {last['solver_calls']:,} | "
                 f"{last['paths_per_s']:,.0f} | ≥ 300/s, aim 1,000/s: "
                 f"{'meets aim' if sc['meets_aim_rate'] else 'meets minimum' if sc['meets_min_rate'] else 'MISSES minimum'} |")
    L.append("")

    L += crosshair_baseline.markdown(res)
    L += scaling.markdown(res)
    L += deep_paths.markdown(res)
    L += sample_first.markdown(res)
    L += breakdown.markdown(res)
    fl = res.get("contention", {}).get("flagged") or {}
    if fl:
        L.append("**Perturbed:** other processes kept CPU busy during " + ", ".join(
            f"{k} ({v:.2f} cores)" for k, v in fl.items()) + "; those timings are not clean.")
        L.append("")
    w = res.get("contention", {}).get("waited_for_idle_s") or 0
    L.append(f"Whole benchmark run: {res['total_seconds']:.0f} s"
             + (f" (of which {w:.0f} s waiting for other processes to finish)." if w >= 1 else "."))
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="N=3, scaling to k=10, CrossHair only in its default configuration (~1 s each)")
    ap.add_argument("--out", default=None,
                    help="JSON file (default benchmarks/results.json, or benchmarks/results-quick.json with --quick); "
                         "the Markdown goes next to it as .md")
    ap.add_argument("--crosshair-budget", type=float, default=20.0,
                    help="--per_condition_timeout of the budgeted CrossHair runs (default 20: ~40 s of wall time each)")
    ap.add_argument("--no-crosshair", action="store_true", help="skip the CrossHair baseline")
    ap.add_argument("--cprofile", action="store_true",
                    help="also store cProfile's top functions for Safari and the largest scaling case")
    ap.add_argument("--wait-idle", type=float, default=0.0, metavar="SECONDS",
                    help="before each section, wait until other processes leave the machine idle, "
                         "spending at most SECONDS in all (default 0: do not wait)")
    ap.add_argument("--commit-label", default=None,
                    help="the commit that an exported (non-git) symseed tree on PYTHONPATH came from")
    args = ap.parse_args(argv)

    quick = args.quick
    out = Path(args.out) if args.out else HERE / ("results-quick.json" if quick else "results.json")
    n = 3 if quick else 5
    kmax = 10 if quick else 12
    t_start = time.perf_counter()

    res: dict[str, Any] = {
        "schema": "symseed.benchmarks/1",
        "mode": "quick" if quick else "full",
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "machine": machine_info(),
        "packages": package_versions(),
        "git": git_info(args.commit_label),
        "command": " ".join([Path(sys.executable).name, "benchmarks/run.py", *(argv if argv is not None else sys.argv[1:])]),
    }

    cont = Contention(args.wait_idle)
    safari_result = _api_and_cli(res, cont, n, quick)
    _crosshair(res, cont, args, quick, safari_result)
    mods = GeneratedModules()
    try:
        _generated(res, cont, mods, quick, kmax)
        _where_the_time_goes(res, cont, mods, kmax, args.cprofile)
    finally:
        mods.close()

    res["total_seconds"] = time.perf_counter() - t_start
    res["contention"] = {"sections": cont.sections, "flagged": cont.flagged(), "waited_for_idle_s": round(cont.waited, 1),
                         "loadavg_at_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}
    md = markdown(res)
    res["markdown"] = md
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1, default=str) + "\n")
    out.with_suffix(".md").write_text(md)
    print(md)
    if args.cprofile:
        for p in res["cprofile"]:
            print(f"### cProfile: {p['label']}\n\n```\n{p['text']}\n```\n")
    log(f"wrote {out} and {out.with_suffix('.md')} ({res['total_seconds']:.0f} s)")
    return 0


def _api_and_cli(res: dict[str, Any], cont: Contention, n: int, quick: bool) -> Any:
    """1. Safari through the API, 5. the Gymnasium environments through the API (cheap; before
    anything heavy), 2. the CLI, whole process; Safari's last result."""
    with cont.section("safari"):
        res["safari"], safari_result = bench_safari(n)

    with cont.section("envs"):
        res["envs"] = [bench_env(e, n) for e in ENVS]

    n_cli = 1 if quick else 3
    with cont.section("cli"):
        res["cli"] = [bench_cli("safari", ["examples/safari.py:step", *SAFARI_CLI_ARGS], n_cli)]
        res["cli"] += [bench_cli(e, ["--env", e], n_cli) for e in ENVS]
    return safari_result


def _crosshair(res: dict[str, Any], cont: Contention, args: argparse.Namespace, quick: bool,
               safari_result: Any) -> None:
    """3. CrossHair, each run against symseed's Safari rows."""
    if args.no_crosshair:
        res["crosshair"] = {"skipped": "--no-crosshair"}
        return
    if bin_path("crosshair") is None:
        res["crosshair"] = {"skipped": "crosshair is not installed: .venv/bin/pip install crosshair-tool "
                                       "(or pip install -e '.[bench]')"}
        return
    runs = []
    configs: list[tuple[str, float | None, float]] = [("safari", None, 10.0), ("safari_guarded", None, 10.0)]
    if not quick:
        hard = max(3 * args.crosshair_budget + 30.0, 60.0)
        configs += [("safari", args.crosshair_budget, hard), ("safari_guarded", args.crosshair_budget, hard)]
    for target, budget, hard in configs:
        with cont.section(f"crosshair {target} budget={budget}"):
            runs.append(run_crosshair(target, budget, hard, safari_result))
    res["crosshair"] = {"runs": runs}
    res["crosshair"]["symseed_partitions_per_s_api"] = res["safari"]["partitions_per_s"]
    cli_s = res["cli"][0]["median_s"]
    res["crosshair"]["symseed_partitions_per_s_cli"] = res["safari"]["partitions"] / cli_s
    for run in runs:
        if run.get("skipped"):
            continue
        pps = run["distinct_partitions_per_s"]
        run["ratio_partitions_per_s_vs_symseed_cli"] = (
            res["crosshair"]["symseed_partitions_per_s_cli"] / pps if pps else None)
        run["ratio_partitions_per_s_vs_symseed_api"] = (
            res["safari"]["partitions_per_s"] / pps if pps else None)
        run["ratio_wall_vs_symseed_cli"] = run["wall_s"] / cli_s


def _generated(res: dict[str, Any], cont: Contention, mods: GeneratedModules, quick: bool,
               kmax: int) -> None:
    """4. Scaling, deep paths and sampling first, on generated step functions."""
    ks = list(range(4, kmax + 1))
    res["scaling"] = []
    for f in FAMILIES:
        with cont.section(f"scaling {f}"):
            res["scaling"].append(bench_scaling(f, ks, mods))

    Ls = [8, 16, 32, 64] if quick else [8, 16, 32, 64, 128]
    with cont.section("deep"):
        res["deep"] = bench_deep(Ls, mods)

    with cont.section("sampling"):
        res["sampling"] = bench_sampling(mods, 3, 10)


def _where_the_time_goes(res: dict[str, Any], cont: Contention, mods: GeneratedModules,
                         kmax: int, profile: bool) -> None:
    """6. Where the time goes (instrumented re-runs), and cProfile's top functions."""
    step = load_safari()
    cont.wait_idle("breakdown")
    bds = [breakdown.breakdown("Safari", lambda: symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION))]
    cp = env_target("CartPole-v1")
    bds.append(breakdown.breakdown("CartPole-v1", lambda: run_analysis(cp.call, cp.state, cp.action, symseed.Options(),
                                                                       cp.label, cp.module_globals)))
    for family, k in (("tree", 8), ("tree", kmax), ("independent", kmax)):
        src, state = FAMILIES[family][0](k)
        fn = mods.load(f"_symseed_bench_bd_{family}_{k}", src)
        bds.append(breakdown.breakdown(f"{family} k={k}", lambda fn=fn, state=state: symseed.partition(fn, state=state)))
    res["breakdown"] = [b for b in bds if b is not None]
    res["breakdown_note"] = ("instrumented re-runs (monkeypatched timers add overhead); "
                             "their times are not the benchmark's timings")

    if profile:
        src, state = source_tree(kmax)
        fn = mods.load(f"_symseed_bench_prof_tree_{kmax}", src)
        res["cprofile"] = [
            cprofile_top("Safari", lambda: symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION)),
            cprofile_top(f"tree k={kmax}", lambda: symseed.partition(fn, state=state)),
        ]


if __name__ == "__main__":
    sys.exit(main())
