"""Batched dynamics of Gymnasium's toy-text environments, from their own transition table.

FrozenLake, CliffWalking and Taxi step by ``P[s][a]``, a list of outcomes ``(probability,
next state, reward, terminated)``, one drawn by ``categorical_sample``: the first outcome
whose cumulative probability exceeds one ``np_random.random()`` draw (the first outcome when
none does, as ``np.argmax`` of all False gives). :class:`TransitionTableDynamics` holds that
table as arrays (outcomes padded with cumulative probability -inf, never chosen) and draws the
same way over a batch, one uniform per episode from the run's generator. Success is the
adapter's rule (:mod:`symseed.envs.toy_text`): a termination in one of its success cells.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from symseed.envs.toy_text import TOY_TEXT_ADAPTERS


class TransitionTableDynamics:
    """``P[s][a]`` of a toy-text environment over arrays (module docstring)."""

    def __init__(self, table: dict[int, dict[int, list[tuple[float, Any, float, bool]]]],
                 n_actions: int, success_cells: frozenset[int]) -> None:
        n = len(table)
        k = max(len(out) for acts in table.values() for out in acts.values())
        self.n_actions = int(n_actions)
        self.cum = np.full((n, n_actions, k), -np.inf)
        self.next_state = np.zeros((n, n_actions, k), dtype=np.int64)
        self.reward = np.zeros((n, n_actions, k))
        self.done = np.zeros((n, n_actions, k), dtype=bool)
        for s in range(n):
            for a in range(n_actions):
                outcomes = table[s][a]
                self.cum[s, a, :len(outcomes)] = np.cumsum([o[0] for o in outcomes])
                for j, (_p, nxt, r, done) in enumerate(outcomes):
                    self.next_state[s, a, j] = int(nxt)
                    self.reward[s, a, j] = float(r)
                    self.done[s, a, j] = bool(done)
        cells = np.zeros(n, dtype=bool)
        cells[list(success_cells)] = True
        self.success = self.done & cells[self.next_state]
        #: a single outcome everywhere: the step draws nothing
        self.deterministic = k == 1

    @classmethod
    def of(cls, env_id: str, env_kwargs: dict[str, Any] | None = None
           ) -> TransitionTableDynamics:
        """The dynamics of toy-text id ``env_id`` made with ``env_kwargs`` (its adapter checks
        that the id's spec describes the instance)."""
        env = gym.make(env_id, **dict(env_kwargs or {}))
        try:
            adapter = TOY_TEXT_ADAPTERS[env_id]
            from symseed.envs import check_instance

            check_instance(env)
            u: Any = env.unwrapped
            space = u.action_space
            assert isinstance(space, gym.spaces.Discrete)
            return cls(u.P, int(space.n), adapter.success_cells)
        finally:
            env.close()

    def step(self, states: np.ndarray, actions: np.ndarray,
             rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        s = states[:, 0].astype(np.int64)
        a = np.asarray(actions, dtype=np.int64)
        if self.deterministic:
            j = np.zeros(len(s), dtype=np.int64)
        else:
            u = rng.random(len(s))
            j = np.argmax(self.cum[s, a] > u[:, None], axis=1)
        nxt = self.next_state[s, a, j]
        return (nxt.astype(np.float64)[:, None], self.reward[s, a, j], self.done[s, a, j],
                self.success[s, a, j])

    def success_at_truncation(self, states: np.ndarray) -> np.ndarray:
        return np.zeros(len(states), dtype=bool)
