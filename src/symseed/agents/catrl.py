"""CAT-RL: Q-learning over a Conditional Abstraction Tree that refines itself while learning.

Reimplemented from Dadvar, Nayyar and Srivastava, "Conditional Abstraction Trees for
Sample-Efficient Reinforcement Learning" (UAI 2023) and the notes in the project's
environments.md (after AAIR-lab/CAT-RL's ``method_catrl.py`` and ``src/abstraction.py``):

* The state variables live on an integer lattice (integer variables as they are; each real
  variable cut into ``lattice`` cells over its bounds, as CAT-RL scales Mountain Car by 1/0.001).
  Abstract states are the leaves of a tree of axis-aligned boxes over the lattice; at the start
  every variable is split once at its midpoint (2^d leaves).
* Q-learning over the leaves. An abstract action repeats the chosen action until the leaf
  changes, the state does not change (a wall), the episode ends, or ``max_abstract_steps``
  repeats; its reward is the undiscounted sum, and it makes one update
  ``Q(l, a) += alpha (R + gamma max Q(l', .) - Q(l, a))`` (no bootstrap at a terminal state).
* Refinement: every ``refine_every`` training episodes, if the success rate of the last
  ``refine_every`` episodes is below ``refine_below``, each leaf is scored by the maximum over
  actions of var(TD) / |mean(TD)| of the TD errors of its updates since the last refinement;
  the top k leaves are split, every variable of width > 1 halved (CAT-RL splits all variables),
  the children inheriting the parent's Q-values.
* Epsilon-greedy with epsilon decayed multiplicatively per episode to ``epsilon_min``.

Choices the paper (or its code) leaves open, and ours:

* When to collect TD errors: CAT-RL's code runs a separate phase of ``eval_episodes`` (100)
  extra episodes after each check; we use the TD errors of the normal training episodes since
  the last refinement, so every episode counts towards the budget the same way.
* How many leaves to split: CAT-RL clusters log2 of the normalised scores with k-means (3
  clusters, scikit-learn) and splits the leaves in the top score's cluster, capped at ``k_cap``;
  we do the same with ``scipy.cluster.vq.kmeans2`` (seeded: deterministic); with fewer than 3
  distinct scores, the leaves sharing the top score. Scores need >= 2 updates of a (leaf,
  action); a zero mean with nonzero variance scores as var / 1e-9.
* Q-values of new leaves: copied from the parent (CAT-RL's "from_ancestor"; its grid worlds use
  a concrete Q-table, "from_concrete", which would be plain tabular learning alongside).
* The time limit ends an episode; an abstract action cut by it, or by a refinement while it
  runs, is not used for an update (a refinement restarts running abstract actions).
* Ties in Q during training are broken uniformly at random (with all Q-values 0 under a sparse
  reward, CAT-RL's ``argmax`` would always pick the first action); greedy evaluation takes the
  first maximum.
* Batching: ``batch`` episodes run in lockstep. The abstract actions that end in one iteration
  make their updates as if one after the other in slot order
  (:func:`symseed.agents.tabular.sequential_update`): several updates of the same (leaf, action)
  all count, none dropped or averaged, and each TD error recorded for refinement is the one its
  update saw (after the earlier updates of that iteration). What remains different from one
  episode at a time is only the order of the lockstep episodes: the targets' bootstrap term
  ``max Q(l', .)`` (and the next abstract actions' choice) does not see the updates of the same
  iteration.

Deterministic for a seed.
"""

from __future__ import annotations

import itertools
from typing import Any, NamedTuple

import numpy as np

from symseed.agents.dynamics import VecDynamics
from symseed.agents.learner import Session, Task, discrete_actions
from symseed.agents.metrics import Grid, lattice_or_bins
from symseed.agents.tabular import (
    EpisodeSlots,
    EpsilonGreedy,
    count_nonzero,
    row_max,
    sequential_update,
    task_dynamics,
    unchanged,
)

HYPERPARAMS = ("alpha", "gamma", "epsilon_start", "epsilon_min", "epsilon_decay",
               "refine_every", "refine_below", "k_cap", "max_abstract_steps", "batch", "lattice")


def _halves(lo: int, hi: int) -> list[tuple[int, int]]:
    """[lo, hi) halved at CAT-RL's split point ceil(lo + (hi - lo) / 2), if wider than 1."""
    if hi - lo <= 1:
        return [(lo, hi)]
    mid = lo + (hi - lo + 1) // 2
    return [(lo, mid), (mid, hi)]


class AbstractionTree:
    """The leaves of the tree (boxes [lo, hi) on the lattice) and a dense cell -> leaf map."""

    def __init__(self, lattice: Grid) -> None:
        self.lattice = lattice
        shape = tuple(lattice.bins)
        self.leaf_of = np.zeros(shape, dtype=np.int64)
        self._leaf_flat = self.leaf_of.reshape(-1)  # a view: split() writes leaf_of in place
        self.lo = np.zeros((1, len(shape)), dtype=np.int64)
        self.hi = np.array([shape], dtype=np.int64)
        self.depth = [0]
        low, scale, top, strides, wrap = lattice._arrays()
        if wrap.any():  # pragma: no cover - a learner's lattice never wraps (lattice_or_bins)
            raise ValueError("AbstractionTree needs a lattice without periodic variables")
        self._cells = (low, scale, top, strides)
        self.split([0])

    @property
    def n_leaves(self) -> int:
        return len(self.lo)

    def leaves(self, states: np.ndarray) -> np.ndarray:
        """The leaf of each state (B, d): ``lattice.flat``'s cells, with the same float
        operations, in fewer numpy calls."""
        low, scale, top, strides = self._cells
        u = states - low
        u *= scale
        np.maximum(u, 0.0, out=u)
        np.minimum(u, top, out=u)
        leaves: np.ndarray = self._leaf_flat[u.astype(np.int64) @ strides]
        return leaves

    def refinable(self) -> np.ndarray:
        return np.asarray(((self.hi - self.lo) > 1).any(axis=1))

    def split(self, leaves: list[int]) -> list[tuple[int, list[int]]]:
        """Split each leaf into its halves; return (parent, child ids) pairs (the first child
        keeps the parent's id)."""
        out = []
        for leaf in leaves:
            parts = [_halves(int(a), int(b)) for a, b in zip(self.lo[leaf], self.hi[leaf])]
            boxes = list(itertools.product(*parts))
            if len(boxes) == 1:
                continue
            ids = [leaf] + list(range(self.n_leaves, self.n_leaves + len(boxes) - 1))
            self.lo = np.vstack([self.lo, np.zeros((len(boxes) - 1, self.lo.shape[1]), np.int64)])
            self.hi = np.vstack([self.hi, np.zeros((len(boxes) - 1, self.hi.shape[1]), np.int64)])
            depth = self.depth[leaf] + 1
            self.depth.extend([depth] * (len(boxes) - 1))
            self.depth[leaf] = depth
            for i, box in zip(ids, boxes):
                self.lo[i] = [a for a, _ in box]
                self.hi[i] = [b for _, b in box]
                self.leaf_of[tuple(slice(a, b) for a, b in box)] = i
            out.append((leaf, ids))
        return out


class CatRL(EpsilonGreedy):
    """CAT-RL (see the module docstring for the algorithm and our choices)."""

    ALGO, HYPERPARAMS, ALPHA, BATCH = "cat-rl", HYPERPARAMS, 0.05, 8

    def __init__(self, task: Task, hyperparams: dict[str, Any], seed: int) -> None:
        super().__init__(task, hyperparams, seed)
        hp = self.hyperparams
        self.refine_every = int(hp.get("refine_every", 100))
        self.refine_below = float(hp.get("refine_below", 0.8))
        self.k_cap = int(hp.get("k_cap", 20))
        self.max_abstract_steps = int(hp.get("max_abstract_steps", 100))
        self.tree = AbstractionTree(lattice_or_bins(task.spec, hp.get("lattice", 64), "lattice"))
        self.n_actions = discrete_actions(task)
        self.q = np.zeros((self.tree.n_leaves, self.n_actions))
        self._td: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.refinements: list[int] = []  # leaves split at each refinement

    # -- acting ---------------------------------------------------------------------------
    def greedy(self, states: np.ndarray, obs: np.ndarray | None = None) -> np.ndarray:
        actions: np.ndarray = self.q.take(self.tree.leaves(states), axis=0).argmax(axis=1)
        return actions

    def _explore(self, leaves: np.ndarray, epsilon: float, rng: np.random.Generator) -> np.ndarray:
        n, n_actions = len(leaves), self.n_actions
        q = self.q.take(leaves, axis=0)
        # q + noise * 1e-9 * (q is the row's max), the ties' noise drawn as one flat block
        noise = rng.random(n * n_actions).reshape(n, n_actions)
        noise *= 1e-9
        noise *= q == row_max(q)[:, None]
        noise += q
        best = noise.argmax(1)
        explore = rng.random(n) < epsilon
        return np.where(explore, rng.integers(n_actions, size=n), best)

    # -- refinement -----------------------------------------------------------------------
    def _scores(self) -> np.ndarray:
        """Per leaf: max over actions of var(TD) / |mean(TD)| (0 where undefined)."""
        scores = np.zeros(self.tree.n_leaves)
        if not self._td:
            return scores
        leaf = np.concatenate([t[0] for t in self._td])
        act = np.concatenate([t[1] for t in self._td])
        td = np.concatenate([t[2] for t in self._td])
        key = leaf * self.n_actions + act
        size = self.tree.n_leaves * self.n_actions
        cnt = np.bincount(key, minlength=size)
        s1 = np.bincount(key, td, minlength=size)
        s2 = np.bincount(key, td * td, minlength=size)
        ok = cnt >= 2
        mean = np.where(ok, s1 / np.maximum(cnt, 1), 0.0)
        var = np.where(ok, np.maximum(s2 / np.maximum(cnt, 1) - mean * mean, 0.0), 0.0)
        ratio = np.where(ok, var / np.maximum(np.abs(mean), 1e-9), 0.0)
        per_leaf: np.ndarray = ratio.reshape(self.tree.n_leaves, self.n_actions).max(axis=1)
        return per_leaf

    def _choose(self, scores: np.ndarray, rng_seed: int) -> list[int]:
        from scipy.cluster.vq import kmeans2

        cand = np.flatnonzero((scores > 0) & self.tree.refinable())
        if len(cand) == 0:
            return []
        order = cand[np.argsort(-scores[cand], kind="stable")]
        s = np.maximum(scores[order], 1.0)
        x = np.log2(s / max(s[-1], 1.0))
        if len(np.unique(x)) < 3:
            q = int((x == x[0]).sum())
        else:
            _, labels = kmeans2(x.reshape(-1, 1), 3, seed=rng_seed, minit="++")
            q = int((labels == labels[0]).sum())
        chosen: list[int] = order[: min(self.k_cap, q)].tolist()
        return chosen

    def refine(self, rng_seed: int) -> int:
        """Split the most unstable leaves; return how many were split."""
        chosen = self._choose(self._scores(), rng_seed)
        self._td.clear()
        splits = self.tree.split(chosen)
        if splits:
            grow = self.tree.n_leaves - len(self.q)
            self.q = np.vstack([self.q, np.zeros((grow, self.n_actions))])
            for parent, ids in splits:
                self.q[ids] = self.q[parent]
        self.refinements.append(len(splits))
        return len(splits)

    # -- training -------------------------------------------------------------------------
    def train(self, session: Session) -> None:
        rng = np.random.default_rng(self.seed)
        dyn = task_dynamics(self.task, self.batch)
        slots = EpisodeSlots(self.task, self.batch)
        running = _AbstractActions(self.batch)

        def begin(rows: np.ndarray) -> None:
            started = slots.begin(rows, session, rng)
            if len(started):
                restart(started)

        def restart(rows: np.ndarray, leaves: np.ndarray | None = None) -> None:
            """New abstract actions in these slots (``leaves``: their states' leaves, if
            known)."""
            if leaves is None:
                leaves = self.tree.leaves(slots.states[rows])
            running.leaf0[rows] = leaves
            running.act[rows] = self._explore(leaves, self.epsilon(session.episodes_done), rng)
            running.acc[rows] = 0.0
            running.reps[rows] = 0

        begin(np.arange(self.batch))
        next_refine = self.refine_every
        every = np.arange(self.batch)
        while True:
            idx = slots.running(session)
            if len(idx) == 0:
                break
            if len(idx) == self.batch:  # every slot runs (the usual case): whole arrays, no gathers
                idx = every
            step = self._advance(dyn, slots, running, idx, session, rng)
            if count_nonzero(step.end_abs):
                restart(*self._learn(running, idx, step, slots))
            ended = step.term | step.at_limit if step.any_limit else step.term
            e = ended.nonzero()[0]
            if len(e):
                succ = step.succ
                if step.any_limit and count_nonzero(step.trunc):
                    succ = succ.copy()
                    succ[step.trunc] = dyn.success_at_truncation(step.nxt[step.trunc])
                slots.end(idx[e], succ[e], session)
                begin(idx[e])
            if session.episodes_done >= next_refine:
                next_refine += self.refine_every
                recent = session.log.episode_success[-self.refine_every:]
                if np.mean(recent) < self.refine_below and self.refine(
                        self.seed * 1_000_003 + session.episodes_done):
                    active = np.flatnonzero(slots.active)
                    if len(active):
                        restart(active)
            session.maybe_evaluate(self)
        session.finish(self)

    def _advance(self, dyn: VecDynamics, slots: EpisodeSlots, running: _AbstractActions,
                 idx: np.ndarray, session: Session, rng: np.random.Generator) -> _Step:
        """One step of the running slots ``idx`` (all of them: whole arrays, no gathers), and
        where it ends abstract actions and episodes."""
        states, length, ret = slots.states, slots.length, slots.ret
        n = len(idx)
        if n == self.batch:
            nxt, r, term, succ = dyn.step(states, running.act, rng)
            stalled = unchanged(nxt, states)
            states[:] = nxt
            length += 1
            ret += r
            running.acc += r
            running.reps += 1
            length_i, reps_i, leaf0_i = length, running.reps, running.leaf0
        else:
            s = states.take(idx, axis=0)
            nxt, r, term, succ = dyn.step(s, running.act[idx], rng)
            stalled = unchanged(nxt, s)
            states[idx] = nxt
            length[idx] += 1
            ret[idx] += r
            running.acc[idx] += r
            running.reps[idx] += 1
            length_i, reps_i, leaf0_i = length[idx], running.reps[idx], running.leaf0[idx]
        session.add_steps(n)
        session.visits.add(nxt)
        leaf1 = self.tree.leaves(nxt)
        at_limit = length_i >= self.task.max_steps
        end_abs = (leaf1 != leaf0_i) | term | stalled | (reps_i >= self.max_abstract_steps)
        any_limit = bool(count_nonzero(at_limit))
        trunc = at_limit  # all False without a slot at the limit
        if any_limit:
            trunc = at_limit & ~term
            end_abs &= ~trunc
        return _Step(nxt, term, succ, leaf1, at_limit, trunc, end_abs, any_limit)

    def _learn(self, running: _AbstractActions, idx: np.ndarray, step: _Step,
               slots: EpisodeSlots) -> tuple[np.ndarray, np.ndarray]:
        """The updates of the abstract actions that ended (their TD errors kept for
        refinement, and told the slots' episodes); the slots whose episode goes on, with their
        new leaves."""
        j = step.end_abs.nonzero()[0]
        rows = j if len(idx) == self.batch else idx[j]  # idx: every slot, or some of them
        l0, a, l1, term = running.leaf0[rows], running.act[rows], step.leaf1[j], step.term[j]
        target = running.acc[rows] + self.gamma * np.where(
            term, 0.0, row_max(self.q.take(l1, axis=0)))
        td = sequential_update(self.q, l0, a, target, self.alpha, want_td=True)
        assert td is not None
        self._td.append((l0, a, td))
        if slots.wants_td:
            slots.add_td(rows, td)
        if not count_nonzero(term):
            return rows, l1
        live = ~term
        return rows[live], l1[live]


class _AbstractActions:
    """The abstract action each slot runs: the leaf it started in, the action it repeats, the
    reward it has gathered and its repeats so far."""

    def __init__(self, batch: int) -> None:
        self.leaf0 = np.zeros(batch, dtype=np.int64)
        self.act = np.zeros(batch, dtype=np.int64)
        self.acc = np.zeros(batch)
        self.reps = np.zeros(batch, dtype=np.int64)


class _Step(NamedTuple):
    """One step of the running slots: the next states, per running slot whether its episode
    terminated, succeeded, hit the time limit (``at_limit``; ``trunc``: without terminating) and
    whether its abstract action ended; the next states' leaves; whether any running slot
    hit the time limit."""

    nxt: np.ndarray
    term: np.ndarray
    succ: np.ndarray
    leaf1: np.ndarray
    at_limit: np.ndarray
    trunc: np.ndarray
    end_abs: np.ndarray
    any_limit: bool
