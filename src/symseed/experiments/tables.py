"""The report's Markdown tables (``symseed report``): the paper's Table I against ours, the
strategies, the summaries of 0% against the best mixture, every ratio of a pair; and the labels
the tables and figures share."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

import numpy as np

from symseed.experiments import analysis as an
from symseed.experiments.stats import Estimate, mean_ci, verdict_greater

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


def cell_title(c: an.Comparison) -> str:
    """A cell's name in titles and tables: environment (without its namespace) / algorithm /
    base."""
    return f"{short_name(c.env_id)} / {c.algo} / {c.base}"


def pct(p: float) -> str:
    return f"{p * 100:.0f}%"


def short_name(env_id: str) -> str:
    return env_id.split("/")[-1]


def visits_table(groups: an.Cells) -> str | None:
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
        lines.append(f"| {pct(p)} | {len(runs)} | " + " | ".join(cells) + " |")
    lines += ["", "The paper's Table I (CAT-RL, 100K episodes, 10 runs, its own Java model and "
              "state counting; no intervals):", "",
              "| mixing | states | max freq. | mean freq. | std. | mean rew. | max rew. |",
              "|---|---:|---:|---:|---:|---:|---:|"]
    for p, row in PAPER_TABLE1.items():
        lines.append(f"| {pct(p)} | " + " | ".join(f"{v:g}" for v in row) + " |")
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
            f"| {r.env_id.removeprefix('symseed/')} / {r.algo} | {r.cell} | {pct(r.p_seed)} "
            f"| {r.n} | {r.metrics['final_success_standard'].fmt(2)} "
            f"| {r.metrics['final_reward_standard'].fmt(1)} "
            f"| {r.metrics['auc_success_standard'].fmt(2)} | {_fmt_est(sb, 2)} "
            f"| {_fmt_est(rb, 1)} | {_fmt_est(ab, 2)} | {_fmt_est(su, 2)} | {_fmt_est(ru, 1)} "
            f"| {'' if su is None else verdict_greater(su)} |")
    return "\n".join(lines) + "\n"


def _fmt_est(e: Estimate | None, digits: int) -> str:
    return "n/a" if e is None else e.fmt(digits)


def _against_zero(comps: Iterable[an.Comparison]) -> Iterator[tuple[an.Comparison, float]]:
    """The cells that have both 0% and a best mixture, each with that mixture: the rows of the
    summaries (a cell without both has nothing to compare)."""
    for c in comps:
        if c.best is not None and 0.0 in c.ratios:
            yield c, c.best


def summary_table(comps: list[an.Comparison]) -> str:
    """The README table: 0% vs the best mixture (and 100%), success and reward, intervals."""
    lines = [
        "| env / algo / base | runs | best mix | success std: 0% | success std: best | reward std: 0% "
        "| reward std: best | Δ reward std (best−0%) | success 10: 0% | success 10: best "
        "| reward 10: 0% | reward 10: best | Δ reward 10 | P(best>0%) std | verdict std / 10 "
        "(adjusted Δ interval) |",
        "|---|---:|---:|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c, b in _against_zero(comps):
        m = c.means
        n = min(c.runs_per_ratio.values())
        row = [cell_title(c), str(n), pct(b),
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
    for c, b in _against_zero(comps):
        m = c.means
        lines.append("| " + " | ".join([
            cell_title(c), pct(b),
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
        out += [f"Base `{b}`: {an.base_text(b)}.", "",
                "| env / algo | runs x ratios | best mix | Δ reward, standard starts | "
                "Δ reward, 10 states | success, standard: 0% → best | 100% − 0%, standard |",
                "|---|---:|---:|---|---|---|---|"]
        for c, best in _against_zero(sorted((c for c in comps if c.base == b),
                                            key=lambda c: (c.env_id, c.algo))):
            m = c.means["final_success_standard"]
            out.append("| " + " | ".join([
                f"{short_name(c.env_id)} / {c.algo}",
                f"{min(c.runs_per_ratio.values())} x {len(c.ratios)}", pct(best),
                f"{_fmt_est(c.adjusted.get('final_reward_standard'), 1)} "
                f"**{_verdict(c, 'final_reward_standard')}**",
                f"{_fmt_est(c.adjusted.get('final_reward_paper10'), 1)} "
                f"**{_verdict(c, 'final_reward_paper10')}**",
                f"{_fmt_est(m[0.0], 2)} → {_fmt_est(m[best], 2)}",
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
        lines.append(f"| {pct(p)}{mark} | {c.runs_per_ratio[p]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
