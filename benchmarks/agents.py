"""symseed agents benchmarks: learner throughput and CAT-RL vs Q-learning on Office World 1.

    .venv/bin/python benchmarks/agents.py [--quick] [--out benchmarks/results-agents.json]

1. Tabular Q-learning on Safari Car, environment steps per second, evaluation off, 1M steps per
   run (200k with --quick), runs interleaved and repeated (best and median of R):
   * without SymSeedReset: episodes start from the environment's default ``reset()``;
   * with SymSeedReset: episodes start from ``StartDistribution(env, seeds, p_seed)``, the draw
     SymSeedReset makes, at p_seed = 0.5 and at p_seed = 0 (uniform);
   * the lockstep batch swept (16 .. 128 episodes) without SymSeedReset.
2. The same comparison on Gymnasium instances (the path SB3 takes): a random policy stepping
   ``gym.make("symseed/SafariCar-v0")`` with and without the SymSeedReset wrapper.
3. Each SB3 algorithm's training steps per second (one torch thread, the package YAML
   hyperparameters): DQN, PPO, A2C on CartPole-v1; SAC, TD3 on Pendulum-v1 with
   ``learning_starts`` = 100 so that the timed steps include gradient updates.
4. CAT-RL vs Q-learning on symseed/OfficeWorld1-v0 with slip 0.2 at the same episode budget,
   from CAT-RL's fixed start (the environment's default reset) and from uniform starts
   (p_seed = 0): delivery success over the last 20% of training episodes and the greedy
   policy's success from the standard start (20 evaluation episodes), mean over seeds.

Rates are environment steps per second of this process's CPU time (``time.process_time``;
one thread everywhere), which other processes on a shared machine disturb far less than wall
time; each section also records how many cores other processes kept busy (from /proc/stat).
Writes JSON (every number, machine, versions, git commit, contention) and the same tables as
Markdown next to it.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import json
import os
import platform
import statistics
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
from symseed.agents.learner import Session  # noqa: E402
from symseed.agents.run import (  # noqa: E402
    DefaultStarts,
    load_seeds,
    make_learner,
    make_task,
    run,
    versions,
)


class Contention:
    """Cores kept busy by other processes during a section (machine busy minus ours)."""

    def __enter__(self) -> Contention:
        self.t0, self.busy0, self.own0 = time.monotonic(), self._busy(), self._own()
        return self

    def __exit__(self, *exc: Any) -> None:
        dt = max(time.monotonic() - self.t0, 1e-9)
        self.cores = max((self._busy() - self.busy0) - (self._own() - self.own0), 0.0) / dt

    @staticmethod
    def _busy() -> float:
        with open("/proc/stat") as f:
            vals = [int(x) for x in f.readline().split()[1:]]
        idle = vals[3] + vals[4]
        return (sum(vals[:8]) - idle) / os.sysconf("SC_CLK_TCK")

    @staticmethod
    def _own() -> float:
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system


class _TimedStarts:
    """Wraps a start sampler and adds up the time of its draws."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.ns, self.n = inner, 0, 0

    def sample(self, rng: np.random.Generator) -> Any:
        t = time.perf_counter_ns()
        out = self.inner.sample(rng)
        self.ns += time.perf_counter_ns() - t
        self.n += 1
        return out


#: the start draws of the last _train_steps_per_s call: (seconds in draws, draws, train seconds)
LAST_DRAWS: dict[str, float] = {}


def _train_steps_per_s(env_id: str, algo: str, steps: int, *, starts: str, p_seed: float,
                       hyper: dict[str, Any] | None = None) -> tuple[float, int]:
    c = default_config(env_id, algo, budget_steps=steps, p_seed=p_seed,
                       hyperparams=hyper or {})
    seeds = load_seeds(c, None)
    task = make_task(c, seeds)
    if starts == "default":
        task = dataclasses.replace(task, starts=DefaultStarts(task.make_env, task.get_state))
    timed = _TimedStarts(task.starts)
    task = dataclasses.replace(task, starts=timed)
    learner = make_learner(c, task, hyperparams_for(c))
    s = Session(task, budget_steps=steps, episodes=None, eval_every=0, eval_unit="steps",
                evaluate=None)
    t, w = time.process_time(), time.perf_counter()
    learner.train(s)
    cpu, wall = time.process_time() - t, time.perf_counter() - w
    LAST_DRAWS.update(draw_seconds=timed.ns / 1e9, draws=timed.n, wall_seconds=wall)
    return s.steps / cpu, s.episodes_done


def bench_tabular(steps: int, reps: int) -> dict[str, Any]:
    env = "symseed/SafariCar-v0"
    load_seeds(default_config(env, "q-learning", p_seed=0.5), None)  # partition once (cached)
    modes = {"without SymSeedReset (default reset)": ("default", 0.0),
             "with SymSeedReset, p_seed=0.5": ("seeded", 0.5),
             "with SymSeedReset, p_seed=0 (uniform)": ("seeded", 0.0)}
    rates: dict[str, list[float]] = {m: [] for m in modes}
    draw_share: dict[str, list[float]] = {m: [] for m in modes}
    draw_us: dict[str, list[float]] = {m: [] for m in modes}
    episodes: dict[str, int] = {}
    with Contention() as cont:
        for _ in range(reps):
            for name, (starts, p) in modes.items():
                r, n = _train_steps_per_s(env, "q-learning", steps, starts=starts, p_seed=p)
                rates[name].append(r)
                episodes[name] = n
                draw_share[name].append(LAST_DRAWS["draw_seconds"] / LAST_DRAWS["wall_seconds"])
                draw_us[name].append(1e6 * LAST_DRAWS["draw_seconds"] / LAST_DRAWS["draws"])
    batches = {}
    with Contention() as cont_b:
        for b in (16, 32, 64, 128):
            batches[b] = max(_train_steps_per_s(env, "q-learning", steps, starts="default",
                                                p_seed=0.0, hyper={"batch": b})[0]
                             for _ in range(max(1, reps // 2)))
    base = max(rates["without SymSeedReset (default reset)"])
    base_median = statistics.median(rates["without SymSeedReset (default reset)"])
    return {
        "steps_per_run": steps, "reps": reps,
        "modes": {m: {"best": max(v), "median": statistics.median(v), "all": v,
                      "episodes": episodes[m], "overhead_vs_default_best": 1 - max(v) / base,
                      "overhead_vs_default_median": 1 - statistics.median(v) / base_median,
                      "draw_share_of_wall_median": statistics.median(draw_share[m]),
                      "draw_us_median": statistics.median(draw_us[m])}
                  for m, v in rates.items()},
        "batch_sweep_best": batches,
        "contention_cores": cont.cores, "batch_contention_cores": cont_b.cores,
    }


def bench_gym_wrapper(steps: int, reps: int) -> dict[str, Any]:
    import gymnasium as gym

    from symseed.seeding import SymSeedReset, seeds_for_env

    seeds = seeds_for_env("symseed/SafariCar-v0")

    def loop(env: gym.Env) -> float:
        rng = np.random.default_rng(0)
        actions = rng.integers(3, size=steps)
        env.reset(seed=0)
        t = time.process_time()
        for a in actions.tolist():
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        return steps / (time.process_time() - t)

    out: dict[str, list[float]] = {"plain": [], "SymSeedReset p_seed=0.5": []}
    with Contention() as cont:
        for _ in range(reps):
            out["plain"].append(loop(gym.make("symseed/SafariCar-v0")))
            out["SymSeedReset p_seed=0.5"].append(
                loop(SymSeedReset(gym.make("symseed/SafariCar-v0"), seeds, p_seed=0.5)))
    base, base_median = max(out["plain"]), statistics.median(out["plain"])
    return {"steps_per_run": steps, "reps": reps,
            "modes": {m: {"best": max(v), "median": statistics.median(v),
                          "overhead_vs_plain_best": 1 - max(v) / base,
                          "overhead_vs_plain_median": 1 - statistics.median(v) / base_median}
                      for m, v in out.items()},
            "contention_cores": cont.cores}


SB3_CASES = [("dqn", "CartPole-v1", {}), ("ppo", "CartPole-v1", {}), ("a2c", "CartPole-v1", {}),
             ("sac", "Pendulum-v1", {"learning_starts": 100}),
             ("td3", "Pendulum-v1", {"learning_starts": 100})]


def bench_sb3(quick: bool) -> dict[str, Any]:
    out = {}
    for algo, env, hyper in SB3_CASES:
        steps = (600 if quick else 1000) if algo in ("sac", "td3") else (2000 if quick else 5000)
        with Contention() as cont:
            rate, _ = _train_steps_per_s(env, algo, steps, starts="seeded", p_seed=0.0,
                                         hyper=hyper)
        out[algo] = {"env": env, "steps": steps, "steps_per_s": rate, "overrides": hyper,
                     "contention_cores": cont.cores}
    return out


def _office_run(algo: str, seed: int, episodes: int, starts: str) -> dict[str, Any]:
    c = default_config("symseed/OfficeWorld1-v0", algo, episodes=episodes, seed=seed,
                       eval_every=0, eval_episodes=20, env_kwargs={"slip": 0.2})
    t = time.perf_counter()
    if starts == "uniform":
        r = run(c)
        success, evals, steps = r.train["episode_success"], r.eval, r.summary["env_steps"]
    else:
        task = make_task(c, None)
        task = dataclasses.replace(task, starts=DefaultStarts(task.make_env, task.get_state))
        learner = make_learner(c, task, hyperparams_for(c))
        ev = Evaluator(task, paper_eval_states(c.env_id), c.eval_episodes)
        s = Session(task, budget_steps=None, episodes=episodes, eval_every=0,
                    eval_unit="episodes", evaluate=ev)
        learner.train(s)
        success, evals, steps = s.log.episode_success, s.evals, s.steps
    tail = success[-max(1, episodes // 5):]
    std = [e for e in evals if e["protocol"] == "standard"][-1]
    return {"train_success_last_20pct": float(np.mean(tail)),
            "train_success_all": float(np.mean(success)),
            "standard_eval_success": std["success_rate"], "env_steps": steps,
            "seconds": time.perf_counter() - t}


def bench_office(episodes: int, seeds: list[int]) -> dict[str, Any]:
    out: dict[str, Any] = {"episodes": episodes, "seeds": seeds, "slip": 0.2}
    for starts in ("default", "uniform"):
        for algo in ("cat-rl", "q-learning"):
            runs = [_office_run(algo, s, episodes, starts) for s in seeds]
            out[f"{starts}/{algo}"] = {
                "runs": runs,
                "mean_train_success_last_20pct": float(np.mean(
                    [r["train_success_last_20pct"] for r in runs])),
                "mean_standard_eval_success": float(np.mean(
                    [r["standard_eval_success"] for r in runs])),
            }
    return out


def _git() -> dict[str, Any]:
    def g(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True).stdout
    return {"commit": g("rev-parse", "HEAD").strip(),
            "dirty_src": bool(g("status", "--porcelain", "src").strip())}


def markdown(res: dict[str, Any]) -> str:
    m = res["machine"]
    lines = [f"symseed agents benchmarks — {res['date']}, commit {res['git']['commit'][:10]}"
             f"{' (src dirty)' if res['git']['dirty_src'] else ''}, {m['cores']} cores, "
             f"Python {m['python']}, torch {res['versions']['torch']}, "
             f"stable-baselines3 {res['versions']['stable_baselines3']}"
             f"{', --quick' if res['quick'] else ''}.", ""]
    t = res["tabular"]
    lines += [f"### Tabular Q-learning on Safari Car ({t['steps_per_run']:,} steps per run, "
              f"best / median of {t['reps']}, evaluation off; other processes kept "
              f"{t['contention_cores']:.2f} cores busy)", "",
              "| starts | CPU steps/s (best) | CPU steps/s (median) | episodes | overhead vs "
              "default (median) | start draws: µs each, share of training time (median) |",
              "|---|---:|---:|---:|---:|---:|"]
    for name, v in t["modes"].items():
        lines.append(f"| {name} | {v['best']:,.0f} | {v['median']:,.0f} | {v['episodes']:,} | "
                     f"{100 * v['overhead_vs_default_median']:+.1f}% | "
                     f"{v['draw_us_median']:.1f} µs, {100 * v['draw_share_of_wall_median']:.2f}% |")
    lines += ["", "Lockstep batch (episodes stepped at once; default 64), without SymSeedReset, "
              f"best steps/s (contention {t['batch_contention_cores']:.2f} cores): " + ", ".join(
                  f"{b}: {r:,.0f}" for b, r in t["batch_sweep_best"].items()), ""]
    g = res["gym_wrapper"]
    lines += [f"### Gymnasium instance, random policy, Safari Car ({g['steps_per_run']:,} steps, "
              f"interleaved, best / median of {g.get('reps', 3)}; contention "
              f"{g['contention_cores']:.2f} cores)", "",
              "| env | CPU steps/s (best) | CPU steps/s (median) | overhead (median) |",
              "|---|---:|---:|---:|"]
    for name, v in g["modes"].items():
        lines.append(f"| {name} | {v['best']:,.0f} | {v['median']:,.0f} | "
                     f"{100 * v.get('overhead_vs_plain_median', v['overhead_vs_plain_best']):+.1f}% |")
    lines += ["", "### Stable-Baselines3 training throughput (one torch thread, package YAML "
              "hyperparameters)", "", "| algorithm | env | steps | CPU steps/s | overrides | contention |",
              "|---|---|---:|---:|---|---:|"]
    for algo, v in res["sb3"].items():
        lines.append(f"| {algo} | {v['env']} | {v['steps']:,} | {v['steps_per_s']:,.0f} | "
                     f"{v['overrides'] or '—'} | {v['contention_cores']:.2f} |")
    o = res["office"]
    lines += ["", f"### CAT-RL vs Q-learning, symseed/OfficeWorld1-v0, slip {o['slip']}, "
              f"{o['episodes']:,} episodes, seeds {o['seeds']}", "",
              "| starts | algorithm | delivery success, last 20% of training | greedy success "
              "from the standard start | per seed (train / eval) |", "|---|---|---:|---:|---|"]
    for key, v in o.items():
        if "/" not in key:
            continue
        starts, algo = key.split("/")
        label = "fixed (2, 1), CAT-RL's" if starts == "default" else "uniform (p_seed = 0)"
        per = ", ".join(f"{r['train_success_last_20pct']:.2f} / {r['standard_eval_success']:.2f}"
                        for r in v["runs"])
        lines.append(f"| {label} | {algo} | {v['mean_train_success_last_20pct']:.2f} | "
                     f"{v['mean_standard_eval_success']:.2f} | {per} |")
    lines.append("")
    stamps = res.get("section_stamps", {})
    if len({v["commit"] for v in stamps.values()}) > 1:
        lines.append("Sections from different runs: " + "; ".join(
            f"{k}: {v['date']}, commit {v['commit'][:10]}" for k, v in stamps.items()) + ".")
    lines.append(f"Last run: {res['seconds']:.0f} s.")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None)
    ap.add_argument("--only", default=None, metavar="SECTIONS",
                    help="re-run only these comma-separated sections (tabular, gym_wrapper, "
                         "sb3, office) and keep the others of the existing --out file")
    args = ap.parse_args()
    out = Path(args.out or HERE / ("results-agents-quick.json" if args.quick
                                   else "results-agents.json"))
    sections = ["tabular", "gym_wrapper", "sb3", "office"]
    only = sections if args.only is None else args.only.split(",")
    unknown = sorted(set(only) - set(sections))
    if unknown:
        ap.error(f"unknown section {unknown[0]!r}; sections: {', '.join(sections)}")
    t0 = time.perf_counter()
    stamp = {
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "quick": args.quick, "git": _git(), "versions": versions(),
        "machine": {"cores": os.cpu_count(), "python": platform.python_version(),
                    "processor": platform.processor()},
    }
    res: dict[str, Any] = json.loads(out.read_text()) if args.only and out.exists() else {}
    if res and "section_stamps" not in res:  # sections of a whole earlier run
        res["section_stamps"] = {k: {"date": res["date"], "commit": res["git"]["commit"]}
                                 for k in sections if k in res}
    res.update(stamp)
    res.setdefault("section_stamps", {})
    steps = 200_000 if args.quick else 1_000_000
    runners = {
        "tabular": lambda: bench_tabular(steps, 3 if args.quick else 5),
        "gym_wrapper": lambda: bench_gym_wrapper(20_000 if args.quick else 100_000,
                                                 3 if args.quick else 7),
        "sb3": lambda: bench_sb3(args.quick),
        "office": lambda: bench_office(500 if args.quick else 2000,
                                       [0, 1] if args.quick else [0, 1, 2]),
    }
    for name in sections:
        if name in only:
            print(f"{name} ...", file=sys.stderr)
            res[name] = runners[name]()
            res["section_stamps"][name] = {"date": stamp["date"], "commit": stamp["git"]["commit"]}
    res["seconds"] = time.perf_counter() - t0
    out.write_text(json.dumps(res, indent=2) + "\n")
    md = markdown(res)
    out.with_suffix(".md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
