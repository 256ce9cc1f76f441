"""``symseed report``: figures like the paper's, Table I, comparisons with intervals, verdicts.

Writes into OUT (default ``RESULTS_DIR/report``)::

    report.md            everything below, with the exact command, commit and wall time
    summary.md           the per-pair table (0% vs best mixture), every column
    summary-compact.md   the same, compact (the README's table)
    comparisons.json     every estimate as plain data
    visits_table.md      the paper's Table I (Safari Car: visited states, visit frequencies,
                         reward) with intervals
    eval_reward_<protocol>.png       evaluation reward over training (the paper's Fig. 6)
    visits_<env>_<algo>_<base>.png   visited-state heatmaps per ratio (Fig. 7)
    success_by_ratio.png             final and training success per pair and ratio (Fig. 8)
    success_over_training.png        evaluation success over training
    officeworld_eval_reward.png      Office World evaluation reward over training (Fig. 9)
    officeworld_train_success.png    Office World training success over training (Fig. 10)

Regenerate with ``symseed report RESULTS_DIR --out DIR``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import shutil
import stat
import tempfile
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from symseed.errors import UsageError
from symseed.experiments import analysis as an
from symseed.experiments.stats import Estimate, curve_band, mean_ci, verdict_greater
from symseed.io import atomic_write, check_replaceable

PAPER_TABLE1 = {  # mixing -> (states, max freq, mean freq, std, mean rew, max rew); paper, Table I
    0.0: (159028, 35662, 5.64, 127.03, 724.32, 6923.4),
    0.1: (176573, 29131, 10.82, 112.74, 10570.62, 10785.5),
    0.2: (194564, 20766, 11.15, 80.69, 3321.27, 10454.0),
    0.3: (153059, 27072, 12.84, 249.43, 2095.24, 3798.7),
    0.4: (178155, 14351, 11.93, 87.79, 2699.39, 4279.4),
    0.5: (177352, 21108, 10.82, 117.84, 5472.33, 6786.0),
    0.6: (149587, 21543, 4.99, 118.35, 2975.95, 7685.4),
    0.7: (109722, 47648, 11.7, 307.09, 5393.39, 5685.9),
    0.8: (160338, 40829, 11.72, 264.9, 6294.42, 8073.2),
    0.9: (138977, 45349, 11.74, 329.14, 7135.45, 9260.9),
    1.0: (145279, 40533, 9.31, 267.8, 9811.23, 10377.0),
}


def _cell_title(c: an.Comparison) -> str:
    return f"{_short(c.env_id)} / {c.algo} / {c.base}"


def _pct(p: float) -> str:
    return f"{p * 100:.0f}%"


def _short(env_id: str) -> str:
    return env_id.split("/")[-1]


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
    atomic_write(path, buf.getvalue())


_COLORS = {0.0: "tab:cyan", 1.0: "tab:red"}
_MIX_COLORS = ["tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:olive", "tab:pink"]


def _color(p: float, rank: int) -> str:
    return _COLORS.get(p, _MIX_COLORS[rank % len(_MIX_COLORS)])


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, n)
    return math.ceil(n / cols), cols


# -- figures ---------------------------------------------------------------------------------

def plot_eval_reward(table: pa.Table, comps: list[an.Comparison], groups: Mapping[an.Pair, Any],
                     protocol: str, out: Path) -> Path | None:
    """Evaluation reward over training, mean with a 95% band: 0%, 100%, the two best mixtures."""
    if not comps:
        return None
    plt = _plt()
    rows, cols = _grid(len(comps))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax, c in zip(axes.flat, comps, strict=False):
        curves = an.eval_curves(table, c.env_id, c.algo, protocol, "mean_reward", c.base)
        ranked = an.ranked_ratios(groups[(c.env_id, c.algo, c.base)])
        show = [p for p in (0.0, 1.0, *ranked[:2]) if p in curves]
        unit = "episode"
        for p in sorted(show):
            x, vals, unit = curves[p]
            m, lo, hi = curve_band(vals)
            col = _color(p, ranked.index(p) if p in ranked else 0)
            ax.plot(x, m, color=col, label=f"{_pct(p)} (n={vals.shape[0]})", lw=1.5, marker="o",
                    ms=3)
            ax.fill_between(x, lo, hi, color=col, alpha=0.2, lw=0)
        ax.set_title(_cell_title(c), fontsize=9)
        ax.set_xlabel(f"training {unit}s", fontsize=8)
        ax.set_ylabel("evaluation reward", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(comps):]:
        ax.axis("off")
    fig.suptitle(f"Evaluation reward over training ({protocol} protocol), mean and 95% "
                 "bootstrap band over runs", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    path = out / f"eval_reward_{protocol}.png"
    _save(fig, path)
    return path


def success_over_training(table: pa.Table, comps: list[an.Comparison],
                          groups: Mapping[an.Pair, Any], out: Path) -> Path | None:
    """Evaluation success over training on both protocols (the paper's Fig. 8 as curves): 0%,
    100% and the best mixture of each cell, mean with a 95% band."""
    if not comps:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(comps), 2, figsize=(9, 2.6 * len(comps)), squeeze=False)
    for row, c in zip(axes, comps, strict=True):
        ranked = an.ranked_ratios(groups[(c.env_id, c.algo, c.base)])
        for ax, protocol in zip(row, an.PROTOCOLS, strict=True):
            curves = an.eval_curves(table, c.env_id, c.algo, protocol, "success_rate", c.base)
            unit = "episode"
            for p in sorted(q for q in (0.0, 1.0, *ranked[:1]) if q in curves):
                x, vals, unit = curves[p]
                m, lo, hi = curve_band(vals)
                col = _color(p, 0)
                ax.plot(x, m, color=col, label=f"{_pct(p)} (n={vals.shape[0]})", lw=1.3)
                ax.fill_between(x, lo, hi, color=col, alpha=0.2, lw=0)
            ax.set_ylim(-0.02, 1.02)
            ax.set_title(f"{_cell_title(c)}: {protocol}", fontsize=8)
            ax.set_xlabel(f"training {unit}s", fontsize=7)
            ax.set_ylabel("eval success", fontsize=7)
            ax.tick_params(labelsize=6)
            ax.legend(fontsize=6)
    fig.suptitle("Evaluation success over training (mean, 95% bootstrap band over runs)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.99))
    path = out / "success_over_training.png"
    _save(fig, path)
    return path


def plot_visits(results_dir: Path, env_id: str, algo: str, base: str, out: Path,
                records: str | Path | None = None) -> Path | None:
    """Visited-state heatmaps per mixing ratio (summed over runs, the records' coarse grid),
    log colour scale."""
    from symseed.experiments.runner import load_records

    grids: dict[float, np.ndarray] = {}
    meta: dict[str, Any] = {}
    for spec, rec in load_records(results_dir, records):
        if spec.env_id != env_id or spec.algo != algo or spec.base != base:
            continue
        g = (rec.get("visits") or {}).get("coarse")
        if not g:
            continue
        meta = g
        arr = grids.setdefault(spec.p_seed, np.zeros(tuple(g["bins"])))
        arr += np.asarray(g["counts"], dtype=float).reshape(tuple(g["bins"]))
    if not grids:
        return None
    plt = _plt()
    from matplotlib.colors import LogNorm

    ratios = sorted(grids)
    rows, cols = _grid(len(ratios))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    vmax = max(float(a.max()) for a in grids.values())
    names, low, high = meta["names"], meta["low"], meta["high"]
    im = None
    for ax, p in zip(axes.flat, ratios, strict=False):
        a = grids[p]
        im = ax.imshow(np.where(a > 0, a, np.nan).T, origin="lower", aspect="auto",
                       extent=(low[0], high[0], low[1], high[1]),
                       norm=LogNorm(vmin=1, vmax=max(vmax, 1)), cmap="viridis")
        ax.set_title(f"{_pct(p)}: {int((a > 0).sum())} of {a.size} blocks", fontsize=8)
        ax.set_xlabel(names[0], fontsize=7)
        ax.set_ylabel(names[1], fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(ratios):]:
        ax.axis("off")
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="visits (all runs)")
    fig.suptitle(f"Visited states, {_short(env_id)} / {algo} (base {base}), per mixing ratio",
                 fontsize=10, y=1.02)
    path = out / f"visits_{_short(env_id)}_{algo}_{base}.png"
    _save(fig, path)
    return path


def plot_success_by_ratio(comps: list[an.Comparison], out: Path) -> Path | None:
    """Success rate per pair and ratio: final evaluation (standard, paper10) and training."""
    if not comps:
        return None
    plt = _plt()
    metrics = (("final_success_standard", "final eval success, standard starts"),
               ("final_success_paper10", "final eval success, paper's 10 states"),
               ("train_success", "success over training episodes (paper's Fig. 8 count)"))
    fig, axes = plt.subplots(len(metrics), 1, figsize=(min(26, max(8, 0.75 * len(comps))), 11),
                             squeeze=False)
    all_p = sorted({p for c in comps for p in c.ratios})
    width = 0.8 / max(len(all_p), 1)
    cmap = plt.get_cmap("coolwarm")
    for ax, (m, title) in zip(axes[:, 0], metrics, strict=True):
        for j, p in enumerate(all_p):
            xs, ys, lo, hi = [], [], [], []
            for i, c in enumerate(comps):
                e = c.means.get(m, {}).get(p)
                if e is None or not np.isfinite(e.value):
                    continue
                xs.append(i + (j - (len(all_p) - 1) / 2) * width)
                ys.append(e.value)
                lo.append(e.value - e.low)
                hi.append(e.high - e.value)
            ax.bar(xs, ys, width=width, yerr=[lo, hi], capsize=2, label=_pct(p),
                   color=cmap(p), edgecolor="k", lw=0.3)
        ax.set_xticks(range(len(comps)))
        ax.set_xticklabels([_cell_title(c) for c in comps], fontsize=7,
                           rotation=60, ha="right")
        ax.set_ylim(0, 1.05)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("success rate", fontsize=8)
    axes[0, 0].legend(fontsize=7, ncol=len(all_p), loc="upper right")
    fig.suptitle("Success rate (mean and 95% bootstrap interval over runs)", fontsize=10)
    fig.tight_layout()
    path = out / "success_by_ratio.png"
    _save(fig, path)
    return path


def _office(comps: list[an.Comparison]) -> list[an.Comparison]:
    return [c for c in comps if "OfficeWorld" in c.env_id]


def plot_officeworld_eval_reward(table: pa.Table, comps: list[an.Comparison], out: Path) -> Path | None:
    """Office World: evaluation reward on the paper's 10 states over training, every ratio."""
    ow = _office(comps)
    if not ow:
        return None
    plt = _plt()
    rows, cols = _grid(len(ow))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    cmap = plt.get_cmap("coolwarm")
    for ax, c in zip(axes.flat, ow, strict=False):
        unit = "episode"
        for p, (x, vals, unit) in an.eval_curves(  # noqa: B007 (unit: the x label, below)
                table, c.env_id, c.algo, "paper10", "mean_reward", c.base).items():
            m, lo, hi = curve_band(vals)
            ax.plot(x, m, color=cmap(p), label=_pct(p), lw=1.3, marker="o", ms=2)
            ax.fill_between(x, lo, hi, color=cmap(p), alpha=0.15, lw=0)
        ax.set_title(_cell_title(c), fontsize=9)
        ax.set_xlabel(f"training {unit}s", fontsize=8)
        ax.set_ylabel("eval reward (paper's 10 states)", fontsize=8)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(ow):]:
        ax.axis("off")
    fig.suptitle("Office World: evaluation reward over training (mean, 95% band)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    path = out / "officeworld_eval_reward.png"
    _save(fig, path)
    return path


def plot_officeworld_train_success(table: pa.Table, comps: list[an.Comparison], out: Path) -> Path | None:
    """Office World: training success rate per block of episodes, every ratio."""
    ow = _office(comps)
    if not ow:
        return None
    plt = _plt()
    rows, cols = _grid(len(ow))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    cmap = plt.get_cmap("coolwarm")
    for ax, c in zip(axes.flat, ow, strict=False):
        curves = an.train_curves(table, c.env_id, c.algo, "success_rate", c.base)
        for p, (x, vals) in curves.items():
            m, lo, hi = curve_band(vals)
            ax.plot(x, m, color=cmap(p), label=_pct(p), lw=1.3)
            ax.fill_between(x, lo, hi, color=cmap(p), alpha=0.15, lw=0)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(_cell_title(c), fontsize=9)
        ax.set_xlabel("training episodes (blocks between evaluation points)", fontsize=8)
        ax.set_ylabel("training success rate", fontsize=8)
        if curves:
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(ow):]:
        ax.axis("off")
    fig.suptitle("Office World: success rate over training episodes (mean, 95% band)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    path = out / "officeworld_train_success.png"
    _save(fig, path)
    return path


# -- tables ----------------------------------------------------------------------------------

def visits_table(groups: Mapping[an.Pair, Mapping[float, list[an.RunMetrics]]]) -> str | None:
    """Table I (the paper's base, uniform starts; the standard base if there is none)."""
    order = sorted(groups, key=lambda p: (p[2] != "uniform", p[1] != "cat-rl"))
    pair = next((p for p in order if p[0].endswith("SafariCar-v0")
                 and p[1] in ("cat-rl", "q-learning")), None)
    if pair is None:
        return None
    by_p = groups[pair]
    cols = (("visits_distinct", 0), ("visits_max_freq", 0), ("visits_mean_freq", 2),
            ("visits_std_freq", 2), ("mean_train_reward", 1), ("max_train_reward", 1))
    lines = [f"Table I, our runs: Safari Car / {pair[1]}, base {pair[2]} (mean [95% bootstrap "
             "interval] over "
             "runs; states = distinct cells of the visit grid)", "",
             "| mixing | runs | states | max freq. | mean freq. | std. | mean rew. | max rew. |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for p, runs in by_p.items():
        cells = [mean_ci(an.values(runs, m)).fmt(d) for m, d in cols]
        lines.append(f"| {_pct(p)} | {len(runs)} | " + " | ".join(cells) + " |")
    lines += ["", "The paper's Table I (CAT-RL, 100K episodes, 10 runs, its own Java model and "
              "state counting; no intervals):", "",
              "| mixing | states | max freq. | mean freq. | std. | mean rew. | max rew. |",
              "|---|---:|---:|---:|---:|---:|---:|"]
    for p, row in PAPER_TABLE1.items():
        lines.append(f"| {_pct(p)} | " + " | ".join(f"{v:g}" for v in row) + " |")
    return "\n".join(lines) + "\n"


def strategies_table(rows: list[an.StrategyRow]) -> str:
    """Each strategy and ratio against its base's 0% and the uniform base's 0%: final success
    and reward from the standard start and the area under the success curve (how fast), with
    95% intervals, and the verdict of 'beats uniform 0%' on final success ('' when there are no
    strategies)."""
    if not rows:
        return ""
    lines = [
        "Standard protocol (the environment's own start). Δ = this row − the reference, "
        "[95% interval]; *beats uniform* = the whole interval of Δ success vs uniform 0% above 0.",
        "",
        "| env / algo | strategy (cell) | ratio | runs | success | reward | AUC success "
        "| Δ success vs its base 0% | Δ reward vs its base 0% | Δ AUC success vs its base 0% "
        "| Δ success vs uniform 0% | Δ reward vs uniform 0% | beats uniform 0% (success) |",
        "|---|---|---:|---:|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        sb, su = r.against["final_success_standard"]
        rb, ru = r.against["final_reward_standard"]
        ab, _ = r.against["auc_success_standard"]
        lines.append(
            f"| {r.env_id.removeprefix('symseed/')} / {r.algo} | {r.cell} | {_pct(r.p_seed)} "
            f"| {r.n} | {r.metrics['final_success_standard'].fmt(2)} "
            f"| {r.metrics['final_reward_standard'].fmt(1)} "
            f"| {r.metrics['auc_success_standard'].fmt(2)} | {_fmt_est(sb, 2)} "
            f"| {_fmt_est(rb, 1)} | {_fmt_est(ab, 2)} | {_fmt_est(su, 2)} | {_fmt_est(ru, 1)} "
            f"| {'' if su is None else verdict_greater(su)} |")
    return "\n".join(lines) + "\n"


def _fmt_est(e: Estimate | None, digits: int) -> str:
    return "n/a" if e is None else e.fmt(digits)


def summary_table(comps: list[an.Comparison]) -> str:
    """The README table: 0% vs the best mixture (and 100%), success and reward, intervals."""
    lines = [
        "| env / algo / base | runs | best mix | success std: 0% | success std: best | reward std: 0% "
        "| reward std: best | Δ reward std (best−0%) | success 10: 0% | success 10: best "
        "| reward 10: 0% | reward 10: best | Δ reward 10 | P(best>0%) std | verdict std / 10 "
        "(adjusted Δ interval) |",
        "|---|---:|---:|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in comps:
        b = c.best
        if b is None or 0.0 not in c.ratios:
            continue
        m = c.means
        n = min(c.runs_per_ratio.values())
        row = [_cell_title(c), str(n), _pct(b),
               _fmt_est(m["final_success_standard"][0.0], 2),
               _fmt_est(m["final_success_standard"][b], 2),
               _fmt_est(m["final_reward_standard"][0.0], 1),
               _fmt_est(m["final_reward_standard"][b], 1),
               _fmt_est(c.diffs["final_reward_standard"].get(b), 1),
               _fmt_est(m["final_success_paper10"][0.0], 2),
               _fmt_est(m["final_success_paper10"][b], 2),
               _fmt_est(m["final_reward_paper10"][0.0], 1),
               _fmt_est(m["final_reward_paper10"][b], 1),
               _fmt_est(c.diffs["final_reward_paper10"].get(b), 1),
               _fmt_est(c.poi["final_reward_standard"].get(b), 2),
               f"{c.verdicts.get('final_reward_standard', 'n/a')} "
               f"({_fmt_est(c.adjusted.get('final_reward_standard'), 1)}) / "
               f"{c.verdicts.get('final_reward_paper10', 'n/a')} "
               f"({_fmt_est(c.adjusted.get('final_reward_paper10'), 1)})"]
        lines.append("| " + " | ".join(row) + " |")
    if len(lines) == 2:  # no row: a header over nothing would read as a table left empty
        return ("No environment x algorithm has both 0% and a mixture (0 < p) in these results: "
                "nothing to compare.\n")
    return "\n".join(lines) + "\n"


def _verdict(c: an.Comparison, metric: str) -> str:
    v = c.verdicts.get(metric, "n/a")
    e = c.adjusted.get(metric)
    if v == "not supported" and e is not None and e.low == e.high == 0.0:
        return "not supported (identical)"
    return v


def compact_table(comps: list[an.Comparison]) -> str:
    """The README's table: success and reward at 0% and at the best mixture, both protocols."""
    lines = [
        "| env / algo / base | best mix | success, 10 states: 0% → best | reward, 10 states: 0% → best "
        "| Δ reward, 10 states | verdict, 10 states | success, standard: 0% → best "
        "| Δ reward, standard | verdict, standard |",
        "|---|---:|---|---|---|---|---|---|---|"]
    for c in comps:
        b = c.best
        if b is None or 0.0 not in c.ratios:
            continue
        m = c.means
        lines.append("| " + " | ".join([
            _cell_title(c), _pct(b),
            f"{_fmt_est(m['final_success_paper10'][0.0], 2)} → "
            f"{_fmt_est(m['final_success_paper10'][b], 2)}",
            f"{_fmt_est(m['final_reward_paper10'][0.0], 0)} → "
            f"{_fmt_est(m['final_reward_paper10'][b], 0)}",
            _fmt_est(c.diffs['final_reward_paper10'].get(b), 0),
            _verdict(c, "final_reward_paper10"),
            f"{_fmt_est(m['final_success_standard'][0.0], 2)} → "
            f"{_fmt_est(m['final_success_standard'][b], 2)}",
            _fmt_est(c.diffs['final_reward_standard'].get(b), 0),
            _verdict(c, "final_reward_standard")]) + " |")
    return "\n".join(lines) + "\n"


def headline_table(comps: list[an.Comparison]) -> str:
    """The README's headline, one table per base: per (env, algo), the best mixture against
    that base's 0% on the final reward of both protocols (the Bonferroni-adjusted difference and
    its verdict), the success rates on the standard starts, and 100% against 0%."""
    out: list[str] = []
    for b in sorted({c.base for c in comps}, key=lambda b: (b != "standard", b)):
        out += [f"Base `{b}`: {an.BASE_TEXT.get(b, b)}.", "",
                "| env / algo | runs x ratios | best mix | Δ reward, standard starts | "
                "Δ reward, 10 states | success, standard: 0% → best | 100% − 0%, standard |",
                "|---|---:|---:|---|---|---|---|"]
        for c in sorted((c for c in comps if c.base == b), key=lambda c: (c.env_id, c.algo)):
            if c.best is None or 0.0 not in c.ratios:
                continue
            m = c.means["final_success_standard"]
            out.append("| " + " | ".join([
                f"{_short(c.env_id)} / {c.algo}",
                f"{min(c.runs_per_ratio.values())} x {len(c.ratios)}", _pct(c.best),
                f"{_fmt_est(c.adjusted.get('final_reward_standard'), 1)} "
                f"**{_verdict(c, 'final_reward_standard')}**",
                f"{_fmt_est(c.adjusted.get('final_reward_paper10'), 1)} "
                f"**{_verdict(c, 'final_reward_paper10')}**",
                f"{_fmt_est(m[0.0], 2)} → {_fmt_est(m[c.best], 2)}",
                _fmt_est(c.diffs.get("final_reward_standard", {}).get(1.0), 1)]) + " |")
        out.append("")
    return "\n".join(out)


def full_table(c: an.Comparison) -> str:
    metrics = (("final_reward_standard", 1), ("final_success_standard", 2),
               ("final_reward_paper10", 1), ("final_success_paper10", 2),
               ("auc_reward_standard", 1), ("auc_reward_paper10", 1),
               ("to_first_success_standard", 0), ("to_90_success_standard", 0),
               ("train_success", 2), ("visits_distinct", 0))
    head = "| ratio | runs | " + " | ".join(m for m, _ in metrics) + \
        " | IQM final_reward_standard | P(> 0%) final_reward_standard |"
    lines = [head, "|" + "---|" * (len(metrics) + 4)]
    for p in c.ratios:
        cells = []
        for m, d in metrics:
            e = c.means.get(m, {}).get(p)
            s = _fmt_est(e, d)
            dd = c.diffs.get(m, {}).get(p)
            if dd is not None and np.isfinite(dd.value):
                s += f"<br>Δ {dd.fmt(d)}"
            cells.append(s)
        cells.append(_fmt_est(c.iqms.get("final_reward_standard", {}).get(p), 1))
        cells.append(_fmt_est(c.poi.get("final_reward_standard", {}).get(p), 2))
        mark = " (best mix)" if p == c.best else ""
        lines.append(f"| {_pct(p)}{mark} | {c.runs_per_ratio[p]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# -- the report ------------------------------------------------------------------------------

def _comparison_json(c: an.Comparison) -> dict[str, Any]:
    def per(d: Mapping[str, Mapping[float, Estimate]]) -> dict[str, Any]:
        return {m: {str(p): e.to_dict() for p, e in v.items()} for m, v in d.items()}

    return {"env_id": c.env_id, "algo": c.algo, "base": c.base, "ratios": c.ratios,
            "runs_per_ratio": {str(p): n for p, n in c.runs_per_ratio.items()},
            "best_mixture": c.best, "means": per(c.means), "iqms": per(c.iqms),
            "diff_vs_0": per(c.diffs),
            "prob_improvement_vs_0": per(c.poi),
            "best_vs_0_adjusted": {m: e.to_dict() for m, e in c.adjusted.items()},
            "verdicts_best_vs_0": c.verdicts}


def commits_of_runs(results_dir: Path, records: str | Path | None) -> Counter[str | None]:
    """How many of the sweep's finished runs each symseed commit ran (their records' commit;
    None: not recorded, e.g. outside a git checkout)."""
    from symseed.experiments.runner import load_records

    return Counter(data.get("commit") for _spec, data in load_records(results_dir, records))


def provenance_lines(commits: Counter[str | None]) -> list[str]:
    """The report's lines on the commits the runs come from: one line when they share one,
    a warning listing every commit with its count when they do not."""
    def name(c: str | None) -> str:
        return f"`{c}`" if c else "an unrecorded commit"

    total = sum(commits.values())
    if len(commits) <= 1:
        c = next(iter(commits), None)
        dirty = " (with uncommitted changes)" if c and c.endswith("+dirty") else ""
        return [f"- all {total} runs were made at commit {name(c)}{dirty}"]
    listed = "; ".join(f"{n} at {name(c)}" for c, n in
                       sorted(commits.items(), key=lambda kv: (-kv[1], str(kv[0]))))
    return [f"- **the runs come from {len(commits)} different commits**: {listed}. Results "
            "made by different code may differ for that reason alone: compare with care, or "
            "re-run the runs of the older commits (delete their records and run folders, then "
            "run the sweep again)"]


def write_report(results_dir: str | Path, out: str | Path | None = None,
                 command: str | None = None, records: str | Path | None = None
                 ) -> dict[str, Path]:
    """Write the report of the sweep in RESULTS_DIR into OUT; return the files written.

    The results table is rebuilt first from the runs' records (``records``, default
    ``RESULTS_DIR/records``), so the report always covers exactly the finished runs."""
    from symseed.experiments.results import read_table
    from symseed.experiments.runner import load_sweep, results_table, sweep_records, write_table

    rd = Path(results_dir)
    sweep = load_sweep(rd)
    records = sweep_records(rd, records)
    built = results_table(rd, records)
    if built.num_rows == 0:  # refused before anything is written
        raise UsageError(f"{str(rd)!r}: no finished runs to report on")
    table = read_table(write_table(rd, records, built))
    od = Path(out) if out is not None else rd / "report"
    od.mkdir(parents=True, exist_ok=True)
    # every file is made in a folder of its own inside OUT, then moved into place together:
    # a failure (a full disk) leaves the earlier report whole, never half old and half new
    stage = Path(tempfile.mkdtemp(dir=od, prefix=".report-", suffix=".tmp"))
    try:
        staged = _write_report(rd, stage, sweep, table, records, command)
        return publish(staged, od)
    except UsageError as e:  # named as the file it would have replaced, not the staged one
        raise UsageError(str(e).replace(os.path.join(str(stage), ""), os.path.join(str(od), ""))
                         + "; the earlier report, if any, is unchanged") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def publish(staged: Mapping[str, Path], od: Path) -> dict[str, Path]:
    """Move the files made in a staging folder into ``od`` (a replaced file keeps its mode),
    after checking that none of their destinations is a link, folder or FIFO."""
    for f in staged.values():
        check_replaceable(od / f.name, "report file")
    files = {}
    for key, f in staged.items():
        dest = od / f.name
        with contextlib.suppress(FileNotFoundError):
            os.chmod(f, stat.S_IMODE(os.stat(dest).st_mode))
        os.replace(f, dest)
        files[key] = dest
    return files


def _write_report(rd: Path, od: Path, sweep: Any, table: pa.Table, records: str | Path | None,
                  command: str | None) -> dict[str, Path]:
    runs = an.per_run(table)
    groups = an.cells(runs)
    comps = [an.compare(pair, by_p) for pair, by_p in groups.items()]
    claims = an.claims(table)
    files = write_figures(table, comps, groups, rd, od, records)
    files.update(write_tables(sweep.name, comps, groups, claims, od))
    md = [f"# Report: sweep `{sweep.name}`", ""]
    if sweep.description:
        md += [sweep.description, ""]
    md += ["## How these results were made", ""]
    md += provenance_section(rd, records, table, runs, command)
    md += ["", "Per-run settings (RunConfig fields beyond env, algo, ratio and seed) are in "
           "`sweep.yaml` and each run's `config.yaml`; the sweep:", "", "```yaml",
           sweep.to_yaml().rstrip(), "```", ""]
    md += ["## Method", "", *METHOD, ""]
    md += ["## Verdicts on the paper's claims", ""]
    for claim in claims:
        md += [f"### {claim.text}", "", f"**{claim.verdict}**", ""]
        md += [f"- {e}" for e in claim.evidence]
        md.append("")
    md += ["## Per environment x algorithm: 0% vs the best mixture", "",
           "`std` = standard protocol, `10` = the paper's 10 states; mean [95% interval]; "
           "Δ = best mixture − 0% [95% interval]; verdict from the adjusted interval.", "",
           summary_table(comps), ""]
    md += ["## Every ratio, every pair", ""]
    for c in comps:
        md += [f"### {_cell_title(c)}", "", full_table(c), ""]
    if "strategies" in files:
        md += ["## Strategies against both bases (docs/strategies.md)", "",
               files["strategies"].read_text(), ""]
    if "visits_table" in files:
        md += ["## Table I", "", files["visits_table"].read_text(), ""]
    md += ["## Figures", ""]
    md += [f"- {key}: ![{key}]({f.name})" for key, f in files.items() if f.suffix == ".png"]
    md.append("")
    files["report"] = od / "report.md"
    atomic_write(files["report"], "\n".join(md))
    return files


def write_figures(table: pa.Table, comps: list[an.Comparison], groups: Mapping[an.Pair, Any],
                  results_dir: Path, od: Path, records: str | Path | None) -> dict[str, Path]:
    """Every figure the results allow, into ``od``; their paths by name."""
    files: dict[str, Path] = {}
    for proto in an.PROTOCOLS:
        f = plot_eval_reward(table, comps, groups, proto, od)
        if f:
            files[f"eval_reward_{proto}"] = f
    for pair in groups:
        if pair[0].endswith("SafariCar-v0") and pair[1] in ("cat-rl", "q-learning"):
            f = plot_visits(results_dir, pair[0], pair[1], pair[2], od, records)
            if f:
                files[f"visits_{pair[1]}_{pair[2]}"] = f
    for key, f in (("success_over_training", success_over_training(table, comps, groups, od)),
                   ("success_by_ratio", plot_success_by_ratio(comps, od)),
                   ("officeworld_eval_reward", plot_officeworld_eval_reward(table, comps, od)),
                   ("officeworld_train_success",
                    plot_officeworld_train_success(table, comps, od))):
        if f:
            files[key] = f
    return files


def write_tables(sweep_name: str, comps: list[an.Comparison],
                 groups: Mapping[an.Pair, Mapping[float, list[an.RunMetrics]]],
                 claims: list[an.Claim], od: Path) -> dict[str, Path]:
    """The Markdown tables and comparisons.json, into ``od``; their paths by name."""
    files = {"summary": od / "summary.md", "headline": od / "headline.md",
             "summary_compact": od / "summary-compact.md"}
    atomic_write(files["summary"], summary_table(comps))
    atomic_write(files["headline"], headline_table(comps))
    atomic_write(files["summary_compact"], compact_table(comps))
    st = strategies_table(an.strategy_rows(groups))
    if st:
        files["strategies"] = od / "strategies.md"
        atomic_write(files["strategies"], st)
    t1 = visits_table(groups)
    if t1:
        files["visits_table"] = od / "visits_table.md"
        atomic_write(files["visits_table"], t1)
    files["comparisons"] = od / "comparisons.json"
    atomic_write(files["comparisons"], json.dumps(
        {"schema": "symseed.report/1", "sweep": sweep_name,
         "pairs": [_comparison_json(c) for c in comps],
         "claims": [{"key": k.key, "text": k.text, "verdict": k.verdict, "evidence": k.evidence}
                    for k in claims]}, indent=1, allow_nan=True) + "\n")
    return files


def provenance_section(results_dir: Path, records: str | Path | None, table: pa.Table,
                       runs: Mapping[Any, an.RunMetrics], command: str | None) -> list[str]:
    """How the results were made: each session's command and commit, the wall time, the
    commits of the runs, the report's own command and commit, the versions."""
    from symseed.experiments.runner import git_commit, read_manifest

    manifest: dict[str, Any] = read_manifest(results_dir) or {}
    sessions = manifest.get("sessions", [])
    md = []
    for s in sessions:
        md.append(f"- `{' '.join(s.get('command', []))}` at commit `{s.get('commit')}`: "
                  f"{s.get('start')} to {s.get('end')}, "
                  f"wall {s.get('wall_seconds', 0):.0f} s, backend {s.get('backend')} with "
                  f"{s.get('workers')} workers, {s.get('runs_done')} runs run, "
                  f"{s.get('runs_skipped')} already done"
                  + (f" ({s['note']})" if s.get("note") else ""))
    if sessions:
        total = manifest.get("wall_seconds_total", 0)
        md.append(f"- total wall time of the sweep: {total:.0f} s ({total / 60:.1f} min)")
    md += provenance_lines(commits_of_runs(results_dir, records))
    md.append(f"- report: `{command or f'symseed report {results_dir}'}`")
    md.append(f"- symseed commit of this report: `{git_commit() or 'unknown'}`")
    versions = {}
    for k in ("symseed", "python", "numpy", "gymnasium", "stable_baselines3", "torch"):
        col = f"version_{k}"
        if col in table.column_names:
            versions[k] = ", ".join(sorted({v for v in table[col].to_pylist() if v is not None}))
    md.append("- versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()))
    total_cpu = sum(r.values.get("wall_seconds", 0.0) for r in runs.values())
    md.append(f"- {len(runs)} runs, {total_cpu:.0f} s of run time in total")
    return md


#: the report's Method section
METHOD = (
    "- Every strategy of a pair has the same budget, hyperparameters, evaluation states and "
    "seeds (run i of every ratio uses seed i).",
    "- A mixture p starts an episode from a seed with probability p, else from its base: "
    "`uniform` (over the state bounds, the paper's baseline) or `standard` (the "
    "environment's own `reset()`, what users train from). Every comparison is made within "
    "one base, against that base's 0%.",
    "- Area under the curve (`auc_*`) = the mean over all evaluation points; `to_first_"
    "success_*` / `to_90_success_*` = training episodes (or steps) at the first evaluation "
    "point with success > 0 / >= 0.9, one evaluation interval past the budget when never "
    "reached (lower is better); IQM = the interquartile mean over runs (in "
    "comparisons.json).",
    "- Final = the last evaluation point: greedy policy, `standard` = the environment's "
    "own `reset()` from fixed seeds, `paper10` = the paper's 10 fixed uniform states.",
    "- Intervals: 95% percentile bootstrap (scipy.stats.bootstrap, 4000 resamples) over "
    "runs; differences and P(improvement) resample each group separately (stratified).",
    "- Best mixture: the ratio strictly between 0 and 100% with the highest mean final "
    "reward (average of both protocols). Verdicts on 'best mixture beats 0%' use a "
    "Bonferroni-adjusted interval (1 - 0.05/k for k mixtures); *supported* = the whole "
    "interval of the difference is above 0, *not supported* = it is at or below 0, "
    "*inconclusive* = it contains 0.",
)
