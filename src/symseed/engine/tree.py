"""The decision tree of one exploration: what is known about every path prefix, and the goals
left.

For every prefix that a run reached, a :class:`Node` keeps the condition decided there and the
status of each outcome: explored (a run took it), infeasible (no input takes it) or unknown (not
decided, with a reason in :attr:`DecisionTree.unknown`). The nodes are linked (a parent, the
outcome taken there, the kids by outcome); none keeps its prefix, which is built up the parents
when asked, so a path of L decisions costs O(L) in time and memory, not O(L^2). A
:class:`Goal` is an outcome not taken yet (a node's ``wanted``); the goals a run opens wait in
``pending``, then on the ``stack`` (DFS: the deepest first), and those that a strategy asks to
see again with a larger budget in ``deferred``. The paths that returned are the ``leaves``, each
with the inputs of the run that reached it (its witness).
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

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


@dataclass(slots=True, eq=False)
class Node:
    """A decision point: binary (a condition) or multi-way (an integer pinned to a value).
    A node knows its prefix through its parents (``parent``, ``outcome``: :meth:`prefix`
    builds it when asked), so a path of L decisions costs O(L), not a tuple per node.
    (Slots: a deep program's tree has a node per decision of every path, hundreds of
    thousands; compared and hashed by identity.)"""

    term: T.Term
    is_pin: bool = False
    child: dict[Outcome, str] = field(default_factory=dict)  # outcome -> status
    other: str | None = None  # multi-way: status of "a value not seen yet"
    #: the inputs of the run that first reached this node
    point: Point | None = None
    #: outcome -> the node a run reached after it
    kids: dict[Outcome, Node] = field(default_factory=dict, repr=False)
    #: the node of the prefix one decision shorter (None: the root), and the outcome taken
    #: there to reach this one
    parent: Node | None = field(default=None, repr=False)
    outcome: Outcome | None = None
    #: the length of the prefix
    depth: int = 0
    #: the outcome of the node's goal: the other of the first run's (binary), OTHER (a pin:
    #: a value not seen yet)
    wanted: Outcome = OTHER

    def chain(self) -> list[Node]:
        """The nodes of the prefix, from the root to this one (``depth + 1`` of them)."""
        out: list[Node] = []
        n: Node | None = self
        while n is not None:
            out.append(n)
            n = n.parent
        out.reverse()
        return out

    def prefix(self) -> Key:
        """The outcomes from the root to this node."""
        return tuple(n.outcome for n in self.chain()[1:])


#: a goal as the stack keeps it: its node (the outcome to reach: the node's ``wanted``)
GoalRef = Node


class Goal:
    """An outcome to reach at a node: True/False, or OTHER (a value of a pin not yet seen).
    Its prefix and the nodes on it are built when first asked (``prefix``, ``nodes``)."""

    def __init__(self, node: Node, outcome: Outcome, nodes: list[Node] | None = None) -> None:
        self.node, self.outcome = node, outcome
        self.before = frozenset(node.child) if outcome is OTHER else frozenset()
        self._nodes = nodes
        self._prefix: Key | None = None

    @property
    def ref(self) -> GoalRef:
        """The goal as the stack keeps it (its node: the goals of the tree are the nodes'
        ``wanted`` outcomes)."""
        return self.node

    @property
    def nodes(self) -> list[Node]:
        """The nodes of the prefix, from the root to the goal's (``depth + 1``)."""
        if self._nodes is None:
            self._nodes = self.node.chain()
        return self._nodes

    @property
    def prefix(self) -> Key:
        if self._prefix is None:
            self._prefix = tuple(n.outcome for n in self.nodes[1:])
        return self._prefix

    @property
    def depth(self) -> int:
        return self.node.depth

    def literal_at(self, i: int) -> T.Term:
        """The literal of the prefix's ``i``-th decision."""
        nodes = self.nodes
        return outcome_literal(nodes[i].term, nodes[i + 1].outcome)

    def prefix_literals(self, upto: int | None = None) -> list[T.Term]:
        """The path condition of the prefix (of its first ``upto`` decisions)."""
        n = self.depth if upto is None else upto
        return list(distinct(self.literal_at(i) for i in range(n)))

    def literals(self) -> list[T.Term]:
        if self.outcome is OTHER:
            pins = sorted(v for v in self.node.child if is_pin(v))
            return [T.mk_cmp("ne", self.node.term, T.mk_const(v[1])) for v in pins]
        return [T.literal(self.node.term, bool(self.outcome))]

    def hit(self, key: Key) -> bool:
        prefix = self.prefix
        n = len(prefix)
        if len(key) <= n or key[:n] != prefix:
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


def _first(item: tuple[Outcome, Node]) -> Outcome:
    return item[0]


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


#: a decision's outcome (map over a run's decisions: its path)
_outcome = operator.itemgetter(1)


class Tail:
    """The decisions of one run from the first that no run had taken before (``start``, its
    depth) to its end, below ``parent`` by the outcome ``last``, with no node made for them
    (:attr:`DecisionTree.lazy`): nodes are made once another run goes that way
    (:meth:`DecisionTree.follow`) or the goals are asked for (:meth:`DecisionTree.expand_tails`).
    ``settled``: its goals were settled infeasible together (nodes made later say so)."""

    __slots__ = ("decisions", "start", "parent", "last", "point", "settled")

    def __init__(self, decisions: Sequence[tuple[T.Term, Outcome]], start: int, parent: Node,
                 last: Outcome, point: Point) -> None:
        self.decisions = decisions
        self.start = start
        self.parent = parent
        self.last = last
        self.point = point
        self.settled = False


class DecisionTree:
    """The tree of one explorer (``fixed_action`` names it in errors), and its goals left.
    Counts the goals proved infeasible in ``counters``."""

    def __init__(self, fixed_action: dict[str, Any], counters: Counters) -> None:
        self.fixed_action = fixed_action
        self.counters = counters
        #: the node of the empty prefix (None: no run yet); the others hang below it
        self.root: Node | None = None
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
        #: a new run's decisions below the first node it reaches that no run reached before
        #: are kept as one :class:`Tail`, not a node each (the box pass of the enumeration
        #: mode: nearly every goal there is settled without a run); its goals go into
        #: ``pending`` in their place when :meth:`expand_tails` is called
        self.lazy = False
        #: (id of the node above a tail, the outcome taken there) -> the tail
        self._tails: dict[tuple[int, Outcome], Tail] = {}
        #: the tails made, each with the length ``pending`` had then (where its goals go)
        self._tail_order: list[tuple[int, Tail]] = []

    # ------------------------------------------------------------------ runs

    def follow(self, run: tracer.Run, point: Point) -> Key:
        """Add the run's decisions (new nodes open a goal each); returns the run's path. The
        nodes on the way are reached through their parents' ``kids``; no prefix is built (a
        run that ended at a new node's place before, as a leaf, is looked for only where the
        parent's outcome was taken before, by an earlier run: below a node this run made, no
        run went before). The new nodes share one copy of ``point`` (never changed)."""
        path: list[Outcome] = []
        node = self.root
        parent: Node | None = None
        fresh: Node | None = None  # the parent, when this run made it
        at: Point | None = None
        decisions = run.decisions
        for i, (term, outcome) in enumerate(decisions):
            if parent is not None and parent is fresh:  # below a new node, every node is new
                assert at is not None
                if self.lazy:
                    return self._tail(decisions, i, path, parent, at)
                self._grow(decisions, i, path, parent, at)
                break
            is_pin = isinstance(outcome, tuple)
            if node is None and parent is not None and self._tails:
                tail = self._tails.get((id(parent), path[-1]))
                if tail is not None:
                    if self._same_path(tail, decisions):
                        return tuple(path) + tuple(map(_outcome, decisions[i:]))
                    node = self._enter(tail, decisions)
            if node is None:
                taken = parent is None or (parent is not fresh and path[-1] in parent.child)
                if taken and tuple(path) in self.leaves:
                    raise NondeterminismError(
                        f"the step function is not deterministic: a run from {fmt_point(point)} "
                        f"took a decision ({T.to_infix(term)}) where an earlier run of the same "
                        "path had returned")
                if at is None:
                    at = dict(point)
                if self.lazy and parent is not None:
                    return self._tail(decisions, i, path, parent, at)
                wanted = OTHER if is_pin else not outcome
                if parent is None:
                    node = fresh = self.root = Node(term, is_pin, point=at, wanted=wanted)
                else:
                    node = fresh = Node(term, is_pin, point=at, parent=parent, outcome=path[-1],
                                        depth=i, wanted=wanted)
                    parent.kids[path[-1]] = node
                self.pending.append(node)
            elif node.term is not term or node.is_pin != is_pin:
                raise NondeterminismError(
                    "the step function is not deterministic: at the same point of the same path "
                    f"one run decided {T.to_infix(node.term)} and another {T.to_infix(term)} "
                    f"(inputs {fmt_point(point)}{fmt_action(self.fixed_action)})")
            if outcome not in node.child:
                node.child[outcome] = EXPLORED
            path.append(outcome)
            parent, node = node, node.kids.get(outcome)
        if node is None and parent is not None and self._tails:  # (ended where a tail goes on:
            tail = self._tails.get((id(parent), path[-1]))      # its nodes, for ``returned``)
            if tail is not None:
                self._open(tail, len(tail.decisions) - 1)
        return tuple(path)

    def _grow(self, decisions: Sequence[tuple[T.Term, Outcome]], start: int, path: list[Outcome],
              parent: Node, at: Point) -> None:
        """:meth:`follow` below the first node the run made: from its ``start``-th decision on,
        a new node for each (each opens a goal), ``path`` extended."""
        pending = self.pending
        last = path[-1]
        for j in range(start, len(decisions)):
            term, outcome = decisions[j]
            is_pin = isinstance(outcome, tuple)
            node = Node(term, is_pin, {outcome: EXPLORED}, None, at, {}, parent, last, j,
                        OTHER if is_pin else not outcome)
            parent.kids[last] = node
            pending.append(node)
            path.append(outcome)
            parent, last = node, outcome

    def _tail(self, decisions: Sequence[tuple[T.Term, Outcome]], start: int,
              path: list[Outcome], parent: Node, at: Point) -> Key:
        """:meth:`follow` from the ``start``-th decision on, the first below ``parent`` that no
        run took before, as a :class:`Tail`; returns the run's path."""
        last = path[-1]
        tail = Tail(decisions, start, parent, last, at)
        self._tails[(id(parent), last)] = tail
        self._tail_order.append((len(self.pending), tail))
        return tuple(path) + tuple(map(_outcome, decisions[start:]))

    @staticmethod
    def _same_path(tail: Tail, decisions: Sequence[tuple[T.Term, Outcome]]) -> bool:
        """Whether a run's ``decisions`` are those of the run that made ``tail``, from where it
        starts (its prefix is the run's: it got there) to the end."""
        own = tail.decisions
        return len(own) == len(decisions) and all(
            own[j] == decisions[j] for j in range(tail.start, len(own)))

    def _enter(self, tail: Tail, decisions: Sequence[tuple[T.Term, Outcome]]) -> Node:
        """A run that goes into ``tail`` and does not follow it to its end: the nodes of the
        tail made down to the decision where the run takes another outcome (the rest stays a
        tail below it); all of them when the run decides another term there, ends or goes on
        where the tail does not (:meth:`follow`'s checks then see the nodes). Returns the
        tail's first node."""
        own = tail.decisions
        k, n = tail.start, min(len(own), len(decisions))
        while k < n and own[k] == decisions[k]:
            k += 1
        if k < n and own[k][0] is decisions[k][0] and (
                isinstance(own[k][1], tuple) == isinstance(decisions[k][1], tuple)):
            return self._open(tail, k)
        return self._open(tail, len(own) - 1)

    def _open(self, tail: Tail, upto: int) -> Node:
        """The nodes of the tail's decisions down to the ``upto``-th, as :meth:`_grow` makes
        them (its goals marked infeasible if the tail's were settled); the decisions after it a
        tail below the last. Returns the first node."""
        del self._tails[(id(tail.parent), tail.last)]
        own = tail.decisions
        parent, last, first = tail.parent, tail.last, None
        for j in range(tail.start, upto + 1):
            term, outcome = own[j]
            is_pin = isinstance(outcome, tuple)
            wanted: Outcome = OTHER if is_pin else not outcome
            node = Node(term, is_pin, {outcome: EXPLORED}, None, tail.point, {}, parent, last, j,
                        wanted)
            if tail.settled:
                if is_pin:
                    node.other = INFEASIBLE
                else:
                    node.child[wanted] = INFEASIBLE
            parent.kids[last] = node
            if first is None:
                first = node
            parent, last = node, outcome
        if upto + 1 < len(own):
            rest = self._tails[(id(parent), last)] = Tail(own, upto + 1, parent, last, tail.point)
            rest.settled = tail.settled
        assert first is not None
        return first

    def expand_tails(self, settles: Callable[[list[Node], list[Tail]], bool]) -> None:
        """The goals of the tails into ``pending``, each tail's in the place and order that
        :meth:`_grow` would have put them (the nodes along its run, made by then or now). When
        ``settles(nodes, tails)`` (every goal of the pending ``nodes``, in order, and the
        tails that no other run went into) says that every one of those goals would be
        settled infeasible, the tails' are settled at once instead (counted; no node is made
        for them). Then runs make nodes again (``lazy`` off)."""
        self.lazy = False
        pending, before = self.pending, 0
        parts: list[list[Node] | Tail] = []
        for at, tail in self._tail_order:
            made = pending[before:at]
            before = at
            own = tail.decisions
            parent, last, j = tail.parent, tail.last, tail.start
            while j < len(own) and (node := parent.kids.get(last)) is not None:
                made.append(node)
                parent, last = node, own[j][1]
                j += 1
            parts.append(made)
            rest = self._tails.get((id(parent), last)) if j < len(own) else None
            if rest is not None and not rest.settled:
                parts.append(rest)
        parts.append(pending[before:])
        self._tail_order.clear()
        nodes = [n for part in parts if isinstance(part, list) for n in part]
        tails = [part for part in parts if isinstance(part, Tail)]
        if tails and settles(nodes, tails):
            for tail in tails:
                tail.settled = True
                self.counters.infeasible += len(tail.decisions) - tail.start
            pending[:] = nodes
            return
        out: list[Node] = []
        for part in parts:
            if isinstance(part, list):
                out.extend(part)
                continue
            own = part.decisions
            node = self._open(part, len(own) - 1)
            for k in range(part.start, len(own)):
                out.append(node)
                if k + 1 < len(own):
                    node = node.kids[own[k][1]]
        pending[:] = out

    def node_at(self, prefix: Key) -> Node | None:
        """The node of ``prefix`` (None: no run decided anything there), down the links."""
        node = self.root
        for o in prefix:
            if node is None:
                return None
            node = node.kids.get(cast(Outcome, o))
        return node

    def release(self) -> None:
        """Drop the links down the tree, once its paths are read: a node is then referred to
        only by its kids' ``parent``, no cycle is left, and reference counting frees the tree
        as soon as its explorer goes (a tree of hundreds of thousands of nodes would otherwise
        wait for a full collection of the oldest generation, the next analysis's memory on top
        of it). The tree takes no more runs."""
        todo = [] if self.root is None else [self.root]
        while todo:
            n = todo.pop()
            todo.extend(n.kids.values())
            n.kids.clear()
        self.root = None
        self._tails.clear()
        self._tail_order.clear()

    def nodes(self) -> list[Node]:
        """Every node, parents before their children."""
        out = [] if self.root is None else [self.root]
        for n in out:
            out.extend(n.kids.values())
        return out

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
        if (went_on := self.node_at(key)) is not None:
            raise NondeterminismError(
                f"the step function is not deterministic: a run from {fmt_point(point)} {ended} "
                "where an earlier run of the same path went on to decide "
                f"{T.to_infix(went_on.term)}")
        leaf = self.leaves.get(key)
        if leaf is None:
            return True
        if _ending(leaf.raised) != _ending(raised):
            raise NondeterminismError(
                f"the step function is not deterministic: a run from {fmt_point(point)} {ended} "
                f"where an earlier run of the same path {_ending(leaf.raised)}")
        return False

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

    def goal(self, ref: GoalRef) -> Goal:
        return Goal(ref, ref.wanted)

    def order_pending(self) -> None:
        """The goals opened so far, in the order of the tree (a path's prefixes before it, the
        outcomes of a node in order: their prefixes sorted): popped from the end, consecutive
        queries then share long prefixes, as in plain DFS, and the solver's assertion stack
        moves little between them. Walks the part of the tree above the pending goals."""
        at: dict[int, list[GoalRef]] = {}
        for ref in self.pending:
            at.setdefault(id(ref), []).append(ref)
        above: set[int] = set()  # the nodes with a pending goal at or below them
        for ref in self.pending:
            n: Node | None = ref
            while n is not None and id(n) not in above:
                above.add(id(n))
                n = n.parent
        out: list[GoalRef] = []
        todo = [] if self.root is None else [self.root]
        while todo:
            n = todo.pop()
            out.extend(at.get(id(n), ()))
            todo.extend(k for _, k in sorted(n.kids.items(), key=_first, reverse=True)
                        if id(k) in above)
        self.pending[:] = out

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
