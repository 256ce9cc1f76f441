"""Where an unmodified Gymnasium environment keeps its true state, for ``symseed partition --env``.

By default the state is ``env.unwrapped.state`` (Gymnasium's classic control and symseed's own
environments). ``--state-attr NAME[,NAME...]`` (Python: ``state_attr=[...]``) names other
attributes of ``env.unwrapped`` instead, as third-party environments keep them: a scalar (``s``,
an int or float), a tuple or list of numbers (``agent_pos``), or a numpy array of ints or floats
(``_agent_location``). Each number is one state variable, named after the attribute: ``s``,
``agent_pos[0]``, ``agent_pos[1]`` (``grid[1][2]`` for 2-d arrays). Integers (Python or numpy)
give integer variables, floats real ones; every run writes the attribute back in its own kind
(a tuple stays a tuple, an int32 array an int32 array when all values are plain).

Bounds, in order: ``--state NAME=LO..HI`` (or ``LO:HI`` for reals); else the observation space,
where it describes the attribute: a ``Dict`` space's entry whose key is the attribute's name
without leading underscores, or its first word (``_agent_location`` -> ``agent_location`` or
``agent``), a top-level ``Discrete`` space for a single scalar attribute (``s`` of the toy-text
environments), a top-level ``Box``/``MultiDiscrete`` of the attribute's shape (or of all the
attributes' numbers together, in order); else a clear error naming the variable.
"""

from __future__ import annotations

import copy
import io
import math
import pickle
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from symseed.engine.numpy_support import object_array
from symseed.engine.proxy import SymNum, is_symbolic
from symseed.engine.spec import Var
from symseed.envs import plain_copy
from symseed.errors import StepFunctionError, TargetError, UsageError


@dataclass(frozen=True)
class Attr:
    """One state attribute: its kind ("scalar", "tuple", "list", "array"), the names of its
    numbers and what a plain write rebuilds."""

    name: str
    kind: str
    names: tuple[str, ...]
    integer: bool
    raw: Any

    def build(self, values: Sequence[Any]) -> Any:
        if self.kind == "scalar":
            x = values[0]
            if is_symbolic(x):
                return x
            t = type(self.raw)
            return t(x) if isinstance(self.raw, (np.generic, int, float)) and not isinstance(self.raw, bool) else x
        if self.kind == "tuple":
            return tuple(values)
        if self.kind == "list":
            return list(values)
        dtype = self.raw.dtype
        if any(is_symbolic(x) for x in values):
            arr = object_array([_with_dtype(x, dtype) for x in values])
            return arr.reshape(self.raw.shape)
        return np.array(values, dtype=dtype).reshape(self.raw.shape)


class Layout:
    """The state variables of an environment and how one run writes them into a copy."""

    def __init__(self, attrs: tuple[Attr, ...], variables: tuple[Var, ...], legacy: bool,
                 legacy_raw: Any = None) -> None:
        self.attr_list = attrs
        self.attrs = tuple(a.name for a in attrs)
        self.variables = variables
        self.legacy = legacy
        self._legacy_raw = legacy_raw

    def write(self, env: Any, values: Sequence[Any]) -> None:
        if self.legacy:  # env.unwrapped.state, as the classic-control adapters keep it
            raw = self._legacy_raw
            dtype = getattr(raw, "dtype", None)
            if any(is_symbolic(x) for x in values):
                # the concrete parts take the state's own dtype: numpy's promotion rules (NEP 50)
                # differ for a Python float and an np.float64 next to a float32
                env.state = object_array([_with_dtype(x, dtype) for x in values])
            elif dtype is not None:
                env.state = np.array(values, dtype=dtype)
            else:
                env.state = type(raw)(values)
            return
        i = 0
        for a in self.attr_list:
            k = len(a.names)
            setattr(env, a.name, a.build(values[i:i + k]))
            i += k

    def read(self, env: Any) -> list[Any]:
        """The state values ``env`` holds, in the order of :attr:`variables` (what
        :meth:`write` wrote, or what a step left there): plain numbers or proxies."""
        if self.legacy:
            return _flat(env.state)
        return [x for a in self.attr_list for x in _flat(getattr(env, a.name))]


def _flat(x: Any) -> list[Any]:
    if isinstance(x, np.ndarray):
        return list(x.ravel()) if x.ndim else [x[()]]
    if isinstance(x, (tuple, list)):
        return [y for e in x for y in _flat(e)]
    return [x]


def _with_dtype(x: Any, dtype: Any) -> Any:
    if dtype is None or not isinstance(x, SymNum) or np.dtype(dtype).kind != "f":
        return x
    return SymNum(np.dtype(dtype).type(x.c), x.t)


def _is_int(x: Any) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _is_num(x: Any) -> bool:
    return _is_int(x) or isinstance(x, (float, np.floating))


def _describe(env_id: str, u: Any, name: str) -> Attr:
    if not hasattr(u, name):
        numeric = sorted(k for k, v in vars(u).items() if _is_num(v) or (
            isinstance(v, (tuple, list, np.ndarray)) and len(v) and all(_is_num(e) for e in np.ravel(v))))
        raise TargetError(f"`state_attr` {name}: {env_id!r} has no attribute {name!r} on "
                          f"env.unwrapped after reset(seed=0) (attributes holding numbers: "
                          f"{', '.join(numeric) or 'none'})", param="state_attr")
    raw = getattr(u, name)
    if _is_num(raw):
        return Attr(name, "scalar", (name,), _is_int(raw), raw)
    if isinstance(raw, (tuple, list)) and raw and all(_is_num(e) for e in raw):
        return Attr(name, "tuple" if isinstance(raw, tuple) else "list",
                    tuple(f"{name}[{i}]" for i in range(len(raw))), all(_is_int(e) for e in raw), raw)
    if isinstance(raw, np.ndarray) and raw.size and raw.dtype.kind in "iuf":
        names = tuple(name + "".join(f"[{j}]" for j in idx) for idx in np.ndindex(raw.shape))
        return Attr(name, "array", names, raw.dtype.kind in "iu", raw)
    raise TargetError(f"`state_attr` {name}: env.unwrapped.{name} of {env_id!r} is "
                      f"{type(raw).__name__} {raw!r:.60}; symseed reads a number, a tuple or list of "
                      "numbers, or a numpy array of ints or floats", param="state_attr")


def _space_bounds(space: Any, shape: tuple[int, ...]) -> tuple[list[float], list[float]] | None:
    """Element bounds from a space describing a value of ``shape`` (None if it does not)."""
    from gymnasium import spaces

    size = int(np.prod(shape)) if shape else 1
    if isinstance(space, spaces.Discrete):
        if size != 1:
            return None
        lo = int(space.start)
        return [lo], [lo + int(space.n) - 1]
    if isinstance(space, spaces.MultiDiscrete):
        if int(np.prod(space.shape)) != size:
            return None
        start = np.ravel(getattr(space, "start", np.zeros(space.shape, dtype=int)))
        return [int(s) for s in start], [int(s) + int(n) - 1 for s, n in zip(start, np.ravel(space.nvec))]
    if isinstance(space, spaces.Box):
        if int(np.prod(space.shape)) != size:
            return None
        return [float(x) for x in np.ravel(space.low)], [float(x) for x in np.ravel(space.high)]
    if isinstance(space, spaces.Tuple) and len(space.spaces) == size:
        parts = [s for s in space.spaces if isinstance(s, spaces.Discrete)]
        if len(parts) == size:
            return [int(s.start) for s in parts], [int(s.start) + int(s.n) - 1 for s in parts]
    return None


def _shape(a: Attr) -> tuple[int, ...]:
    if a.kind == "scalar":
        return ()
    if a.kind == "array":
        return tuple(a.raw.shape)
    return (len(a.raw),)


def _from_space(space: Any, attrs: Sequence[Attr]) -> dict[str, tuple[float, float]]:
    """Bounds of the variables that the observation space describes."""
    from gymnasium import spaces

    out: dict[str, tuple[float, float]] = {}

    def put(a: Attr, b: tuple[list[float], list[float]] | None) -> None:
        if b is not None:
            for nm, lo, hi in zip(a.names, *b):
                out[nm] = (lo, hi)

    if isinstance(space, spaces.Dict):
        for a in attrs:
            norm = a.name.lstrip("_")
            keys = [norm, norm.split("_")[0]] if norm else []
            for k in keys:
                if k in space.spaces:
                    put(a, _space_bounds(space.spaces[k], _shape(a)))
                    break
        return out
    if len(attrs) == 1:
        put(attrs[0], _space_bounds(space, _shape(attrs[0])))
        return out
    total = sum(len(a.names) for a in attrs)
    whole = _space_bounds(space, (total,))
    if whole is not None and not isinstance(space, spaces.Discrete):
        i = 0
        for a in attrs:
            width = len(a.names)
            put(a, (whole[0][i:i + width], whole[1][i:i + width]))
            i += width
    return out


def layout(env_id: str, u: Any, observation_space: Any, state_attrs: Sequence[str] | None,
           overrides: Sequence[Var]) -> Layout:
    """The state variables of ``env.unwrapped`` (``u``), after ``reset(seed=0)``."""
    if state_attrs is None:
        return _legacy(env_id, u, observation_space, overrides)
    names = [n.strip() for n in state_attrs]
    if not names or any(not n for n in names):
        raise UsageError(f"`state_attr` takes NAME[,NAME...], got {','.join(state_attrs)!r}",
                         param="state_attr")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise UsageError(f"`state_attr` names {dup!r} twice: give each attribute once",
                         param="state_attr")
    attrs = tuple(_describe(env_id, u, n) for n in names)
    all_names = [nm for a in attrs for nm in a.names]
    over = {v.name: v for v in overrides}
    unknown = [k for k in over if k not in all_names]
    if unknown:
        raise UsageError(f"`state` names {unknown[0]!r}, which is not a state variable of {env_id!r} "
                         f"with `state_attr` {','.join(names)} (its state variables: "
                         f"{', '.join(all_names)})", param=("state", "state_attr"))
    space_b = _from_space(observation_space, attrs)
    variables: list[Var] = []
    for a in attrs:
        kind = "int" if a.integer else "real"
        for nm in a.names:
            if nm in over:
                v = over[nm]
                if v.type != kind or not v.symbolic:
                    want = f"{nm}=LO..HI" if a.integer else f"{nm}=LO:HI"
                    raise UsageError(f"`state` {nm}: env.unwrapped.{a.name} holds "
                                     f"{'integers' if a.integer else 'floats'}; give `state` {want}",
                                     param="state")
                variables.append(v)
                continue
            b = space_b.get(nm)
            if b is None:
                want = f"{nm}=LO..HI" if a.integer else f"{nm}=LO:HI"
                raise UsageError(f"State variable {nm!r} of {env_id!r} has no bounds: the observation "
                                 f"space {observation_space} does not describe env.unwrapped.{a.name}; "
                                 f"give them with `state` {want}", param="state")
            lo, hi = b
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise UsageError(f"State variable {nm!r} of {env_id!r} has no finite bounds (got "
                                 f"low={lo!r}, high={hi!r}): give them with `state` "
                                 f"{nm}={'LO..HI' if a.integer else 'LO:HI'}", param="state")
            if a.integer:
                variables.append(Var(nm, "int", int(math.ceil(lo)), int(math.floor(hi))))
            else:
                variables.append(Var(nm, "real", float(lo), float(hi)))
    return Layout(attrs, tuple(variables), legacy=False)


def _legacy(env_id: str, u: Any, observation_space: Any, state_overrides: Sequence[Var]) -> Layout:
    import symseed.envs as envs

    raw_state = u.state
    n = len(raw_state)
    try:
        spec = envs.state_spec(env_id)
        names, low, high, integer = spec.names, spec.low, spec.high, spec.integer
    except UsageError:
        names = tuple(f"s{i}" for i in range(n))
        low, high = _bounds_from_space(observation_space, n)
        integer = tuple(False for _ in range(n))
    if len(names) != n:
        raise TargetError(f"{env_id!r}: env.unwrapped.state has {n} entries, its state bounds name {len(names)}")
    overrides = {v.name: v for v in state_overrides}
    unknown = [k for k in overrides if k not in names]
    if unknown:
        raise UsageError(f"`state` names {unknown[0]!r}, which is not a state variable of {env_id!r} "
                         f"(its state variables: {', '.join(names)})", param="state")
    state: list[Var] = []
    for i, name in enumerate(names):
        if name in overrides:
            state.append(overrides[name])
            continue
        lo, hi = low[i], high[i]
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise UsageError(
                f"State variable {name!r} of {env_id!r} has no finite bounds (got low={lo!r}, "
                f"high={hi!r}): give them with `state` {name}=LO:HI", param="state")
        state.append(Var(name, "int" if integer[i] else "real", lo, hi))
    attr = Attr("state", "legacy", tuple(names), all(integer), raw_state)
    return Layout((attr,), tuple(state), legacy=True, legacy_raw=raw_state)


def _bounds_from_space(space: Any, n: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    low = getattr(space, "low", None)
    high = getattr(space, "high", None)
    if low is not None and np.shape(low) == (n,):
        return tuple(float(x) for x in low), tuple(float(x) for x in high)  # type: ignore[union-attr]  # a Box: low and high
    return tuple(-math.inf for _ in range(n)), tuple(math.inf for _ in range(n))


#: containers with at least this many elements are shared between runs instead of copied
_SHARE_AT = 256


def _size(x: Any, cap: int) -> int:
    """Elements of nested dicts, lists and tuples, counted up to ``cap``."""
    n, stack = 0, [x]
    while stack and n < cap:
        y = stack.pop()
        if isinstance(y, dict):
            n += len(y)
            stack.extend(y.values())
        elif isinstance(y, (list, tuple)):
            n += len(y)
            stack.extend(y)
    return n


class FreshCopies:
    """A fresh copy of the environment for every run. Large tables of plain data (a toy-text
    environment's transition table ``P``) are shared between the copies instead of deep-copied
    each time (Taxi's ``P`` takes 30 ms to copy); :meth:`verify`, after the analysis, checks that
    no run changed them (a step that writes into such a table is refused, never trusted).

    A copy is what ``copy.deepcopy`` of the template gives (with the shared tables kept), made
    faster: the template is pickled once (the shared tables, and the objects whose own
    ``__deepcopy__`` returns them, as references), and each copy unpickles it, in C. Both go
    through the same ``__reduce_ex__(4)``, ``__getstate__`` and ``__setstate__`` of every object
    and keep the same sharing (a C-ordered numpy array of plain values is copied with
    ``ndarray.copy``, what both would give, faster than rebuilt from its pickle); where they
    could differ, the copies are deep copies: a template
    that does not pickle, or that holds an object with its own ``__deepcopy__`` (other than a
    numpy array or scalar, whose pickle is exact) that makes a new object. Where the template
    is plain enough, a copy is not even unpickled but built as the pickle loads
    (:mod:`.plain_copy`: a fifth of the time for Taxi), once checked to pickle as a loaded copy
    does."""

    def __init__(self, template: Any, state_attrs: Sequence[str]) -> None:
        self.template = template
        self.shared: dict[str, tuple[Any, bytes]] = {}
        for k, v in vars(template).items():
            if k in state_attrs or not isinstance(v, (dict, list, tuple)):
                continue
            if _size(v, _SHARE_AT) < _SHARE_AT:
                continue
            try:
                snap = pickle.dumps(v, protocol=4)
            except Exception:  # noqa: BLE001 - not plain data: copied every run
                continue
            self.shared[k] = (v, snap)
        #: the template pickled (None: copies are deep copies) and the objects it refers to
        self._snap: bytes | None = None
        self._refs: list[Any] = []
        #: what builds a copy as the pickle loads (:mod:`.plain_copy`; None: the pickle loads)
        self._plan: plain_copy.Copier | None = None
        tables = [v for v, _ in self.shared.values()]
        try:
            self._snap, self._refs, kept = _snapshot(template, tables)
            loaded = _Loader(io.BytesIO(self._snap), self._refs).load()
        except Exception:  # noqa: BLE001 - not picklable as deepcopy copies it: deep copies
            self._snap, self._refs = None, []
            return
        self._plan = plain_copy.plan(template, kept)
        if self._plan is not None:
            want = _unmemoized(loaded, tables)
            if want is None or _unmemoized(self._plan(), tables) != want:
                self._plan = None  # (a planned copy must pickle as a loaded one does)

    @property
    def pickled(self) -> bool:
        """Whether the copies are unpickled (else deep-copied)."""
        return self._snap is not None

    def copy(self) -> Any:
        if self._plan is not None:
            return self._plan()
        if self._snap is not None:
            return _Loader(io.BytesIO(self._snap), self._refs).load()
        memo = {id(v): v for v, _snap in self.shared.values()}
        return copy.deepcopy(self.template, memo)

    def verify(self) -> None:
        for k, (v, snap) in self.shared.items():
            if pickle.dumps(v, protocol=4) != snap:
                raise StepFunctionError(
                    f"the step function changed env.unwrapped.{k}, a table symseed shares between "
                    "runs (each run must start from the same environment); the partitioning is "
                    "not trusted", "")


class _NotLikeDeepcopy(Exception):
    """An object of the template whose pickle may differ from its deep copy."""


class _Dumper(pickle.Pickler):
    """Pickles the template with references to the objects that every copy shares: the shared
    tables, and what ``copy.deepcopy`` would share (an object whose ``__deepcopy__`` returns
    itself: an ``Enum`` member, the symbolic generator)."""

    def __init__(self, file: io.BytesIO, shared: Sequence[Any]) -> None:
        super().__init__(file, protocol=4)
        self.refs: list[Any] = list(shared)
        self._index = {id(v): i for i, v in enumerate(self.refs)}

    def persistent_id(self, obj: Any) -> int | None:
        i = self._index.get(id(obj))
        if i is not None:
            return i
        if isinstance(obj, type) or type(obj) in _ATOMIC:
            return None  # (deepcopy keeps them; pickle keeps classes and functions by name)
        if type(obj) is np.ndarray and obj.flags.c_contiguous and not obj.dtype.hasobject:
            # copied at each load (``ndarray.copy``: what its pickle gives, a C-ordered,
            # writeable array of the same dtype and values, without rebuilding its dtype)
            self.refs.append(obj)
            self._index[id(obj)] = -len(self.refs)
            return -len(self.refs)
        copier = getattr(obj, "__deepcopy__", None)
        if copier is None or type(obj) is np.ndarray or isinstance(obj, np.generic):
            return None
        if copier({}) is not obj:
            raise _NotLikeDeepcopy(type(obj).__qualname__)
        self._index[id(obj)] = len(self.refs)
        self.refs.append(obj)
        return len(self.refs) - 1


_ATOMIC = frozenset({type(None), bool, int, float, complex, str, bytes, tuple, list, dict, set,
                     frozenset})


class _Loader(pickle.Unpickler):
    """Loads a copy: a reference ``i >= 0`` is the object shared, ``-i - 1`` an array of the
    template copied (once per copy, where the template refers to it)."""

    def __init__(self, file: io.BytesIO, refs: list[Any]) -> None:
        super().__init__(file)
        self._refs = refs
        self._copies: dict[int, Any] = {}

    def persistent_load(self, pid: Any) -> Any:
        if pid >= 0:
            return self._refs[pid]
        got = self._copies.get(pid)
        if got is None:
            got = self._copies[pid] = self._refs[-pid - 1].copy(order="C")
        return got


def _unmemoized(obj: Any, shared: Sequence[Any]) -> bytes | None:
    """``obj`` pickled without the memo (equal values held twice or once pickle alike), the
    shared tables as references; None when it cannot be (a structure that holds itself)."""
    buf = io.BytesIO()
    dumper = _Dumper(buf, shared)
    dumper.fast = True
    try:
        dumper.dump(obj)
    except Exception:  # noqa: BLE001 - (a structure that holds itself, in fast mode)
        return None
    return buf.getvalue()


def _snapshot(template: Any, shared: Sequence[Any]) -> tuple[bytes, list[Any], dict[int, Any]]:
    """The template's pickle, the objects it refers to, and of those the ones every copy shares
    (by id)."""
    buf = io.BytesIO()
    dumper = _Dumper(buf, shared)
    dumper.dump(template)
    kept = {k: dumper.refs[i] for k, i in dumper._index.items() if i >= 0}
    return buf.getvalue(), dumper.refs, kept
