"""Every error symseed raises on purpose derives from :class:`SymseedError`.

A message that names a parameter of the library writes its Python name in backquotes (`out`,
`state_attr`, the RunConfig field `budget_steps`) and lists it in the error's ``params``; the
command line prints the flag that sets it instead (:meth:`SymseedError.worded`, with the table
``symseed.cli._common.FLAGS``), so one message serves both.

Engine control-flow signals are not here: they derive from ``BaseException`` (see
``symseed.engine.signals``) so that a step function's ``except Exception`` cannot swallow them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any


class SymseedError(Exception):
    """Root of symseed's errors. Every one pickles (a sweep's worker process hands its error
    to the parent): rebuilt from its ``args`` and attributes, not by calling ``__init__``
    again, whose parameters a subclass may have changed."""

    #: the parameters of the library the message names, each written `name` in it
    params: tuple[str, ...] = ()

    def worded(self, names: Mapping[str, str]) -> str:
        """The message with each of :attr:`params` that ``names`` has (written `name` in it)
        replaced by what ``names`` gives for it: the CLI's flags. ``str()`` is the library's."""
        text = str(self)
        for param in self.params:
            if param in names:
                text = text.replace(f"`{param}`", names[param])
        return text

    def __reduce__(self) -> tuple[Any, ...]:
        return _rebuilt, (type(self), self.args, dict(self.__dict__))


def _rebuilt(cls: type[SymseedError], args: tuple[Any, ...], state: dict[str, Any]
             ) -> SymseedError:
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    return error


class UsageError(SymseedError):
    """Bad input from the user: a target, a bound, an option (CLI exit code 2). ``param``: the
    parameter (or parameters) of the library the message names as `name`."""

    def __init__(self, *args: object, param: str | tuple[str, ...] = ()) -> None:
        super().__init__(*args)
        if param:
            self.params = (param,) if isinstance(param, str) else param


class TargetError(UsageError):
    """The target cannot be loaded or called as asked (unknown module, wrong arity, ...)."""


class FileFormatError(UsageError):
    """A file symseed reads is not what its schema says. ``source``: the file (or what the
    document came from); ``field``: where in it (``partitions[3].witness.p``; empty for the
    document itself); ``value``: what was found there."""

    def __init__(self, message: str, source: str, field: str, value: object) -> None:
        super().__init__(message)
        self.source = source
        self.field = field
        self.value = value


class BoundsError(UsageError):
    """A variable's bounds are not finite, inverted, or malformed. ``problem`` (when set by
    :func:`symseed.core.bounds.check_bounds`): "required", "finite", "inverted" or "whole"."""

    def __init__(self, message: str, problem: str | None = None) -> None:
        super().__init__(message)
        self.problem = problem


class UnsupportedConstruct(SymseedError):
    """The step function does something the engine cannot follow symbolically.

    Raised instead of silently concretising, with the file and line of the construct.
    """

    def __init__(self, what: str, filename: str | None = None, lineno: int | None = None) -> None:
        self.what = what
        self.filename = filename
        self.lineno = lineno
        where = f" at {filename}:{lineno}" if filename is not None else ""
        super().__init__(f"unsupported construct{where}: {what}")


class StepFunctionError(SymseedError):
    """The step function raised when run concretely on a witness."""

    def __init__(self, message: str, traceback_text: str) -> None:
        self.traceback_text = traceback_text
        super().__init__(f"{message}\n{traceback_text}")


class EngineLimitError(SymseedError):
    """symseed's engine hit one of its own limits (recursion depth, memory) while following the
    step function: not the step's fault, and no result is claimed."""

    def __init__(self, message: str, traceback_text: str = "") -> None:
        self.traceback_text = traceback_text
        super().__init__(message)


class NondeterminismError(SymseedError):
    """Two runs of the same input prefix disagreed: the step function is not deterministic."""


class EnvStateError(SymseedError):
    """A state given to an environment is of the wrong shape or outside its bounds."""


class TimeLimitReached(BaseException):
    """A command's ``--timeout`` passed while it was ``doing`` something (``symseed train``:
    computing the seed set, training, evaluating). A control-flow signal, so that no ``except
    Exception`` on the way (a learner's, a step function's) keeps it from ending the run."""

    def __init__(self, doing: str) -> None:
        super().__init__(doing)
        self.doing = doing


def check_deadline(deadline: float | None, doing: str | Callable[[], str]) -> None:
    """:class:`TimeLimitReached` once ``deadline`` (a ``time.monotonic()`` value; None: no
    limit) has passed, saying what was being done (``doing``, or what it returns: a text
    computed only then)."""
    if deadline is not None and time.monotonic() >= deadline:
        raise TimeLimitReached(doing() if callable(doing) else doing)
