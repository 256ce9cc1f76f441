"""The step functions obey the engine's rules: run them on concolic proxies that refuse
concretisation (float(), int(), hashing, indexing), as the symbolic engine does.

The proxy here is a small stand-in for the engine's own (which is developed separately): a
concrete value that is not a float subclass, whose comparisons return proxy booleans and whose
``__bool__`` records a branch. ``__float__`` is allowed only while building the observation
(``np.array(self.state, dtype=np.float32)`` in ``_obs``), which the engine permits.
"""

from __future__ import annotations

import copy
import math
import operator
import sys
import types

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401
from symseed.envs import ENV_IDS, get_state, safari_car, state_spec


class Concretised(Exception):
    pass


BRANCHES: list[bool] = []


def _c(x):
    return x.c if isinstance(x, (Num, Bool)) else x


class Bool:
    def __init__(self, c):
        self.c = bool(c)

    def __bool__(self):
        BRANCHES.append(self.c)
        return self.c

    def __hash__(self):
        raise Concretised("hash of a symbolic boolean")


def _binary(op):
    def forward(self, other):
        if not isinstance(other, (Num, int, float)) or isinstance(other, bool):
            return NotImplemented
        return Num(op(self.c, _c(other)))

    def reverse(self, other):
        if not isinstance(other, (int, float)) or isinstance(other, bool):
            return NotImplemented
        return Num(op(other, self.c))

    return forward, reverse


def _compare(op):
    def method(self, other):
        if not isinstance(other, (Num, int, float)) or isinstance(other, bool):
            return NotImplemented
        return Bool(op(self.c, _c(other)))

    return method


class Num:
    def __init__(self, c):
        assert type(c) in (int, float), type(c)
        self.c = c

    __add__, __radd__ = _binary(operator.add)
    __sub__, __rsub__ = _binary(operator.sub)
    __mul__, __rmul__ = _binary(operator.mul)
    __truediv__, __rtruediv__ = _binary(operator.truediv)
    __pow__, __rpow__ = _binary(operator.pow)
    __lt__ = _compare(operator.lt)
    __le__ = _compare(operator.le)
    __gt__ = _compare(operator.gt)
    __ge__ = _compare(operator.ge)
    __eq__ = _compare(operator.eq)
    __ne__ = _compare(operator.ne)

    def __floordiv__(self, k):
        assert type(k) is int and k > 0, "integer // by a positive constant only"
        return Num(self.c // k)

    def __mod__(self, k):
        assert type(k) is int and k > 0, "integer % by a positive constant only"
        return Num(self.c % k)

    def __neg__(self):
        return Num(-self.c)

    def __abs__(self):
        return Num(abs(self.c))

    def __float__(self):
        if sys._getframe(1).f_code.co_name == "_obs":
            return float(self.c)
        raise Concretised("float() of a symbolic number")

    def __int__(self):
        raise Concretised("int() of a symbolic number")

    def __index__(self):
        raise Concretised("index by a symbolic number")

    def __hash__(self):
        raise Concretised("hash of a symbolic number")

    def __round__(self, n=None):
        raise Concretised("round() of a symbolic number")


def _symbolic_math(real_math):
    """math.* as the engine patches it while a step function runs."""
    ns = types.SimpleNamespace(**{k: getattr(real_math, k) for k in dir(real_math) if not k.startswith("_")})
    for name in ("cos", "sin", "sqrt", "exp"):
        f = getattr(real_math, name)
        setattr(ns, name, lambda x, f=f: Num(f(x.c)) if isinstance(x, Num) else f(x))
    return ns


def _concrete(x):
    if isinstance(x, (Num, Bool)):
        return x.c
    if isinstance(x, dict):
        return {k: _concrete(v) for k, v in x.items()}
    if isinstance(x, tuple):
        return tuple(_concrete(v) for v in x)
    return x


def _sample_states(env_id, rng, n):
    spec = state_spec(env_id)
    for _ in range(n):
        yield tuple(
            int(rng.integers(lo, hi + 1)) if is_int else float(rng.uniform(lo, hi))
            for lo, hi, is_int in zip(spec.low, spec.high, spec.integer)
        )


def _make(env_id):
    kwargs = {"slip": 0.0} if "OfficeWorld" in env_id else {}
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=0)
    return env


def _actions(env):
    if isinstance(env.action_space, gym.spaces.Discrete):
        return list(range(env.action_space.n))
    return [np.array([u], dtype=np.float32) for u in (-1.0, -0.3, 0.4, 1.0)]


@pytest.fixture(autouse=True)
def _patched_math(monkeypatch):
    monkeypatch.setattr(safari_car, "math", _symbolic_math(math))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_step_runs_on_proxies_and_agrees_with_the_concrete_run(env_id):
    env = _make(env_id)
    rng = np.random.default_rng(42)
    states = list(_sample_states(env_id, rng, 60))
    # a few states on interesting boundaries
    if env_id == "symseed/SafariCar-v0":
        states += [(0.6, 0.0), (2.35, 0.07), (-1.19, -0.05), (0.55, 0.06)]
    if "BrakingCar" in env_id:
        states += [(4.0, 0.0), (10.0, 0.0), (5.0, 1.0), (0.0, 3.0)]
    if "OfficeWorld" in env_id:
        states += [(16, 18, 1, 1), (25, 26, 1, 1), (7, 12, 0, 0), (2, 1, 0, 0)]
    branches = 0
    for state in states:
        for action in _actions(env):
            concrete = copy.deepcopy(env)
            concrete.state = state
            expected = concrete.step(action)

            symbolic = copy.deepcopy(env)
            symbolic.state = np.array([Num(x) for x in state], dtype=object)
            BRANCHES.clear()
            obs, reward, terminated, truncated, info = symbolic.step(action)
            branches += len(BRANCHES)

            assert obs.tolist() == expected[0].tolist()
            assert _concrete((reward, terminated, truncated, info)) == expected[1:]
            assert _concrete(tuple(symbolic.state)) == get_state(concrete)
    assert branches > 0


def test_continuous_braking_runs_with_a_symbolic_action():
    env = _make("symseed/BrakingCarContinuous-v0")
    for u in (-1.0, -0.5, 0.0, 0.7, 1.0):
        concrete = copy.deepcopy(env)
        concrete.state = (6.0, 1.0)
        expected = concrete.step(np.array([u]))
        symbolic = copy.deepcopy(env)
        symbolic.state = np.array([Num(6.0), Num(1.0)], dtype=object)
        obs, reward, terminated, truncated, info = symbolic.step(np.array([Num(u)], dtype=object))
        assert obs.tolist() == expected[0].tolist()
        assert _concrete((reward, terminated, truncated, info)) == expected[1:]


def test_the_proxy_catches_concretisation():
    """The harness is not vacuous: a step that calls float() on the state is caught."""
    with pytest.raises(Concretised):
        float(Num(1.0))
    with pytest.raises(Concretised):
        {(Num(1), 2)}  # noqa: B018  (a set lookup keyed by the state hashes it)
    with pytest.raises(Concretised):
        [1, 2][Num(0)]  # noqa: B018
