"""Batched transitions for the tabular learners: B episodes stepped at once in numpy.

Tabular training is the inner loop of every experiment, so Q-learning and CAT-RL step a batch
of B independent episodes per iteration through a :class:`VecDynamics` instead of calling
``gymnasium.Env.step`` once per step. Each implementation is the environment's own step:

* integer-state environments (the Office Worlds) are tabulated once, by calling their pure step
  function (``OfficeWorldEnv._transition``) on every (state, action) pair;
* Safari Car, Braking Car and Cart Pole are their step functions written over arrays, checked
  against the pure functions (``tests/agents/test_dynamics.py``);
* Gymnasium's toy-text environments (FrozenLake, CliffWalking, Taxi) step by their own
  transition table ``P`` (:mod:`symseed.agents.toy_text`);
* any other environment falls back to :class:`GymDynamics`, B Gymnasium instances stepped one
  by one (correct, slow).

States are float64 arrays of shape (B, d) in the order of the environment's ``StateSpec``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import gymnasium as gym
import numpy as np

from symseed.envs import TOY_TEXT_IDS, braking_car, safari_car, set_state
from symseed.envs.spec import StateSpec
from symseed.errors import EnvStateError

if TYPE_CHECKING:
    from symseed.agents.learner import GetState, SetState

#: (next states (B, d), rewards (B,), terminated (B,), success (B,))
StepResult = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class VecDynamics(Protocol):
    """One batched step of an environment (no time limit: the caller counts steps).

    ``deterministic``: the step never draws from its ``rng`` (the evaluation may then roll out
    the start states of both protocols together: the same results, half the iterations)."""

    n_actions: int
    deterministic: bool

    def step(
        self, states: np.ndarray, actions: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(next_states (B, d), rewards (B,), terminated (B,), success (B,))``."""
        ...

    def success_at_truncation(self, states: np.ndarray) -> np.ndarray:
        """Whether an episode truncated (time limit) in these states counts as a success."""
        ...


class _NoTruncationSuccess:
    deterministic = True

    def success_at_truncation(self, states: np.ndarray) -> np.ndarray:
        return np.zeros(len(states), dtype=bool)


class SafariDynamics(_NoTruncationSuccess):
    """:func:`symseed.envs.safari_car.step` over arrays (the same float operations)."""

    n_actions = 3
    #: (a - 1) * F for a = 0, 1, 2
    _force = np.array([-safari_car.F, 0.0, safari_car.F])

    def step(self, states: np.ndarray, actions: np.ndarray,
             rng: np.random.Generator) -> StepResult:
        p0 = states[:, 0]
        out = np.empty_like(states)
        p, v = out[:, 0], out[:, 1]  # computed in place in the result's columns
        # cos(3 p) on the left of the centre summit, cos(3 (p - 1.8)) on the right
        hill = np.cos(3 * np.where(p0 <= 0.6, p0, p0 - 1.8))
        np.add(states[:, 1], self._force[actions], out=v)
        v -= safari_car.G * hill
        np.maximum(v, -0.07, out=v)
        np.minimum(v, 0.07, out=v)
        np.add(p0, v, out=p)
        wall = p <= safari_car.P_MIN
        if np.count_nonzero(wall):
            p[wall] = safari_car.P_MIN
            v[wall] = 0.0
        np.minimum(p, safari_car.P_MAX, out=p)
        top = p == safari_car.P_MAX
        reward = np.where((p >= 0.6) & (p <= 0.65), 1.0, -1.0)
        if np.count_nonzero(top):
            reward[top] = 1000.0
        return out, reward, top, top


class BrakingDynamics(_NoTruncationSuccess):
    """:func:`symseed.envs.braking_car.step` over arrays, for the discrete decelerations."""

    n_actions = len(braking_car.DECELERATIONS)
    _decel = np.array(braking_car.DECELERATIONS)

    def step(self, states: np.ndarray, actions: np.ndarray,
             rng: np.random.Generator) -> StepResult:
        v, p = states[:, 0], states[:, 1]
        a = self._decel[actions]
        stops = v + a * braking_car.DT <= 0.0
        t = np.where(stops, -v / a, braking_car.DT)
        v_next = np.where(stops, 0.0, v + a * braking_car.DT)
        p_next = p + v * t + 0.5 * a * t * t
        crash = p_next >= braking_car.OBSTACLE
        v_next = np.where(crash, 0.0, v_next)
        p_next = np.where(crash, braking_car.OBSTACLE, p_next)
        reward = np.where(crash, braking_car.CRASH_REWARD, a)
        done = crash | stops
        return np.stack([v_next, p_next], axis=1), reward, done, done & ~crash


class CartPoleDynamics:
    """Gymnasium's ``CartPoleEnv.step`` (euler integrator) over arrays; success = truncation."""

    n_actions = 2
    deterministic = True

    def __init__(self) -> None:
        from gymnasium.envs.classic_control import CartPoleEnv

        e = CartPoleEnv()
        self.gravity, self.masspole, self.total_mass = e.gravity, e.masspole, e.total_mass
        self.length, self.polemass_length = e.length, e.polemass_length
        self.force_mag, self.tau = e.force_mag, e.tau
        self.x_threshold, self.theta_threshold = e.x_threshold, e.theta_threshold_radians
        if e.kinematics_integrator != "euler":  # pragma: no cover - Gymnasium's default
            raise RuntimeError("CartPoleDynamics implements the euler integrator only")

    def step(self, states: np.ndarray, actions: np.ndarray,
             rng: np.random.Generator) -> StepResult:
        x, x_dot, theta, theta_dot = states.T
        force = np.where(actions == 1, self.force_mag, -self.force_mag)
        costheta, sintheta = np.cos(theta), np.sin(theta)
        temp = (force + self.polemass_length * np.square(theta_dot) * sintheta) / self.total_mass
        thetaacc = (self.gravity * sintheta - costheta * temp) / (
            self.length * (4.0 / 3.0 - self.masspole * np.square(costheta) / self.total_mass)
        )
        xacc = temp - self.polemass_length * thetaacc * costheta / self.total_mass
        x = x + self.tau * x_dot
        x_dot = x_dot + self.tau * xacc
        theta = theta + self.tau * theta_dot
        theta_dot = theta_dot + self.tau * thetaacc
        done = (
            (x < -self.x_threshold) | (x > self.x_threshold)
            | (theta < -self.theta_threshold) | (theta > self.theta_threshold)
        )
        reward = np.ones(len(states))
        return np.stack([x, x_dot, theta, theta_dot], axis=1), reward, done, np.zeros_like(done)

    def success_at_truncation(self, states: np.ndarray) -> np.ndarray:
        return np.ones(len(states), dtype=bool)


class TabulatedDynamics(_NoTruncationSuccess):
    """A deterministic integer-state step tabulated over every (state, action), plus an optional
    slip that replaces the action (Office World: by a perpendicular one, 50/50)."""

    def __init__(
        self,
        spec: StateSpec,
        n_actions: int,
        pure_step: Callable[..., tuple[Any, ...]],
        success: Callable[[float, bool], bool],
        slip: float = 0.0,
        perpendicular: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    ) -> None:
        if not all(spec.integer):
            raise ValueError("TabulatedDynamics needs an all-integer state")
        if slip > 0.0 and perpendicular is None:
            raise ValueError("TabulatedDynamics: a slip needs the perpendicular(actions, coin) map")
        self.n_actions = n_actions
        self.deterministic = slip == 0.0  # the slip is the only draw
        self.low = np.array(spec.low, dtype=np.int64)
        self.sizes = np.array(spec.high, dtype=np.int64) - self.low + 1
        n = int(np.prod(self.sizes))
        d = len(self.sizes)
        self.strides = np.r_[np.cumprod(self.sizes[::-1])[::-1][1:], 1].astype(np.int64)
        cells = np.stack(np.unravel_index(np.arange(n), tuple(self.sizes)), axis=1) + self.low
        self.next_state = np.zeros((n, n_actions, d))
        self.reward = np.zeros((n, n_actions))
        self.done = np.zeros((n, n_actions), dtype=bool)
        self.success = np.zeros((n, n_actions), dtype=bool)
        for i, cell in enumerate(cells.tolist()):
            for a in range(n_actions):
                *nxt, r, done = pure_step(*cell, a)
                self.next_state[i, a] = nxt
                self.reward[i, a] = r
                self.done[i, a] = done
                self.success[i, a] = success(r, done)
        self.slip = float(slip)
        self.perpendicular = perpendicular

    def index(self, states: np.ndarray) -> np.ndarray:
        cells: np.ndarray = ((states.astype(np.int64) - self.low) * self.strides).sum(axis=1)
        return cells

    def step(self, states: np.ndarray, actions: np.ndarray,
             rng: np.random.Generator) -> StepResult:
        perpendicular = self.perpendicular
        if self.slip > 0.0 and perpendicular is not None:  # (__init__ refuses a slip without one)
            slipped = rng.random(len(actions)) < self.slip
            coin = rng.integers(2, size=len(actions))
            actions = np.where(slipped, perpendicular(actions, coin), actions)
        i = self.index(states)
        return self.next_state[i, actions], self.reward[i, actions], self.done[i, actions], \
            self.success[i, actions]


class GymDynamics:
    """Fallback: B Gymnasium instances (without their time limit), stepped one by one."""

    deterministic = False  # reset seeds are drawn from the rng

    def __init__(self, make_env: Callable[[], gym.Env], batch: int,
                 get_state: GetState, set_state: SetState,
                 truncation_success: Callable[[gym.Env], bool] | None = None) -> None:
        self.envs = [make_env() for _ in range(batch)]
        space = self.envs[0].action_space
        if not isinstance(space, gym.spaces.Discrete):
            raise ValueError("GymDynamics needs a Discrete action space")
        self.n_actions = int(space.n)
        self._get, self._set = get_state, set_state
        self._truncation_success = truncation_success
        for i, env in enumerate(self.envs):
            env.reset(seed=i)

    def step(self, states: np.ndarray, actions: np.ndarray,
             rng: np.random.Generator) -> StepResult:
        out_s = np.empty_like(states)
        rewards = np.empty(len(states))
        done = np.zeros(len(states), dtype=bool)
        success = np.zeros(len(states), dtype=bool)
        for i, (s, a) in enumerate(zip(states, actions)):
            env = self.envs[i % len(self.envs)]
            env.reset(seed=int(rng.integers(2**31)))
            try:
                self._set(env, s.tolist())
            except EnvStateError:  # a state the environment reached past the spec's bounds
                set_state(env, s.tolist(), bounds=False)  # (CartPole: theta_dot > 3.5)
            _, r, term, _, info = env.step(int(a))
            out_s[i] = self._get(env)
            rewards[i], done[i] = r, term
            success[i] = bool(info.get("is_success", False))
        return out_s, rewards, done, success

    def success_at_truncation(self, states: np.ndarray) -> np.ndarray:
        if self._truncation_success is None:
            return np.zeros(len(states), dtype=bool)
        env = self.envs[0]
        out = np.zeros(len(states), dtype=bool)
        for i, s in enumerate(states):
            env.reset(seed=0)
            self._set(env, s.tolist())
            out[i] = self._truncation_success(env)
        return out


@dataclass(frozen=True)
class _Perpendicular:
    up_left: int
    left: int

    def __call__(self, actions: np.ndarray, coin: np.ndarray) -> np.ndarray:
        turned: np.ndarray = np.where(actions < self.left, self.left, self.up_left) + coin
        return turned


def vec_dynamics(env_id: str, env_kwargs: dict[str, Any] | None = None) -> VecDynamics | None:
    """The batched dynamics of a known environment id, or None (use :class:`GymDynamics`)."""
    env_kwargs = dict(env_kwargs or {})
    if env_id == "symseed/SafariCar-v0" and not env_kwargs:
        return SafariDynamics()
    if env_id == "symseed/BrakingCar-v0" and not env_kwargs:
        return BrakingDynamics()
    if env_id == "CartPole-v1" and not env_kwargs:
        return CartPoleDynamics()
    if env_id in TOY_TEXT_IDS:
        from symseed.agents.toy_text import TransitionTableDynamics

        return TransitionTableDynamics.of(env_id, env_kwargs)
    if env_id.startswith("symseed/OfficeWorld"):
        from symseed.envs import office_world

        env = gym.make(env_id, **env_kwargs).unwrapped
        assert isinstance(env, office_world.OfficeWorldEnv)
        return TabulatedDynamics(
            env.STATE_SPEC,
            int(env.action_space.n),
            type(env)._transition,
            lambda r, done: bool(done and r == office_world.DELIVERY_REWARD),
            slip=env.slip,
            perpendicular=_Perpendicular(office_world.UP, office_world.LEFT),
        )
    return None
