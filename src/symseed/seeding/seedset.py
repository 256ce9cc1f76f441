"""Seeds and seed sets: the states episodes start from, as plain data and as ``symseed.seeds/1``.

    {"schema": "symseed.seeds/1", "partitioning": {...symseed.partitioning/1...},
     "seeds": [{"partition": 0, "state": {"p": -1.05, "v": 0.07}, "origin": "witness"}, ...],
     "env_id": "symseed/SafariCar-v0" | null,
     "sampler": {"method": "noise", "k": 20, "noise": 0.05, "seed": 0, ...counts...}}

``env_id`` and ``sampler`` are additions (readers ignore what they do not know). A seed of a
partition with a continuous (symbolic) action also records the action value it replays with
(``"action": {"u": 0.3}``); the state alone is what an episode starts from.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from symseed.core.documents import Field, document, read_json_file
from symseed.engine.spec import Var
from symseed.errors import UsageError
from symseed.io import atomic_write
from symseed.partitioning import Partition, Partitioning, domain_problem, read_partitioning
from symseed.seeding.goals import MAX_BACKWARD_HORIZON, MAX_HORIZON, parse_goal

SCHEMA = "symseed.seeds/1"
#: how to get a good seed file, at the end of every reading error
REWRITE_HINT = "write it again with `symseed seeds ... --json FILE` or SeedSet.save"
ORIGINS = ("witness", "noise", "walk", "solved", "backward")
Origin = Literal["witness", "noise", "walk", "solved", "backward"]


@dataclass(frozen=True)
class Seed:
    """One start state of partition ``partition``; ``origin`` says how it was found."""

    partition: int
    state: Mapping[str, float | int]
    origin: Origin
    #: values of continuous action variables the state replays its partition with (if any)
    action: Mapping[str, float | int] | None = None
    #: True for a witness whose partition is ``delta-sat`` (the float program takes the path,
    #: the real-valued condition misses by delta)
    delta_sat: bool = False
    #: a k-step seed (:mod:`symseed.seeding.horizon`): ``plan`` (``k`` action assignments)
    #: reaches the goal from ``state`` at step ``k`` and not before, following the partitions
    #: ``path`` (``path[0]`` is ``partition``); None on other seeds
    k: int | None = None
    plan: tuple[Mapping[str, float | int], ...] | None = None
    path: tuple[int, ...] | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"partition": self.partition, "state": dict(self.state),
                               "origin": self.origin}
        if self.action:
            out["action"] = dict(self.action)
        if self.delta_sat:
            out["delta_sat"] = True
        if self.k is not None:
            out["k"] = self.k
            out["plan"] = [dict(a) for a in self.plan or ()]
            out["path"] = list(self.path or ())
        return out

    @classmethod
    def from_json(cls, d: object, source: str = "a seed") -> Seed:
        return read_seed(Field(d, source, "", REWRITE_HINT))


def read_seed(f: Field) -> Seed:
    """``{"partition", "state", "origin"}``, optionally ``action`` and ``delta_sat``, and
    ``k``, ``plan``, ``path`` together (a k-step seed)."""
    pid = f["partition"].integer(minimum=0)
    state = f["state"].numbers()
    origin = _ORIGIN[f["origin"].choice(ORIGINS)]
    action = f.get("action")
    delta = f.get("delta_sat")
    k, plan, path = read_plan(f, pid)
    if origin in ("solved", "backward") and k is None:
        f["origin"].fail(f"is {origin!r} only on a k-step seed (one with k, plan and path)")
    return Seed(pid, state, origin, (action.numbers() or None) if action is not None else None,
                delta.boolean() if delta is not None else False, k, plan, path)


def read_plan(f: Field, pid: int) -> tuple[int | None, tuple[dict[str, float | int], ...] | None,
                                           tuple[int, ...] | None]:
    """A k-step seed's ``k`` (1 .. MAX_BACKWARD_HORIZON; the seed set's horizon bounds it
    further, :func:`check_horizon_report`), ``plan`` (k action assignments) and ``path``
    (k partition ids, the first the seed's ``partition``): all three or none."""
    given = [name for name in ("k", "plan", "path") if f.get(name) is not None]
    if not given:
        return None, None, None
    if len(given) < 3:
        missing = next(n for n in ("k", "plan", "path") if n not in given)
        f.fail(f"has {', '.join(given)} but no {missing!r}: a k-step seed has k, plan and path")
    k = f["k"].integer(minimum=1)
    if k > MAX_BACKWARD_HORIZON:
        f["k"].fail(f"must be at most {MAX_BACKWARD_HORIZON}")
    plan = tuple(e.numbers() for e in f["plan"].elements())
    path = tuple(e.integer(minimum=0) for e in f["path"].elements())
    for name, seq in (("plan", plan), ("path", path)):
        if len(seq) != k:
            f[name].fail(f"has {len(seq)} entries, but k is {k}: one per step")
    if path[0] != pid:
        f["path"].elements()[0].fail(f"must be the seed's partition {pid}")
    return k, plan, path


_ORIGIN: dict[str, Origin] = {"witness": "witness", "noise": "noise", "walk": "walk",
                              "solved": "solved", "backward": "backward"}


def _stored(p: Partitioning | Mapping[str, Any]) -> Partitioning:
    """The partitioning a seed set keeps: as read from its document (plain data, picklable,
    written back as it is)."""
    if isinstance(p, Partitioning):
        return p if not p.runnable else Partitioning.from_json(p.to_json())
    return Partitioning.from_json(p, "the seed set's partitioning")


@dataclass(frozen=True)
class SeedSet:
    """The seeds of every partition of one partitioning (immutable, JSON round-trip)."""

    #: the partitioning the seeds come from (given as a Partitioning or its document; kept as
    #: read from the document: plain data)
    partitioning: Partitioning
    seeds: tuple[Seed, ...]
    env_id: str | None = None
    sampler: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "partitioning", _stored(self.partitioning))
        object.__setattr__(self, "seeds", tuple(self.seeds))
        ids = {p.id for p in self.partitioning.partitions}
        for s in self.seeds:
            if s.partition not in ids:
                raise UsageError(f"a seed names partition {s.partition}, which the partitioning "
                                 f"does not have (ids {min(ids, default=0)}..{max(ids, default=-1)})")
        by: dict[int, list[Seed]] = {}
        for s in self.seeds:
            by.setdefault(s.partition, []).append(s)
        object.__setattr__(self, "_by", by)

    # -- views ---------------------------------------------------------------------------
    @property
    def state_names(self) -> tuple[str, ...]:
        return self.partitioning.state_names

    @property
    def partition_ids(self) -> tuple[int, ...]:
        """Ids of the partitions with at least one seed, ascending."""
        return tuple(sorted(self._by))  # type: ignore[attr-defined]  # set in __post_init__

    def seeds_of(self, pid: int) -> tuple[Seed, ...]:
        return tuple(self._by.get(pid, ()))  # type: ignore[attr-defined]  # set in __post_init__

    def states_of(self, pid: int) -> np.ndarray:
        """The seed states of partition ``pid`` as an (n, d) float64 array in state order."""
        names = self.state_names
        rows = [[s.state[n] for n in names] for s in self.seeds_of(pid)]
        return np.array(rows, dtype=np.float64).reshape(len(rows), len(names))

    def __len__(self) -> int:
        return len(self.seeds)

    # -- JSON ----------------------------------------------------------------------------
    def to_json(self) -> dict[str, Any]:
        return {"schema": SCHEMA, "partitioning": self.partitioning.to_json(),
                "seeds": [s.to_json() for s in self.seeds], "env_id": self.env_id,
                "sampler": dict(self.sampler)}

    @classmethod
    def from_json(cls, d: object, source: str = "the seed set") -> SeedSet:
        """The seed set of a ``symseed.seeds/1`` document, every field checked (its
        partitioning's too): :class:`~symseed.errors.FileFormatError` naming ``source`` and the
        field otherwise."""
        return read_seed_set(document(d, source, SCHEMA, REWRITE_HINT))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SeedSet:
        return cls.from_json(read_json_file(path, "seed file: "), repr(os.fspath(path)))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write with :func:`symseed.io.atomic_write`."""
        text = json.dumps(self.to_json(), indent=1, allow_nan=False)
        if not Path(path).resolve().parent.is_dir():
            raise UsageError(f"the folder of {os.fspath(path)!r} does not exist")
        atomic_write(path, text + "\n", what="seed file")

    # -- checks --------------------------------------------------------------------------
    def validate(self, env_id: str) -> SeedSet:
        """Check the seeds against environment ``env_id``: the file is for it (when it says),
        its state variables are the environment's, and every value lies in the bounds of
        :func:`symseed.envs.state_spec` (integers on their lattice). Returns self.
        """
        from symseed.envs import state_spec

        spec = state_spec(env_id)
        if self.env_id is not None and self.env_id != env_id:
            raise UsageError(f"the seeds are for environment {self.env_id!r}, not {env_id!r}: "
                             f"make them with `symseed seeds --env {env_id}`")
        made_from = self.partitioning.target_ref.env_id  # the partitioning's own target
        if made_from is not None and _bare_id(made_from) != _bare_id(env_id):
            raise UsageError(f"the seeds come from a partitioning of environment {made_from!r} "
                             f"(its target {self.partitioning.target!r}), not of {env_id!r}: "
                             f"make them with `symseed seeds --env {env_id}`")
        names = self.state_names
        missing = [n for n in spec.names if n not in names]
        if missing:
            raise UsageError(f"the seeds' state has no variable {missing[0]!r} of {env_id!r} "
                             f"(its state variables: {', '.join(spec.names)}; the seeds': "
                             f"{', '.join(names)})")
        extra = [n for n in names if n not in spec.names]
        if extra:
            raise UsageError(f"the seeds' state variable {extra[0]!r} is not a state variable of "
                             f"{env_id!r} (its state variables: {', '.join(spec.names)})")
        if not self.seeds:
            raise UsageError(f"the seed set for {env_id!r} has no seeds")
        for s in self.seeds:
            for i, n in enumerate(spec.names):
                if n not in s.state:
                    raise UsageError(f"a seed of partition {s.partition} has no value for state "
                                     f"variable {n!r} of {env_id!r}")
                x = s.state[n]
                if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                    raise UsageError(f"state variable {n!r} = {x!r} of a seed of partition "
                                     f"{s.partition} is not a finite number")
                lo, hi = spec.low[i], spec.high[i]
                if not lo <= x <= hi:
                    raise UsageError(f"state variable {n!r} = {x!r} of a seed of partition "
                                     f"{s.partition} is outside its bounds [{lo}, {hi}] of {env_id!r}")
                if spec.integer[i] and x != int(x):
                    raise UsageError(f"state variable {n!r} = {x!r} of a seed of partition "
                                     f"{s.partition} is not an integer, as {env_id!r} needs")
        return self


def _bare_id(env_id: str) -> str:
    """An environment id without Gymnasium's ``module:`` prefix (``pkg.mod:Env-v0``: the id
    ``Env-v0`` that importing ``pkg.mod`` registers)."""
    return env_id.rpartition(":")[2]


def read_seed_set(root: Field) -> SeedSet:
    """The seed set of the ``symseed.seeds/1`` document at ``root``, every field checked, and
    every seed against its partitioning (:func:`check_seed`)."""
    partitioning = read_partitioning(root["partitioning"])
    by_id = {p.id: p for p in partitioning.partitions}
    seeds = []
    read: list[tuple[Field, Seed]] = []
    for f in root["seeds"].elements():
        seed = read_seed(f)
        if seed.partition not in by_id:
            f["partition"].fail("names no partition of the partitioning",
                                f"its partition ids are {_ids(by_id)}")
        check_seed(f, seed, partitioning)
        check_plan(f, seed, by_id)
        seeds.append(seed)
        read.append((f, seed))
    check_conditions(read, partitioning)
    env = root.get("env_id")
    env_id = env.string() if env is not None and env.value is not None else None
    sampler = root.get("sampler")
    report = sampler.get("horizon") if sampler is not None and sampler.value is not None else None
    if report is not None:
        check_horizon_report(report, by_id, read)
    return SeedSet(partitioning, tuple(seeds), env_id,
                   sampler.mapping() if sampler is not None and sampler.value is not None else {})


def _ids(by_id: Mapping[int, object]) -> str:
    ids = sorted(by_id)
    if not ids:
        return "none"
    if ids == list(range(ids[0], ids[-1] + 1)):
        return f"{ids[0]}..{ids[-1]}"
    return ", ".join(map(str, ids[:10])) + (", ..." if len(ids) > 10 else "")


def check_assignment(f: Field, values: Mapping[str, int | float], variables: tuple[Var, ...],
                     what: str, required: bool = True) -> None:
    """``values`` (the object at ``f``) gives every variable of ``variables`` (when
    ``required``), names no other, and each value lies in its variable's domain."""
    names = [v.name for v in variables]
    for n in values:
        if n not in names:
            f.fail(f"names {n!r}, which is not a {what} variable of the partitioning",
                   f"its {what} variables: {', '.join(names) or 'none'}")
    for v in variables:
        if v.name not in values:
            if required:
                f.fail(f"has no value for the {what} variable {v.name!r}")
            continue
        problem = domain_problem(v, values[v.name])
        if problem is not None:
            f[v.name].fail(problem)


def check_seed(f: Field, seed: Seed, partitioning: Partitioning) -> None:
    """A seed's state gives exactly the partitioning's state variables, each in its bounds (or
    among its values); its action values, if any, are of symbolic action variables, in bounds."""
    check_assignment(f["state"], seed.state, partitioning.state, "state")
    if seed.action:
        check_assignment(f["action"], seed.action,
                         tuple(v for v in partitioning.action if v.symbolic), "symbolic action",
                         required=False)


def check_horizon_report(f: Field, by_id: Mapping[int, Partition],
                         read: list[tuple[Field, Seed]]) -> None:
    """``sampler.horizon``, the account of a k-step seed set: its ``horizon`` (1 ..
    MAX_HORIZON) bounds every seed's ``k``, its ``goal`` is one ``--goal`` takes, ``levels``
    count pieces per depth, ``unknown`` lists the pieces neither replayed nor refuted (``k``,
    ``path``, ``plan``, ``reason``), ``leaves_bounds`` the partitions whose next state may leave
    the bounds, and ``complete`` is true only when both are empty. A backward set
    (:mod:`symseed.seeding.backward`, its ``backward`` entry present) may go to
    MAX_BACKWARD_HORIZON; it is over-approximate and never complete."""
    horizon = f["horizon"].integer(minimum=1)
    backward = f.get("backward") is not None and f["backward"].value is not None
    if backward:
        f["backward"].mapping()
        if horizon > MAX_BACKWARD_HORIZON:
            f["horizon"].fail(f"must be at most {MAX_BACKWARD_HORIZON}")
        if f.get("over_approximate") is None or not f["over_approximate"].boolean():
            f.fail("is a backward set (it has 'backward'): over_approximate must be true")
        if f["complete"].boolean():
            f["complete"].fail("cannot be true for a backward set: its sets are "
                               "over-approximate")
    elif horizon > MAX_HORIZON:
        f["horizon"].fail(f"must be at most {MAX_HORIZON}")
    f["goal"].parsed(parse_goal)
    for level in f["levels"].elements():
        for name in ("k", "pieces", "feasible", "unknown", "refuted", "seeds"):
            level[name].integer(minimum=0)
    unknown = f["unknown"].elements()
    for u in unknown:
        k = u["k"].integer(minimum=1)
        path = [e.integer(minimum=0) for e in u["path"].elements()]
        plan = [e.numbers() for e in u["plan"].elements()]
        u["reason"].string()
        if not k <= horizon or len(path) != k or len(plan) != k:
            u.fail(f"must have 1 <= k <= {horizon} and one path entry and plan entry per step")
        if any(pid not in by_id for pid in path):
            u["path"].fail("names a partition the partitioning does not have")
    leaving = [e.integer(minimum=0) for e in f["leaves_bounds"].elements()]
    complete = f["complete"].boolean()
    if complete and (unknown or leaving):
        f["complete"].fail("cannot be true with unknown pieces or partitions leaving the bounds")
    timed_out = f.get("timed_out")
    if timed_out is not None and timed_out.boolean() and complete:
        f["complete"].fail("cannot be true when timed_out is")
    for seed_field, seed in read:
        if seed.k is None or seed.k > horizon:
            seed_field.fail(f"must be a k-step seed with k <= {horizon}, the seed set's horizon")


def check_plan(f: Field, seed: Seed, by_id: Mapping[int, Partition]) -> None:
    """A k-step seed's path names partitions of the partitioning, and its plan's step ``j`` is
    the action of partition ``path[j]`` (every enumerated action variable, its value)."""
    if seed.path is None or seed.plan is None:
        return
    for j, (pid, action) in enumerate(zip(seed.path, seed.plan)):
        if pid not in by_id:
            f["path"].elements()[j].fail("names no partition of the partitioning",
                              f"its partition ids are {_ids(by_id)}")
        if dict(action) != dict(by_id[pid].action):
            f["plan"].elements()[j].fail(f"must be the action {dict(by_id[pid].action)} of partition {pid} "
                              f"(path[{j}])")


def check_conditions(read: list[tuple[Field, Seed]], partitioning: Partitioning) -> None:
    """Every seed satisfies its partition's path condition, evaluated in float64 as the sampler
    accepts states (:class:`~symseed.seeding.condition.Condition`): the state, its action
    values, and the witness's values of the other variables (random draws). A seed that is its
    partition's witness is the partitioning's own claim (a ``delta-sat`` witness misses the
    real-valued condition by delta) and is not evaluated."""
    from symseed.seeding.condition import Condition, literals_of

    by_id = {p.id: p for p in partitioning.partitions}
    todo: dict[int, list[tuple[Field, Seed]]] = {}
    for f, seed in read:
        p = by_id[seed.partition]
        witness = p.witness
        if all(witness.get(n) == x for n, x in {**seed.state, **(seed.action or {})}.items()):
            continue
        todo.setdefault(seed.partition, []).append((f, seed))
    kinds = {v.name: v.type for v in partitioning.state + partitioning.action
             + partitioning.draws}
    for pid, items in todo.items():
        p = by_id[pid]
        lits = literals_of(p)
        names = set().union(*(lit.variables() for lit in lits)) if lits else set()
        columns: dict[str, np.ndarray] = {}
        for n in sorted(names):
            column = [_value_of(n, seed, p) for _, seed in items]
            if any(x is None for x in column):
                break  # a variable of the condition has no value (a hand-made file)
            columns[n] = np.asarray(column, dtype=np.int64 if kinds.get(n) == "int"
                                    else np.float64)
        if not lits or len(columns) < len(names):
            continue
        ok = np.asarray(Condition(lits)(columns), dtype=bool)
        for (f, _seed), good in zip(items, ok):
            if not good:
                f["state"].fail(f"does not satisfy the path condition of partition {pid} "
                                f"({_short(p.condition)})", "a seed must lie in its partition")


def _value_of(name: str, seed: Seed, p: Partition) -> int | float | None:
    for values in (seed.state, seed.action or {}, p.witness, p.action):
        if name in values:
            return values[name]
    return None


def _short(text: str, limit: int = 120) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def load_seed_file(path: str | os.PathLike[str], env_id: str) -> SeedSet:
    """The seed set in ``path``, read and checked against environment ``env_id``
    (:meth:`SeedSet.validate`); what is wrong names the file."""
    seeds = SeedSet.load(path)
    try:
        return seeds.validate(env_id)
    except UsageError as e:
        raise UsageError(f"seed file {os.fspath(path)!r}: {e}") from None
