"""The public API: partition a step function into its feasible paths.

    >>> import symseed
    >>> result = symseed.partition(step, state={"p": (-1.2, 2.4), "v": (-0.07, 0.07)},
    ...                            action={"a": [0, 1, 2]})
    >>> result.partitions[0].condition, result.partitions[0].witness

The analysis is :mod:`.analysis`; its result, :class:`Partitioning` (:mod:`.result`), is made of
the partitions and unknown paths of :mod:`.paths`; :mod:`.classifier` tells which partition an
input falls in, and :mod:`.files` reads the fields of a partitioning's file.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from symseed.engine.spec import Options, Var, VarType
from symseed.errors import UsageError
from symseed.partitioning.analysis import run_analysis
from symseed.partitioning.classifier import Outcome, PathClassifier
from symseed.partitioning.files import (
    domain_problem,
    read_partition,
    read_raised,
    read_stats,
    read_unknown,
    read_var,
    read_vars,
)
from symseed.partitioning.paths import (
    MODES_RUN,
    REWRITE_HINT,
    SCHEMA,
    FrozenDict,
    Partition,
    Stats,
    UnknownPath,
    jsonable,
)
from symseed.partitioning.result import Partitioning, read_partitioning
from symseed.targets import Target, check_arity, env_target, no_exit

__all__ = ["MODES_RUN", "REWRITE_HINT", "SCHEMA", "FrozenDict", "Outcome", "Partition",
           "Partitioning", "PathClassifier", "Stats", "UnknownPath", "VarSpec", "as_vars",
           "domain_problem", "jsonable", "partition", "partition_env", "partition_target",
           "read_partition", "read_partitioning", "read_raised", "read_stats", "read_unknown",
           "read_var", "read_vars", "run_analysis"]

#: a variable in a mapping given to :func:`as_vars`: a Var, ``(lo, hi)`` real, a list of values
#: (enumerated), ``range(a, b)`` integer
VarSpec = Var | tuple[float, float] | list[float] | list[int] | range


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


# --------------------------------------------------------------------------- the API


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
    call = no_exit(lambda args: step(*args))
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
    comma-separated text or a list; default ``env.unwrapped.state``, and ``s`` for Gymnasium's
    toy-text ids: :func:`symseed.envs.default_state_attrs`), as ``--state-attr``.
    ``state``/``action``: bounds that override or complete the environment's own (a mapping, as
    in :func:`partition`, e.g. ``{"pos[0]": range(0, 5)}``). Random draws of the step are inputs
    (:attr:`Partitioning.draws`).
    """
    if options is None:
        options = Options(**option_overrides)
    elif option_overrides:
        raise UsageError("pass either options= or individual option keywords, not both")
    from symseed.envs import default_state_attrs

    attrs = default_state_attrs(env_id)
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
