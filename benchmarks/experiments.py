"""Wall time and throughput of a finished sweep (e.g. paper-quick), from its runs' records.

    .venv/bin/python benchmarks/experiments.py results/paper-quick \
        --out benchmarks/results-paper-quick.json      # also writes the .md beside it

Numbers: the sweep's wall time (from manifest.json, every session), the sum of the runs' own
wall times, the parallel efficiency (sum of run times / (wall time x workers); 1.0 = the pool
was never idle and the workers did not slow each other), and per algorithm the median env steps
per second of its runs, with its ratio to tabular Q-learning's measured in the same sweep.
The machine this runs on is shared: the numbers are what this sweep saw, not a clean benchmark.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
from collections import defaultdict
from pathlib import Path


def _pair(spec) -> str:
    """The throughput key of a run: ``env|algo|impl``."""
    from symseed.agents.config import default_impl

    return f"{spec.env_id}|{spec.algo}|{spec.config.get('impl') or default_impl(spec.algo)}"


def merged_throughput(path: Path, m: dict) -> dict:
    """The cost estimate's rates (``throughput.json``): the pairs measured in this sweep
    replace the file's, the others are kept; each pair says which sweep measured it."""
    old = json.loads(path.read_text()) if path.is_file() else {}
    pairs = dict(old.get("pairs", {}))
    for key, v in m["pairs"].items():
        pairs[key] = {**v, "measured_on": m["sweep"]}
    return {"schema": "symseed.throughput/2",
            "note": "env steps per second of whole runs (training + evaluation; a JAX run's "
                    "share of its cell's program) on a busy 2-core machine, and training "
                    "steps per episode, per env|algo|impl, from the sweep named in each pair",
            "pairs": dict(sorted(pairs.items()))}


def measure(results_dir: Path, records: Path | None = None) -> dict:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from symseed.experiments.runner import load_records

    mf = results_dir / "manifest.json"
    manifest = json.loads(mf.read_text()) if mf.is_file() else {"name": results_dir.name}
    sessions = manifest.get("sessions", [])
    per_algo: dict[str, list[float]] = defaultdict(list)
    pair_tot: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0, 0.0])
    secs: dict[str, float] = defaultdict(float)
    runs = 0
    for spec, res in load_records(results_dir, records):
        if res.get("derived_from"):  # its twin's training: nothing ran
            continue
        s = res["summary"]
        runs += 1
        secs[spec.algo] += float(s["wall_seconds"])
        t = pair_tot[_pair(spec)]
        t[0] += float(s["env_steps"])
        t[1] += float(s["wall_seconds"])
        t[2] += float(s["episodes"])
        if s["wall_seconds"] > 0:
            per_algo[spec.algo].append(float(s["env_steps"]) / float(s["wall_seconds"]))
    runs_of: dict[str, int] = defaultdict(int)
    for spec, _ in load_records(results_dir, records):
        runs_of[_pair(spec)] += 1
    wall = sum(float(x.get("wall_seconds", 0)) for x in sessions)
    workers = max((int(x.get("workers", 1)) for x in sessions), default=1)
    run_seconds = sum(secs.values())
    med = {a: statistics.median(v) for a, v in per_algo.items()}
    base = med.get("q-learning")
    return {
        "sweep": manifest.get("name"), "results_dir": str(results_dir),
        "sessions": sessions, "wall_seconds": round(wall, 1), "workers": workers, "runs": runs,
        "sum_run_seconds": round(run_seconds, 1),
        "parallel_efficiency": round(run_seconds / (wall * workers), 3) if wall else None,
        "complete": mf.is_file(),
        "run_seconds_by_algo": {a: round(v, 1) for a, v in sorted(secs.items())},
        "median_steps_per_second": {a: round(v, 1) for a, v in sorted(med.items())},
        "ratio_to_q_learning": ({a: round(v / base, 4) for a, v in sorted(med.items())}
                                if base else None),
        "pairs": {k: {"steps_per_second": round(v[0] / v[1], 1) if v[1] else None,
                      "episode_steps": round(v[0] / v[2], 2) if v[2] else None,
                      "seconds_per_run": round(v[1] / (runs_of[k] or 1), 2)}
                  for k, v in sorted(pair_tot.items())},
        "machine": {"python": platform.python_version(), "cpu": platform.processor(),
                    "cores": __import__("os").cpu_count()},
    }


def markdown(m: dict) -> str:
    lines = [f"# Sweep `{m['sweep']}`: wall time and throughput", "",
             f"- wall time: **{m['wall_seconds']:.0f} s ({m['wall_seconds'] / 60:.1f} min)** on "
             f"{m['workers']} workers, {m['runs']} runs",
             f"- sum of the runs' own wall times: {m['sum_run_seconds']:.0f} s; parallel "
             f"efficiency {m['parallel_efficiency']}",
             "- sessions: " + "; ".join(f"{s.get('start')} to {s.get('end')} "
                                         f"({s.get('wall_seconds', 0):.0f} s, "
                                         f"{s.get('runs_done')} runs)" for s in m["sessions"]),
             "", "| algorithm | run seconds (sum) | median env steps/s | ratio to q-learning |",
             "|---|---:|---:|---:|"]
    ratio = m.get("ratio_to_q_learning") or {}
    for a, v in m["median_steps_per_second"].items():
        lines.append(f"| {a} | {m['run_seconds_by_algo'][a]:.0f} | {v:,.0f} | "
                     f"{ratio.get(a, float('nan')):.4f} |")
    lines += ["", "| env / algo | seconds per run | env steps/s | steps per episode |",
              "|---|---:|---:|---:|"]
    for k, v in m["pairs"].items():
        lines.append(f"| {k.replace('|', ' / ')} | {v['seconds_per_run']:.1f} | "
                     f"{v['steps_per_second'] or float('nan'):,.0f} | "
                     f"{v['episode_steps'] or float('nan'):.1f} |")
    lines += ["", "The machine is shared by other sessions: these are the numbers this sweep saw."]
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results_dir", type=Path)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results-experiments.json"))
    ap.add_argument("--records", type=Path, default=None,
                    help="the runs' records (default RESULTS_DIR/records)")
    ap.add_argument("--throughput", type=Path, default=None, metavar="JSON",
                    help="also merge this sweep's per-(env, algo, impl) rates into the file the "
                         "cost estimate reads (src/symseed/experiments/presets/throughput.json)")
    a = ap.parse_args()
    m = measure(a.results_dir, a.records)
    if a.throughput is not None:
        a.throughput.write_text(json.dumps(merged_throughput(a.throughput, m), indent=1) + "\n")
    a.out.write_text(json.dumps(m, indent=1) + "\n")
    a.out.with_suffix(".md").write_text(markdown(m))
    print(markdown(m))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
