"""The decision tree's links (``Node.kids``, ``Node.parent``, ``Node.outcome``): the tree keeps
no prefix per node, ``DecisionTree.follow`` walks the links and a prefix is built up the parents
when asked; the goals' prefixes, literals and DFS order (``order_pending``), and the
enumeration mode's question "does this goal's condition name the grid's inputs alone", answered
up the parents (``enumeration.settled``): all agree with their definitions by prefix, on random
runs."""

from __future__ import annotations

import gc

import pytest
from hypothesis import given, settings, strategies as st

from symseed.core import terms as T
from symseed.engine import enumeration, tracer
from symseed.engine.counters import Counters
from symseed.engine.tracer import OTHER, pin_outcome
from symseed.engine.tree import DecisionTree, Goal, Node
from symseed.errors import NondeterminismError

X, Y, U = T.mk_var("x", T.INT), T.mk_var("y", T.INT), T.mk_var("u", T.REAL)
#: the terms a run decides, by how deep it is: the same term at the same depth of every run
#: (as a deterministic program would), on the grid's inputs x, y or on a draw u
TERMS = [T.mk_cmp("lt", X, T.mk_const(2)), T.mk_cmp("ge", T.mk_add(X, Y), T.mk_const(3)),
         T.mk_cmp("lt", U, T.mk_const(0.5)), T.mk_cmp("eq", Y, T.mk_const(1)),
         T.mk_cmp("gt", T.mk_mul(X, Y), T.mk_const(2)), T.mk_cmp("lt", T.mk_add(U, X), T.mk_const(1))]
PIN = T.mk_add(X, T.mk_const(1))  # a multi-way decision, at depth 2 of the runs that pin


def run_of(outcomes: list[bool], pin_at: int | None = None) -> tracer.Run:
    run = tracer.Run(max_depth=100)
    for depth, o in enumerate(outcomes):
        if depth == pin_at:
            run.decisions.append((PIN, pin_outcome(int(o) + 5)))
        else:
            run.decisions.append((TERMS[depth % len(TERMS)], o))
    return run


runs = st.lists(st.tuples(st.lists(st.booleans(), min_size=0, max_size=9),
                          st.sampled_from([None, 2])), min_size=1, max_size=12)


def grow(paths) -> tuple[DecisionTree, list[tuple]]:
    """The tree of the runs (each run's path a prefix of none other's ending, as a program
    would: runs that end are leaves)."""
    tree = DecisionTree({}, Counters())
    keys = []
    for outcomes, pin_at in paths:
        run = run_of(outcomes, pin_at)
        try:
            key = tree.follow(run, {"x": 0, "y": 0})
        except NondeterminismError:
            continue  # (random runs may end where another went on: the tree refuses them)
        assert key == run.key
        keys.append((key, pin_at))
        if tree.node_at(key) is None and tree.returned(key, {"x": 0, "y": 0}):
            tree.leaves[key] = None  # type: ignore[assignment]
    return tree, keys


def term_at(depth: int, pin_at: int | None) -> T.Term:
    return PIN if depth == pin_at else TERMS[depth % len(TERMS)]


@settings(max_examples=100, deadline=None)
@given(runs)
def test_the_links_are_the_nodes_by_prefix(paths):
    tree, keys = grow(paths)
    decided = {key[:i] for key, _ in keys for i in range(len(key))}  # where a run decided
    nodes = tree.nodes()
    assert sorted(map(repr, (n.prefix() for n in nodes))) == sorted(map(repr, decided))
    for node in nodes:
        prefix = node.prefix()
        assert node.depth == len(prefix) and tree.node_at(prefix) is node
        if prefix:
            parent = tree.node_at(prefix[:-1])
            assert node.parent is parent and parent.kids[prefix[-1]] is node
            assert prefix[-1] in parent.child
        else:
            assert node.parent is None and node is tree.root
    for key, pin_at in keys:
        for i in range(len(key)):
            assert tree.node_at(key[:i]).term is term_at(i, pin_at)


@settings(max_examples=50, deadline=None)
@given(runs)
def test_a_goal_s_prefix_and_literals_are_its_node_s_by_prefix(paths):
    tree, _keys = grow(paths)
    for node in tree.nodes():
        prefix = node.prefix()
        goal = Goal(node, OTHER if node.is_pin else True)
        assert goal.prefix == prefix
        assert [n.prefix() for n in goal.nodes] == [prefix[:i] for i in range(len(prefix) + 1)]
        want = [tracer.outcome_literal(tree.node_at(prefix[:i]).term, prefix[i]) for i in range(len(prefix))]
        assert [goal.literal_at(i) for i in range(len(prefix))] == want
        assert goal.prefix_literals() == list(dict.fromkeys(want))
        assert goal.prefix_literals(min(1, len(prefix))) == want[:1]


@settings(max_examples=50, deadline=None)
@given(runs)
def test_pending_goals_are_ordered_as_their_prefixes(paths):
    tree, _keys = grow(paths)
    refs = list(tree.pending)
    tree.order_pending()
    assert [n.prefix() for n in tree.pending] == sorted(n.prefix() for n in refs)
    assert sorted(map(id, tree.pending)) == sorted(map(id, refs))


def _on_grid_by_prefix(tree: DecisionTree, prefix: tuple, names: frozenset[str]) -> bool:
    return all(tree.node_at(prefix[:j]).term.variables() <= names for j in range(len(prefix)))


@settings(max_examples=150, deadline=None)
@given(runs)
def test_settled_up_the_parents_is_settled_by_prefix(paths):
    tree, _keys = grow(paths)
    names = frozenset({"x", "y"})
    memo: dict[int, bool] = {}
    nodes = tree.nodes()
    for node in nodes[::-1] + nodes:  # (the deepest first, then the shallowest)
        prefix = node.prefix()
        for outcome in ([OTHER] if node.is_pin else [True, False]):
            goal = Goal(node, outcome)
            want = _on_grid_by_prefix(tree, prefix, names) and node.term.variables() <= names
            assert enumeration.settled(tree, goal, names, memo) is want


def test_a_run_that_goes_on_where_an_earlier_one_returned_is_refused():
    tree = DecisionTree({}, Counters())
    key = tree.follow(run_of([True]), {"x": 0})
    assert tree.returned(key, {"x": 0})
    tree.leaves[key] = None  # type: ignore[assignment]
    with pytest.raises(NondeterminismError, match="where an earlier run of the same path had returned"):
        tree.follow(run_of([True, False]), {"x": 1})
    # a run that goes on where no run went before is a new branch, not a contradiction
    assert tree.follow(run_of([False, False]), {"x": 2}) == (False, False)
    assert tree.node_at((False,)).parent is tree.root


def test_a_run_that_decides_something_else_at_a_known_node_is_refused():
    tree = DecisionTree({}, Counters())
    tree.follow(run_of([True, True]), {"x": 0})
    other = tracer.Run(max_depth=10)
    other.decisions += [(TERMS[0], True), (TERMS[3], True)]
    with pytest.raises(NondeterminismError, match="one run decided"):
        tree.follow(other, {"x": 1})


def _nodes_alive() -> int:
    return sum(isinstance(o, Node) for o in gc.get_objects())


@pytest.mark.parametrize("release", [True, False])
def test_a_released_tree_is_freed_by_reference_counting(release):
    paths = [([True, False, True, True], None), ([False, True], None), ([True, True], 2),
             ([True, False, False], None)]
    gc.collect()
    gc.disable()
    try:
        before = _nodes_alive()
        tree, _keys = grow(paths)
        assert _nodes_alive() > before
        if release:
            tree.release()
            assert tree.root is None
        del tree
        left = _nodes_alive() - before
    finally:
        gc.enable()
        gc.collect()
    # (unreleased, the kids and parent links are cycles: only a collection frees them)
    assert left == 0 if release else left > 0


def grow_lazy(paths, settle: bool) -> tuple[DecisionTree, list[tuple]]:
    """:func:`grow` with the runs' new decisions kept as tails (the box pass), expanded at the
    end (``settle``: the tails' goals all settled at once)."""
    tree = DecisionTree({}, Counters())
    tree.lazy = True
    keys = _follow_all(tree, paths, same_key=True)
    tree.expand_tails(lambda nodes, tails: settle)
    return tree, keys


def _grow_checked(paths) -> tuple[DecisionTree, list[tuple]]:
    """:func:`grow`, with each path then given to ``returned`` as the explorer does (the runs it
    refuses left out)."""
    tree = DecisionTree({}, Counters())
    return tree, _follow_all(tree, paths, same_key=False)


def _follow_all(tree: DecisionTree, paths, same_key: bool) -> list[tuple]:
    """Each path followed and returned as the explorer does (the runs it refuses left out); its
    key and pin; ``same_key``: the key must be the run's own."""
    keys = []
    for outcomes, pin_at in paths:
        run = run_of(outcomes, pin_at)
        try:
            key = tree.follow(run, {"x": 0, "y": 0})
            new = tree.returned(key, {"x": 0, "y": 0})
        except NondeterminismError:
            continue
        if same_key:
            assert key == run.key
        keys.append((key, pin_at))
        if new:
            tree.leaves[key] = None  # type: ignore[assignment]
    return keys


def _shape(node: Node) -> tuple:
    return (node.prefix(), node.term.id, node.is_pin, dict(node.child), node.other, node.wanted,
            node.depth)


@settings(max_examples=150, deadline=None)
@given(runs)
def test_tails_expand_to_the_nodes_and_goals_that_runs_make_one_by_one(paths):
    eager, keys = _grow_checked(paths)
    lazy, lazy_keys = grow_lazy(paths, settle=False)
    assert lazy_keys == keys  # the same runs refused, the same paths
    assert sorted(map(_shape, lazy.nodes())) == sorted(map(_shape, eager.nodes()))
    assert [n.prefix() for n in lazy.pending] == [n.prefix() for n in eager.pending]


@settings(max_examples=100, deadline=None)
@given(runs)
def test_settled_tails_count_their_goals_and_leave_the_others_in_order(paths):
    eager, _keys = _grow_checked(paths)
    lazy, _lazy_keys = grow_lazy(paths, settle=True)
    left = [n.prefix() for n in lazy.pending]
    every = [n.prefix() for n in eager.pending]
    assert len(left) + lazy.counters.infeasible == len(every)
    it = iter(every)
    assert all(p in it for p in left)  # (in the same order)
    for node in lazy.nodes():  # a node made from a settled tail says so
        twin = eager.node_at(node.prefix())
        assert twin is not None and twin.term is node.term
