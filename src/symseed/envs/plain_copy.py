"""A copy of an environment template built as its pickle would load, without the pickle.

:class:`~symseed.envs.attributes.FreshCopies` makes a fresh copy of the environment for every
run, by loading a pickle of its template (in C, but rebuilding every object of it: Taxi's two
``Discrete`` spaces and its ``EnvSpec`` are most of a copy). :func:`plan` walks the template
once instead and returns a function that builds the same copy directly: immutable values (numbers,
strings, numpy scalars and builtin dtypes, classes and functions, tuples and frozensets of
them) and the objects the pickle refers to (the shared tables, what ``copy.deepcopy`` would
share) are kept, a C-ordered numpy array of plain values is copied with ``ndarray.copy`` (what the
pickle's loader gives it, :class:`~symseed.envs.attributes.FreshCopies`), lists, dicts and sets
are rebuilt element by element, and an object is rebuilt as the pickle's loader does for what
``__reduce_ex__(4)`` gives: ``cls.__new__(cls)``, then its ``__setstate__`` with a copy of its
state, or the state into its ``__dict__``.

Only a template whose every mutable part is reached once (no two references to one list or
object: the pickle's memo would keep that sharing, :func:`plan` does not) and whose objects all
reduce that way has a plan; for any other (None) the copies stay the pickle's.
"""

from __future__ import annotations

import copyreg
import types
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

Copier = Callable[[], Any]

#: values that every copy shares, as a pickle's load gives equal immutable ones
_IMMUTABLE = frozenset({type(None), bool, int, float, complex, str, bytes, range, type(Ellipsis),
                        type(NotImplemented), types.FunctionType, types.BuiltinFunctionType,
                        types.MethodDescriptorType})


#: what ``object.__reduce_ex__(4)`` names as the maker of an object (``cls.__new__(cls)``)
_NEWOBJ = copyreg.__newobj__  # type: ignore[attr-defined]  # (typeshed lacks it)


class _NoPlan(Exception):
    """The template has a part :func:`plan` does not rebuild as the pickle would."""


def plan(template: Any, shared: Mapping[int, Any]) -> Copier | None:
    """A function that returns a fresh copy of ``template`` (None: see the module's docstring);
    ``shared``: id -> object of those every copy refers to unchanged. The function is Python
    source made for this template: one expression that builds the copy (``k3[:]`` for a list
    of immutable values, ``_new(k5, {...})`` for an object), its values bound by name."""
    planner = _Planner(shared)
    try:
        expr = planner.part(template)
        code = compile(f"def copy():\n    return {expr}\n", "<symseed copy plan>", "exec")
    except (_NoPlan, RecursionError, SyntaxError, MemoryError):
        return None
    scope: dict[str, Any] = {"_new": _new, "_new_set": _new_set, **planner.names}
    exec(code, scope)  # noqa: S102 - source made above from names only, no text of the template
    copier: Copier = scope["copy"]
    return copier


def _new(cls: type, state: dict[str, Any]) -> Any:
    """An object as the pickle's loader builds it from a dict state, without ``__setstate__``."""
    obj: Any = object.__new__(cls)
    obj.__dict__.update(state)
    return obj


def _new_set(cls: type, state: dict[str, Any]) -> Any:
    """An object as the pickle's loader builds it, with its ``__setstate__``."""
    obj: Any = object.__new__(cls)
    obj.__setstate__(state)
    return obj


class _Planner:
    def __init__(self, shared: Mapping[int, Any]) -> None:
        self.shared = shared
        self.seen: set[int] = set()
        #: the names the expression refers to -> their values (the template's own)
        self.names: dict[str, Any] = {}
        self._named: dict[int, str] = {}
        #: what ``__reduce_ex__`` gave, alive while planning (the ids above stay theirs)
        self._reduced: list[Any] = []

    def name(self, x: Any) -> str:
        got = self._named.get(id(x))
        if got is None:
            got = self._named[id(x)] = f"k{len(self.names)}"
            self.names[got] = x
        return got

    def part(self, x: Any) -> str:
        """The expression of a copy of ``x``."""
        if self._immutable(x):
            return self.name(x)
        if id(x) in self.seen:  # reached twice: the copies would not share it as the pickle's do
            raise _NoPlan
        self.seen.add(id(x))
        t = type(x)
        if t is np.ndarray:
            if not x.flags.c_contiguous or x.dtype.hasobject:
                raise _NoPlan
            return f"{self.name(x)}.copy(order='C')"
        if t is tuple:
            return "(" + "".join(self.part(e) + ", " for e in x) + ")"
        if t is list:
            if all(self._immutable(e) for e in x):
                return f"{self.name(x)}[:]"
            return "[" + ", ".join(self.part(e) for e in x) + "]"
        if t is dict:
            if not all(self._immutable(k) for k in x):
                raise _NoPlan
            if all(self._immutable(v) for v in x.values()):
                return f"{self.name(x)}.copy()"
            return "{" + ", ".join(f"{self.name(k)}: {self.part(v)}" for k, v in x.items()) + "}"
        if t is set:
            if not all(self._immutable(e) for e in x):
                raise _NoPlan
            return f"{self.name(x)}.copy()"
        return self._object(x)

    def _immutable(self, x: Any) -> bool:
        """Whether every copy shares ``x`` (the pickle refers to it, or it is immutable)."""
        if id(x) in self.shared:
            return True
        t = type(x)
        if t in _IMMUTABLE or isinstance(x, type):
            return True
        if isinstance(x, np.generic):
            return not isinstance(x, np.void)
        if isinstance(x, np.dtype):
            return x.fields is None and not x.hasobject
        if t is tuple or t is frozenset:
            return all(self._immutable(e) for e in x)
        return False

    def _object(self, x: Any) -> str:
        cls = type(x)
        if cls.__new__ is not object.__new__:  # type: ignore[comparison-overlap]  # (a class's own)
            raise _NoPlan  # (the pickle's loader calls it before the state is built)
        try:
            rv = x.__reduce_ex__(4)
        except Exception as e:  # noqa: BLE001 - not pickled this way: no plan
            raise _NoPlan from e
        self._reduced.append(rv)
        if (not isinstance(rv, tuple) or len(rv) < 3 or rv[0] is not _NEWOBJ
                or rv[1] != (cls,) or any(r is not None for r in rv[3:])
                or type(rv[2]) is not dict):
            raise _NoPlan
        state = rv[2]
        if not all(type(k) is str for k in state):
            raise _NoPlan
        body = "{" + ", ".join(f"{k!r}: {self.part(v)}" for k, v in state.items()) + "}"
        maker = "_new" if getattr(cls, "__setstate__", None) is None else "_new_set"
        return f"{maker}({self.name(cls)}, {body})"
