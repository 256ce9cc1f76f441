"""What every JAX port shares: the seeded start distribution in the params, and the step frame.

A port is a gymnax :class:`~gymnax.environments.environment.Environment` over an explicit
state vector ``x`` of shape ``(d,)``, in the order of :func:`symseed.envs.state_spec` (its
``names``). Each port supplies four pure functions of that vector (:class:`SeededEnvironment`):
``dynamics`` (one step), ``standard_start`` (the environment's own reset distribution),
``terminal`` (the :func:`symseed.envs.is_terminal` rule) and ``observe``; the frame here turns
them into ``step_env``/``reset_env``, with the time limit, ``info["is_success"]`` and the
seeded reset.

The params (:class:`EnvParams`) are plain arrays, so everything jits and vmaps over params too:

* ``seed_states`` (P, M, d): up to M start states for each of P partitions, padded;
  ``seed_counts`` (P,): how many rows of each are real (0: a padding partition, never drawn);
  ``seed_pids`` (P,): the partition ids reported as the start's source;
* ``p_seed``: the probability of a seeded start; ``base``: :data:`BASE_UNIFORM` (uniform over
  the state bounds, terminal draws redrawn) or :data:`BASE_STANDARD` (the environment's own
  reset).

A reset draws like :meth:`symseed.seeding.distribution.StartDistribution.sample`: with
probability ``p_seed`` a partition uniformly among those with seeds, then one of its seeds
uniformly; otherwise a draw of the base. The state records where its episode started
(``state.source``): the partition id, :data:`SOURCE_BASE` (-1) for a base draw, or
:data:`SOURCE_FIXED` (-2) for :meth:`SeededEnvironment.reset_to`.

Floats: a port computes in JAX's default float dtype (float32, or float64 with x64 enabled);
observations are float32 always, as Gymnasium's are.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar, Generic, TypeVar

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct
from gymnax.environments import environment, spaces

from symseed.envs import is_terminal as python_is_terminal, state_spec
from symseed.errors import UsageError

#: ``base``: uniform over the state bounds (integers on their lattice), terminal draws redrawn
BASE_UNIFORM = 0
#: ``base``: the environment's own default reset distribution
BASE_STANDARD = 1
BASES: dict[str, int] = {"uniform": BASE_UNIFORM, "standard": BASE_STANDARD}
#: ``state.source`` of a start drawn from the base distribution
SOURCE_BASE = -1
#: ``state.source`` of a start given to :meth:`SeededEnvironment.reset_to`
SOURCE_FIXED = -2
#: uniform draws before a terminal one is kept (as StartDistribution's MAX_REDRAWS; never
#: reached by the six ports, whose terminal sets are small)
MAX_REDRAWS = 10_000
#: fields of a port's state that are not state variables
_BOOKKEEPING = ("time", "source")


@struct.dataclass
class EnvParams(environment.EnvParams):
    """The time limit and the seeded start distribution (see the module docstring).

    The physical constants are not params: they are those of the registered environments.
    """

    max_steps_in_episode: int = 1
    seed_states: jax.Array = struct.field(default_factory=lambda: jnp.zeros((1, 1, 1)))
    seed_counts: jax.Array = struct.field(
        default_factory=lambda: jnp.zeros((1,), dtype=jnp.int32))
    seed_pids: jax.Array = struct.field(
        default_factory=lambda: jnp.zeros((1,), dtype=jnp.int32))
    p_seed: jax.Array = struct.field(default_factory=lambda: jnp.asarray(0.0))
    base: jax.Array = struct.field(
        default_factory=lambda: jnp.asarray(BASE_STANDARD, dtype=jnp.int32))


TState = TypeVar("TState", bound=environment.EnvState)


def state_vector(state: Any) -> jax.Array:
    """The state variables of a port's state as an array ``(..., d)``, in the order of
    :func:`symseed.envs.state_spec` (batched states give a batch of vectors)."""
    names = [f.name for f in dataclasses.fields(state) if f.name not in _BOOKKEEPING]
    return jnp.stack([jnp.asarray(getattr(state, n)) for n in names], axis=-1)


def _float() -> Any:
    return jnp.result_type(float)


def state_class_of(env_id: str, module: str, qualname: str) -> type:
    """The state dataclass of the port of ``env_id``: gymnax's ``time``, a ``jax.Array`` field
    per state variable of ``state_spec(env_id)`` (in its order), then ``source``; named
    ``qualname`` in ``module`` (where pickle finds it)."""
    fields = {name: jax.Array for name in (*state_spec(env_id).names, "source")}
    cls = type("EnvState", (environment.EnvState,),
               {"__annotations__": fields, "__module__": module, "__qualname__": qualname})
    made: type = struct.dataclass(cls)
    return made


class SeededEnvironment(environment.Environment[TState, EnvParams], Generic[TState]):
    """The gymnax frame of a port: subclasses set the class attributes and the four functions."""

    #: the Gymnasium id the port reproduces
    env_id: ClassVar[str]
    #: the port's :class:`~gymnax.environments.environment.EnvState` subclass: ``time``, then
    #: the state variables in the order of ``state_spec(env_id).names``, then ``source``
    #: (made for each port from its ``env_id``: :func:`state_class_of`)
    state_class: ClassVar[type]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "env_id" in cls.__dict__:
            cls.state_class = state_class_of(cls.env_id, cls.__module__,
                                             f"{cls.__qualname__}.state_class")
    #: the registration's ``max_episode_steps``
    max_steps: ClassVar[int]

    def __init__(self) -> None:
        super().__init__()
        spec = state_spec(self.env_id)
        fields = tuple(f.name for f in dataclasses.fields(self.state_class)
                       if f.name not in _BOOKKEEPING)
        if fields != spec.names:
            raise TypeError(f"{type(self).__name__}: state fields {fields} are not the state "
                            f"variables {spec.names} of {self.env_id}")
        self.names: tuple[str, ...] = spec.names
        self._low = spec.low
        self._high = spec.high
        self._integer = spec.integer
        self.obs_shape = self.observation_space(self.default_params).shape

    # -- to be provided by each port --------------------------------------------------------
    def dynamics(self, x: jax.Array, action: Any
                 ) -> tuple[jax.Array, jax.Array, jax.Array]:
        """One step from state vector ``x``: ``(x', reward, terminated)``."""
        raise NotImplementedError

    def is_success(self, x_next: jax.Array, terminated: jax.Array,
                   truncated: jax.Array) -> jax.Array:
        """The Python side's success rule on the step to ``x_next`` (default: termination)."""
        return terminated

    def standard_start(self, key: jax.Array) -> jax.Array:
        """One draw of the environment's own reset distribution, a state vector."""
        raise NotImplementedError

    def terminal(self, x: jax.Array) -> jax.Array:
        """The :func:`symseed.envs.is_terminal` rule of ``env_id`` (default: never)."""
        return jnp.asarray(False)

    def observe(self, x: jax.Array) -> jax.Array:
        """The observation of state vector ``x``, float32 (default: the state itself)."""
        return x.astype(jnp.float32)

    # -- the state vector -------------------------------------------------------------------
    def state_vector(self, state: TState) -> jax.Array:
        """``state``'s variables as an array ``(..., d)`` (see :func:`state_vector`)."""
        return state_vector(state)

    def from_vector(self, x: Any, time: Any = 0, source: Any = SOURCE_FIXED) -> TState:
        """The state with variables ``x[..., i]`` (in ``names`` order), step count ``time``
        and start source ``source``."""
        x = jnp.asarray(x, dtype=_float())
        values = {n: x[..., i] for i, n in enumerate(self.names)}
        state: TState = self.state_class(
            time=jnp.asarray(time, dtype=jnp.int32), source=jnp.asarray(source, dtype=jnp.int32),
            **values)
        return state

    # -- gymnax ------------------------------------------------------------------------------
    @property
    def default_params(self) -> EnvParams:
        """No seeds, ``p_seed = 0``, the standard base: the environment's own resets."""
        d = len(state_spec(self.env_id).names)
        return EnvParams(max_steps_in_episode=self.max_steps,
                         seed_states=jnp.zeros((1, 1, d), dtype=_float()))

    def step_env(self, key: jax.Array, state: TState, action: Any, params: EnvParams
                 ) -> tuple[jax.Array, TState, jax.Array, jax.Array, dict[str, Any]]:
        """One step. ``done`` is termination or truncation (the time limit); ``info`` holds
        ``terminated``, ``truncated``, ``is_success`` (bools), ``discount`` (0 on termination
        only, unlike gymnax's envs, which also give 0 at the time limit), and ``next_state``,
        ``next_obs``: the state vector and observation the step reached, which ``env.step``
        replaces by a new start when ``done``."""
        x_next, reward, terminated = self.dynamics(self.state_vector(state), action)
        time = state.time + 1
        truncated = time >= params.max_steps_in_episode
        next_state = self.from_vector(x_next, time, state.source)
        obs = self.observe(x_next)
        info = {"terminated": terminated, "truncated": truncated,
                "is_success": self.is_success(x_next, terminated, truncated),
                "discount": 1.0 - terminated.astype(_float()),
                "next_state": x_next, "next_obs": obs}
        return (jax.lax.stop_gradient(obs), jax.lax.stop_gradient(next_state),
                jnp.asarray(reward), jnp.logical_or(terminated, truncated), info)

    def reset_env(self, key: jax.Array, params: EnvParams) -> tuple[jax.Array, TState]:
        """A start drawn from the params' seeded distribution (module docstring)."""
        x, source = self.draw_start(key, params)
        state = self.from_vector(x, 0, source)
        return self.observe(x), state

    def reset_to(self, params: EnvParams, x: Any) -> tuple[jax.Array, TState]:
        """Start an episode at state vector ``x`` (``names`` order; not validated), with
        ``source`` :data:`SOURCE_FIXED`: the evaluation protocols' fixed start states."""
        state = self.from_vector(x, 0, SOURCE_FIXED)
        return self.observe(self.state_vector(state)), state

    def get_obs(self, state: TState, params: Any = None, key: Any = None) -> jax.Array:
        return self.observe(self.state_vector(state))

    def is_terminal(self, state: TState, params: EnvParams) -> jax.Array:
        """gymnax's meaning: the episode is over (a terminal state or the time limit)."""
        return jnp.logical_or(self.terminal(self.state_vector(state)),
                              state.time >= params.max_steps_in_episode)

    @property
    def name(self) -> str:
        return self.env_id

    # -- the seeded start distribution --------------------------------------------------------
    def draw_start(self, key: jax.Array, params: EnvParams) -> tuple[jax.Array, jax.Array]:
        """``(x, source)``: a seed with probability ``p_seed`` (a partition with seeds
        uniformly, then one of its seeds uniformly), else a draw of the base."""
        k_mix, k_part, k_seed, k_base = jax.random.split(key, 4)
        counts = params.seed_counts
        filled = counts > 0
        j = jax.random.randint(k_part, (), 0, jnp.maximum(jnp.sum(filled), 1))
        row = jnp.argmax(jnp.cumsum(filled) > j)
        m = jax.random.randint(k_seed, (), 0, jnp.maximum(counts[row], 1))
        seed = params.seed_states[row, m].astype(_float())
        k_uniform, k_standard = jax.random.split(k_base)
        base = jnp.where(params.base == BASE_STANDARD, self.standard_start(k_standard),
                         self.uniform_start(k_uniform))
        seeded = jax.random.uniform(k_mix) < params.p_seed
        source = jnp.where(seeded, params.seed_pids[row], SOURCE_BASE).astype(jnp.int32)
        return jnp.where(seeded, seed, base), source

    def uniform_state(self, key: jax.Array) -> jax.Array:
        """Uniform over the state bounds: ``lo + U (hi - lo)``, integers
        ``lo + floor(U (hi - lo + 1))`` (at most ``hi``), as StartDistribution draws."""
        u = jax.random.uniform(key, (len(self.names),), dtype=_float())
        low = jnp.asarray(self._low, dtype=_float())
        width = jnp.asarray([hi - lo for lo, hi in zip(self._low, self._high)], dtype=_float())
        real = low + u * width
        lattice = jnp.minimum(low + jnp.floor(u * (width + 1)), low + width)
        return jnp.where(jnp.asarray(self._integer), lattice, real)

    def uniform_start(self, key: jax.Array) -> jax.Array:
        """:meth:`uniform_state`, redrawn while :meth:`terminal` (at most MAX_REDRAWS times)."""
        return self.redraw_terminal(key, self.uniform_state)

    def redraw_terminal(self, key: jax.Array, draw: Callable[[jax.Array], jax.Array]
                        ) -> jax.Array:
        """``draw(key)`` repeated with fresh keys while the state is terminal."""
        def again(carry: tuple[jax.Array, jax.Array, jax.Array]) -> jax.Array:
            _, x, i = carry
            return jnp.logical_and(self.terminal(x), i < MAX_REDRAWS)

        def redraw(carry: tuple[jax.Array, jax.Array, jax.Array]
                   ) -> tuple[jax.Array, jax.Array, jax.Array]:
            k, _, i = carry
            k, sub = jax.random.split(k)
            return k, draw(sub), i + 1

        k, sub = jax.random.split(key)
        _, x, _ = jax.lax.while_loop(again, redraw, (k, draw(sub), jnp.asarray(0)))
        return x

    # -- spaces helpers ----------------------------------------------------------------------
    def observation_space(self, params: Any = None) -> spaces.Box:
        """The observations' space; by default :meth:`state_box` (that of the default
        :meth:`observe`, the state itself)."""
        return self.state_box()

    def state_box(self) -> spaces.Box:
        """The state bounds as a float32 Box (the observation space of the symseed envs)."""
        return spaces.Box(jnp.asarray(self._low, dtype=jnp.float32),
                          jnp.asarray(self._high, dtype=jnp.float32),
                          (len(self.names),), jnp.float32)


# -- seeds into params ---------------------------------------------------------------------------
def _base_code(base: Any) -> Any:
    if isinstance(base, str):
        if base not in BASES:
            raise UsageError(f"base must be one of {', '.join(BASES)} or its code "
                             f"{BASE_UNIFORM}/{BASE_STANDARD}, got {base!r}")
        return BASES[base]
    if not isinstance(base, jax.core.Tracer):
        codes = np.asarray(base)
        if not np.isin(codes, list(BASES.values())).all():
            raise UsageError(f"base must be {BASE_UNIFORM} (uniform) or {BASE_STANDARD} "
                             f"(standard), got {base!r}")
    return base


def with_starts(params: EnvParams, seed_states: Any, seed_counts: Any, p_seed: Any,
                base: Any = BASE_UNIFORM, seed_pids: Any = None) -> EnvParams:
    """``params`` with a seeded start distribution (module docstring).

    ``seed_states`` (P, M, d), ``seed_counts`` (P,) ints in [0, M] (rows with 0 are padding),
    ``p_seed`` in [0, 1], ``base`` ``"uniform"``/``"standard"`` or its code, ``seed_pids``
    (P,) the partition ids (default ``0..P-1``). Seeds are used as given: drop terminal seeds
    first, as :func:`pack_seeds` does. Concrete values are checked (:class:`UsageError`).
    """
    states = jnp.asarray(seed_states, dtype=_float())
    counts = jnp.asarray(seed_counts, dtype=jnp.int32)
    d = params.seed_states.shape[-1]
    if states.ndim != 3 or states.shape[-1] != d or counts.shape != states.shape[:1]:
        raise UsageError(f"seed_states must have shape (P, M, {d}) and seed_counts (P,), got "
                         f"{tuple(states.shape)} and {tuple(counts.shape)}")
    pids = (jnp.arange(states.shape[0], dtype=jnp.int32) if seed_pids is None
            else jnp.asarray(seed_pids, dtype=jnp.int32))
    if pids.shape != counts.shape:
        raise UsageError(f"seed_pids must have shape {tuple(counts.shape)}, got "
                         f"{tuple(pids.shape)}")
    _check_concrete(counts, states.shape[1], p_seed)
    out: EnvParams = params.replace(seed_states=states, seed_counts=counts, seed_pids=pids,
                                    p_seed=jnp.asarray(p_seed, dtype=_float()),
                                    base=jnp.asarray(_base_code(base), dtype=jnp.int32))
    return out


def _check_concrete(counts: jax.Array, m: int, p_seed: Any) -> None:
    if isinstance(counts, jax.core.Tracer) or isinstance(p_seed, jax.core.Tracer):
        return
    c = np.asarray(counts)
    if (c < 0).any() or (c > m).any():
        raise UsageError(f"seed_counts must lie in [0, {m}] (the padded seeds per partition), "
                         f"got {c.tolist()}")
    p = np.asarray(p_seed, dtype=np.float64)
    if not ((p >= 0.0) & (p <= 1.0)).all():
        raise UsageError(f"p_seed must be in [0, 1] (0: the base only, 1: seeds only), "
                         f"got {p_seed!r}")
    if (p > 0).any() and not (c > 0).any():
        raise UsageError("p_seed > 0 needs seeds: every seed_counts entry is 0")


def pack_seeds(env_id: str, seeds: Mapping[int, Sequence[Sequence[float]]],
               n_partitions: int | None = None, n_seeds: int | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(seed_states, seed_counts, seed_pids)`` for :func:`with_starts` from the seed states
    of each partition id (each a sequence in the order of ``state_spec(env_id).names``).

    Each state is validated against the bounds (:class:`~symseed.errors.EnvStateError`). As
    StartDistribution does, terminal seeds (:func:`symseed.envs.is_terminal`) are dropped and a
    partition left without seeds is left out (never drawn); rows are in partition-id order.
    ``n_partitions`` and ``n_seeds`` pad to a common shape (P, M), e.g. to batch runs with
    different seed sets; without seeds the arrays have one padding row.
    """
    spec = state_spec(env_id)
    kept: dict[int, list[tuple[float | int, ...]]] = {}
    for pid, states in sorted(seeds.items()):
        valid = [spec.validate(list(s), env_id) for s in states]
        usable = [s for s in valid if not python_is_terminal(env_id, s)]
        if usable:
            kept[int(pid)] = usable
    most = max([len(s) for s in kept.values()], default=1)
    p = max(len(kept), 1) if n_partitions is None else n_partitions
    m = most if n_seeds is None else n_seeds
    if p < max(len(kept), 1) or m < most:
        raise UsageError(f"n_partitions={n_partitions}, n_seeds={n_seeds} cannot hold "
                         f"{len(kept)} partitions of up to {most} seeds")
    states_arr = np.zeros((p, m, len(spec.names)))
    counts = np.zeros(p, dtype=np.int32)
    pids = np.full(p, SOURCE_BASE, dtype=np.int32)
    for row, (pid, usable) in enumerate(kept.items()):
        states_arr[row, :len(usable)] = usable
        counts[row] = len(usable)
        pids[row] = pid
    return states_arr, counts, pids
