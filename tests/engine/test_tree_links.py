"""The decision tree's links (``Node.kids``, ``Node.parent``), which ``DecisionTree.follow``
walks instead of hashing every prefix of a run's path, and the enumeration mode's question
"does this goal's condition name the grid's inputs alone", answered up the parents
(``enumeration.settled``): both agree with their definitions by prefix, on random runs."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from symseed.core import terms as T
from symseed.engine import enumeration, tracer
from symseed.engine.counters import Counters
from symseed.engine.tracer import OTHER, pin_outcome
from symseed.engine.tree import DecisionTree, Goal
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
        keys.append(key)
        if key not in tree.nodes and tree.returned(key, {"x": 0, "y": 0}):
            tree.leaves[key] = None  # type: ignore[assignment]
    return tree, keys


@settings(max_examples=150, deadline=None)
@given(runs)
def test_the_links_are_the_nodes_by_prefix(paths):
    tree, _keys = grow(paths)
    for prefix, node in tree.nodes.items():
        if prefix:
            parent = tree.nodes[prefix[:-1]]
            assert node.parent is parent and parent.kids[prefix[-1]] is node
        else:
            assert node.parent is None
        for o, kid in node.kids.items():
            assert tree.nodes[prefix + (o,)] is kid
            assert o in node.child
    assert len(tree.nodes) == bool(tree.nodes) + sum(len(n.kids) for n in tree.nodes.values())


def _on_grid_by_prefix(tree: DecisionTree, prefix: tuple, names: frozenset[str]) -> bool:
    return all(tree.nodes[prefix[:j]].term.variables() <= names for j in range(len(prefix)))


@settings(max_examples=150, deadline=None)
@given(runs)
def test_settled_up_the_parents_is_settled_by_prefix(paths):
    tree, _keys = grow(paths)
    names = frozenset({"x", "y"})
    memo: dict[int, bool] = {}
    for prefix in sorted(tree.nodes, key=len, reverse=True) + sorted(tree.nodes, key=len):
        node = tree.nodes[prefix]
        for outcome in ([OTHER] if node.is_pin else [True, False]):
            goal = Goal(node, prefix, outcome)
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
    assert tree.nodes[(False,)].parent is tree.nodes[()]


def test_a_run_that_decides_something_else_at_a_known_node_is_refused():
    tree = DecisionTree({}, Counters())
    tree.follow(run_of([True, True]), {"x": 0})
    other = tracer.Run(max_depth=10)
    other.decisions += [(TERMS[0], True), (TERMS[3], True)]
    with pytest.raises(NondeterminismError, match="one run decided"):
        tree.follow(other, {"x": 1})
