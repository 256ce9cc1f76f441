"""Engine control-flow signals.

They derive from ``BaseException`` (as CrossHair's do) so that a step function's
``except Exception`` cannot swallow them. A step's bare ``except:`` or ``except BaseException:``
still can: every signal is therefore also recorded on the run that raised it (see
:class:`symseed.engine.tracer.Run`), and the explorer treats a run whose signal did not come back
as refused (:class:`Unsupported`) or cut (the others), never as a path.
"""

from __future__ import annotations


class EngineSignal(BaseException):
    """Root of the engine's control-flow signals."""


class PathTooDeep(EngineSignal):
    """The run took more decisions than the depth bound allows (an unbounded symbolic loop?)."""


class DeadlineReached(EngineSignal):
    """The analysis' wall-clock deadline (``timeout``) passed while the step function ran."""

    def __init__(self, what: str = "the deadline (timeout) passed while the step function ran") -> None:
        super().__init__(what)


class Unsupported(EngineSignal):
    """The step function did something the engine cannot follow; carries the location.

    Converted to :class:`symseed.errors.UnsupportedConstruct` by the explorer. A signal, not an
    ``Exception``, so that user code cannot catch it and go on with a silently concrete value.
    """

    def __init__(self, what: str, filename: str | None, lineno: int | None) -> None:
        super().__init__(what)
        self.what = what
        self.filename = filename
        self.lineno = lineno
