"""``OUT/.symseed-sweep.lock``: one sweep at a time writes into a results directory."""

from __future__ import annotations

import contextlib
import json
import os
import sys
from pathlib import Path

from symseed.errors import UsageError
from symseed.experiments.manifest import utc_now
from symseed.io import parse_json, read_text, unreadable_reason

LOCK_FILE = ".symseed-sweep.lock"


class SweepLock:
    """``OUT/.symseed-sweep.lock`` while a sweep runs into OUT: a second sweep into the same
    OUT is refused (UsageError) while the first runs. The file holds the owner's pid, host and
    start time; a lock left by a process that is gone (same host, no such pid) is taken over
    with a warning on stderr. Released (removed) when the sweep ends, however it ends. Nested
    locks of one OUT in one process are one lock (the CLI takes it before :func:`run_sweep`)."""

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.path = self.out / LOCK_FILE
        self._made_out = False
        self._held = False

    def __enter__(self) -> SweepLock:
        import socket

        key = os.path.abspath(self.path)
        if _HELD.get(key):
            _HELD[key] += 1
            self._held = True
            return self
        if not self.out.exists():
            self.out.mkdir(parents=True, exist_ok=True)
            self._made_out = True
        host = socket.gethostname()
        mine = {"pid": os.getpid(), "host": host, "start": utc_now(), "command": sys.argv}
        problem = unreadable_reason(self.path)
        if problem and problem != "no such file":  # a FIFO would block the read of it
            raise UsageError(f"`out` {str(self.out)!r}: the sweep's lock file "
                             f"{str(self.path)!r} is {problem.partition(',')[0]}; delete it",
                             param="out")
        for _attempt in range(2):
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                self._take_over_if_stale(host)
                continue
            except OSError as e:
                raise UsageError(f"`out` {str(self.out)!r}: cannot create the sweep's lock file "
                                 f"{str(self.path)!r} ({e.strerror})", param="out") from None
            with os.fdopen(fd, "w") as f:
                json.dump(mine, f)
            self._held = True
            _HELD[key] = 1
            return self
        raise UsageError(f"`out` {str(self.out)!r}: another sweep took its lock file "
                         f"{str(self.path)!r} meanwhile; choose another `out`", param="out")

    def _take_over_if_stale(self, host: str) -> None:
        try:
            text = read_text(self.path)
            held = parse_json(text)
            pid, where, start = int(held["pid"]), str(held["host"]), held.get("start", "?")
        except FileNotFoundError:
            return  # released meanwhile: try again
        except (OSError, ValueError, KeyError, TypeError):
            held, text = None, None
        if held is None:  # damaged (a crash while it was written): nothing says it runs
            print(f"symseed: warning: {str(self.path)!r} is damaged; taking the lock over",
                  file=sys.stderr)
        elif where != host:
            raise UsageError(f"`out` {str(self.out)!r} is in use by a sweep on host {where!r} "
                             f"(pid {pid}, started {start}; lock file {str(self.path)!r}): "
                             "wait for it, choose another `out`, or delete the lock file if "
                             "that sweep is no longer running", param="out")
        elif _alive(pid):
            raise UsageError(f"`out` {str(self.out)!r} is in use by another sweep (pid {pid}, "
                             f"started {start}; lock file {str(self.path)!r}): wait for it to "
                             "finish or choose another `out`", param="out")
        else:
            print(f"symseed: warning: taking over the lock of a sweep that is no longer running "
                  f"(pid {pid}, started {start}): {str(self.path)!r}", file=sys.stderr)
        with contextlib.suppress(OSError, ValueError):  # ValueError: no longer a file
            if text is None or read_text(self.path) == text:  # not another's new lock
                self.path.unlink()

    def __exit__(self, *exc: object) -> None:
        if not self._held:
            return
        self._held = False
        key = os.path.abspath(self.path)
        _HELD[key] -= 1
        if _HELD[key] > 0:
            return
        del _HELD[key]
        try:
            held = parse_json(read_text(self.path))
            if isinstance(held, dict) and held.get("pid") == os.getpid():
                self.path.unlink()
        except (OSError, ValueError, AttributeError):
            pass
        if self._made_out:  # a sweep refused before writing anything leaves no empty OUT
            with contextlib.suppress(OSError):
                self.out.rmdir()


#: the sweep locks this process holds (lock file path -> nesting depth)
_HELD: dict[str, int] = {}


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists on this machine (another user's counts)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True
