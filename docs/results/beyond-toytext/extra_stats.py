"""The numbers of notes.md that the report does not print: the paper10 protocol's final success,
areas under the success curve (all evaluation points, and the first 1,000 episodes), CliffWalking's
early rewards, Bonferroni-widened differences, run costs. Same statistics as the report
(symseed.experiments.stats: 95% percentile bootstrap over runs, stratified for differences).

    PYTHONPATH=src python docs/results/beyond-toytext/extra_stats.py [RESULTS.parquet]
"""

from __future__ import annotations

import sys
from pathlib import Path

import pyarrow.parquet as pq

from symseed.experiments.stats import diff_ci, mean_ci

path = sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("results.parquet")
t = pq.read_table(path).to_pandas()
evals = t[t.source == "eval"]
ORDER = ["standard0", "uniform0", "symseed", "fresh", "learning-progress", "k-step"]


def groups(env, metric, protocol, how, upto=None):
    g = evals[(evals.env_id == env) & (evals.metric == metric) & (evals.protocol == protocol)]
    if upto is not None:
        g = g[g.episode <= upto]
    out = {}
    for (base, strategy, p), h in g.groupby(["base", "strategy", "p_seed"], observed=True):
        if h.empty:
            continue
        if how == "final":
            v = h.sort_values("episode").groupby("seed").tail(1).sort_values("seed").value
        else:  # the mean over the evaluation points: the area under the curve per episode
            v = h.groupby("seed").value.mean().sort_index()
        out[strategy if p > 0 else f"{base}0"] = v.to_numpy()
    return out


def show(title, d, digits=2, level=0.95):
    print(f"\n{title}\n")
    print("| strategy | mean | Δ vs uniform 0% | Δ vs standard 0% |\n|---|---|---|---|")
    for k in ORDER:
        v = d[k]
        print(f"| {k} | {mean_ci(v).fmt(digits)} | {diff_ci(v, d['uniform0'], level=level).fmt(digits)}"
              f" | {diff_ci(v, d['standard0'], level=level).fmt(digits)} |")


lake, cliff = "FrozenLake8x8-v1", "CliffWalking-v1"
show(f"{lake}: final success, standard protocol, intervals widened for 4 strategies "
     "(Bonferroni, level 0.9875)", groups(lake, "success_rate", "standard", "final"),
     level=1 - 0.05 / 4)
show(f"{lake}: final success, paper10 protocol", groups(lake, "success_rate", "paper10", "final"))
show(f"{lake}: area under the success curve, standard protocol, episodes 100-5000",
     groups(lake, "success_rate", "standard", "area"))
show(f"{lake}: area under the success curve, standard protocol, episodes 100-1000",
     groups(lake, "success_rate", "standard", "area", 1000))
show(f"{lake}: area under the success curve, paper10 protocol, episodes 100-5000",
     groups(lake, "success_rate", "paper10", "area"))
show(f"{cliff}: mean evaluation reward, standard protocol, episodes 100-300",
     groups(cliff, "mean_reward", "standard", "area", 300), digits=1)
show(f"{cliff}: mean evaluation reward, standard protocol, episodes 100-5000",
     groups(cliff, "mean_reward", "standard", "area"), digits=1)

summary = t[t.source == "summary"]
print("\nRun costs (wall seconds of one run, env steps)\n")
print("| env | cell | wall s, mean | env steps, mean | training success |\n|---|---|---:|---:|---:|")
for env in (lake, cliff):
    s = summary[summary.env_id == env]
    for (base, strategy, p), h in s.groupby(["base", "strategy", "p_seed"], observed=True):
        if h.empty:
            continue
        m = h.groupby("metric", observed=True).value.mean()
        print(f"| {env} | {strategy if p > 0 else base + ' 0%'} | {m['wall_seconds']:.2f} | "
              f"{m['env_steps']:,.0f} | {m['train_success_rate']:.5f} |")
