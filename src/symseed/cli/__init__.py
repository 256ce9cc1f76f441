"""The ``symseed`` command line (see ``symseed --help``).

Each subcommand is a module of this package with ``add_parser(subparsers)`` and ``run(args)``;
:data:`COMMANDS` lists them in the order ``--help`` shows them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Optional, Sequence

from symseed.cli._common import EXIT_USAGE, _Parser
from symseed.errors import SymseedError

#: subcommand name -> module of this package that implements it
COMMANDS: dict[str, str] = {
    "partition": "partition",
    "seeds": "seeds",
    "plot": "plot",
    "train": "train",
    "experiment": "experiment",
    "report": "report",
}


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="symseed", description=(
        "Symbolic state seeding for reinforcement learning: partition a step function into its "
        "feasible execution paths and solve each for a concrete state."))
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, module in COMMANDS.items():
        mod = importlib.import_module(f"symseed.cli.{module}")
        mod.add_parser(sub).set_defaults(_run=mod.run)
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args._run(args))
    except SymseedError as e:
        print(f"symseed: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("symseed: interrupted", file=sys.stderr)
        return 130
