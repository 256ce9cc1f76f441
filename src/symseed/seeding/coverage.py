"""Partition coverage: how many partitions a batch of states hits, zero-measure ones included.

A state hits the partition whose path the step function takes from it (one replay per state
and action, :class:`~symseed.partitioning.PathClassifier`: exact, no tolerance). Without
``actions``, a state is tried with every enumerated action of the partitioning (a partition is
a path for one action) and, for continuous action variables, with 11 evenly spaced values of
each over its bounds.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symseed.engine.spec import Var
from symseed.errors import UsageError, check_deadline
from symseed.partitioning import Partitioning, PathClassifier
from symseed.seeding.condition import is_zero_measure, literals_of
from symseed.seeding.seedset import SeedSet

ACTION_GRID = 11


@dataclass(frozen=True)
class Coverage:
    """``hit`` of ``total`` partitions hit, of which ``zero_measure_hit`` of
    ``zero_measure_total`` zero-measure ones; ``counts[pid]``: hits per partition."""

    hit: int
    total: int
    zero_measure_hit: int
    zero_measure_total: int
    counts: Mapping[int, int] = field(default_factory=dict)
    #: (state, action) runs that took no partition's path (unknown or missed paths)
    unmatched: int = 0
    #: partitions whose path raises (``Partition.raises``) hit, of how many
    raising_hit: int = 0
    raising_total: int = 0

    @property
    def fraction(self) -> float:
        return self.hit / self.total if self.total else 0.0

    def line(self) -> str:
        raising = (f", raising {self.raising_hit}/{self.raising_total}" if self.raising_total
                   else "")
        return (f"coverage: {self.hit}/{self.total} partitions hit ({100 * self.fraction:.1f}%), "
                f"zero-measure {self.zero_measure_hit}/{self.zero_measure_total}{raising}")

    def to_json(self) -> dict[str, Any]:
        return {"hit": self.hit, "total": self.total, "zero_measure_hit": self.zero_measure_hit,
                "zero_measure_total": self.zero_measure_total,
                "counts": {str(k): v for k, v in sorted(self.counts.items())},
                "unmatched": self.unmatched, "raising_hit": self.raising_hit,
                "raising_total": self.raising_total}


def _partitioning(source: Partitioning | SeedSet | Mapping[str, Any]) -> Partitioning:
    if isinstance(source, SeedSet):
        return source.partitioning
    if isinstance(source, Partitioning):
        return source
    return Partitioning.from_json(source)


def zero_measure_ids(partitioning: Partitioning | SeedSet | Mapping[str, Any]) -> set[int]:
    part = _partitioning(partitioning)
    reals = {v.name for v in part.state + part.action if v.symbolic and v.type == "real"}
    return {p.id for p in part.partitions if is_zero_measure(literals_of(p), reals)}


def _rows(states: Any, names: Sequence[str]) -> list[dict[str, Any]]:
    if isinstance(states, np.ndarray):
        arr = np.atleast_2d(states)
        if arr.shape[1] != len(names):
            raise UsageError(f"states must have {len(names)} columns ({', '.join(names)}), "
                             f"got shape {states.shape}")
        return [dict(zip(names, row.tolist())) for row in arr]
    out = []
    for s in states:
        if isinstance(s, Mapping):
            missing = [n for n in names if n not in s]
            if missing:
                raise UsageError(f"a state has no value for variable {missing[0]!r}")
            out.append({n: s[n] for n in names})
        else:
            vals = list(s)
            if len(vals) != len(names):
                raise UsageError(f"a state must have {len(names)} values ({', '.join(names)}), "
                                 f"got {vals!r}")
            out.append(dict(zip(names, vals)))
    return out


def _default_actions(avars: Sequence[Var]) -> list[dict[str, Any]]:
    axes = []
    for v in avars:
        if v.values is None:
            grid = np.linspace(float(v.bounds.low), float(v.bounds.high), ACTION_GRID)
            vals = [int(x) for x in np.unique(np.rint(grid))] if v.type == "int" else grid.tolist()
        else:
            vals = list(v.values)
        axes.append([(v.name, x) for x in vals])
    return [dict(c) for c in itertools.product(*axes)]


def coverage(partitioning: Partitioning | SeedSet | Mapping[str, Any], states: Any,
             actions: Iterable[Any] | None = None, *,
             classifier: PathClassifier | None = None, deadline: float | None = None,
             doing: str = "measuring the coverage") -> Coverage:
    """Which partitions of ``partitioning`` (a Partitioning, its JSON, or a SeedSet) the
    ``states`` hit: an (n, d) array or a sequence of tuples/mappings in state order.

    ``actions``: one action per state (a mapping, or the value of a single action variable);
    None: every enumerated action (and a grid of each continuous one) for every state.
    ``classifier``: the partitioning's (default: ``classifier(load_target=True)``).
    ``deadline`` (a ``time.monotonic()`` value): :class:`~symseed.errors.TimeLimitReached`
    (``doing``, and how far it got) once it passes, checked before every replay.
    """
    part = _partitioning(partitioning)
    names = list(part.state_names)
    anames = [v.name for v in part.action]
    rows = _rows(states, names)
    clf = classifier or part.classifier(load_target=True)
    enumerated = {v.name for v in part.action if not v.symbolic}
    if actions is None:
        grid = _default_actions(part.action)
        pairs = [(r, a) for r in rows for a in grid]
    else:
        acts = list(actions)
        if len(acts) != len(rows):
            raise UsageError(f"{len(acts)} actions for {len(rows)} states: give one per state")
        pairs = []
        for r, a in zip(rows, acts):
            if not isinstance(a, Mapping):
                if len(anames) != 1:
                    raise UsageError(f"an action must be a mapping of {', '.join(anames)}, got {a!r}")
                a = {anames[0]: a}
            pairs.append((r, dict(a)))
    counts: dict[int, int] = {}
    unmatched = 0
    for i, (r, a) in enumerate(pairs):
        if deadline is not None:
            check_deadline(deadline, f"{doing} ({i} of {len(pairs)} replays done)")
        point = dict(r)
        point.update({k: v for k, v in a.items() if k not in enumerated})
        pid = clf.partition_id(point, {k: v for k, v in a.items() if k in enumerated})
        if pid is None:
            unmatched += 1
        else:
            counts[pid] = counts.get(pid, 0) + 1
    zero = zero_measure_ids(part)
    raising = {p.id for p in part.partitions if p.raises is not None}
    total = len(part.partitions)
    return Coverage(len(counts), total, len(zero & set(counts)), len(zero), counts, unmatched,
                    len(raising & set(counts)), len(raising))
