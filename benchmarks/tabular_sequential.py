"""Batched (lockstep) tabular Q-learning against a plain sequential loop on Safari Car (issue 15).

    .venv/bin/python benchmarks/tabular_sequential.py run --learner batched   [--runs 10] ...
    .venv/bin/python benchmarks/tabular_sequential.py run --learner sequential [--runs 10] ...
    .venv/bin/python benchmarks/tabular_sequential.py report

Does the lockstep batch of ``symseed.agents.tabular.QLearning`` (``batch`` episodes stepped
together, every update of an iteration applied as if in slot order, the bootstrap targets from
the Q-table before the iteration) learn what one-episode-at-a-time Q-learning learns? Both
learners train on ``symseed/SafariCar-v0`` for the paper's budget (100K episodes) with the
package hyperparameters (``symseed/agents/configs/q-learning.yaml``: alpha, gamma, the epsilon
schedule per finished episode, the [60, 40] grid, q_init), from the same start distribution
``symseed.seeding.StartDistribution(env, seeds_for_env(env), p_seed)``:

* ``batched``: ``symseed.agents.run(default_config(env, "q-learning", episodes=, p_seed=,
  seed=, eval_every=0))``, the library as it is (default batch);
* ``sequential``: :func:`train_sequential` below, written apart from ``tabular.py``: scalar
  Python, its own grid indexing (equal-width bins over the bounds, as documented), one episode
  at a time, one update per transition, epsilon = max(epsilon_min, epsilon_start *
  epsilon_decay ** finished episodes), the pure step ``symseed.envs.safari_car.step``.

Both greedy policies are then evaluated the same way (``symseed.agents.evaluation.Evaluator``,
as a run does at its end): from the environment's own reset (p uniform in [-0.6, -0.4], v = 0)
with the 10 fixed evaluation seeds ("standard") and from the 10 ``paper_eval_states``
("paper10"); final mean reward and success rate. ``run`` appends one JSON line per finished run
to a log (``benchmarks/tabular-sequential-LEARNER.jsonl``) and skips the runs already there, so
it can be stopped and resumed; ``report`` reads the logs and writes
``results-tabular-sequential.json`` and ``.md``: per p_seed, the mean over runs of each learner
with a 95% bootstrap interval (``symseed.experiments.stats.mean_ci``) and batched - sequential
with its interval (``diff_ci``), and whether that interval contains 0.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import random
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "src"))

from symseed.agents import default_config  # noqa: E402
from symseed.agents.config import hyperparams_for  # noqa: E402
from symseed.agents.evaluation import Evaluator, paper_eval_states  # noqa: E402
from symseed.agents.run import load_seeds, make_task, run, versions  # noqa: E402
from symseed.envs import safari_car  # noqa: E402
from symseed.seeding import StartDistribution, seeds_for_env  # noqa: E402

ENV = "symseed/SafariCar-v0"
P_SEEDS = (0.0, 1.0, 0.5)  # the order the runs are made in (the two ends first)
METRICS = ("standard_mean_reward", "standard_success", "paper10_mean_reward", "paper10_success")


def log(msg: str) -> None:
    print(f"[{_dt.datetime.now(_dt.UTC):%H:%M:%S}] {msg}", file=sys.stderr, flush=True)


# -- the sequential learner ---------------------------------------------------------------
class SequentialQ:
    """Tabular Q-learning, one episode at a time, in plain Python (lists of floats)."""

    needs_obs = False

    def __init__(self, hp: dict[str, Any], seed: int) -> None:
        self.alpha = float(hp["alpha"])
        self.gamma = float(hp["gamma"])
        self.eps_start = float(hp["epsilon_start"])
        self.eps_min = float(hp["epsilon_min"])
        self.eps_decay = float(hp["epsilon_decay"])
        grid = hp["grid"]
        self.nb_p, self.nb_v = (int(grid), int(grid)) if isinstance(grid, int) else map(int, grid)
        self.p_lo, self.v_lo = safari_car.P_MIN, -safari_car.V_MAX
        self.p_scale = self.nb_p / (safari_car.P_MAX - safari_car.P_MIN)
        self.v_scale = self.nb_v / (2 * safari_car.V_MAX)
        self.q = [[float(hp["q_init"])] * 3 for _ in range(self.nb_p * self.nb_v)]
        self.seed = seed

    def cell(self, p: float, v: float) -> int:
        """The flat index of (p, v): bin i of p (row), bin j of v, i * nb_v + j; a value on
        the upper bound falls in the last bin."""
        i = (p - self.p_lo) * self.p_scale
        j = (v - self.v_lo) * self.v_scale
        i = 0 if i < 0 else (self.nb_p - 1 if i > self.nb_p - 1 else int(i))
        j = 0 if j < 0 else (self.nb_v - 1 if j > self.nb_v - 1 else int(j))
        return i * self.nb_v + j

    def train(self, starts: StartDistribution, episodes: int, max_steps: int) -> dict[str, Any]:
        start_rng = np.random.default_rng(self.seed)
        rnd = random.Random(self.seed)
        q, alpha, gamma, cell, step = self.q, self.alpha, self.gamma, self.cell, safari_car.step
        steps = 0
        rewards = []
        for done in range(episodes):
            eps = max(self.eps_min, self.eps_start * self.eps_decay ** done)
            (p, v), _ = starts.sample(start_rng)
            c = cell(p, v)
            ret = 0.0
            for _ in range(max_steps):
                qc = q[c]
                if rnd.random() < eps:
                    a = rnd.randrange(3)
                else:  # the first maximum, as numpy's argmax
                    a = 0
                    if qc[1] > qc[a]:
                        a = 1
                    if qc[2] > qc[a]:
                        a = 2
                p, v, r, term = step(p, v, a)
                c2 = cell(p, v)
                target = r if term else r + gamma * max(q[c2])
                qc[a] += alpha * (target - qc[a])
                ret += r
                steps += 1
                c = c2
                if term:
                    break
            rewards.append(ret)
        return {"env_steps": steps, "mean_train_reward": float(np.mean(rewards)),
                "mean_train_reward_last10pct": float(np.mean(rewards[-max(1, episodes // 10):]))}

    def greedy(self, states: np.ndarray, obs: np.ndarray | None = None) -> np.ndarray:
        out = []
        for p, v in np.asarray(states, dtype=float).tolist():
            qc = self.q[self.cell(p, v)]
            out.append(max(range(3), key=lambda a: (qc[a], -a)))  # the first maximum
        return np.array(out, dtype=np.int64)


def run_sequential(p_seed: float, seed: int, episodes: int) -> dict[str, Any]:
    config = default_config(ENV, "q-learning", episodes=episodes, p_seed=p_seed, seed=seed,
                            eval_every=0)
    hp = hyperparams_for(config)
    seeds = seeds_for_env(ENV) if p_seed > 0 else None
    task = make_task(config, load_seeds(config, None))  # for the evaluation only
    learner = SequentialQ(hp, seed)
    t0 = time.perf_counter()
    c0 = time.process_time()
    info = learner.train(StartDistribution(ENV, seeds, p_seed), episodes, task.max_steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    evals = Evaluator(task, paper_eval_states(ENV), config.eval_episodes)(learner, episodes,
                                                                          info["env_steps"])
    out = {e["protocol"]: e for e in evals}
    return {"learner": "sequential", "p_seed": p_seed, "seed": seed, "episodes": episodes,
            "wall_seconds": wall, "cpu_seconds": cpu, **info,
            "standard_mean_reward": out["standard"]["mean_reward"],
            "standard_success": out["standard"]["success_rate"],
            "paper10_mean_reward": out["paper10"]["mean_reward"],
            "paper10_success": out["paper10"]["success_rate"]}


def run_batched(p_seed: float, seed: int, episodes: int) -> dict[str, Any]:
    config = default_config(ENV, "q-learning", episodes=episodes, p_seed=p_seed, seed=seed,
                            eval_every=0)
    c0 = time.process_time()
    res = run(config)
    s = res.summary
    return {"learner": "batched", "p_seed": p_seed, "seed": seed, "episodes": episodes,
            "batch": res.config.hyperparams.get("batch"),
            "wall_seconds": s["wall_seconds"], "cpu_seconds": time.process_time() - c0,
            "env_steps": s["env_steps"], "mean_train_reward": s["mean_train_reward"],
            "standard_mean_reward": s["final_standard_mean_reward"],
            "standard_success": s["final_standard_success"],
            "paper10_mean_reward": s["final_paper10_mean_reward"],
            "paper10_success": s["final_paper10_success"]}


# -- driver ---------------------------------------------------------------------------------
def _git() -> dict[str, Any]:
    def g(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True).stdout
    return {"commit": g("rev-parse", "HEAD").strip(),
            "dirty_src": bool(g("status", "--porcelain", "src").strip())}


def _read(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def cmd_run(args: argparse.Namespace) -> int:
    path = Path(args.log or HERE / f"tabular-sequential-{args.learner}.jsonl")
    fn = run_batched if args.learner == "batched" else run_sequential
    p_seeds = [float(x) for x in args.p_seeds.split(",")]
    order = [(seed, p) for seed in range(args.runs) for p in p_seeds]
    if args.reverse:
        order.reverse()
    claims = Path(args.claims) if args.claims else None
    if claims:
        claims.mkdir(parents=True, exist_ok=True)
    for seed, p in order:
        # re-read before each run: another process may share the log (--claims)
        done = {(r["p_seed"], r["seed"]) for r in _read(path) if r["episodes"] == args.episodes}
        if (p, seed) in done:
            continue
        if claims:
            try:
                os.close(os.open(claims / f"{args.episodes}-{p}-{seed}",
                                 os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            except FileExistsError:
                continue
        log(f"{args.learner} p_seed={p} seed={seed} episodes={args.episodes} ...")
        rec = fn(p, seed, args.episodes)
        rec.update(git=_git(), date=_dt.datetime.now(_dt.UTC).isoformat(),
                   load=os.getloadavg()[0])
        with path.open("a") as f:
            f.write(json.dumps(rec) + "\n")
        log(f"  {rec['wall_seconds']:.0f} s, {rec['env_steps']} steps, standard "
            f"{rec['standard_mean_reward']:.1f} / {rec['standard_success']:.2f}, paper10 "
            f"{rec['paper10_mean_reward']:.1f} / {rec['paper10_success']:.2f}")
    return 0


def _est(e: Any) -> dict[str, float]:
    return {"value": e.value, "low": e.low, "high": e.high, "n": e.n}


def _fmt(e: dict[str, float], digits: int) -> str:
    if math.isnan(e["low"]):
        return f"{e['value']:.{digits}f}"
    return f"{e['value']:.{digits}f} [{e['low']:.{digits}f}, {e['high']:.{digits}f}]"


def cmd_report(args: argparse.Namespace) -> int:
    from symseed.experiments.stats import diff_ci, mean_ci

    recs = {}
    for name in ("batched", "sequential"):
        seen: dict[tuple[float, int], dict[str, Any]] = {}
        for r in _read(HERE / f"tabular-sequential-{name}.jsonl"):
            if r["episodes"] == args.episodes:
                seen.setdefault((r["p_seed"], r["seed"]), r)  # the first of any repeated run
        recs[name] = list(seen.values())
    rows = []
    for p in sorted({r["p_seed"] for rs in recs.values() for r in rs}):
        b = sorted((r for r in recs["batched"] if r["p_seed"] == p), key=lambda r: r["seed"])
        s = sorted((r for r in recs["sequential"] if r["p_seed"] == p), key=lambda r: r["seed"])
        row: dict[str, Any] = {"p_seed": p, "runs_batched": len(b), "runs_sequential": len(s),
                               "wall_seconds_batched": [r["wall_seconds"] for r in b],
                               "wall_seconds_sequential": [r["wall_seconds"] for r in s],
                               "env_steps_batched": [r["env_steps"] for r in b],
                               "env_steps_sequential": [r["env_steps"] for r in s]}
        for m in METRICS:
            xb, xs = [r[m] for r in b], [r[m] for r in s]
            d = _est(diff_ci(xb, xs))
            row[m] = {"batched": _est(mean_ci(xb)), "sequential": _est(mean_ci(xs)),
                      "diff": d, "diff_contains_0": (bool(d["low"] <= 0 <= d["high"])
                                                     if not math.isnan(d["low"]) else None),
                      "values_batched": xb, "values_sequential": xs}
        rows.append(row)
    load = [r.get("load") for rs in recs.values() for r in rs if r.get("load") is not None]
    res = {"benchmark": "tabular_sequential", "env": ENV, "episodes": args.episodes,
           "date": _dt.datetime.now(_dt.UTC).isoformat(), "git": _git(),
           "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                       "platform": platform.platform()},
           "versions": versions(),
           "load_at_run_end": {"min": min(load), "max": max(load)} if load else None,
           "notes": list(args.note or []), "rows": rows}
    out = Path(args.out)
    out.write_text(json.dumps(res, indent=2) + "\n")
    out.with_suffix(".md").write_text(markdown(res))
    print(markdown(res))
    return 0


def markdown(res: dict[str, Any]) -> str:
    lines = [
        f"# Batched vs sequential tabular Q-learning, {res['env']}, {res['episodes']:,} episodes",
        "",
        f"Measured at `{res['git']['commit'][:7]}` ({res['date'][:10]}); "
        "`benchmarks/tabular_sequential.py` (its docstring says what each learner is). "
        "Mean over runs with a 95% percentile bootstrap interval; the difference is batched "
        "minus sequential (stratified bootstrap); \"0 in\" says whether its interval contains 0.",
        "",
        "| p_seed | runs (b / s) | metric | batched | sequential | batched - sequential | 0 in |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in res["rows"]:
        for m in METRICS:
            e = row[m]
            digits = 2 if m.endswith("success") else 1
            z = {True: "yes", False: "**no**", None: "-"}[e["diff_contains_0"]]
            lines.append(f"| {row['p_seed']} | {row['runs_batched']} / {row['runs_sequential']} "
                         f"| {m} | {_fmt(e['batched'], digits)} | {_fmt(e['sequential'], digits)} "
                         f"| {_fmt(e['diff'], digits)} | {z} |")
    lines += ["", "| p_seed | learner | wall s per run (mean) | env steps per run (mean) |",
              "|---|---|---|---|"]
    for row in res["rows"]:
        for name in ("batched", "sequential"):
            w, n = row[f"wall_seconds_{name}"], row[f"env_steps_{name}"]
            if w:
                lines.append(f"| {row['p_seed']} | {name} | {np.mean(w):.0f} | {np.mean(n):,.0f} |")
    if res.get("notes"):
        lines += [""] + [f"* {n}" for n in res["notes"]]
    if res.get("load_at_run_end"):
        lo = res["load_at_run_end"]
        lines += ["", f"1-minute load average at the end of the runs: {lo['min']:.1f} - "
                  f"{lo['max']:.1f} (2 cores, shared).", ""]
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--learner", choices=("batched", "sequential"), required=True)
    r.add_argument("--runs", type=int, default=10)
    r.add_argument("--episodes", type=int, default=100_000)
    r.add_argument("--p-seeds", default=",".join(str(p) for p in P_SEEDS))
    r.add_argument("--log", default=None)
    r.add_argument("--reverse", action="store_true", help="the runs in reverse order")
    r.add_argument("--claims", default=None,
                   help="a folder of claim files, for several processes sharing one log")
    r.set_defaults(fn=cmd_run)
    p = sub.add_parser("report")
    p.add_argument("--episodes", type=int, default=100_000)
    p.add_argument("--out", default=str(HERE / "results-tabular-sequential.json"))
    p.add_argument("--note", action="append", help="a line for the Markdown (repeatable)")
    p.set_defaults(fn=cmd_report)
    args = ap.parse_args()
    return args.fn(args)


if __name__ == "__main__":
    raise SystemExit(main())
