"""The paper's environments as pure step functions with thin Gymnasium wrappers.

Registered on ``import symseed`` under the ``symseed/`` namespace (see :data:`ENV_IDS`); the
five Gymnasium classic-control ids of :data:`CLASSIC_IDS` and the five toy-text ids of
:data:`TOY_TEXT_IDS` are used unmodified through state adapters (:mod:`symseed.envs.adapters`,
:mod:`symseed.envs.toy_text`). For every one of these ids, :func:`state_spec` gives the finite
state bounds, and :func:`get_state` / :func:`set_state` read and write the true state of an
environment instance.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym

from symseed.envs.adapters import ADAPTERS, StateAdapter, SuccessInfo, adapter_for
from symseed.envs.base import SymseedEnv
from symseed.envs.braking_car import BrakingCarEnv
from symseed.envs.braking_car_continuous import BrakingCarContinuousEnv
from symseed.envs.office_world_1 import OfficeWorld1Env
from symseed.envs.office_world_2 import OfficeWorld2Env
from symseed.envs.office_world_3 import OfficeWorld3Env
from symseed.envs.safari_car import SafariCarEnv
from symseed.envs.spec import StateSpec
from symseed.envs.toy_text import (
    TOY_TEXT_ADAPTERS,
    TOY_TEXT_IDS,
    check_instance,
    default_state_attrs,
)
from symseed.errors import UsageError

NAMESPACE = "symseed"

_ENVS: dict[str, type[SymseedEnv]] = {
    f"{NAMESPACE}/{cls.ENV_NAME}": cls
    for cls in (
        SafariCarEnv,
        BrakingCarEnv,
        BrakingCarContinuousEnv,
        OfficeWorld1Env,
        OfficeWorld2Env,
        OfficeWorld3Env,
    )
}

#: the ids registered by :func:`register`
ENV_IDS: tuple[str, ...] = tuple(_ENVS)
#: the Gymnasium classic-control ids served by state adapters
CLASSIC_IDS: tuple[str, ...] = tuple(ADAPTERS)
#: every id with a state spec: the symseed ids, the classic-control and the toy-text ones
KNOWN_IDS: tuple[str, ...] = ENV_IDS + CLASSIC_IDS + TOY_TEXT_IDS

__all__ = [
    "CLASSIC_IDS",
    "ENV_IDS",
    "KNOWN_IDS",
    "TOY_TEXT_IDS",
    "BrakingCarContinuousEnv",
    "BrakingCarEnv",
    "OfficeWorld1Env",
    "OfficeWorld2Env",
    "OfficeWorld3Env",
    "SafariCarEnv",
    "StateAdapter",
    "StateSpec",
    "SuccessInfo",
    "SymseedEnv",
    "adapter_for",
    "check_instance",
    "default_state_attrs",
    "get_state",
    "is_terminal",
    "terminal_test",
    "register",
    "set_state",
    "state_spec",
]


def register() -> None:
    """Register every symseed environment under the ``symseed/`` namespace (idempotent)."""
    for env_id, cls in _ENVS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=f"{cls.__module__}:{cls.__name__}",
                max_episode_steps=cls.MAX_EPISODE_STEPS,
            )


def _known(env_id: str) -> tuple[StateSpec, Callable[[tuple[float | int, ...]], bool]]:
    """The state spec and terminal rule of a known id (a UsageError naming the known ids
    otherwise)."""
    if env_id in _ENVS:
        return _ENVS[env_id].STATE_SPEC, _ENVS[env_id].is_terminal
    adapter = ADAPTERS.get(env_id) or TOY_TEXT_ADAPTERS.get(env_id)
    if adapter is None:
        raise UsageError(
            f"no state bounds for environment id {env_id!r}; known ids: "
            f"{', '.join(KNOWN_IDS)}"
        )
    return adapter.spec, adapter.is_terminal


def state_spec(env_id: str) -> StateSpec:
    """The finite state bounds of a symseed id, a classic-control or a toy-text id."""
    return _known(env_id)[0]


def is_terminal(env_id: str, state: Any) -> bool:
    """Is ``state`` (in the order of :func:`state_spec`) terminal for ``env_id``: a state the
    environment's episodes end in, from which seeding never starts one?

    Safari Car: p >= 2.4 (the summit). Braking Car (both): v = 0 or p >= 10 (stopped or
    crashed). Office Worlds: at an office holding coffee and mail (only a delivery gets there).
    CartPole: beyond its termination thresholds. MountainCar(-Continuous): at the goal
    (position >= 0.5, resp. 0.45, with velocity >= 0). Acrobot: the tip above the target
    height. Pendulum: never. FrozenLake: its holes and goal. CliffWalking: its goal and its cliff
    (where no episode ever is). Taxi: the passenger at its destination (:mod:`.toy_text`).
    """
    return bool(_known(env_id)[1](tuple(state)))


def terminal_test(env_id: str) -> Callable[[tuple[float | int, ...]], bool]:
    """The :func:`is_terminal` predicate of ``env_id``, as a function of a state tuple."""
    return _known(env_id)[1]


def get_state(env: gym.Env) -> tuple[float | int, ...]:
    """The true state of a symseed, classic-control or toy-text environment, as a tuple."""
    unwrapped = env.unwrapped
    if isinstance(unwrapped, SymseedEnv):
        return unwrapped.get_state()
    return adapter_for(env).get_state(env)


def set_state(env: gym.Env, state: Any, *, bounds: bool = True) -> Any:
    """Validate and set the true state (mid-episode); return the fresh observation (an array;
    for the toy-text ids an int, as their ``Discrete`` observation space).

    ``state`` is a sequence in the order of the id's :class:`StateSpec`, or a mapping from its
    variable names. Out of bounds or of the wrong shape: :class:`~symseed.errors.EnvStateError`.
    To start an episode there, ``reset()`` first (or, for symseed environments,
    ``reset(options={"state": state})``). ``bounds=False``: a state the environment reached
    itself, which may lie past the bounds (CartPole's velocities are unbounded).
    """
    unwrapped = env.unwrapped
    if isinstance(unwrapped, SymseedEnv):
        return unwrapped.set_state(state, bounds=bounds)
    return adapter_for(env).set_state(env, state, bounds=bounds)
