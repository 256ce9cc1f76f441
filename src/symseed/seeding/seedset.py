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
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from symseed.errors import UsageError

SCHEMA = "symseed.seeds/1"
PARTITIONING_SCHEMA = "symseed.partitioning/1"
ORIGINS = ("witness", "noise", "walk")
Origin = Literal["witness", "noise", "walk"]


def read_json_file(path: str | os.PathLike[str], what: str = "") -> Any:
    """The JSON value in ``path``; a missing or unreadable file is a :class:`UsageError`
    (``what`` prefixes the message, e.g. ``"--from: "``)."""
    if not isinstance(path, (str, os.PathLike)):  # open(int) would read, then close, that fd
        raise UsageError(f"{what}a file path is needed, got {path!r}")
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        raise UsageError(f"{what}no such file {os.fspath(path)!r}") from None
    except (OSError, json.JSONDecodeError) as e:
        raise UsageError(f"{what}{os.fspath(path)!r} is not a readable JSON file ({e})") from None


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

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"partition": self.partition, "state": dict(self.state),
                               "origin": self.origin}
        if self.action:
            out["action"] = dict(self.action)
        if self.delta_sat:
            out["delta_sat"] = True
        return out

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Seed:
        try:
            origin = d["origin"]
            if origin not in ORIGINS:
                raise UsageError(f"seed origin must be one of {', '.join(ORIGINS)}, got {origin!r}")
            return cls(int(d["partition"]), dict(d["state"]), origin,
                       dict(d["action"]) if d.get("action") else None, bool(d.get("delta_sat", False)))
        except (KeyError, TypeError, ValueError) as e:
            raise UsageError(f"malformed seed {d!r}: needs partition, state and origin ({e})") from None


def current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _check_partitioning(p: Any) -> dict[str, Any]:
    if not isinstance(p, Mapping) or p.get("schema") != PARTITIONING_SCHEMA:
        got = p.get("schema") if isinstance(p, Mapping) else type(p).__name__
        raise UsageError(f"expected a {PARTITIONING_SCHEMA} partitioning, got schema {got!r}")
    for key in ("state", "action", "partitions"):
        if key not in p:
            raise UsageError(f"the partitioning has no {key!r}: not a {PARTITIONING_SCHEMA} file")
    return dict(p)


@dataclass(frozen=True)
class SeedSet:
    """The seeds of every partition of one partitioning (immutable, JSON round-trip)."""

    partitioning: Mapping[str, Any]
    seeds: tuple[Seed, ...]
    env_id: str | None = None
    sampler: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "partitioning", _check_partitioning(self.partitioning))
        object.__setattr__(self, "seeds", tuple(self.seeds))
        ids = {int(p["id"]) for p in self.partitioning["partitions"]}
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
        return tuple(v["name"] for v in self.partitioning["state"])

    @property
    def partition_ids(self) -> tuple[int, ...]:
        """Ids of the partitions with at least one seed, ascending."""
        return tuple(sorted(self._by))  # type: ignore[attr-defined]

    def seeds_of(self, pid: int) -> tuple[Seed, ...]:
        return tuple(self._by.get(pid, ()))  # type: ignore[attr-defined]

    def states_of(self, pid: int) -> np.ndarray:
        """The seed states of partition ``pid`` as an (n, d) float64 array in state order."""
        names = self.state_names
        rows = [[s.state[n] for n in names] for s in self.seeds_of(pid)]
        return np.array(rows, dtype=np.float64).reshape(len(rows), len(names))

    def __len__(self) -> int:
        return len(self.seeds)

    # -- JSON ----------------------------------------------------------------------------
    def to_json(self) -> dict[str, Any]:
        return {"schema": SCHEMA, "partitioning": dict(self.partitioning),
                "seeds": [s.to_json() for s in self.seeds], "env_id": self.env_id,
                "sampler": dict(self.sampler)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> SeedSet:
        if not isinstance(d, Mapping) or d.get("schema") != SCHEMA:
            got = d.get("schema") if isinstance(d, Mapping) else type(d).__name__
            raise UsageError(f"expected a {SCHEMA} seed file, got schema {got!r}")
        if "partitioning" not in d or "seeds" not in d:
            raise UsageError(f"a {SCHEMA} seed file needs 'partitioning' and 'seeds'")
        seeds = tuple(Seed.from_json(s) for s in d["seeds"])
        return cls(d["partitioning"], seeds, d.get("env_id"), dict(d.get("sampler") or {}))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SeedSet:
        return cls.from_json(read_json_file(path, "seed file: "))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write atomically (a temporary file in the same folder, then a rename)."""
        text = json.dumps(self.to_json(), indent=1, allow_nan=False)
        d = Path(path).resolve().parent
        if not d.is_dir():
            raise UsageError(f"the folder of {os.fspath(path)!r} does not exist")
        fd, tmp = tempfile.mkstemp(dir=d, prefix=".symseed-", suffix=".json")
        try:
            os.chmod(tmp, 0o666 & ~current_umask())  # as open() would create it
            with os.fdopen(fd, "w") as f:
                f.write(text + "\n")
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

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
