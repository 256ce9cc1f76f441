"""One tidy long table of every metric of every run and evaluation point (Parquet via pyarrow).

One row per (run, source, protocol, episode, metric). The columns are documented in
``docs/results-table.md``; read the file with pandas, polars or duckdb::

    import pyarrow.parquet as pq
    t = pq.read_table("results/paper-quick/results.parquet")
    # duckdb: SELECT env_id, algo, p_seed, avg(value) FROM 'results.parquet'
    #         WHERE source='final' AND protocol='standard' AND metric='mean_reward' GROUP BY ALL

Sources: ``eval`` (every evaluation point: mean/min/max reward, success rate, n), ``final`` (the
last evaluation point of each protocol, repeated for convenience), ``train_block`` (the training
episodes between two evaluation points, from the run's record: episodes, mean reward, success
rate, mean length, share of seeded starts; ``episode``/``step`` at the block's end), ``train``
(every training episode: reward, length, success, start partition (-1 = the base), end step;
only for a run given with its per-episode records), ``summary`` (the run's summary, visit
statistics, seed counts, the first successful training episode). ``wall_seconds`` is the only
nondeterministic value. Column ``base`` is the run's base (``uniform`` or ``standard``); column
``strategy`` how its seeded starts were drawn (``symseed``, ``fresh``, ``k-step``,
``learning-progress`` and combinations; a run at 0% has its base's name).
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from symseed.experiments.config import RunSpec

VERSION_KEYS = ("symseed", "python", "numpy", "gymnasium", "stable_baselines3", "torch")
SCHEMA_TAG = "symseed.results/1"
#: every text column repeats one value over a run's rows: kept dictionary-encoded in memory and
#: in the file (a sweep of 4,080 runs holds its configs once per run, not once per row)
TEXT = pa.dictionary(pa.int32(), pa.string())

SCHEMA = pa.schema([
    pa.field("sweep", TEXT, nullable=False),
    pa.field("run_id", TEXT, nullable=False),
    pa.field("env_id", TEXT, nullable=False),
    pa.field("algo", TEXT, nullable=False),
    pa.field("base", TEXT, nullable=False),
    pa.field("strategy", TEXT, nullable=False),
    pa.field("p_seed", pa.float64(), nullable=False),
    pa.field("seed", pa.int64(), nullable=False),
    pa.field("source", TEXT, nullable=False),
    pa.field("protocol", TEXT),
    pa.field("episode", pa.int64()),
    pa.field("step", pa.int64()),
    pa.field("metric", TEXT, nullable=False),
    pa.field("value", pa.float64(), nullable=False),
    pa.field("budget_steps", pa.int64()),
    pa.field("budget_episodes", pa.int64()),
    pa.field("config", TEXT, nullable=False),
    pa.field("seeds_cache_key", TEXT),
    *[pa.field(f"version_{k}", TEXT) for k in VERSION_KEYS],
])

_EVAL_METRICS = ("mean_reward", "min_reward", "max_reward", "success_rate", "n")
_TRAIN_METRICS = (("episode_reward", "reward"), ("episode_length", "length"),
                  ("episode_success", "success"), ("episode_start", "start_partition"),
                  ("episode_end_step", "end_step"))
_VISIT_METRICS = ("distinct", "max_freq", "mean_freq", "std_freq")


def rows_of_run(sweep: str, spec: RunSpec, result: Mapping[str, Any]) -> dict[str, list[Any]]:
    """The rows of one run, column by column."""
    cfg = result.get("config", spec.config)
    versions = result.get("versions", {})
    seeds = result.get("seeds", {}) or {}
    cols: dict[str, list[Any]] = {f.name: [] for f in SCHEMA}
    const = {
        "sweep": sweep, "run_id": spec.run_id, "env_id": spec.env_id, "algo": spec.algo,
        "base": spec.base, "strategy": spec.strategy, "p_seed": spec.p_seed, "seed": spec.seed,
        "budget_steps": _opt_int(cfg.get("budget_steps")),
        "budget_episodes": _opt_int(cfg.get("episodes")),
        "config": json.dumps(cfg, sort_keys=True),
        "seeds_cache_key": seeds.get("cache_key"),
        **{f"version_{k}": (None if versions.get(k) is None else str(versions.get(k)))
           for k in VERSION_KEYS},
    }

    def add_block(source: str, protocol: str | None, episodes: list[Any], steps: list[Any],
                  metric: str, values: list[Any]) -> None:
        n = len(values)
        for k, v in const.items():
            cols[k].extend([v] * n)
        cols["source"].extend([source] * n)
        cols["protocol"].extend([protocol] * n)
        cols["episode"].extend(_opt_int(e) for e in episodes)
        cols["step"].extend(_opt_int(s) for s in steps)
        cols["metric"].extend([metric] * n)
        cols["value"].extend(float(v) for v in values)

    def add(source: str, protocol: str | None, episode: int | None, step: int | None,
            metric: str, value: float | None) -> None:
        if value is not None:
            add_block(source, protocol, [episode], [step], metric, [value])

    evals = list(result.get("eval", []))
    for e in evals:
        for m in _EVAL_METRICS:
            add("eval", e["protocol"], e.get("episode"), e.get("step"), m, e.get(m))
    last: dict[str, Mapping[str, Any]] = {}
    for e in evals:
        p = e["protocol"]
        if p not in last or (e.get("step", 0), e.get("episode", 0)) >= \
                (last[p].get("step", 0), last[p].get("episode", 0)):
            last[p] = e
    for p in sorted(last):
        e = last[p]
        for m in _EVAL_METRICS:
            add("final", p, e.get("episode"), e.get("step"), m, e.get(m))
    blocks = result.get("train_blocks") or {}
    if blocks:
        ends, end_steps = list(blocks["episode"]), list(blocks["step"])
        for metric in ("episodes", "mean_reward", "success_rate", "mean_length", "seed_share"):
            add_block("train_block", None, ends, end_steps, metric, list(blocks[metric]))
    first = result.get("first_train_success")
    if first:
        add("summary", None, first["episode"], first["step"], "first_train_success_episode",
            first["episode"])
    train = result.get("train", {}) or {}
    n_ep = len(train.get("episode_reward", []))
    ends = list(train.get("episode_end_step", [None] * n_ep))
    for key, metric in _TRAIN_METRICS:
        values = list(train.get(key, []))
        if len(values) != n_ep or len(ends) != n_ep:
            raise ValueError(f"run {spec.run_id}: train.{key} has {len(values)} entries, "
                             f"episode_reward {n_ep}")
        add_block("train", None, list(range(n_ep)), ends, metric, values)
    summary = result.get("summary", {}) or {}
    for k in sorted(summary):
        v = summary[k]
        if isinstance(v, (bool, int, float)):
            add("summary", None, None, None, k, v)
    visits = result.get("visits", {}) or {}
    for k in _VISIT_METRICS:
        if isinstance(visits.get(k), (int, float)):
            add("summary", None, None, None, f"visits_{k}", visits[k])
    for k in ("partitions", "seeds"):
        if isinstance(seeds.get(k), (int, float)):
            add("summary", None, None, None, f"seed_{k}", seeds[k])
    return cols


def build_table(sweep: str, runs: Iterable[tuple[RunSpec, Mapping[str, Any]]]) -> pa.Table:
    """The table of the given runs (rows in run order, then source, then episode)."""
    parts = [pa.table(rows_of_run(sweep, spec, res), schema=SCHEMA) for spec, res in runs]
    if not parts:
        return SCHEMA.empty_table()
    # one dictionary per column over all runs: with a dictionary per run, Parquet's writer
    # falls back to plain values at every change (a 4,080-run table: 12 MB becomes 170 MB)
    return pa.concat_tables(parts).unify_dictionaries()


def read_table(path: str | Path) -> pa.Table:
    """The results table in PATH, validated: a Parquet file tagged ``symseed.results/1`` with
    exactly the columns of :data:`SCHEMA` (text columns plain or dictionary-encoded); anything
    else is refused with a UsageError naming the file and what is wrong."""
    from symseed.errors import UsageError

    where = f"results table {str(path)!r}"
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise UsageError(f"{where}: no such file") from None
    except OSError as e:
        raise UsageError(f"{where}: cannot read it ({e.strerror})") from None
    if not stat.S_ISREG(mode):  # Parquet would read a folder as a dataset, a FIFO as missing
        kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file"
        raise UsageError(f"{where}: {kind}, not a Parquet file")
    try:
        table = pq.read_table(path)
    except FileNotFoundError:
        raise UsageError(f"{where}: no such file") from None
    except (OSError, pa.ArrowException) as e:
        raise UsageError(f"{where}: not a readable Parquet file ({str(e).splitlines()[0]})"
                         ) from None
    tag = (table.schema.metadata or {}).get(b"symseed.schema", b"").decode(errors="replace")
    if tag != SCHEMA_TAG:
        raise UsageError(f"{where}: not a {SCHEMA_TAG} table (schema tag {tag or None!r})")
    if table.schema.names != SCHEMA.names:
        raise UsageError(f"{where}: columns {table.schema.names} are not the "
                         f"{SCHEMA_TAG} columns {SCHEMA.names}")
    for f in SCHEMA:
        got = table.schema.field(f.name).type
        if not (got == f.type or (f.type == TEXT and got == pa.string())):
            raise UsageError(f"{where}: column {f.name!r} is {got}, not {f.type}")
        nulls = table.column(f.name).null_count
        if not f.nullable and nulls:
            raise UsageError(f"{where}: column {f.name!r} has {nulls} empty values; it has one "
                             "in every row")
    return table


def without_wall_time(table: pa.Table) -> pa.Table:
    """The table minus its only nondeterministic rows (for comparing two sweeps)."""
    import pyarrow.compute as pc

    return table.filter(pc.not_equal(table["metric"], "wall_seconds"))


def _opt_int(v: Any) -> int | None:
    if v is None or isinstance(v, bool):
        return None if v is None else int(v)
    return int(v)
