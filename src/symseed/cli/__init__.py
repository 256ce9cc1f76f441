"""The ``symseed`` command line (see ``symseed --help`` and docs/cli.md).

Each subcommand is a module of this package with ``add_parser(subparsers)`` and ``run(args)``;
:data:`COMMANDS` lists them in the order ``--help`` shows them.

Exit codes: 0 complete, 1 done but incomplete, 2 usage or input error (one line on stderr,
nothing written), 128 + N when stopped by signal N: 130 Ctrl-C (SIGINT), 143 SIGTERM, 129 SIGHUP
(141 when stdout is closed early, as by ``| head``).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
from collections.abc import Sequence

from symseed.cli._common import (
    EXIT_INCOMPLETE,
    EXIT_USAGE,
    FLAGS,
    _Parser,
    interrupted_exit_code,
    termination_as_interrupt,
)
from symseed.errors import SymseedError, TimeLimitReached
from symseed.lifetime import starting_done

#: subcommand name -> module of this package that implements it
COMMANDS: dict[str, str] = {
    "partition": "partition",
    "seeds": "seeds",
    "plot": "plot",
    "train": "train",
    "experiment": "experiment",
    "report": "report",
}


def _version() -> str:
    from symseed import __version__

    return __version__


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="symseed", description=(
        "Symbolic state seeding for reinforcement learning: partition a step function into its "
        "feasible execution paths and solve each for a concrete state."))
    p.add_argument("--version", action="version", version=f"symseed {_version()}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in COMMANDS.values():
        mod = importlib.import_module(f"symseed.cli.{module}")
        mod.add_parser(sub).set_defaults(_run=mod.run)
    return p


def _after_an_interrupt(unraisable: sys.UnraisableHookArgs) -> None:
    """``sys.unraisablehook`` once a command was interrupted: destructor errors are dropped."""


def console_main() -> None:
    """The ``symseed`` command: :func:`main`, then exit with its code. After a signal the
    process ends at once, once its cleanup has run and its line is out: the interpreter's
    shutdown would finalize objects the signal caught half-built (a z3 context interrupted in
    its constructor prints a traceback from its ``__del__``)."""
    code = main()
    if code == 130 or code > 128:
        mp_util = sys.modules.get("multiprocessing.util")
        if mp_util is not None:  # what os._exit skips of multiprocessing's exit: the release of
            with contextlib.suppress(Exception):  # a stopped pool's semaphores (else its
                mp_util._run_finalizers(0)  # resource tracker
        with contextlib.suppress(Exception):  # warns of "leaked semaphore objects")
            sys.stdout.flush()
        with contextlib.suppress(Exception):
            sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


def main(argv: Sequence[str] | None = None) -> int:
    args = None
    with termination_as_interrupt():
        try:
            starting_done()  # Ctrl-C is a KeyboardInterrupt again, handled below
            parser = build_parser()
            args = parser.parse_args(argv)
            return int(args._run(args))
        except SymseedError as e:
            print(f"symseed: error: {e.worded(FLAGS)}", file=sys.stderr)
            return EXIT_USAGE
        except TimeLimitReached as e:  # a command's --timeout: what it was doing, exit 1
            limit = getattr(args, "timeout", None)
            at = f"--timeout {limit:g} s" if isinstance(limit, (int, float)) else "the time limit"
            print(f"symseed: stopped at {at} while {e.doing}; nothing written", file=sys.stderr,
                  flush=True)
            return EXIT_INCOMPLETE
        except BrokenPipeError:  # stdout closed early (``symseed ... | head``): quietly, as cat does
            with contextlib.suppress(OSError):
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 128 + signal.SIGPIPE
        except KeyboardInterrupt as e:
            code = interrupted_exit_code(e)
            print(f"symseed: {'interrupted' if code == 130 else 'terminated by ' + str(e)}",
                  file=sys.stderr)
            # the objects the signal caught half-built are freed with its traceback, at the end
            # of this clause: their destructors' complaints (a z3 context interrupted in its
            # constructor has no 'owner') are no news after the line above
            sys.unraisablehook = _after_an_interrupt
            return code
