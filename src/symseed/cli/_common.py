"""What every ``symseed`` subcommand shares: the parser, variable syntax, exit codes, checks of
option values, JSON output, the step's stdout, and termination signals (docs/cli.md)."""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import math
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from types import FrameType
from typing import TYPE_CHECKING, Any, NoReturn

from symseed.engine.spec import Var, VarType, valid_name
from symseed.errors import UsageError
from symseed.io import atomic_write, check_can_create_in, check_replaceable

EXIT_OK, EXIT_INCOMPLETE, EXIT_USAGE = 0, 1, 2

#: the flag that sets each parameter of the library an error message names (as `name`,
#: :mod:`symseed.errors`): what the one-line error of the command line says instead
FLAGS: dict[str, str] = {
    "action": "--action",
    "backend": "--backend",
    "budget_steps": "--budget",
    "cache_dir": "--cache-dir",
    "cells": "--cells",
    "env_kwargs": "--env-kwarg",
    "episodes": "--episodes",
    "eval_every": "--eval-every",
    "fix": "--fix",
    "hyperparams": "--hyper",
    "include_raising": "--include-raising",
    "method": "--method",
    "noise": "--noise",
    "out": "--out",
    "preset": "--preset",
    "records": "--records",
    "state": "--state",
    "state_attr": "--state-attr",
    "workers": "--workers",
    "x": "--x",
    "y": "--y",
}

if TYPE_CHECKING:
    #: what each subcommand's ``add_parser`` adds its parser to
    Subparsers = argparse._SubParsersAction[argparse.ArgumentParser]

#: one solver query may be given at most this many seconds: z3's resource limit is a 32-bit
#: count (about 2,000,000 units per second here), so longer budgets would overflow it


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's own errors: one line, exit 2
        raise UsageError(f"{message} (see '{self.prog} --help')")


# --------------------------------------------------------------------------- option values


def flag(parser: argparse.ArgumentParser, name: str, help: str) -> None:
    """A boolean option ``name``: off unless given."""
    parser.add_argument(name, action="store_true", help=help)


def seconds(flag: str, maximum: float | None = None) -> Callable[[str], float]:
    """An argparse ``type``: positive, finite seconds (at most ``maximum``)."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise UsageError(f"{flag} takes seconds (a number), got {text!r}") from None
        if not math.isfinite(v) or v <= 0:
            raise UsageError(f"{flag} takes positive, finite seconds, got {text!r}"
                             + (" (leave the option out for no limit)" if flag == "--timeout" else ""))
        if maximum is not None and v > maximum:
            raise UsageError(f"{flag} takes at most {maximum:g} seconds, got {text!r}")
        return v
    return parse


def non_negative_int(flag: str) -> Callable[[str], int]:
    """An argparse ``type``: a whole number >= 0."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise UsageError(f"{flag} takes a whole number, got {text!r}") from None
        if v < 0:
            raise UsageError(f"{flag} takes a whole number >= 0, got {text!r}")
        return v
    return parse


# --------------------------------------------------------------------------- variables


def _number(text: str, name: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise UsageError(f"{what} {name!r} needs numbers, got {text!r}") from None
    return v


def parse_var(text: str, role: str) -> Var:
    """``NAME=LO:HI`` (real), ``NAME=LO..HI`` (integer), ``NAME=V1,V2,...`` (enumerated)."""
    flag = f"--{role}"
    if "=" not in text:
        raise UsageError(f"{flag} takes NAME=LO:HI, NAME=LO..HI or NAME=V1,V2,..., got {text!r}")
    name, _, rest = text.partition("=")
    name = name.strip()
    if not valid_name(name):
        raise UsageError(f"{flag} needs a variable name before '=', got {name!r} in {text!r}")
    if ".." in rest:
        lo_s, _, hi_s = rest.partition("..")
        lo, hi = _number(lo_s, name, flag), _number(hi_s, name, flag)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return Var(name, "real", lo, hi)  # Var's own message: bounds must be finite
        if lo != int(lo) or hi != int(hi):
            raise UsageError(f"{flag} {name}=LO..HI declares an integer range, got {rest!r}")
        return Var(name, "int", int(lo), int(hi))
    if ":" in rest:
        lo_s, _, hi_s = rest.partition(":")
        return Var(name, "real", _number(lo_s, name, flag), _number(hi_s, name, flag))
    if role == "state":
        raise UsageError(f"--state takes NAME=LO:HI (real) or NAME=LO..HI (integer), got {text!r}")
    values: list[int | float] = []
    for part in rest.split(","):
        part = part.strip()
        if not part:
            raise UsageError(f"--action {name}=V1,V2,... has an empty value in {text!r}")
        try:
            val = ast.literal_eval(part)
        except (ValueError, SyntaxError):
            raise UsageError(f"--action {name} values must be numbers, got {part!r}") from None
        if not isinstance(val, (int, float)) or isinstance(val, bool):
            raise UsageError(f"--action {name} values must be numbers, got {part!r}")
        if not math.isfinite(val):
            raise UsageError(f"--action {name} values must be finite numbers, got {part!r} "
                             f"(it reads as {val!r})")
        if val in values:  # 1 and 1.0 are the same value: one exploration each, so refused
            raise UsageError(f"--action {name} lists the value {part!r} twice (as "
                             f"{values[values.index(val)]!r} before): give each value once")
        values.append(val)
    kind: VarType = "int" if all(isinstance(v, int) for v in values) else "real"
    return Var(name, kind, values=tuple(values))


def check_unique(states: Sequence[Var], actions: Sequence[Var]) -> None:
    """A name declared twice (two ``--state``, or a ``--state`` and an ``--action``) is refused."""
    seen: dict[str, str] = {}
    for role, vs in (("--state", states), ("--action", actions)):
        for v in vs:
            if v.name in seen:
                raise UsageError(f"the variable {v.name!r} is declared twice ({seen[v.name]} and "
                                 f"{role}): give each variable once")
            seen[v.name] = role


def _env_kwarg(text: str, flag: str = "--env-kwarg") -> tuple[str, Any]:
    """``KEY=VALUE`` (of ``flag``): VALUE as a Python literal when it is one (``0.2``,
    ``True``, ``'x'``, ``{'net_arch': [64, 64]}``), otherwise the text itself."""
    if "=" not in text:
        raise UsageError(f"{flag} takes KEY=VALUE, got {text!r}")
    k, _, v = text.partition("=")
    k = k.strip()
    if not k.isidentifier():
        raise UsageError(f"{flag} needs a keyword before '=', got {k!r} in {text!r}")
    try:
        return k, ast.literal_eval(v)
    except (ValueError, SyntaxError):
        return k, v


def _kwargs(texts: Sequence[str], flag: str = "--env-kwarg") -> dict[str, Any]:
    """The ``KEY=VALUE`` texts of a repeatable ``flag`` as a mapping; a key given twice is
    refused (the last would silently win)."""
    out: dict[str, Any] = {}
    first: dict[str, str] = {}
    for text in texts:
        k, v = _env_kwarg(text, flag)
        if k in first:
            raise UsageError(f"{flag} gives {k!r} twice ({first[k]!r} and {text!r}): give it once")
        first[k] = text
        out[k] = v
    return out


# --------------------------------------------------------------------------- JSON output


_FIFO_HINT = "use '--json -' and a redirection to write to a pipe"


def check_json_path(path: str | None) -> None:
    """Refuse a ``--json`` destination that cannot be written, before any analysis starts."""
    if path is None or path == "-":
        return
    if path == "":
        raise UsageError("--json needs a file name ('-' for stdout), got ''")
    if path.endswith(("/", os.sep)):
        raise UsageError(f"--json {path!r} names a directory: give a file name")
    check_replaceable(path, "--json", fifo_hint=_FIFO_HINT)
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise UsageError(f"--json: the folder of {path!r} does not exist")
    check_can_create_in(d, f"--json {path!r}")


def _write_json(path: str, data: dict[str, Any]) -> None:
    """Write ``data`` to ``path`` with :func:`symseed.io.atomic_write` ('-': stdout)."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    check_json_path(path)
    atomic_write(path, text, what="--json")


# --------------------------------------------------------------------------- the step's stdout


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """While the step function runs, what it prints goes to stderr, so that stdout carries only
    symseed's own output (``--json -`` stays valid JSON).

    Both levels are redirected: ``sys.stdout`` (``print``) and file descriptor 1 (``os.write(1,
    ...)``, C extensions, child processes started meanwhile).
    """
    with contextlib.suppress(Exception):
        sys.stdout.flush()
    saved: int | None = None
    try:
        saved = os.dup(1)
        os.dup2(2, 1)
    except OSError:  # no fd 1 or 2 (a closed stream): sys.stdout alone
        if saved is not None:
            os.close(saved)
        saved = None
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        with contextlib.suppress(Exception):
            sys.stderr.flush()
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)


# --------------------------------------------------------------------------- termination signals


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP arrived: handled like Ctrl-C (everything that cleans up on an
    interrupt, the solver process and temporary files included, does so here too)."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


def _raise_terminated(signum: int, _frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def termination_as_interrupt() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Terminated` in the main thread while the command runs."""
    handled = (signal.SIGTERM, signal.SIGHUP)
    previous = {}
    try:
        for s in handled:
            previous[s] = signal.signal(s, _raise_terminated)
    except ValueError:  # not the main thread (an embedding application): leave signals alone
        for s, h in previous.items():
            signal.signal(s, h)
        previous = {}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def interrupted_exit_code(e: KeyboardInterrupt) -> int:
    """128 + the signal's number, as shells report it: 130 Ctrl-C, 143 SIGTERM, 129 SIGHUP."""
    return 128 + (e.signum if isinstance(e, Terminated) else signal.SIGINT)
