"""Acrobot-v1 (unmodified Gymnasium: RK4 through cos/sin and rational terms), issue 10 item 4.

    .venv/bin/python benchmarks/acrobot.py [--seconds 60] [--out benchmarks/results-acrobot.json]

Measured in one run, one thing at a time, against baselines measured in the same run:

1. Evaluating a path condition: the term interpreter (``symseed.solvers.evaluate``'s node-by-
   node evaluation, what numeric search ran before) against the compiled function
   (``symseed.solvers.compiled``), on Acrobot's path conditions: a batch of 4096 points, and one
   point (local search's call), per call.
2. Branch and prune (``symseed.solvers.icp``) on Acrobot's own conditions: boxes per second,
   with the batch of 256 boxes it started with and the batch of 2048 it uses.
3. ``symseed partition --env Acrobot-v1`` within ``--seconds``: partitions (per action),
   infeasible, unknown, whether it finished; as it is, with branch and prune given the 20,480
   boxes it had before, and with the interpreter patched back in (everything else equal).
4. How many paths there are, by sampling: face-biased states through Gymnasium's own ``rk4``
   and ``_dsdt`` (the step's integrator, vectorised only by looping), each state's path told by
   how often each ``wrap`` loop turns, which ``bound`` clips and the terminal test; then one
   state per sampled path classified against the timed run's result (listed, under an unknown
   condition, or not reached).
5. Why boxes cannot prove the rest: the step's sensitivity (finite differences of the RK4 map)
   near the reset states and at the box's extreme velocities.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _interpreted_violation(lits, points, order=None):
    """The evaluation numeric search used before compilation: the interpreter, node by node."""
    from symseed.solvers.evaluate import _values, _violation

    with np.errstate(all="ignore"):
        val = _values(lits, points, is_np=True, order=order)
        n = len(next(iter(points.values()))) if points else 1
        total = np.zeros(n)
        for l in lits:
            v = np.asarray(_violation(l, True, val, True), dtype=float)
            total = total + np.where(np.isfinite(v), v, 1e300)
    return total


def _conditions(n_runs: int = 6) -> tuple[list[list[Any]], Any]:
    """Path conditions of concolic runs of Acrobot-v1 on random states (action 0)."""
    import symseed
    from symseed.engine.concolic import ConcolicRunner, RunCount
    from symseed.engine.deadline import Interrupter
    from symseed.engine.libimpl import patched
    from symseed.engine.tracer import outcome_literal
    from symseed.solvers import numeric
    from symseed.targets import env_target

    t = env_target("Acrobot-v1")
    rng = np.random.default_rng(0)
    out = []
    with patched(t.module_globals):
        runner = ConcolicRunner(t.call, t.state, t.action, {t.action[0].name: 0}, symseed.Options(),
                                RunCount(), Interrupter(None))
        for _ in range(n_runs):
            pt = {v.name: float(rng.uniform(v.low, v.high)) for v in t.state}
            run, _o, _c = runner.run(pt)
            out.append(list(dict.fromkeys(outcome_literal(a, b) for a, b in run.decisions)))
    box = numeric.Box(tuple(v.name for v in t.state), tuple(float(v.low) for v in t.state),
                      tuple(float(v.high) for v in t.state), tuple(v.type == "int" for v in t.state))
    return out, box


def _per_call(f, reps: int) -> float:
    f()
    t0 = time.perf_counter()
    for _ in range(reps):
        f()
    return (time.perf_counter() - t0) / reps


def bench_evaluation(conds, box) -> dict[str, Any]:
    from symseed.core import terms as T
    from symseed.solvers.compiled import violation_fn

    rng = np.random.default_rng(1)
    pts = {n: rng.uniform(lo, hi, 4096) for n, lo, hi in zip(box.names, box.low, box.high)}
    one = {n: float(v[0]) for n, v in pts.items()}
    one_arr = {n: np.array([v]) for n, v in one.items()}
    rows = []
    for lits in conds:
        order = T.postorder(lits)
        t_compile0 = time.perf_counter()
        fb, fs = violation_fn(lits), violation_fn(lits, scalar=True)
        t_compile = time.perf_counter() - t_compile0
        interp_b = _per_call(lambda lits=lits, order=order: _interpreted_violation(lits, pts, order), 5)
        comp_b = _per_call(lambda fb=fb: fb(pts), 20)
        interp_1 = _per_call(lambda lits=lits, order=order: _interpreted_violation(lits, one_arr, order), 50)
        comp_1 = _per_call(lambda fs=fs: fs(one), 500)
        assert np.allclose(fb(pts), _interpreted_violation(lits, pts, order))
        rows.append({"nodes": len(order), "literals": len(lits), "compile_s": t_compile,
                     "interpreter_batch_s": interp_b, "compiled_batch_s": comp_b,
                     "interpreter_point_s": interp_1, "compiled_point_s": comp_1})
    return {"batch_points": 4096, "conditions": rows}


def bench_icp(conds, box) -> dict[str, Any]:
    from symseed.solvers.icp import Search

    out = []
    for batch in (256, 2048):
        boxes = secs = 0.0
        for lits in conds[:3]:
            s = Search(lits, box, seconds=3.0, batch=batch, centred=False, probe_every=10**9)
            for _ in s:
                pass
            boxes += s.outcome.boxes
            secs += s.outcome.seconds
        out.append({"batch": batch, "boxes": int(boxes), "seconds": secs, "boxes_per_s": boxes / secs})
    return {"runs": out}


def bench_partition(seconds: float, variant: str) -> tuple[dict[str, Any], Any]:
    import symseed
    from symseed.core import terms as T
    from symseed.engine import interval_reach
    from symseed.partitioning import run_analysis
    from symseed.solvers import compiled, evaluate, numeric
    from symseed.targets import env_target

    saved = (compiled.violation_fn, evaluate.batch_violation, interval_reach.LEVELS)
    if variant == "interpreter":  # every compiled evaluation goes back through the interpreter
        def interp_fn(lits, scalar=False):
            lits = list(lits)
            order = T.postorder(lits)
            if scalar:
                return lambda p: float(_interpreted_violation(lits, {k: np.array([v]) for k, v in p.items()}, order)[0])
            return lambda pts: _interpreted_violation(lits, pts, order)
        compiled.violation_fn = interp_fn  # type: ignore[assignment]
        numeric.violation_fn = interp_fn  # type: ignore[attr-defined]
    if variant == "boxes":
        interval_reach.LEVELS = ((10, 2, 20_480),)
    try:
        T.reset_table()
        t = env_target("Acrobot-v1")
        r = run_analysis(t.call, t.state, t.action, symseed.Options(timeout=seconds), t.label,
                         t.module_globals)
    finally:
        compiled.violation_fn, evaluate.batch_violation, interval_reach.LEVELS = saved
        numeric.violation_fn = saved[0]  # type: ignore[attr-defined]
    per = {str(a): sum(1 for p in r.partitions if p.action["a"] == a) for a in (0, 1, 2)}
    return ({"variant": VARIANTS[variant], "timeout": seconds, "partitions": len(r.partitions),
             "per_action": per, "infeasible": r.infeasible, "unknown": len(r.unknown),
             "truncated": r.truncated, "seconds": r.stats.seconds, "runs": r.stats.runs}, r)


VARIANTS = {"default": "as it is (focused search, branch and prune on the whole box)",
            "boxes": "branch and prune with 20,480 boxes (before)",
            "interpreter": "the interpreter instead of compiled conditions"}


def _signature(env: Any, rk4: Any, s: np.ndarray, a: int) -> tuple:
    """Which path of the step a state takes: the turns of each ``wrap`` loop, which ``bound``
    clips, and the terminal test, from Gymnasium's own integrator."""
    ns = rk4(env._dsdt, np.append(s, env.AVAIL_TORQUE[a]), [0, env.dt])
    out: list[int] = []
    for i in (0, 1):
        x, k = ns[i], 0
        while x > np.pi:
            x, k = x - 2 * np.pi, k - 1
        while x < -np.pi:
            x, k = x + 2 * np.pi, k + 1
        ns[i] = x
        out.append(k)
    for i, top in ((2, env.MAX_VEL_1), (3, env.MAX_VEL_2)):
        out.append(-1 if ns[i] < -top else (1 if ns[i] > top else 0))
        ns[i] = min(max(ns[i], -top), top)
    out.append(int(-np.cos(ns[0]) - np.cos(ns[1] + ns[0]) > 1.0))
    return tuple(out)


def _face_biased(rng: np.random.Generator, n: int, high: np.ndarray) -> np.ndarray:
    """Half uniform, half near the faces (each variable at its low or high end or anywhere,
    within 1e-4 to 0.2 of the width): thin paths live at extreme velocities."""
    x = rng.uniform(-1.0, 1.0, (n, 4))
    m = n // 2
    depth = 10.0 ** rng.uniform(-4.0, np.log10(0.2), (m, 4)) * 2
    side = rng.integers(0, 3, (m, 4))
    x[:m] = np.where(side == 0, -1 + depth, np.where(side == 1, 1 - depth, x[:m]))
    return x * high


def bench_paths(result: Any, n: int) -> dict[str, Any]:
    from gymnasium.envs.classic_control.acrobot import AcrobotEnv, rk4

    env = AcrobotEnv()
    high = np.array([np.pi, np.pi, env.MAX_VEL_1, env.MAX_VEL_2])
    rng = np.random.default_rng(0)
    c = result.classifier()
    names = [v.name for v in result.state]
    rows = []
    t0 = time.monotonic()
    for a in (0, 1, 2):
        reps: dict[tuple, np.ndarray] = {}
        for s in _face_biased(rng, n, high):
            reps.setdefault(_signature(env, rk4, s, a), s)
        got = {"listed": 0, "unknown": 0, "missing": 0}
        for s in reps.values():
            k = c.classify(dict(zip(names, map(float, s))), {"a": a})
            got["listed" if k not in (None, "unknown") else ("unknown" if k == "unknown" else "missing")] += 1
        rows.append({"action": a, "samples": n, "paths": len(reps), **got})
    return {"rows": rows, "seconds": time.monotonic() - t0}


def bench_sensitivity(n: int = 4000) -> dict[str, Any]:
    """max_j |d ns / d s_j| by central differences (h = 1e-6 of each width), per region."""
    from gymnasium.envs.classic_control.acrobot import AcrobotEnv, rk4

    env = AcrobotEnv()
    high = np.array([np.pi, np.pi, env.MAX_VEL_1, env.MAX_VEL_2])
    rng = np.random.default_rng(1)
    regions = {"reset states (|s| <= 0.1)": lambda: rng.uniform(-0.1, 0.1, 4),
               "|velocities| <= half their bounds": lambda: rng.uniform(-1, 1, 4) * high * [1, 1, .5, .5],
               "velocities in the outer 5% of their bounds": lambda: np.r_[
                   rng.uniform(-1, 1, 2) * np.pi, rng.choice([-1, 1], 2) * rng.uniform(0.95, 1, 2) * high[2:]]}
    out = []
    for name, draw in regions.items():
        sens = []
        for _ in range(n):
            s = draw()
            g = 0.0
            for j in range(4):
                h = 1e-6 * 2 * high[j]
                e = np.zeros(4)
                e[j] = h
                f1 = rk4(env._dsdt, np.append(s + e, 0.0), [0, env.dt])
                f0 = rk4(env._dsdt, np.append(s - e, 0.0), [0, env.dt])
                g = max(g, float(np.max(np.abs(f1 - f0))) / (2 * h))
            sens.append(g)
        q = np.quantile(sens, [0.5, 0.99, 1.0])
        out.append({"region": name, "median": q[0], "p99": q[1], "max": q[2]})
    return {"rows": out}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--samples", type=int, default=100_000, help="sampled states per action")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results-acrobot.json"))
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from importlib.metadata import version

    conds, box = _conditions()
    ev = bench_evaluation(conds, box)
    ic = bench_icp(conds, box)
    parts, results = [], []
    for v in ("default", "boxes", "interpreter"):
        row, r = bench_partition(args.seconds, v)
        parts.append(row)
        results.append(r)
    paths = bench_paths(results[0], args.samples)
    sens = bench_sensitivity()
    res = {"machine": platform.platform(), "python": sys.version.split()[0],
           "numpy": version("numpy"), "gymnasium": version("gymnasium"),
           "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
           "evaluation": ev, "icp": ic, "partition": parts, "paths": paths,
           "sensitivity": sens}
    lines = ["# Acrobot-v1 benchmark (benchmarks/acrobot.py)", "",
             "## Evaluating a path condition: interpreter vs compiled (same run)", "",
             "| nodes | literals | compile | batch of 4096: interpreter | compiled | ratio | one point: interpreter | compiled | ratio |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in ev["conditions"]:
        lines.append(f"| {r['nodes']} | {r['literals']} | {r['compile_s'] * 1e3:.1f} ms | "
                     f"{r['interpreter_batch_s'] * 1e3:.2f} ms | {r['compiled_batch_s'] * 1e3:.2f} ms | "
                     f"{r['interpreter_batch_s'] / r['compiled_batch_s']:.1f}x | "
                     f"{r['interpreter_point_s'] * 1e6:.0f} us | {r['compiled_point_s'] * 1e6:.0f} us | "
                     f"{r['interpreter_point_s'] / r['compiled_point_s']:.1f}x |")
    lines += ["", "## Branch and prune on Acrobot's conditions (3 s each, 3 conditions)", "",
              "| boxes per batch | boxes | seconds | boxes/s |", "|---:|---:|---:|---:|"]
    for r in ic["runs"]:
        lines.append(f"| {r['batch']} | {r['boxes']} | {r['seconds']:.1f} | {r['boxes_per_s']:.0f} |")
    lines += ["", f"## `partition --env Acrobot-v1 --timeout {args.seconds:g}` (same run)", "",
              "| variant | partitions | per action (0 / 1 / 2) | infeasible | unknown | truncated | seconds | concolic runs |",
              "|---|---:|---:|---:|---:|---|---:|---:|"]
    for r in parts:
        per = " / ".join(str(r["per_action"][k]) for k in ("0", "1", "2"))
        lines.append(f"| {r['variant']} | {r['partitions']} | {per} | {r['infeasible']} | {r['unknown']} | "
                     f"{r['truncated']} | {r['seconds']:.1f} | {r['runs']} |")
    lines += ["", f"## Paths found by sampling ({args.samples:,} face-biased states per action, "
              f"Gymnasium's rk4), against the first run above", "",
              "| action | distinct paths sampled | listed as partitions | under an unknown condition | not reached |",
              "|---:|---:|---:|---:|---:|"]
    for r in paths["rows"]:
        lines.append(f"| {r['action']} | {r['paths']} | {r['listed']} | {r['unknown']} | {r['missing']} |")
    lines += ["", "## Sensitivity of the step, max_j |d next state / d s_j| (central differences, 4000 states)", "",
              "| region | median | 99th percentile | max |", "|---|---:|---:|---:|"]
    for r in sens["rows"]:
        lines.append(f"| {r['region']} | {r['median']:.3g} | {r['p99']:.3g} | {r['max']:.3g} |")
    md = "\n".join(lines) + "\n"
    print(md)
    Path(args.out).write_text(json.dumps(res, indent=2) + "\n")
    Path(args.out).with_suffix(".md").write_text(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
