"""``symseed report``: figures, Table I, comparisons with intervals and verdicts of a sweep."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

from symseed.cli._common import EXIT_OK

if TYPE_CHECKING:
    from symseed.cli._common import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    pp = sub.add_parser(
        "report", help="figures, tables and verdicts of a sweep's results",
        description="Read RESULTS_DIR (written by `symseed experiment`) and write report.md, "
                    "summary.md, visits_table.md, comparisons.json and PNG figures into OUT.")
    pp.add_argument("results", metavar="RESULTS_DIR")
    pp.add_argument("--out", metavar="DIR", help="where to write (default: RESULTS_DIR/report)")
    pp.add_argument("--records", metavar="DIR",
                    help="the runs' records (default: RESULTS_DIR/records); the results table "
                         "is rebuilt from them")
    return pp


def run(args: argparse.Namespace) -> int:
    import json
    import os

    from symseed.errors import UsageError
    from symseed.experiments import write_report

    if args.out is not None:
        from pathlib import Path

        from symseed.experiments.runner import _check_writable

        if os.path.exists(args.out) and not os.path.isdir(args.out):
            raise UsageError(f"--out {args.out!r} is a file, not a directory")
        _check_writable(Path(args.out), "out")
    if args.records is not None and not os.path.isdir(args.records):
        raise UsageError(f"--records {args.records!r}: "
                         + ("not a directory" if os.path.exists(args.records)
                            else "no such directory"))
    cmd = "symseed report " + args.results + (f" --out {args.out}" if args.out else "") + \
        (f" --records {args.records}" if args.records else "")
    files = write_report(args.results, args.out, command=cmd, records=args.records)
    data = json.loads(files["comparisons"].read_text())
    print("per environment x algorithm x base, final evaluation, mean [95% interval] over runs "
          "(each mixture against its base's 0%):")
    for pair in data["pairs"]:
        print(_pair_line(pair))
    print("verdicts on the paper's claims:")
    for c in data["claims"]:
        print(f"{c['verdict']:>14}  {c['text']}")
    for key, path in files.items():
        print(f"{key}: {path}", file=sys.stderr)
    return EXIT_OK


def _est(d: dict[str, Any] | None, digits: int) -> str:
    if not d or d.get("value") is None or d["value"] != d["value"]:
        return "n/a"
    f = f"{{:.{digits}f}}"
    return f"{f.format(d['value'])} [{f.format(d['low'])}, {f.format(d['high'])}]"


def _n_mix(pair: dict[str, Any]) -> int:
    return sum(1 for p in pair["ratios"] if 0 < p < 1)


def _pair_line(pair: dict[str, Any]) -> str:
    best = pair["best_mixture"]
    head = f"  {pair['env_id']} / {pair['algo']} / base {pair.get('base', 'uniform')}:"
    if best is None or "0.0" not in pair["means"].get("final_reward_standard", {}):
        return head + " no 0% runs or no mixture"
    b = str(best)
    m, d = pair["means"], pair["diff_vs_0"]
    lines = [head]
    for proto, name in (("standard", "standard starts"), ("paper10", "paper's 10 states")):
        r, s = f"final_reward_{proto}", f"final_success_{proto}"
        lines.append(
            f"    {name:>17}: 0% reward {_est(m[r]['0.0'], 1)}, success {_est(m[s]['0.0'], 2)}"
            f" | {best:.0%} reward {_est(m[r][b], 1)}, success {_est(m[s][b], 2)}"
            f" | difference {_est(d[r].get(b), 1)}"
            + (f"; at {pair['best_vs_0_adjusted'].get(r, {}).get('level', 0.95):.1%} (best of "
               f"{_n_mix(pair)} mixtures) {_est(pair['best_vs_0_adjusted'].get(r), 1)}"
               if _n_mix(pair) > 1 else "")
            + f": {pair['verdicts_best_vs_0'].get(r, 'n/a')}")
    return "\n".join(lines)
