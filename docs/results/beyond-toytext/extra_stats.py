"""The numbers of notes.md that the report does not print, for every environment of a results
table: final success and reward from the standard start (intervals widened for the strategies
compared, Bonferroni), the paper10 protocol's final success, areas under the success and reward
curves (all evaluation points, and the early ones), run costs. Same statistics as the report
(symseed.experiments.stats: 95% percentile bootstrap over runs, stratified for differences).

    PYTHONPATH=src python docs/results/beyond-toytext/extra_stats.py [RESULTS.parquet] [EARLY] [AXIS]

EARLY (default 1000): the last episode of the early window of the areas. Also used for
docs/results/beyond-mountaincar (its results.parquet, EARLY 600). AXIS: ``episode`` (default)
or ``step``, what EARLY and the windows count (docs/results/beyond-mountaincar-dqn: EARLY 60000,
AXIS step; its runs are evaluated every 10K environment steps).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pyarrow.parquet as pq

from symseed.experiments.stats import diff_ci, mean_ci

path = sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("results.parquet")
early = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
axis = sys.argv[3] if len(sys.argv) > 3 else "episode"
t = pq.read_table(path).to_pandas()
evals = t[t.source == "eval"]
ORDER = ["standard0", "uniform0", "symseed", "fresh", "learning-progress", "k-step",
         "reverse-curriculum"]
#: cells added after the first sweeps (not in their Bonferroni count): 95% intervals
LATER = ["fresh+learning-progress"]


def groups(env, metric, protocol, how, upto=None):
    g = evals[(evals.env_id == env) & (evals.metric == metric) & (evals.protocol == protocol)]
    if upto is not None:
        g = g[g[axis] <= upto]
    out = {}
    for (base, strategy, p), h in g.groupby(["base", "strategy", "p_seed"], observed=True):
        if h.empty:
            continue
        if how == "final":
            v = h.sort_values(axis).groupby("seed").tail(1).sort_values("seed").value
        else:  # the mean over the evaluation points: the area under the curve per episode
            v = h.groupby("seed").value.mean().sort_index()
        out[strategy if p > 0 else f"{base}0"] = v.to_numpy()
    return out


def show(title, d, digits=2, level=0.95, order=ORDER):
    print(f"\n{title}\n")
    print("| strategy | runs | mean | Δ vs uniform 0% | Δ vs standard 0% |\n|---|---:|---|---|---|")
    for k in order:
        if k not in d:
            continue
        v = d[k]
        print(f"| {k} | {len(v)} | {mean_ci(v).fmt(digits)} "
              f"| {diff_ci(v, d['uniform0'], level=level).fmt(digits)}"
              f" | {diff_ci(v, d['standard0'], level=level).fmt(digits)} |")


envs = list(dict.fromkeys(evals.env_id.astype(str)))
for env in envs:
    final = groups(env, "success_rate", "standard", "final")
    m = sum(k in final for k in ORDER[2:])
    first, last = (int(evals[evals.env_id == env][axis].min()),
                   int(evals[evals.env_id == env][axis].max()))
    show(f"{env}: final success, standard protocol, intervals widened for {m} strategies "
         f"(Bonferroni, level {1 - 0.05 / m:.4f})", final, level=1 - 0.05 / m)
    show(f"{env}: final mean reward, standard protocol, intervals widened for {m} strategies",
         groups(env, "mean_reward", "standard", "final"), digits=1, level=1 - 0.05 / m)
    show(f"{env}: final success, paper10 protocol",
         groups(env, "success_rate", "paper10", "final"))
    show(f"{env}: final mean reward, paper10 protocol",
         groups(env, "mean_reward", "paper10", "final"), digits=1)
    show(f"{env}: area under the success curve, standard protocol, {axis}s {first}-{last}",
         groups(env, "success_rate", "standard", "area"))
    show(f"{env}: area under the success curve, standard protocol, {axis}s {first}-{early}",
         groups(env, "success_rate", "standard", "area", early))
    show(f"{env}: mean evaluation reward, standard protocol, {axis}s {first}-{early}",
         groups(env, "mean_reward", "standard", "area", early), digits=1)
    show(f"{env}: area under the success curve, paper10 protocol, {axis}s {first}-{last}",
         groups(env, "success_rate", "paper10", "area"))
    later = [k for k in LATER if k in final]
    for title, metric, protocol, how, upto, digits in (
            ("final success, standard protocol", "success_rate", "standard", "final", None, 2),
            ("final mean reward, standard protocol", "mean_reward", "standard", "final", None, 1),
            ("final success, paper10 protocol", "success_rate", "paper10", "final", None, 2),
            (f"area under the success curve, standard protocol, {axis}s {first}-{last}",
             "success_rate", "standard", "area", None, 2),
            (f"area under the success curve, standard protocol, {axis}s {first}-{early}",
             "success_rate", "standard", "area", early, 2)):
        if later:
            show(f"{env}: {title}, the cells added later (95%, not widened)",
                 groups(env, metric, protocol, how, upto), digits, order=later)

summary = t[t.source == "summary"]
print("\nRun costs (wall seconds of one run, env steps) and what the strategies did\n")
print("| env | cell | wall s, mean | env steps, mean | training success | depth reached "
      "(k-step) | generations (reverse-curriculum) |\n|---|---|---:|---:|---:|---|---|")
for env in envs:
    s = summary[summary.env_id == env]
    for (base, strategy, p), h in s.groupby(["base", "strategy", "p_seed"], observed=True):
        if h.empty:
            continue
        m = h.groupby("metric", observed=True).value.mean()
        by = h.groupby("metric", observed=True).value
        depth = (f"{by.get_group('strategy_depth').min():.0f}-"
                 f"{by.get_group('strategy_depth').max():.0f} of "
                 f"{m['strategy_max_depth']:.0f}" if "strategy_depth" in m else "")
        gens = (f"{by.get_group('strategy_generations').min():.0f}-"
                f"{by.get_group('strategy_generations').max():.0f}"
                if "strategy_generations" in m else "")
        print(f"| {env} | {strategy if p > 0 else base + ' 0%'} | {m['wall_seconds']:.2f} | "
              f"{m['env_steps']:,.0f} | {m['train_success_rate']:.5f} | {depth} | {gens} |")
