"""The numbers of the README's Office World paragraphs that the report does not print: from the
standard start, every cell's final success and reward and its area under the success curve
against the standard start alone and the uniform base, with the intervals widened for all the
strategies at 50% (Bonferroni over the 8 of this sweep, level 1 - 0.05 / 8); and the two
curricula (k-step, reverse-curriculum) against the paper's seeds and fresh states (95%, not
widened); and what each cell's runs cost and what the curricula did (depths k-step opened,
generations the reverse curriculum made). Same statistics as the report
(symseed.experiments.stats: percentile bootstrap over runs); the report's strategies.md has the
unwidened intervals.

    PYTHONPATH=src python docs/results/beyond-officeworld/widened.py [RESULTS.parquet]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from symseed.experiments.stats import diff_ci, mean_ci

path = sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("results.parquet")
t = pq.read_table(path).to_pandas()
evals = t[(t.source == "eval") & (t.protocol == "standard")]
METRICS = (("final success", "success_rate", "final", 2),
           ("final reward", "mean_reward", "final", 1),
           ("area under the success curve", "success_rate", "area", 2))


def cells(env: str, metric: str, how: str) -> dict[str, np.ndarray]:
    """Per cell (a strategy at 50%, or `BASE 0%`), one value per run, by seed."""
    g = evals[(evals.env_id == env) & (evals.metric == metric)]
    out = {}
    for (base, strategy, p), h in g.groupby(["base", "strategy", "p_seed"], observed=True):
        if h.empty:
            continue
        if how == "final":
            v = h.sort_values("episode").groupby("seed").tail(1).sort_values("seed").value
        else:  # the mean over the evaluation points: the area under the curve per episode
            v = h.groupby("seed").value.mean().sort_index()
        out[strategy if p > 0 else f"{base} 0%"] = v.to_numpy()
    return out


for env in dict.fromkeys(evals.env_id.astype(str)):
    for title, metric, how, digits in METRICS:
        d = cells(env, metric, how)
        m = sum(not k.endswith(" 0%") for k in d)
        level = 1 - 0.05 / m
        print(f"\n{env}: {title}, standard protocol; Δ widened for {m} strategies "
              f"(level {level:.5f})\n")
        print("| cell | runs | mean | Δ vs standard 0% | Δ vs uniform 0% |\n|---|---:|---|---|---|")
        for k, v in sorted(d.items(), key=lambda kv: (not kv[0].endswith(" 0%"), kv[0])):
            print(f"| {k} | {len(v)} | {mean_ci(v).fmt(digits)} "
                  f"| {diff_ci(v, d['standard 0%'], level=level).fmt(digits)} "
                  f"| {diff_ci(v, d['uniform 0%'], level=level).fmt(digits)} |")
    print(f"\n{env}: the curricula against the paper's seeds and fresh states (95%)\n")
    print("| cell | Δ final success vs symseed | vs fresh | Δ area vs symseed | vs fresh |\n"
          "|---|---|---|---|---|")
    final, area = cells(env, "success_rate", "final"), cells(env, "success_rate", "area")
    for k in ("k-step", "reverse-curriculum"):
        print(f"| {k} | " + " | ".join(diff_ci(d[k], d[ref]).fmt(2) for d in (final, area)
                                       for ref in ("symseed", "fresh")) + " |")

summary = t[t.source == "summary"]
print("\nRuns: wall seconds and environment steps (means), depths opened (k-step), generations "
      "(reverse-curriculum)\n")
print("| env | cell | wall s | env steps | depths | generations |\n|---|---|---:|---:|---|---|")
for env in dict.fromkeys(summary.env_id.astype(str)):
    s = summary[summary.env_id == env]
    for (base, strategy, p), h in s.groupby(["base", "strategy", "p_seed"], observed=True):
        if h.empty:
            continue
        by = h.groupby("metric", observed=True).value
        m = by.mean()
        span = {k: f"{by.get_group(k).min():.0f}-{by.get_group(k).max():.0f}"
                for k in ("strategy_depth", "strategy_generations") if k in m}
        depths = f"{span['strategy_depth']} of {m['strategy_max_depth']:.0f}" if span.get(
            "strategy_depth") else ""
        print(f"| {env} | {strategy if p > 0 else base + ' 0%'} | {m['wall_seconds']:.1f} | "
              f"{m['env_steps']:,.0f} | {depths} | {span.get('strategy_generations', '')} |")
