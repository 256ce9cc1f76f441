"""Recompute a report's comparisons from its results table, independently of symseed's analysis.

    python tools/verify_comparisons.py RESULTS_DIR [COMPARISONS_JSON]

Reads ``DIR/results.parquet`` with pyarrow alone (no symseed import), recomputes every point
estimate of ``DIR/report/comparisons.json`` (or ``DIR/comparisons.json``) from the rows: per
run, the final reward and success of each protocol, the area under the evaluation curves (the
mean over the evaluation points), the mean training reward and success; per cell (env, algo,
base) and ratio, the mean and the interquartile mean over runs, the difference of means against
the cell's 0%, and the probability of improvement over 0% (Mann-Whitney, ties 1/2). Every value
must agree to 1e-9 and every interval must contain its point estimate; the script prints each
mismatch and exits 1 if there is one, else prints how many numbers it checked and exits 0; a
missing or damaged input is one line on stderr, exit 2.
"""

from __future__ import annotations

import json
import math
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

#: comparisons.json metric -> how to compute it per run from the table's rows
RUN_METRICS = ("final_reward_standard", "final_success_standard", "final_reward_paper10",
               "final_success_paper10", "auc_reward_standard", "auc_reward_paper10",
               "auc_success_standard", "auc_success_paper10", "mean_train_reward",
               "train_success")


def per_run(table) -> dict[str, dict]:
    d = table.select(["run_id", "env_id", "algo", "base", "p_seed", "source", "protocol",
                      "metric", "value"]).to_pydict()
    runs: dict[str, dict] = {}
    curves: dict[tuple[str, str, str], list[float]] = defaultdict(list)
    for rid, env, algo, base, p, src, proto, m, v in zip(*d.values()):
        r = runs.setdefault(rid, {"cell": (env, algo, base), "p": float(p), "m": {}})
        if src == "final" and m in ("mean_reward", "success_rate"):
            r["m"][f"final_{'reward' if m == 'mean_reward' else 'success'}_{proto}"] = v
        elif src == "eval" and m in ("mean_reward", "success_rate"):
            curves[(rid, proto, m)].append(v)
        elif src == "summary" and m == "mean_train_reward":
            r["m"]["mean_train_reward"] = v
        elif src == "summary" and m == "train_success_rate":
            r["m"]["train_success"] = v
    for (rid, proto, m), vals in curves.items():
        runs[rid]["m"][f"auc_{'reward' if m == 'mean_reward' else 'success'}_{proto}"] = \
            math.fsum(vals) / len(vals)  # exactly rounded: the order of the rows cannot matter
    return runs


def iqm(x: list[float]) -> float:
    a = sorted(x)
    k = int(0.25 * len(a))  # scipy's trim_mean cuts int(0.25 n) from each end
    mid = a[k:len(a) - k]
    return sum(mid) / len(mid)


def poi(x: list[float], y: list[float]) -> float:
    wins = sum((a > b) + 0.5 * (a == b) for a in x for b in y)
    return wins / (len(x) * len(y))


def check(results: Path, comp_file: Path | None = None) -> tuple[int, list[str]]:
    table = pq.read_table(results / "results.parquet")
    if comp_file is None:
        comp_file = next(f for f in (results / "report" / "comparisons.json",
                                     results / "comparisons.json") if f.is_file())
    comps = json.loads(comp_file.read_text())
    runs = per_run(table)
    groups: dict[tuple, dict[float, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in runs.values():
        groups[r["cell"]][r["p"]].append(r["m"])
    checked, bad = 0, []

    def same(what: str, got: float, want: dict) -> None:
        nonlocal checked
        checked += 1
        v, lo, hi = want["value"], want["low"], want["high"]
        if not math.isclose(got, v, rel_tol=1e-9, abs_tol=1e-9):
            bad.append(f"{what}: table gives {got!r}, comparisons.json {v!r}")
        if lo == lo and hi == hi and not (lo - 1e-9 <= v <= hi + 1e-9):  # NaN: no interval
            bad.append(f"{what}: interval [{lo}, {hi}] does not contain {v}")

    for pair in comps["pairs"]:
        cell = (pair["env_id"], pair["algo"], pair.get("base", "uniform"))
        by_p = groups.get(cell)
        if by_p is None:
            bad.append(f"{cell}: in comparisons.json, not in the table")
            continue
        for m in RUN_METRICS:
            for p_text, est in pair["means"].get(m, {}).items():
                vals = [r[m] for r in by_p[float(p_text)] if m in r]
                if not vals:
                    continue
                same(f"{cell} {m} p={p_text} mean", float(np.mean(vals)), est)
                if m in pair.get("iqms", {}):
                    same(f"{cell} {m} p={p_text} IQM", iqm(vals), pair["iqms"][m][p_text])
                if float(p_text) != 0.0 and 0.0 in by_p:
                    base = [r[m] for r in by_p[0.0] if m in r]
                    same(f"{cell} {m} p={p_text} diff", float(np.mean(vals) - np.mean(base)),
                         pair["diff_vs_0"][m][p_text])
                    same(f"{cell} {m} p={p_text} P(improvement)", poi(vals, base),
                         pair["prob_improvement_vs_0"][m][p_text])
    return checked, bad


def main(argv: list[str]) -> int:
    if len(argv) not in (1, 2):
        print("usage: " + __doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    try:
        checked, bad = check(Path(argv[0]), Path(argv[1]) if len(argv) == 2 else None)
    except StopIteration:
        print(f"verify_comparisons: no report/comparisons.json or comparisons.json in "
              f"{argv[0]!r}", file=sys.stderr)
        return 2
    except (OSError, ValueError, KeyError, TypeError) as e:  # missing or damaged input
        print(f"verify_comparisons: cannot read the inputs in {argv[0]!r} "
              f"({type(e).__name__}: {e})", file=sys.stderr)
        return 2
    for b in bad:
        print(b)
    print(f"{checked} numbers checked, {len(bad)} mismatches")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
