"""Loading what to analyse: ``package.module:function``, ``path/to/file.py:function``, or a
Gymnasium environment id analysed unmodified through ``env.unwrapped.state`` and ``step``."""

from __future__ import annotations

import copy
import importlib
import importlib.util
import inspect
import math
import os
import sys
from dataclasses import dataclass
from typing import Any, Callable, Optional, Sequence

import numpy as np

from symseed.engine.numpy_support import _narrow_float, object_array, round_to
from symseed.engine.proxy import SymNum, is_symbolic
from symseed.engine.spec import Var
from symseed.engine.tracer import unsupported
from symseed.errors import TargetError, UsageError


@dataclass
class Target:
    label: str
    call: Callable[[list[Any]], Any]
    module_globals: list[dict]
    state: tuple[Var, ...] = ()
    action: tuple[Var, ...] = ()
    function: Optional[Callable[..., Any]] = None


def load_function(spec: str) -> Callable[..., Any]:
    """The function named by ``module:function`` or ``file.py:function`` (dots for attributes)."""
    if ":" not in spec:
        raise TargetError(
            f"A target is 'package.module:function' or 'path/to/file.py:function', got {spec!r}")
    where, _, name = spec.rpartition(":")
    if not where or not name:
        raise TargetError(
            f"A target is 'package.module:function' or 'path/to/file.py:function', got {spec!r}")
    if where.endswith(".py") or os.sep in where or "/" in where:
        path = os.path.abspath(where)
        if not os.path.isfile(path):
            raise TargetError(f"Target file not found: {where!r}")
        mod_name = "_symseed_target_" + os.path.splitext(os.path.basename(path))[0]
        s = importlib.util.spec_from_file_location(mod_name, path)
        assert s is not None and s.loader is not None
        module = importlib.util.module_from_spec(s)
        sys.modules[mod_name] = module
        sys.path.insert(0, os.path.dirname(path))
        try:
            s.loader.exec_module(module)
        except Exception as e:
            raise TargetError(f"Importing {where!r} raised {type(e).__name__}: {e}") from e
        finally:
            sys.path.remove(os.path.dirname(path))
    else:
        if os.getcwd() not in sys.path:
            sys.path.insert(0, os.getcwd())
        try:
            module = importlib.import_module(where)
        except ModuleNotFoundError as e:
            raise TargetError(f"Target module not found: {where!r} ({e})") from e
        except Exception as e:
            raise TargetError(f"Importing {where!r} raised {type(e).__name__}: {e}") from e
    obj: Any = module
    for part in name.split("."):
        if not hasattr(obj, part):
            raise TargetError(f"{where!r} has no function {name!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise TargetError(f"{spec!r} is not callable (got {type(obj).__name__})")
    return obj


def function_target(spec: str) -> Target:
    fn = load_function(spec)
    return Target(spec, lambda args: fn(*args), [getattr(fn, "__globals__", {})], function=fn)


class _NoRandom:
    """Stands in for ``env.np_random`` during analysis: randomness in a step function cannot be
    partitioned, so any use of it is reported (with its file and line) instead of being frozen."""

    def __init__(self, env_id: str) -> None:
        self._env_id = env_id

    def __getattr__(self, name: str) -> Any:
        raise unsupported(
            f"{self._env_id}'s step draws random numbers (env.np_random.{name}); partition a "
            "deterministic configuration of it (for example --env-kwarg slip=0)")

    def __deepcopy__(self, memo: dict) -> "_NoRandom":
        return self


def env_target(env_id: str, state_overrides: Sequence[Var] = (), action_overrides: Sequence[Var] = (),
               env_kwargs: Optional[dict[str, Any]] = None) -> Target:
    """A target that sets ``env.unwrapped.state`` and calls ``env.unwrapped.step(action)`` on a
    fresh copy of the environment for every run."""
    import gymnasium as gym
    from gymnasium import spaces

    import symseed.envs as envs

    kwargs = dict(env_kwargs or {})
    env = _make(gym, env_id, kwargs)
    implied = {k: v for k, v in getattr(type(env.unwrapped), "PARTITION_KWARGS", {}).items()
               if k not in kwargs}
    if implied:
        kwargs.update(implied)
        env = _make(gym, env_id, kwargs)
    label = f"--env {env_id}" + (" (" + ", ".join(f"{k}={v!r}" for k, v in implied.items()) + ")"
                                 if implied else "")
    u = env.unwrapped
    u.reset(seed=0)
    if not hasattr(u, "state"):
        raise TargetError(
            f"{env_id!r} has no 'state' attribute on env.unwrapped: symseed analyses environments "
            "whose step reads the true state from env.unwrapped.state")
    raw_state = u.state
    n = len(raw_state)
    try:
        spec = envs.state_spec(env_id)
        names, low, high, integer = spec.names, spec.low, spec.high, spec.integer
    except UsageError:
        names = tuple(f"s{i}" for i in range(n))
        low, high = _bounds_from_space(env.observation_space, n)
        integer = tuple(False for _ in range(n))
    if len(names) != n:
        raise TargetError(f"{env_id!r}: env.unwrapped.state has {n} entries, its state bounds name {len(names)}")
    overrides = {v.name: v for v in state_overrides}
    unknown = [k for k in overrides if k not in names]
    if unknown:
        raise UsageError(f"--state names {unknown[0]!r}, which is not a state variable of {env_id!r} "
                         f"(its state variables: {', '.join(names)})")
    state: list[Var] = []
    for i, name in enumerate(names):
        if name in overrides:
            state.append(overrides[name])
            continue
        lo, hi = low[i], high[i]
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise UsageError(
                f"State variable {name!r} of {env_id!r} has no finite bounds (got low={lo!r}, "
                f"high={hi!r}): give them with --state {name}=LO:HI")
        state.append(Var(name, "int" if integer[i] else "real", lo, hi))

    space = u.action_space
    if isinstance(space, spaces.Discrete):
        default_action: list[Var] = [Var("a", "int", values=tuple(int(space.start) + k for k in range(int(space.n))))]
        discrete = True
    elif isinstance(space, spaces.Box) and len(space.shape) == 1:
        k = space.shape[0]
        anames = ["u"] if k == 1 else [f"u{j}" for j in range(k)]
        default_action = [Var(nm, "real", float(space.low[j]), float(space.high[j])) for j, nm in enumerate(anames)]
        discrete = False
    else:
        raise TargetError(f"{env_id!r}: action space {space} is not supported (Discrete or 1-d Box)")
    aover = {v.name: v for v in action_overrides}
    bad = [k for k in aover if k not in {v.name for v in default_action}]
    if bad:
        raise UsageError(f"--action names {bad[0]!r}, which is not an action variable of {env_id!r} "
                         f"(its action variables: {', '.join(v.name for v in default_action)})")
    action = tuple(aover.get(v.name, v) for v in default_action)

    narrow = _narrow_float(space.dtype) if not discrete else None
    template = copy.deepcopy(u)
    template._np_random = _NoRandom(env_id)  # type: ignore[attr-defined]
    state_kind = type(raw_state)
    dtype = getattr(raw_state, "dtype", None)

    def call(args: list[Any]) -> Any:
        e = copy.deepcopy(template)
        st, act = args[:n], args[n:]
        if any(is_symbolic(x) for x in st):
            # the concrete parts take the state's own dtype: numpy's promotion rules (NEP 50)
            # differ for a Python float and an np.float64 next to a float32
            e.state = object_array([_with_dtype(x, dtype) for x in st])
        elif dtype is not None:
            e.state = np.array(st, dtype=dtype)
        else:
            e.state = state_kind(st)
        if hasattr(e, "steps_beyond_terminated"):
            e.steps_beyond_terminated = None
        if discrete:
            a = act[0]
        elif any(is_symbolic(x) for x in act):
            # what the env gets is the action in its space's dtype (float32): its rounding, and
            # numpy's float32 arithmetic on it, are part of the program
            a = object_array([round_to(narrow, x) for x in act] if narrow else act)
        else:
            a = np.array(act, dtype=space.dtype)
        return e.step(a)

    mods = []
    for cls in type(u).__mro__:
        m = sys.modules.get(cls.__module__)
        if m is not None and m.__dict__ not in mods:
            mods.append(m.__dict__)
    return Target(label, call, mods, tuple(state), action)


def _with_dtype(x: Any, dtype: Any) -> Any:
    if dtype is None or not isinstance(x, SymNum) or np.dtype(dtype).kind != "f":
        return x
    return SymNum(np.dtype(dtype).type(x.c), x.t)


def _make(gym: Any, env_id: str, kwargs: dict[str, Any]) -> Any:
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.Error as e:
        raise TargetError(f"Unknown or unusable environment id {env_id!r}: {e}") from e
    except TypeError as e:
        raise TargetError(f"Environment {env_id!r} rejected its keyword arguments {kwargs}: {e}") from e


def _bounds_from_space(space: Any, n: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    low = getattr(space, "low", None)
    high = getattr(space, "high", None)
    if low is not None and np.shape(low) == (n,):
        return tuple(float(x) for x in low), tuple(float(x) for x in high)  # type: ignore[union-attr]
    return tuple(-math.inf for _ in range(n)), tuple(math.inf for _ in range(n))


def check_arity(fn: Callable[..., Any], n: int, label: str) -> None:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return
    try:
        sig.bind(*range(n))
    except TypeError:
        params = [p.name for p in sig.parameters.values()
                  if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
        raise TargetError(
            f"{label} takes {len(params)} positional parameter(s) ({', '.join(params)}), but "
            f"{n} variable(s) were declared (--state variables, then --action variables, in order)") from None
