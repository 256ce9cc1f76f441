"""The record of one concolic run: the decisions taken on symbolic conditions, in order."""

from __future__ import annotations

import os
import sys
from typing import Optional

from symseed.engine import terms as T
from symseed.engine.signals import PathTooDeep, Unsupported

_ENGINE_DIR = os.path.dirname(os.path.abspath(__file__))
_NUMPY_MARK = os.sep + "numpy" + os.sep


class Run:
    """Decisions of one execution of a step function on concolic inputs."""

    __slots__ = ("decisions", "max_depth")

    def __init__(self, max_depth: int) -> None:
        self.decisions: list[tuple[T.Term, bool]] = []
        self.max_depth = max_depth

    def branch(self, term: T.Term, outcome: bool) -> bool:
        if not term.variables():
            return outcome
        self.decisions.append((term, outcome))
        if len(self.decisions) > self.max_depth:
            raise PathTooDeep(f"more than {self.max_depth} decisions on one path")
        return outcome

    @property
    def key(self) -> tuple[bool, ...]:
        return tuple(o for _, o in self.decisions)


_CURRENT: Optional[Run] = None


def current() -> Optional[Run]:
    return _CURRENT


def activate(run: Optional[Run]) -> Optional[Run]:
    """Make ``run`` the current run; returns the previous one."""
    global _CURRENT
    prev = _CURRENT
    _CURRENT = run
    return prev


def branch(term: T.Term, outcome: bool) -> bool:
    run = _CURRENT
    if run is None:  # a proxy escaped its run (kept by user code): behave concretely
        return outcome
    return run.branch(term, outcome)


def user_location() -> tuple[Optional[str], Optional[int], str]:
    """File and line of the innermost frame outside the engine, and a note naming the nearest
    frame outside numpy too when the innermost one is inside numpy."""
    f = sys._getframe(1)
    first = None
    while f is not None:
        fn = f.f_code.co_filename
        if not os.path.abspath(fn).startswith(_ENGINE_DIR):
            if first is None:
                first = (fn, f.f_lineno)
                if _NUMPY_MARK not in fn:
                    return fn, f.f_lineno, ""
            elif _NUMPY_MARK not in fn:
                return first[0], first[1], f" (called from {fn}:{f.f_lineno})"
        f = f.f_back
    if first is not None:
        return first[0], first[1], ""
    return None, None, ""


def unsupported(what: str) -> Unsupported:
    fn, line, note = user_location()
    return Unsupported(what + note, fn, line)
