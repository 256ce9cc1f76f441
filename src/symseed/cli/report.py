"""``symseed report``: figures, Table I, comparisons with intervals and verdicts of a sweep."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from symseed.cli._common import EXIT_OK


def add_parser(sub: Any) -> argparse.ArgumentParser:
    pp = sub.add_parser(
        "report", help="figures, tables and verdicts of a sweep's results",
        description="Read RESULTS_DIR (written by `symseed experiment`) and write report.md, "
                    "summary.md, table1.md, comparisons.json and PNG figures into OUT.")
    pp.add_argument("results", metavar="RESULTS_DIR")
    pp.add_argument("--out", metavar="DIR", help="where to write (default: RESULTS_DIR/report)")
    return pp


def run(args: argparse.Namespace) -> int:
    import json

    from symseed.experiments import write_report

    cmd = "symseed report " + args.results + (f" --out {args.out}" if args.out else "")
    files = write_report(args.results, args.out, command=cmd)
    data = json.loads(files["comparisons"].read_text())
    for c in data["claims"]:
        print(f"{c['verdict']:>14}  {c['text']}")
    for key, path in files.items():
        print(f"{key}: {path}", file=sys.stderr)
    return EXIT_OK
