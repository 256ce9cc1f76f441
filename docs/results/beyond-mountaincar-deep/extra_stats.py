"""The comparisons of README's bullet that the folder's reports do not print: the deep k-step
cells (both schedules) against the uniform base at 0% and against beyond-mountaincar's cells (the
paper's seeds and the k <= 5 k-step curriculum at 50%, the same budget and evaluation), final
success and reward on both protocols, unwidened 95% intervals (symseed.experiments.stats).

    PYTHONPATH=src python docs/results/beyond-mountaincar-deep/extra_stats.py
"""

from __future__ import annotations

import glob
import gzip
import json

from symseed.experiments.stats import diff_ci, mean_ci

HERE = "docs/results/beyond-mountaincar-deep/"
MC = "docs/results/beyond-mountaincar/records/"
CELLS = {
    "deep k-step, expand": HERE + "records/*k-step*",
    "deep k-step, fixed": HERE + "fixed/records/*k-step*",
    "paper's seeds 50% (beyond-mountaincar)": MC + "*standard__p0.5*",
    "k<=5 k-step 50% (beyond-mountaincar)": MC + "*k-step*",
    "standard 0%": HERE + "records/*standard__p0.0*",
}
UNIFORM = HERE + "records/*uniform__p0.0*"


def final(pattern: str, protocol: str, metric: str) -> list[float]:
    out = []
    for f in sorted(glob.glob(pattern)):
        rows = [e for e in json.load(gzip.open(f))["eval"] if e["protocol"] == protocol]
        last = max(e["episode"] for e in rows)
        out.append(next(e[metric] for e in rows if e["episode"] == last))
    assert len(out) == 10, (pattern, len(out))
    return out


def main() -> None:
    for protocol in ("standard", "paper10"):
        for metric in ("success_rate", "mean_reward"):
            u = final(UNIFORM, protocol, metric)
            print(f"## {protocol} {metric}: uniform 0% {mean_ci(u).fmt(2)}")
            for name, pattern in CELLS.items():
                x = final(pattern, protocol, metric)
                print(f"  {name}: {mean_ci(x).fmt(2)}; vs uniform 0% {diff_ci(x, u).fmt(2)}")
            fixed = final(CELLS["deep k-step, fixed"], protocol, metric)
            for ref in ("paper's seeds 50% (beyond-mountaincar)", "k<=5 k-step 50% (beyond-mountaincar)"):
                print(f"  deep k-step, fixed vs {ref}: "
                      f"{diff_ci(fixed, final(CELLS[ref], protocol, metric)).fmt(2)}")


if __name__ == "__main__":
    main()
