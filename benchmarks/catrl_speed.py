"""CAT-RL on Safari Car, this tree against a baseline tree: CPU time of one run, same results.

    .venv/bin/python benchmarks/catrl_speed.py --base /tmp/catrl-base/src [--episodes 10000]
        [--rounds 3] [--record RECORD.json.gz] [--out benchmarks/results-catrl-speed.json]

The baseline is another checkout's ``src`` (e.g. ``git worktree add --detach /tmp/catrl-base
<commit>``). Each round runs the configuration of a committed paper-budget record (default:
Safari Car CAT-RL, standard base, p_seed 0.5, seed 0; its episodes cut to ``--episodes``) once
with each tree, alternating which goes first, each in a fresh process with that tree's ``src``
first on ``sys.path``. Timed: the process CPU time (``time.process_time``) of
``symseed.agents.run.run``, training and evaluation (imports and the seed set excluded: the seed
set is computed before the clock starts in both trees, the cache being warm from the first
run). Every run also hashes its results (summary less wall time, evaluation rows, visit counts,
training log): the two trees must give the same hash, else the script exits 1.

Writes JSON (every time, machine, contention) and the table as Markdown next to it.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import benchlib  # noqa: E402

RECORDS = ROOT / "docs" / "results" / "paper-budget" / "records"
DEFAULT_RECORD = RECORDS / "symseed-SafariCar-v0__cat-rl__standard__p0.5__s0.json.gz"

#: the worker, run with one tree's src first on the path: config file in, JSON line out
WORKER = r"""
import hashlib, json, sys, time
from pathlib import Path
from symseed.agents.config import RunConfig
from symseed.agents.run import run
config = RunConfig.from_yaml(Path(sys.argv[1]).read_text())
t0 = time.process_time()
result = run(config)
cpu = time.process_time() - t0
summary = {k: v for k, v in result.summary.items() if k != "wall_seconds"}
blob = json.dumps([summary, result.eval, result.visits, result.train], sort_keys=True)
print(json.dumps({"cpu": cpu, "wall": result.summary["wall_seconds"],
                  "steps": summary["env_steps"],
                  "digest": hashlib.sha256(blob.encode()).hexdigest()}))
"""


def run_once(src: Path, config: Path) -> dict[str, Any]:
    env = dict(os.environ, PYTHONPATH=str(src), OMP_NUM_THREADS="1")
    done = subprocess.run([sys.executable, "-c", WORKER, str(config)], env=env,
                          capture_output=True, text=True)
    if done.returncode != 0:
        sys.stderr.write(done.stderr)
        raise SystemExit(f"catrl_speed: the worker failed on {src} (exit {done.returncode})")
    out: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return out


def tree_commit(src: Path) -> str | None:
    """The commit checked out in the tree of ``src`` (None if it is not a git checkout)."""
    done = subprocess.run(["git", "-C", str(src.parent), "rev-parse", "HEAD"],
                          capture_output=True, text=True)
    return done.stdout.strip() or None if done.returncode == 0 else None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", type=Path, required=True, help="the baseline tree's src folder")
    ap.add_argument("--new", type=Path, default=ROOT / "src", help="the tree measured (this one)")
    ap.add_argument("--record", type=Path, default=DEFAULT_RECORD)
    ap.add_argument("--episodes", type=int, default=10_000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", type=Path, default=HERE / "results-catrl-speed.json")
    a = ap.parse_args()
    for what in (a.base, a.new):
        if not (what / "symseed" / "agents" / "catrl.py").is_file():
            print(f"catrl_speed: {str(what)!r} is not a symseed src folder", file=sys.stderr)
            return 2
    record = json.loads(gzip.decompress(a.record.read_bytes()))
    config = dict(record["config"], episodes=a.episodes)
    import yaml

    rows: dict[str, list[dict[str, Any]]] = {"base": [], "new": []}
    trees = {"base": a.base.resolve(), "new": a.new.resolve()}
    cont = benchlib.Contention()
    with tempfile.TemporaryDirectory(prefix="catrl-speed-") as tmp:
        path = Path(tmp) / "config.yaml"
        path.write_text(yaml.safe_dump(config, sort_keys=True))
        run_once(trees["new"], path)  # warm the seed-set cache and the file cache, untimed
        with cont.section("catrl"):
            for r in range(a.rounds):
                order = ("base", "new") if r % 2 == 0 else ("new", "base")
                for name in order:
                    row = run_once(trees[name], path)
                    rows[name].append(row)
                    benchlib.log(f"round {r + 1}/{a.rounds} {name}: {row['cpu']:.2f} s CPU")
    digests = {row["digest"] for rs in rows.values() for row in rs}
    base_cpu = statistics.median(row["cpu"] for row in rows["base"])
    new_cpu = statistics.median(row["cpu"] for row in rows["new"])
    result = {
        "command": " ".join(["benchmarks/catrl_speed.py"] + sys.argv[1:]),
        "record": record["run_id"], "episodes": a.episodes, "rounds": a.rounds,
        "base": str(trees["base"]), "new": str(trees["new"]),
        "base_commit": tree_commit(trees["base"]),
        "git": benchlib.git_info(), "machine": benchlib.machine_info(),
        "contention": cont.sections, "runs": rows,
        "median_cpu": {"base": base_cpu, "new": new_cpu}, "speedup": base_cpu / new_cpu,
        "identical": len(digests) == 1, "digests": sorted(digests),
    }
    a.out.write_text(json.dumps(result, indent=1) + "\n")
    a.out.with_suffix(".md").write_text(markdown(result))
    print(markdown(result))
    return 0 if result["identical"] else 1


def markdown(r: dict[str, Any]) -> str:
    steps = r["runs"]["new"][0]["steps"]
    lines = [
        f"# CAT-RL speed, {r['record']} cut to {r['episodes']:,} episodes", "",
        f"`{r['command']}` (at `{(r['git'].get('commit') or '?')[:7]}`); baseline tree "
        f"`{r['base']}` (commit `{(r.get('base_commit') or '?')[:7]}`). CPU seconds of `run()` per run, {r['rounds']} rounds alternating the "
        f"order, each run a fresh process; {steps:,} environment steps per run.", "",
        "| tree | CPU s per run (each round) | median |",
        "|---|---|---|",
    ]
    for name in ("base", "new"):
        times = ", ".join(f"{row['cpu']:.2f}" for row in r["runs"][name])
        lines.append(f"| {name} | {times} | {r['median_cpu'][name]:.2f} |")
    cores = r["contention"].get("catrl", {}).get("other_load_cores")
    lines += [
        "",
        f"* Speed-up (median base / median new): **{r['speedup']:.2f}x**.",
        "* Results: " + ("identical in every run (one SHA-256 over summary, evaluations, visits "
                         "and training log: `" + r["digests"][0][:16] + "`)."
                         if r["identical"] else f"DIFFERENT: {len(r['digests'])} digests."),
        f"* Other processes kept {cores:.1f} cores busy on average while it ran (CPU time is "
        "disturbed less than wall time, but not undisturbed)." if cores is not None else
        "* Contention: not measured.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
