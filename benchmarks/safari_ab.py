"""Safari Car, two source trees in one run: the same-run ratio of a change against a baseline.

    rm -rf /tmp/base && mkdir /tmp/base && git archive BASE_REV | tar -x -C /tmp/base
    .venv/bin/python benchmarks/safari_ab.py /tmp/base/src src [--rounds 12] [-n 10]

Each round runs ``run.py``'s Safari section (``safari_api.py``: N timed runs after a warm-up,
median) once per tree, each in a fresh process with that tree's ``src`` first on the path, the
two in alternating order (so a load that drifts over the run weighs on both alike). Then it
replays the ``intervals.contract`` calls of one partition (the one-box interval contraction,
Safari's hot path), best of 20: a steadier number under load. Prints each round, the medians
over the rounds (of each process's median, and of its fastest run, which a passing load perturbs
least) and the ratios new / base; the partition counts of both must be the same.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

CHILD = """
import contextlib, importlib.util, io, json, sys
sys.path.insert(0, {here!r})
spec = importlib.util.spec_from_file_location("safari_api", {safari!r})
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
import symseed, time
from symseed.solvers import intervals
with contextlib.redirect_stderr(io.StringIO()):
    out, _ = m.bench_safari({n})
calls, contract = [], intervals.contract
def record(lits, box, orders=None, rounds=4):
    calls.append((list(lits), dict(box), rounds))
    return contract(lits, box, orders, rounds)
intervals.contract = record
symseed.partition(m.load_safari(), state=m.SAFARI_STATE, action=m.SAFARI_ACTION)
intervals.contract = contract
orders, best = {{}}, float("inf")
for _ in range(20):
    t = time.perf_counter()
    for lits, box, rounds in calls:
        contract(lits, box, orders, rounds)
    best = min(best, time.perf_counter() - t)
print(json.dumps({{"file": symseed.__file__, "median_s": out["median_s"], "min_s": out["min_s"],
                  "contract_s": best,
                  "contract_calls": len(calls),
                  "partitions": out["partitions_per_run"], "unknown": out["unknown_per_run"]}}))
"""


def once(src: str, n: int) -> dict:
    env = {**os.environ, "PYTHONPATH": src, "OMP_NUM_THREADS": "1"}
    p = subprocess.run([sys.executable, "-c", CHILD.format(here=str(HERE), safari=str(HERE / "safari_api.py"), n=n)],
                       env=env, capture_output=True, text=True, check=True)
    got = json.loads(p.stdout.strip().splitlines()[-1])
    if not got["file"].startswith(str(Path(src).resolve())):
        raise SystemExit(f"safari_ab: {src}: symseed was imported from {got['file']}, not from there")
    return got


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("base", help="the baseline's src folder")
    ap.add_argument("new", help="the change's src folder")
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("-n", type=int, default=10, help="timed runs per process")
    a = ap.parse_args()
    res: dict[str, list[dict]] = {"base": [], "new": []}
    for r in range(a.rounds):
        pairs = [("base", a.base), ("new", a.new)]
        for label, src in (pairs if r % 2 == 0 else pairs[::-1]):
            got = once(src, a.n)
            res[label].append(got)
            print(f"round {r + 1} {label}: {got['median_s'] * 1e3:.1f} ms, contract replay "
                  f"({got['contract_calls']} calls) {got['contract_s'] * 1e3:.2f} ms, partitions "
                  f"{sorted(set(got['partitions']))}, unknown {sorted(set(got['unknown']))}", flush=True)
    mb = statistics.median(g["median_s"] for g in res["base"])
    mn = statistics.median(g["median_s"] for g in res["new"])
    lb = statistics.median(g["min_s"] for g in res["base"])
    ln = statistics.median(g["min_s"] for g in res["new"])
    cb = statistics.median(g["contract_s"] for g in res["base"])
    cn = statistics.median(g["contract_s"] for g in res["new"])
    same = ({(p, u) for g in res["base"] for p, u in zip(g["partitions"], g["unknown"])}
            == {(p, u) for g in res["new"] for p, u in zip(g["partitions"], g["unknown"])})
    print(f"base {mb * 1e3:.1f} ms, new {mn * 1e3:.1f} ms (medians of {a.rounds} rounds of "
          f"{a.n} runs): new / base = {mn / mb:.3f}; fastest runs: base {lb * 1e3:.1f} ms, new "
          f"{ln * 1e3:.1f} ms, new / base = {ln / lb:.3f}; contract replay: base {cb * 1e3:.2f} ms, "
          f"new {cn * 1e3:.2f} ms, new / base = {cn / cb:.3f}; same counts: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
