"""Tabular Q-learning (the paper's eq. 3) over a grid of the state, vectorised in numpy.

``Q(s, a) <- Q(s, a) + alpha [r + gamma max_a' Q(s', a') - Q(s, a)]`` with epsilon-greedy
exploration, over a documented discretisation: each real state variable is cut into equal-width
bins over its bounds (``grid`` in ``configs/q-learning.yaml``, per environment), each integer
variable is used as it is (one cell per value). A terminal transition has no bootstrap term; a
time-limit truncation keeps it (the state is not terminal).

The learner runs ``batch`` episodes in lockstep on the environment's batched dynamics
(:mod:`symseed.agents.dynamics`): one iteration steps every running episode, computes every
target from the Q-table as it was before the iteration, then applies the updates as if one
after the other in slot order (:func:`sequential_update`): when several episodes update the same
(cell, action) in one iteration, every update counts (none is dropped or averaged). What
remains different from one transition at a time is only the order of the lockstep episodes: a
transition's bootstrap term ``max_a' Q(s', a')`` (and its epsilon-greedy action) does not see
the updates made in the same iteration by the other episodes, as if the transitions of an
iteration had been observed together. Epsilon decays per finished episode:
``epsilon = max(epsilon_min, epsilon_start * epsilon_decay ** episodes)``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from symseed.agents.dynamics import GymDynamics, VecDynamics
from symseed.agents.learner import (
    AdaptiveStartSampler,
    Learner,
    Session,
    State,
    Task,
    discrete_actions,
    is_adaptive,
    needs_td,
)
from symseed.agents.metrics import Grid, lattice_or_bins

HYPERPARAMS = ("alpha", "gamma", "epsilon_start", "epsilon_min", "epsilon_decay", "batch",
               "grid", "q_init")


def task_dynamics(task: Task, batch: int) -> VecDynamics:
    """The task's batched dynamics, or Gymnasium instances stepped one by one."""
    if task.dynamics is not None:
        return task.dynamics
    return GymDynamics(task.make_env, batch, task.get_state, task.set_state)


def check_hyperparams(algo: str, hyperparams: dict[str, Any], known: tuple[str, ...]) -> None:
    from symseed.errors import UsageError

    unknown = sorted(set(hyperparams) - set(known))
    if unknown:
        raise UsageError(
            f"{algo}: unknown hyperparameter {unknown[0]!r}; known: {', '.join(known)}"
        )
    for k, v in hyperparams.items():
        if k in ("grid", "lattice"):  # bins per real variable: one count or one per variable
            ok = _count(v) or (isinstance(v, (list, tuple)) and bool(v)
                               and all(_count(b) for b in v))
            want = "a positive integer or a list of them"
        elif k in _INT_LIMITS:
            most = _INT_LIMITS[k]
            x = _number(v)
            ok, want = _count(v) and x is not None and x <= most, f"a whole number in 1..{most:,}"
        elif k in _INT_HYPERPARAMS:
            ok, want = _count(v), "a positive integer"
        elif k in RANGES:
            lo, hi, want = RANGES[k]
            x = _number(v)
            ok = x is not None and lo(x) and hi(x)
        else:
            ok, want = _number(v) is not None, "a finite number"
        if not ok:
            raise UsageError(f"{algo}: hyperparameter {k!r} must be {want}, got {v!r}")


_INT_HYPERPARAMS = ("batch", "refine_every", "k_cap", "max_abstract_steps")
#: the most episodes a tabular learner steps in lockstep (``batch``: one environment, or one row
#: of its batched dynamics, each), as the deep learners' ``n_envs``
MAX_BATCH = 4096
_INT_LIMITS = {"batch": MAX_BATCH}


#: a test of a real hyperparameter's value against one end of its range
Bound = Callable[[float], bool]


def _above(bound: float) -> Bound:
    return lambda x: x > bound


def _at_least(bound: float) -> Bound:
    return lambda x: x >= bound


def _at_most(bound: float) -> Bound:
    return lambda x: x <= bound


#: the ranges of the tabular learners' real hyperparameters: (lower test, upper test, wording)
RANGES: dict[str, tuple[Bound, Bound, str]] = {
    "alpha": (_above(0), _at_most(1), "a learning rate in (0, 1]"),
    "gamma": (_at_least(0), _at_most(1), "a discount in [0, 1]"),
    "epsilon_start": (_at_least(0), _at_most(1), "a probability in [0, 1]"),
    "epsilon_min": (_at_least(0), _at_most(1), "a probability in [0, 1]"),
    "epsilon_decay": (_above(0), _at_most(1), "a per-episode factor in (0, 1]"),
    "refine_below": (_at_least(0), math.isfinite,
                     "a success-rate threshold >= 0 (above 1: refine at every check)"),
}


def _number(v: object) -> float | None:
    """``v`` as a finite float (a number, or text such as YAML's ``1e-3``), else None."""
    if isinstance(v, bool) or not isinstance(v, (numbers.Real, str)):
        return None
    try:
        x = float(v)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


def _count(v: object) -> bool:
    x = _number(v)
    return x is not None and x == int(x) and x >= 1


#: how many entries of an array are nonzero (True): ``x.any()`` without its Python wrapper
count_nonzero = np.count_nonzero


def row_max(x: np.ndarray) -> np.ndarray:
    """``x.max(axis=1)`` of a (B, k) array as k - 1 elementwise maxima, several times faster for
    a few columns. The same values; only where a row's maximum is a zero of both signs may the
    sign differ (numpy's reduction pairs the columns in its own order), which no use here can
    show: a Q-table never holds -0.0, ``x == max`` holds for either zero and ``acc + gamma *
    max`` (``acc`` never -0.0) is the same for either."""
    m: np.ndarray = x[:, 0]
    for k in range(1, x.shape[1]):
        m = np.maximum(m, x[:, k])
    return m if x.shape[1] > 1 else m.copy()


def unchanged(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per row of two (B, d) arrays, whether they are equal: ``(a == b).all(axis=1)``."""
    same: np.ndarray = a[:, 0] == b[:, 0]
    for k in range(1, a.shape[1]):
        same &= a[:, k] == b[:, k]
    return same


def sequential_update(
    q: np.ndarray, rows: np.ndarray, cols: np.ndarray, target: np.ndarray, alpha: float,
    *, want_td: bool = False,
) -> np.ndarray | None:
    """Apply ``q[r, c] += alpha (t - q[r, c])`` for each (r, c, t) in order, in place.

    The targets are given (computed before any of these updates). Equal to a Python loop over
    the updates, none dropped: ``m`` updates of one entry with targets ``t_1 .. t_m`` leave
    ``q_m = q_0 + sum_i alpha (1 - alpha)^(m - i) (t_i - q_0)`` (the closed form of the loop; an
    entry updated once gets exactly ``q_0 + alpha (t - q_0)``). With ``want_td``, returns each
    update's TD error as the loop would see it, ``t_i - q_(i-1)`` (else None). ``q`` must be
    C-contiguous (its flat view is written).
    """
    if not q.flags.c_contiguous:  # pragma: no cover - reshape would copy: updates lost
        raise ValueError("sequential_update needs a C-contiguous table")
    n_cols = q.shape[1]
    flat = q.reshape(-1)
    key = rows * n_cols + cols
    q0 = flat[key]
    d = target - q0
    n = len(key)
    if n > 1:
        order = key.argsort(kind="stable")  # slot order kept within an entry
        ks = key[order]
        first = np.empty(n, dtype=bool)
        first[0] = True
        np.not_equal(ks[1:], ks[:-1], out=first[1:])
        if count_nonzero(first) < n:
            return _colliding_update(flat, q0, d, order, ks, first, alpha, want_td)
    flat[key] = q0 + alpha * d  # no entry updated twice: the plain update
    return d if want_td else None


def _colliding_update(flat: np.ndarray, q0: np.ndarray, d: np.ndarray, order: np.ndarray,
                      ks: np.ndarray, first: np.ndarray, alpha: float,
                      want_td: bool) -> np.ndarray | None:
    """:func:`sequential_update` when some entry is updated more than once (sorted by entry)."""
    n = len(ks)
    starts = first.nonzero()[0]
    group = first.cumsum()
    group -= 1  # entry of each sorted update
    # its place among the entry's updates (0-based)
    rank = (_ARANGE[:n] if n <= len(_ARANGE) else np.arange(n)) - starts[group]
    counts = np.empty(len(starts), dtype=np.int64)  # updates per entry
    np.subtract(starts[1:], starts[:-1], out=counts[:-1])
    counts[-1] = n - starts[-1]
    ds = d[order]
    w = alpha * _decay_powers(alpha, n)[counts[group] - 1 - rank]
    flat[ks[starts]] = q0[order[starts]] + np.bincount(group, w * ds)
    if not want_td:
        return None
    # q_r - q_0 after an entry's first r + 1 updates: S[g, r] = sum_(j <= r) W[r, j] d_j.
    m = int(counts.max())
    if m == 2 and not count_nonzero(ds == 0.0):
        # the usual collision: only S[g, 0] = W[0, 0] d_0 + 0 d_1 is used, which any order of
        # the matmul's sum (fused or not) rounds to alpha d_0, and with no d zero the sign of
        # a zero S cannot show: the same TD errors bit for bit, without the matmul
        seen = ds.copy()
        second = rank.nonzero()[0]
        seen[second] -= alpha * ds[second - 1]
        td = np.empty(n)
        td[order] = seen
        return td
    G = np.zeros((len(starts), m))
    G[group, rank] = ds
    S = G @ _weights(alpha, m).T
    seen = ds - np.where(rank > 0, S[group, np.maximum(rank - 1, 0)], 0.0)
    td = np.empty(n)
    td[order] = seen
    return td


_WEIGHTS: dict[tuple[float, int], np.ndarray] = {}
_POWERS: dict[float, np.ndarray] = {}


def _decay_powers(alpha: float, n: int) -> np.ndarray:
    """(1 - alpha)^e for e = 0 .. n - 1 (at least), computed as ``(1 - alpha) ** e`` over an
    integer array, as the update did it per call: the same values, looked up."""
    pw = _POWERS.get(alpha)
    if pw is None or len(pw) < n:
        pw = (1.0 - alpha) ** np.arange(max(n, MAX_BATCH))
        if len(_POWERS) < 256:
            _POWERS[alpha] = pw
    return pw
_ARANGE = np.arange(MAX_BATCH)


def _weights(alpha: float, m: int) -> np.ndarray:
    """W[r, j] = alpha (1 - alpha)^(r - j) for j <= r, else 0 (m x m)."""
    w = _WEIGHTS.get((alpha, m))
    if w is None:
        r = np.arange(m)
        e = r[:, None] - r[None, :]
        w = np.where(e >= 0, alpha * (1.0 - alpha) ** np.maximum(e, 0), 0.0)
        if len(_WEIGHTS) < 256:
            _WEIGHTS[(alpha, m)] = w
    return w


class EpisodeSlots:
    """The lockstep episodes of a tabular learner: their states and running totals."""

    def __init__(self, task: Task, batch: int) -> None:
        d = len(task.spec.names)
        self.task = task
        self.states = np.zeros((batch, d))
        self.active = np.zeros(batch, dtype=bool)
        self.ret = np.zeros(batch)
        self.length = np.zeros(batch, dtype=np.int64)
        self.start = np.full(batch, -1, dtype=np.int64)
        #: an adaptive strategy's starts, and the task of each slot's start (told the episode's
        #: success); None for the others
        self._adaptive: AdaptiveStartSampler | None = (
            task.starts if is_adaptive(task.starts) else None)
        self.start_task = np.full(batch, -1, dtype=np.int64)
        #: whether the strategy is told each episode's mean absolute TD error (``score:
        #: td-error``), and each slot's running sum of absolute TD errors and updates
        self.wants_td = needs_td(task.starts)
        self.td_sum = np.zeros(batch)
        self.td_count = np.zeros(batch, dtype=np.int64)

    def add_td(self, rows: np.ndarray, td: np.ndarray) -> None:
        """The TD errors of one update in each of these (distinct) slots' episodes."""
        self.td_sum[rows] += np.abs(td)
        self.td_count[rows] += 1

    def begin(self, rows: np.ndarray, session: Session, rng: np.random.Generator) -> np.ndarray:
        """Start new episodes in these slots, in order, as far as the budget allows; count
        their start states as visits; return the slots that started (the others stop)."""
        n = len(rows)
        if session.episodes is not None:
            n = min(n, session.episodes - session.episodes_started)
        elif not session.may_start_episode():
            n = 0
        started, stopped = rows[:n], rows[n:]
        self.active[stopped] = False
        draws: list[tuple[State, int, int]] | list[tuple[State, int]]
        adaptive = self._adaptive
        if n and adaptive is not None:
            draws = [adaptive.sample_task(rng) for _ in range(n)]
            self.start_task[started] = [d[2] for d in draws]
        elif n:
            draws = [self.task.starts.sample(rng) for _ in range(n)]
        if n:
            session.episodes_started += n
            self.states[started] = [d[0] for d in draws]
            self.start[started] = [d[1] for d in draws]
            self.active[started] = True
            self.ret[started] = 0.0
            self.length[started] = 0
            self.td_sum[started] = 0.0
            self.td_count[started] = 0
            session.visits.add(self.states[started])
        return started

    def end(self, rows: np.ndarray, success: np.ndarray, session: Session) -> None:
        """Record the episodes of these slots as finished (in order)."""
        session.end_episodes(self.ret[rows], self.length[rows], success, self.start[rows])
        if self._adaptive is None:
            return
        if self.wants_td:
            count = self.td_count[rows]
            mean = np.where(count > 0, self.td_sum[rows] / np.maximum(count, 1), np.nan)
            self._adaptive.observe(self.start_task[rows], success, mean)
        else:
            self._adaptive.observe(self.start_task[rows], success)

    def running(self, session: Session) -> np.ndarray:
        """Indices of the running episodes, cut to the steps left in a step budget."""
        idx = self.active.nonzero()[0]
        left = session.steps_left()
        if left is not None and left < len(idx):
            self.active[idx[left:]] = False  # the budget ends these episodes unfinished
            idx = idx[:left]
        return idx


class EpsilonGreedy(Learner):
    """A tabular learner's checked hyperparameters (``ALGO``'s, among ``HYPERPARAMS``), its
    step size (default ``ALPHA``), discount and batch (default ``BATCH``), and its exploration:
    epsilon decaying exponentially with the episodes done, from ``epsilon_start`` down to
    ``epsilon_min``."""

    ALGO: ClassVar[str]
    HYPERPARAMS: ClassVar[tuple[str, ...]]
    ALPHA: ClassVar[float]
    BATCH: ClassVar[int]

    def __init__(self, task: Task, hyperparams: dict[str, Any], seed: int) -> None:
        super().__init__(task, hyperparams, seed)
        check_hyperparams(self.ALGO, self.hyperparams, self.HYPERPARAMS)
        hp = self.hyperparams
        self.alpha = float(hp.get("alpha", self.ALPHA))
        self.gamma = float(hp.get("gamma", 0.99))
        self.epsilon_start = float(hp.get("epsilon_start", 1.0))
        self.epsilon_min = float(hp.get("epsilon_min", 0.05))
        self.epsilon_decay = float(hp.get("epsilon_decay", 0.999))
        self.batch = int(hp.get("batch", self.BATCH))

    def epsilon(self, episodes: int) -> float:
        return max(self.epsilon_min, self.epsilon_start * self.epsilon_decay**episodes)


class QLearning(EpsilonGreedy):
    """Tabular Q-learning, epsilon-greedy, ``batch`` episodes in lockstep (module docstring)."""

    ALGO, HYPERPARAMS, ALPHA, BATCH = "q-learning", HYPERPARAMS, 0.1, 32

    def __init__(self, task: Task, hyperparams: dict[str, Any], seed: int) -> None:
        super().__init__(task, hyperparams, seed)
        self.grid: Grid = lattice_or_bins(task.spec, self.hyperparams.get("grid", 20))
        n_actions = discrete_actions(task)
        self.q = np.full((self.grid.size, n_actions), float(self.hyperparams.get("q_init", 0.0)))


    def greedy(self, states: np.ndarray, obs: np.ndarray | None = None) -> np.ndarray:
        actions: np.ndarray = self.q[self.grid.flat(states)].argmax(axis=1)
        return actions

    def train(self, session: Session) -> None:
        rng = np.random.default_rng(self.seed)
        dyn = task_dynamics(self.task, self.batch)
        q, grid, alpha, gamma = self.q, self.grid, self.alpha, self.gamma
        n_actions = q.shape[1]
        max_steps = self.task.max_steps
        slots = EpisodeSlots(self.task, self.batch)
        slots.begin(np.arange(self.batch), session, rng)
        states, length, ret = slots.states, slots.length, slots.ret
        while True:
            idx = slots.running(session)
            n = len(idx)
            if n == 0:
                break
            s = states[idx]
            c = grid.flat(s)
            explore = rng.random(n) < self.epsilon(session.episodes_done)
            a = np.where(explore, rng.integers(n_actions, size=n), q[c].argmax(axis=1))
            nxt, r, term, succ = dyn.step(s, a, rng)
            c2 = grid.flat(nxt)
            target = r + gamma * np.where(term, 0.0, q[c2].max(axis=1))
            td = sequential_update(q, c, a, target, alpha, want_td=slots.wants_td)
            if td is not None:
                slots.add_td(idx, td)
            states[idx] = nxt
            length[idx] += 1
            ret[idx] += r
            session.add_steps(n)
            session.visits.add(nxt)
            ended = term | (length[idx] >= max_steps)
            if ended.any():
                trunc = ended & ~term
                if trunc.any():
                    succ = succ.copy()
                    succ[trunc] = dyn.success_at_truncation(nxt[trunc])
                e = np.flatnonzero(ended)
                slots.end(idx[e], succ[e], session)
                slots.begin(idx[e], session, rng)
            session.maybe_evaluate(self)
        session.finish(self)
