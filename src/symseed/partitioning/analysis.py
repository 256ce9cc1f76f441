"""The analysis: every feasible path of a step function over the given bounds."""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Mapping
from typing import Any

from symseed.engine.collector import older_objects_frozen
from symseed.engine.deadline import Interrupter
from symseed.engine.enumeration import enumerates
from symseed.engine.explorer import Counters, Explorer
from symseed.engine.finite_reach import ExactChecks
from symseed.engine.libimpl import patched
from symseed.engine.spec import Options, Var
from symseed.errors import EngineLimitError
from symseed.partitioning.paths import FrozenDict, Partition, Stats, UnknownPath
from symseed.partitioning.result import Partitioning
from symseed.solvers.worker import SolverProcess


def run_analysis(call: Callable[[list[Any]], Any], svars: tuple[Var, ...], avars: tuple[Var, ...],
                 options: Options, label: str, module_globals: list[dict[str, Any]],
                 on_progress: Callable[[int, float], None] | None = None) -> Partitioning:
    """Every feasible path of ``call(state + action)`` over the variables' bounds (what
    :func:`symseed.partition` and :func:`~symseed.partitioning.partition_target` run)."""
    t0 = time.monotonic()
    deadline = t0 + options.timeout if options.timeout is not None else None
    counters = Counters()
    enumerated = [v for v in svars + avars if not v.symbolic]  # explored once per value
    combos = list(itertools.product(*(v.values or () for v in enumerated)))
    enumerate_box = enumerates(options, svars + avars, len(combos))
    count = _PathCount(options.max_paths, on_progress, t0)
    solver = SolverProcess(deadline=deadline)
    interrupter = Interrupter(deadline)
    exact_checks = ExactChecks()  # (explorers of actions that change nothing share witnesses)

    def explorer(fixed: dict[str, Any]) -> Explorer:
        return Explorer(call, svars, avars, fixed, options, solver, counters, deadline,
                        count.found, count.within_budget, interrupter, enumerate_box,
                        exact_checks)

    try:
        with patched(module_globals), older_objects_frozen():
            explorers: list[Explorer] = []
            assignments = [{v.name: val for v, val in zip(enumerated, combo)} for combo in combos]
            truncated = _explore(explorers, assignments, explorer, solver, deadline, count)
            partitions, unknown = _paths_of(explorers, svars, avars)
            for ex in explorers:
                ex.tree.release()
    except RecursionError as e:  # outside a run of the step: always the engine's own limit
        import traceback

        raise EngineLimitError(
            "symseed's engine hit Python's recursion limit on this step function's terms "
            f"(a deeply nested condition?): {e}",
            "".join(traceback.format_exception(type(e), e, e.__traceback__))) from None
    finally:
        interrupter.close()
        kills = solver.kills
        solver.close()
    covered = sum(ex.enumerated_inputs for ex in explorers)
    stats = Stats(paths=len(partitions), solver_calls=counters.solver_calls + counters.cvc5_calls,
                  seconds=time.monotonic() - t0, runs=counters.runs,
                  numeric_searches=counters.numeric_searches, cvc5_calls=counters.cvc5_calls,
                  solver_kills=kills, rounding_unverified=counters.rounding_unverified,
                  unvalidated=counters.unvalidated, interval_searches=counters.interval_searches,
                  interval_refuted=counters.interval_refuted,
                  mode="enumerated" if covered else "symbolic", enumerated_inputs=covered)
    return Partitioning(label, svars, avars, tuple(partitions), tuple(unknown),
                        counters.infeasible, truncated, stats, call, tuple(module_globals), options,
                        _draws(explorers))


class _PathCount:
    """The paths found so far: each reported to ``on_progress``, their number held to
    ``max_paths``."""

    def __init__(self, max_paths: int | None, on_progress: Callable[[int, float], None] | None,
                 t0: float) -> None:
        self.max_paths = max_paths
        self.on_progress = on_progress
        self.t0 = t0
        self.n = 0

    def found(self) -> None:
        self.n += 1
        if self.on_progress is not None:
            self.on_progress(self.n, time.monotonic() - self.t0)

    def within_budget(self) -> bool:
        return self.max_paths is None or self.n < self.max_paths


def _explore(explorers: list[Explorer], assignments: list[dict[str, Any]],
             explorer: Callable[[dict[str, Any]], Explorer], solver: SolverProcess,
             deadline: float | None, count: _PathCount) -> bool:
    """Explore each assignment of the enumerated variables (into ``explorers``), each given an
    equal share of the time left; then those their share cut short go on in turn, to the
    deadline; then their deferred branches are settled. Whether the analysis was cut short
    (the path budget, the deadline)."""
    truncated = False
    for fixed in assignments:
        ex = explorer(fixed)
        if not count.within_budget() or (deadline is not None and time.monotonic() > deadline):
            truncated = True
            break
        if deadline is not None:  # an equal share of what is left, then the rest
            ex.pause_at = time.monotonic() + (deadline - time.monotonic()) / (len(assignments) - len(explorers))
        ex.explore()
        explorers.append(ex)
        if not ex.truncated:
            solver.forget(ex.stream)
    for ex in explorers:  # those their share cut short go on in turn, to the deadline
        if ex.truncated and deadline is not None and count.within_budget() and time.monotonic() < deadline:
            ex.pause_at = None
            ex.explore()
            solver.forget(ex.stream)
    truncated |= any(ex.truncated for ex in explorers)
    for ex in explorers:
        ex.settle_deferred()
    return truncated


def _paths_of(explorers: list[Explorer], svars: tuple[Var, ...], avars: tuple[Var, ...]
              ) -> tuple[list[Partition], list[UnknownPath]]:
    """The partitions (numbered in order: explorer by explorer, each's leaves by path) and the
    unknown paths the explorers found."""
    action_names = {v.name for v in avars}
    partitions: list[Partition] = []
    unknown: list[UnknownPath] = []
    names = {v.name for v in svars + avars}
    for ex in explorers:
        leaves = sorted(ex.leaves.values(), key=lambda l: l.key)
        actions = _actions_of(ex.fixed_action, action_names)  # (a frozen dict: one for all)
        for leaf in leaves:
            if leaf.checked is not None:  # validated when found
                status, delta, returns = leaf.checked
            else:
                status, delta, returns = "sat", 0.0, leaf.returns
            partitions.append(Partition(len(partitions), actions, leaf.literals, status, delta,
                                        _witness(svars, avars, names, ex.fixed_action,
                                                 leaf.witness),
                                        returns, leaf.key, raises=leaf.raised))
        for u in ex.unknown:
            unknown.append(UnknownPath(
                _actions_of(ex.fixed_action, action_names), u.literals, u.reason, u.key,
                FrozenDict({k: v for k, v in ex.fixed_action.items() if k not in action_names})))
    return partitions, unknown


def _draws(explorers: list[Explorer]) -> tuple[Var, ...]:
    """The random draws of every explorer's runs, each once, in their order on a run."""
    draws: dict[str, Var] = {}
    for ex in explorers:
        for name, v in ex.draw_vars.items():
            draws.setdefault(name, v)
    return tuple(draws[n] for n in sorted(draws, key=_draw_order))


def _draw_order(name: str) -> tuple[int, str]:
    """Draws by their order on a run (``draw3_...`` after ``draw2_...``), then by name."""
    head = name.split("_", 1)[0][4:]
    return (int(head) if head.isdigit() else 0, name)


def _actions_of(fixed: Mapping[str, Any], action_names: set[str]) -> FrozenDict:
    return FrozenDict({k: v for k, v in fixed.items() if k in action_names})


def _witness(svars: tuple[Var, ...], avars: tuple[Var, ...], names: set[str],
             fixed: Mapping[str, Any], solved: Mapping[str, Any]) -> FrozenDict:
    """The state (enumerated values included) and the symbolic action values, in order, then
    the random draws (``names``: the state's and action's)."""
    out = {}
    for v in svars:
        out[v.name] = fixed[v.name] if not v.symbolic else solved[v.name]
    for v in avars:
        if v.symbolic:
            out[v.name] = solved[v.name]
    for k, x in solved.items():  # the path's random draws, in the order they were made
        if k not in names:
            out[k] = x
    return FrozenDict(out)


