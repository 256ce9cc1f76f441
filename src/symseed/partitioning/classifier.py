"""Which partition a concrete (state, action) falls in: the step function run concolically on
it, its path looked up."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Literal

from symseed.engine.concolic import Key, PathRunner, ValuesKey, values_key
from symseed.errors import UsageError
from symseed.partitioning.paths import Partition
from symseed.targets import load_target

if TYPE_CHECKING:
    from symseed.partitioning.result import Partitioning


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

