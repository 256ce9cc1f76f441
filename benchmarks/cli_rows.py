"""The ``symseed partition`` CLI as a subprocess, whole process: interpreter start, imports,
analysis, table (benchmarks/README.md, "CLI rows"). Part of ``run.py``."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

from benchlib import ROOT, bin_path, log, summary


def bench_cli(label: str, args: list[str], n: int) -> dict[str, Any]:
    exe = bin_path("symseed")
    cmd = [exe] if exe else [sys.executable, "-m", "symseed.cli"]
    times: list[float] = []
    stats: dict[str, Any] | None = None
    rc: int | None = None
    with tempfile.TemporaryDirectory() as d:
        js = os.path.join(d, "out.json")
        full = cmd + ["partition", *args, "--no-progress", "--json", js]
        for _ in range(n):
            t0 = time.perf_counter()
            p = subprocess.run(full, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True, timeout=300)
            times.append(time.perf_counter() - t0)
            rc = p.returncode
            if p.returncode not in (0,):
                log(f"cli {label}: exit {p.returncode}: {p.stderr.strip()[-500:]}")
            if os.path.exists(js):
                with open(js) as f:
                    d_ = json.load(f)
                stats = {"partitions": len(d_["partitions"]), "unknown": len(d_["unknown"]),
                         "infeasible": d_["infeasible"], "truncated": d_["truncated"],
                         "stats": d_["stats"]}
        log(f"cli {label}: {statistics.median(times):.3f} s median of {n}")
    return {"label": label, "command": " ".join(["symseed", "partition", *args]), "n": n,
            "exit_code": rc, **summary(times), **(stats or {})}
