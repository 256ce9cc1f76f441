"""Child processes that die with their parent, however it goes (SIGKILL included)."""

from __future__ import annotations

import os
import signal
import sys

# ctypes, threading and time are imported where they are used: this module is the first
# symseed imports, before Ctrl-C is handled quietly (quiet_interrupts_while_starting)

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent_pid: int) -> None:  # pragma: no cover - runs in child processes
    """Make this process exit when ``parent_pid`` goes: Linux's PR_SET_PDEATHSIG, and a thread
    that watches the parent's pid, for other systems and for the race where the parent died
    before the prctl call."""
    import ctypes
    import threading
    import time

    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:
        os._exit(0)

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(0)

    threading.Thread(target=watch, name="symseed-parent-watch", daemon=True).start()


# -- the command's start ------------------------------------------------------------------------
def _interrupted_while_starting(signum: int, _frame: object) -> None:
    """Ctrl-C before the command runs: its line and exit code, no KeyboardInterrupt traceback
    from whichever module was importing. Nothing has been written yet, so nothing to clean."""
    try:
        os.write(2, b"symseed: interrupted\n")
    finally:
        os._exit(128 + signum)


def _is_the_command() -> bool:
    """Whether this process runs the ``symseed`` command: its console script, or
    ``python -m symseed.cli``."""
    # the interpreter's own command line: a worker process of a sweep has the command's
    # sys.argv (multiprocessing copies it) but not its orig_argv
    argv = list(getattr(sys, "orig_argv", []))
    if not argv:
        return os.path.basename(sys.argv[0] if sys.argv else "") in ("symseed", "symseed.exe")
    if len(argv) > 1 and os.path.basename(argv[1]) in ("symseed", "symseed.exe"):
        return True
    return any(a == "-m" and i + 1 < len(argv) and argv[i + 1] == "symseed.cli"
               for i, a in enumerate(argv))


def quiet_interrupts_while_starting() -> None:
    """In the ``symseed`` command only (never when symseed is imported as a library), make
    Ctrl-C during the first second or so, while its modules import and before
    :func:`symseed.cli.main` handles interrupts itself, exit 130 with ``symseed: interrupted``
    instead of a traceback. :func:`starting_done` puts Python's own handling back."""
    if not _is_the_command():
        return
    try:
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _interrupted_while_starting)
    except ValueError:  # not the main thread: signals are not ours to handle
        pass


def starting_done() -> None:
    """Python's KeyboardInterrupt again (the command's cleanup relies on it), if
    :func:`quiet_interrupts_while_starting` replaced it."""
    try:
        if signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread
        pass
