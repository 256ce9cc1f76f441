"""The result of a partitioning (:class:`Partitioning`), computed or read from its file."""

from __future__ import annotations

import copy
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, SupportsIndex

from symseed.core import terms as T
from symseed.core.documents import Field, document, read_json_file
from symseed.engine.spec import Options, Var
from symseed.errors import UsageError
from symseed.partitioning.classifier import PathClassifier
from symseed.partitioning.files import read_partition, read_stats, read_unknown, read_vars
from symseed.partitioning.paths import (
    REWRITE_HINT,
    SCHEMA,
    Partition,
    PathText,
    Stats,
    UnknownPath,
)
from symseed.targets import TargetRef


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
        text, definitions = self._definitions()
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
            "partitions": [p.to_json(text) for p in self.partitions],
            "unknown": [u.to_json(text) for u in self.unknown],
            "infeasible": self.infeasible,
            "truncated": self.truncated,
            "stats": self.stats.to_json(),
        })
        return out

    def _definitions(self) -> tuple[PathText, dict[str, str]]:
        roots = [l for p in self.partitions for l in p.literals]
        roots += [l for u in self.unknown for l in u.literals]
        shared = T.linear_names(roots)
        if not shared:
            return PathText(), {}
        taken = {v.name for v in self.state + self.action}
        prefix = "e"
        while any(n.startswith(prefix) and n[len(prefix):].isdigit() for n in taken):
            prefix = "_" + prefix
        names = {t.id: f"{prefix}{i + 1}" for i, t in enumerate(shared)}
        text = PathText(names)  # a definition uses only earlier names: children come first
        return text, {names[t.id]: text.term(t) for t in shared}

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


def _check_unique_names(root: Field, vs: tuple[Var, ...]) -> None:
    seen: set[str] = set()
    for v in vs:
        if v.name in seen:
            root.fail(f"names the variable {v.name!r} twice (state, action and draws)")
        seen.add(v.name)
