"""Loading what to analyse: ``package.module:function``, ``path/to/file.py:function``, or a
Gymnasium environment id analysed unmodified through ``env.unwrapped.state`` and ``step``."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import keyword
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Literal, TypeVar

import numpy as np

from symseed.engine.libimpl.oslib import StepEndsProcess
from symseed.engine.numpy_support import _narrow_float, object_array, round_to
from symseed.engine.proxy import is_symbolic
from symseed.engine.raises import target_raise
from symseed.engine.spec import Var
from symseed.errors import TargetError, UnsupportedConstruct, UsageError
from symseed.io import unreadable_reason


@dataclass(frozen=True)
class TargetRef:
    """What was analysed, as a partitioning's ``target`` names it (:attr:`label`).

    ``kind`` "env": the Gymnasium environment ``name`` (``--env ID``), made with ``env_kwargs``
    (those given, ``--env-kwarg``, and those its class implies for partitioning,
    ``PARTITION_KWARGS``), its state in
    ``state_attrs`` (``--state-attr``; None: ``env.unwrapped.state``). "function": the step
    function ``name`` (``module:function`` or ``file.py:function``). "text": a label that names
    neither (``symseed.partition(..., label=...)``): nothing to load.
    """

    kind: Literal["env", "function", "text"]
    name: str
    env_kwargs: tuple[tuple[str, Any], ...] = ()
    state_attrs: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        for key, _ in self.env_kwargs:
            if not key.isidentifier() or keyword.iskeyword(key):
                raise UsageError(f"environment keyword argument {key!r} of {self.name!r} is not "
                                 "a Python parameter name, so no environment can take it")

    @property
    def env_id(self) -> str | None:
        return self.name if self.kind == "env" else None

    @property
    def label(self) -> str:
        if self.kind != "env":
            return self.name
        out = f"{_ENV_FLAG}{self.name}"
        if self.env_kwargs:
            out += " (" + ", ".join(f"{k}={v!r}" for k, v in self.env_kwargs) + ")"
        if self.state_attrs is not None:
            out += _STATE_ATTR_FLAG + ",".join(self.state_attrs)
        return out

    @classmethod
    def parse(cls, label: str) -> TargetRef:
        """The reference a label names; :attr:`label` gives it back exactly (UsageError for an
        ``--env`` label that it would not)."""
        if not label.startswith(_ENV_FLAG):
            return cls("function" if ":" in label else "text", label)
        rest, attrs = label[len(_ENV_FLAG):], None
        if _STATE_ATTR_FLAG in rest:
            rest, _, text = rest.rpartition(_STATE_ATTR_FLAG)
            attrs = tuple(text.split(",")) if text else ()
        env_id, _, kwargs_text = rest.partition(" (")
        ref = cls("env", env_id, _parse_kwargs(kwargs_text, label), attrs)
        if not env_id or " " in env_id or ref.label != label:
            raise UsageError(f"the target {label!r} is not an environment label as symseed writes "
                             "it: '--env ID', then optionally ' (KEY=VALUE, ...)' and "
                             "' --state-attr NAME[,NAME...]'")
        return ref


_ENV_FLAG = "--env "
_STATE_ATTR_FLAG = " --state-attr "


def _parse_kwargs(text: str, label: str) -> tuple[tuple[str, Any], ...]:
    """The ``KEY=VALUE, ...)`` of an environment label (Python literals)."""
    if not text:
        return ()
    try:
        call = ast.parse(f"f({text.removesuffix(')')})", mode="eval").body
        if not isinstance(call, ast.Call) or call.args or not text.endswith(")"):
            raise ValueError("not KEY=VALUE pairs")
        return tuple((str(kw.arg), ast.literal_eval(kw.value)) for kw in call.keywords)
    except (SyntaxError, ValueError) as e:
        raise UsageError(f"the target {label!r}: its keyword arguments ({text} are not "
                         f"KEY=VALUE pairs of Python literals ({e})") from None


def load_target(ref: TargetRef) -> Target:
    """Load again what ``ref`` names, as ``symseed partition`` loaded it."""
    if ref.kind == "env":
        attrs = list(ref.state_attrs) if ref.state_attrs is not None else None
        return env_target(ref.name, env_kwargs=dict(ref.env_kwargs), state_attrs=attrs)
    if ref.kind == "function":
        return function_target(ref.name)
    raise UsageError(f"cannot load the target {ref.label!r} again: it names no --env ID or "
                     "module:function (label= of symseed.partition names none)")


@dataclass
class Target:
    label: str
    call: Callable[[list[Any]], Any]
    module_globals: list[dict[str, Any]]
    state: tuple[Var, ...] = ()
    action: tuple[Var, ...] = ()
    function: Callable[..., Any] | None = None
    #: called after the analysis: raises if the runs changed what they share (env tables)
    verify: Callable[[], None] | None = None
    #: an environment's step as a transition: ``call``'s output and the state the step left
    #: (in the order of ``state``); None for a function target, whose output holds it
    transition: Callable[[list[Any]], tuple[Any, list[Any]]] | None = None

    def __post_init__(self) -> None:
        self.call = no_exit(self.call)
        if self.transition is not None:
            self.transition = no_exit(self.transition)


R = TypeVar("R")


def no_exit(call: Callable[[list[Any]], R]) -> Callable[[list[Any]], R]:
    """``call`` (a run of the step), with a ``sys.exit()`` / ``exit()`` in the step an
    :class:`UnsupportedConstruct` at the target's line: SystemExit is no Exception, so it went
    past every handler and ended symseed with the step's code and nothing said or written.
    ``os._exit()``, ``os.abort()`` and a signal to symseed's own process arrive here as a
    SystemExit too while an analysis runs (:mod:`symseed.engine.libimpl.oslib`)."""
    def guarded(args: list[Any]) -> R:
        try:
            return call(args)
        except SystemExit as e:
            where = target_raise(e)
            how = e.what if isinstance(e, StepEndsProcess) else \
                f"SystemExit {e.code!r}: sys.exit() or exit()"
            raise UnsupportedConstruct(
                f"the step ends the program ({how}); symseed cannot follow a run past it",
                where.file if where else None, where.line if where else None) from None
    return guarded


def import_file(path: str | os.PathLike[str], name: str) -> ModuleType:
    """Import the Python file at ``path`` as the module ``name``, registered in ``sys.modules``
    before it runs (as an import does: its functions' ``__globals__`` are a module's)."""
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise TargetError(f"Target file {str(path)!r} is not Python source (a name ending in .py)")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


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
        problem = unreadable_reason(path)
        if problem == "no such file":
            raise TargetError(f"Target file not found: {where!r}")
        if problem:  # a FIFO would block the import until a writer came
            raise TargetError(f"Target file {where!r}: {problem}")
        mod_name = "_symseed_target_" + os.path.splitext(os.path.basename(path))[0]
        sys.path.insert(0, os.path.dirname(path))
        try:
            module = import_file(path, mod_name)
        except TargetError:
            raise
        except Exception as e:
            raise TargetError(f"Importing {where!r} raised {type(e).__name__}: {e}") from e
        finally:
            sys.path.remove(os.path.dirname(path))
    else:
        if os.getcwd() not in sys.path:
            sys.path.insert(0, os.getcwd())
        module = _import(where, f"Target module not found: {where!r}", f"Importing {where!r}")
    obj: Any = module
    for part in name.split("."):
        if not hasattr(obj, part):
            raise TargetError(f"{where!r} has no function {name!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise TargetError(f"{spec!r} is not callable (got {type(obj).__name__})")
    fn: Callable[..., Any] = obj
    return fn


def _import(name: str, not_found: str, importing: str) -> Any:
    """``importlib.import_module(name)``; a module that is missing itself is "not found", one
    whose own import fails (a missing dependency included) says so with the underlying error."""
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as e:
        missing = e.name or ""
        if missing and (name == missing or name.startswith(missing + ".")):
            raise TargetError(f"{not_found} ({e})") from e
        raise TargetError(f"{importing} raised ModuleNotFoundError: {e} (the module exists; "
                          "one of its own imports failed)") from e
    except Exception as e:
        raise TargetError(f"{importing} raised {type(e).__name__}: {e}") from e


def function_target(spec: str) -> Target:
    fn = load_function(spec)
    return Target(spec, lambda args: fn(*args), [getattr(fn, "__globals__", {})], function=fn)


def env_target(env_id: str, state_overrides: Sequence[Var] = (), action_overrides: Sequence[Var] = (),
               env_kwargs: dict[str, Any] | None = None,
               state_attrs: Sequence[str] | None = None) -> Target:
    """A target that writes the state into ``env.unwrapped`` and calls ``env.unwrapped.step(action)``
    on a fresh copy of the environment for every run.

    Without ``state_attrs`` the state is ``env.unwrapped.state`` (named by the env's state spec).
    With ``state_attrs`` it is the named attributes of ``env.unwrapped`` (scalars, tuples, lists
    or numpy arrays of ints or floats): see :mod:`symseed.envs.attributes`. Random draws of the
    step (``env.np_random``) are inputs (:mod:`symseed.engine.libimpl.randomlib`).
    """
    from symseed.engine.libimpl.randomlib import SymbolicGenerator
    from symseed.envs import attributes

    made_with = dict(env_kwargs or {})
    env, _implied = _made_env(env_id, made_with)  # (made_with gets the implied ones too)
    u = env.unwrapped
    try:
        u.reset(seed=0)
    except Exception as e:
        raise TargetError(f"Environment {env_id!r}: reset(seed=0) raised {type(e).__name__}: {e}") from e
    if state_attrs is None and not hasattr(u, "state"):
        raise TargetError(
            f"{env_id!r} has no 'state' attribute on env.unwrapped: name the attributes that hold "
            "its true state with `state_attr` NAME[,NAME...], e.g. `state_attr` s for "
            "Gymnasium's toy-text environments", param="state_attr")
    layout = attributes.layout(env_id, u, env.observation_space, state_attrs, state_overrides)
    state = layout.variables
    n = len(state)

    space = u.action_space
    action, discrete = _action_vars(env_id, space, action_overrides)
    narrow = _narrow_float(space.dtype) if not discrete else None
    # (``u`` is this target's own, made above and never stepped: every run steps a copy of it,
    # so it is the template itself, not a deep copy of it, Taxi's table of 3,000 lists included)
    template = u
    template._np_random = SymbolicGenerator(env_id)
    fresh = attributes.FreshCopies(template, layout.attrs)
    beyond = hasattr(template, "steps_beyond_terminated")  # (every copy has what it has)

    def call(args: list[Any]) -> Any:
        return stepped(args)[0]

    def transition(args: list[Any]) -> tuple[Any, list[Any]]:
        out, e = stepped(args)
        return out, layout.read(e)

    def stepped(args: list[Any]) -> tuple[Any, Any]:
        """What the step returns, and the environment it left."""
        e = fresh.copy()
        st, act = args[:n], args[n:]
        layout.write(e, st)
        if beyond:
            e.steps_beyond_terminated = None
        if discrete:
            a = act[0]
        elif any(is_symbolic(x) for x in act):
            # what the env gets is the action in its space's dtype (float32): its rounding, and
            # numpy's float32 arithmetic on it, are part of the program
            a = object_array([round_to(narrow, x) for x in act] if narrow else act)
        else:
            a = np.array(act, dtype=space.dtype)
        out = e.step(a)
        return out, e

    ref = TargetRef("env", env_id, tuple(made_with.items()),
                    tuple(layout.attrs) if state_attrs is not None else None)
    return Target(ref.label, call, _module_dicts(type(u)), tuple(state), action,
                  verify=fresh.verify, transition=transition)


def _made_env(env_id: str, kwargs: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """``gym.make(env_id, **kwargs)`` with the keyword arguments its class implies for a
    partitioning (``PARTITION_KWARGS``, where not given), and those it implied."""
    import gymnasium as gym

    creator = _creator(gym, env_id)
    _check_env_kwargs(env_id, creator, kwargs)
    env = _make(gym, env_id, kwargs)
    implied = {k: v for k, v in getattr(type(env.unwrapped), "PARTITION_KWARGS", {}).items()
               if k not in kwargs}
    if implied:
        kwargs.update(implied)
        env = _make(gym, env_id, kwargs)
    return env, implied


def _action_vars(env_id: str, space: Any, overrides: Sequence[Var]) -> tuple[tuple[Var, ...], bool]:
    """The action variables of a Discrete or 1-d Box action space, as ``--action`` overrides
    them, and whether the space is discrete."""
    from gymnasium import spaces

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
    aover = {v.name: v for v in overrides}
    bad = [k for k in aover if k not in {v.name for v in default_action}]
    if bad:
        raise UsageError(f"`action` names {bad[0]!r}, which is not an action variable of {env_id!r} "
                         f"(its action variables: {', '.join(v.name for v in default_action)})",
                         param="action")
    return tuple(aover.get(v.name, v) for v in default_action), discrete


def _module_dicts(cls: type) -> list[dict[str, Any]]:
    """The globals of the modules that define ``cls`` and its bases (the step's code runs there)."""
    mods: list[dict[str, Any]] = []
    for c in cls.__mro__:
        m = sys.modules.get(c.__module__)
        if m is not None and m.__dict__ not in mods:
            mods.append(m.__dict__)
    return mods


def _creator(gym: Any, env_id: str) -> Callable[..., Any] | None:
    """What ``gym.make(env_id)`` would call, loaded with clear errors: the module of a
    ``module:ID`` id imported, the id looked up, its entry point imported."""
    from gymnasium.envs.registration import load_env_creator

    name = env_id
    if ":" in env_id:
        mod, _, name = env_id.partition(":")
        if os.getcwd() not in sys.path:
            sys.path.insert(0, os.getcwd())
        _import(mod, f"The module {mod!r} of the environment id {env_id!r} was not found",
                f"Importing {mod!r}, the module of the environment id {env_id!r},")
    try:
        spec = gym.spec(name)
    except gym.error.Error as e:
        raise TargetError(f"Unknown or unusable environment id {env_id!r}: {e}") from e
    ep = spec.entry_point
    if not isinstance(ep, str):
        creator: Callable[..., Any] = ep  # gymnasium's EnvCreator
        return creator
    try:
        return load_env_creator(ep)
    except Exception as e:
        raise TargetError(f"Environment {env_id!r}: loading its entry point {ep!r} raised "
                          f"{type(e).__name__}: {e}") from e


#: keyword arguments that gymnasium.make takes itself (not passed to the environment)
_MAKE_KWARGS = ("max_episode_steps", "disable_env_checker", "autoreset", "apply_api_compatibility")


def _check_env_kwargs(env_id: str, creator: Callable[..., Any] | None, kwargs: dict[str, Any]) -> None:
    """Each ``--env-kwarg`` names a keyword of the environment's constructor and has a value of
    the type it expects (from its annotation, or else its default's type)."""
    if creator is None or not kwargs:
        return
    try:
        try:
            sig = inspect.signature(creator, eval_str=True)
        except Exception:
            sig = inspect.signature(creator)
    except (TypeError, ValueError):
        return
    params = {p.name: p for p in sig.parameters.values()
              if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    open_ended = any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())
    for key, value in kwargs.items():
        p = params.get(key)
        if p is None:
            if open_ended or key in _MAKE_KWARGS:
                continue
            raise TargetError(f"`env_kwargs` {key}: {env_id!r} takes no keyword argument {key!r} "
                              f"(its keywords: {', '.join(params) or 'none'})", param="env_kwargs")
        expected = _expected(p)
        if expected is None:
            continue
        what, fits = expected
        if not fits(value):
            default = "" if p.default is p.empty else f", default {p.default!r}"
            got = f"the text {value!r}" if isinstance(value, str) else f"{value!r}"
            raise TargetError(f"`env_kwargs` {key}: {env_id!r} expects {what} for {key!r}"
                              f"{default}, got {got}", param="env_kwargs")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


_KINDS: dict[type, tuple[str, Callable[[Any], bool]]] = {
    bool: ("True or False", lambda v: isinstance(v, bool)),
    int: ("a whole number", lambda v: isinstance(v, int) and not isinstance(v, bool)),
    float: ("a number", _is_number),
    str: ("a string", lambda v: isinstance(v, str)),
}


def _expected(p: inspect.Parameter) -> tuple[str, Callable[[Any], bool]] | None:
    import types
    import typing

    ann = p.annotation
    if ann is not p.empty and not isinstance(ann, str):
        optional = False
        if typing.get_origin(ann) in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(ann) if a is not type(None)]
            optional = len(args) < len(typing.get_args(ann))
            if len(args) != 1:
                return None
            ann = args[0]
        kind = _KINDS.get(ann) if isinstance(ann, type) else None
        if kind is None:
            return None
        if optional:
            what, fits = kind
            return f"{what} or None", lambda v: v is None or fits(v)
        return kind
    d = p.default
    if d is p.empty or d is None:
        return None
    if isinstance(d, bool):
        return _KINDS[bool]
    if _is_number(d):
        return _KINDS[float]  # a numeric default: any number (e.g. goal_velocity=0 takes 0.5)
    if isinstance(d, str):
        return _KINDS[str]
    return None


def _make(gym: Any, env_id: str, kwargs: dict[str, Any]) -> Any:
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.Error as e:
        raise TargetError(f"Unknown or unusable environment id {env_id!r}: {e}") from e
    except TypeError as e:
        raise TargetError(f"Environment {env_id!r} rejected its keyword arguments {kwargs}: {e}") from e
    except Exception as e:
        args = f" with {', '.join(f'{k}={v!r}' for k, v in kwargs.items())}" if kwargs else ""
        raise TargetError(f"Creating the environment {env_id!r}{args} raised "
                          f"{type(e).__name__}: {e}") from e


def check_arity(fn: Callable[..., Any], n: int, label: str) -> None:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return
    kw_only = [p.name for p in sig.parameters.values() if p.kind == p.KEYWORD_ONLY and p.default is p.empty]
    if kw_only:
        raise TargetError(
            f"{label} has keyword-only parameter(s) without a default ({', '.join(kw_only)}): "
            "symseed passes the declared variables positionally (`state` variables, then `action` "
            "variables); make them positional, e.g. def step(x, y) instead of def step(x, *, y)",
            param=("state", "action"))
    try:
        sig.bind(*range(n))
    except TypeError:
        params = [p.name for p in sig.parameters.values()
                  if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
        raise TargetError(
            f"{label} takes {len(params)} positional parameter(s) ({', '.join(params)}), but "
            f"{n} variable(s) were declared (`state` variables, then `action` variables, in order)",
            param=("state", "action")) from None
