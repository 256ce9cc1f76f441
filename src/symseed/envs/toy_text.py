"""State adapters for Gymnasium's toy-text environments, used unmodified.

``FrozenLake-v1``, ``FrozenLake8x8-v1``, ``CliffWalking-v1``, ``CliffWalkingSlippery-v1`` and
``Taxi-v4`` (:data:`TOY_TEXT_IDS`) keep their true state in ``env.unwrapped.s``, one integer
cell index in ``[0, nS - 1]`` (their observation, a ``Discrete(nS)``). An adapter reads it,
writes it (resetting ``lastaction`` as ``reset`` does) and returns the observation the
environment gives, ``int(s)``. ``symseed.partition_env`` and ``symseed.seeding.seeds_for_env``
analyse these ids with state attribute ``s`` (:func:`default_state_attrs`); their random draw
(``categorical_sample``'s ``np_random.random()``, which picks the slip) is an input of the
analysis.

State spec: one integer variable ``s`` in ``[0, nS - 1]``, every cell of the map (bounds and
terminal cells are those of the registered map: see "kwargs" below). Per id:

* ``FrozenLake-v1`` (the 4x4 map, ``s`` in [0, 15]) and ``FrozenLake8x8-v1`` (8x8, [0, 63]):
  terminal: the holes ``H`` and the goal ``G`` of the map (``unwrapped.desc``), where the
  environment's episodes end. Success: the episode terminated at the goal (the only reward,
  1 by the default ``reward_schedule``).
* ``CliffWalking-v1`` and ``CliffWalkingSlippery-v1`` (4 x 12 cells, [0, 47]; start 36):
  terminal: the goal 47, and the ten cliff cells 37..46. No episode is ever in a cliff cell (a
  step into the cliff returns to the start, -100): they are counted terminal so that no episode
  starts there either (a uniform draw there is redrawn, a seed there set aside). Success:
  reaching the goal (termination). Registered without a time limit: ``symseed train`` caps
  its episodes at 1,000 steps (:data:`symseed.agents.run.DEFAULT_MAX_STEPS`).
* ``Taxi-v4`` (500 states, ``s = ((row * 5 + col) * 5 + passenger) * 4 + destination``):
  terminal: the passenger at its destination (``passenger == destination``), which only the
  successful drop-off reaches. Success: the successful drop-off (termination, +20).

kwargs: an id's spec and terminal cells are its registered map's. A ``FrozenLake-v1`` made
with another map (``map_name="8x8"``, a ``desc`` of other cells, ``map_name=None``'s random
map) is refused by name (:func:`check_instance`; use ``FrozenLake8x8-v1`` for the 8x8 map);
keyword arguments that keep the map (``is_slippery``, ``success_rate``, ``reward_schedule``;
CliffWalking's ``is_slippery``; Taxi's ``is_rainy`` and ``rainy_probability``) are accepted.
Taxi's ``fickle_passenger=True`` is refused: it keeps state beyond ``s`` (``fickle_step``) that
a seeded start cannot set.

``set_state`` leaves the ``TimeLimit`` step counter alone: call ``env.reset()`` first to start a
new episode, then ``set_state``. Taxi's ``info["action_mask"]`` of that reset is the reset
state's, not the one set: ``reset_info`` recomputes it (``SymSeedReset`` calls it).
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.envs.toy_text import CliffWalkingEnv, FrozenLakeEnv, TaxiEnv
from gymnasium.envs.toy_text.frozen_lake import MAPS

from symseed.envs.adapters import StateAdapter, register_lookup
from symseed.envs.spec import StateSpec
from symseed.errors import EnvStateError, UsageError

#: the attribute of ``env.unwrapped`` that holds the state of every toy-text id
STATE_ATTR = "s"


def _spec(n_states: int) -> StateSpec:
    return StateSpec(names=(STATE_ATTR,), low=(0,), high=(n_states - 1,), integer=(True,))


class ToyTextAdapter(StateAdapter):
    """Gets and sets ``env.unwrapped.s`` of one toy-text id (module docstring)."""

    #: the cells no episode starts in (:meth:`is_terminal`)
    terminal: ClassVar[frozenset[int]]
    #: the cells a successful episode ends in
    success_cells: ClassVar[frozenset[int]]
    #: the registration's keyword arguments that pick this id among those of its class
    registered: ClassVar[dict[str, Any]] = {}

    def get_state(self, env: gym.Env) -> tuple[int, ...]:
        """The true state, ``(int(env.unwrapped.s),)``."""
        s = getattr(self._unwrapped(env), STATE_ATTR, None)
        if s is None:
            raise EnvStateError(f"{self.env_id}: the environment has no state yet; call reset()")
        return (int(s),)

    def set_state(self, env: gym.Env, state: Any, *, bounds: bool = True) -> Any:
        """Validate ``state`` (always against the bounds: every state is a cell of the map,
        ``bounds=False`` included), write ``s``, reset ``lastaction`` as ``reset`` does and
        return the observation, ``int(s)``."""
        (s,) = self.spec.validate(state, self.env_id)
        unwrapped = self._unwrapped(env)
        unwrapped.s = int(s)
        unwrapped.lastaction = None
        return int(s)

    def is_success(self, env: gym.Env, terminated: bool, truncated: bool) -> bool:
        return bool(terminated) and int(self._unwrapped(env).s) in self.success_cells

    def is_terminal(self, state: Sequence[float]) -> bool:
        return int(state[0]) in self.terminal

    def problem(self, unwrapped: Any) -> str | None:
        """Why this id's spec does not describe ``unwrapped`` (made with other keyword
        arguments), or None when it does."""
        return None

    def matches(self, unwrapped: Any) -> bool:
        """Whether ``unwrapped`` is this id's registration (for an instance made without
        ``gym.make``, which carries no id)."""
        return self.problem(unwrapped) is None and all(
            getattr(unwrapped, k, v) == v for k, v in self.registered.items())


class _FrozenLakeAdapter(ToyTextAdapter):
    env_class = FrozenLakeEnv
    map_name: ClassVar[str]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """A lake's cells, holes and goal, from its registered map: the spec and terminal
        (holes and goal) and success (goal) cells."""
        super().__init_subclass__(**kwargs)
        desc = cls._desc()
        cls.spec = _spec(desc.size)
        cls.terminal = _cells(desc, b"GH")
        cls.success_cells = _cells(desc, b"G")

    @classmethod
    def _desc(cls) -> np.ndarray:
        return np.asarray(MAPS[cls.map_name], dtype="c")

    def problem(self, unwrapped: Any) -> str | None:
        desc = np.asarray(unwrapped.desc)
        if desc.shape == self._desc().shape and bool((desc == self._desc()).all()):
            return None
        rows, cols = desc.shape
        other = next((k for k, m in MAPS.items()
                      if np.array_equal(np.asarray(m, dtype="c"), desc)), None)
        hint = (f"use {_FROZEN_LAKE_IDS[other]}, whose registered map it is" if other is not None
                and other in _FROZEN_LAKE_IDS else "a map of your own (desc=..., or map_name="
                "None's random map) has no symseed id")
        return (f"{self.env_id} was made with another map ({rows}x{cols}"
                f"{f', map_name {other!r}' if other else ''}) than its registered "
                f"{self.map_name} map, whose cells, holes and goal are its state bounds and "
                f"terminal states in symseed: {hint}")


def _cells(desc: np.ndarray, letters: bytes) -> frozenset[int]:
    flat = desc.ravel()
    return frozenset(i for i, c in enumerate(flat.tolist()) if c in letters)


class FrozenLakeAdapter(_FrozenLakeAdapter):
    env_id = "FrozenLake-v1"
    map_name = "4x4"


class FrozenLake8x8Adapter(_FrozenLakeAdapter):
    env_id = "FrozenLake8x8-v1"
    map_name = "8x8"


_FROZEN_LAKE_IDS = {"4x4": FrozenLakeAdapter.env_id, "8x8": FrozenLake8x8Adapter.env_id}

#: CliffWalking's grid, its goal and its cliff (row 3, columns 1..10)
CLIFF_SHAPE = (4, 12)
CLIFF_GOAL = 47
CLIFF_CELLS = frozenset(range(37, 47))


class CliffWalkingAdapter(ToyTextAdapter):
    env_id = "CliffWalking-v1"
    env_class = CliffWalkingEnv
    spec = _spec(48)
    terminal = CLIFF_CELLS | {CLIFF_GOAL}
    success_cells = frozenset({CLIFF_GOAL})
    registered: ClassVar[dict[str, Any]] = {"is_slippery": False}

    def problem(self, unwrapped: Any) -> str | None:
        if tuple(unwrapped.shape) == CLIFF_SHAPE:
            return None
        return (f"{self.env_id} has a {CLIFF_SHAPE[0]}x{CLIFF_SHAPE[1]} grid in symseed; this one "
                f"is {tuple(unwrapped.shape)}")


class CliffWalkingSlipperyAdapter(CliffWalkingAdapter):
    env_id = "CliffWalkingSlippery-v1"
    registered: ClassVar[dict[str, Any]] = {"is_slippery": True}


def _taxi_delivered() -> frozenset[int]:
    """The Taxi states whose passenger is at its destination (``TaxiEnv.encode``)."""
    return frozenset(((row * 5 + col) * 5 + dest) * 4 + dest
                     for row in range(5) for col in range(5) for dest in range(4))


class TaxiAdapter(ToyTextAdapter):
    env_id = "Taxi-v4"
    env_class = TaxiEnv
    spec = _spec(500)
    terminal = _taxi_delivered()
    success_cells = terminal

    def reset_info(self, env: gym.Env, info: dict[str, Any]) -> dict[str, Any]:
        unwrapped = self._unwrapped(env)
        return {**info, "action_mask": unwrapped.action_mask(unwrapped.s)}

    def problem(self, unwrapped: Any) -> str | None:
        if not getattr(unwrapped, "fickle_passenger", False):
            return None
        return (f"{self.env_id} with fickle_passenger=True keeps state beyond s (fickle_step) "
                "and may change the destination mid-episode: a seeded start cannot set it, so "
                "symseed supports the default fickle_passenger=False only")


#: one adapter per toy-text id
TOY_TEXT_ADAPTERS: dict[str, ToyTextAdapter] = {
    a.env_id: a
    for a in (
        FrozenLakeAdapter(),
        FrozenLake8x8Adapter(),
        CliffWalkingAdapter(),
        CliffWalkingSlipperyAdapter(),
        TaxiAdapter(),
    )
}
#: the toy-text ids served by :data:`TOY_TEXT_ADAPTERS`
TOY_TEXT_IDS: tuple[str, ...] = tuple(TOY_TEXT_ADAPTERS)
_CLASSES = {a.env_class for a in TOY_TEXT_ADAPTERS.values()}
#: the adapter found for each instance (:func:`adapter_of`), so that the check runs once
_FOUND: weakref.WeakKeyDictionary[Any, ToyTextAdapter] = weakref.WeakKeyDictionary()


def default_state_attrs(env_id: str) -> list[str] | None:
    """The state attributes an analysis of ``env_id`` uses unless told: ``["s"]`` for a
    toy-text id, None (``env.unwrapped.state``) for any other."""
    return [STATE_ATTR] if env_id in TOY_TEXT_ADAPTERS else None


def adapter_of(env: gym.Env) -> ToyTextAdapter | None:
    """The adapter of a toy-text environment, None for another class. Made with
    ``gym.make``, the instance's id names it; made without, the id whose registration it is.
    UsageError when the id's spec does not describe the instance (module docstring)."""
    unwrapped = env.unwrapped
    if type(unwrapped) not in _CLASSES:
        return None
    found = _FOUND.get(unwrapped)
    if found is not None:
        return found
    spec = getattr(env, "spec", None) or getattr(unwrapped, "spec", None)
    env_id = getattr(spec, "id", None)
    adapter = TOY_TEXT_ADAPTERS.get(env_id) if isinstance(env_id, str) else None
    if adapter is not None and adapter.env_class is type(unwrapped):
        problem = adapter.problem(unwrapped)
        if problem is not None:
            raise UsageError(problem)
    else:
        same = [a for a in TOY_TEXT_ADAPTERS.values() if a.env_class is type(unwrapped)]
        adapter = next((a for a in same if a.matches(unwrapped)), None) or next(
            (a for a in same if a.problem(unwrapped) is None), None)
        if adapter is None:
            raise UsageError(f"no symseed id describes this {type(unwrapped).__name__}: "
                             f"{same[0].problem(unwrapped)}")
    _FOUND[unwrapped] = adapter
    return adapter


register_lookup(TOY_TEXT_IDS, adapter_of)


def check_instance(env: gym.Env) -> None:
    """UsageError when ``env`` is a toy-text environment its id's spec does not describe (made
    with another map, or Taxi's ``fickle_passenger``); nothing for other environments."""
    adapter_of(env)
