"""JAX ports of the environments, as gymnax environments with a seeded reset.

``make(env_id)`` gives ``(env, params)`` for the six ids of :data:`PORTED_IDS`: the three
symseed environments (their pure ``step`` functions ported branch for branch) and the three
Gymnasium classic-control ids the paper's pairs use (gymnax's ``CartPole`` and ``Pendulum``
dynamics, whose arithmetic is Gymnasium's; our own ``MountainCarContinuous``, because gymnax's
differs). Each is a :class:`gymnax.environments.environment.Environment` (rejax trains on it
as it is): ``env.step(key, state, action, params)`` auto-resets on ``done`` (termination or the
registration's time limit ``params.max_steps_in_episode``), ``info`` carries ``terminated``,
``truncated``, ``is_success`` (the Python side's success rule) and ``discount``.

The state holds the variables of :func:`symseed.envs.state_spec` (``env.names``, in that
order) plus ``time`` and ``source`` (where the episode started: a partition id, -1 a base
draw, -2 a fixed start); :func:`state_vector` / ``env.from_vector`` convert to and from a
``(..., d)`` array. :func:`with_starts` puts a seeded start distribution (SymSeed's mixture at
``p_seed``, :mod:`symseed.envs.jax.base`) into the params; ``env.reset_to(params, x)``
starts at a given state.

Float mode: the ports compute in JAX's default float dtype. With x64 enabled they reproduce the
Python steps bit for bit (next state, reward, termination, success) on every partition witness
and on random states (``tests/envs/test_jax_ports.py``); in float32 (the default, what training
uses) the measured deviations are in ``docs/training.md``.

Importing this package imports jax; ``import symseed`` and ``import symseed.envs`` do not.
"""

from __future__ import annotations

from typing import Any

from symseed.envs.jax.base import (
    BASE_STANDARD,
    BASE_UNIFORM,
    SOURCE_BASE,
    SOURCE_FIXED,
    EnvParams,
    SeededEnvironment,
    pack_seeds,
    state_vector,
    with_starts,
)
from symseed.envs.jax.braking_car import BrakingCar, BrakingCarContinuous
from symseed.envs.jax.cartpole import CartPole
from symseed.envs.jax.mountain_car_continuous import MountainCarContinuous
from symseed.envs.jax.pendulum import Pendulum
from symseed.envs.jax.safari_car import SafariCar
from symseed.errors import UsageError

_PORTS: dict[str, type[SeededEnvironment[Any]]] = {
    cls.env_id: cls
    for cls in (SafariCar, BrakingCar, BrakingCarContinuous, CartPole, Pendulum,
                MountainCarContinuous)
}
#: the ids :func:`make` knows
PORTED_IDS: tuple[str, ...] = tuple(_PORTS)

__all__ = [
    "BASE_STANDARD",
    "BASE_UNIFORM",
    "PORTED_IDS",
    "SOURCE_BASE",
    "SOURCE_FIXED",
    "BrakingCar",
    "BrakingCarContinuous",
    "CartPole",
    "EnvParams",
    "MountainCarContinuous",
    "Pendulum",
    "SafariCar",
    "SeededEnvironment",
    "make",
    "pack_seeds",
    "state_vector",
    "with_starts",
]


def make(env_id: str, **env_kwargs: Any) -> tuple[SeededEnvironment[Any], EnvParams]:
    """The port of ``env_id`` and its default params (the environment's own resets, no seeds).

    ``env_kwargs``: only ``max_steps_in_episode`` (default: the registration's time limit).
    """
    if env_id not in _PORTS:
        raise UsageError(f"no JAX port of environment id {env_id!r}; ported ids: "
                         f"{', '.join(PORTED_IDS)}")
    unknown = sorted(set(env_kwargs) - {"max_steps_in_episode"})
    if unknown:
        raise UsageError(f"{env_id}: unknown environment arguments {unknown} for the JAX port "
                         "(known: max_steps_in_episode)")
    env = _PORTS[env_id]()
    params = env.default_params
    if "max_steps_in_episode" in env_kwargs:
        params = params.replace(max_steps_in_episode=int(env_kwargs["max_steps_in_episode"]))
    return env, params
