"""Issue 19's comparison in one table: every beyond sweep's runs, every pair, every strategy.

Reads the results table of each folder below (each rebuilt by its own ``symseed report``), joins
them, and writes ``all-strategies.md`` next to this file with the report's own strategy table
(``symseed.experiments.tables.strategies_table``: per (env, algo), every strategy cell against
its base's 0% and the uniform base's 0%, 95% percentile-bootstrap intervals, not widened).

    PYTHONPATH=src python docs/results/beyond/combined.py
"""

from __future__ import annotations

from pathlib import Path

from symseed.experiments import analysis as an
from symseed.experiments.results import read_table
from symseed.experiments.tables import strategies_table

HERE = Path(__file__).parent
#: the sweeps of issue 19's section 4, each with the label its strategy cells get here (the deep
#: folders' k-step cells have the run ids of beyond/'s and beyond-mountaincar/'s k <= 5 ones)
FOLDERS = {"beyond": "", "beyond-safari-catrl": "", "beyond-deep": "[deep seeds, expand]",
           "beyond-deep/fixed": "[deep seeds, fixed]", "beyond-officeworld": "",
           "beyond-mountaincar": "", "beyond-mountaincar-deep": "[deep seeds, expand]",
           "beyond-mountaincar-deep/fixed": "[deep seeds, fixed]", "beyond-mountaincar-dqn": "",
           "beyond-toytext": ""}


def _results(run: an.RunMetrics) -> dict[str, float]:
    """A run's metrics less what measures the machine (its wall time) and, at 0%, the size of
    the seed set it was given and never drew from."""
    return {k: v for k, v in run.values.items() if k != "wall_seconds"
            and not (run.p_seed == 0 and k.startswith("seed_"))}


def main() -> None:
    runs: dict[str, an.RunMetrics] = {}
    for folder, label in FOLDERS.items():
        for run_id, run in an.per_run(read_table(HERE.parent / folder / "results.parquet")).items():
            if label and run.p_seed > 0:
                run.strategy += label
                run_id += label
            seen = runs.setdefault(run_id, run)
            if _results(seen) != _results(run):  # a reference cell two folders share
                raise SystemExit(f"{folder}: {run_id} differs from the run of that id before it")
    text = strategies_table(an.strategy_rows(an.cells(runs)))
    head = ("# Issue 19's comparison: every pair, every strategy\n\n"
            "Made by `PYTHONPATH=src python docs/results/beyond/combined.py` from the results "
            "tables of " + ", ".join(f"`../{f}/`" for f in FOLDERS) + " (a reference cell that two "
            "folders share holds the same runs, counted once). `[deep seeds, expand]` and "
            "`[deep seeds, fixed]`: the k-step cells over the backward seeds of the deep folders, "
            "under the schedule `expand` and `fixed`. What each folder's notes say of these rows "
            "is in [README.md](README.md).\n\n")
    (HERE / "all-strategies.md").write_text(head + text)
    print(f"{len(runs)} runs from {len(FOLDERS)} folders: {HERE / 'all-strategies.md'}")


if __name__ == "__main__":
    main()
