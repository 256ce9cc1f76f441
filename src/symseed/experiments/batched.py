"""The ``impl: jax`` runs of a sweep, trained cell by cell in vmapped programs of ``LANES`` runs.

:func:`group_items` turns a sweep's pending runs into the backend's work items: every run that
is not ``impl: jax`` stays one item (its ``run_id`` and config); the ``impl: jax`` runs are
grouped by cell (:func:`symseed.agents.jax.cell_key`: same environment, algorithm,
hyperparameters, budget and evaluation schedule; they differ in seed, ``p_seed``, base and seed
set), and each cell into items of at most ``LANES`` runs (the width of every JAX program:
:mod:`symseed.agents.jax.train`; a run's results do not depend on its company), keyed
``jax-batch:<first run_id>+<n>``, whose task calls ``symseed.agents.jax.train_batch`` once.
So a cell's runs are saved group by group as they finish, and the groups can train on two
workers. :func:`task_for` wraps a sweep's task so it runs both
kinds; :func:`unpack` turns one finished item back into ``(run_id, result)`` pairs, so the
runner saves each run's folder as any other (a cell that fails fails each of its runs, and a
rerun retries them).

Nothing here imports jax: the batch task imports the JAX learners in the worker that runs it.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from symseed.experiments.config import RunSpec

Task = Callable[[dict[str, Any]], dict[str, Any]]
Item = tuple[str, dict[str, Any]]

GROUP_PREFIX = "jax-batch:"
_BATCH = "__jax_batch__"
_CHECKPOINTS = "__jax_checkpoints__"


def is_jax(spec: RunSpec) -> bool:
    return spec.config.get("impl") == "jax"


def _cell(config: Mapping[str, Any]) -> str:
    from symseed.agents import RunConfig
    from symseed.agents.jax import cell_key

    return cell_key(RunConfig.from_dict(dict(config)))


def group_items(specs: Sequence[RunSpec], checkpoints: Path | None = None
                ) -> tuple[list[Item], dict[str, list[RunSpec]]]:
    """The backend items of ``specs`` (in their order; a cell at its first run's place) and
    the runs of each cell item. ``checkpoints``: the folder where the JAX programs checkpoint
    themselves (``symseed.agents.jax.checkpoint``), so that a killed sweep resumes a program
    where it stopped."""
    items: list[Item] = []
    groups: dict[str, list[RunSpec]] = {}
    members: dict[str, list[RunSpec]] = {}
    order: list[str | Item] = []
    for spec in specs:
        if not is_jax(spec):
            order.append((spec.run_id, dict(spec.config)))
            continue
        cell = _cell(spec.config)
        if cell not in members:
            members[cell] = []
            order.append(cell)
        members[cell].append(spec)
    from symseed.agents.jax.train import LANES

    for entry in order:
        if isinstance(entry, tuple):
            items.append(entry)
            continue
        cell_runs = members[entry]
        for g in range(0, len(cell_runs), LANES):
            runs = cell_runs[g:g + LANES]
            key = f"{GROUP_PREFIX}{runs[0].run_id}+{len(runs)}"
            groups[key] = runs
            payload: dict[str, Any] = {_BATCH: [dict(s.config) for s in runs]}
            if checkpoints is not None:
                payload[_CHECKPOINTS] = str(checkpoints)
            items.append((key, payload))
    return items, groups


def task_for(task: Task) -> Task:
    """``task`` for single runs, the JAX batch for cell items (picklable if ``task`` is)."""
    return functools.partial(_dispatch, task)


def _dispatch(task: Task, payload: dict[str, Any]) -> dict[str, Any]:
    if _BATCH not in payload:
        return task(payload)
    from symseed.agents import RunConfig
    from symseed.agents.jax import train_batch

    results = train_batch([RunConfig.from_dict(dict(c)) for c in payload[_BATCH]],
                          checkpoints=payload.get(_CHECKPOINTS))
    return {_BATCH: [r.to_json() for r in results]}


def unpack(key: str, result: dict[str, Any] | BaseException,
           groups: dict[str, list[RunSpec]]) -> Iterator[tuple[str, dict[str, Any] | BaseException]]:
    """The ``(run_id, result or exception)`` of each run of a finished item."""
    if key not in groups:
        yield key, result
        return
    runs = groups[key]
    if isinstance(result, BaseException):
        for spec in runs:
            yield spec.run_id, result
        return
    outs = result.get(_BATCH) or []
    if len(outs) != len(runs):
        err = RuntimeError(f"{key}: the batch returned {len(outs)} results for {len(runs)} runs")
        for spec in runs:
            yield spec.run_id, err
        return
    for spec, out in zip(runs, outs):
        yield spec.run_id, out
