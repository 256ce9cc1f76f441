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

Regenerate with ``symseed report RESULTS_DIR --out DIR``. The figures are drawn by
:mod:`symseed.experiments.figures`, the tables written by :mod:`symseed.experiments.tables`.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import stat
import tempfile
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pyarrow as pa

from symseed.errors import UsageError
from symseed.experiments import analysis as an
from symseed.experiments.figures import write_figures
from symseed.experiments.stats import Estimate
from symseed.experiments.tables import (
    cell_title,
    compact_table,
    full_table,
    headline_table,
    strategies_table,
    summary_table,
    visits_table,
)
from symseed.io import atomic_write, check_replaceable

if TYPE_CHECKING:
    from symseed.experiments.config import SweepConfig
    from symseed.experiments.manifest import Manifest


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


def commits_of_runs(results_dir: Path, records: str | Path | None
                    ) -> tuple[Counter[str | None], int]:
    """How many of the sweep's finished runs each symseed commit ran (their records' commit;
    None: not recorded, e.g. outside a git checkout), and how many records were derived from
    their other-base twin (``derived_from``)."""
    from symseed.experiments.runner import load_records

    commits: Counter[str | None] = Counter()
    derived = 0
    for _spec, data in load_records(results_dir, records):
        commits[data.get("commit")] += 1
        derived += bool(data.get("derived_from"))
    return commits, derived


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
    made = not od.exists()
    od.mkdir(parents=True, exist_ok=True)
    # every file is made in a folder of its own inside OUT, then moved into place together:
    # a failure (a full disk) leaves the earlier report whole, never half old and half new
    try:
        stage = Path(tempfile.mkdtemp(dir=od, prefix=".report-", suffix=".tmp"))
        try:
            staged = _write_report(rd, stage, sweep, table, records, command)
            return publish(staged, od)
        except UsageError as e:  # named as the file it would have replaced, not the staged one
            raise UsageError(str(e).replace(os.path.join(str(stage), ""),
                                            os.path.join(str(od), ""))
                             + "; the earlier report, if any, is unchanged") from None
        finally:
            shutil.rmtree(stage, ignore_errors=True)
    except BaseException:  # a full disk, an interrupt: no empty OUT left where there was none
        if made:
            with contextlib.suppress(OSError):
                od.rmdir()
        raise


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


def _write_report(rd: Path, od: Path, sweep: SweepConfig, table: pa.Table, records: str | Path | None,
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
        md += [f"### {cell_title(c)}", "", full_table(c), ""]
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


def write_tables(sweep_name: str, comps: list[an.Comparison], groups: an.Cells,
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
                       runs: Mapping[str, an.RunMetrics], command: str | None) -> list[str]:
    """How the results were made: each session's command and commit, the wall time, the
    commits of the runs, the report's own command and commit, the versions."""
    from symseed.experiments.runner import git_commit, read_manifest

    manifest: Manifest = read_manifest(results_dir) or {}
    sessions = manifest.get("sessions", [])
    md = []
    for s in sessions:
        md.append(f"- `{' '.join(s.get('command', []))}` at commit `{s.get('commit')}`: "
                  f"{s.get('start')} to {s.get('end')}, "
                  f"wall {s.get('wall_seconds', 0):.0f} s, backend {s.get('backend')} with "
                  f"{s.get('workers')} workers, {s.get('runs_done')} runs run, "
                  f"{s.get('runs_skipped')} already done"
                  + (f", {s['runs_derived']} from their other-base twin"
                     if s.get("runs_derived") else "")
                  + (f" ({s['note']})" if s.get("note") else ""))
    if sessions:
        total = manifest.get("wall_seconds_total", 0)
        md.append(f"- total wall time of the sweep: {total:.0f} s ({total / 60:.1f} min)")
    commits, derived = commits_of_runs(results_dir, records)
    md += provenance_lines(commits)
    if derived:
        md.append(f"- {derived} runs at 100% share the training of their twin of the other "
                  "base (`derived_from` in their records): at p_seed 1 the base never acts, "
                  "so both bases train identically")
    md.append(f"- report: `{command or f'symseed report {results_dir}'}`")
    md.append(f"- symseed commit of this report: `{git_commit() or 'unknown'}`")
    versions = {}
    for k in ("symseed", "python", "numpy", "gymnasium", "stable_baselines3", "torch"):
        col = f"version_{k}"
        if col in table.column_names:
            versions[k] = ", ".join(sorted(v for v in table[col].unique().to_pylist() if v is not None))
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
