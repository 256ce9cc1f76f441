"""The decision tree of one exploration: what is known about every path prefix, and the goals
left.

For every prefix that a run reached, a :class:`Node` keeps the condition decided there and the
status of each outcome: explored (a run took it), infeasible (no input takes it) or unknown (not
decided, with a reason in :attr:`DecisionTree.unknown`). A :class:`Goal` is an outcome not taken
yet; the goals a run opens wait in ``pending``, then on the ``stack`` (DFS: the deepest first),
and those that a strategy asks to see again with a larger budget in ``deferred``. The paths that
returned are the ``leaves``, each with the inputs of the run that reached it (its witness).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from symseed.core import terms as T
from symseed.engine import tracer
from symseed.engine.concolic import Key, Point, fmt_action, fmt_point
from symseed.engine.counters import Counters
from symseed.engine.literals import distinct, run_literals
from symseed.engine.raises import Raised
from symseed.engine.signals import DeadlineReached
from symseed.engine.tracer import OTHER, is_pin, outcome_literal
from symseed.errors import NondeterminismError

EXPLORED, INFEASIBLE, UNKNOWN = "explored", "infeasible", "unknown"

#: a decision's outcome: True/False, a Pin (the value an integer took) or OTHER (a value not
#: seen yet, as a goal)
Outcome = bool | tuple[object, ...]
#: a goal as the stack keeps it: (the prefix of its node, the outcome to reach)
GoalRef = tuple[Key, Outcome]


@dataclass(slots=True)
class Node:
    """A decision point: binary (a condition) or multi-way (an integer pinned to a value).
    (Slots: a deep program's tree has a node per decision of every path, tens of thousands.)"""

    term: T.Term
    is_pin: bool = False
    child: dict[Outcome, str] = field(default_factory=dict)  # outcome -> status
    other: str | None = None  # multi-way: status of "a value not seen yet"
    #: the inputs of the run that first reached this node
    point: Point | None = None
    #: outcome -> the node a run reached after it (the tree's ``nodes`` by prefix, as links:
    #: following a run walks them instead of hashing every prefix of its path)
    kids: dict[Outcome, Node] = field(default_factory=dict, repr=False, compare=False)
    #: the node of the prefix one decision shorter (None: the root)
    parent: Node | None = field(default=None, repr=False, compare=False)


class Goal:
    """An outcome to reach at a node: True/False, or OTHER (a value of a pin not yet seen)."""

    def __init__(self, node: Node, prefix: Key, outcome: Outcome) -> None:
        self.node, self.prefix, self.outcome = node, prefix, outcome
        self.before = frozenset(node.child) if outcome is OTHER else frozenset()

    @property
    def ref(self) -> GoalRef:
        return self.prefix, self.outcome

    def literals(self) -> list[T.Term]:
        if self.outcome is OTHER:
            pins = sorted(v for v in self.node.child if is_pin(v))
            return [T.mk_cmp("ne", self.node.term, T.mk_const(v[1])) for v in pins]
        return [T.literal(self.node.term, bool(self.outcome))]

    def hit(self, key: Key) -> bool:
        n = len(self.prefix)
        if len(key) <= n or key[:n] != self.prefix:
            return False
        return key[n] not in self.before if self.outcome is OTHER else key[n] == self.outcome

    def resolved(self) -> bool:
        if self.outcome is OTHER:
            return self.node.other is not None or len(self.node.child) > len(self.before)
        return self.outcome in self.node.child

    def mark(self, status: str) -> None:
        if self.outcome is OTHER:
            self.node.other = status
        else:
            self.node.child[self.outcome] = status


@dataclass
class LeafRecord:
    key: Key
    literals: tuple[T.Term, ...]
    witness: Point
    returns: Any  # whatever the step function returns
    #: (status, delta, returns) once the witness has been replayed (``validate_leaf``)
    checked: tuple[str, float, Any] | None = None
    #: what the step raised at the end of this path (None: it returned)
    raised: Raised | None = None


def _ending(raised: Raised | None) -> str:
    return "returned" if raised is None else f"raised {raised.type}"


@dataclass
class UnknownRecord:
    key: Key
    literals: tuple[T.Term, ...]
    reason: str


@dataclass
class _Attempt:
    """A goal attempted and still open: its next attempt's level, its path literals and the
    account of the attempts so far."""

    level: int
    literals: tuple[T.Term, ...]
    why: str


class DecisionTree:
    """The tree of one explorer (``fixed_action`` names it in errors), and its goals left.
    Counts the goals proved infeasible in ``counters``."""

    def __init__(self, fixed_action: dict[str, Any], counters: Counters) -> None:
        self.fixed_action = fixed_action
        self.counters = counters
        self.nodes: dict[Key, Node] = {}
        #: id of a key of ``nodes`` -> its node: a goal's prefix is that very tuple, so finding
        #: its node needs no hash of a long prefix (a key lives as long as the tree, so an id
        #: found here is that key's)
        self._by_id: dict[int, Node] = {}
        self.leaves: dict[Key, LeafRecord] = {}
        self.unknown: list[UnknownRecord] = []
        #: goals the latest runs opened, not yet on the stack
        self.pending: list[GoalRef] = []
        #: the goals left, once exploring: the last is the next
        self.stack: list[GoalRef] = []
        #: goals a strategy left open for a larger budget, asked again once the stack is empty,
        #: in the order met; and every goal attempted and still open (unknown if exploring ends
        #: before it is decided)
        self.deferred: list[GoalRef] = []
        self._attempts: dict[GoalRef, _Attempt] = {}

    # ------------------------------------------------------------------ runs

    def follow(self, run: tracer.Run, point: Point) -> Key:
        """Add the run's decisions (new nodes open a goal each); returns the run's path. The
        nodes on the way are reached through their parents' ``kids``; only a new node's prefix
        is built and hashed (a run that ended there before, as a leaf, is looked for only where
        the parent's outcome was taken before, by an earlier run: below a node this run made, no
        run went before). The new nodes share one copy of ``point`` (never changed)."""
        path: list[Outcome] = []
        node = self.nodes.get(())
        parent: Node | None = None
        fresh: Node | None = None  # the parent, when this run made it
        at: Point | None = None
        for i, (term, outcome) in enumerate(run.decisions):
            if parent is not None and parent is fresh:  # below a new node, every node is new
                assert at is not None
                self._grow(run.decisions, i, path, parent, at)
                break
            is_pin = isinstance(outcome, tuple)
            if node is None:
                prefix = tuple(path)
                taken = parent is None or (parent is not fresh and path[-1] in parent.child)
                if taken and prefix in self.leaves:
                    raise NondeterminismError(
                        f"the step function is not deterministic: a run from {fmt_point(point)} "
                        f"took a decision ({T.to_infix(term)}) where an earlier run of the same "
                        "path had returned")
                if at is None:
                    at = dict(point)
                node = fresh = Node(term, is_pin, point=at, parent=parent)
                self.nodes[prefix] = node
                self._by_id[id(prefix)] = node
                if parent is not None:
                    parent.kids[path[-1]] = node
                self.pending.append((prefix, OTHER if is_pin else not outcome))
            elif node.term is not term or node.is_pin != is_pin:
                raise NondeterminismError(
                    "the step function is not deterministic: at the same point of the same path "
                    f"one run decided {T.to_infix(node.term)} and another {T.to_infix(term)} "
                    f"(inputs {fmt_point(point)}{fmt_action(self.fixed_action)})")
            if outcome not in node.child:
                node.child[outcome] = EXPLORED
            path.append(outcome)
            parent, node = node, node.kids.get(outcome)
        return tuple(path)

    def _grow(self, decisions: Sequence[tuple[T.Term, Outcome]], start: int, path: list[Outcome],
              parent: Node, at: Point) -> None:
        """:meth:`follow` below the first node the run made: from its ``start``-th decision on,
        a new node for each (each opens a goal), ``path`` extended."""
        nodes, by_id, pending = self.nodes, self._by_id, self.pending
        last = path[-1]
        for j in range(start, len(decisions)):
            term, outcome = decisions[j]
            is_pin = isinstance(outcome, tuple)
            prefix = tuple(path)
            node = Node(term, is_pin, {outcome: EXPLORED}, None, at, {}, parent)
            nodes[prefix] = node
            by_id[id(prefix)] = node
            parent.kids[last] = node
            pending.append((prefix, OTHER if is_pin else not outcome))
            path.append(outcome)
            parent, last = node, outcome

    def cut(self, key: Key, run: tracer.Run, cut: BaseException) -> bool:
        """A run cut short (``cut``: the signal) on the path ``key``: listed as unknown, once.
        Returns whether it was new."""
        if any(u.key == key for u in self.unknown):
            return False
        why = (f"path cut: {cut}" if not isinstance(cut, DeadlineReached) else
               "the run was interrupted at the deadline (timeout): the step function did "
               "not return in time on this path")
        self.unknown.append(UnknownRecord(key, run_literals(run), why))
        return True

    def returned(self, key: Key, point: Point, raised: Raised | None = None) -> bool:
        """A run from ``point`` ended on the path ``key``, returning or raising ``raised``:
        whether the path is new."""
        ended = _ending(raised)
        if key in self.nodes:
            raise NondeterminismError(
                f"the step function is not deterministic: a run from {fmt_point(point)} {ended} "
                "where an earlier run of the same path went on to decide "
                f"{T.to_infix(self.nodes[key].term)}")
        leaf = self.leaves.get(key)
        if leaf is None:
            return True
        if _ending(leaf.raised) != _ending(raised):
            raise NondeterminismError(
                f"the step function is not deterministic: a run from {fmt_point(point)} {ended} "
                f"where an earlier run of the same path {_ending(leaf.raised)}")
        return False

    def literals_of(self, key: Key) -> list[T.Term]:
        """The path condition of the prefix ``key``."""
        return list(distinct(outcome_literal(self.nodes[key[:i]].term, o) for i, o in enumerate(key)))

    def literal_at(self, key: Key, i: int) -> T.Term:
        """The literal of the ``i``-th decision of ``key``."""
        return outcome_literal(self.nodes[key[:i]].term, key[i])

    def witnesses_below(self, prefix: Key, limit: int) -> list[Point]:
        """Witnesses of up to ``limit`` known paths through ``prefix`` (they satisfy its
        literals), else through its longest known prefix; the latest first."""
        for n in range(len(prefix), -1, -1):
            head = prefix[:n]
            got = [leaf.witness for key, leaf in reversed(self.leaves.items()) if key[:n] == head]
            if got:
                return got[:limit]
        return []

    # ------------------------------------------------------------------ goals

    def node_at(self, prefix: Key) -> Node:
        """The node of ``prefix`` (a goal's: found by its identity first)."""
        node = self._by_id.get(id(prefix))
        return self.nodes[prefix] if node is None else node

    def goal(self, ref: GoalRef) -> Goal:
        return Goal(self.node_at(ref[0]), ref[0], ref[1])

    def order_pending(self) -> None:
        """The goals opened so far, in the order of the tree (a path's prefixes before it):
        popped from the end, consecutive queries then share long prefixes, as in plain DFS,
        and the solver's assertion stack moves little between them."""
        self.pending.sort(key=lambda item: item[0])

    def goals_left(self) -> bool:
        """Move the pending goals onto the stack (shallow first, so that the deepest is popped
        first: DFS), and the deferred ones once it is empty; whether any goal is left."""
        self.stack.extend(self.pending)
        self.pending.clear()
        if not self.stack and self.deferred:  # the goals left open, again, in the order met
            self.stack.extend(reversed(self.deferred))
            self.deferred.clear()
        return bool(self.stack)

    def infeasible(self, goal: Goal) -> None:
        goal.mark(INFEASIBLE)
        self.counters.infeasible += 1

    def unknown_goal(self, goal: Goal, path_lits: Sequence[T.Term], reason: str) -> None:
        goal.mark(UNKNOWN)
        self.unknown.append(UnknownRecord(goal.prefix + (goal.outcome,), tuple(path_lits), reason))

    def attempt(self, goal: Goal) -> tuple[int, str]:
        """The level of the goal's next attempt and the account of those before (0, "": none)."""
        got = self._attempts.get(goal.ref)
        return (0, "") if got is None else (got.level, got.why)

    def defer(self, goal: Goal, level: int, path_lits: Sequence[T.Term], why: str) -> None:
        """Ask ``goal`` again at ``level`` once every other goal is decided."""
        self.deferred.append(goal.ref)
        self._attempts[goal.ref] = _Attempt(level, tuple(path_lits), why)

    def settle_deferred(self) -> None:
        """The goals still open after an attempt when exploring ended (at the deadline) are
        unknown, with the reason of their last attempt."""
        for ref, att in self._attempts.items():
            goal = self.goal(ref)
            if not goal.resolved():
                self.unknown_goal(goal, att.literals, f"no witness found and not refuted: {att.why}; "
                                  "a larger budget was due when exploring ended")
        self.deferred.clear()
        self._attempts.clear()
