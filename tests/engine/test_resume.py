"""An explorer cut short by its deadline resumes where it stopped: the partitions it ends with
are those of a run never interrupted (what lets ``partition --timeout`` give each action its
share of the time first, then let the ones cut short go on)."""

from __future__ import annotations

import time

import pytest

import symseed
from symseed.engine.deadline import Interrupter
from symseed.engine.explorer import Counters, Explorer
from symseed.engine.libimpl import patched
from symseed.partitioning import as_vars
from symseed.solvers.worker import SolverProcess


def step(x, y, a):
    n = 0
    for t in (-0.5, 0.0, 0.5):
        if x > t:
            n += 1
        if y * y > t + 0.3:
            n += 2
    return n + (a if x + y > 0 else -a)


STATE = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}


class _PausingExplorer(Explorer):
    """Pauses before its ``at``-th goal, once (as its time share would, between two goals)."""

    at = 0

    def _out_of_budget(self) -> bool:
        self.at -= 1
        return self.at == 0 or super()._out_of_budget()


def _explorer(solver: SolverProcess, cls: type = Explorer, a: int = 1) -> Explorer:
    """Its runs are never interrupted (as under run_analysis, whose interrupter keeps the whole
    analysis' deadline while an explorer's pause is its share)."""
    return cls(lambda args: step(*args), as_vars(STATE, "state"), as_vars({"a": [1, 2]}, "action"),
               {"a": a}, symseed.Options(), solver, Counters(), None, interrupter=Interrupter(None))


def _leaves(ex: Explorer) -> dict:
    return {k: (leaf.witness, leaf.returns) for k, leaf in ex.leaves.items()}


@pytest.mark.parametrize("at", [1, 2, 5, 9])
def test_a_paused_explorer_resumes_to_what_an_uninterrupted_one_finds(at):
    """Partitions, witnesses, unknowns and infeasible goals alike, whatever ran in between
    (another explorer's queries on the same solver)."""
    solver, other = SolverProcess(deadline=None), SolverProcess(deadline=None)
    try:
        with patched([globals()]):
            whole = _explorer(other)
            whole.explore()
            cut = _explorer(solver, _PausingExplorer)
            cut.at = at  # type: ignore[attr-defined]
            cut.explore()
            assert cut.truncated and len(cut.leaves) < len(whole.leaves)
            _explorer(solver, a=2).explore()  # another stream on the same solver, in between
            cut.explore()
    finally:
        solver.close()
        other.close()
    assert not whole.truncated and not cut.truncated
    assert len(whole.leaves) >= 8
    assert _leaves(cut) == _leaves(whole)
    assert cut.unknown == whole.unknown == []
    assert cut.counters.infeasible == whole.counters.infeasible


def slow_first(x, a):
    """Action 1: 41 paths, each run sleeping 50 ms (with its replay, about 4 s in all);
    action 2: 3 paths at once."""
    if a == 1:
        time.sleep(0.05)
        for t in range(40):
            if x < t / 20 - 1 + 0.05:
                return t
        return -1
    return 0 if x > 0.5 else (1 if x > -0.5 else 2)


def test_every_action_gets_its_share_of_a_short_timeout():
    """Taken in order, action 1 would spend the whole second and action 2 would get nothing;
    with a share each, action 2 is finished and action 1 goes on to the deadline."""
    r = symseed.partition(slow_first, {"x": (-1.0, 1.0)}, {"a": [1, 2]}, timeout=1.5)
    by_action = {a: sum(1 for p in r.partitions if p.action["a"] == a) for a in (1, 2)}
    assert r.truncated
    assert by_action[2] == 3
    assert 1 <= by_action[1] < 41
