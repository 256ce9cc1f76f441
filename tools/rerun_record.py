"""Re-do a committed run from its record with ``symseed train --config`` and compare.

    python tools/rerun_record.py RECORDS_DIR [--pick SEED | --run RUN_ID] [--only GLOB]

Picks a run (at random with ``--pick``'s seed, or the one ``--run`` names) from a folder of
``symseed.record/1`` files, writes its configuration to a temporary YAML file, runs
``symseed train --config`` on it in a subprocess, and compares the new ``run.json`` with the
record: every field of the summary (wall times and a JAX cell's batch fields excepted: they are
measurements, not results), every evaluation row, and the record's visit statistics, training
blocks and first success (the re-run's run.json compacted as the sweep compacts it). Prints each
mismatch and exits 1 if there is one, else prints what it compared and exits 0; a missing or
damaged input is one line on stderr, exit 2. A JAX record is re-run alone, outside the vmapped
cell that made it: equality then also shows that a run's results do not depend on its batch.

XLA compiles the JAX learners for the host CPU, its model and not only its instruction set, so a
JAX record made on another CPU differs here in its last bits, and then in its learning.
``--emulate MODEL`` re-runs it under QEMU's user-mode emulation of that CPU model
(``qemu-x86_64-static -cpu MODEL``, Debian's qemu-user-static; ``-cpu help`` lists the
models), about 30 times slower (docs/results/paper-budget/cpu-reproducibility.md: which records
were checked that way, and how).
"""

from __future__ import annotations

import argparse
import fnmatch
import gzip
import json
import math
import random
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, NoReturn

import yaml

#: summary fields that measure the machine, not the run
MEASUREMENTS = ("wall_seconds", "batch_wall_seconds", "batch_compile_seconds", "batch_runs")


def _fail(message: str) -> NoReturn:
    print(f"rerun_record: {message}", file=sys.stderr)
    raise SystemExit(2)


def _load(path: Path) -> dict:
    try:
        return json.loads(gzip.decompress(path.read_bytes()))
    except (OSError, ValueError) as e:
        _fail(f"{str(path)!r} is not a readable record ({e})")


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def compare(record: dict, rerun: dict) -> list[str]:
    """The differences between a record and the run.json of its re-run."""
    from symseed.experiments.records import compact_record

    rerun_record = compact_record(record["run_id"], rerun, None)
    diffs = []
    old = {k: v for k, v in record["summary"].items() if k not in MEASUREMENTS}
    new = {k: v for k, v in rerun["summary"].items() if k not in MEASUREMENTS}
    for key in sorted(set(old) | set(new)):
        if not _same(old.get(key), new.get(key)):
            diffs.append(f"summary.{key}: record {old.get(key)!r}, re-run {new.get(key)!r}")
    if len(record["eval"]) != len(rerun["eval"]):
        diffs.append(f"eval: {len(record['eval'])} rows in the record, {len(rerun['eval'])} "
                     "in the re-run")
    for i, (a, b) in enumerate(zip(record["eval"], rerun["eval"])):
        for key in sorted(set(a) | set(b)):
            if not _same(a.get(key), b.get(key)):
                diffs.append(f"eval[{i}].{key}: record {a.get(key)!r}, re-run {b.get(key)!r}")
    for key in RESULT_PARTS:
        if key in record and not _same_tree(record[key], rerun_record.get(key)):
            diffs.append(f"{key}: record {_short(record[key])}, re-run "
                         f"{_short(rerun_record.get(key))}")
    return diffs


#: the parts of a record besides summary and evaluations that the re-run must reproduce
RESULT_PARTS = ("visits", "train_blocks", "first_train_success")


def _same_tree(a: object, b: object) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_tree(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_tree(x, y) for x, y in zip(a, b))
    return _same(a, b)


def _short(value: object) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= 120 else text[:117] + "..."


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("records", type=Path)
    which = ap.add_mutually_exclusive_group()
    which.add_argument("--pick", type=int, default=0, help="seed of the random pick (default 0)")
    which.add_argument("--run", help="the run id to re-do")
    ap.add_argument("--only", default="*", help="pick among the run ids matching this glob")
    ap.add_argument("--symseed", default=str(Path(sys.executable).with_name("symseed")),
                    help="the symseed command (default: beside this Python)")
    ap.add_argument("--emulate", metavar="MODEL",
                    help="re-run under QEMU's emulation of this x86-64 CPU model "
                         "(qemu-x86_64-static -cpu MODEL; about 30x slower)")
    a = ap.parse_args()
    prefix = emulation_prefix(a.emulate, shutil.which("qemu-x86_64-static")) if a.emulate else []
    if not a.records.is_dir():
        _fail(f"{str(a.records)!r} is not a folder of records")
    paths = sorted(p for p in a.records.glob("*.json.gz")
                   if fnmatch.fnmatchcase(p.name[:-len(".json.gz")], a.only))
    if a.run is not None:
        paths = [p for p in paths if p.name == f"{a.run}.json.gz"]
        if not paths:
            _fail(f"no record of run {a.run!r} in {str(a.records)!r}")
        path = paths[0]
    else:
        if not paths:
            _fail(f"no record matching {a.only!r} in {str(a.records)!r}")
        path = random.Random(a.pick).choice(paths)
    record = _load(path)
    with tempfile.TemporaryDirectory(prefix="rerun-") as tmp:
        config = Path(tmp) / "config.yaml"
        config.write_text(yaml.safe_dump(record["config"], sort_keys=True))
        out = Path(tmp) / "run"
        done = subprocess.run([*prefix, a.symseed, "train", "--config", str(config), "--out", str(out),
                               "--no-progress"], capture_output=True, text=True)
        if done.returncode != 0:
            print(done.stderr, file=sys.stderr)
            _fail(f"symseed train --config exited {done.returncode} for {record['run_id']}")
        rerun = json.loads((out / "run.json").read_text())
    diffs = compare(record, rerun)
    print(f"{record['run_id']} (record of commit {record.get('commit')}): re-run with "
          f"symseed train --config; compared {len(record['summary'])} summary fields and "
          f"{len(record['eval'])} evaluation rows"
          + "".join(f", {k}" for k in RESULT_PARTS if k in record)
          + (f"; under QEMU's emulation of a {a.emulate} CPU" if a.emulate else ""))
    for d in diffs:
        print(f"  MISMATCH {d}")
    note = None if a.emulate else cpu_note(record, (rerun.get("versions") or {}).get("cpu"))
    if note:
        print(f"  note: {note}")
    print("identical final metrics and evaluations" if not diffs else f"{len(diffs)} mismatches")
    return 1 if diffs else 0


def emulation_prefix(model: str, qemu: str | None) -> list[str]:
    """The command that runs symseed under QEMU's emulation of CPU ``model``: the emulator,
    its CPU model and this Python (the symseed script is Python code, run by the emulated
    interpreter). Exits 2 in one line when the emulator is missing or the model unknown."""
    if qemu is None:
        _fail("--emulate needs qemu-x86_64-static on PATH (Debian's package qemu-user-static)")
    models = subprocess.run([qemu, "-cpu", "help"], capture_output=True, text=True).stdout
    known = {line.split()[1] for line in models.splitlines() if len(line.split()) > 1}
    if model not in known:
        _fail(f"--emulate {model!r} is not a CPU model of {qemu} (see {qemu} -cpu help)")
    return [qemu, "-cpu", model, sys.executable]


def cpu_note(record: dict[str, Any], here: str | None) -> str | None:
    """Why a JAX record may not re-do bit for bit on this machine (XLA compiles for the host
    CPU), or None: the record is no JAX run, or it names this CPU."""
    if (record.get("config") or {}).get("impl") != "jax":
        return None
    made = (record.get("versions") or {}).get("cpu")
    if made is not None and made == here:
        return None
    where = f"on another CPU ({made})" if made else "on a CPU it does not name"
    return (f"the record was made {where}, this is {here}: XLA compiles the JAX learners for "
            "the host CPU, so its last bits, and then the learning, may differ (--emulate MODEL "
            "re-runs it under an emulated CPU)")


if __name__ == "__main__":
    raise SystemExit(main())
