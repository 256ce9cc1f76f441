"""The progress of a sweep on stderr: a rich progress bar on a terminal, one line per
finished run otherwise."""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.progress import Progress, TaskID


class RunProgress:
    """A rich progress bar on a terminal; one line per finished run otherwise (for logs)."""

    def __init__(self, total: int, skipped: int, bar: bool) -> None:
        self.total, self.skipped, self.bar = total, skipped, bar
        self.done = 0
        self.derived = 0
        self.t0 = time.time()
        self._progress: Progress | None = None
        self._task: TaskID | None = None

    def __enter__(self) -> RunProgress:
        if self.bar:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._progress = Progress(
                TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TextColumn("elapsed"),
                TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(),
                transient=False)
            self._progress.start()
            self._task = self._progress.add_task("runs", total=self.total, completed=self.skipped)
        else:
            print(f"sweep: {self.total} runs, {self.skipped} already done, "
                  f"{self.total - self.skipped} to run", file=sys.stderr, flush=True)
        return self

    def advance(self, run_id: str, seconds: float) -> None:
        self.done += 1
        if self._progress is not None and self._task is not None:
            self._progress.advance(self._task)
            return
        elapsed = time.time() - self.t0
        left = self.total - self.skipped - self.done - self.derived
        eta = elapsed / self.done * left
        print(f"[{self.skipped + self.done + self.derived}/{self.total}] {run_id} ({seconds:.1f} s)  "
              f"elapsed {_hms(elapsed)}  left ~{_hms(eta)}", file=sys.stderr, flush=True)

    def derive(self, run_id: str, twin: str) -> None:
        """Run ``run_id`` is done without training: its record was written from ``twin``'s."""
        self.derived += 1
        self._say(f"[{self.skipped + self.done + self.derived}/{self.total}] {run_id}: "
                  f"results of {twin} (its base never acts at p_seed 1)")

    def fail(self, run_id: str, error: BaseException) -> None:
        self.done += 1
        self._say(f"run {run_id} FAILED: {type(error).__name__}: {error}")

    def _say(self, msg: str) -> None:
        """One more run accounted for, with a line about it."""
        if self._progress is not None and self._task is not None:
            self._progress.advance(self._task)
            self._progress.console.print(msg)
        else:
            print(msg, file=sys.stderr, flush=True)

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.stop()


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}"
