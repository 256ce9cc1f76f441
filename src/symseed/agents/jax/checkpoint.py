"""Checkpoints of a JAX program between its chunks, so that a long group of runs (Mountain Car
Continuous TD3 trains for hours) resumes where it stopped when its process is killed.

A checkpoint is a folder ``DIR/<key>/`` of two files, each written atomically:

    state.npz     the leaves of the training state (every lane), in ``jax.tree`` order
    meta.json     schema ``symseed.jax-checkpoint/1``: the group's key, the chunks done, the
                  seconds trained so far, the SHA-256 of state.npz, and each run's records so
                  far (training log, visit counts, evaluations, steps)

``key`` is a digest of everything the group's results depend on (the program's inputs and the
package versions, commit included), so a checkpoint is only ever resumed by the same program of
the same code. A checkpoint that does not match (another key, a state of other shapes, a file
damaged or cut short) is not used: :func:`load` says why in one line and training starts from
the beginning. A resumed group gives the same results, bit for bit, as one never stopped (the
state holds every random key; pinned by ``tests/agents/test_jax_checkpoint.py``).
"""

from __future__ import annotations

import hashlib
import io
import json
import shutil
import sys
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from symseed.io import DocumentError, atomic_write, parse_json, read_bytes, read_text

SCHEMA = "symseed.jax-checkpoint/1"
STATE_FILE = "state.npz"
META_FILE = "meta.json"
#: the most a checkpoint's state may hold (a replay buffer of 1M steps x 16 lanes fits)
MAX_STATE_BYTES = 8 * 2**30
#: seconds of training between two checkpoints
EVERY_SECONDS = 600.0


@dataclass(frozen=True)
class Resumed:
    """What a checkpoint gives back: the state's leaves, the chunks done, the seconds trained
    and each run's records (as :func:`save` wrote them)."""

    leaves: list[np.ndarray]
    chunks_done: int
    seconds: float
    records: list[dict[str, Any]]


def group_key(parts: Any) -> str:
    """The digest of a group's identity (``parts``: plain data, arrays as lists)."""
    text = json.dumps(parts, sort_keys=True, default=_plain)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return {"dtype": str(v.dtype), "shape": list(v.shape),
                "sha256": hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest()}
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    raise TypeError(f"not plain data: {type(v).__name__}")


def save(folder: Path, key: str, leaves: list[np.ndarray], chunks_done: int, seconds: float,
         records: list[dict[str, Any]]) -> None:
    """Write the checkpoint of a group (state first: the meta that names it comes last)."""
    folder.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    arrays: dict[str, Any] = {f"leaf_{i}": np.asarray(x) for i, x in enumerate(leaves)}
    np.savez(buf, **arrays)
    data = buf.getvalue()
    atomic_write(folder / STATE_FILE, data, what="checkpoint")
    meta = {"schema": SCHEMA, "key": key, "chunks_done": chunks_done, "seconds": seconds,
            "leaves": len(leaves), "state_sha256": hashlib.sha256(data).hexdigest(),
            "records": records}
    atomic_write(folder / META_FILE, json.dumps(meta, allow_nan=False), what="checkpoint")


def load(folder: Path, key: str, template: list[np.ndarray], runs: int | None = None,
         check_record: Callable[[dict[str, Any]], object] | None = None) -> Resumed | None:
    """The checkpoint in ``folder`` if it is this group's (``key``), its state has the shapes
    and dtypes of ``template`` (a fresh state's leaves), it holds the records of ``runs`` runs
    and ``check_record`` (raising ValueError, KeyError or TypeError) accepts each; None if
    there is none, and None with one line on stderr if there is one that cannot be used."""
    if not (folder / META_FILE).exists():
        return None
    try:
        resumed = _read(folder, key, template, runs)
        for r in resumed.records:
            if check_record is not None:
                check_record(r)
        return resumed
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as e:
        print(f"symseed: checkpoint {str(folder)!r} not used, training from the start: {e}",
              file=sys.stderr, flush=True)
        return None


def _read(folder: Path, key: str, template: list[np.ndarray], runs: int | None) -> Resumed:
    meta = parse_json(read_text(folder / META_FILE))
    if not isinstance(meta, dict) or meta.get("schema") != SCHEMA:
        raise DocumentError(f"not a {SCHEMA} file")
    if meta.get("key") != key:
        raise DocumentError("made by another program (its key differs)")
    data = read_bytes(folder / STATE_FILE, MAX_STATE_BYTES)
    if hashlib.sha256(data).hexdigest() != meta.get("state_sha256"):
        raise DocumentError(f"{STATE_FILE} is not the state its {META_FILE} names")
    with np.load(io.BytesIO(data), allow_pickle=False) as npz:
        leaves = [npz[f"leaf_{i}"] for i in range(len(template))]
        if len(npz.files) != len(template):
            raise DocumentError(f"{len(npz.files)} state leaves, the program has {len(template)}")
    for i, (got, want) in enumerate(zip(leaves, template)):
        if got.shape != want.shape or got.dtype != want.dtype:
            raise DocumentError(f"state leaf {i} is {got.dtype}{list(got.shape)}, the program's "
                                f"is {want.dtype}{list(want.shape)}")
    chunks, seconds, records = meta["chunks_done"], meta["seconds"], meta["records"]
    if not (isinstance(chunks, int) and chunks >= 1 and isinstance(seconds, (int, float))
            and isinstance(records, list) and all(isinstance(r, dict) for r in records)):
        raise DocumentError("chunks_done, seconds or records are not what they should be")
    if runs is not None and len(records) != runs:
        raise DocumentError(f"records of {len(records)} runs, the group has {runs}")
    return Resumed(leaves, chunks, float(seconds), records)


def remove(folder: Path) -> None:
    shutil.rmtree(folder, ignore_errors=True)
