"""The lockstep learners' batched update equals applying the updates one by one (issue 15)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from symseed.agents.catrl import CatRL
from symseed.agents.tabular import QLearning, row_max, sequential_update, unchanged

from agent_toys import make_task, session_for


def loop_update(q, rows, cols, target, alpha):
    """The reference: a plain Python loop, targets given (from the Q before the updates)."""
    q = q.copy()
    td = []
    for r, c, t in zip(rows.tolist(), cols.tolist(), target.tolist()):
        e = t - q[r, c]
        td.append(e)
        q[r, c] += alpha * e
    return q, np.array(td)


@st.composite
def updates(draw):
    n_rows = draw(st.integers(1, 4))
    n_cols = draw(st.integers(1, 3))
    n = draw(st.integers(0, 40))  # many more updates than entries: many collisions
    ints = lambda k: st.lists(st.integers(0, k - 1), min_size=n, max_size=n)  # noqa: E731
    rows = np.array(draw(ints(n_rows)), dtype=np.int64)
    cols = np.array(draw(ints(n_cols)), dtype=np.int64)
    finite = st.floats(-100.0, 100.0, allow_nan=False)
    q = np.array(draw(st.lists(finite, min_size=n_rows * n_cols, max_size=n_rows * n_cols)))
    target = np.array(draw(st.lists(finite, min_size=n, max_size=n)))
    alpha = draw(st.sampled_from([0.05, 0.1, 0.3, 0.5, 0.9, 1.0]) | st.floats(0.0, 1.0))
    return q.reshape(n_rows, n_cols), rows, cols, target, alpha


@settings(max_examples=300, deadline=None)
@given(updates())
def test_batched_update_equals_the_loop(case):
    q, rows, cols, target, alpha = case
    want_q, want_td = loop_update(q, rows, cols, target, alpha)
    got = q.copy()
    assert sequential_update(got, rows, cols, target, alpha) is None  # Q-learning's call
    np.testing.assert_allclose(got, want_q, rtol=1e-12, atol=1e-10)
    got = q.copy()
    td = sequential_update(got, rows, cols, target, alpha, want_td=True)  # CAT-RL's call
    np.testing.assert_allclose(got, want_q, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(td, want_td, rtol=1e-12, atol=1e-10)


@given(updates())
@settings(max_examples=100, deadline=None)
def test_no_collision_is_the_plain_update_bit_for_bit(case):
    q, rows, cols, target, alpha = case
    key = rows * q.shape[1] + cols
    _, keep = np.unique(key, return_index=True)
    rows, cols, target = rows[keep], cols[keep], target[keep]
    want = q.copy()
    want[rows, cols] += alpha * (target - want[rows, cols])
    got = q.copy()
    sequential_update(got, rows, cols, target, alpha)
    assert got.tobytes() == want.tobytes()


def test_two_colliding_updates_both_count():
    # Fancy assignment (the old Q-learning) kept one of them: 0.5; the mean TD (the old
    # CAT-RL) gave 0.5 * mean(1, 1) = 0.5 as well; in sequence: 0.5, then 0.75.
    q = np.zeros((2, 2))
    td = sequential_update(q, np.array([1, 1]), np.array([0, 0]), np.array([1.0, 1.0]), 0.5,
                           want_td=True)
    assert q.tolist() == [[0.0, 0.0], [0.75, 0.0]]
    assert td.tolist() == [1.0, 0.5]
    q = np.zeros((1, 1))
    sequential_update(q, np.array([0, 0, 0]), np.array([0, 0, 0]), np.array([1.0, 2.0, 4.0]), 0.5)
    assert q[0, 0] == pytest.approx(((0.5 * 1 + 0.5 * 0) * 0.5 + 0.5 * 2) * 0.5 + 0.5 * 4)


@pytest.mark.parametrize("cls,hyper", [
    (QLearning, {"alpha": 0.5, "gamma": 0.95, "batch": 16}),
    (CatRL, {"alpha": 0.3, "gamma": 0.95, "batch": 8, "refine_every": 50}),
])
def test_learners_apply_every_colliding_update(cls, hyper, monkeypatch):
    """In training, every (cell, action) update of an iteration counts: the learner's table
    after each iteration equals the loop applied to the transitions the learner made."""
    import symseed.agents.catrl as catrl_mod
    import symseed.agents.tabular as tabular_mod

    calls = []

    def spy(q, rows, cols, target, alpha, **kw):
        want_q, want_td = loop_update(q, rows, cols, target, alpha)
        out = sequential_update(q, rows, cols, target, alpha, **kw)
        np.testing.assert_allclose(q, want_q, rtol=1e-12, atol=1e-12)
        if out is not None:
            np.testing.assert_allclose(out, want_td, rtol=1e-12, atol=1e-12)
        calls.append(len(np.unique(rows * q.shape[1] + cols)) < len(rows))
        return out

    monkeypatch.setattr(tabular_mod, "sequential_update", spy)
    monkeypatch.setattr(catrl_mod, "sequential_update", spy)
    task = make_task("chain")
    cls(task, hyper, seed=1).train(session_for(task, episodes=100))
    assert any(calls)  # the chain's lockstep episodes do collide


class _Down:
    """One action: x -> x - 1, reward -1, the episode ends at 0."""

    n_actions = 1

    def step(self, states, actions, rng):
        x = np.maximum(states[:, 0] - 1, 0)
        return x[:, None], np.full(len(x), -1.0), x == 0, x == 0

    def success_at_truncation(self, states):
        return np.zeros(len(states), dtype=bool)


class _At3:
    def sample(self, rng):
        return (3,), 0


@pytest.mark.parametrize("cls", [QLearning, CatRL])
def test_colliding_updates_of_one_iteration_all_count(cls):
    """Regression: 4 lockstep episodes start at x = 3 and make the same update (target -1) in
    the first iteration. In sequence, Q(3) = -(1 - 0.5^4); Q-learning's fancy assignment kept
    one update (-0.5), CAT-RL's mean TD applied once gave -0.5 as well."""
    import dataclasses

    import gymnasium as gym

    task = dataclasses.replace(make_task("chain"), action_space=gym.spaces.Discrete(1),
                               starts=_At3(), dynamics=_Down())
    learner = cls(task, {"alpha": 0.5, "gamma": 0.9, "batch": 4, "epsilon_start": 0.0,
                         "epsilon_min": 0.0}, seed=0)
    learner.train(session_for(task, steps=4))
    leaf = learner.tree.leaves(np.array([[3.0]])) if cls is CatRL else learner.grid.flat(
        np.array([[3.0]]))
    assert learner.q[leaf[0], 0] == pytest.approx(-0.9375)
    if cls is CatRL:
        assert np.concatenate([t[2] for t in learner._td]).tolist() == [-1.0, -0.5, -0.25, -0.125]


def closed_form_with_matmul(q, rows, cols, target, alpha):
    """The closed form as the paper-budget records computed it (at 64f0130): every collision's
    TD errors through the matmul with the weight matrix; the reference for bit identity."""
    q = q.copy()
    n_cols, flat = q.shape[1], q.reshape(-1)
    key = rows * n_cols + cols
    q0 = flat[key]
    d = target - q0
    n = len(key)
    if n > 1:
        order = np.argsort(key, kind="stable")
        ks = key[order]
        first = np.empty(n, dtype=bool)
        first[0] = True
        np.not_equal(ks[1:], ks[:-1], out=first[1:])
        if not first.all():
            starts = np.flatnonzero(first)
            group = np.cumsum(first) - 1
            rank = np.arange(n) - starts[group]
            counts = np.diff(np.append(starts, n))
            ds = d[order]
            w = alpha * (1.0 - alpha) ** (counts[group] - 1 - rank)
            flat[ks[starts]] = q0[order[starts]] + np.bincount(group, w * ds)
            m = int(counts.max())
            r = np.arange(m)
            e = r[:, None] - r[None, :]
            weights = np.where(e >= 0, alpha * (1.0 - alpha) ** np.maximum(e, 0), 0.0)
            G = np.zeros((len(starts), m))
            G[group, rank] = ds
            S = G @ weights.T
            seen = ds - np.where(rank > 0, S[group, np.maximum(rank - 1, 0)], 0.0)
            td = np.empty(n)
            td[order] = seen
            return q, td
    flat[key] = q0 + alpha * d
    return q, d


@st.composite
def pair_collisions(draw):
    """Updates of distinct entries, some of them twice (the usual collision of a batch)."""
    n_rows, n_cols = draw(st.integers(1, 30)), draw(st.integers(1, 3))
    entries = draw(st.lists(st.integers(0, n_rows * n_cols - 1), min_size=1, max_size=40,
                            unique=True))
    twice = draw(st.lists(st.sampled_from(entries), max_size=len(entries), unique=True))
    keys = np.array(draw(st.permutations(entries + twice)), dtype=np.int64)
    finite = st.floats(-1000.0, 1000.0, allow_nan=False)
    q = np.array(draw(st.lists(finite, min_size=n_rows * n_cols, max_size=n_rows * n_cols)))
    target = np.array(draw(st.lists(finite, min_size=len(keys), max_size=len(keys))))
    alpha = draw(st.sampled_from([0.05, 0.1, 0.5]) | st.floats(0.001, 1.0))
    return q.reshape(n_rows, n_cols), keys // n_cols, keys % n_cols, target, alpha


@settings(max_examples=80, deadline=None)
@given(updates() | pair_collisions())
def test_update_is_bit_for_bit_the_records_closed_form(case):
    """The faster update (powers looked up, two-update collisions without the matmul) leaves
    the same Q bytes and TD errors as the closed form the committed records were made with."""
    q, rows, cols, target, alpha = case
    want_q, want_td = closed_form_with_matmul(q, rows, cols, target, alpha)
    got = q.copy()
    td = sequential_update(got, rows, cols, target, alpha, want_td=True)
    assert got.tobytes() == want_q.tobytes()
    assert td.tobytes() == want_td.tobytes()
    got = q.copy()
    sequential_update(got, rows, cols, target, alpha)
    assert got.tobytes() == want_q.tobytes()


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 70), st.integers(1, 5), st.integers(0, 2**32 - 1))
def test_row_helpers_are_numpys_reductions(n, k, seed):
    rng = np.random.default_rng(seed)
    x = rng.integers(-3, 3, size=(n, k)).astype(np.float64)  # ties and zeros
    assert row_max(x).tobytes() == x.max(axis=1).tobytes()  # bit for bit without -0.0
    x[rng.random((n, k)) < 0.2] = -0.0
    assert np.array_equal(row_max(x), x.max(axis=1))  # a zero's sign may differ
    y = np.where(rng.random((n, k)) < 0.7, x, x + 1)
    assert np.array_equal(unchanged(x, y), (x == y).all(axis=1))
