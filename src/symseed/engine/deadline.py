"""Interrupting a run of the step function at the analysis deadline.

A step that never returns on some input (``while True``) or runs long must not carry the analysis
past ``timeout``. While the step runs (and only then: the engine's own bookkeeping is never
interrupted), a :class:`Interrupter` raises :class:`DeadlineReached` in it once the deadline has
passed, and again every 0.1 s while it keeps running (a step may swallow the first one; the run
records it, see :mod:`symseed.engine.signals`).

In the main thread this is ``SIGALRM`` (``setitimer``), which also interrupts ``time.sleep`` and
blocking system calls. Elsewhere, or when the program already uses ``SIGALRM``, a watchdog thread
delivers the signal with ``PyThreadState_SetAsyncExc``, which takes effect at the next bytecode (a
single long call into C code runs to its end first).
"""

from __future__ import annotations

import ctypes
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any, TypeVar

from symseed.engine import tracer
from symseed.engine.signals import DeadlineReached

#: how often the signal is raised again while a step that swallowed it keeps running
_REPEAT = 0.1
_A = TypeVar("_A")
_V = TypeVar("_V")


def _deadline_signal() -> DeadlineReached:
    sig = DeadlineReached()
    run = tracer.current()
    if run is not None:
        run.raise_signal(sig)
    return sig


class Interrupter:
    """Raises :class:`DeadlineReached` in the step function when it runs past ``deadline``
    (``time.monotonic()`` seconds; None: never)."""

    def __init__(self, deadline: float | None) -> None:
        self.deadline = deadline
        self._lock = threading.Lock()
        self._armed_tid: int | None = None
        self._watchdog: threading.Thread | None = None
        self._wake = threading.Event()
        self._closed = False

    def past(self) -> bool:
        return self.deadline is not None and time.monotonic() >= self.deadline

    def call(self, fn: Callable[[_A], _V], arg: _A) -> _V:
        """``fn(arg)`` inside :meth:`armed` (without a deadline, directly: a run's own cost)."""
        if self.deadline is None:
            return fn(arg)
        with self.armed():
            return fn(arg)

    @contextmanager
    def armed(self) -> Iterator[None]:
        """Interrupt the code run inside this block at the deadline. Raises DeadlineReached at
        once when the deadline has already passed."""
        if self.deadline is None:
            yield
            return
        remaining = self.deadline - time.monotonic()
        if remaining <= 0:
            raise _deadline_signal()
        if self._can_use_alarm():
            with self._alarm(remaining):
                yield
        else:
            with self._async(remaining):
                yield

    # ------------------------------------------------------------------ SIGALRM (main thread)

    @staticmethod
    def _can_use_alarm() -> bool:
        if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
            return False
        prev = signal.getsignal(signal.SIGALRM)
        # someone else's pending alarm is kept (see _alarm) when its handler is a Python one
        return prev in (signal.SIG_DFL, signal.SIG_IGN, None) or callable(prev)

    @contextmanager
    def _alarm(self, remaining: float) -> Iterator[None]:
        state = {"armed": True, "fired": 0}

        def raiser(frame: Any, event: str, arg: Any) -> Any:
            if not state["armed"]:
                return None
            if event == "line" and not _engine_frame(frame):
                raise _deadline_signal()
            return raiser

        prev = signal.getsignal(signal.SIGALRM)
        prev_left, prev_interval = signal.getitimer(signal.ITIMER_REAL)
        start = time.monotonic()
        prev_due = start + prev_left if prev_left > 0 else None  # e.g. pytest-timeout's alarm

        def handler(signum: int, frame: Any) -> None:
            if not state["armed"]:
                return
            now = time.monotonic()
            if prev_due is not None and now >= prev_due - 1e-3 and callable(prev) and not state.get("prev_done"):
                state["prev_done"] = True
                prev(signum, frame)  # the other alarm was due first: its handler runs
                signal.setitimer(signal.ITIMER_REAL, max(self.deadline - now, 1e-4), _REPEAT)  # type: ignore[operator]  # set: armed() needs a deadline
                return
            state["fired"] += 1
            if state["fired"] >= 2:  # the step swallowed it: raise on every line of its own
                sys.settrace(raiser)  # code from now on, escaping any except clause
                f = frame
                while f is not None:
                    if not _engine_frame(f):
                        f.f_trace = raiser
                        f.f_trace_lines = True
                    f = f.f_back
            raise _deadline_signal()

        signal.signal(signal.SIGALRM, handler)
        first = remaining if prev_due is None else min(remaining, prev_left)
        signal.setitimer(signal.ITIMER_REAL, max(first, 1e-4), _REPEAT)
        prev_trace = sys.gettrace()
        try:
            yield
        finally:
            state["armed"] = False
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, prev)
            if prev_due is not None and not state.get("prev_done"):  # the other alarm, re-armed
                signal.setitimer(signal.ITIMER_REAL, max(prev_due - time.monotonic(), 1e-4), prev_interval)
            if state["fired"] >= 2:
                sys.settrace(prev_trace)

    # ------------------------------------------------------------------ watchdog thread

    @contextmanager
    def _async(self, remaining: float) -> Iterator[None]:
        tid = threading.get_ident()
        with self._lock:
            self._armed_tid = tid
        self._ensure_watchdog()
        self._wake.set()
        try:
            yield
        finally:
            with self._lock:
                self._armed_tid = None
                _set_async_exc(tid, None)  # a signal sent but not yet delivered is withdrawn

    def _ensure_watchdog(self) -> None:
        if self._watchdog is not None and self._watchdog.is_alive():
            return
        self._watchdog = threading.Thread(target=self._watch, name="symseed-deadline", daemon=True)
        self._watchdog.start()

    def _watch(self) -> None:
        assert self.deadline is not None
        while not self._closed:
            self._wake.wait(max(min(self.deadline - time.monotonic(), _REPEAT), 0.01))
            self._wake.clear()
            if time.monotonic() < self.deadline:
                continue
            with self._lock:
                if self._armed_tid is not None:
                    _deadline_signal()  # recorded on the run, in case the step swallows it
                    _set_async_exc(self._armed_tid, DeadlineReached)
            time.sleep(_REPEAT)

    def close(self) -> None:
        self._closed = True
        self._wake.set()


def _engine_frame(frame: FrameType) -> bool:
    return frame.f_code.co_filename.startswith(tracer._ENGINE_PARTS)


def _set_async_exc(tid: int, exc: type | None) -> None:
    f = ctypes.pythonapi.PyThreadState_SetAsyncExc
    f.argtypes = (ctypes.c_ulong, ctypes.py_object)
    f.restype = ctypes.c_int
    f(ctypes.c_ulong(tid), ctypes.py_object(exc) if exc is not None else ctypes.py_object())
