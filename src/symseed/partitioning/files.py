"""Reading the fields of a ``symseed.partitioning/1`` document, each checked
(:class:`~symseed.errors.FileFormatError` naming the field otherwise)."""

from __future__ import annotations

from collections.abc import Mapping

from symseed.core.documents import Field
from symseed.core.smtlib import parse_smtlib, split_and
from symseed.engine.raises import Raised
from symseed.engine.spec import Var, VarType
from symseed.partitioning.paths import MODES_RUN, FrozenDict, Partition, Stats, UnknownPath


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

