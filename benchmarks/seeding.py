"""Seeding benchmarks: coverage, sampler speed and quality, and the cost of a seeded reset.

    .venv/bin/python benchmarks/seeding.py [--quick] [--out benchmarks/results_seeding.json]
    ./run bench seeding [--quick]

1. Partition coverage after N and 10N resets (N = the environment's partitions), SymSeed
   (``p_seed = 1``), the mixture ``p_seed = 0.5`` and uniform (``p_seed = 0``, the paper's
   baseline), through ``SymSeedReset`` on every environment, for 3 reset seeds (mean, min-max).
   A state hits the partitions whose paths the step takes from it under every action (exact
   replays, :func:`symseed.coverage`); zero-measure partitions are counted apart.
2. Sampler speed and quality on Safari Car and Office World 1: seeds per second of ``noise``
   (scales 0.01, 0.05, 0.2) and ``walk`` (median of 3 runs, partitioning excluded), the
   acceptance rate of candidates, sampled seeds per partition, and their spread (RMS distance
   from the witness in bound-normalised coordinates; larger = more of the partition covered).
3. Reset time: ``env.reset()`` of ``gym.make(ID)`` against the same wrapped in ``SymSeedReset``
   with ``p_seed = 1`` (seeded) and ``p_seed = 0`` (uniform), interleaved, many rounds; the
   ratio of medians and of minima (the machine is shared: the minimum is the least disturbed).

Writes JSON (every number, versions, commit) and the same Markdown tables next to it (.md).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib.metadata
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "src"))

import gymnasium as gym  # noqa: E402

import symseed  # noqa: E402
from symseed.envs import CLASSIC_IDS, ENV_IDS, get_state  # noqa: E402
from symseed.partitioning import partition_env  # noqa: E402
from symseed.seeding import SymSeedReset, coverage, make_seeds  # noqa: E402
from symseed.seeding.coverage import zero_measure_ids  # noqa: E402

ACROBOT_TIMEOUT = 60.0  # Acrobot's analysis does not finish (README): its first minute


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def versions() -> dict[str, Any]:
    out: dict[str, Any] = {"python": platform.python_version()}
    for pkg in ("numpy", "gymnasium", "z3-solver", "scipy"):
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = None
    out["symseed"] = symseed.__version__
    try:
        out["commit"] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       capture_output=True, text=True).stdout.strip()
    except OSError:
        out["commit"] = None
    return out


# --------------------------------------------------------------------------- 1. coverage


def start_states(env_id: str, seeds: Any, p_seed: float, n: int, seed: int) -> list[tuple]:
    env = SymSeedReset(gym.make(env_id), seeds, p_seed=p_seed)
    env.reset(seed=seed)
    states = [get_state(env)]
    for _ in range(n - 1):
        env.reset()
        states.append(get_state(env))
    env.close()
    return states


def bench_coverage(env_ids: list[str], reset_seeds: list[int]) -> list[dict[str, Any]]:
    rows = []
    for env_id in env_ids:
        t0 = time.monotonic()
        opts = {"timeout": ACROBOT_TIMEOUT} if env_id == "Acrobot-v1" else {}
        part = partition_env(env_id, **opts)
        seeds = make_seeds(part, env_id=env_id)
        classifier = part.classifier()
        n = len(part.partitions)
        zero = len(zero_measure_ids(part))
        row: dict[str, Any] = {"env": env_id, "partitions": n, "zero_measure": zero,
                               "complete": part.complete, "seeds": len(seeds), "results": {}}
        for p_seed in (1.0, 0.5, 0.0):
            for mult in (1, 10):
                hits, zhits = [], []
                for s in (reset_seeds if env_id != "Acrobot-v1" else reset_seeds[:1]):
                    states = start_states(env_id, seeds, p_seed, mult * n, s)
                    cov = coverage(part, states, classifier=classifier)
                    hits.append(cov.hit)
                    zhits.append(cov.zero_measure_hit)
                row["results"][f"{p_seed}:{mult}N"] = {"hit": hits, "zero_measure_hit": zhits}
        row["seconds"] = round(time.monotonic() - t0, 1)
        log(f"  coverage {env_id}: {row['seconds']} s")
        rows.append(row)
    return rows


def fmt_hits(hits: list[int], total: int) -> str:
    m = statistics.mean(hits)
    lo, hi = min(hits), max(hits)
    rng = f" ({lo}-{hi})" if lo != hi else ""
    return f"{m:.1f}{rng} = {100 * m / total:.0f}%"


def coverage_table(rows: list[dict[str, Any]]) -> str:
    lines = ["| environment | partitions (zero-measure) | resets | SymSeed p=1 | mixture p=0.5 | uniform p=0 |",
             "|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        n = r["partitions"]
        label = f"`{r['env']}`" + ("" if r["complete"] else " (first minute, truncated)")
        for mult in (1, 10):
            cells = []
            for p in (1.0, 0.5, 0.0):
                res = r["results"][f"{p}:{mult}N"]
                cell = fmt_hits(res["hit"], n)
                if r["zero_measure"]:
                    cell += f"; zm {statistics.mean(res['zero_measure_hit']):.1f}/{r['zero_measure']}"
                cells.append(cell)
            lines.append(f"| {label if mult == 1 else ''} | {n} ({r['zero_measure']}) | "
                         f"{mult}N = {mult * n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- 2. samplers


def spread(seeds: Any, part: Any) -> float:
    """RMS distance of sampled seeds from their witness, in bound-normalised coordinates."""
    names = seeds.state_names
    spec_low = np.array([float(v.low) for v in part.state])
    width = np.array([float(v.high) - float(v.low) for v in part.state])
    width[width == 0] = 1.0
    d = []
    for pid in seeds.partition_ids:
        ss = seeds.seeds_of(pid)
        w = [s for s in ss if s.origin == "witness"][0]
        w0 = (np.array([w.state[n] for n in names], dtype=float) - spec_low) / width
        for s in ss:
            if s.origin != "witness":
                x = (np.array([s.state[n] for n in names], dtype=float) - spec_low) / width
                d.append(float(np.sum((x - w0) ** 2)))
    return float(np.sqrt(np.mean(d))) if d else 0.0


def bench_samplers(env_ids: list[str], repeats: int) -> list[dict[str, Any]]:
    rows = []
    for env_id in env_ids:
        part = partition_env(env_id)
        for method, noise in (("noise", 0.01), ("noise", 0.05), ("noise", 0.2), ("walk", None)):
            times = []
            seeds = None
            for _ in range(repeats):
                t0 = time.perf_counter()
                seeds = make_seeds(part, method=method, noise=noise, seed=0, env_id=env_id)
                times.append(time.perf_counter() - t0)
            assert seeds is not None
            sm = seeds.sampler
            sampled = len(seeds) - len(part.partitions)
            med = statistics.median(times)
            rows.append({"env": env_id, "method": method, "noise": noise, "seconds": med,
                         "seeds": len(seeds), "sampled": sampled,
                         "seeds_per_s": len(seeds) / med, "sampled_per_s": sampled / med,
                         "candidates": sm["candidates"], "accepted": sm["accepted"],
                         "replay_mismatches": sm["replay_mismatches"],
                         "sampled_per_partition": sampled / len(part.partitions),
                         "acceptance": sm["accepted"] / sm["candidates"] if sm["candidates"] else 0.0,
                         "spread": spread(seeds, part)})
            log(f"  sampler {env_id} {method} {noise}: {med:.2f} s")
    return rows


def sampler_table(rows: list[dict[str, Any]]) -> str:
    lines = ["| environment | method | time | seeds/s (all) | sampled/s | sampled per partition | acceptance | spread | replay mismatches |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        m = r["method"] + (f" {r['noise']}" if r["noise"] is not None else "")
        lines.append(f"| `{r['env']}` | {m} | {r['seconds']:.2f} s | {r['seeds_per_s']:.0f} | "
                     f"{r['sampled_per_s']:.0f} | {r['sampled_per_partition']:.1f} | "
                     f"{100 * r['acceptance']:.1f}% | {r['spread']:.3f} | {r['replay_mismatches']} |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- 3. reset time


def bench_reset(env_ids: list[str], rounds: int, per_round: int) -> list[dict[str, Any]]:
    rows = []
    for env_id in env_ids:
        seeds = make_seeds(partition_env(env_id), env_id=env_id)
        variants = {"plain": gym.make(env_id),
                    "seeded": SymSeedReset(gym.make(env_id), seeds, p_seed=1.0),
                    "uniform": SymSeedReset(gym.make(env_id), seeds, p_seed=0.0)}
        for e in variants.values():
            e.reset(seed=0)
        times: dict[str, list[float]] = {k: [] for k in variants}
        for _ in range(rounds):
            for name, env in variants.items():
                reset = env.reset
                t0 = time.perf_counter()
                for _ in range(per_round):
                    reset()
                times[name].append((time.perf_counter() - t0) / per_round)
        # context: one episode of uniformly random actions on the plain environment
        plain = variants["plain"]
        plain.action_space.seed(0)
        ep_times, ep_lens = [], []
        for i in range(30 if rounds > 5 else 5):
            plain.reset(seed=i)
            t0 = time.perf_counter()
            done, steps = False, 0
            while not done:
                _o, _r, term, trunc, _i = plain.step(plain.action_space.sample())
                done, steps = term or trunc, steps + 1
            ep_times.append(time.perf_counter() - t0)
            ep_lens.append(steps)
        med = {k: statistics.median(v) for k, v in times.items()}
        mins = {k: min(v) for k, v in times.items()}
        rows.append({"env": env_id, "median_us": {k: v * 1e6 for k, v in med.items()},
                     "min_us": {k: v * 1e6 for k, v in mins.items()},
                     "ratio_median": med["seeded"] / med["plain"],
                     "ratio_min": mins["seeded"] / mins["plain"],
                     "uniform_ratio_median": med["uniform"] / med["plain"],
                     "seeded_vs_uniform_median": med["seeded"] / med["uniform"],
                     "episode_ms": statistics.median(ep_times) * 1e3,
                     "episode_steps": statistics.median(ep_lens),
                     "overhead_per_episode": (med["seeded"] - med["plain"]) / statistics.median(ep_times)})
        log(f"  reset {env_id}: seeded/plain {rows[-1]['ratio_median']:.3f} (median)")
    return rows


def reset_table(rows: list[dict[str, Any]]) -> str:
    lines = ["| environment | plain `reset()` | seeded (p=1) | uniform (p=0) | seeded / plain (median) | seeded / plain (min) | seeded / uniform | extra time per random episode |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        med, mn = r["median_us"], r["min_us"]
        lines.append(f"| `{r['env']}` | {med['plain']:.2f} us (min {mn['plain']:.2f}) | "
                     f"{med['seeded']:.2f} us (min {mn['seeded']:.2f}) | "
                     f"{med['uniform']:.2f} us (min {mn['uniform']:.2f}) | "
                     f"{r['ratio_median']:.2f}x | {r['ratio_min']:.2f}x | "
                     f"{r['seeded_vs_uniform_median']:.2f}x | "
                     f"{100 * r['overhead_per_episode']:.3f}% of {r['episode_ms']:.2f} ms "
                     f"({r['episode_steps']:.0f} steps) |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- main


def render(out: dict[str, Any]) -> str:
    md = [f"# Seeding benchmarks ({out['date']}, commit {out['versions']['commit']})", ""]
    if "coverage" in out:
        md += ["## Partition coverage after N and 10N resets", "",
               f"Partitions hit (mean over reset seeds {out.get('coverage_seeds', [0, 1, 2])}, "
               "Acrobot: the first; min-max when they differ), every action tried from every "
               "start state; zm = zero-measure partitions hit"
               + (f" (measured at commit {out['coverage_commit']})" if out.get("coverage_commit") else "")
               + ".", "", coverage_table(out["coverage"]), ""]
    if "samplers" in out:
        md += ["## Sampler speed and quality (k = 20, partitioning excluded)", "",
               sampler_table(out["samplers"]), ""]
    if "reset" in out:
        rounds, per = out["reset_config"]
        md += ["## Reset time (goal: seeded <= 1.03x plain, must: <= 1.10x)", "",
               f"{rounds} interleaved rounds of {per} resets per variant"
               + (f" (measured at commit {out['reset_commit']})" if out.get("reset_commit") else "")
               + ".", "", reset_table(out["reset"]), ""]
    return "\n".join(md)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer environments, seeds and rounds")
    ap.add_argument("--out", default=str(HERE / "results_seeding.json"))
    ap.add_argument("--only", choices=("coverage", "samplers", "reset"), action="append")
    ap.add_argument("--merge", action="store_true",
                    help="keep the other sections of an existing --out file (with their commits)")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    only = set(args.only or ("coverage", "samplers", "reset"))
    all_ids = list(ENV_IDS) + list(CLASSIC_IDS)
    cov_ids = [e for e in all_ids if e != "Acrobot-v1"] if args.quick else all_ids
    path = Path(args.out)
    out: dict[str, Any] = {}
    if args.merge and path.is_file():
        out = json.loads(path.read_text())
        old_commit = out.get("versions", {}).get("commit")
        for section in ("coverage", "samplers", "reset"):
            if section in out and f"{section}_commit" not in out:
                out[f"{section}_commit"] = old_commit
    out.update({"date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
                "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
                "versions": versions(), "quick": args.quick})
    commit = out["versions"]["commit"]
    if "coverage" in only:
        log("coverage ...")
        out["coverage_seeds"] = [0] if args.quick else [0, 1, 2]
        out["coverage"] = bench_coverage(cov_ids, out["coverage_seeds"])
        out["coverage_commit"] = commit
    if "samplers" in only:
        log("samplers ...")
        out["samplers"] = bench_samplers(["symseed/SafariCar-v0", "symseed/OfficeWorld1-v0"],
                                         1 if args.quick else 3)
        out["samplers_commit"] = commit
    if "reset" in only:
        log("reset ...")
        out["reset_config"] = (5, 1000) if args.quick else (31, 3000)
        out["reset"] = bench_reset(["symseed/SafariCar-v0", "symseed/OfficeWorld1-v0",
                                    "CartPole-v1"], *out["reset_config"])
        out["reset_commit"] = commit
    text = render(out)
    print(text)
    path.write_text(json.dumps(out, indent=1) + "\n")
    path.with_suffix(".md").write_text(text + "\n")
    log(f"wrote {path} and {path.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
