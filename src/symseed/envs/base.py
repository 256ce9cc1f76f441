"""What every symseed environment shares: explicit state, validated resets, float32 observations.

Each environment is a pure step function over explicit state (module level, deterministic,
engine-readable) plus a subclass of :class:`SymseedEnv` whose ``step`` reads ``self.state``,
calls the pure function and stores the new state. ``self.state`` is a tuple of plain Python
numbers in the order of the class's :attr:`SymseedEnv.STATE_SPEC`; the symbolic engine may
replace it with an array of proxy numbers, so ``step`` never converts state-derived values.
"""

from __future__ import annotations

import numbers
from typing import Any, ClassVar, SupportsFloat, TypeAlias

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from symseed.envs.spec import StateSpec
from symseed.errors import EnvStateError


class SymseedEnv(gym.Env):
    """Base class of the symseed environments (not registered itself)."""

    metadata: dict[str, Any] = {"render_modes": []}
    #: the registered id without the ``symseed/`` namespace, used in error messages
    ENV_NAME: ClassVar[str]
    STATE_SPEC: ClassVar[StateSpec]
    #: the episode cap of the registration (gymnasium's TimeLimit)
    MAX_EPISODE_STEPS: ClassVar[int]
    #: constructor arguments that make ``step`` deterministic, used by ``symseed partition --env``
    #: unless the user sets them (a stochastic step cannot be partitioned as such)
    PARTITION_KWARGS: ClassVar[dict[str, Any]] = {}
    #: when set, a reset without a given state draws its start state with this function of
    #: ``self.np_random`` instead of the default start distribution; it must return a valid
    #: state, or None for a draw of the default one. Set by ``symseed.SymSeedReset`` for the
    #: duration of its resets only.
    start_sampler: Any = None

    def __init__(self) -> None:
        spec = self.STATE_SPEC
        self.observation_space = spaces.Box(
            low=np.array(spec.low, dtype=np.float32),
            high=np.array(spec.high, dtype=np.float32),
            dtype=np.float32,
        )
        self.state: Any = None

    # -- to be provided by each environment -----------------------------------------------
    @classmethod
    def is_terminal(cls, state: tuple[float | int, ...]) -> bool:
        """Is ``state`` one the episode ends in (so no episode should start there)?

        Used by seeding to redraw such start states; each environment documents its own.
        """
        return False

    def _start_state(self) -> tuple[float | int, ...]:
        """Draw a start state from the default start distribution (using ``self.np_random``)."""
        raise NotImplementedError

    # -- shared ---------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode from ``options["state"]`` if given, else from the start distribution.

        The state is validated against :attr:`STATE_SPEC` (a sequence in its order, or a mapping
        from variable names): a wrong shape or a value outside the bounds raises
        :class:`~symseed.errors.EnvStateError`.
        """
        super().reset(seed=seed)
        options = {} if options is None else options
        if options and (len(options) > 1 or "state" not in options):
            unknown = sorted(set(options) - {"state"})
            raise ValueError(f"{self.ENV_NAME}: unknown reset options {unknown}; known: ['state']")
        if options.get("state") is not None:
            self.state = self.STATE_SPEC.validate(options["state"], self.ENV_NAME)
        elif self.start_sampler is not None:
            drawn = self.start_sampler(self.np_random)
            self.state = self._start_state() if drawn is None else drawn
        else:
            self.state = self._start_state()
        return self._obs(), {}

    def get_state(self) -> tuple[float | int, ...]:
        """The current state, as a tuple in the order of :attr:`STATE_SPEC`."""
        if self.state is None:
            raise EnvStateError(f"{self.ENV_NAME}: the environment has no state yet; call reset()")
        return tuple(self.state)

    def set_state(self, state: Any, *, bounds: bool = True) -> np.ndarray:
        """Validate and set the state (mid-episode); return the matching observation.
        ``bounds=False``: a state the environment reached itself, not checked against the
        bounds (see :meth:`StateSpec.validate`)."""
        self.state = self.STATE_SPEC.validate(state, self.ENV_NAME, bounds=bounds)
        return self._obs()

    def _obs(self) -> np.ndarray:
        return np.array(self.state, dtype=np.float32)

    def _discrete_action(self, action: Any) -> Any:
        """Concrete numpy integers become ``int``; out-of-range concrete actions are refused.

        Anything else (e.g. an engine proxy) is passed through untouched.
        """
        if isinstance(action, np.ndarray) and action.ndim == 0:
            action = action.item()
        if isinstance(action, np.integer):
            action = int(action)
        space = self.action_space
        if not isinstance(space, spaces.Discrete):
            raise TypeError(f"{self.ENV_NAME}: discrete actions need a Discrete action space, "
                            f"got {space!r}")
        n = space.n
        if isinstance(action, (bool, np.bool_)) or (
            isinstance(action, numbers.Number) and not isinstance(action, int)
        ):
            raise ValueError(f"{self.ENV_NAME}: action {action!r} is not an integer in Discrete({n})")
        if isinstance(action, int) and not 0 <= action < n:
            raise ValueError(f"{self.ENV_NAME}: action {action!r} is not in Discrete({n})")
        return action


# down here, so that the lines of the class above (target code: a raise there gives its line) stay
# where they are

#: what ``step`` returns, as Gymnasium's ``Env.step``: (observation, reward, terminated,
#: truncated, info)
StepResult: TypeAlias = tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]
