"""The solver chain, the strategy of last resort for every goal: z3 over the reals (its model
and float neighbours run), then for an abstracted or undecided condition interval contraction,
points of the contracted box and z3 with interval-refined function ranges, then the numeric
search, and finally cvc5's proof. A condition infeasible over the reals goes on to the float64
checks (float shadows, a witness search, bit-exact float64), since rounding can make a
real-infeasible path feasible. Also the block query that closes a run of goals at once after one
was proved infeasible (:func:`close_block`)."""

from __future__ import annotations

import itertools

from symseed.core import terms as T
from symseed.engine.concolic import Point, fmt_point
from symseed.engine.literals import abstracted, below_any, has_float_arith
from symseed.engine.reach import (
    Done,
    PathCondition,
    Search,
    contracted_empty,
    numeric_search,
    try_around,
    try_contracted,
)
from symseed.engine.tracer import OTHER
from symseed.engine.tree import Goal
from symseed.solvers import numeric
from symseed.solvers.worker import SolverAnswer

#: path conditions with more nodes than this get no bit-exact float64 check (z3 bit-blasts
#: every operation: seconds for a few dozen, hopeless for thousands)
_MAX_FP_NODES = 300

#: goals that one query may close together (``close_block``)
_MIN_BLOCK = 2


def solve(search: Search, goal: Goal, path: PathCondition) -> Done:
    """The whole chain (the module's docstring): always decides the goal's turn."""
    search.counters.solver_calls += 1
    ans = search.solver.check(path.lits, search.options.solver_timeout)
    if search.late():
        return Done()
    if ans.status == "unknown" and ("timeout" in ans.reason or "canceled" in ans.reason
                                    or "resource" in ans.reason):
        search.struggling = True
    if ans.status == "unsat":
        return infeasible_in_floats(search, goal, path, searched=False)
    hint: Point | None = None
    if ans.status == "sat":
        hint = search.space.point_from_model(ans.model)
        if (done := search.over(try_around(search, hint, goal, 6), goal)) is not None:
            return done
    if ans.abstracted or ans.status == "unknown":
        done, refined = _refine(search, goal, path)
        if done is not None:
            return done
        if refined is not None:
            hint = refined
    if (done := search.over(numeric_search(search, path.literals, goal, hint), goal)) is not None:
        return done
    reason = _unresolved_reason(search, ans, path.lits)
    if search.late():
        return Done()
    if reason is None:
        return infeasible_in_floats(search, goal, path, searched=True)
    search.tree.unknown_goal(goal, path.literals, reason)
    return Done()


def _refine(search: Search, goal: Goal, path: PathCondition) -> tuple[Done | None, Point | None]:
    """After an abstracted or undecided answer: interval contraction, points of the contracted
    box, and z3 with interval-refined function ranges. Returns the goal's turn if over, and the
    refined model as a point (the numeric search's hint) if there is one."""
    if contracted_empty(search, goal, path.literals):
        search.tree.infeasible(goal)
        return Done(), None
    if (done := search.over(try_contracted(search, goal, path.literals), goal)) is not None:
        return done, None
    search.counters.solver_calls += 1
    ref = search.solver.check_refined(path.lits, search.options.solver_timeout)
    if search.late():
        return Done(), None
    if ref.status == "unsat":
        return infeasible_in_floats(search, goal, path, searched=False), None
    if ref.status != "sat":
        return None, None
    hint = search.space.point_from_model(ref.model)
    return search.over(try_around(search, hint, goal, 6), goal), hint


def _unresolved_reason(search: Search, ans: SolverAnswer, lits: list[T.Term]) -> str | None:
    """None when cvc5 proves the condition infeasible; otherwise why it stays unknown."""
    if ans.status == "sat" and not ans.abstracted:
        return ("the exact solution has no float64 neighbour that follows the path "
                f"(model {fmt_point(search.space.point_from_model(ans.model))})")
    search.counters.cvc5_calls += 1
    opts = search.options
    c = search.solver.check_cvc5(lits, opts.cvc5_rlimit, opts.cvc5_timeout)
    if c.status == "unsat":
        return None
    z3_part = ans.reason if ans.status == "unknown" else "z3: sat after abstracting transcendental functions"
    cvc5_part = c.reason or f"cvc5: {c.status}"
    return f"no witness found by solving or numeric search ({z3_part}; {cvc5_part})"


# ---------------------------------------------------------------------- float64


def infeasible_in_floats(search: Search, goal: Goal, path: PathCondition, searched: bool) -> Done:
    """The path condition has no real solution; make sure no float64 run takes the path
    either (rounding can make a real-infeasible path feasible: ``x * 0.7 / 0.7 != x`` for a
    tenth of all x in [-1, 1]). First the float shadows (UNSAT: no float64 run takes it);
    then, unless ``searched`` already, a witness search over the program's float64
    arithmetic; what is neither is listed as unknown (``assume_real_arithmetic``: counted
    as infeasible in ``stats.rounding_unverified`` instead)."""
    tree, path_lits = search.tree, path.literals
    if not any(has_float_arith(l, search.float_arith) for l in path_lits) or (
            contracted_empty(search, goal, path_lits)):
        tree.infeasible(goal)
        return Done()
    search.counters.solver_calls += 1
    fl = search.solver.check_float(path.lits, search.options.solver_timeout, search.space.box_bounds)
    if search.late():
        return Done()
    if fl.status == "unsat":
        tree.infeasible(goal)
        return Done()
    hint: Point | None = None
    if fl.status == "sat":
        hint = search.space.point_from_model(fl.model)
        if (done := search.over(try_around(search, hint, goal, 64), goal)) is not None:
            return done
        reason = ("infeasible over the reals, but float64 rounding may make it feasible near "
                  f"{fmt_point(hint)} (no float64 witness found there")
    else:
        reason = f"infeasible over the reals; float64 rounding not ruled out ({fl.reason}"
    if search.options.assume_real_arithmetic:
        tree.infeasible(goal)
        search.counters.rounding_unverified += 1
        return Done()
    if not searched and (done := search.over(numeric_search(search, path_lits, goal, hint),
                                             goal)) is not None:
        return done
    return _bit_exact(search, goal, path, reason)


def _bit_exact(search: Search, goal: Goal, path: PathCondition, reason: str) -> Done:
    """The last float64 check: z3 over bit-exact float64 (not for large conditions)."""
    if len(T.postorder(path.literals)) > _MAX_FP_NODES:  # bit-blasting would not finish
        reason += "; too large for a bit-exact float64 check"
        search.tree.unknown_goal(goal, path.literals,
                                 reason + "; numeric search over float64 found no witness)")
        return Done()
    search.counters.solver_calls += 1
    ex = search.solver.check_fp(path.lits, search.options.solver_timeout)
    if search.late():
        return Done()
    if ex.status == "unsat":
        search.tree.infeasible(goal)
        return Done()
    if ex.status == "sat":
        got = try_around(search, search.space.point_from_model(ex.model), goal, 8)
        if (done := search.over(got, goal)) is not None:
            return done
        reason += "; a bit-exact float64 model did not replay"
    else:
        reason += f"; {ex.reason}"
    reason += "; numeric search over float64 found no witness)"
    search.tree.unknown_goal(goal, path.literals, reason)
    return Done()


# ---------------------------------------------------------------------- blocks of goals


def close_block(search: Search, goal: Goal) -> None:
    """After the solver proved ``goal`` infeasible: the goals just below it on the stack that
    branch off the same path higher up (a run's new decisions, deepest first) are often
    infeasible too (a deep loop's later decisions follow from its earlier ones). One query
    asks whether any input leaves the path at any of them; UNSAT (over the reals, then over
    float shadows) closes them all at once, which keeps a path of L decisions at O(1)
    queries instead of O(L). Otherwise the model's run settles one, or nothing changes and
    they are asked one by one as before."""
    tree, nodes = search.tree, goal.nodes
    block: list[Goal] = []
    for node in reversed(tree.stack):  # (those on the goal's prefix, shallower and shallower)
        d, outcome = node.depth, node.wanted
        if (outcome is OTHER or d >= goal.depth or nodes[d] is not node
                or (block and d >= block[-1].depth)):
            break
        g = Goal(node, outcome, nodes[:d + 1])
        if g.resolved():
            break
        block.append(g)
    if len(block) < _MIN_BLOCK or any(
            below_any(goal.literal_at(i), search.abstract, abstracted) for i in range(goal.depth)):
        return  # (a model of an abstraction seldom replays: there, one by one as before)
    work = [block]
    while work and not search.late():
        group = [g for g in work.pop() if not g.resolved()]
        if len(group) < 2:
            continue  # one goal: its own query, in DFS order
        got = _leave_query(search, goal, group)
        if got == "hit":  # a new path: the rest may be infeasible now
            work.append(group)
        elif got == "miss":  # split, to isolate the goal whose model does not replay
            half = len(group) // 2
            work += [group[half:], group[:half]]
        elif got != "closed":
            return


def _leave_query(search: Search, goal: Goal, group: list[Goal]) -> str:
    """Whether any input leaves the path of ``goal``'s prefix at one of the goals of
    ``group`` (on it): "closed" (no: all infeasible, over the reals and under float64
    rounding), "hit" (a run from the model reached one of them), "miss" (a model, but its runs
    did not) or "unknown"."""
    tree, space, ex = search.tree, search.space, search.prober
    depths = {g.depth for g in group}
    d0 = min(depths)
    leave = T.mk_const(False)  # the input leaves the path at one of the group's goals
    for i in range(max(depths), d0 - 1, -1):
        lit = goal.literal_at(i)
        leave = T.mk_or(T.mk_not(lit), leave) if i in depths else T.mk_and(lit, leave)
    lits = space.bounds + goal.prefix_literals(d0) + [leave]
    search.counters.solver_calls += 1
    ans = search.solver.check(lits, search.options.solver_timeout)
    if search.late() or ans.status == "unknown" or ans.status == "sat" and ans.abstracted:
        return "unknown"  # (a model of the abstraction seldom replays: one by one, as before)
    if ans.status == "sat":  # the model, or a float64 neighbour, leaves at one of them
        hint = space.point_from_model(ans.model)
        for q in itertools.chain([hint], itertools.islice(  # up to 256 ulps away
                numeric.float_neighbours(hint, space.box, ex.rng), 10)):
            if search.late():
                return "unknown"
            ex.try_point(q, group[0])
            if any(g.resolved() for g in group):
                return "hit"
        return "miss"
    if any(has_float_arith(l, search.float_arith) for l in lits):
        search.counters.solver_calls += 1
        fl = search.solver.check_float(lits, search.options.solver_timeout, space.box_bounds)
        if search.late():
            return "unknown"
        if fl.status != "unsat":
            return "miss" if fl.status == "sat" else "unknown"
    for g in group:
        tree.infeasible(g)
    return "closed"
