"""``symseed plot``: the partitions of a 2-D state space (and the seeds), as a PNG."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from symseed.cli._common import EXIT_OK
from symseed.errors import UsageError

if TYPE_CHECKING:
    from symseed.cli._common import Subparsers


#: ``symseed plot --help``'s description (argparse rewraps it)
_DESCRIPTION = """\
Draw the partitions of a saved partitioning (symseed.partitioning/1) or seed file
(symseed.seeds/1, seeds drawn on top): one colour per partition, one panel per enumerated
action, zero-measure partitions drawn as lines and points and marked. Needs matplotlib (pip
install symseed[plot])."""


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    pp = sub.add_parser("plot", help="draw the partitions of a 2-D state space and the seeds",
                        description=_DESCRIPTION)
    pp.add_argument("file", metavar="PARTITIONING.json|SEEDS.json")
    pp.add_argument("--out", required=True, metavar="FILE.png", help="the picture to write")
    pp.add_argument("--x", metavar="NAME", help="state variable on the horizontal axis")
    pp.add_argument("--y", metavar="NAME", help="state variable on the vertical axis")
    pp.add_argument("--fix", metavar="NAME=VALUE", action="append", default=[],
                    help="value of another state (or continuous action) variable (repeatable; "
                         "default: the middle of its bounds)")
    pp.add_argument("--resolution", type=int, default=400, metavar="N",
                    help="grid points per axis (default %(default)s)")
    return pp


def _fix(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise UsageError(f"--fix takes NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise UsageError(f"--fix {name.strip()} needs a number, got {value!r}") from None


def run(args: argparse.Namespace) -> int:
    from symseed.seeding.plot import load_for_plot, plot_partitions

    fixed = dict(_fix(f) for f in args.fix)
    if args.resolution < 10 or args.resolution > 4000:
        raise UsageError(f"--resolution must be between 10 and 4000, got {args.resolution}")
    partitioning, seeds = load_for_plot(args.file)
    path = plot_partitions(partitioning, args.out, seeds=seeds, x=args.x, y=args.y, fix=fixed,
                           resolution=args.resolution)
    print(f"wrote {path}")
    return EXIT_OK
