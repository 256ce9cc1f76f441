"""The public API: partition a step function into its feasible paths.

    >>> import symseed
    >>> result = symseed.partition(step, state={"p": (-1.2, 2.4), "v": (-0.07, 0.07)},
    ...                            action={"a": [0, 1, 2]})
    >>> result.partitions[0].condition, result.partitions[0].witness
"""

from __future__ import annotations

import copy
import itertools
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import (
    Any,
    Literal,
    SupportsIndex,
)

import numpy as np

from symseed.core import terms as T
from symseed.core.documents import Field, document, read_json_file
from symseed.core.smtlib import parse_smtlib, split_and
from symseed.engine.concolic import Key, PathRunner, ValuesKey, values_key
from symseed.engine.deadline import Interrupter
from symseed.engine.enumeration import enumerates
from symseed.engine.explorer import Counters, Explorer
from symseed.engine.libimpl import patched
from symseed.engine.raises import Raised
from symseed.engine.spec import Options, Var, VarType
from symseed.errors import EngineLimitError, UsageError
from symseed.solvers.worker import SolverProcess
from symseed.targets import Target, TargetRef, check_arity, env_target, load_target

SCHEMA = "symseed.partitioning/1"
#: the values of ``stats.mode``: how the paths were found
MODES_RUN = ("symbolic", "enumerated")
#: how to get a good partitioning file, at the end of every reading error
REWRITE_HINT = "write it again with `symseed partition ... --json FILE`"

#: a variable in a mapping given to :func:`as_vars`: a Var, ``(lo, hi)`` real, a list of values
#: (enumerated), ``range(a, b)`` integer
VarSpec = Var | tuple[float, float] | list[float] | list[int] | range


class FrozenDict(dict[str, Any]):
    """A dict that refuses changes (results are immutable), still picklable and JSON-able."""

    def _refuse(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("symseed results are immutable")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _refuse  # type: ignore[assignment]

    def __reduce__(self) -> tuple[type[FrozenDict], tuple[dict[str, Any]]]:
        return (FrozenDict, (dict(self),))

    def __hash__(self) -> int:  # type: ignore[override]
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
        if not self.literals:
            return "true"
        return " && ".join(_infix_lit(l) for l in self.literals)

    @property
    def smtlib(self) -> str:
        return T.to_smtlib(T.conjunction(list(self.literals)))

    def state(self, names: Sequence[str]) -> tuple[Any, ...]:
        return tuple(self.witness[n] for n in names)

    def to_json(self, names: dict[int, str] | None = None) -> dict[str, Any]:
        """``names``: shared subterms printed by name in ``condition`` (the document's
        ``definitions``); ``smtlib`` is self-contained (define-fun for its shared subterms)."""
        out = {"id": self.id, "action": dict(self.action),
               "condition": _condition(self.literals, names), "smtlib": self.smtlib,
               "status": self.status, "delta": self.delta, "witness": dict(self.witness),
               "returns": jsonable(self.returns)}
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
        return " && ".join(_infix_lit(l) for l in self.literals) if self.literals else "true"

    def to_json(self, names: dict[int, str] | None = None) -> dict[str, Any]:
        out = {"action": dict(self.action), "condition": _condition(self.literals, names),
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


@dataclass(frozen=True)
class Partitioning:
    """The result of :func:`partition`: immutable."""

    target: str
    state: tuple[Var, ...]
    action: tuple[Var, ...]
    partitions: tuple[Partition, ...]
    unknown: tuple[UnknownPath, ...]
    infeasible: int
    truncated: bool
    stats: Stats
    _call: Callable[[list[Any]], Any] | None = field(default=None, repr=False, compare=False)
    _globals: tuple[dict[str, Any], ...] = field(default=(), repr=False, compare=False)
    _options: Options = field(default_factory=Options, repr=False, compare=False)
    #: the random draws the step makes (inputs too; ``symseed.engine.libimpl.randomlib``),
    #: each a variable over its support; witnesses give the values of their path's draws
    draws: tuple[Var, ...] = ()
    #: read from a file (:meth:`from_json`): the document, which :meth:`to_json` gives back as
    #: it was (conditions are text there, and an unknown path has no terms in a file)
    _source: Mapping[str, Any] | None = field(default=None, repr=False, compare=False)

    @property
    def complete(self) -> bool:
        """Every path is among the partitions: nothing truncated, nothing unknown."""
        return not self.truncated and not self.unknown

    @property
    def raising(self) -> tuple[Partition, ...]:
        """The partitions whose path ends in a raise of the step function."""
        return tuple(p for p in self.partitions if p.raises is not None)

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.state)

    def __reduce_ex__(self, protocol: SupportsIndex) -> str | tuple[object, ...]:
        """One read from a file travels as its document (terms are never pickled)."""
        if self._source is None:
            return super().__reduce_ex__(protocol)
        return (Partitioning.from_json, (dict(self._source),))

    @property
    def target_ref(self) -> TargetRef:
        """What :attr:`target` names (an environment, a function, or text)."""
        return TargetRef.parse(self.target)

    @property
    def runnable(self) -> bool:
        """Whether this partitioning can run its step function (computed, not read)."""
        return self._call is not None

    @classmethod
    def from_json(cls, data: object, source: str = "the partitioning") -> Partitioning:
        """The partitioning of a ``symseed.partitioning/1`` document, every field checked
        (:class:`~symseed.errors.FileFormatError` naming ``source`` and the field otherwise).
        It cannot run its step function; :meth:`classifier` can load its target again."""
        return read_partitioning(document(data, source, SCHEMA, REWRITE_HINT))

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> Partitioning:
        """The partitioning in the file ``path`` (:meth:`from_json`)."""
        return cls.from_json(read_json_file(path), repr(os.fspath(path)))

    def to_json(self) -> dict[str, Any]:
        """The ``symseed.partitioning/1`` document. Conditions that share long subterms (deep
        loop paths, integrators) print each such subterm once, under a name defined in
        ``definitions`` (``{"e1": "<infix>", ...}``, each using only earlier names; absent when
        no name is needed), so that the text stays linear in the size of the term graph."""
        if self._source is not None:
            return copy.deepcopy(dict(self._source))
        names, definitions = self._definitions()
        out: dict[str, Any] = {
            "schema": SCHEMA,
            "target": self.target,
            "state": [v.to_json() for v in self.state],
            "action": [v.to_json() for v in self.action],
        }
        if self.draws:
            out["draws"] = [v.to_json() for v in self.draws]
        if definitions:
            out["definitions"] = definitions
        out.update({
            "partitions": [p.to_json(names) for p in self.partitions],
            "unknown": [u.to_json(names) for u in self.unknown],
            "infeasible": self.infeasible,
            "truncated": self.truncated,
            "stats": self.stats.to_json(),
        })
        return out

    def _definitions(self) -> tuple[dict[int, str], dict[str, str]]:
        roots = [l for p in self.partitions for l in p.literals]
        roots += [l for u in self.unknown for l in u.literals]
        shared = T.linear_names(roots)
        if not shared:
            return {}, {}
        taken = {v.name for v in self.state + self.action}
        prefix = "e"
        while any(n.startswith(prefix) and n[len(prefix):].isdigit() for n in taken):
            prefix = "_" + prefix
        names: dict[int, str] = {}
        definitions: dict[str, str] = {}
        for i, t in enumerate(shared):
            text = T.to_infix(t, names)
            names[t.id] = f"{prefix}{i + 1}"
            definitions[names[t.id]] = text
        return names, definitions

    def classifier(self, *, load_target: bool = False) -> PathClassifier:
        """A callable that tells which partition a concrete (state, action) falls in.

        A partitioning read from a file cannot run its step function: with ``load_target``
        its target (an ``--env`` id or ``module:function``) is loaded again and every witness
        replayed for its partition's path."""
        if self._call is not None:
            return PathClassifier.of_result(self)
        if not load_target:
            raise UsageError("this Partitioning was loaded from JSON: it cannot run the step "
                             "function (classifier(load_target=True) loads its target again)")
        return PathClassifier.by_replay(self)


Outcome = Partition | Literal["unknown"] | None


class PathClassifier:
    """Runs the step function concolically on concrete inputs and looks the path up.

    ``classify(point, action)`` returns the partition, ``"unknown"`` (below an unknown path
    condition), or ``None``: a path that the partitioning missed. ``point`` and ``action``
    together give every variable (enumerated ones, symbolic actions and random draws may come
    with either).
    """

    def __init__(self, result: Partitioning, runner: PathRunner,
                 paths: Mapping[tuple[ValuesKey, Key, bool], Partition],
                 unknown: Sequence[tuple[ValuesKey, Key]] = ()) -> None:
        self.result = result
        self.runner = runner
        self._paths = dict(paths)
        self._unknown = list(unknown)

    @classmethod
    def of_result(cls, result: Partitioning) -> PathClassifier:
        """From a computed partitioning: its step function and its partitions' paths."""
        assert result._call is not None
        runner = PathRunner(result._call, result.state, result.action, result._globals,
                            result._options)
        paths = {(values_key(runner.fixed_of({**p.witness, **p.action})), p.path, False): p
                 for p in result.partitions}
        unknown = [(values_key({**u.action, **u.fixed_state}), u.path) for u in result.unknown]
        return cls(result, runner, paths, unknown)

    @classmethod
    def by_replay(cls, result: Partitioning) -> PathClassifier:
        """From a partitioning read from a file: its target loaded again, the path of each
        partition that of its witness (every witness follows its path). Paths under an unknown
        condition are not in a file: they classify as None."""
        ref = result.target_ref
        if ref.kind == "text":
            raise UsageError(f"cannot replay the partitioning of target {result.target!r}: it "
                             "names no --env ID or module:function")
        target = load_target(ref)
        runner = PathRunner(target.call, result.state, result.action, target.module_globals)
        paths: dict[tuple[ValuesKey, Key, bool], Partition] = {}
        for p in result.partitions:
            inputs = {**p.witness, **p.action}
            run, _out, cut = runner.run(inputs)
            k = (values_key(runner.fixed_of(inputs)), run.key, cut is not None)
            if k in paths:
                raise UsageError(f"partitions {paths[k].id} and {p.id} of {result.target!r} "
                                 "replay to the same path: the partitioning is not of this code")
            if (run.raised is None) != (p.raises is None):
                ended = "returns" if run.raised is None else f"raises {run.raised.site}"
                raise UsageError(f"partition {p.id} of {result.target!r} {_ending(p)}, but its "
                                 f"witness replayed {ended}: the partitioning is not of this code")
            paths[k] = p
        return cls(result, runner, paths)

    @property
    def runs(self) -> int:
        return self.runner.runs

    def _inputs(self, point: Mapping[str, Any], action: Mapping[str, Any] | None) -> dict[str, Any]:
        inputs = {**point, **(action or {})}
        missing = [n for n in self.runner.enumerated if n not in inputs]
        if missing:
            raise UsageError(f"no value for the enumerated variable {missing[0]!r}: give it in "
                             "the point (state) or the action")
        return inputs

    def path(self, point: Mapping[str, Any], action: Mapping[str, Any] | None = None) -> Key:
        """The decision outcomes of the run on ``point`` with ``action``."""
        return self.runner.path(self._inputs(point, action))[0]

    def classify(self, point: Mapping[str, Any], action: Mapping[str, Any] | None = None) -> Outcome:
        inputs = self._inputs(point, action)
        key, cut = self.runner.path(inputs)
        fixed = values_key(self.runner.fixed_of(inputs))
        p = self._paths.get((fixed, key, cut))
        if p is not None:
            return p
        for ukey, upath in self._unknown:
            if ukey == fixed and key[: len(upath)] == upath:
                return "unknown"
        return None

    def partition_id(self, point: Mapping[str, Any], action: Mapping[str, Any] | None = None) -> int | None:
        """The id of the partition ``point`` with ``action`` takes; None for an unknown or
        missed path."""
        p = self.classify(point, action)
        return p.id if isinstance(p, Partition) else None


def _ending(p: Partition) -> str:
    return "returns" if p.raises is None else f"raises {p.raises.site}"


def _condition(lits: Sequence[T.Term], names: dict[int, str] | None) -> str:
    if not lits:
        return "true"
    return " && ".join(_infix_lit(l, names) for l in lits)


def _infix_lit(t: T.Term, names: dict[int, str] | None = None) -> str:
    s = T.to_infix(t, names)
    return f"({s})" if t.op == "or" else s


def jsonable(x: Any) -> Any:
    """Returns as JSON: numbers and bools as themselves, tuples/lists/arrays as lists, other
    objects as their repr."""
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
        return [jsonable(e) for e in x]
    return repr(x)


# --------------------------------------------------------------------------- reading files


def read_partitioning(root: Field) -> Partitioning:
    """The partitioning of the ``symseed.partitioning/1`` document at ``root`` (the top of a
    file, or a seed file's ``partitioning``), every field checked."""
    if root["schema"].value != SCHEMA:
        root["schema"].fail(f"must be {SCHEMA!r}", f"not a {SCHEMA} document")
    target = root["target"].string()
    root["target"].parsed(lambda _: TargetRef.parse(target))
    state, action = read_vars(root["state"]), read_vars(root["action"])
    draws_field = root.get("draws")
    draws = read_vars(draws_field) if draws_field is not None else ()
    _check_unique_names(root, state + action + draws)
    definitions = root.get("definitions")
    if definitions is not None:
        for _name, text in definitions.members():
            text.string()
    sorts = {v.name: v.type for v in state + action + draws}
    partitions: list[Partition] = []
    ids: dict[int, int] = {}
    for f in root["partitions"].elements():
        p = read_partition(f, state, action, sorts)
        if p.id in ids:
            f["id"].fail(f"repeats the id of partitions[{ids[p.id]}]")
        ids[p.id] = len(partitions)
        partitions.append(p)
    unknown = tuple(read_unknown(f) for f in root["unknown"].elements())
    return Partitioning(target, state, action, tuple(partitions), unknown,
                        root["infeasible"].integer(minimum=0), root["truncated"].boolean(),
                        read_stats(root["stats"]), draws=draws,
                        _source=copy.deepcopy(root.mapping()))


def domain_problem(v: Var, x: int | float) -> str | None:
    """Why ``x`` is not a value of variable ``v`` (outside its bounds, not among its values,
    not a whole number for an integer variable); None when it is one."""
    if v.values is not None:
        if x not in v.values:
            return f"must be one of the values {list(v.values)} of variable {v.name!r}"
        return None
    b = v.bounds
    if not b.low <= x <= b.high:
        return f"must lie in the bounds [{b.low}, {b.high}] of variable {v.name!r}"
    if v.type == "int" and x != int(x):
        return f"must be a whole number, as variable {v.name!r} is an integer variable"
    return None


def read_vars(f: Field) -> tuple[Var, ...]:
    return tuple(read_var(e) for e in f.elements())


def read_var(f: Field) -> Var:
    """``{"name", "type", "low", "high"}`` (symbolic) or ``{"name", "type", "values"}``."""
    name = f["name"].string()
    kind: VarType = "int" if f["type"].choice(("real", "int")) == "int" else "real"
    values = f.get("values")
    if values is not None:
        items = [e.number() for e in values.elements()]
        for i, x in enumerate(items):
            if x in items[:i]:
                values.fail(f"lists the value {x!r} twice")
        return f.parsed(lambda _: Var(name, kind, values=tuple(items)))
    low, high = f["low"].number(), f["high"].number()
    return f.parsed(lambda _: Var(name, kind, low, high))


def _check_unique_names(root: Field, vs: tuple[Var, ...]) -> None:
    seen: set[str] = set()
    for v in vs:
        if v.name in seen:
            root.fail(f"names the variable {v.name!r} twice (state, action and draws)")
        seen.add(v.name)


def read_partition(f: Field, state: tuple[Var, ...], action: tuple[Var, ...],
                   sorts: Mapping[str, str]) -> Partition:
    pid = f["id"].integer(minimum=0)
    act = f["action"].numbers()
    enumerated = {v.name: v for v in action if not v.symbolic}
    for name in act:
        if name not in enumerated:
            f["action"].fail(f"names {name!r}, which is not an enumerated action variable",
                             f"its enumerated action variables: "
                             f"{', '.join(enumerated) or 'none'}")
    for v in enumerated.values():
        if v.name not in act:
            f["action"].fail(f"has no value for the enumerated action variable {v.name!r}")
        problem = domain_problem(v, act[v.name])
        if problem is not None:
            f["action"][v.name].fail(problem)
    witness = f["witness"].numbers()
    for v in state + tuple(a for a in action if a.symbolic):
        if v.name not in witness:
            f["witness"].fail(f"has no value for the variable {v.name!r}")
        problem = domain_problem(v, witness[v.name])
        if problem is not None:
            f["witness"][v.name].fail(problem, "a witness is a state inside the bounds")
    smtlib = f["smtlib"].string()
    literals = f["smtlib"].parsed(lambda _: tuple(split_and(parse_smtlib(smtlib, sorts))))
    status = f["status"].choice(("sat", "delta-sat"))
    delta = f["delta"].number(minimum=0)
    if (status == "sat") != (delta == 0):
        f["delta"].fail(f"must be 0 exactly when the status is 'sat' (status {status!r})")
    raises_field = f.get("raises")
    raises = read_raised(raises_field) if raises_field is not None else None
    if raises is not None and f["returns"].value is not None:
        f["returns"].fail("must be null on a raising path (its partition has 'raises')")
    return Partition(pid, FrozenDict(act), literals, status, float(delta), FrozenDict(witness),
                     f["returns"].value, (), f["condition"].string(), raises)


def read_raised(f: Field) -> Raised:
    """``{"type", "message", "file", "line"}``: what a raising path raises, and where."""
    kind = f["type"].string()
    if not kind:
        f["type"].fail("must name the exception's type")
    return Raised(kind, f["message"].string(), f["file"].string(), f["line"].integer(minimum=1))


def read_unknown(f: Field) -> UnknownPath:
    act, fixed = f.get("action"), f.get("state")
    return UnknownPath(FrozenDict(act.numbers() if act is not None else {}), (),
                       f["reason"].string(), (),
                       FrozenDict(fixed.numbers() if fixed is not None else {}),
                       f["condition"].string())


_STATS = ("paths", "solver_calls", "runs", "numeric_searches", "cvc5_calls", "solver_kills",
          "rounding_unverified", "unvalidated", "interval_searches", "interval_refuted",
          "enumerated_inputs")


def read_stats(f: Field) -> Stats:
    """The counters (informative: one that is absent, as in hand-made files, reads as 0)."""
    counts = {k: c.integer(minimum=0) for k in _STATS if (c := f.get(k)) is not None}
    seconds = f.get("seconds")
    counts.setdefault("paths", 0)
    counts.setdefault("solver_calls", 0)
    mode = f.get("mode")
    return Stats(seconds=float(seconds.number(minimum=0)) if seconds is not None else 0.0,
                 mode=mode.choice(MODES_RUN) if mode is not None else "symbolic", **counts)


# --------------------------------------------------------------------------- spec parsing


def as_vars(spec: None | Sequence[Var] | Mapping[str, VarSpec], role: str) -> tuple[Var, ...]:
    """Variables from Var objects or a mapping: ``(lo, hi)`` real, ``range(a, b)`` integer,
    a list of values enumerated."""
    if spec is None:
        return ()
    if isinstance(spec, Mapping):
        out = []
        for name, s in spec.items():
            if isinstance(s, Var):
                out.append(s)
            elif isinstance(s, range):
                if s.step != 1 or len(s) == 0:
                    raise UsageError(f"An integer {role} variable needs a non-empty range with step 1, "
                                     f"got {s!r} for {name!r}")
                out.append(Var(name, "int", s.start, s.stop - 1))
            elif isinstance(s, list):
                kind: VarType = "int" if all(isinstance(x, (int, np.integer)) for x in s) else "real"
                out.append(Var(name, kind, values=tuple(s)))
            elif isinstance(s, tuple) and len(s) == 2:
                out.append(Var(name, "real", float(s[0]), float(s[1])))
            else:
                raise UsageError(
                    f"A {role} variable is (low, high), range(a, b) or a list of values, got {s!r} for {name!r}")
        return tuple(out)
    return tuple(spec)


# --------------------------------------------------------------------------- the analysis


def partition(step: Callable[..., Any], state: Any = None, action: Any = None, *,
              options: Options | None = None, label: str | None = None,
              on_progress: Callable[[int, float], None] | None = None,
              **option_overrides: Any) -> Partitioning:
    """Every feasible path of ``step(*state, *action)`` over the given bounds.

    ``state`` and ``action`` name the positional parameters in order (see :func:`as_vars`).
    Options (``max_paths``, ``timeout``, ...) as in :class:`symseed.engine.spec.Options`.
    """
    svars, avars = as_vars(state, "state"), as_vars(action, "action")
    if not svars and not avars:
        raise UsageError("partition needs at least one state or action variable")
    _check_names(svars + avars)
    if options is None:
        options = Options(**option_overrides)
    elif option_overrides:
        raise UsageError("pass either options= or individual option keywords, not both")
    check_arity(step, len(svars) + len(avars), _label_of(step))
    call = lambda args: step(*args)  # noqa: E731
    return run_analysis(call, svars, avars, options, label or _label_of(step),
                        [getattr(step, "__globals__", {})], on_progress)


def partition_env(env_id: str, *, state_attr: None | str | Sequence[str] = None,
                  state: Any = None, action: Any = None,
                  env_kwargs: Mapping[str, Any] | None = None,
                  options: Options | None = None,
                  on_progress: Callable[[int, float], None] | None = None,
                  **option_overrides: Any) -> Partitioning:
    """Every feasible path of an unmodified Gymnasium environment's ``step``, as
    ``symseed partition --env ENV_ID`` computes them (it calls this).

    ``state_attr``: the attributes of ``env.unwrapped`` that hold the true state (a name, a
    comma-separated text or a list; default ``env.unwrapped.state``), as ``--state-attr``.
    ``state``/``action``: bounds that override or complete the environment's own (a mapping, as
    in :func:`partition`, e.g. ``{"pos[0]": range(0, 5)}``). Random draws of the step are inputs
    (:attr:`Partitioning.draws`).
    """
    if options is None:
        options = Options(**option_overrides)
    elif option_overrides:
        raise UsageError("pass either options= or individual option keywords, not both")
    attrs = None
    if state_attr is not None:
        attrs = state_attr.split(",") if isinstance(state_attr, str) else list(state_attr)
    target = env_target(env_id, as_vars(state, "state"), as_vars(action, "action"),
                        dict(env_kwargs or {}), state_attrs=attrs)
    return partition_target(target, options, on_progress)


def partition_target(target: Target, options: Options,
                     on_progress: Callable[[int, float], None] | None = None) -> Partitioning:
    """Every feasible path of a loaded target (:mod:`symseed.targets`); then the target checks
    that the runs left what they share unchanged (an environment's tables)."""
    result = run_analysis(target.call, target.state, target.action, options, target.label,
                          target.module_globals, on_progress)
    if target.verify is not None:
        target.verify()
    return result


def run_analysis(call: Callable[[list[Any]], Any], svars: tuple[Var, ...], avars: tuple[Var, ...],
                 options: Options, label: str, module_globals: list[dict[str, Any]],
                 on_progress: Callable[[int, float], None] | None = None) -> Partitioning:
    t0 = time.monotonic()
    deadline = t0 + options.timeout if options.timeout is not None else None
    counters = Counters()
    enumerated = [v for v in svars + avars if not v.symbolic]  # explored once per value
    action_names = {v.name for v in avars}
    combos = list(itertools.product(*(v.values or () for v in enumerated)))
    enumerate_box = enumerates(options, svars + avars, len(combos))
    partitions: list[Partition] = []
    unknown: list[UnknownPath] = []
    truncated = False
    found = [0]

    def on_path() -> None:
        found[0] += 1
        if on_progress is not None:
            on_progress(found[0], time.monotonic() - t0)

    def budget() -> bool:
        return options.max_paths is None or found[0] < options.max_paths

    solver = SolverProcess(deadline=deadline)
    interrupter = Interrupter(deadline)
    try:
        with patched(module_globals):
            explorers: list[Explorer] = []
            for combo in combos:
                fixed = {v.name: val for v, val in zip(enumerated, combo)}
                ex = Explorer(call, svars, avars, fixed, options, solver, counters, deadline,
                              on_path, budget, interrupter, enumerate_box)
                if not budget() or (deadline is not None and time.monotonic() > deadline):
                    truncated = True
                    break
                if deadline is not None:  # an equal share of what is left, then the rest
                    ex.pause_at = time.monotonic() + (deadline - time.monotonic()) / (len(combos) - len(explorers))
                ex.explore()
                explorers.append(ex)
                if not ex.truncated:
                    solver.forget(ex.stream)
            for ex in explorers:  # those their share cut short go on in turn, to the deadline
                if ex.truncated and deadline is not None and budget() and time.monotonic() < deadline:
                    ex.pause_at = None
                    ex.explore()
                    solver.forget(ex.stream)
            truncated |= any(ex.truncated for ex in explorers)
            for ex in explorers:
                ex.settle_deferred()
            for ex in explorers:
                leaves = sorted(ex.leaves.values(), key=lambda l: l.key)
                for leaf in leaves:
                    if leaf.checked is not None:  # validated when found
                        status, delta, returns = leaf.checked
                    else:
                        status, delta, returns = "sat", 0.0, leaf.returns
                    partitions.append(Partition(len(partitions), _actions_of(ex.fixed_action, action_names),
                                                leaf.literals, status, delta,
                                                _witness(svars, avars, ex.fixed_action, leaf.witness),
                                                returns, leaf.key, raises=leaf.raised))
                for u in ex.unknown:
                    unknown.append(UnknownPath(
                        _actions_of(ex.fixed_action, action_names), u.literals, u.reason, u.key,
                        FrozenDict({k: v for k, v in ex.fixed_action.items() if k not in action_names})))
    except RecursionError as e:  # outside a run of the step: always the engine's own limit
        import traceback

        raise EngineLimitError(
            "symseed's engine hit Python's recursion limit on this step function's terms "
            f"(a deeply nested condition?): {e}",
            "".join(traceback.format_exception(type(e), e, e.__traceback__))) from None
    finally:
        interrupter.close()
        kills = solver.kills
        solver.close()
    covered = sum(ex.enumerated_inputs for ex in explorers)
    stats = Stats(paths=len(partitions), solver_calls=counters.solver_calls + counters.cvc5_calls,
                  seconds=time.monotonic() - t0, runs=counters.runs,
                  numeric_searches=counters.numeric_searches, cvc5_calls=counters.cvc5_calls,
                  solver_kills=kills, rounding_unverified=counters.rounding_unverified,
                  unvalidated=counters.unvalidated, interval_searches=counters.interval_searches,
                  interval_refuted=counters.interval_refuted,
                  mode="enumerated" if covered else "symbolic", enumerated_inputs=covered)
    draws: dict[str, Var] = {}
    for ex in explorers:
        for name, v in ex.draw_vars.items():
            draws.setdefault(name, v)
    return Partitioning(label, svars, avars, tuple(partitions), tuple(unknown),
                        counters.infeasible, truncated, stats, call, tuple(module_globals), options,
                        tuple(draws[n] for n in sorted(draws, key=_draw_order)))


def _draw_order(name: str) -> tuple[int, str]:
    """Draws by their order on a run (``draw3_...`` after ``draw2_...``), then by name."""
    head = name.split("_", 1)[0][4:]
    return (int(head) if head.isdigit() else 0, name)


def _actions_of(fixed: Mapping[str, Any], action_names: set[str]) -> FrozenDict:
    return FrozenDict({k: v for k, v in fixed.items() if k in action_names})


def _witness(svars: tuple[Var, ...], avars: tuple[Var, ...], fixed: Mapping[str, Any],
             solved: Mapping[str, Any]) -> FrozenDict:
    """The state (enumerated values included) and the symbolic action values, in order."""
    out = {}
    for v in svars:
        out[v.name] = fixed[v.name] if not v.symbolic else solved[v.name]
    for v in avars:
        if v.symbolic:
            out[v.name] = solved[v.name]
    names = {v.name for v in svars + avars}
    for k, x in solved.items():  # the path's random draws, in the order they were made
        if k not in names:
            out[k] = x
    return FrozenDict(out)


def _check_names(vs: tuple[Var, ...]) -> None:
    seen: set[str] = set()
    for v in vs:
        if v.name in seen:
            raise UsageError(f"Variable names must be unique, got {v.name!r} twice")
        seen.add(v.name)
        values = v.values or ()
        for i, x in enumerate(values):  # 1 and 1.0 too: one exploration per value
            if x in values[:i]:
                raise UsageError(f"The enumerated variable {v.name!r} lists the value {x!r} "
                                 "twice: give each value once")


def _label_of(step: Callable[..., Any]) -> str:
    mod = getattr(step, "__module__", None) or "?"
    return f"{mod}:{getattr(step, '__qualname__', repr(step))}"
