"""Which partition a concrete (state, action) takes: one run of the step function itself.

A :class:`Replayer` runs the analysed step function on concrete inputs (the engine's concolic
run: float64 values exactly as the program computes them, plus the record of every decision)
and compares the sequence of decisions with that of each partition. It is built either from an
in-memory :class:`~symseed.partitioning.Partitioning` (its step function and path keys) or from
the JSON of one, whose ``target`` is loaded again (``--env ID`` or ``module:function`` /
``file.py:function``) and whose witnesses give the path keys (every witness follows its path).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from symseed.engine.explorer import Counters, Explorer
from symseed.engine.libimpl import patched
from symseed.engine.spec import Options, Var
from symseed.errors import UsageError


def vars_from_json(items: Sequence[Mapping[str, Any]]) -> tuple[Var, ...]:
    out = []
    for d in items:
        if "values" in d:
            out.append(Var(d["name"], d["type"], values=tuple(d["values"])))
        else:
            out.append(Var(d["name"], d["type"], d["low"], d["high"]))
    return tuple(out)


def _key_of(action: Mapping[str, Any]) -> tuple:
    return tuple(sorted((k, v.item() if hasattr(v, "item") else v) for k, v in action.items()))


class Replayer:
    """Classifies concrete inputs by the path the step function takes on them."""

    def __init__(self, call: Callable[[list[Any]], Any], state: Sequence[Var],
                 action: Sequence[Var], module_globals: Sequence[dict],
                 options: Options | None = None) -> None:
        self.call = call
        self.state = tuple(state)
        self.action = tuple(action)
        self.module_globals = list(module_globals)
        self.options = options or Options()
        self._fixed_names = [v.name for v in self.state + self.action if not v.symbolic]
        self._symbolic = [v.name for v in self.state + self.action if v.symbolic]
        self._explorers: dict[tuple, Explorer] = {}
        self._paths: dict[tuple, int] = {}
        self.runs = 0

    # -- construction --------------------------------------------------------------------
    @classmethod
    def from_partitioning(cls, partitioning: Any) -> Replayer:
        """From a :class:`Partitioning` (in memory) or its JSON dict (target loaded again)."""
        if isinstance(partitioning, Mapping):
            return cls._from_json(partitioning)
        if partitioning._call is None:
            raise UsageError("this Partitioning cannot run its step function; pass its JSON")
        r = cls(partitioning._call, partitioning.state, partitioning.action,
                partitioning._globals, partitioning._options)
        for p in partitioning.partitions:
            r._paths[(r._fixed_key(p.witness, p.action), p.path)] = p.id
        return r

    @classmethod
    def _from_json(cls, d: Mapping[str, Any]) -> Replayer:
        from symseed.targets import env_target, function_target

        state, action = vars_from_json(d["state"]), vars_from_json(d["action"])
        label = str(d.get("target", ""))
        if label.startswith("--env "):
            env_id = label[len("--env "):].split(" (", 1)[0].strip()
            target = env_target(env_id)
            call, mods = target.call, target.module_globals
        elif ":" in label:
            target = function_target(label)
            call, mods = target.call, target.module_globals
        else:
            raise UsageError(f"cannot replay the partitioning of target {label!r}: it names no "
                             "--env ID or module:function")
        r = cls(call, state, action, mods)
        for p in d["partitions"]:
            w = dict(p["witness"])
            key = r.path_key(w, p.get("action", {}))
            fk = r._fixed_key(w, p.get("action", {}))
            if (fk, key) in r._paths:
                raise UsageError(f"partitions {r._paths[(fk, key)]} and {p['id']} of {label!r} "
                                 "replay to the same path: the partitioning is not of this code")
            r._paths[(fk, key)] = int(p["id"])
        return r

    # -- running -------------------------------------------------------------------------
    def _fixed_key(self, point: Mapping[str, Any], action: Mapping[str, Any]) -> tuple:
        merged = {**point, **action}
        return _key_of({n: merged[n] for n in self._fixed_names})

    def _explorer(self, fixed: dict[str, Any]) -> Explorer:
        k = _key_of(fixed)
        ex = self._explorers.get(k)
        if ex is None:
            ex = Explorer(self.call, self.state, self.action, fixed, self.options,
                          None, Counters(), None)  # type: ignore[arg-type]
            self._explorers[k] = ex
        return ex

    def path_key(self, point: Mapping[str, Any], action: Mapping[str, Any]) -> tuple:
        merged = {**point, **action}
        fixed = {n: merged[n] for n in self._fixed_names}
        ex = self._explorer(fixed)
        self.runs += 1
        with patched(self.module_globals):
            run, _out, cut = ex.run({n: merged[n] for n in self._symbolic})
        return run.key if cut is None else ("cut",) + run.key

    def classify(self, point: Mapping[str, Any], action: Mapping[str, Any] | None = None) -> int | None:
        """The id of the partition that ``point`` (state, and symbolic action values) with the
        enumerated ``action`` values takes, or None (a path of no partition: unknown or missed)."""
        action = dict(action or {})
        key = self.path_key(point, action)
        return self._paths.get((self._fixed_key(point, action), key))
