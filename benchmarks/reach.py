"""The README's rows for environments analysed as they are (issue 10): slippery Office World,
Gymnasium's toy-text environments and the third-party-style examples.

    .venv/bin/python benchmarks/reach.py [--out benchmarks/results-reach.json]

Runs each ``symseed partition --env ...`` row (in this process, one after another, from the
repository's root), prints the Markdown rows (partitions, infeasible branches, unknown,
``stats.seconds``) and writes them with the package versions to JSON. Timings depend on the load
of the machine: compare them only within one run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ROWS = [
    "symseed/OfficeWorld1-v0 --env-kwarg slip=0.2",
    "symseed/OfficeWorld2-v0 --env-kwarg slip=0.2",
    "symseed/OfficeWorld3-v0 --env-kwarg slip=0.2",
    "FrozenLake-v1 --state-attr s",
    "CliffWalking-v1 --state-attr s",
    "CliffWalkingSlippery-v1 --state-attr s",
    "Taxi-v4 --state-attr s",
    "examples.third_party_envs:TupleGrid-v0 --state-attr agent_pos",
    "examples.third_party_envs:ArrayGrid-v0 --state-attr _agent_location,_target_location",
    "examples.third_party_envs:TableGrid-v0 --state-attr s",
    "examples.third_party_envs:Puck-v0 --state-attr pos,vel",
]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results-reach.json"))
    args = ap.parse_args()
    os.chdir(ROOT)
    from importlib.metadata import version

    from symseed.cli import main as cli

    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for row in ROWS:
            out = Path(tmp) / "row.json"
            t0 = time.monotonic()
            code = cli(["partition", "--env", *row.split(), "--json", str(out), "--quiet"])
            wall = time.monotonic() - t0
            j = json.loads(out.read_text())
            results.append({"row": row, "exit": code, "partitions": len(j["partitions"]),
                            "infeasible": j["infeasible"], "unknown": len(j["unknown"]),
                            "truncated": j["truncated"], "draws": [d["name"] for d in j.get("draws", [])],
                            "seconds": j["stats"]["seconds"], "wall_seconds": round(wall, 3)})
            r = results[-1]
            print(f"| `{row}` | {r['partitions']} | {r['infeasible']} | {r['unknown']} | "
                  f"{r['seconds']:.2f} s | - | - |", flush=True)
    doc = {"results": results, "python": platform.python_version(), "machine": platform.machine(),
           "cpus": os.cpu_count(), "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "versions": {p: version(p) for p in ("symseed", "numpy", "gymnasium", "z3-solver")}}
    Path(args.out).write_text(json.dumps(doc, indent=1) + "\n")
    return 0 if all(r["exit"] == 0 for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
