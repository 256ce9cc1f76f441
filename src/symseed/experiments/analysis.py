"""From the results table to per-run metrics, per-pair comparisons and per-claim verdicts.

Per run (final = the last evaluation point of a protocol):
  ``final_reward_<protocol>``, ``final_success_<protocol>`` (protocol ``standard``: the env's own
  ``reset()``; ``paper10``: the paper's ten fixed uniform states), ``auc_reward_<protocol>`` and
  ``auc_success_<protocol>`` (the mean over all evaluation points: a normalised area under the
  learning curve, i.e. speed of convergence), ``train_success`` (share of training episodes that
  succeeded, the paper's Fig. 8 count; biased towards seeded starts, which may begin near the
  goal), ``mean_train_reward``, ``max_train_reward``, ``visits_*`` (Table I).

``to_first_success_<protocol>`` and ``to_90_success_<protocol>``: the training episodes (steps
for a step budget) at the first evaluation point whose success rate is above 0 / at least 0.9;
a run that never gets there counts one evaluation interval past its budget (censored: lower is
better, and a run that never succeeds is never better than one that does).

Every comparison is made within one *cell* (env, algo, base): the mixtures of a base against
that base's 0%.

The *best mixture* of a pair is the ratio strictly between 0 and 1 with the highest mean of
(final_reward_standard + final_reward_paper10) / 2 over its runs. Because it is picked from
several, the verdicts use Bonferroni-adjusted intervals (level 1 - 0.05 / number of candidates)
so that choosing the best does not manufacture a significant difference.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from symseed.experiments.stats import (
    INCONCLUSIVE,
    NOT_SUPPORTED,
    SUPPORTED,
    Estimate,
    diff_ci,
    iqm_ci,
    mean_ci,
    prob_improvement,
    verdict_greater,
)

PROTOCOLS = ("standard", "paper10")
#: (env_id, algo, base): the runs compared with each other
Pair = tuple[str, str, str]
#: metrics where lower is better
LOWER_IS_BETTER = tuple(f"to_{k}_success_{p}" for k in ("first", "90") for p in PROTOCOLS)


@dataclass
class RunMetrics:
    run_id: str
    env_id: str
    algo: str
    p_seed: float
    seed: int
    base: str = "uniform"
    values: dict[str, float] = field(default_factory=dict)
    strategy: str = "symseed"

    @property
    def cell_base(self) -> str:
        """The base column of its cell: the base, or ``<base>-<strategy>`` for a strategy other
        than the paper's (that cell compares against the base's 0%)."""
        return self.base if self.strategy in ("symseed", self.base) else \
            f"{self.base}-{self.strategy}"


#: the runs of every pair by mixing ratio (:func:`cells`)
Cells = Mapping[Pair, Mapping[float, list[RunMetrics]]]


def _rows(table: pa.Table, mask: pa.ChunkedArray, columns: Iterable[str]
          ) -> dict[str, list[Any]]:
    # the columns first: filtering the whole table would copy every column's matching rows
    rows: dict[str, list[Any]] = table.select(list(columns)).filter(mask).to_pydict()
    return rows


def per_run(table: pa.Table) -> dict[str, RunMetrics]:
    """The metrics of every run (keyed by run id) from the tidy table."""
    runs: dict[str, RunMetrics] = {}
    meta = _rows(table, pc.equal(table["source"], "summary"),
                 ["run_id", "env_id", "algo", "p_seed", "seed", "base", "strategy", "metric",
                  "value"])
    for rid, env, algo, p, s, b, strat, m, v in zip(*meta.values(), strict=True):
        r = runs.setdefault(rid, RunMetrics(rid, env, algo, float(p), int(s), str(b),
                                            strategy=str(strat)))
        r.values[m] = float(v)
    for k, m in (("train_success", "train_success_rate"), ("mean_train_reward",
                                                          "mean_train_reward"),
                 ("max_train_reward", "max_train_reward")):
        for r in runs.values():
            if m in r.values:
                r.values[k] = r.values[m]
    fin = _rows(table, pc.equal(table["source"], "final"),
                ["run_id", "env_id", "algo", "p_seed", "seed", "base", "strategy", "protocol",
                 "metric", "value"])
    for rid, env, algo, p, s, b, strat, proto, m, v in zip(*fin.values(), strict=True):
        r = runs.setdefault(rid, RunMetrics(rid, env, algo, float(p), int(s), str(b),
                                            strategy=str(strat)))
        if m == "mean_reward":
            r.values[f"final_reward_{proto}"] = float(v)
        elif m == "success_rate":
            r.values[f"final_success_{proto}"] = float(v)
    ev = _rows(table, pc.equal(table["source"], "eval"),
               ["run_id", "protocol", "metric", "episode", "step", "value", "budget_steps",
                "budget_episodes"])
    acc: dict[tuple[str, str, str], list[tuple[int, float]]] = defaultdict(list)
    budget: dict[str, tuple[str, int]] = {}
    for rid, proto, m, ep, st, v, bs, be in zip(*ev.values(), strict=True):
        if m in ("mean_reward", "success_rate"):
            x = st if bs is not None else ep
            acc[(rid, proto, m)].append((int(x or 0), float(v)))
            budget[rid] = ("step", int(bs)) if bs is not None else ("episode", int(be or 0))
    for (rid, proto, m), pts in acc.items():
        if rid not in runs:
            continue
        pts.sort()
        vals = [v for _, v in pts]
        key = "auc_reward" if m == "mean_reward" else "auc_success"
        # fsum: exactly rounded, so the same points give the same area in any order
        runs[rid].values[f"{key}_{proto}"] = math.fsum(vals) / len(vals)
        if m == "success_rate":
            xs = [x for x, _ in pts]
            for name, reached in (("first", lambda v: v > 0), ("90", lambda v: v >= 0.9)):
                runs[rid].values[f"to_{name}_success_{proto}"] = time_to(
                    xs, vals, reached, budget[rid][1])
    return runs


def time_to(xs: list[int], values: list[float], reached: Callable[[float], bool],
            budget: int) -> float:
    """The first x whose value is ``reached``; one evaluation interval past ``budget`` (and past
    the last point) if none is."""
    for x, v in zip(xs, values, strict=True):
        if reached(v):
            return float(x)
    interval = (xs[-1] - xs[-2]) if len(xs) > 1 else max(xs[-1], 1)
    return float(max(budget, xs[-1]) + interval)


def cells(runs: Mapping[str, RunMetrics]) -> dict[Pair, dict[float, list[RunMetrics]]]:
    """Runs grouped by (env, algo, base) then mixing ratio, each group sorted by seed. A
    strategy other than the paper's has its own cell, ``(env, algo, <base>-<strategy>)``, which
    holds the base's 0% runs as well (its reference)."""
    out: dict[Pair, dict[float, list[RunMetrics]]] = defaultdict(lambda: defaultdict(list))
    for r in runs.values():
        out[(r.env_id, r.algo, r.cell_base)][r.p_seed].append(r)
    by_base = {r.base for r in runs.values()}
    for (env, algo, cell), by_p in list(out.items()):
        if cell not in by_base:
            base = cell.split("-", 1)[0]
            reference = out.get((env, algo, base), {}).get(0.0)
            if reference and 0.0 not in by_p:
                by_p[0.0] = list(reference)
    for by_p in out.values():
        for lst in by_p.values():
            lst.sort(key=lambda r: r.seed)
    return {k: dict(sorted(v.items())) for k, v in sorted(out.items())}


def values(group: Iterable[RunMetrics], metric: str) -> np.ndarray:
    return np.array([r.values.get(metric, np.nan) for r in group], dtype=float)


def selection_score(group: Iterable[RunMetrics]) -> float:
    g = list(group)
    s = [np.nanmean([r.values.get(f"final_reward_{p}", np.nan) for p in PROTOCOLS]) for r in g]
    return float(np.nanmean(s)) if s else float("-inf")


def best_mixture(by_p: Mapping[float, list[RunMetrics]]) -> float | None:
    mixes = [p for p in by_p if 0.0 < p < 1.0]
    if not mixes:
        return None
    return max(mixes, key=lambda p: (selection_score(by_p[p]), -p))


def ranked_ratios(by_p: Mapping[float, list[RunMetrics]]) -> list[float]:
    """Mixtures from best to worst by the selection score."""
    mixes = [p for p in by_p if 0.0 < p < 1.0]
    return sorted(mixes, key=lambda p: (-selection_score(by_p[p]), p))


@dataclass
class Comparison:
    """One (env, algo, base) cell: the base alone (0%), the best mixture and 100%, on every
    metric."""

    env_id: str
    algo: str
    base: str
    ratios: list[float]
    runs_per_ratio: dict[float, int]
    best: float | None
    #: metric -> ratio -> mean with 95% interval
    means: dict[str, dict[float, Estimate]]
    #: metric -> ratio -> interquartile mean with 95% interval
    iqms: dict[str, dict[float, Estimate]]
    #: metric -> ratio -> difference from 0% (95%) / probability of improvement over 0%
    diffs: dict[str, dict[float, Estimate]]
    poi: dict[str, dict[float, Estimate]]
    #: metric -> (best mixture - 0%) at the Bonferroni-adjusted level, and its verdict
    adjusted: dict[str, Estimate]
    verdicts: dict[str, str]


COMPARE_METRICS = (
    "final_reward_standard", "final_success_standard", "final_reward_paper10",
    "final_success_paper10", "auc_reward_standard", "auc_success_standard",
    "auc_reward_paper10", "auc_success_paper10", *LOWER_IS_BETTER, "train_success",
    "mean_train_reward", "visits_distinct",
)


def verdict(metric: str, d: Estimate) -> str:
    """The verdict on 'better than 0%' for a difference (mixture - 0%) of ``metric``."""
    if metric in LOWER_IS_BETTER:
        return verdict_greater(Estimate(-d.value, -d.high, -d.low, d.level, d.n))
    return verdict_greater(d)


def compare(pair: Pair, by_p: Mapping[float, list[RunMetrics]]) -> Comparison:
    ratios = sorted(by_p)
    best = best_mixture(by_p)
    means: dict[str, dict[float, Estimate]] = defaultdict(dict)
    iqms: dict[str, dict[float, Estimate]] = defaultdict(dict)
    diffs: dict[str, dict[float, Estimate]] = defaultdict(dict)
    poi: dict[str, dict[float, Estimate]] = defaultdict(dict)
    adjusted: dict[str, Estimate] = {}
    verdicts: dict[str, str] = {}
    base = by_p.get(0.0)
    n_mix = sum(1 for p in ratios if 0 < p < 1)
    level = 1 - 0.05 / max(n_mix, 1)
    for m in COMPARE_METRICS:
        for p in ratios:
            means[m][p] = mean_ci(values(by_p[p], m))
            iqms[m][p] = iqm_ci(values(by_p[p], m))
            if base is not None and p != 0.0:
                diffs[m][p] = diff_ci(values(by_p[p], m), values(base, m))
                x, y = values(by_p[p], m), values(base, m)
                poi[m][p] = prob_improvement(-x, -y) if m in LOWER_IS_BETTER else \
                    prob_improvement(x, y)
        if base is not None and best is not None:
            adjusted[m] = diff_ci(values(by_p[best], m), values(base, m), level=level)
            verdicts[m] = verdict(m, adjusted[m])
    return Comparison(pair[0], pair[1], pair[2], ratios, {p: len(by_p[p]) for p in ratios},
                      best, dict(means), dict(iqms), dict(diffs), dict(poi), adjusted, verdicts)


def compare_all(table: pa.Table) -> list[Comparison]:
    return [compare(pair, by_p) for pair, by_p in cells(per_run(table)).items()]


# -- claims ----------------------------------------------------------------------------------

@dataclass
class Claim:
    key: str
    text: str
    verdict: str
    evidence: list[str]


def _combine_all(verdicts: list[str]) -> str:
    """A claim about every case: supported if every case is, not supported if any case is not."""
    if not verdicts:
        return INCONCLUSIVE
    if all(v == SUPPORTED for v in verdicts):
        return SUPPORTED
    if any(v == NOT_SUPPORTED for v in verdicts):
        return NOT_SUPPORTED
    return INCONCLUSIVE


def _nothing_to_compare(by_p: Mapping[float, list[RunMetrics]], candidates: list[float]
                        ) -> str:
    """Why a comparison with 0% has no estimate (for the evidence), else ``""``."""
    if 0.0 not in by_p:
        return " (no 0% runs in these results)"
    if not candidates:
        return " (no mixture of this claim in these results)"
    return ""


def _any_ratio_beats(by_p: Mapping[float, list[RunMetrics]], metric: str,
                     candidates: list[float]) -> tuple[str, float | None, Estimate | None]:
    """Does some candidate ratio beat 0% on ``metric``? Bonferroni over the candidates."""
    base = by_p.get(0.0)
    if base is None or not candidates:
        return INCONCLUSIVE, None, None
    level = 1 - 0.05 / len(candidates)
    ests = {p: diff_ci(values(by_p[p], metric), values(base, metric), level=level)
            for p in candidates}
    vs = {p: verdict_greater(e) for p, e in ests.items()}
    if any(v == SUPPORTED for v in vs.values()):
        p = max((p for p in vs if vs[p] == SUPPORTED), key=lambda q: ests[q].low)
        return SUPPORTED, p, ests[p]
    p = max(ests, key=lambda q: ests[q].value)
    if all(v == NOT_SUPPORTED for v in vs.values()):
        return NOT_SUPPORTED, p, ests[p]
    return INCONCLUSIVE, p, ests[p]


BASE_TEXT = {"uniform": "non-seeded episodes start uniformly over the state bounds (the "
             "paper's baseline)",
             "standard": "non-seeded episodes start from the environment's own reset()"}


def base_text(cell_base: str) -> str:
    """What a cell's base column means, in words: a base (:data:`BASE_TEXT`), or
    ``<base>-<strategy>`` (:attr:`RunMetrics.cell_base`), compared against that base's 0%."""
    if cell_base in BASE_TEXT:
        return BASE_TEXT[cell_base]
    base, _, strategy = cell_base.partition("-")
    if base not in BASE_TEXT or not strategy:
        return cell_base
    return (f"the seeded episodes drawn by strategy `{strategy}`, the others from base `{base}` "
            f"({BASE_TEXT[base]}); against base `{base}` at 0%")


def claims(table: pa.Table) -> list[Claim]:
    """The paper's claims, judged within each base (key suffix ``_<base>``)."""
    groups = cells(per_run(table))
    out: list[Claim] = []
    for base in sorted({k[2] for k in groups}):
        sub = {k: v for k, v in groups.items() if k[2] == base}
        for c in _claims_within(sub):
            out.append(Claim(f"{c.key}_{base}", f"{c.text} [base {base}: "
                             f"{base_text(base)}]", c.verdict, c.evidence))
    return out


def _claims_within(groups: Cells) -> list[Claim]:
    return [_claim_table1(groups),
            *(_claim_fig6(groups, proto) for proto in PROTOCOLS),
            *(_claim_fig8(groups, proto) for proto in PROTOCOLS),
            _claim_fig9_10(groups)]


def _claim_table1(groups: Cells) -> Claim:
    """RQ1, Table I: CAT-RL on Safari Car at 100% (and every other ratio, for the record)."""
    safari = [pair for pair in groups if pair[0].endswith("SafariCar-v0")]
    pair = next((p for p in safari if p[1] == "cat-rl"), None)
    ev: list[str] = []
    if pair is None or 0.0 not in groups[pair] or 1.0 not in groups[pair]:
        v1 = INCONCLUSIVE
        ev.append("no CAT-RL run on Safari Car at both 0% and 100% in these results")
    else:
        by_p = groups[pair]
        fewer = diff_ci(values(by_p[1.0], "visits_distinct"), values(by_p[0.0], "visits_distinct"))
        higher = diff_ci(values(by_p[1.0], "mean_train_reward"),
                         values(by_p[0.0], "mean_train_reward"))
        higher_eval = diff_ci(values(by_p[1.0], "final_reward_paper10"),
                              values(by_p[0.0], "final_reward_paper10"))
        part1 = verdict_greater(Estimate(-fewer.value, -fewer.high, -fewer.low))
        part2 = verdict_greater(higher)
        v1 = _combine_all([part1, part2])
        ev.append(f"distinct visited states, 100% - 0%: {fewer.fmt(0)} ({part1} that SymSeed "
                  "visits fewer)")
        ev.append(f"mean training reward, 100% - 0%: {higher.fmt(1)} ({part2} that it is higher;"
                  " training reward favours seeded starts)")
        ev.append(f"final evaluation reward on the paper's 10 states, 100% - 0%: "
                  f"{higher_eval.fmt(1)}")
    return Claim("rq1_table1", "RQ1 (Table I): with SymSeed, CAT-RL on Safari Car visits "
                 "fewer new states than its base alone (0%) yet reaches a higher reward", v1, ev)


def _best_ratios(groups: Cells, metric: str, candidate: Callable[[float], bool], digits: int
                 ) -> tuple[list[str], list[str]]:
    """For every cell: whether a ratio of ``candidate`` beats 0% on ``metric``, and the line of
    evidence (the best ratio's estimate, to ``digits``, or why nothing was compared)."""
    vs, ev = [], []
    for pair, by_p in groups.items():
        cands = [p for p in by_p if candidate(p)]
        v, p, e = _any_ratio_beats(by_p, metric, cands)
        vs.append(v)
        ev.append(f"{pair[0]} / {pair[1]}: {v}"
                  + (f" (best {p:.0%}: {e.fmt(digits)} at {e.level:.1%})" if e
                     else _nothing_to_compare(by_p, cands)))
    return vs, ev


def _claim_fig6(groups: Cells, proto: str) -> Claim:
    """RQ1, Fig. 6: a mixture beats 0% for every algorithm (final evaluation reward)."""
    vs, ev = _best_ratios(groups, f"final_reward_{proto}", lambda p: 0 < p < 1, 1)
    return Claim(f"rq1_fig6_{proto}", "RQ1 (Fig. 6): a mixture of SymSeed and base "
                 f"starts beats 0% on every environment x algorithm (final evaluation "
                 f"reward, {proto} protocol)", _combine_all(vs), ev)


def _claim_fig8(groups: Cells, proto: str) -> Claim:
    """RQ2, Fig. 8: every algorithm reaches the global optimum more often with SymSeed."""
    vs, ev = _best_ratios(groups, f"final_success_{proto}", lambda p: p > 0, 2)
    return Claim(f"rq2_fig8_{proto}", "RQ2 (Fig. 8): every algorithm reaches the global "
                 "optimum (success) more often with SymSeed than with 0% (final "
                 f"evaluation success rate, {proto} protocol)", _combine_all(vs), ev)


def _claim_fig9_10(groups: Cells) -> Claim:
    """RQ3, Fig. 9-10: CAT-RL converges faster on Office World 2 and 3 (area under the
    curve)."""
    vs, ev = [], []
    for name in ("OfficeWorld2-v0", "OfficeWorld3-v0"):
        pair = next((p for p in groups if p[0].endswith(name) and p[1] == "cat-rl"), None)
        if pair is None:
            vs.append(INCONCLUSIVE)
            ev.append(f"{name}: no CAT-RL runs in these results")
            continue
        by_p = groups[pair]
        for metric in ("auc_success_paper10", "auc_reward_paper10"):
            cands = [q for q in by_p if q > 0]
            v, p, e = _any_ratio_beats(by_p, metric, cands)
            if metric == "auc_success_paper10":
                vs.append(v)
            ev.append(f"{name} / cat-rl, {metric}: {v}"
                      + (f" (best {p:.0%}: {e.fmt(3 if 'success' in metric else 1)} at "
                         f"{e.level:.1%})" if e else _nothing_to_compare(by_p, cands)))
    return Claim("rq3_fig9_10", "RQ3 (Fig. 9-10): CAT-RL with SymSeed converges faster than "
                 "with 0% on Office World 2 and 3 (area under the evaluation success curve, "
                 "paper protocol)", _combine_all(vs), ev)


def _cell_mask(table: pa.Table, source: str, env_id: str, algo: str, base: str
               ) -> pa.ChunkedArray:
    """The rows of one cell (:func:`cells`): its base's 0% and its strategy's mixtures."""
    plain, _, strategy = base.partition("-")
    strategy = strategy or "symseed"
    in_cell = pc.or_(pc.equal(table["strategy"], strategy), pc.equal(table["strategy"], plain))
    return pc.and_(pc.and_(pc.equal(table["source"], source), pc.equal(table["env_id"], env_id)),
                   pc.and_(pc.and_(pc.equal(table["algo"], algo), pc.equal(table["base"], plain)),
                           in_cell))


def eval_curves(table: pa.Table, env_id: str, algo: str, protocol: str, metric: str,
                base: str = "uniform") -> dict[float, tuple[np.ndarray, np.ndarray, str]]:
    """ratio -> (x, values (runs, points), x unit) of one evaluation metric over training."""
    mask = pc.and_(_cell_mask(table, "eval", env_id, algo, base),
                   pc.and_(pc.equal(table["protocol"], protocol),
                           pc.equal(table["metric"], metric)))
    d = _rows(table, mask, ["run_id", "p_seed", "episode", "step", "value", "budget_steps"])
    by: dict[float, dict[str, list[tuple[int, float]]]] = defaultdict(lambda: defaultdict(list))
    unit = "step" if any(b is not None for b in d["budget_steps"]) else "episode"
    for rid, p, ep, st, v, _ in zip(*d.values(), strict=True):
        x = st if unit == "step" else ep
        by[float(p)][rid].append((int(x if x is not None else 0), float(v)))
    out = {}
    for p, runs in sorted(by.items()):
        series = [sorted(pts) for pts in runs.values()]
        n = min(len(s) for s in series)
        x = np.array([pt[0] for pt in series[0][:n]])
        vals = np.array([[pt[1] for pt in s[:n]] for s in series])
        out[p] = (x, vals, unit)
    return out


def train_curves(table: pa.Table, env_id: str, algo: str, metric: str, base: str = "uniform"
                 ) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """ratio -> (episode, values (runs, blocks)) of a training metric per block of episodes
    between two evaluation points (``train_block`` rows: ``success_rate``, ``mean_reward``,
    ``mean_length``, ``seed_share``)."""
    mask = pc.and_(_cell_mask(table, "train_block", env_id, algo, base),
                   pc.equal(table["metric"], metric))
    d = _rows(table, mask, ["run_id", "p_seed", "episode", "value"])
    by: dict[float, dict[str, list[tuple[int, float]]]] = defaultdict(lambda: defaultdict(list))
    for rid, p, ep, v in zip(*d.values(), strict=True):
        by[float(p)][rid].append((int(ep), float(v)))
    out = {}
    for p, runs in sorted(by.items()):
        series = [sorted(pts) for pts in runs.values()]
        n = min(len(s) for s in series)
        if n == 0:
            continue
        x = np.array([pt[0] for pt in series[0][:n]])
        out[p] = (x, np.array([[pt[1] for pt in s[:n]] for s in series]))
    return out


@dataclass(frozen=True)
class StrategyRow:
    """One strategy at one ratio on one (env, algo), against both bases' 0% (issue 19)."""

    env_id: str
    algo: str
    cell: str  # the cell's base column (``standard``, ``standard-fresh``, ...)
    p_seed: float
    n: int
    metrics: Mapping[str, Estimate]
    #: metric -> (difference to the same base's 0%, to the uniform base's 0%), each with its
    #: interval (None without that reference)
    against: Mapping[str, tuple[Estimate | None, Estimate | None]]


#: the metrics of the strategy table (lower is better for the ``to_*`` ones)
STRATEGY_METRICS = ("final_success_standard", "final_reward_standard", "auc_success_standard",
                    "to_first_success_standard")


def strategy_rows(groups: Cells) -> list[StrategyRow]:
    """Every cell's ratios on the (env, algo) pairs that have a strategy other than the
    paper's, each against its base's 0% and against the uniform base's 0% (the references
    themselves first). Empty when no pair has one."""
    pairs = sorted({(e, a) for (e, a, cell) in groups if "-" in cell})
    out: list[StrategyRow] = []
    for env, algo in pairs:
        uniform0 = groups.get((env, algo, "uniform"), {}).get(0.0)
        keys = sorted((k for k in groups if k[:2] == (env, algo)),
                      key=lambda k: ("-" in k[2], k[2]))
        for key in keys:
            by_p = groups[key]
            base0 = by_p.get(0.0)
            for p in sorted(by_p):
                if p == 0.0 and "-" in key[2]:
                    continue  # the base's own row shows it
                runs = by_p[p]
                metrics = {m: mean_ci(values(runs, m)) for m in STRATEGY_METRICS}
                against = {}
                for m in STRATEGY_METRICS:
                    x = values(runs, m)
                    d_base = diff_ci(x, values(base0, m)) if base0 and p > 0 else None
                    d_unif = (diff_ci(x, values(uniform0, m))
                              if uniform0 and not (key[2] == "uniform" and p == 0) else None)
                    against[m] = (d_base, d_unif)
                out.append(StrategyRow(env, algo, key[2], p, len(runs), metrics, against))
    return out
