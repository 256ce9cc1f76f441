"""Compact run records: what a finished run leaves in a committed results folder.

A run folder (``run.json``) holds every training episode: 3.6 MB at 100K episodes, too big to
commit for a grid of thousands of runs. Each finished run of a sweep therefore also writes a
*record* (schema ``symseed.record/1``, gzip-compressed JSON, ``<run_id>.json.gz``) into the
sweep's records folder (``--records DIR``, default ``OUT/records``)::

    schema, run_id, commit          the symseed commit that ran it (git_commit(); None outside git)
    config, versions, seeds         as in run.json
    summary                         as in run.json
    visits                          the visit statistics (distinct, max/mean/std frequency) and,
                                    for a grid of two or more variables, the visits of its first
                                    two summed into at most 40 x 40 blocks (``coarse``: names,
                                    low, high, bins, dense counts row by row)
    eval                            every evaluation point, as in run.json
    train_blocks                    the training episodes between two evaluation points:
                                    end episode and step, episodes, mean reward, success rate,
                                    mean length, share started from a seed
    first_train_success             episode and step of the first successful training episode
    derived_from                    (only in a derived record) the run whose training it shares

A run whose base never acts (``p_seed = 1`` with a fixed ratio:
:func:`symseed.seeding.distribution.base_acts`) trains exactly as its twin of the other base, so
a sweep that has the twin's record writes this run's from it (:func:`derived_record`): the
twin's results under this run's id and config, ``derived_from`` naming the twin, and its
times (``summary.*_seconds``) 0, since nothing ran.

A sweep counts a run with a record as done, so a sweep resumes on a fresh machine from the
committed records alone, and the results table is built from the records
(:func:`symseed.experiments.results.build_table`). :func:`read_record` validates a record before
it is used: schema, run id, a config the agents accept, and every section's shape.
"""

from __future__ import annotations

import gzip
import json
import math
import zlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from symseed.core.documents import missing_keys, wrong_schema
from symseed.errors import UsageError
from symseed.io import DocumentError, atomic_write, parse_json, read_bytes

SCHEMA = "symseed.record/1"
SUFFIX = ".json.gz"
_KEYS = ("schema", "run_id", "commit", "config", "versions", "seeds", "summary", "visits",
         "eval", "train_blocks", "first_train_success")
BLOCK_KEYS = ("episode", "step", "episodes", "mean_reward", "success_rate", "mean_length",
              "seed_share")
_EVAL_KEYS = ("episode", "step", "protocol", "mean_reward", "success_rate")
_VISIT_KEYS = ("distinct", "max_freq", "mean_freq", "std_freq")


def record_path(records: Path, run_id: str) -> Path:
    return records / f"{run_id}{SUFFIX}"


def train_blocks(train: Mapping[str, Sequence[Any]], evals: Sequence[Mapping[str, Any]]
                 ) -> dict[str, list[Any]]:
    """The training episodes cut at the evaluation points (episodes done at each point of the
    first protocol; the episodes after the last point form a last block)."""
    reward = np.asarray(train.get("episode_reward", []), dtype=float)
    success = np.asarray(train.get("episode_success", []), dtype=float)
    length = np.asarray(train.get("episode_length", []), dtype=float)
    start = np.asarray(train.get("episode_start", []), dtype=np.int64)
    end_step = np.asarray(train.get("episode_end_step", []), dtype=np.int64)
    n = len(reward)
    protocols = [e["protocol"] for e in evals]
    first = protocols[0] if protocols else None
    cuts = sorted({min(int(e["episode"]), n) for e in evals if e["protocol"] == first})
    if not cuts or cuts[-1] < n:
        cuts.append(n)
    out: dict[str, list[Any]] = {k: [] for k in BLOCK_KEYS}
    lo = 0
    for hi in cuts:
        if hi <= lo:
            continue
        sl = slice(lo, hi)
        out["episode"].append(hi)
        out["step"].append(int(end_step[hi - 1]))
        out["episodes"].append(hi - lo)
        out["mean_reward"].append(float(reward[sl].mean()))
        out["success_rate"].append(float(success[sl].mean()))
        out["mean_length"].append(float(length[sl].mean()))
        out["seed_share"].append(float((start[sl] >= 0).mean()))
        lo = hi
    return out


def compact_record(run_id: str, result: Mapping[str, Any], commit: str | None
                   ) -> dict[str, Any]:
    """The record of a finished run (``result``: its ``symseed.run/1`` JSON)."""
    train = result.get("train") or {}
    evals = [dict(e) for e in result.get("eval", [])]
    ok = np.flatnonzero(np.asarray(train.get("episode_success", []), dtype=bool))
    first = None
    if len(ok):
        i = int(ok[0])
        first = {"episode": i + 1, "step": int(train["episode_end_step"][i])}
    visits = result.get("visits") or {}
    compact = {k: visits[k] for k in _VISIT_KEYS if isinstance(visits.get(k), (int, float))}
    coarse = coarse_visits(visits)
    if coarse is not None:
        compact["coarse"] = coarse
    return {
        "schema": SCHEMA,
        "run_id": run_id,
        # the commit the run itself recorded (run.json's versions), else the sweep's
        "commit": (result.get("versions") or {}).get("commit") or commit,
        "config": dict(result["config"]),
        "versions": dict(result.get("versions") or {}),
        "seeds": dict(result.get("seeds") or {}),
        "summary": dict(result.get("summary") or {}),
        "visits": compact,
        "eval": evals,
        "train_blocks": train_blocks(train, evals),
        "first_train_success": first,
    }


COARSE_BINS = 40


def coarse_visits(visits: Mapping[str, Any]) -> dict[str, Any] | None:
    """The visits of a run's grid over its first two variables, summed into blocks so that each
    axis has at most :data:`COARSE_BINS` bins (None for a grid of one variable)."""
    grid = visits.get("grid") or {}
    bins = [int(b) for b in grid.get("bins") or []]
    if len(bins) < 2:
        return None
    factor = [max(1, -(-b // COARSE_BINS)) for b in bins[:2]]
    shape = [-(-b // f) for b, f in zip(bins[:2], factor, strict=True)]
    dense = np.zeros(shape, dtype=np.int64)
    cells = np.asarray(visits.get("cells") or np.zeros((0, 2)), dtype=np.int64).reshape(-1, len(bins))
    counts = np.asarray(visits.get("counts") or [], dtype=np.int64)
    if len(counts):
        np.add.at(dense, (cells[:, 0] // factor[0], cells[:, 1] // factor[1]), counts)
    return {"names": list(grid["names"][:2]), "low": list(grid["low"][:2]),
            "high": list(grid["high"][:2]), "bins": shape, "counts": dense.ravel().tolist()}


def derived_record(twin: Mapping[str, Any], run_id: str, config: Mapping[str, Any]
                   ) -> dict[str, Any]:
    """The record of run ``run_id`` (``config``) made from the record of ``twin``, a run that
    differs from it only in ``base`` and whose base never acts (module docstring)."""
    from symseed.seeding.distribution import base_acts

    mine, theirs = dict(config), dict(twin["config"])
    if mine.get("base") == theirs.get("base") or \
            {**mine, "base": None} != {**theirs, "base": None}:
        raise ValueError(f"run {run_id!r} is not the other base's twin of {twin['run_id']!r}")
    if base_acts(float(mine["p_seed"]), str(mine.get("strategy", "symseed"))):
        raise ValueError(f"run {run_id!r}: its base acts (p_seed {mine['p_seed']!r}), "
                         "so it cannot share its twin's training")
    out = {k: v for k, v in twin.items() if k != "derived_from"}
    summary = {k: 0.0 if k.endswith("_seconds") else v for k, v in twin["summary"].items()}
    out.update(run_id=run_id, config=mine, derived_from=str(twin["run_id"]), summary=summary)
    return out


def write_record(records: Path, record: Mapping[str, Any]) -> Path:
    """Write a record atomically (a temporary file renamed into place), umask's mode."""
    records.mkdir(parents=True, exist_ok=True)
    path = record_path(records, str(record["run_id"]))
    data = gzip.compress(json.dumps(record, sort_keys=True, allow_nan=False).encode(), mtime=0)
    atomic_write(path, data)
    return path


def read_record(path: Path, run_id: str | None = None) -> dict[str, Any]:
    """A validated record (UsageError naming the file and the problem otherwise)."""
    where = f"run record {str(path)!r}"
    try:
        data = parse_json(_decompress(read_bytes(path, MAX_RECORD_BYTES)),
                          parse_constant=_no_constant)
    except FileNotFoundError:
        raise UsageError(f"{where}: no such file") from None
    except (OSError, EOFError, ValueError, zlib.error) as e:
        raise UsageError(f"{where}: damaged ({type(e).__name__}: {e})") from None
    return check_record(data, where, run_id)


#: the most a record may hold uncompressed: records are a few tens of KB (a 100K-episode run's
#: about 60 KB); a file that inflates past this is not one (a "zip bomb" would take the memory)
MAX_RECORD_BYTES = 64 * 2**20


def _decompress(data: bytes) -> bytes:
    """The gzip ``data`` inflated, at most :data:`MAX_RECORD_BYTES` (DocumentError beyond);
    EOFError, OSError (gzip.BadGzipFile) or zlib.error when it is damaged."""
    if data[:2] != b"\x1f\x8b":
        raise gzip.BadGzipFile("not a gzip file")
    out = bytearray()
    while data:
        inflate = zlib.decompressobj(16 + zlib.MAX_WBITS)  # one gzip member
        out += inflate.decompress(data, MAX_RECORD_BYTES + 1 - len(out))
        if len(out) > MAX_RECORD_BYTES:
            raise DocumentError(f"inflates past {MAX_RECORD_BYTES // 2**20} MB, which no record "
                                "does (a gzip bomb?)")
        if not inflate.eof:
            raise EOFError("Compressed file ended before the end-of-stream marker was reached")
        data = inflate.unused_data
    return bytes(out)


def check_record(data: object, where: str, run_id: str | None = None) -> dict[str, Any]:
    """``data`` if it is a valid record (UsageError starting with ``where`` otherwise)."""
    if (got := wrong_schema(data, SCHEMA)) is not None:
        raise UsageError(f"{where}: not a {SCHEMA} record ({got})")
    assert isinstance(data, dict)  # (wrong_schema checked it)
    if missing := missing_keys(data, _KEYS):
        raise UsageError(f"{where}: missing {missing}")
    if not isinstance(data["run_id"], str):
        raise UsageError(f"{where}: run_id must be text, got {data['run_id']!r}")
    if run_id is not None and data["run_id"] != run_id:
        raise UsageError(f"{where}: holds run {data['run_id']!r}, expected {run_id!r}")
    from symseed.agents import RunConfig

    for k in ("config", "versions", "seeds", "summary", "visits"):
        if not isinstance(data[k], dict):
            raise UsageError(f"{where}: {k} must be a mapping, got {type(data[k]).__name__}")
    try:
        RunConfig.from_dict(dict(data["config"]))
    except (UsageError, TypeError) as e:
        raise UsageError(f"{where}: bad config ({e})") from None
    problem = _problem(data)
    if problem:
        raise UsageError(f"{where}: {problem}")
    return data


def _no_constant(name: str) -> NoReturn:
    raise ValueError(f"non-finite number {name}")


def _problem(data: Mapping[str, Any]) -> str | None:
    """What is wrong with a record's sections (docs/schemas/record.schema.json), or None."""
    if any(v is not None and not isinstance(v, str) for v in data["versions"].values()):
        return "versions must map names to text or null"
    if data["commit"] is not None and not isinstance(data["commit"], str):
        return f"commit must be text or null, got {data['commit']!r}"
    seeds = data["seeds"]
    if not isinstance(seeds.get("cache_key", ""), (str, type(None))) or \
            any(k in seeds and not _count(seeds[k]) for k in ("partitions", "seeds")):
        return "seeds must hold integer counts (partitions, seeds) and a text cache_key"
    for k, v in data["summary"].items():
        if v is not None and not isinstance(v, (bool, int, float, str)):
            return f"summary.{k} must be a number, text or null, got {v!r}"
    for k in ("episodes", "env_steps"):
        if not _count(data["summary"].get(k)):
            return f"summary.{k} must be an integer >= 0, got {data['summary'].get(k)!r}"
    visits = data["visits"]
    if any(k in visits and not _finite(visits[k]) for k in _VISIT_KEYS):
        return "visit statistics must be numbers"
    if "coarse" in visits and not _coarse_ok(visits["coarse"]):
        return "visits.coarse must hold names, low, high, two bins and their counts"
    evals = data["eval"]
    if not isinstance(evals, list) or not evals:
        return "eval must be a non-empty list of evaluation points"
    for e in evals:
        if not isinstance(e, dict) or any(k not in e for k in _EVAL_KEYS):
            return f"an evaluation point lacks one of {', '.join(_EVAL_KEYS)}"
        if e["protocol"] not in ("standard", "paper10"):
            return f"an evaluation point has protocol {e['protocol']!r}"
        if not (_count(e["episode"]) and _count(e["step"])):
            return "an evaluation point's episode and step must be integers >= 0"
        if not all(_finite(e[k]) for k in ("mean_reward", "min_reward", "max_reward", "n",
                                           "success_rate") if k in e):
            return "an evaluation point holds a value that is not a finite number"
        if not 0.0 <= e["success_rate"] <= 1.0:
            return f"an evaluation point has success rate {e['success_rate']!r}"
    blocks = data["train_blocks"]
    if not isinstance(blocks, dict) or any(not isinstance(blocks.get(k), list)
                                           for k in BLOCK_KEYS):
        return f"train_blocks must hold the lists {', '.join(BLOCK_KEYS)}"
    if len({len(blocks[k]) for k in BLOCK_KEYS}) != 1:
        return "train_blocks lists differ in length"
    if not all(_count(v) for k in ("episode", "step", "episodes") for v in blocks[k]) or \
            not all(_finite(v) for k in BLOCK_KEYS for v in blocks[k]):
        return "train_blocks must hold finite numbers (integer episodes and steps)"
    derived = data.get("derived_from")
    if derived is not None and (not isinstance(derived, str) or derived == data["run_id"]):
        return f"derived_from must name another run, got {derived!r}"
    first = data["first_train_success"]
    if first is not None and not (isinstance(first, dict) and _count(first.get("episode"))
                                  and _count(first.get("step"))):
        return "first_train_success must be null or hold an integer episode and step"
    return None


def _count(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _coarse_ok(g: object) -> bool:
    if not isinstance(g, dict) or any(not isinstance(g.get(k), list)
                                      for k in ("names", "low", "high", "bins", "counts")):
        return False
    bins = g["bins"]
    return (len(bins) == 2 and all(_count(b) and b >= 1 for b in bins)
            and len(g["names"]) == len(g["low"]) == len(g["high"]) == 2
            and all(_finite(x) for x in g["low"] + g["high"])
            and len(g["counts"]) == bins[0] * bins[1] and all(_count(c) for c in g["counts"]))


def _finite(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
