"""The public API: partition a step function into its feasible paths.

    >>> import symseed
    >>> result = symseed.partition(step, state={"p": (-1.2, 2.4), "v": (-0.07, 0.07)},
    ...                            action={"a": [0, 1, 2]})
    >>> result.partitions[0].condition, result.partitions[0].witness
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.engine.deadline import Interrupter
from symseed.engine.explorer import Counters, Explorer
from symseed.engine.libimpl import patched
from symseed.engine.spec import Options, Var, VarType
from symseed.errors import EngineLimitError, UsageError
from symseed.solvers.worker import SolverProcess

SCHEMA = "symseed.partitioning/1"

VarSpec = Var | tuple | list | range


class FrozenDict(dict):
    """A dict that refuses changes (results are immutable), still picklable and JSON-able."""

    def _refuse(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("symseed results are immutable")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _refuse  # type: ignore[assignment]

    def __reduce__(self):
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
    path: tuple = field(repr=False)

    @property
    def condition(self) -> str:
        """The path condition as readable infix text (``true`` for a path without decisions)."""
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
        return {"id": self.id, "action": dict(self.action),
                "condition": _condition(self.literals, names), "smtlib": self.smtlib,
                "status": self.status, "delta": self.delta, "witness": dict(self.witness),
                "returns": jsonable(self.returns)}


@dataclass(frozen=True)
class UnknownPath:
    """A path condition that could be neither solved nor proved infeasible: its subtree is
    unexplored."""

    action: Mapping[str, Any]
    literals: tuple[T.Term, ...] = field(repr=False)
    reason: str
    path: tuple = field(repr=False)
    #: values of enumerated state variables (list-valued state specs) on this subtree
    fixed_state: Mapping[str, Any] = field(default_factory=dict)

    @property
    def condition(self) -> str:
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

    def to_json(self) -> dict[str, Any]:
        return {"paths": self.paths, "solver_calls": self.solver_calls,
                "seconds": round(self.seconds, 4), "runs": self.runs,
                "numeric_searches": self.numeric_searches, "cvc5_calls": self.cvc5_calls,
                "solver_kills": self.solver_kills, "rounding_unverified": self.rounding_unverified,
                "unvalidated": self.unvalidated, "interval_searches": self.interval_searches,
                "interval_refuted": self.interval_refuted}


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
    _globals: tuple = field(default=(), repr=False, compare=False)
    _options: Options = field(default_factory=Options, repr=False, compare=False)
    #: the random draws the step makes (inputs too; ``symseed.engine.libimpl.randomlib``),
    #: each a variable over its support; witnesses give the values of their path's draws
    draws: tuple[Var, ...] = ()

    @property
    def complete(self) -> bool:
        """Every path is among the partitions: nothing truncated, nothing unknown."""
        return not self.truncated and not self.unknown

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.state)

    def to_json(self) -> dict[str, Any]:
        """The ``symseed.partitioning/1`` document. Conditions that share long subterms (deep
        loop paths, integrators) print each such subterm once, under a name defined in
        ``definitions`` (``{"e1": "<infix>", ...}``, each using only earlier names; absent when
        no name is needed), so that the text stays linear in the size of the term graph."""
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

    def classifier(self) -> PathClassifier:
        """A callable that tells which partition a concrete (state, action) falls in."""
        if self._call is None:
            raise UsageError("this Partitioning was loaded from JSON: it cannot run the step function")
        return PathClassifier(self)


class PathClassifier:
    """Runs the step function concolically on concrete inputs and looks the path up.

    ``classify(point)`` returns the partition, ``"unknown"`` (below an unknown path condition),
    or ``None``: a path that the partitioning missed.
    """

    def __init__(self, result: Partitioning) -> None:
        self.result = result
        self._enum_state = [v.name for v in result.state if not v.symbolic]
        self._by_key = {(_action_key({**p.action, **{k: p.witness[k] for k in self._enum_state}}), p.path): p
                        for p in result.partitions}
        self._unknown = [(_action_key({**u.action, **u.fixed_state}), u.path) for u in result.unknown]
        self._explorers: dict[tuple, Explorer] = {}
        self._solver = None

    def _explorer(self, action: Mapping[str, Any]) -> Explorer:
        k = _action_key(action)
        ex = self._explorers.get(k)
        if ex is None:
            r = self.result
            ex = Explorer(r._call, r.state, r.action, dict(action), r._options, None,  # type: ignore[arg-type]
                          Counters(), None)
            self._explorers[k] = ex
        return ex

    def path(self, point: Mapping[str, Any], action: Mapping[str, Any]) -> tuple:
        with patched(list(self.result._globals)):
            run, _out, _cut = self._explorer(action).run(dict(point))
        return run.key

    def classify(self, point: Mapping[str, Any], action: Mapping[str, Any] | None = None):
        action = dict(action or {})
        fixed = {v.name: action[v.name] for v in self.result.action if not v.symbolic}
        fixed.update({k: point[k] for k in self._enum_state})
        point = dict(point)
        for v in self.result.action + self.result.draws:  # these may come with either argument
            if v.symbolic and v.name in action:
                point[v.name] = action[v.name]
        key = self.path(point, fixed)
        ak = _action_key(fixed)
        p = self._by_key.get((ak, key))
        if p is not None:
            return p
        for uk, upath in self._unknown:
            if uk == ak and key[: len(upath)] == upath:
                return "unknown"
        return None


def _action_key(action: Mapping[str, Any]) -> tuple:
    return tuple(sorted((k, _plain(v)) for k, v in action.items()))


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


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
    from symseed.targets import check_arity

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
    ``symseed partition --env ENV_ID`` computes them.

    ``state_attr``: the attributes of ``env.unwrapped`` that hold the true state (a name, a
    comma-separated text or a list; default ``env.unwrapped.state``), as ``--state-attr``.
    ``state``/``action``: bounds that override or complete the environment's own (a mapping, as
    in :func:`partition`, e.g. ``{"pos[0]": range(0, 5)}``). Random draws of the step are inputs
    (:attr:`Partitioning.draws`).
    """
    from symseed.targets import env_target

    if options is None:
        options = Options(**option_overrides)
    elif option_overrides:
        raise UsageError("pass either options= or individual option keywords, not both")
    attrs = None
    if state_attr is not None:
        attrs = state_attr.split(",") if isinstance(state_attr, str) else list(state_attr)
    target = env_target(env_id, as_vars(state, "state"), as_vars(action, "action"),
                        dict(env_kwargs or {}), state_attrs=attrs)
    result = run_analysis(target.call, target.state, target.action, options, target.label,
                          target.module_globals, on_progress)
    if target.verify is not None:
        target.verify()
    return result


def run_analysis(call: Callable[[list[Any]], Any], svars: tuple[Var, ...], avars: tuple[Var, ...],
                 options: Options, label: str, module_globals: list[dict],
                 on_progress: Callable[[int, float], None] | None = None) -> Partitioning:
    t0 = time.monotonic()
    deadline = t0 + options.timeout if options.timeout is not None else None
    counters = Counters()
    enumerated = [v for v in svars + avars if not v.symbolic]  # explored once per value
    action_names = {v.name for v in avars}
    combos = list(itertools.product(*(v.values or () for v in enumerated)))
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
                              on_path, budget, interrupter)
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
                                                returns, leaf.key))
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
    stats = Stats(paths=len(partitions), solver_calls=counters.solver_calls + counters.cvc5_calls,
                  seconds=time.monotonic() - t0, runs=counters.runs,
                  numeric_searches=counters.numeric_searches, cvc5_calls=counters.cvc5_calls,
                  solver_kills=kills, rounding_unverified=counters.rounding_unverified,
                  unvalidated=counters.unvalidated, interval_searches=counters.interval_searches,
                  interval_refuted=counters.interval_refuted)
    draws: dict[str, Var] = {}
    for ex in explorers:
        for name, v in ex.draw_vars.items():
            draws.setdefault(name, v)
    return Partitioning(label, svars, avars, tuple(partitions), tuple(unknown),
                        counters.infeasible, truncated, stats, call, tuple(module_globals), options,
                        tuple(draws[n] for n in sorted(draws, key=_draw_order)))


def _draw_order(name: str) -> tuple:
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
