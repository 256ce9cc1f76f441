"""The reach strategies, and the policy that picks them for a goal (:func:`plan`).

Each strategy follows :data:`symseed.engine.reach.Strategy`: it reaches the goal, marks it, or
leaves it to the next. The cheap ones come first: once every input of a small box has run, a
branch none took (:func:`enumerated`) and a branch on a random draw within simple bounds
(:func:`bounded_draws`); the next value of a multi-way branch
(:func:`next_value`), a refutation by interval evaluation over the prefix's box
(:func:`refute_by_intervals`), over a small box of integers the path condition evaluated at its every
point (:func:`enumerate_box`); for large conditions with transcendental functions or float
rounding, a focused search and branch and prune (:func:`interval_search`,
:mod:`.interval_reach`); once z3 has timed out, the numeric search before it
(:func:`numeric_first`); last, always, the solver chain (:func:`.solver_chain.solve`).
"""

from __future__ import annotations

from collections.abc import Iterator

from symseed.engine import enumeration, finite_reach, interval_reach
from symseed.engine.concolic import Key
from symseed.engine.reach import (
    Done,
    PathCondition,
    Search,
    Strategy,
    interval_order,
    numeric_search,
    prefix_box,
)
from symseed.engine.solver_chain import solve
from symseed.engine.tracer import OTHER, is_pin
from symseed.engine.tree import Goal
from symseed.solvers import intervals


def plan(search: Search, goal: Goal, path: PathCondition) -> Iterator[Strategy]:
    """The strategies for ``goal``, in the order they are tried; each is asked for only when
    those before it left the goal open (so the tests below see the state of that moment)."""
    if search.enumerated is not None:
        yield enumerated
        yield bounded_draws
    if goal.outcome is OTHER:
        yield enumerate_box  # (exact where it applies: its points take the path, unlike the next's)
        if goal.node.term.op == "var":  # an input pinned to a value: enumerate the others
            yield next_value
    else:
        yield refute_by_intervals
        yield enumerate_box
    if interval_reach.wanted(path.literals):  # large, nonlinear: beyond z3 and cvc5
        yield interval_search
    if search.struggling:  # z3 timed out before: the cheap numeric search goes first
        yield numeric_first
    yield solve


def enumerated(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """Every point of the box has run or been placed on its path (:mod:`.enumeration`): a goal
    that none took, on a condition of the box's inputs alone, is infeasible."""
    assert search.enumerated is not None
    if not enumeration.settled(search.tree, goal, search.enumerated, search.on_grid):
        return None
    search.tree.infeasible(goal)
    return Done()


def bounded_draws(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """After the box pass: a goal that bounds the random draws by simple comparisons alone
    (a categorical sample's ``u >= 1/3 && u < 2/3``) is tried at the run that met its node with
    the draws in the middle of their bounds (:func:`.enumeration.draws_point`), before any
    solver."""
    assert search.enumerated is not None
    space = search.space
    point = enumeration.draws_point(goal, path.literals, search.enumerated, space.box_bounds,
                                    space.initial_point())
    if point is None:
        return None
    return search.over(search.prober.try_point(point, goal), goal)


def next_value(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """An integer variable pinned to a value (``P[s]``, a categorical draw): its other values
    are enumerated directly (the smallest unseen one, from the inputs that reached the pin),
    before any solver call; when the bounds hold no unseen value, there is none."""
    return search.over(_next_value(search, goal), goal)


def _next_value(search: Search, goal: Goal) -> Key | None:
    name = goal.node.term.args[0]
    var = next((v for v in search.space.symbolic if v.name == name), None)
    if var is None or var.type != "int" or var.low is None or var.high is None:
        return None
    seen = {o[1] for o in goal.node.child if is_pin(o)}
    lo, hi = int(var.low), int(var.high)
    if len(seen) >= hi - lo + 1 and all(lo <= x <= hi for x in seen):
        search.tree.infeasible(goal)
        return None
    x = next((x for x in range(lo, hi + 1) if x not in seen), None)
    if x is None or goal.node.point is None:
        return None
    return search.prober.try_point({**goal.node.point, name: x}, goal)


def refute_by_intervals(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """Whether interval evaluation proves the goal's literal false everywhere in the box that
    the prefix's simple bounds leave: then no input reaches it, in the reals or in float64
    (the enclosures hold both), and no solver is asked."""
    lit = goal.literals()[0]
    order = interval_order(search, lit)
    if order is None or intervals.decide(lit, prefix_box(search, goal), order) is not False:
        return None
    search.tree.infeasible(goal)
    return Done()


def enumerate_box(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """Over a small box of integer inputs and an integer path condition: the condition
    evaluated at every point of the box (:mod:`.finite_reach`) decides the goal, infeasible
    when no point satisfies it, else reached by running one that does."""
    grid = finite_reach.grid_of(search.space, search.grids)
    points = finite_reach.decide(grid, search.tree, goal)
    if points is None:
        return None
    if not points:
        search.tree.infeasible(goal)
        return Done()
    base = {**search.space.initial_point(), **(goal.node.point or {})}  # the inputs off the grid
    for p in points:
        if (done := search.over(search.prober.try_point({**base, **p}, goal), goal)) is not None:
            return done
    return None


def interval_search(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """A focused search and branch and prune (:func:`.interval_reach.reach`), in attempts of
    growing budget: a goal an attempt leaves open waits (deferred) until every other goal has
    had that attempt."""
    level, before = search.tree.attempt(goal)
    got, verdict, why = interval_reach.reach(search, goal, path.literals, level, before)
    if verdict == "infeasible":  # every box pruned: no float64 run takes it
        search.tree.infeasible(goal)
    elif verdict == "unknown":
        search.tree.unknown_goal(goal, path.literals, why)
    elif verdict == "retry":  # a larger budget once every other goal is decided
        search.tree.defer(goal, level + 1, path.literals, why)
    return None if verdict == "open" else Done(got)


def numeric_first(search: Search, goal: Goal, path: PathCondition) -> Done | None:
    """The numeric search over the program's float64 arithmetic, before any solver."""
    return search.over(numeric_search(search, path.literals, goal, None), goal)
