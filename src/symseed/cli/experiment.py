"""``symseed experiment``: run a sweep (a YAML file or a preset), resumable, local or on Ray."""

from __future__ import annotations

import argparse
import fnmatch
import os
import sys
from typing import TYPE_CHECKING

from symseed.cli._common import EXIT_INCOMPLETE, EXIT_OK, flag
from symseed.errors import UsageError

if TYPE_CHECKING:
    from pathlib import Path

    from symseed.cli._common import Subparsers
    from symseed.experiments import SweepConfig
    from symseed.experiments.backends import Backend
    from symseed.experiments.config import RunSpec


#: ``symseed experiment --help``'s description (argparse rewraps it)
_DESCRIPTION = """\
Run every run of a sweep (CONFIG.yaml or --preset NAME) into OUT: each run writes its own
result folder when it finishes, finished runs are skipped, so an interrupted sweep resumes
where it stopped. Then builds OUT/results.parquet; `symseed report OUT` makes the figures
and verdicts."""


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    pp = sub.add_parser("experiment", help="run a sweep of envs x algorithms x mixing ratios x runs",
                        description=_DESCRIPTION)
    pp.add_argument("config", nargs="?", metavar="CONFIG.yaml", help="a sweep file "
                    "(docs/experiments.md)")
    pp.add_argument("--preset", metavar="NAME",
                    help="a named sweep: paper-quick, paper-budget, paper-full, demo")
    pp.add_argument("--out", metavar="DIR", help="results directory (default: results/NAME)")
    pp.add_argument("--backend", choices=("local", "ray"), default=None,
                    help="local process pool (default) or Ray (default when RAY_ADDRESS is set)")
    pp.add_argument("--workers", type=int, default=None, metavar="N",
                    help="parallel runs (default: the number of CPUs)")
    pp.add_argument("--records", metavar="DIR",
                    help="folder of the runs' compact records (default OUT/records); a run with a "
                         "record counts as done, so committed records resume a sweep anywhere")
    pp.add_argument("--only", metavar="GLOB", action="append", default=[],
                    help="run only the runs whose id matches (repeatable, fnmatch syntax, e.g. "
                         "'*SafariCar*q-learning*'); the table covers every finished run")
    flag(pp, "--dry-run", "check the sweep, print its runs and expected cost, run nothing")
    flag(pp, "--no-progress", "one line per run, no bar")
    return pp


def run(args: argparse.Namespace) -> int:
    from symseed.experiments import SweepConfig, make_backend, preset
    from symseed.experiments.runner import prepare

    if (args.config is None) == (args.preset is None):
        raise UsageError("symseed experiment takes CONFIG.yaml or --preset NAME (one of them)")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {args.workers}")
    sweep = preset(args.preset) if args.preset else SweepConfig.load(args.config)
    out = args.out or os.path.join("results", sweep.name)
    backend = make_backend(args.backend, args.workers)
    out_path, specs = prepare(sweep, out, args.records)
    if args.dry_run:  # a dry run only reads
        return _run(args, sweep, out, out_path, specs, backend)
    from symseed.experiments.runner import SweepLock, _check_writable, records_dir

    _check_writable(out_path, "out")
    _check_writable(records_dir(out_path, args.records), "records")
    with SweepLock(out_path):  # a second sweep into OUT is refused from here to the end
        return _run(args, sweep, out, out_path, specs, backend)


def _run(args: argparse.Namespace, sweep: SweepConfig, out: str, out_path: Path,
         specs: list[RunSpec], backend: Backend) -> int:
    from symseed.experiments import estimate_cost, run_sweep
    from symseed.experiments.presets import expected_seconds
    from symseed.experiments.runner import plan_runs, records_dir

    def selected(spec: RunSpec) -> bool:
        return not args.only or any(fnmatch.fnmatchcase(spec.run_id, g) for g in args.only)

    chosen = [s for s in specs if selected(s)]
    if not chosen:
        raise UsageError(f"--only {' '.join(args.only)}: no run of sweep {sweep.name} matches "
                         f"(run ids look like {specs[0].run_id})")
    todo = plan_runs(out_path, specs, chosen, records_dir(out_path, args.records))
    cost = estimate_cost(sweep, backend.workers, list(todo.train))
    twins = (f", {len(todo.derived_ids)} to take the results of their other-base twin (base never acts "
             "at p_seed 1)" if todo.derived_ids else "")
    print(f"sweep {sweep.name}: {len(specs)} runs, {len(chosen)} selected, "
          f"{todo.skipped} of them already done in {out}{twins}; {cost.describe()}",
          file=sys.stderr, flush=True)
    if args.dry_run:
        train = {s.run_id for s in todo.train}
        derived = todo.derived_ids
        for s in chosen:
            status = "todo" if s.run_id in train else "twin" if s.run_id in derived else "done"
            print(f"{s.run_id}\t{status}")
        return EXIT_OK
    outcome = run_sweep(sweep, out_path, backend=backend,
                        progress=False if args.no_progress else None,
                        command=["symseed", *sys.argv[1:]] if sys.argv[1:2] == ["experiment"]
                        else None, order=expected_seconds, records=args.records,
                        select=selected)
    twins_line = f", {outcome.derived} from their other-base twin" if outcome.derived else ""
    print(f"sweep {sweep.name}: {outcome.done} runs run{twins_line}, {outcome.skipped} skipped, "
          f"{outcome.wall_seconds:.0f} s; results table {outcome.table}", file=sys.stderr)
    if outcome.failed:
        print(f"sweep {sweep.name}: {len(outcome.failed)} runs failed (see {out}/manifest.json; "
              f"run the same command again to retry them): {', '.join(outcome.failed)}",
              file=sys.stderr)
        return EXIT_INCOMPLETE
    print(f"next: symseed report {out}"
          + (f" --records {args.records}" if args.records is not None else ""), file=sys.stderr)
    return EXIT_OK
