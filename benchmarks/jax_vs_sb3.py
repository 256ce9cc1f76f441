"""JAX learners vs Stable-Baselines3, both through ``symseed experiment`` (issue 15, item 3).

    .venv/bin/python benchmarks/jax_vs_sb3.py [--out benchmarks/results-jax.json] [--quick]

1. Throughput, CartPole-v1 PPO with the package's hyperparameters (configs/ppo.yaml: 8 envs,
   n_steps 32, batch 256, 20 epochs, lin_0.001, clip lin_0.2): ``impl: jax`` 16 runs x 200K steps
   (one cell: one jit-compiled vmapped program, compile included, cold: no persistent
   compilation cache) vs ``impl: sb3`` 2 runs x 100K steps on 2 workers, each a sweep run by
   ``symseed experiment SWEEP --workers 2`` in a subprocess, timed in this one benchmark run.
   Env steps per wall second (the sum of the runs' ``summary.env_steps`` over the command's
   wall time: imports, seeds, compile, training, evaluation every 10K steps on both protocols,
   writing the results) and the ratio JAX / SB3; also per CPU second of the command (its
   children's user + system time), which other load on a shared machine disturbs less.
2. The same for DQN (CartPole-v1, package hyperparameters; short budgets: 16 x 5K JAX, 2 x 5K
   SB3), SAC and TD3 (Pendulum-v1; 4 x 1K JAX, 2 x 1K SB3: compute-bound, networks as in the
   YAML), stated as short.
3. Learning parity, CartPole-v1 PPO at the same budget (100K) and hyperparameters: the final
   ``standard`` evaluation reward of each run (10 episodes from the environment's own reset with
   the fixed evaluation seeds), mean with a 95% bootstrap interval
   (``symseed.experiments.stats.mean_ci``) and median, JAX (16 runs) vs SB3 (6 runs: the 2 of
   section 1's 100K throughput runs and 4 more); and JAX's median final reward at 200K.

Every section records how many cores other processes kept busy (/proc/stat) and the load
average; the machine this ran on is a shared 2-core one. Writes JSON and the same tables as
Markdown next to it after every section (a partial run is still readable).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "src"))

import yaml  # noqa: E402


class Contention:
    """Cores kept busy by other processes during a section (machine busy minus ours)."""

    def __enter__(self) -> Contention:
        self.t0, self.busy0, self.own0 = time.monotonic(), _busy(), _own()
        self.load0 = os.getloadavg()[0]
        return self

    def __exit__(self, *exc: Any) -> None:
        dt = max(time.monotonic() - self.t0, 1e-9)
        self.cores = max((_busy() - self.busy0) - (_own() - self.own0), 0.0) / dt
        self.load = (self.load0 + os.getloadavg()[0]) / 2


def _busy() -> float:
    with open("/proc/stat") as f:
        vals = [int(x) for x in f.readline().split()[1:]]
    idle = vals[3] + vals[4]
    return (sum(vals[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _own() -> float:
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def sweep(name: str, env: str, algo: str, impl: str, runs: int, budget: int, eval_every: int,
          seed: int = 0) -> dict[str, Any]:
    return {"name": name, "runs": runs, "seed": seed, "p_seeds": [0.0],
            "grid": [{"envs": [env], "algos": [algo], "impl": impl, "budget_steps": budget,
                      "eval_every": eval_every, "eval_unit": "steps"}]}


def run_sweep(work: Path, spec: dict[str, Any], workers: int = 2) -> dict[str, Any]:
    """``symseed experiment`` on ``spec`` in a subprocess: wall, CPU, env steps, rewards."""
    d = work / spec["name"]
    d.mkdir(parents=True, exist_ok=True)
    (d / "sweep.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    cmd = [sys.executable, "-m", "symseed.cli", "experiment", str(d / "sweep.yaml"), "--out",
           str(d / "out"), "--workers", str(workers), "--no-progress"]
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    with Contention() as busy:
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-3000:]}")
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    results = [json.loads(f.read_text()) for f in sorted((d / "out" / "runs").glob("*/run.json"))]
    steps = sum(int(r["summary"]["env_steps"]) for r in results)
    finals = [r["summary"]["final_standard_mean_reward"] for r in results]
    compile_s = [r["summary"].get("batch_compile_seconds") for r in results]
    return {"command": " ".join(cmd[1:]), "impl": spec["grid"][0]["impl"],
            "algo": spec["grid"][0]["algos"][0], "env": spec["grid"][0]["envs"][0],
            "runs": len(results), "budget_steps": spec["grid"][0]["budget_steps"],
            "workers": workers, "wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2),
            "env_steps": steps, "steps_per_wall_second": round(steps / wall, 1),
            "steps_per_cpu_second": round(steps / max(cpu, 1e-9), 1),
            "first_chunk_seconds": compile_s[0] if compile_s else None,
            "final_standard_rewards": finals, "other_cores_busy": round(busy.cores, 2),
            "load_average": round(busy.load, 2)}


def ci(values: list[float]) -> dict[str, Any]:
    import numpy as np

    from symseed.experiments.stats import mean_ci

    e = mean_ci(values)
    return {"n": len(values), "median": float(np.median(values)), "mean": e.value,
            "lo": e.low, "hi": e.high}


def pair(jax_r: dict[str, Any], sb3_r: dict[str, Any]) -> dict[str, Any]:
    return {"jax": jax_r, "sb3": sb3_r,
            "ratio_wall": round(jax_r["steps_per_wall_second"] / sb3_r["steps_per_wall_second"], 2),
            "ratio_cpu": round(jax_r["steps_per_cpu_second"] / sb3_r["steps_per_cpu_second"], 2)}


def markdown(data: dict[str, Any]) -> str:
    lines = ["# JAX learners vs Stable-Baselines3 (benchmarks/jax_vs_sb3.py)", "",
             f"{data['date']}, commit {data['commit']}, {data['machine']}; "
             f"JAX compile cache: {data['compile_cache']}.", "",
             "## Throughput (env steps per second, through `symseed experiment`)", "",
             "| env | algo | impl | runs x budget | workers | wall s | steps/wall s | "
             "steps/CPU s | JAX/SB3 (wall) | JAX/SB3 (CPU) | other cores busy | load |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in data["throughput"].values():
        for impl in ("jax", "sb3"):
            r = p[impl]
            ratio = (f"**{p['ratio_wall']}**", f"{p['ratio_cpu']}") if impl == "jax" else ("", "")
            lines.append(f"| {r['env']} | {r['algo']} | {impl} | {r['runs']} x {r['budget_steps']} "
                         f"| {r['workers']} | {r['wall_seconds']} | {r['steps_per_wall_second']} | "
                         f"{r['steps_per_cpu_second']} | {ratio[0]} | {ratio[1]} | "
                         f"{r['other_cores_busy']} | {r['load_average']} |")
    if data.get("parity"):
        lines += ["", "## Learning parity: CartPole-v1 PPO, final standard reward", "",
                  "| impl | budget | runs | mean [95% bootstrap CI] | median | rewards |",
                  "|---|---|---|---|---|---|"]
        for row in data["parity"]:
            s = row["stats"]
            lo, hi = s.get("lo"), s.get("hi")
            mean = s.get("mean")
            interval = (f"{mean:.1f} [{lo:.1f}, {hi:.1f}]" if None not in (mean, lo, hi)
                        else json.dumps({k: v for k, v in s.items() if k not in ('n', 'median')}))
            lines.append(f"| {row['impl']} | {row['budget']} | {s['n']} | {interval} | "
                         f"{s['median']:.1f} | {', '.join(f'{v:.0f}' for v in row['rewards'])} |")
    lines += ["", "Notes:", ""] + [f"* {n}" for n in data["notes"]]
    return "\n".join(lines) + "\n"


def git_commit() -> str:
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except OSError:
        return "?"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(HERE / "results-jax.json"))
    ap.add_argument("--work", default="/tmp/symseed-jax-bench")
    ap.add_argument("--quick", action="store_true", help="tiny budgets (a smoke test)")
    ap.add_argument("--sections", default="ppo,parity,dqn,sac,td3")
    args = ap.parse_args()
    q = 20 if args.quick else 1
    work = Path(args.work)
    out = Path(args.out)
    sections = args.sections.split(",")
    data: dict[str, Any] = {
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": git_commit(),
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                   f"Python {platform.python_version()}",
        "compile_cache": "none (cold: every JAX sweep compiles its program inside the timing)",
        "throughput": {}, "parity": [],
        "notes": [
            "steps/wall s: the runs' env steps over the wall time of the whole `symseed "
            "experiment` command (interpreter, imports, compile, training, evaluation on both "
            "protocols every 10K steps, writing results); JAX runs a cell as one program in one "
            "worker, SB3 one run per worker.",
            "steps/CPU s: over the CPU time of the command and its workers (less disturbed by "
            "other processes on the shared machine than wall time).",
            "JAX runs whole iterations: env_steps may exceed the budget by less than one "
            "iteration (PPO CartPole: 8 x 32 = 256 steps).",
            "DQN, SAC, TD3: short budgets (a rate, not a learning result); SAC and TD3 are "
            "compute-bound (networks as in the YAML: SAC 256-256, TD3 400-300).",
        ]}

    def save() -> None:
        out.write_text(json.dumps(data, indent=1) + "\n")
        out.with_suffix(".md").write_text(markdown(data))
        print(markdown(data), file=sys.stderr, flush=True)

    cp, eval_every = "CartPole-v1", 10_000
    sb3_ppo = None
    if "ppo" in sections:
        j = run_sweep(work, sweep("jax-ppo", cp, "ppo", "jax", 16, 200_000 // q, eval_every // q))
        sb3_ppo = run_sweep(work, sweep("sb3-ppo", cp, "ppo", "sb3", 2, 100_000 // q,
                                        eval_every // q))
        data["throughput"]["CartPole-v1|ppo"] = pair(j, sb3_ppo)
        med = sorted(j["final_standard_rewards"])
        data["notes"].append(f"JAX PPO 16 x {200_000 // q}: median final standard reward "
                             f"{(med[7] + med[8]) / 2:.1f}.")
        save()
    if "parity" in sections:
        j = run_sweep(work, sweep("jax-ppo-100k", cp, "ppo", "jax", 16, 100_000 // q,
                                  eval_every // q))
        more = run_sweep(work, sweep("sb3-ppo-more", cp, "ppo", "sb3", 4, 100_000 // q,
                                     eval_every // q, seed=2))
        sb3_rewards = (sb3_ppo["final_standard_rewards"] if sb3_ppo else []) + \
            more["final_standard_rewards"]
        data["parity"] = [
            {"impl": "jax", "budget": 100_000 // q, "rewards": j["final_standard_rewards"],
             "stats": ci(j["final_standard_rewards"])},
            {"impl": "sb3", "budget": 100_000 // q, "rewards": sb3_rewards,
             "stats": ci(sb3_rewards)}]
        data["parity_runs"] = {"jax": j, "sb3_more": more}
        save()
    short = [("dqn", cp, 16, 5_000, 2, 5_000, 1_000), ("sac", "Pendulum-v1", 4, 1_000, 2, 1_000,
                                                       500),
             ("td3", "Pendulum-v1", 4, 1_000, 2, 1_000, 500)]
    for algo, env_id, jr, jb, sr, sbud, ev in short:
        if algo not in sections:
            continue
        j = run_sweep(work, sweep(f"jax-{algo}", env_id, algo, "jax", jr, max(jb // q, 200),
                                  max(ev // q, 100)))
        s = run_sweep(work, sweep(f"sb3-{algo}", env_id, algo, "sb3", sr, max(sbud // q, 200),
                                  max(ev // q, 100)))
        data["throughput"][f"{env_id}|{algo}"] = pair(j, s)
        save()


if __name__ == "__main__":
    main()
