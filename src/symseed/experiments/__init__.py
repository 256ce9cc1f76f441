"""Experiments: sweeps of environments x algorithms x mixing ratios x runs, their results table,
and reports with confidence intervals and verdicts on the paper's claims.

    from symseed.experiments import SweepConfig, run_sweep, write_report, preset
    sweep = preset("paper-quick")            # or SweepConfig.load("my-sweep.yaml")
    run_sweep(sweep, "results/paper-quick")  # resumable; local process pool by default
    write_report("results/paper-quick")      # figures, tables, verdicts under .../report

Layers: config (YAML -> validated runs) -> results (one tidy Parquet table) -> runner (+ backends:
local pool or Ray; writes the table) -> analysis + stats (intervals, verdicts) -> report (figures, Markdown).
"""

from __future__ import annotations

from symseed.experiments.backends import LocalBackend, RayBackend, make_backend
from symseed.experiments.config import GridEntry, RunSpec, SweepConfig, SweepConfigError, expand
from symseed.experiments.presets import PRESETS, estimate_cost, preset
from symseed.experiments.report import write_report
from symseed.experiments.results import build_table, read_table
from symseed.experiments.runner import SweepOutcome, load_runs, run_sweep, write_table

__all__ = [
    "PRESETS", "GridEntry", "LocalBackend", "RayBackend", "RunSpec", "SweepConfig",
    "SweepConfigError", "SweepOutcome", "build_table", "estimate_cost", "expand", "load_runs",
    "make_backend", "preset", "read_table", "run_sweep", "write_report", "write_table",
]
