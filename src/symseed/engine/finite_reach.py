"""Goals over a small finite box of integers, decided by evaluating the path condition at every
point of the box (the reach strategy :func:`symseed.engine.strategies.enumerate_box`; issue 18).

When every input the goal's path condition mentions is an integer with finite bounds, the box
has at most :data:`MAX_POINTS` points and the condition is integer arithmetic only (no real
operation, no float rounding: its values are exact in int64 as in Python), the points where it
holds are exactly the inputs that take the path. A goal without one is infeasible, with no
solver asked; otherwise the first few of them are run (a run keeps a point only if it follows
the path). Each literal is evaluated once over the whole box, its nodes' values kept by term
id (terms are interned: a shared subterm is computed once per explorer); a prefix's mask is its
parent's and its last literal's, kept by prefix; a pin's other values are one ``isin``."""

from __future__ import annotations

import itertools
import math
import operator
from collections.abc import Callable, Iterable, Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from symseed.core import ops, terms as T
from symseed.engine.concolic import Key, Point
from symseed.engine.literals import below_any
from symseed.engine.space import InputSpace
from symseed.engine.spec import MAX_BOX
from symseed.engine.tracer import OTHER, is_pin
from symseed.engine.tree import DecisionTree, Goal

#: the most points of the integer box that are evaluated at once
MAX_POINTS = MAX_BOX
#: the most node values kept (MAX_POINTS * 8 bytes each at most: more where the grid is smaller,
#: within the same :data:`VALUE_BYTES`) and prefix masks (MAX_POINTS bytes each); beyond, they
#: are recomputed
MAX_VALUES = 4096
VALUE_BYTES = MAX_VALUES * MAX_POINTS * 8
MAX_MASKS = 8192
#: the points of the box that satisfy the condition tried before leaving the goal to the next
#: strategy (a point that satisfies it exactly takes the path: the first one normally does)
TRIES = 3
#: int64 is exact for every node whose operands are at most this large
_SAFE = 2**31

_INT_OPS = frozenset({"var", "const", "add", "sub", "mul", "neg", "pow", "idiv", "mod", "ite"})
#: the operations whose vector form never warns (comparisons and boolean ones: no division, no
#: overflow), computed without ``np.errstate`` (a context a fifth of a mask's time)
_QUIET = frozenset({*ops.names("compare"), "not", "and", "or"})
_BOOL_OPS = frozenset({"const", "not", "and", "or", *ops.names("compare")})


class IntegerGrid:
    """Every point of the box of the finite integer inputs, and the values of terms over it."""

    def __init__(self, space: InputSpace) -> None:
        self.names = tuple(n for n, is_int, lo, hi in zip(space.box.names, space.box.integer,
                                                          space.box.low, space.box.high)
                           if is_int and math.isfinite(lo) and math.isfinite(hi))
        ranges = [space.box_bounds[n] for n in self.names]
        #: each input's lowest value and number of values, in the order of ``names``
        self.extent = tuple((int(lo), int(hi) - int(lo) + 1) for lo, hi in ranges)
        self.size = math.prod(n for _, n in self.extent)
        self.usable = 0 < self.size <= MAX_POINTS
        self.points: dict[str, np.ndarray] = {}
        if self.usable:
            axes = [np.arange(int(lo), int(hi) + 1, dtype=np.int64) for lo, hi in ranges]
            self.points = {n: a.ravel() for n, a in zip(self.names, np.meshgrid(*axes, indexing="ij"))}
        self.box_names = space.box.names
        self._point_lists: dict[str, list[int]] | None = None
        self._max_values = max(MAX_VALUES, VALUE_BYTES // (8 * max(self.size, 1)))
        #: term id -> its values over the grid, or None where int64 may not hold them exactly
        self._values: dict[int, np.ndarray | None] = {}
        #: term id -> whether a node below it is not integer arithmetic over the grid's inputs
        self._foreign: dict[int, bool] = {}
        #: id of a node of the explorer's tree (it lives as long as the grid) -> where its
        #: prefix's path condition holds (None: the grid cannot tell)
        self._masks: dict[int, np.ndarray | None] = {}
        #: the latest :meth:`path_mask`: (path, mask)
        self._latest: tuple[Key, np.ndarray | None] | None = None
        #: id of a pin's node -> (how many of its outcomes are in, where the term takes one of
        #: them)
        self._seen_at: dict[int, tuple[int, np.ndarray]] = {}

    def exact(self, lits: Iterable[T.Term]) -> bool:
        """Whether every literal is integer arithmetic over the grid's inputs (no real op)."""
        return not any(below_any(l, self._foreign, self._is_foreign) for l in lits)

    def _is_foreign(self, n: T.Term) -> bool:
        if n.op == "var":
            return n.args[0] not in self.points
        if n.sort == T.INT:
            return n.op not in _INT_OPS
        if n.sort == T.BOOL:
            return n.op not in _BOOL_OPS
        # a real: only an integer as a real, or a constant that is a float64 (``x < 2.5``:
        # exact in float64 for integers below 2^53)
        return not (n.op == "to_real" or (n.op == "const" and Fraction(float(n.value)) == n.value))

    def prefix_mask(self, goal: Goal) -> np.ndarray | None:
        """Where the path condition of the goal's prefix holds; None where the grid cannot
        tell."""
        masks = self._masks
        if id(goal.node) in masks:
            return masks[id(goal.node)]
        if len(masks) > MAX_MASKS:
            masks.clear()
        nodes = goal.nodes
        i = len(nodes) - 1
        while i and id(nodes[i]) not in masks:
            i -= 1
        mask = masks[id(nodes[i])] if i else np.ones(self.size, dtype=bool)
        for j in range(i, len(nodes) - 1):
            if mask is not None:
                lit = goal.literal_at(j)
                held = self.holds([lit]) if self.exact([lit]) else None
                mask = None if held is None else mask & held
            masks[id(nodes[j + 1])] = mask
        return mask

    def goal_mask(self, goal: Goal) -> np.ndarray | None:
        """Where the goal's own outcome holds (a pin's OTHER: a value not seen at the node)."""
        if goal.outcome is OTHER:
            term = goal.node.term
            v = self.value(term) if self.exact([term]) else None
            return None if v is None else ~self._seen(goal, v)
        lits = goal.literals()
        return self.holds(lits) if self.exact(lits) else None

    def _seen(self, goal: Goal, v: np.ndarray) -> np.ndarray:
        """Where the pinned term takes a value already seen at the goal's node (kept by prefix
        and updated with the values seen since: a table's pin has hundreds)."""
        child = goal.node.child
        known, seen = self._seen_at.get(id(goal.node), (0, np.zeros(self.size, dtype=bool)))
        if known < len(child):
            seen = seen.copy()
            for o in itertools.islice(child, known, None):
                if is_pin(o):
                    seen |= v == o[1]
            self._seen_at[id(goal.node)] = (len(child), seen)
        return seen

    def holds(self, lits: Iterable[T.Term]) -> np.ndarray | None:
        """Where every literal (each :meth:`exact`) holds, point by point; None when a value
        may exceed int64's exact range."""
        mask = np.ones(self.size, dtype=bool)
        for lit in lits:
            v = self.value(lit)
            if v is None:
                return None
            mask &= v
        return mask

    def value(self, t: T.Term) -> np.ndarray | None:
        if t.id in self._values:
            return self._values[t.id]
        if len(self._values) > self._max_values:
            self._values.clear()
        for n in T.postorder([t], stop=self._values):
            if n.id not in self._values:
                self._values[n.id] = self._compute(n)
        return self._values[t.id]

    def _compute(self, n: T.Term) -> np.ndarray | None:
        if n.op == "var":
            return self.points[n.args[0]]
        if n.op == "const":
            v = n.value
            return np.full(self.size, float(v) if isinstance(v, Fraction) else v)
        got = [self._values[c.id] for c in n.children()]
        kids = [k for k in got if k is not None]
        if len(kids) < len(got):
            return None
        if n.op == "pow":
            k = int(n.args[1].value)
            if int(np.abs(kids[0]).max(initial=0)) ** k > _SAFE:
                return None
            return np.asarray(kids[0] ** k)
        if n.op in _QUIET:
            out = np.asarray(ops.OPS[n.op].vector(*kids))
        else:
            with np.errstate(all="ignore"):  # (x // 0 is 0 in numpy: no run divides by 0 on the path)
                out = np.asarray(ops.OPS[n.op].vector(*kids))
        if n.sort == T.INT and out.size and int(np.abs(out).max()) > _SAFE:
            return None  # (operands up to _SAFE keep every op below 2^63)
        return out

    def point(self, i: int) -> Point:
        """The grid's inputs at its ``i``-th point."""
        if self._point_lists is None:  # (Python ints, read once per point of the pass)
            self._point_lists = {n: a.tolist() for n, a in self.points.items()}
        return {n: a[i] for n, a in self._point_lists.items()}

    def index(self, point: Point) -> int | None:
        """The index of the grid's point with ``point``'s values (None: not on the grid)."""
        i = 0
        for name, (lo, n) in zip(self.names, self.extent):
            x = point.get(name)
            if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or not 0 <= x - lo < n:
                return None
            i = i * n + int(x) - lo
        return i

    def path_mask(self, key: Key, lits: Sequence[T.Term]) -> np.ndarray | None:
        """Where the literals of the path ``key`` all hold (None: the grid cannot tell); the
        latest is kept (the explorer's replay and its box pass ask for the same path)."""
        if self._latest is not None and self._latest[0] == key:
            return self._latest[1]
        mask = self.holds(lits) if self.usable and self.exact(lits) else None
        self._latest = (key, mask)
        return mask

    def unplaced_mask(self, key: Key, lits: Sequence[T.Term], placed: np.ndarray
                      ) -> np.ndarray | None:
        """:meth:`path_mask` less the ``placed`` points (None: the grid cannot tell), the
        literals taken in turn until no point is left: the rest could only remove points (a
        deep path's first literals usually leave only its own point, placed already)."""
        if self._latest is not None and self._latest[0] == key:
            mask = self._latest[1]
            return None if mask is None else mask & ~placed
        if not (self.usable and self.exact(lits)):
            return None
        left = ~placed
        for lit in lits:
            if not left.any():
                break
            v = self.value(lit)
            if v is None:
                return None
            left &= v
        return left

    def holds_at(self, key: Key, lits: tuple[T.Term, ...], point: Point,
                 checks: ExactChecks | None = None) -> bool:
        """Whether the literals of the path ``key`` hold at ``point``, evaluated exactly: at the
        point alone in Python's integers (:func:`int_holds`, through ``checks`` when given),
        else over the grid (False when neither can tell)."""
        i = self.index(point) if self.usable else None
        if i is None:
            return False
        at_point = int_holds(lits, point) if checks is None else checks(lits, point)
        if at_point is not None:
            return at_point
        mask = self.path_mask(key, lits)
        return mask is not None and bool(mask[i])


#: the operations :func:`int_holds` evaluates, on Python's integers and booleans (``//`` and
#: ``%`` floor, as the terms' own)
_INT_EVAL: dict[str, Callable[..., Any]] = {
    "add": operator.add, "sub": operator.sub, "mul": operator.mul, "neg": operator.neg,
    "idiv": operator.floordiv, "mod": operator.mod, "lt": operator.lt, "le": operator.le,
    "gt": operator.gt, "ge": operator.ge, "eq": operator.eq, "ne": operator.ne,
    "not": operator.not_, "and": lambda a, b: a and b, "or": lambda a, b: a or b,
    "ite": lambda c, a, b: a if c else b}


class _CannotTell(Exception):
    pass


def int_holds(lits: Iterable[T.Term], point: Point) -> bool | None:
    """Whether every literal holds at ``point``, evaluated exactly in Python's integers and
    booleans; None when a node is not an operation of :data:`_INT_EVAL` on integers or
    booleans, a variable has no integer value at the point, a divisor is 0, or a term is
    deeper than the stack allows."""
    values: dict[int, Any] = {}
    try:
        for lit in lits:
            got = values.get(lit.id, values)
            if not (_int_value(lit, point, values) if got is values else got):
                return False
        return True
    except (_CannotTell, RecursionError):
        return None


def _int_value(t: T.Term, point: Point, values: dict[int, Any]) -> Any:
    """``t``'s value at ``point`` (:func:`int_holds`; ``values``: term id -> value, the nodes
    computed so far, ``t`` not among them). A function of its own, not a closure: a recursive
    closure is a cycle that only the garbage collector frees (:mod:`.collector`)."""
    op = t.op
    if op == "var":
        x = point.get(t.args[0])
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
            raise _CannotTell
        v: Any = int(x)
    elif op == "const":
        v = _const_int(t)
    else:
        f = _INT_EVAL.get(op)
        if f is None:
            raise _CannotTell
        if len(t.args) == 2:  # (most nodes: each operand computed before, a constant, or a call)
            a, b = t.args
            x = values.get(a.id, values)
            if x is values:
                x = _const_int(a) if a.op == "const" else _int_value(a, point, values)
            y = values.get(b.id, values)
            if y is values:
                y = _const_int(b) if b.op == "const" else _int_value(b, point, values)
            if (op == "idiv" or op == "mod") and y == 0:
                raise _CannotTell
            v = f(x, y)
        else:
            args = []
            for a in t.args:
                got = values.get(a.id, values)
                args.append(_int_value(a, point, values) if got is values else got)
            v = f(*args)
    values[t.id] = v
    return v


def _const_int(t: T.Term) -> int:
    v = t.args[0]
    if not isinstance(v, int):  # (a bool is an int)
        raise _CannotTell
    return v


class ExactChecks:
    """:func:`int_holds`'s answers, by literals and point, for the explorers of one analysis:
    those of actions that leave the step's path as it is (MiniGrid's pickup, drop, toggle and
    done) check the same literals at the same witnesses."""

    def __init__(self) -> None:
        self._known: dict[tuple[tuple[T.Term, ...], tuple[tuple[str, type, Any], ...]],
                          bool | None] = {}

    def __call__(self, lits: tuple[T.Term, ...], point: Point) -> bool | None:
        # (a value's type is in the key: int_holds reads 1 and 1.0 differently)
        key = (lits, tuple((n, type(v), v) for n, v in point.items()))
        known = self._known
        if key in known:
            return known[key]
        got = known[key] = int_holds(lits, point)
        return got


def grid_of(space: InputSpace, grids: dict[tuple[str, ...], IntegerGrid]) -> IntegerGrid:
    """The explorer's grid for the current inputs (the box grows as random draws join)."""
    g = grids.get(space.box.names)
    if g is None:
        g = grids[space.box.names] = IntegerGrid(space)
    return g


def decide(grid: IntegerGrid, tree: DecisionTree, goal: Goal) -> list[Point] | None:
    """None when the grid cannot decide the goal; else the points (the first :data:`TRIES`; the
    grid's inputs only) that satisfy its path condition, [] when none does (the goal is
    infeasible)."""
    if not grid.usable:
        return None
    mask = grid.prefix_mask(goal)
    own = None if mask is None else grid.goal_mask(goal)
    if mask is None or own is None:
        return None
    return [grid.point(int(i)) for i in np.flatnonzero(mask & own)[:TRIES]]
