"""What a partitioning is made of: its partitions (feasible paths), the paths left unknown,
and the counters of the analysis; each as its JSON."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.engine.concolic import Key
from symseed.engine.raises import Raised

SCHEMA = "symseed.partitioning/1"
#: the values of ``stats.mode``: how the paths were found
MODES_RUN = ("symbolic", "enumerated")
#: how to get a good partitioning file, at the end of every reading error
REWRITE_HINT = "write it again with `symseed partition ... --json FILE`"


class FrozenDict(dict[str, Any]):
    """A dict that refuses changes (results are immutable), still picklable and JSON-able."""

    def _refuse(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("symseed results are immutable")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _refuse  # type: ignore[assignment]  # every mutator refuses

    def __reduce__(self) -> tuple[type[FrozenDict], tuple[dict[str, Any]]]:
        return (FrozenDict, (dict(self),))

    def __hash__(self) -> int:  # type: ignore[override]  # dict's is None: this one hashes
        return hash(tuple(sorted(self.items(), key=repr)))


@dataclass(frozen=True)
class Partition:
    """One feasible path of the step function: its condition, a witness on it, what it returns."""

    id: int
    action: Mapping[str, Any]
    literals: tuple[T.Term, ...] = field(repr=False)
    status: str  # "sat" | "delta-sat"
    delta: float
    witness: Mapping[str, Any]
    returns: Any
    path: Key = field(repr=False)
    #: read from a file: its ``condition`` text (the terms' own text may name shared subterms
    #: differently); None when computed
    text: str | None = field(default=None, repr=False, compare=False)
    #: what the step raises on this path, in the target's code (None: it returns ``returns``;
    #: a raising path returns None)
    raises: Raised | None = None

    @property
    def condition(self) -> str:
        """The path condition as readable infix text (``true`` for a path without decisions)."""
        if self.text is not None:
            return self.text
        return PathText().condition(self.literals)

    @property
    def smtlib(self) -> str:
        return PathText().smtlib(self.literals)

    def state(self, names: Sequence[str]) -> tuple[Any, ...]:
        return tuple(self.witness[n] for n in names)

    def to_json(self, text: PathText | None = None) -> dict[str, Any]:
        """``text``: how the document prints conditions (shared subterms by the names of its
        ``definitions``); ``smtlib`` is self-contained (define-fun for its shared subterms)."""
        text = text or PathText()
        out = {"id": self.id, "action": dict(self.action),
               "condition": text.condition(self.literals), "smtlib": text.smtlib(self.literals),
               "status": self.status, "delta": self.delta, "witness": dict(self.witness),
               "returns": text.returns(self.returns)}
        if self.raises is not None:
            out["raises"] = self.raises.to_json()
        return out


@dataclass(frozen=True)
class UnknownPath:
    """A path condition that could be neither solved nor proved infeasible: its subtree is
    unexplored."""

    action: Mapping[str, Any]
    literals: tuple[T.Term, ...] = field(repr=False)
    reason: str
    path: Key = field(repr=False)
    #: values of enumerated state variables (list-valued state specs) on this subtree
    fixed_state: Mapping[str, Any] = field(default_factory=dict)
    #: read from a file: its ``condition`` text (a file has no terms of an unknown path); None
    #: when computed
    text: str | None = field(default=None, repr=False, compare=False)

    @property
    def condition(self) -> str:
        if self.text is not None:
            return self.text
        return PathText().condition(self.literals)

    def to_json(self, text: PathText | None = None) -> dict[str, Any]:
        out = {"action": dict(self.action), "condition": (text or PathText()).condition(self.literals),
               "reason": self.reason}
        if self.fixed_state:
            out["state"] = dict(self.fixed_state)
        return out


@dataclass(frozen=True)
class Stats:
    paths: int
    solver_calls: int
    seconds: float
    runs: int = 0
    numeric_searches: int = 0
    cvc5_calls: int = 0
    solver_kills: int = 0
    #: with ``Options(assume_real_arithmetic=True)`` only: branches infeasible over the reals
    #: whose float64 infeasibility is not proven, counted as infeasible (by default they are
    #: searched for a float64 witness and otherwise listed under unknown)
    rounding_unverified: int = 0
    #: witnesses whose replay the deadline (timeout) interrupted: their path and returns come
    #: from the run that found them
    unvalidated: int = 0
    #: branch-and-prune searches (large transcendental or rounded conditions, before z3) and
    #: the branches they proved infeasible (every box pruned)
    interval_searches: int = 0
    interval_refuted: int = 0
    #: how the paths were found: "symbolic" (branch after branch reached or refuted) or
    #: "enumerated" (every input of a small integer box run or placed on its path:
    #: :mod:`symseed.engine.enumeration`), and how many inputs that pass covered
    mode: str = "symbolic"
    enumerated_inputs: int = 0

    def to_json(self) -> dict[str, Any]:
        return {"paths": self.paths, "solver_calls": self.solver_calls,
                "seconds": round(self.seconds, 4), "runs": self.runs,
                "numeric_searches": self.numeric_searches, "cvc5_calls": self.cvc5_calls,
                "solver_kills": self.solver_kills, "rounding_unverified": self.rounding_unverified,
                "unvalidated": self.unvalidated, "interval_searches": self.interval_searches,
                "interval_refuted": self.interval_refuted, "mode": self.mode,
                "enumerated_inputs": self.enumerated_inputs}


#: the reprs of the arrays a document's returns hold, by dtype, shape and bytes
Reprs = dict[tuple[str, tuple[int, ...], bytes], str]


class PathText:
    """The text of many paths (conditions, SMT-LIB, returns), each part made once however many
    paths share it: a node of the term graph, an array the step returned. ``names``: shared
    subterms printed by name in conditions (a document's ``definitions``)."""

    def __init__(self, names: Mapping[int, str] | None = None) -> None:
        self._infix = T.InfixPrinter(names)
        self._smt = T.SmtWriter()
        self._reprs: Reprs = {}

    def condition(self, lits: Sequence[T.Term]) -> str:
        if not lits:
            return "true"
        return " && ".join(self.literal(l) for l in lits)

    def literal(self, t: T.Term) -> str:
        s = self._infix.text(t)
        return f"({s})" if t.op == "or" else s

    def term(self, t: T.Term) -> str:
        return self._infix.text(t)

    def smtlib(self, lits: Sequence[T.Term]) -> str:
        text = self._smt.conjunction(lits)
        return text if text is not None else T.to_smtlib(T.conjunction(list(lits)))

    def returns(self, x: Any) -> Any:
        """:func:`jsonable` of what a step returned."""
        return jsonable(x, self._reprs)


def jsonable(x: Any, reprs: Reprs | None = None) -> Any:
    """Returns as JSON: numbers and bools as themselves, tuples/lists/arrays as lists, other
    objects as their repr. ``reprs``: the repr of each array already written (by dtype, shape
    and bytes), for the arrays inside those other objects, e.g. the images of an observation
    dict, which many paths share."""
    if x is None or isinstance(x, (bool, str)):
        return x
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        return f if math.isfinite(f) else repr(f)
    if isinstance(x, np.ndarray):
        return [jsonable(e) for e in x.tolist()] if x.ndim > 0 else jsonable(x.item())
    if isinstance(x, (tuple, list)):
        return [jsonable(e, reprs) for e in x]
    return repr(x) if reprs is None else _repr(x, reprs)


def _repr(x: Any, reprs: Reprs) -> str:
    """``repr(x)``, each array's text taken from ``reprs`` when it is there (and put there)."""
    try:
        return _fast_repr(x, reprs, ())
    except _LeftToRepr:
        return repr(x)


class _LeftToRepr(Exception):
    """A container inside itself, or nested deeper than :data:`_REPR_DEPTH`: its repr is left
    to ``repr`` (which marks a cycle and recurses in C)."""


#: how deep :func:`_fast_repr` follows containers, and the longest it walks element by element
#: (a longer one is written by ``repr``, which is faster over many plain elements)
_REPR_DEPTH = 32
_REPR_ITEMS = 64


def _fast_repr(x: Any, reprs: Reprs,
               within: tuple[int, ...]) -> str:
    t = type(x)
    if t is np.ndarray and x.dtype.fields is None and x.dtype.kind in "biufc":
        key = (x.dtype.str, x.shape, x.tobytes())  # a plain numeric dtype: its str names it
        text = reprs.get(key)
        if text is None:
            text = reprs[key] = repr(x)
        return text
    if t not in (dict, list, tuple) or len(x) > _REPR_ITEMS:
        return repr(x)
    if id(x) in within or len(within) >= _REPR_DEPTH:
        raise _LeftToRepr
    w = (*within, id(x))
    if t is dict:
        return "{" + ", ".join(f"{_fast_repr(k, reprs, w)}: {_fast_repr(v, reprs, w)}"
                               for k, v in x.items()) + "}"
    items = ", ".join(_fast_repr(e, reprs, w) for e in x)
    if t is list:
        return f"[{items}]"
    return f"({items},)" if len(x) == 1 else f"({items})"
