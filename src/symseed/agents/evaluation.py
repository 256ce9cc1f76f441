"""Greedy evaluation, the same for every strategy, algorithm and run.

Two protocols, at every evaluation point:

* ``"paper10"`` (the paper's, Fig. 6 and 9): from the same 10 initial states per environment,
  drawn uniformly once (over the state bounds, terminal states redrawn, as the uniform part of
  ``StartDistribution``) from the fixed seed :data:`PAPER_EVAL_SEED`
  (:func:`paper_eval_states`), shared by every strategy and run;
* ``"standard"`` (the honest one): from the environment's own default ``reset()`` with the fixed
  evaluation seeds ``STANDARD_EVAL_SEED + i``, i < ``eval_episodes``: a start distribution that
  no strategy chose.

Each gives the mean, min and max accumulated (undiscounted) reward and the success rate
(``info["is_success"]`` at the end of the episode). Episodes run to termination or the
environment's time limit. Environment noise (Office World's slip) during evaluation is drawn
from fixed seeds too, so every run meets the same noise at the same evaluation point.

Learners that act on the true state (Q-learning, CAT-RL) are rolled out on the batched dynamics
(:mod:`symseed.agents.dynamics`), all episodes at once; the others on Gymnasium instances,
started with ``reset(seed=...)`` and, for ``paper10``, set to the state with
``symseed.envs.set_state``.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

import numpy as np

from symseed.agents.learner import Learner, State, Task

PAPER_EVAL_SEED = 20240610
PAPER_EVAL_N = 10
STANDARD_EVAL_SEED = 1_000_000
#: the seed of the environment noise during evaluation (the slip of Office World)
EVAL_NOISE_SEED = 7


@cache
def paper_eval_states(env_id: str) -> tuple[State, ...]:
    """The 10 initial states of the ``paper10`` protocol for an environment id (fixed)."""
    from symseed.seeding import StartDistribution

    dist = StartDistribution(env_id, None, 0.0)
    rng = np.random.default_rng(PAPER_EVAL_SEED)
    states = [dist.sample(rng)[0] for _ in range(PAPER_EVAL_N)]
    return tuple(tuple(s) for s in states if s is not None)  # uniform: never None


def standard_eval_states(task: Task, n: int) -> tuple[State, ...]:
    """The start states of the env's default ``reset(seed=STANDARD_EVAL_SEED + i)``, i < n."""
    env = task.make_env()
    try:
        out = []
        for i in range(n):
            env.reset(seed=STANDARD_EVAL_SEED + i)
            out.append(tuple(task.get_state(env)))
        return tuple(out)
    finally:
        env.close()


def _summary(protocol: str, episode: int, step: int, rewards: np.ndarray,
             success: np.ndarray) -> dict[str, Any]:
    return {
        "episode": int(episode),
        "step": int(step),
        "protocol": protocol,
        "mean_reward": float(np.mean(rewards)),
        "min_reward": float(np.min(rewards)),
        "max_reward": float(np.max(rewards)),
        "success_rate": float(np.mean(success)),
        "n": int(len(rewards)),
    }


def rollout_vec(learner: Learner, task: Task, starts: np.ndarray,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Greedy episodes from each start state at once on the batched dynamics:
    ``(returns, success)``."""
    dyn = task.dynamics
    assert dyn is not None
    states = np.array(starts, dtype=np.float64)
    n = len(states)
    returns = np.zeros(n)
    success = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    for _ in range(task.max_steps):
        idx = active.nonzero()[0]
        if len(idx) == 0:
            break
        if len(idx) == n:  # every episode runs: whole arrays, no gathers
            actions = learner.greedy(states)
            nxt, r, term, succ = dyn.step(states, actions, rng)
            states[:] = nxt
            returns += r
            success[:] = succ
        else:
            s = states.take(idx, axis=0)
            actions = learner.greedy(s)
            nxt, r, term, succ = dyn.step(s, actions, rng)
            states[idx] = nxt
            returns[idx] += r
            success[idx] = succ
        if np.count_nonzero(term):
            active[idx[term]] = False
    if active.any():  # truncated by the time limit
        idx = np.flatnonzero(active)
        success[idx] = dyn.success_at_truncation(states[idx])
    return returns, success


def rollout_gym(learner: Learner, task: Task, starts: Sequence[tuple[int, State | None]]
                ) -> tuple[np.ndarray, np.ndarray]:
    """Greedy episodes on Gymnasium instances, all in lockstep (one batched ``greedy`` call per
    step); ``starts`` are (reset seed, state or None)."""
    envs = [task.make_env() for _ in starts]
    n = len(starts)
    returns = np.zeros(n)
    success = np.zeros(n, dtype=bool)
    try:
        obs = []
        for env, (reset_seed, state) in zip(envs, starts):
            o, _ = env.reset(seed=reset_seed)
            if state is not None:
                o = task.set_state(env, state)
            obs.append(np.asarray(o))
        active = list(range(n))
        while active:
            s = np.array([task.get_state(envs[i]) for i in active], dtype=np.float64)
            actions = learner.greedy(s, np.stack([obs[i] for i in active]))
            still = []
            for i, a in zip(active, actions):
                o, r, term, trunc, info = envs[i].step(a)
                obs[i] = np.asarray(o)
                returns[i] += float(r)
                if term or trunc:
                    success[i] = bool(info.get("is_success", False))
                else:
                    still.append(i)
            active = still
    finally:
        for env in envs:
            env.close()
    return returns, success


class Evaluator:
    """Runs both protocols for a learner at an evaluation point (callable by a Session)."""

    def __init__(self, task: Task, paper_states: tuple[State, ...], eval_episodes: int) -> None:
        self.task = task
        self.paper_states = paper_states
        self.eval_episodes = eval_episodes
        self._standard_states: tuple[State, ...] | None = None
        self._count = 0

    def standard_states(self) -> tuple[State, ...]:
        if self._standard_states is None:
            self._standard_states = standard_eval_states(self.task, self.eval_episodes)
        return self._standard_states

    def __call__(self, learner: Learner, episode: int, step: int) -> list[dict[str, Any]]:
        out = []
        if learner.needs_obs or self.task.dynamics is None:
            paper = [(PAPER_EVAL_SEED + i, s) for i, s in enumerate(self.paper_states)]
            standard = [(STANDARD_EVAL_SEED + i, None) for i in range(self.eval_episodes)]
            for name, starts in (("paper10", paper), ("standard", standard)):
                r, ok = rollout_gym(learner, self.task, starts)
                out.append(_summary(name, episode, step, r, ok))
        else:
            protocols = (("paper10", self.paper_states), ("standard", self.standard_states()))
            for name, r, ok in self._rollouts(learner, protocols):
                out.append(_summary(name, episode, step, r, ok))
        self._count += 1
        return out

    def _rollouts(self, learner: Learner, protocols: tuple[tuple[str, tuple[State, ...]], ...]
                  ) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Each protocol's greedy episodes on the batched dynamics, with its own noise seed; on
        dynamics that draw no noise, every protocol's starts in one lockstep rollout (each
        episode is independent of the others: the same returns, fewer iterations)."""
        dyn = self.task.dynamics
        assert dyn is not None
        starts = [np.array(states, dtype=np.float64) for _, states in protocols]
        if getattr(dyn, "deterministic", False):
            rng = np.random.default_rng([EVAL_NOISE_SEED, 0])  # never drawn from
            r, ok = rollout_vec(learner, self.task, np.concatenate(starts), rng)
            cuts = np.cumsum([len(s) for s in starts])[:-1]
            return [(name, rs, oks) for (name, _), rs, oks
                    in zip(protocols, np.split(r, cuts), np.split(ok, cuts))]
        out = []
        for j, ((name, _), s) in enumerate(zip(protocols, starts)):
            r, ok = rollout_vec(learner, self.task, s, np.random.default_rng([EVAL_NOISE_SEED, j]))
            out.append((name, r, ok))
        return out
