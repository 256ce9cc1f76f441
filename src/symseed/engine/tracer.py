"""The record of one concolic run: the decisions taken on symbolic conditions, in order."""

from __future__ import annotations

import os
import sys
from types import FrameType
from typing import Any, TypeGuard

from symseed.core import terms as T
from symseed.engine.raises import Raised
from symseed.engine.signals import EngineSignal, PathTooDeep, Unsupported

_PKG_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: frames in these files are the engine's own, not the user's
_ENGINE_PARTS = tuple(os.path.join(_PKG_DIR, p) for p in ("engine", "solvers", "targets.py",
                                                           "partitioning", "cli.py"))
_NUMPY_MARK = os.sep + "numpy" + os.sep


class Run:
    """Decisions of one execution of a step function on concolic inputs."""

    __slots__ = ("decisions", "max_depth", "signal", "cut_at", "draws", "fixed", "raised",
                 "plain_pins")

    def __init__(self, max_depth: int, plain_pins: bool = False) -> None:
        self.decisions: list[tuple[T.Term, bool | Pin]] = []
        #: the random draws of this run, in order: name -> value (they are inputs of the path)
        self.draws: dict[str, Any] = {}
        #: integer variables pinned to one value on this path: a later condition on these alone
        #: is decided by the pin, so it is not a decision of its own (Taxi's decode(s) after P[s])
        self.fixed: set[str] = set()
        self.max_depth = max_depth
        #: the first engine signal raised during this run: if the step swallows it (a bare
        #: ``except:``), the explorer still sees it when the step returns
        self.signal: EngineSignal | None = None
        #: number of decisions when the first signal was raised (later ones are not the path's)
        self.cut_at: int | None = None
        #: the exception the step raised at the end of this path (its own, in its own code)
        self.raised: Raised | None = None
        #: a variable's proxy, once pinned, computes with plain operands as plain values
        #: (:class:`~.proxy.PinnedNum`): only terms of the path are kept, not those of values
        #: the pin decided
        self.plain_pins = plain_pins

    def raise_signal(self, sig: EngineSignal) -> EngineSignal:
        """Record ``sig`` (the first one wins) and return it, for the caller to raise."""
        if self.signal is None:
            self.signal = sig
            self.cut_at = len(self.decisions)
        return sig

    def branch(self, term: T.Term, outcome: bool) -> bool:
        vs = term._vars  # (computed once per term)
        if vs is None:
            vs = term.variables()
        if not vs or (self.fixed and vs <= self.fixed):
            return outcome
        self.decisions.append((term, outcome))
        if len(self.decisions) > self.max_depth:
            raise self.raise_signal(PathTooDeep(f"more than {self.max_depth} decisions on one path"))
        return outcome

    def pin(self, term: T.Term, value: int) -> bool:
        """A multi-way decision: the integer term ``term`` takes ``value`` on this run. Whether
        ``term`` is a variable whose proxy may now compute plainly (``plain_pins``)."""
        vs = term._vars  # (computed once per term)
        if vs is None:
            vs = term.variables()
        if not vs:
            return False
        if not (self.fixed and vs <= self.fixed):
            self.decisions.append((term, pin_outcome(value)))
            if term.op == "var":
                self.fixed.add(term.args[0])
            if len(self.decisions) > self.max_depth:
                raise self.raise_signal(PathTooDeep(f"more than {self.max_depth} decisions on one path"))
        return self.plain_pins and term.op == "var"

    @property
    def key(self) -> tuple[bool | Pin, ...]:
        return tuple(o for _, o in self.decisions)


#: the outcome of a multi-way decision: ``("=", value)``, the value an integer term took (a
#: tuple, so that it never equals a boolean outcome in a path key). A plain tuple of a string
#: and an int, not an object of a class of its own: a path key of booleans and pins then holds
#: nothing the garbage collector tracks, and Python stops tracking the key itself (a tree keeps
#: a path key per leaf, and the strategies' goals build their prefixes, which every full
#: collection would walk otherwise)
Pin = tuple[str, int]


def pin_outcome(value: int) -> Pin:
    """The outcome "the integer took ``value``"."""
    return ("=", int(value))


def is_pin(outcome: object) -> TypeGuard[Pin]:
    """Whether a decision's outcome is a pin (not a boolean, not :data:`OTHER`)."""
    return isinstance(outcome, tuple) and outcome[1] is not None


#: the outcome "some value not yet seen" of a multi-way decision, as a frontier target
OTHER = ("=", None)


def outcome_literal(term: T.Term, outcome: object) -> T.Term:
    if isinstance(outcome, tuple):
        return T.mk_cmp("eq", term, T.mk_const(outcome[1]))
    return T.literal(term, bool(outcome))


_CURRENT: Run | None = None


def current() -> Run | None:
    return _CURRENT


def activate(run: Run | None) -> Run | None:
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


def pin(term: T.Term, value: int) -> bool:
    """Record a pin on the current run (:meth:`Run.pin`); False outside a run."""
    run = _CURRENT
    if run is None:
        return False
    return run.pin(term, value)


#: absolute file name -> whether it is the engine's (a relative one depends on the directory)
_ENGINE_FILES: dict[str, bool] = {}


def _in_engine(fn: str) -> bool:
    got = _ENGINE_FILES.get(fn)
    if got is None:
        got = os.path.abspath(fn).startswith(_ENGINE_PARTS)
        if os.path.isabs(fn):
            _ENGINE_FILES[fn] = got
    return got


def user_location() -> tuple[str | None, int | None, str]:
    """File and line of the innermost frame outside the engine, and a note naming the nearest
    frame outside numpy too when the innermost one is inside numpy."""
    f: FrameType | None = sys._getframe(1)
    first = None
    known = _ENGINE_FILES
    while f is not None:
        fn = f.f_code.co_filename
        engine = known.get(fn)
        if not (_in_engine(fn) if engine is None else engine):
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
    """The signal for a construct the engine cannot follow, at the user's file and line; recorded
    on the current run so that a step that swallows it is still refused."""
    fn, line, note = user_location()
    sig = Unsupported(what + note, fn, line)
    run = _CURRENT
    if run is not None:
        run.raise_signal(sig)
    return sig
