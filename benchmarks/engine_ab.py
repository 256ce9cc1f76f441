"""A/B of the engine on the envs a refactor must not slow: ``partition_env`` in a fresh process
per run, an old source tree against a new one, alternating, median CPU time of each::

    git archive REV src | tar -x -C /tmp/old
    python benchmarks/engine_ab.py /tmp/old/src src [--rounds 4] [ENV_ID ...]

Prints a markdown table (CPU seconds old/new, the ratio, the partition counts, which must agree).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

ENVS = ("symseed/SafariCar-v0", "symseed/BrakingCar-v0", "symseed/OfficeWorld2-v0", "FrozenLake8x8-v1")
RUN = r'''
import sys, time
from symseed.partitioning import partition_env
t = time.process_time()
r = partition_env(sys.argv[1], **({"state_attr": "s"} if "Lake" in sys.argv[1] else {}))
print(time.process_time() - t, len(r.partitions))
'''


def cpu_and_count(src: str, env_id: str) -> tuple[float, int]:
    out = subprocess.run([sys.executable, "-c", RUN, env_id], env={"PYTHONPATH": src, "PATH": "/usr/bin"},
                         capture_output=True, text=True, check=False)
    if out.returncode:
        sys.exit(f"engine_ab: {env_id} with {src}: {out.stderr.strip().splitlines()[-1]}")
    seconds, count = out.stdout.split()[-2:]
    return float(seconds), int(count)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("envs", nargs="*", default=list(ENVS))
    ap.add_argument("--rounds", type=int, default=4)
    args = ap.parse_args()
    print("| env | old CPU s | new CPU s | new/old | partitions |\n|---|---:|---:|---:|---:|")
    for env_id in args.envs:
        runs: dict[str, list[float]] = {"old": [], "new": []}
        counts = set()
        for _ in range(args.rounds):
            for side in ("old", "new"):
                s, n = cpu_and_count(getattr(args, side), env_id)
                runs[side].append(s)
                counts.add(n)
        if len(counts) != 1:
            sys.exit(f"engine_ab: {env_id}: the partition counts differ: {sorted(counts)}")
        old, new = statistics.median(runs["old"]), statistics.median(runs["new"])
        print(f"| {env_id} | {old:.3f} | {new:.3f} | {new / old:.2f} | {counts.pop()} |")


if __name__ == "__main__":
    main()
