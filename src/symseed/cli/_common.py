"""What every ``symseed`` subcommand shares: the parser, variable syntax, exit codes, JSON output."""

from __future__ import annotations

import argparse
import ast
import json
import os
import sys
import tempfile
from typing import Any

from symseed.engine.spec import Var
from symseed.errors import UsageError

EXIT_OK, EXIT_INCOMPLETE, EXIT_USAGE = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors: exit 2 with our format
        self.print_usage(sys.stderr)
        raise UsageError(message)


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
    if not name.isidentifier():
        raise UsageError(f"{flag} needs a variable name before '=', got {name!r} in {text!r}")
    if ".." in rest:
        lo_s, _, hi_s = rest.partition("..")
        lo, hi = _number(lo_s, name, flag), _number(hi_s, name, flag)
        if lo != int(lo) or hi != int(hi):
            raise UsageError(f"{flag} {name}=LO..HI declares an integer range, got {rest!r}")
        return Var(name, "int", int(lo), int(hi))
    if ":" in rest:
        lo_s, _, hi_s = rest.partition(":")
        return Var(name, "real", _number(lo_s, name, flag), _number(hi_s, name, flag))
    if role == "state":
        raise UsageError(f"--state takes NAME=LO:HI (real) or NAME=LO..HI (integer), got {text!r}")
    values: list[Any] = []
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
        values.append(val)
    kind = "int" if all(isinstance(v, int) for v in values) else "real"
    return Var(name, kind, values=tuple(values))


def _env_kwarg(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise UsageError(f"--env-kwarg takes KEY=VALUE, got {text!r}")
    k, _, v = text.partition("=")
    try:
        return k.strip(), ast.literal_eval(v)
    except (ValueError, SyntaxError):
        return k.strip(), v


def _write_json(path: str, data: dict[str, Any]) -> None:
    text = json.dumps(data, indent=2, allow_nan=False)
    if path == "-":
        sys.stdout.write(text + "\n")
        return
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise UsageError(f"--json: the folder of {path!r} does not exist")
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".symseed-", suffix=".json")
    with os.fdopen(fd, "w") as f:
        f.write(text + "\n")
    os.replace(tmp, path)


