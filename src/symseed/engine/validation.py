"""Validation: the replay of each new leaf's witness, which must follow its path again, return
(or raise) as the plain program does, and satisfy the path condition in exact arithmetic."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from symseed.engine.concolic import concrete, fmt_action, fmt_point
from symseed.engine.literals import SimpleHold
from symseed.engine.raises import Raised
from symseed.engine.signals import DeadlineReached
from symseed.engine.tree import LeafRecord
from symseed.errors import EngineLimitError, NondeterminismError
from symseed.solvers.evaluate import exact_delta

if TYPE_CHECKING:
    from symseed.engine.explorer import Explorer

__all__ = ["LeafValidator"]


class LeafValidator:
    """Replays the witnesses of one explorer's leaves (its runner, box, counters and grids)."""

    def __init__(self, explorer: Explorer) -> None:
        self.ex = explorer
        self._simple_hold = SimpleHold()

    def validate(self, leaf: LeafRecord, concolic: bool = True, out: Any = None
                 ) -> tuple[str, float, Any]:
        """Replay the witness (again concolically, unless ``concolic`` is False: must take the
        same path, and raise what it raised; and with plain values: what it returns, or for a
        raising path what the plain program raises, which sets ``leaf.raised``). Returns
        (status, delta, returns). When the deadline interrupts a replay, ``returns`` are those
        of the exploring run (counted in ``unvalidated``; ``out``: what it returned, when
        ``leaf.returns`` is None)."""
        ex = self.ex
        ex.space.check_inside(leaf.witness)
        run, _out, cut = ex.run(leaf.witness) if concolic else (None, None, None)
        returns = None
        if isinstance(cut, DeadlineReached):
            ex.counters.unvalidated += 1
            returns = self._run_returns(leaf, out)
        elif run is not None and (run.key != leaf.key or cut is not None
                                  or _kind(run.raised) != _kind(leaf.raised)):
            how = ("took a different path" if run.key != leaf.key or cut is not None else
                   f"{_ended(run.raised)} where the run that found it {_ended(leaf.raised)}")
            raise NondeterminismError(
                "the step function is not deterministic: replaying the witness "
                f"{fmt_point(leaf.witness)}{fmt_action(ex.fixed_action)} {how}")
        else:
            try:
                returns = self._replay_plain(leaf)
            except DeadlineReached:
                ex.counters.unvalidated += 1
                returns = self._run_returns(leaf, out)
        # the path's literals are checked in exact arithmetic
        if self._simple_hold(leaf.literals, leaf.witness) or self._holds_on_grid(leaf):
            return "sat", 0.0, returns
        holds, delta = exact_delta(list(leaf.literals), leaf.witness)
        return ("sat" if holds else "delta-sat"), (0.0 if holds else delta), returns

    @staticmethod
    def _run_returns(leaf: LeafRecord, out: Any) -> Any:
        """What the run that found the leaf returned (plain values)."""
        return leaf.returns if leaf.returns is not None else concrete(out)

    def _holds_on_grid(self, leaf: LeafRecord) -> bool:
        """Whether the integer grid of the strategies (if any) shows the leaf's condition
        holding at its witness, in exact integer arithmetic."""
        grid = self.ex.search.grids.get(self.ex.space.box.names)
        return grid is not None and grid.holds_at(leaf.key, leaf.literals, leaf.witness,
                                                  self.ex.exact_checks)

    def _replay_plain(self, leaf: LeafRecord) -> Any:
        """What the step returns at the leaf's witness on plain values. A raising leaf must
        raise there too, the same type: its ``raised`` becomes the plain program's."""
        ex = self.ex
        out, exc = ex.plain_run(leaf.witness)
        if leaf.raised is None:
            if exc is not None:
                ex._raise_step_error(exc, _replayed(leaf))
            return out
        if exc is None:
            raise EngineLimitError(
                f"symseed's engine followed the step function to a raise of {leaf.raised.site} "
                f"on the state {fmt_point(leaf.witness)}{fmt_action(ex.fixed_action)}, but "
                "run on plain values it returned: the engine does not follow this step "
                "faithfully, and no result is claimed")
        got = ex.target_error(exc, _replayed(leaf))
        if got.type != leaf.raised.type:
            raise EngineLimitError(
                f"symseed's engine followed the step function to a raise of {leaf.raised.site} "
                f"on the state {fmt_point(leaf.witness)}{fmt_action(ex.fixed_action)}, but "
                f"run on plain values it raised {got.site}: the engine does not follow this "
                "step faithfully, and no result is claimed")
        leaf.raised = got
        return None


def _replayed(leaf: LeafRecord) -> str:
    return f"when replayed on its witness {fmt_point(leaf.witness)}"


def _kind(raised: Raised | None) -> str | None:
    return None if raised is None else raised.type


def _ended(raised: Raised | None) -> str:
    return "returned" if raised is None else f"raised {raised.type}"
