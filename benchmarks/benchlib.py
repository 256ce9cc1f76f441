"""What the benchmarks share: the machine's facts (CPU, memory, versions, git state), the load
other processes put on it (:class:`Contention`), timing, result files, number formats, and step
functions generated as modules.

The benchmark scripts import it by name (``benchmarks/`` is on the path of a script run from it);
scripts loaded by path elsewhere load it by path too (``finite_grid.py``).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import importlib.metadata
import importlib.util
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import symseed
from symseed.targets import import_file

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
LINEAR_SLOPE_MAX = 1.15  # log-log slope of time vs paths that still counts as linear


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- environment facts


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def _mem_total_gib() -> float | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                return round(int(line.split()[1]) / 1024 / 1024, 1)
    except OSError:
        pass
    return None


def machine_info() -> dict[str, Any]:
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "memory_gib": _mem_total_gib(),
        "python": sys.version.split()[0],
        "python_implementation": platform.python_implementation(),
        "env": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS")},
    }


def package_versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in ("symseed", "z3-solver", "cvc5", "numpy", "scipy", "mpmath", "gymnasium", "rich",
                 "crosshair-tool"):
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_info(commit_label: str | None = None) -> dict[str, Any]:
    """The git state of the checkout that the imported symseed package lives in (which is not
    necessarily this file's: PYTHONPATH=/some/export/src measures another tree)."""
    pkg_dir = Path(symseed.__file__).resolve().parent
    top = pkg_dir.parent.parent if pkg_dir.parent.name == "src" else pkg_dir.parent

    def git(*args: str) -> str | None:
        try:
            return subprocess.run(["git", *args], cwd=top, capture_output=True, text=True,
                                  timeout=10, check=True).stdout
        except (OSError, subprocess.SubprocessError):
            return None

    info: dict[str, Any] = {"symseed_imported_from": str(pkg_dir), "commit_label": commit_label}
    head = git("rev-parse", "HEAD")
    if head is None:
        info.update({"commit": commit_label, "src_dirty": None,
                     "note": "symseed was imported from a tree that is not a git checkout"
                             + (f"; labelled {commit_label!r} by --commit-label" if commit_label else "")})
        return info
    dirty = git("status", "--porcelain", "--", "src", "examples") or ""
    diff = git("diff", "HEAD", "--", "src", "examples") if dirty.strip() else None
    info.update({"commit": head.strip(), "describe": (git("log", "-1", "--format=%h %s") or "").strip(),
                 "src_dirty": bool(dirty.strip()),
                 "src_changed_files": [l.strip() for l in dirty.splitlines() if l.strip()],
                 "src_diff_sha1": hashlib.sha1(diff.encode()).hexdigest() if diff else None})
    return info


# --------------------------------------------------------------------------- helpers


class Contention:
    """How many cores *other* processes kept busy during a section: the machine's busy CPU time
    (/proc/stat) minus this process's and its reaped children's (os.times), over wall time. The
    benchmarks assume an otherwise idle machine; a section with more than ~0.2 cores of other load
    is flagged in the Markdown."""

    HZ = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100

    @staticmethod
    def _busy() -> float | None:
        try:
            f = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
        except (OSError, ValueError, IndexError):
            return None
        # user nice system idle iowait irq softirq steal ...
        return (f[0] + f[1] + f[2] + f[5] + f[6] + (f[7] if len(f) > 7 else 0)) / Contention.HZ

    @staticmethod
    def _own() -> float:
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system

    def __init__(self, wait_budget: float = 0.0) -> None:
        self.sections: dict[str, dict[str, Any]] = {}
        self.wait_left = wait_budget
        self.waited = 0.0

    def busy_now(self, seconds: float = 1.0) -> float | None:
        """Cores busy over the next ``seconds`` (this process sleeps meanwhile)."""
        b0 = self._busy()
        time.sleep(seconds)
        b1 = self._busy()
        return None if b0 is None or b1 is None else (b1 - b0) / seconds

    def wait_idle(self, name: str, threshold: float = 0.15) -> float:
        """Waits (within what is left of the --wait-idle budget) until other processes leave the
        machine idle. Returns the seconds waited."""
        t0 = time.perf_counter()
        if self.wait_left <= 0:
            return 0.0
        announced = False
        while self.wait_left > 0:
            b = self.busy_now(1.0)
            self.wait_left -= 1.0
            if b is None or b < threshold:
                break
            if not announced:
                log(f"{name}: waiting for the machine to be idle ({b:.2f} cores busy; "
                    f"{self.wait_left:.0f} s of --wait-idle left)")
                announced = True
        dt = time.perf_counter() - t0
        self.waited += dt
        return dt

    @contextlib.contextmanager
    def section(self, name: str):
        waited = self.wait_idle(name)
        b0, o0, w0 = self._busy(), self._own(), time.perf_counter()
        la0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        try:
            yield
        finally:
            b1, o1, w1 = self._busy(), self._own(), time.perf_counter()
            wall = w1 - w0
            other = None
            if b0 is not None and b1 is not None and wall > 0:
                other = max((b1 - b0) - (o1 - o0), 0.0) / wall
            self.sections[name] = {"wall_s": round(wall, 3),
                                   "other_load_cores": None if other is None else round(other, 3),
                                   "loadavg_1min_at_start": la0, "waited_for_idle_s": round(waited, 1)}
            if other is not None and other > 0.2:
                log(f"WARNING: {name}: other processes kept {other:.2f} cores busy: timings are perturbed")

    def flagged(self, threshold: float = 0.2) -> dict[str, float]:
        return {k: v["other_load_cores"] for k, v in self.sections.items()
                if v["other_load_cores"] is not None and v["other_load_cores"] > threshold}


def timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def timed_cpu(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    """(wall seconds, this process's CPU seconds, result) of ``fn()``: the CPU time is the
    steadier of the two when other processes share the cores."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def warm_then_timed(fn: Callable[[], Any], n: int,
                    on_run: Callable[[int, float, Any], None] | None = None
                    ) -> tuple[list[float], list[Any]]:
    """One untimed warm-up call of ``fn``, then ``n`` timed ones: their seconds and results
    (``on_run(i, seconds, result)`` after each)."""
    fn()
    times, results = [], []
    for i in range(n):
        t, r = timed(fn)
        times.append(t)
        results.append(r)
        if on_run is not None:
            on_run(i, t, r)
    return times, results


def bench_parser(doc: str, n_help: str, out: Path) -> argparse.ArgumentParser:
    """The options every benchmark takes: ``-n`` timed runs, ``--label`` and ``--out``."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("-n", type=int, default=3, help=n_help)
    ap.add_argument("--label", default="this tree")
    ap.add_argument("--out", default=str(out))
    return ap


def summary(times: list[float]) -> dict[str, Any]:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "runs_s": [round(t, 4) for t in times]}


def write_results(out: str | Path, label: str, rows: list[Any], cont: Any,
                  markdown: Any, extra: dict[str, Any] | None = None) -> str:
    """Write a benchmark's results as JSON at ``out`` (label, rows, machine, versions, git,
    date, contention, and the fields of ``extra``) and its ``markdown(results)`` beside it
    (``.md``); return the markdown."""
    res = {**(extra or {}), "label": label, "rows": rows, "machine": machine_info(),
           "versions": package_versions(), "git": git_info(),
           "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "contention": {"sections": cont.sections, "flagged": cont.flagged()}}
    path = Path(out)
    path.write_text(json.dumps(res, indent=1, default=str) + "\n")
    md = str(markdown(res))
    path.with_suffix(".md").write_text(md)
    return md


def perturbed_note(contention: dict, deterministic: str) -> list[str]:
    """The lines that flag a benchmark's sections run while other processes kept cores busy
    (``contention``: ``{"flagged": {section: cores}, "sections": [...]}``); none if no section
    was perturbed. ``deterministic``: what the reader can still trust (counts, not timings)."""
    flagged = contention["flagged"]
    if not flagged:
        return []
    return ["", f"**Perturbed**: other processes kept up to {max(flagged.values()):.2f} cores busy "
            f"during {len(flagged)} of {len(contention['sections'])} sections; {deterministic}."]


def fmt_s(t: float | None) -> str:
    if t is None:
        return "—"
    if t < 1:
        return f"{t * 1000:.0f} ms"
    return f"{t:.2f} s"


def fmt_range(s: dict[str, Any]) -> str:
    return f"{fmt_s(s['median_s'])} ({fmt_s(s['min_s'])}–{fmt_s(s['max_s'])})"


def fmt_ratio(x: float | None) -> str:
    if x is None:
        return "—"
    if math.isinf(x):
        return "∞"
    return f"{x:,.0f}×" if x >= 10 else f"{x:.1f}×"


def spread(values: list[int]) -> str:
    lo, hi = min(values), max(values)
    return str(lo) if lo == hi else f"{statistics.median(values):g} ({lo}–{hi})"


def result_counts(r: Any) -> dict[str, Any]:
    return {"partitions": len(r.partitions), "unknown": len(r.unknown), "infeasible": r.infeasible,
            "truncated": r.truncated, "complete": r.complete,
            "statuses": dict(Counter(p.status for p in r.partitions)), "stats": r.stats.to_json()}


def bin_path(name: str) -> str | None:
    """A console script of this venv (next to the interpreter), else one on PATH."""
    p = Path(sys.executable).parent / name
    if p.exists():
        return str(p)
    return shutil.which(name)


# --------------------------------------------------------------------------- generated step functions


class GeneratedModules:
    """Step functions written as source to a temporary folder and imported as real modules, so
    that ``fn.__globals__`` is a module namespace."""

    def __init__(self) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="symseed-bench-")
        self.names: list[str] = []

    def load(self, name: str, source: str) -> Callable[..., Any]:
        path = Path(self._dir.name) / f"{name}.py"
        path.write_text(source)
        mod = import_file(path, name)
        self.names.append(name)
        return mod.step

    def close(self) -> None:
        for n in self.names:
            sys.modules.pop(n, None)
        self._dir.cleanup()


def loglog_fit(xs: list[float], ys: list[float]) -> dict[str, float]:
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = statistics.fmean(lx), statistics.fmean(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    sxy = sum((a - mx) * (b - my) for a, b in zip(lx, ly))
    slope = sxy / sxx
    icpt = my - slope * mx
    ss_res = sum((b - (icpt + slope * a)) ** 2 for a, b in zip(lx, ly))
    ss_tot = sum((b - my) ** 2 for b in ly)
    return {"slope": slope, "r2": 1 - ss_res / ss_tot if ss_tot > 0 else 1.0}
