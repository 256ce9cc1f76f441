"""The calls that end the process a step runs in: ``os._exit``, ``os.abort``, and ``os.kill``,
``os.killpg`` or ``signal.raise_signal`` of symseed's own process.

The engine runs the step in symseed's process, so such a call would end symseed itself: with
the step's exit code (0 included, a wrong answer), nothing said and nothing written. While an
analysis runs, each becomes a :class:`StepEndsProcess` in the analysing thread (a
``SystemExit``, as ``sys.exit()`` raises, so that the step's ``except Exception`` cannot catch
it), which :func:`symseed.targets.no_exit` refuses as an unsupported construct at the step's
line. Any other caller (a child process forked during the analysis, another thread, another
process's pid) gets the original.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

_ORIG: dict[str, Any] = {"_exit": os._exit, "abort": os.abort, "kill": os.kill,
                         "killpg": os.killpg, "raise_signal": signal.raise_signal}

#: (pid, thread id) of the analysis that patched these, None outside one
_ANALYSIS: tuple[int, int] | None = None


class StepEndsProcess(SystemExit):  # noqa: N818 - a SystemExit, as sys.exit() raises
    """The step called a function that ends its process; ``what`` is the call, e.g.
    ``os._exit(3)``."""

    def __init__(self, what: str) -> None:
        super().__init__(what)
        self.what = what


@contextmanager
def analysing() -> Iterator[None]:
    """Mark this process and thread as the one whose step runs are analysed."""
    global _ANALYSIS
    prev = _ANALYSIS
    _ANALYSIS = (os.getpid(), threading.get_ident())
    try:
        yield
    finally:
        _ANALYSIS = prev


@contextmanager
def exits_refused() -> Iterator[None]:
    """These calls refused (:class:`StepEndsProcess`) in this thread while the block runs, as
    while an analysis runs: for code that runs a step concretely in symseed's process (a
    training run), where such a call ended the command with the step's exit code (0: a
    success) and nothing written. Module attributes only (``os._exit``, not a name a module
    bound with ``from os import _exit``)."""
    saved = [(owner, name, getattr(owner, name)) for owner, name, _model, _orig in PATCHES]
    for owner, name, model, _orig in PATCHES:
        setattr(owner, name, model)
    try:
        with analysing():
            yield
    finally:
        for owner, name, value in saved:
            setattr(owner, name, value)


def _in_analysis() -> bool:
    return (os.getpid(), threading.get_ident()) == _ANALYSIS


def _signal_name(sig: Any) -> str:
    try:
        return signal.Signals(sig).name
    except (ValueError, TypeError):
        return repr(sig)


def _hits_this_process(pid: Any) -> bool:
    """Whether ``os.kill(pid, ...)`` reaches this process: its pid, its process group (0, or
    minus the group id) or every process (-1)."""
    if not isinstance(pid, int):
        return False
    return pid in (os.getpid(), 0, -1) or (pid < 0 and -pid == os.getpgrp())


def os_exit(code: Any) -> NoReturn:
    if _in_analysis():
        raise StepEndsProcess(f"os._exit({code!r})")
    _ORIG["_exit"](code)
    raise AssertionError("unreachable")  # pragma: no cover


def os_abort() -> NoReturn:
    if _in_analysis():
        raise StepEndsProcess("os.abort()")
    _ORIG["abort"]()
    raise AssertionError("unreachable")  # pragma: no cover


def os_kill(pid: Any, sig: Any) -> None:
    if sig != 0 and _in_analysis() and _hits_this_process(pid):  # 0: a probe, no signal sent
        raise StepEndsProcess(f"os.kill({pid!r}, {_signal_name(sig)}) of symseed's own process")
    _ORIG["kill"](pid, sig)


def os_killpg(pgid: Any, sig: Any) -> None:
    if sig != 0 and _in_analysis() and pgid in (0, os.getpgrp()):
        raise StepEndsProcess(f"os.killpg({pgid!r}, {_signal_name(sig)}) of symseed's own "
                              "process group")
    _ORIG["killpg"](pgid, sig)


def raise_signal(sig: Any) -> None:
    if _in_analysis():
        raise StepEndsProcess(f"signal.raise_signal({_signal_name(sig)})")
    _ORIG["raise_signal"](sig)


#: (owner, attribute, replacement, original) for :func:`symseed.engine.libimpl.patched`
PATCHES = [(os, "_exit", os_exit, _ORIG["_exit"]),
           (os, "abort", os_abort, _ORIG["abort"]),
           (os, "kill", os_kill, _ORIG["kill"]),
           (os, "killpg", os_killpg, _ORIG["killpg"]),
           (signal, "raise_signal", raise_signal, _ORIG["raise_signal"])]
