"""Concolic runs of a step function on concrete inputs, without a solver.

A :class:`ConcolicRunner` runs the step once on given inputs: float64 values exactly as the
program computes them, plus the record of every decision it takes (:class:`~.tracer.Run`). The
:class:`~.explorer.Explorer` is one (it adds the search); :class:`PathRunner` uses runs alone to
tell which path concrete inputs take, the basis of classifying inputs by partition.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NoReturn, Protocol

import numpy as np

from symseed.core import terms as T
from symseed.engine import tracer
from symseed.engine.deadline import Interrupter
from symseed.engine.libimpl import patched, randomlib
from symseed.engine.proxy import SymBool, SymNum, make_var
from symseed.engine.raises import Raised, target_raise
from symseed.engine.signals import EngineSignal, Unsupported
from symseed.engine.spec import Options, Var
from symseed.errors import EngineLimitError, StepFunctionError, SymseedError, UnsupportedConstruct

Point = dict[str, Any]
Key = tuple[object, ...]  # a path: decision outcomes, booleans or Pin values
#: an assignment as a hashable key: (name, value) pairs, sorted (:func:`values_key`)
ValuesKey = tuple[tuple[str, object], ...]


class CountsRuns(Protocol):
    """Where runs are counted (the explorer's :class:`~.explorer.Counters`, a :class:`RunCount`)."""

    runs: int


@dataclass
class RunCount:
    runs: int = 0


class ConcolicRunner:
    """Runs one step function for one assignment of its enumerated variables (``fixed_action``:
    enumerated state and action values alike)."""

    #: a variable's proxy computes plainly once pinned (:class:`~.proxy.PinnedNum`): the path's
    #: decisions are the same, the terms of values that only the pin decides are not made
    #: (False: every value keeps its term, as the k-step seeds' next states need)
    plain_pins = True

    def __init__(self, call: Callable[[list[Any]], Any], state: Sequence[Var],
                 action: Sequence[Var], fixed_action: dict[str, Any], options: Options,
                 counters: CountsRuns, interrupter: Interrupter) -> None:
        self.call = call
        self.state = list(state)
        self.action = list(action)
        self.fixed_action = fixed_action
        self.symbolic = [v for v in self.state + self.action if v.symbolic]
        self.options = options
        self.counters = counters
        self.interrupter = interrupter
        #: the random draws met so far (inputs too: name -> variable over the draw's support)
        self.draw_vars: dict[str, Var] = {}
        #: per argument of the step, in order: its name, whether it is symbolic, an integer
        self._args = [(v.name, v.symbolic, v.type == "int") for v in self.state + self.action]

    def _sync_draws(self) -> None:
        """Called after every run, once the draws it met are in ``draw_vars``."""

    def args_for(self, point: Point, symbolic: bool) -> list[Any]:
        args: list[Any] = []
        for name, sym, integer in self._args:
            if not sym:
                args.append(self.fixed_action[name])
            elif symbolic:
                args.append(make_var(name, T.INT if integer else T.REAL, point[name]))
            else:
                args.append(int(point[name]) if integer else float(point[name]))
        return args

    def run(self, point: Point) -> tuple[tracer.Run, Any, BaseException | None]:
        """One concolic run. Returns the run, what the step returned (plain values), and the
        signal that cut it (PathTooDeep, DeadlineReached) if any, even when the step swallowed
        it. A step that raises ends its path there: ``run.raised`` says what and where (the
        step returned None). Unsupported constructs (swallowed or not) are raised, and so is
        an exception that is not the target's own (:func:`target_error`)."""
        self.counters.runs += 1
        run = tracer.Run(self.options.max_depth, self.plain_pins)
        args = self.args_for(point, symbolic=True)
        out: Any = None
        failure: Exception | None = None
        prev = tracer.activate(run)
        draws = randomlib.DrawSource(dict(point), True, self.draw_vars)
        prev_draws = randomlib.activate(draws)
        try:
            try:
                out = self.interrupter.call(self.call, args)
            finally:
                tracer.activate(prev)
                randomlib.activate(prev_draws)
                run.draws = {n: draws.values[n] for n in draws.used}
                self._sync_draws()
        except EngineSignal as e:
            run.raise_signal(e)
        except Exception as e:  # noqa: BLE001 - the step's own error, unless the engine's
            failure = e
        sig = run.signal
        if sig is not None:  # raised during the run: the run ends there, whatever the step did
            if isinstance(sig, Unsupported):
                raise UnsupportedConstruct(sig.what, sig.filename, sig.lineno) from None
            del run.decisions[run.cut_at:]
            return run, None, sig
        if failure is not None:
            run.raised = self.target_error(failure, f"on the state {fmt_point(point)}")
        return run, out, None

    def target_error(self, e: Exception, where: str) -> Raised:
        """The step's exception ``e`` as the end of a path, when it is the target's own;
        otherwise (symseed's error, the engine's limit, no frame of the target's code on its
        traceback) it is raised as symseed's."""
        got = None if _engine_fault(e) else target_raise(e)
        if got is None:
            self._raise_own_error(e, where)
        return got

    def _raise_own_error(self, e: BaseException, where: str) -> NoReturn:
        if isinstance(e, SymseedError):
            raise e
        tb = "".join(traceback.format_exception(type(e), e, e.__traceback__))
        raise EngineLimitError(
            f"symseed's engine failed with {type(e).__name__} while following the step "
            f"function {where}{fmt_action(self.fixed_action)}: {e}", tb) from None

    def _raise_step_error(self, e: BaseException, where: str) -> NoReturn:
        """The step raised where the engine's run of the same path returned."""
        tb = "".join(traceback.format_exception(type(e), e, e.__traceback__))
        raise StepFunctionError(
            f"the step function raised {type(e).__name__} {where}{fmt_action(self.fixed_action)}",
            tb) from None


class PathRunner:
    """The path a step function takes on concrete inputs: one concolic run, no solver.

    ``path(inputs)`` takes one mapping with a value for every variable (state, action, and the
    random draws it should feed back; enumerated variables included) and returns the run's
    decision outcomes and whether the run was cut (``Options.max_depth``) before it returned.
    ``plain_pins``: :attr:`ConcolicRunner.plain_pins` of its runs.
    """

    def __init__(self, call: Callable[[list[Any]], Any], state: Sequence[Var],
                 action: Sequence[Var], module_globals: Sequence[dict[str, Any]],
                 options: Options | None = None, plain_pins: bool = True) -> None:
        self.call = call
        self.plain_pins = plain_pins
        self.state = tuple(state)
        self.action = tuple(action)
        self.module_globals = list(module_globals)
        self.options = options or Options()
        self.enumerated = tuple(v.name for v in self.state + self.action if not v.symbolic)
        self._runners: dict[ValuesKey, ConcolicRunner] = {}
        self.counter = RunCount()

    @property
    def runs(self) -> int:
        return self.counter.runs

    def fixed_of(self, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """The values of the enumerated variables in ``inputs``."""
        return {n: inputs[n] for n in self.enumerated}

    def path(self, inputs: Mapping[str, Any]) -> tuple[Key, bool]:
        run, _out, cut = self.run(inputs)
        return run.key, cut is not None

    def run(self, inputs: Mapping[str, Any]) -> tuple[tracer.Run, Any, BaseException | None]:
        """The concolic run on ``inputs`` (:meth:`ConcolicRunner.run`), the step's modules
        patched with the engine's models."""
        fixed = self.fixed_of(inputs)
        k = values_key(fixed)
        runner = self._runners.get(k)
        if runner is None:
            runner = ConcolicRunner(self.call, self.state, self.action, fixed, self.options,
                                    self.counter, Interrupter(None))
            runner.plain_pins = self.plain_pins
            self._runners[k] = runner
        with patched(self.module_globals):
            return runner.run(dict(inputs))


#: the types :func:`concrete` returns as they are
_PLAIN = frozenset({int, float, bool, str, type(None), np.int64, np.float64, np.bool_})


def concrete(x: Any) -> Any:
    """``x`` with every proxy replaced by its concrete value (what the plain program returns)."""
    tx = type(x)
    if tx in _PLAIN:
        return x
    if tx is SymNum or tx is SymBool:
        return x.c
    if tx is np.ndarray and x.dtype.kind != "O":
        return x
    return _concrete(x)


def _concrete(x: Any) -> Any:
    if isinstance(x, (SymNum, SymBool)):
        return x.c
    if isinstance(x, tuple):
        return tuple(concrete(e) for e in x)
    if isinstance(x, list):
        return [concrete(e) for e in x]
    if isinstance(x, dict):
        return {k: concrete(v) for k, v in x.items()}
    if isinstance(x, np.ndarray) and x.dtype == object:
        flat = [concrete(e) for e in x.ravel().tolist()]
        try:
            return np.array(flat).reshape(x.shape)
        except (ValueError, TypeError):
            return x
    return x


def values_key(values: Mapping[str, Any]) -> ValuesKey:
    """A hashable key of an assignment, numpy scalars as plain numbers."""
    return tuple(sorted((k, v.item() if isinstance(v, np.generic) else v) for k, v in values.items()))


def _engine_fault(e: BaseException) -> bool:
    """Whether ``e`` (raised during a run) is the engine's own limit rather than the step's
    error: a RecursionError or MemoryError whose innermost frames are a deep stack of symseed's
    engine frames (a step's own runaway recursion has the step's frames there)."""
    if not isinstance(e, (RecursionError, MemoryError)):
        return False
    frames = []
    tb = e.__traceback__
    while tb is not None:
        frames.append(tb.tb_frame.f_code.co_filename)
        tb = tb.tb_next
    inner = 0
    for fn in reversed(frames):
        if not fn.startswith(tracer._ENGINE_PARTS):
            break
        inner += 1
    return inner >= 20 or isinstance(e, MemoryError) and inner > 0


def fmt_point(point: Mapping[str, Any]) -> str:
    return "(" + ", ".join(f"{k}={v!r}" for k, v in point.items()) + ")"


def fmt_action(action: Mapping[str, Any]) -> str:
    if not action:
        return ""
    return " with action " + ", ".join(f"{k}={v!r}" for k, v in action.items())
