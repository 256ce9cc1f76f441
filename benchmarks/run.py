"""symseed benchmarks: speed, measured here and never in the tests.

    .venv/bin/python benchmarks/run.py [--quick] [--out benchmarks/results.json] [--cprofile]

One run measures, in this order and one thing at a time (nothing runs concurrently with a timed
section):

1. Safari Car (examples/safari.py:step, all three actions) through ``symseed.partition``:
   median/min/max wall time of N runs after one warm-up; partitions, unknown, solver calls.
2. The same analysis and the three classic-control environments through the ``symseed`` CLI as a
   subprocess (whole process: interpreter start, imports, analysis, table).
3. The baseline, CrossHair's ``crosshair cover --coverage_type=path`` on the same step function
   (benchmarks/crosshair_safari.py), as subprocesses: the inputs it produced, how many are out of
   bounds / NaN / inf, and how many distinct symseed partitions the in-bounds ones hit.
4. Scaling: generated step functions with exactly 2**k feasible paths, k = 4..12 (..10 with
   --quick), with a log-log fit of time against paths.
5. Gymnasium CartPole-v1, MountainCar-v0, Pendulum-v1 through ``env_target`` + ``run_analysis``.
6. Where the time goes: exclusive wall time per engine component (instrumented re-runs, not part of
   the timings above).

Prints Markdown tables and writes JSON (machine, package versions, date, git commit, every
number) plus the same Markdown next to it (``.md``).
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import cProfile
import datetime as _dt
import hashlib
import importlib.metadata
import importlib.util
import io
import json
import math
import os
import platform
import pstats
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SAFARI_FILE = ROOT / "examples" / "safari.py"

SAFARI_STATE = {"p": (-1.2, 2.4), "v": (-0.07, 0.07)}
SAFARI_ACTION = {"a": [0, 1, 2]}
SAFARI_CLI_ARGS = ["--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07", "--action", "a=0,1,2"]
ENVS = ["CartPole-v1", "MountainCar-v0", "Pendulum-v1"]

# Targets of the brief: Safari < 1 s (aim 0.3 s); scaling linear and >= 300 validated paths/s
# (aim 1,000).
SAFARI_TARGET_S, SAFARI_AIM_S = 1.0, 0.3
MIN_PATHS_PER_S, AIM_PATHS_PER_S = 300.0, 1000.0
LINEAR_SLOPE_MAX = 1.15  # log-log slope of time vs paths that still counts as linear

import symseed  # noqa: E402
from symseed.partitioning import Partition, run_analysis  # noqa: E402
from symseed.targets import env_target, load_function  # noqa: E402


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


def summary(times: list[float]) -> dict[str, Any]:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "runs_s": [round(t, 4) for t in times]}


def write_results(out: str | Path, label: str, rows: list[Any], cont: Any,
                  markdown: Any) -> str:
    """Write a benchmark's results as JSON at ``out`` (label, rows, machine, versions, git,
    date, contention) and its ``markdown(results)`` beside it (``.md``); return the markdown."""
    res = {"label": label, "rows": rows, "machine": machine_info(),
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


# --------------------------------------------------------------------------- 1. Safari Car (API)


def load_safari() -> Callable[..., Any]:
    return load_function(f"{SAFARI_FILE}:step")


def bench_safari(n: int) -> tuple[dict[str, Any], Any]:
    step = load_safari()

    def once():
        return symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION)

    log("safari: warm-up")
    once()
    times, results = [], []
    for i in range(n):
        t, r = timed(once)
        times.append(t)
        results.append(r)
        log(f"safari: run {i + 1}/{n}: {t:.3f} s, {len(r.partitions)} partitions, "
            f"{r.stats.solver_calls} solver calls")
    last = results[-1]
    out = {
        "target": "examples/safari.py:step",
        "state": {k: list(v) for k, v in SAFARI_STATE.items()},
        "action": SAFARI_ACTION,
        "n": n,
        "warmup": 1,
        **summary(times),
        **result_counts(last),
        "partitions_per_run": [len(r.partitions) for r in results],
        "unknown_per_run": [len(r.unknown) for r in results],
        "solver_calls_per_run": [r.stats.solver_calls for r in results],
        "concolic_runs_per_run": [r.stats.runs for r in results],
        "partitions_per_s": len(last.partitions) / statistics.median(times),
        "target_s": SAFARI_TARGET_S,
        "aim_s": SAFARI_AIM_S,
        "meets_target": statistics.median(times) < SAFARI_TARGET_S,
        "meets_aim": statistics.median(times) <= SAFARI_AIM_S,
        "consistent": len({(len(r.partitions), len(r.unknown)) for r in results}) == 1,
    }
    return out, last


# --------------------------------------------------------------------------- 2. CLI (subprocess)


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


# --------------------------------------------------------------------------- 3. CrossHair


SAFARI_BOUNDS = {"p": (-1.2, 2.4), "v": (-0.07, 0.07)}


def _parse_inputs(text: str) -> list[dict[str, Any]]:
    """Lines of ``--example_output_format=arg_dictionary``: ``{"p": 1.6, "v": float("inf"), "a": 0}``."""
    out = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("{"):
            continue
        tree = ast.parse(line, mode="eval")
        # Only literals and float("...") calls: evaluate in a namespace that holds nothing else.
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id == "float"):
                raise ValueError(f"unexpected CrossHair output: {line!r}")
        out.append(eval(compile(tree, "<crosshair>", "eval"), {"__builtins__": {}, "float": float}))
    return out


def _is_finite_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def classify_inputs(inputs: list[dict[str, Any]], safari_result: Any) -> dict[str, Any]:
    clf = safari_result.classifier()
    nonfinite = oob = 0
    hit: Counter[int] = Counter()
    unknown = missed = 0
    rows = []
    for inp in inputs:
        p, v, a = inp.get("p"), inp.get("v"), inp.get("a")
        row: dict[str, Any] = {"input": {k: (x if _is_finite_number(x) else repr(x)) for k, x in inp.items()}}
        if not all(_is_finite_number(x) for x in (p, v, a)):
            nonfinite += 1
            row["class"] = "nan/inf"
        elif not (SAFARI_BOUNDS["p"][0] <= p <= SAFARI_BOUNDS["p"][1]
                  and SAFARI_BOUNDS["v"][0] <= v <= SAFARI_BOUNDS["v"][1] and a in SAFARI_ACTION["a"]):
            oob += 1
            row["class"] = "out of bounds"
        else:
            part = clf.classify({"p": float(p), "v": float(v)}, {"a": int(a)})
            if isinstance(part, Partition):
                hit[part.id] += 1
                row["class"] = "partition"
                row["partition"] = part.id
            elif part == "unknown":
                unknown += 1
                row["class"] = "unknown"
            else:
                missed += 1
                row["class"] = "missed by symseed"
        rows.append(row)
    return {"inputs": len(inputs), "nan_inf": nonfinite, "out_of_bounds": oob,
            "in_bounds": len(inputs) - nonfinite - oob, "distinct_partitions": len(hit),
            "partition_ids": sorted(hit), "in_unknown": unknown, "missed_by_symseed": missed,
            "rows": rows}


def run_crosshair(target: str, budget: float | None, hard_timeout: float,
                  safari_result: Any) -> dict[str, Any]:
    exe = bin_path("crosshair")
    args = ["cover", "--coverage_type=path", "--example_output_format=arg_dictionary"]
    if budget is not None:
        args.append(f"--per_condition_timeout={budget:g}")
    label = f"crosshair {' '.join(args[:2])}{'' if budget is None else f' --per_condition_timeout={budget:g}'} crosshair_safari.{target}"
    base: dict[str, Any] = {"target": f"benchmarks/crosshair_safari.py:{target}", "budget_s": budget,
                            "command": label, "hard_timeout_s": hard_timeout}
    if exe is None:
        return {**base, "skipped": "crosshair is not installed (pip install crosshair-tool)"}
    log(f"crosshair: {label} (hard limit {hard_timeout:g} s)")
    t0 = time.perf_counter()
    try:
        p = subprocess.run([exe, *args, f"crosshair_safari.{target}"], cwd=HERE, capture_output=True,
                           text=True, timeout=hard_timeout)
        wall = time.perf_counter() - t0
        killed = False
        stdout, stderr, rc = p.stdout, p.stderr, p.returncode
    except subprocess.TimeoutExpired as e:
        wall = time.perf_counter() - t0
        killed = True
        stdout = (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        stderr = (e.stderr or b"").decode() if isinstance(e.stderr, bytes) else (e.stderr or "")
        rc = None
    inputs = _parse_inputs(stdout)
    cls = classify_inputs(inputs, safari_result)
    log(f"crosshair: {wall:.2f} s, {cls['inputs']} inputs, {cls['nan_inf']} nan/inf, "
        f"{cls['out_of_bounds']} out of bounds, {cls['distinct_partitions']} distinct partitions"
        + (" (killed)" if killed else ""))
    return {**base, "wall_s": wall, "exit_code": rc, "killed": killed,
            "stderr_tail": stderr.strip()[-400:], **cls,
            "distinct_partitions_per_s": cls["distinct_partitions"] / wall if wall > 0 else None,
            "inputs_per_s": cls["inputs"] / wall if wall > 0 else None}


# --------------------------------------------------------------------------- 4. scaling


def source_independent(k: int) -> tuple[str, dict[str, tuple[float, float]]]:
    """k real variables, k independent branches: 2**k paths, every one feasible; the return value
    is the bitmask of taken branches, so the 2**k witnesses must return 2**k distinct values."""
    xs = [f"x{i}" for i in range(k)]
    lines = [f"def step({', '.join(xs)}):", "    n = 0"]
    for i in range(k):
        c = round(0.1 * (i % 5) - 0.2, 2)
        lines += [f"    if x{i} > {c!r}:", f"        n += {2 ** i}"]
    lines.append("    return n")
    return "\n".join(lines) + "\n", {x: (-1.0, 1.0) for x in xs}


def source_tree(k: int) -> tuple[str, dict[str, tuple[float, float]]]:
    """One real variable, a complete binary decision tree of depth k (thresholds at the dyadic
    midpoints of [0, 1]): 2**k paths, each leaf returns its own number."""
    lines = ["def step(x):"]
    leaf = [0]

    def rec(lo: float, hi: float, d: int, ind: int) -> None:
        pad = " " * ind
        if d == 0:
            lines.append(f"{pad}return {leaf[0]}")
            leaf[0] += 1
            return
        mid = (lo + hi) / 2
        lines.append(f"{pad}if x <= {mid!r}:")
        rec(lo, mid, d - 1, ind + 4)
        lines.append(f"{pad}else:")
        rec(mid, hi, d - 1, ind + 4)

    rec(0.0, 1.0, k, 4)
    return "\n".join(lines) + "\n", {"x": (0.0, 1.0)}


FAMILIES = {
    "independent": (source_independent, "k real variables, k sequential `if x_i > c_i:` (path length k)"),
    "tree": (source_tree, "1 real variable, nested binary decision tree of depth k (path length k)"),
}


class GeneratedModules:
    """Step functions written as source to a temporary folder and imported as real modules, so
    that ``fn.__globals__`` is a module namespace."""

    def __init__(self) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="symseed-bench-")
        self.names: list[str] = []

    def load(self, name: str, source: str) -> Callable[..., Any]:
        path = Path(self._dir.name) / f"{name}.py"
        path.write_text(source)
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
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


def _decision(family: str, k: int, bits: tuple[bool, ...]) -> tuple[int, float]:
    """The i-th decision of a generated function given the earlier outcomes: (variable index,
    threshold c) of ``x > c`` (independent) or ``x <= c`` (tree; True: the ``<=`` side)."""
    i = len(bits)
    if family == "independent":
        return i, round(0.1 * (i % 5) - 0.2, 2)
    lo, hi = 0.0, 1.0
    for b in bits:
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if b else (mid, hi)
    return 0, (lo + hi) / 2


def floor_scaling(family: str, k: int, fn: Callable[..., Any], state: dict[str, tuple[float, float]]) -> float:
    """The in-process floor of a 2^k-path function: a DFS over its decisions that spends one z3
    push/add/check/model/pop per branch not yet taken, and one plain call of ``fn`` per path,
    with the decisions known in advance (no tracing, no validation). Seconds."""
    import z3

    names = list(state)
    ctx = z3.Context()
    xs = [z3.Real(n, ctx) for n in names]
    s = z3.Solver(ctx=ctx)
    for x, n in zip(xs, names):
        s.add(x >= state[n][0], x <= state[n][1])

    def lit(bits: tuple[bool, ...], b: bool) -> Any:
        vi, c = _decision(family, k, bits)
        cond = xs[vi] > c if family == "independent" else xs[vi] <= c
        return cond if b else z3.Not(cond)

    def takes(bits: tuple[bool, ...], point: list[float]) -> bool:
        vi, c = _decision(family, k, bits)
        return point[vi] > c if family == "independent" else point[vi] <= c

    paths = [0]

    def dfs(bits: tuple[bool, ...], point: list[float]) -> None:
        if len(bits) == k:
            return
        b = takes(bits, point)
        s.push()
        s.add(lit(bits, b))
        dfs(bits + (b,), point)
        s.pop()
        s.push()
        s.add(lit(bits, not b))
        assert s.check() == z3.sat
        m = s.model()
        other = list(point)
        for j, x in enumerate(xs):
            v = m.eval(x, model_completion=False)
            if z3.is_rational_value(v):
                other[j] = float(v.as_fraction())
        fn(*other)
        paths[0] += 1
        dfs(bits + (not b,), other)
        s.pop()

    t0 = time.perf_counter()
    start = [(lo + hi) / 2 for lo, hi in state.values()]
    fn(*start)
    paths[0] += 1
    dfs((), start)
    dt = time.perf_counter() - t0
    assert paths[0] == 2 ** k
    return dt


def bench_scaling(family: str, ks: list[int], mods: GeneratedModules) -> dict[str, Any]:
    gen, desc = FAMILIES[family]
    rows = []
    for k in ks:
        src, state = gen(k)
        fn = mods.load(f"_symseed_bench_{family}_{k}", src)
        reps = 3  # a single run of a large k is at the mercy of a moment of load
        times, r = [], None
        for _ in range(reps):
            t, r = timed(lambda fn=fn, state=state: symseed.partition(fn, state=state))
            times.append(t)
        assert r is not None
        expected = 2 ** k
        distinct_returns = len({repr(p.returns) for p in r.partitions})
        valid = (r.stats.paths == expected and len(r.partitions) == expected and not r.unknown
                 and not r.truncated and distinct_returns == expected
                 and all(p.status in ("sat", "delta-sat") for p in r.partitions))
        med = statistics.median(times)
        floor = statistics.median(floor_scaling(family, k, fn, state) for _ in range(reps))
        rows.append({"k": k, "floor_s": floor, "vs_floor": med / floor, "expected_paths": expected, "paths": r.stats.paths,
                     "unknown": len(r.unknown), "truncated": r.truncated,
                     "distinct_returns": distinct_returns, "valid": valid, "reps": reps,
                     **summary(times), "paths_per_s": r.stats.paths / med,
                     "us_per_path": med / r.stats.paths * 1e6,
                     "us_per_path_per_decision": med / r.stats.paths / k * 1e6,
                     "solver_calls": r.stats.solver_calls, "concolic_runs": r.stats.runs,
                     "numeric_searches": r.stats.numeric_searches, "cvc5_calls": r.stats.cvc5_calls})
        log(f"scaling {family} k={k}: {r.stats.paths}/{expected} paths in {med:.3f} s "
            f"({r.stats.paths / med:,.0f} paths/s){'' if valid else '  INVALID'}")
    xs = [row["paths"] for row in rows]
    ys = [row["median_s"] for row in rows]
    fit_all = loglog_fit(xs, ys)
    big = [row for row in rows if row["k"] >= 8]
    fit_big = loglog_fit([r_["paths"] for r_ in big], [r_["median_s"] for r_ in big]) if len(big) >= 2 else None
    min_pps_big = min((row["paths_per_s"] for row in big), default=None)
    slope = (fit_big or fit_all)["slope"]
    return {"family": family, "description": desc, "rows": rows, "fit_all": fit_all,
            "fit_k_ge_8": fit_big, "min_paths_per_s_k_ge_8": min_pps_big,
            "paths_per_s_at_max_k": rows[-1]["paths_per_s"],
            "all_valid": all(row["valid"] for row in rows),
            "linear": slope <= LINEAR_SLOPE_MAX,
            "meets_min_rate": min_pps_big is not None and min_pps_big >= MIN_PATHS_PER_S,
            "meets_aim_rate": min_pps_big is not None and min_pps_big >= AIM_PATHS_PER_S}


def source_deep(L: int) -> tuple[str, dict[str, tuple[float, float]]]:
    """One real variable, a loop of L dependent decisions: ``x = x + 0.01; if x > C[i]: n += 1``
    with thresholds that the loop crosses in order, so L + 1 feasible paths (each returns its
    own n) and, on every path, decisions that follow from the earlier ones."""
    cs = tuple(round(0.01 * (i + 1) + (i + 0.5) / L, 12) for i in range(L))
    lines = [f"C = {cs!r}", "", "def step(x):", "    n = 0", f"    for i in range({L}):",
             "        x = x + 0.01", "        if x > C[i]:", "            n += 1", "    return n"]
    return "\n".join(lines) + "\n", {"x": (0.0, 1.0)}


def bench_deep(Ls: list[int], mods: GeneratedModules) -> dict[str, Any]:
    rows = []
    for L in Ls:
        src, state = source_deep(L)
        fn = mods.load(f"_symseed_bench_deep_{L}", src)
        t, r = timed(lambda fn=fn, state=state: symseed.partition(fn, state=state))
        returns = sorted(p.returns for p in r.partitions)
        valid = (returns == list(range(L + 1)) and not r.unknown and not r.truncated
                 and all(p.status in ("sat", "delta-sat") for p in r.partitions))
        rows.append({"L": L, "paths": r.stats.paths, "unknown": len(r.unknown), "truncated": r.truncated,
                     "valid": valid, "seconds": t, "solver_calls": r.stats.solver_calls,
                     "calls_per_decision": r.stats.solver_calls / L, "concolic_runs": r.stats.runs,
                     "numeric_searches": r.stats.numeric_searches})
        log(f"deep L={L}: {r.stats.paths} paths, {r.stats.solver_calls} solver calls, {t:.3f} s"
            f"{'' if valid else '  INVALID'}")
    Lx = [row["L"] for row in rows]
    fit_calls = loglog_fit(Lx, [row["solver_calls"] for row in rows])
    fit_time = loglog_fit(Lx, [row["seconds"] for row in rows])
    big = [row for row in rows if row["L"] >= 32]
    fit_calls_big = loglog_fit([r_["L"] for r_ in big], [r_["solver_calls"] for r_ in big]) if len(big) >= 2 else None
    return {"description": "1 real variable, a loop of L dependent decisions `x = x + 0.01; if x > C[i]:` "
                           "(L + 1 paths, path length L)",
            "rows": rows, "fit_calls": fit_calls, "fit_calls_L_ge_32": fit_calls_big, "fit_time": fit_time,
            "all_valid": all(row["valid"] for row in rows),
            "calls_linear": (fit_calls_big or fit_calls)["slope"] <= LINEAR_SLOPE_MAX}


SAMPLE_COUNTS: tuple[int | None, ...] = (0, None, 100_000)  # off, automatic (the default), before the solver


def bench_sampling(mods: GeneratedModules, n: int, kmax: int) -> dict[str, Any]:
    """``Options(sample_first=N)``: off (0), automatic (None, the default) and up to 100,000
    runs before the solver, on the same targets, interleaved in the same run: median wall time,
    partitions (must not change), solver calls, runs."""
    targets: list[tuple[str, Callable[[symseed.Options], Any]]] = []
    step = load_safari()
    targets.append(("Safari Car", lambda o: symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION, options=o)))
    for env_id in ENVS:
        t = env_target(env_id)
        targets.append((env_id, lambda o, t=t: run_analysis(t.call, t.state, t.action, o, t.label, t.module_globals)))
    for family in FAMILIES:
        src, state = FAMILIES[family][0](kmax)
        fn = mods.load(f"_symseed_bench_sample_{family}_{kmax}", src)
        targets.append((f"{family} k={kmax}", lambda o, fn=fn, state=state: symseed.partition(fn, state=state, options=o)))
    rows = []
    for label, run in targets:
        times: dict[int | None, list[float]] = {c: [] for c in SAMPLE_COUNTS}
        last: dict[int | None, Any] = {}
        for c in SAMPLE_COUNTS:
            run(symseed.Options(sample_first=c))  # warm-up
        for _ in range(n):
            for c in SAMPLE_COUNTS:
                dt, r = timed(lambda c=c, run=run: run(symseed.Options(sample_first=c)))
                times[c].append(dt)
                last[c] = r
        base = statistics.median(times[0])  # sampling off
        row = {"target": label, "by_samples": {}}
        for c in SAMPLE_COUNTS:
            r = last[c]
            med = statistics.median(times[c])
            row["by_samples"][str(c)] = {"median_s": med, "vs_no_sampling": med / base,
                                         "partitions": len(r.partitions), "unknown": len(r.unknown),
                                         "solver_calls": r.stats.solver_calls, "concolic_runs": r.stats.runs}
        row["same_partitions"] = len({(len(last[c].partitions), len(last[c].unknown)) for c in SAMPLE_COUNTS}) == 1
        rows.append(row)
        log(f"sampling {label}: " + ", ".join(f"{c}: {statistics.median(times[c]):.3f} s" for c in SAMPLE_COUNTS))
    return {"counts": list(SAMPLE_COUNTS), "n": n, "rows": rows}


# --------------------------------------------------------------------------- 5. Gymnasium envs


def bench_env(env_id: str, n: int) -> dict[str, Any]:
    t_load, t = timed(lambda: env_target(env_id))

    def once():
        return run_analysis(t.call, t.state, t.action, symseed.Options(), t.label, t.module_globals)

    once()
    times, results = [], []
    for _ in range(n):
        dt, r = timed(once)
        times.append(dt)
        results.append(r)
    last = results[-1]
    log(f"env {env_id}: {statistics.median(times):.3f} s, {len(last.partitions)} partitions")
    return {"env": env_id, "load_s": t_load, "n": n, "warmup": 1, **summary(times),
            **result_counts(last),
            "state": [v.to_json() for v in t.state], "action": [v.to_json() for v in t.action],
            "solver_calls_per_run": [r.stats.solver_calls for r in results],
            "partitions_per_run": [len(r.partitions) for r in results]}


# --------------------------------------------------------------------------- 6. where the time goes


CHILD = "solver: {} (inside the solver)"


class _ConnSpy:
    """Wraps the parent end of the solver pipe to add up the solver time the child reports, by
    query kind (the first element of the message sent: check, refine, float, cvc5, ...)."""

    def __init__(self, conn: Any, sink: dict[str, float], calls: Counter) -> None:
        self._conn, self._sink, self._calls = conn, sink, calls
        self._kind = "?"

    def send(self, msg: Any) -> Any:
        try:
            self._kind = str(msg[0])
        except (TypeError, IndexError):
            self._kind = "?"
        return self._conn.send(msg)

    def recv(self) -> Any:
        msg = self._conn.recv()
        try:
            label = CHILD.format(_QUERY_NAMES.get(self._kind, self._kind))
            self._sink[label] += float(msg[4])
            self._calls[label] += 1
        except (TypeError, IndexError, ValueError):
            pass
        return msg

    def __getattr__(self, name: str) -> Any:
        return getattr(self._conn, name)


_QUERY_NAMES = {"check": "z3 check", "refine": "z3 interval refinement", "float": "z3 float-shadow check",
                "fp": "z3 bit-exact float64 check", "cvc5": "cvc5 infeasibility proof"}


class Attribution:
    """Exclusive wall time of a few engine functions, by monkeypatching them for one analysis.

    Labels: solver: <query kind> — the solver's own work on each kind of query (z3 check, interval
    refinement, float-shadow check, cvc5 proof), as the solver session measured it (in this
    process for z3, in the child for cvc5);
    solver query overhead — the rest of a query's round trip (term encoding and pickling in the
    parent, the pipe, translation to z3 terms, push/pop and model extraction in the child, process
    wake-ups); concolic run (explore / replay);
    exact check (mpmath evaluation of every path condition at its witness); plain replay; tree
    bookkeeping (Explorer.record); explorer / validation / run_analysis other — the rest.
    """

    def __init__(self) -> None:
        self.excl: dict[str, float] = defaultdict(float)
        self.calls: Counter[str] = Counter()
        self._stack: list[list[Any]] = []  # [label, child seconds]
        self._restore: list[tuple[Any, str, Any]] = []

    def _wrap(self, owner: Any, name: str, label: Callable[[list[str]], str]) -> None:
        orig = getattr(owner, name)
        me = self

        def wrapper(*a: Any, **kw: Any) -> Any:
            lab = label([s[0] for s in me._stack])
            t0 = time.perf_counter()
            me._stack.append([lab, 0.0])
            try:
                return orig(*a, **kw)
            finally:
                dt = time.perf_counter() - t0
                _, child = me._stack.pop()
                me.excl[lab] += dt - child
                me.calls[lab] += 1
                if me._stack:
                    me._stack[-1][1] += dt

        setattr(owner, name, wrapper)
        self._restore.append((owner, name, orig))

    @contextlib.contextmanager
    def installed(self):
        from symseed.engine import explorer as ex_mod
        from symseed.solvers import worker as w_mod

        E, S = ex_mod.Explorer, w_mod.SolverProcess
        in_val = lambda st: "validation" in st  # noqa: E731
        self._wrap(E, "explore", lambda st: "explorer other (DFS, literals, numeric search)")
        self._wrap(E, "validate_leaf", lambda st: "validation other")
        self._wrap(E, "run", lambda st: "concolic run (validation replay)" if in_val(st) else "concolic run (explore)")
        self._wrap(E, "plain_returns", lambda st: "validation: plain replay")
        self._wrap(E, "record", lambda st: "tree bookkeeping (record)")
        self._wrap(ex_mod, "exact_delta", lambda st: "validation: exact check (mpmath)")
        self._wrap(S, "_ask", lambda st: "solver query overhead (encode, pipe, translate, push/pop, model)")
        orig_ensure = S._ensure
        sink, calls = self.excl, self.calls

        def _ensure(sp: Any) -> None:
            orig_ensure(sp)
            if sp._conn is not None and not isinstance(sp._conn, _ConnSpy):
                sp._conn = _ConnSpy(sp._conn, sink, calls)

        S._ensure = _ensure
        self._restore.append((S, "_ensure", orig_ensure))
        session = getattr(w_mod, "_Session", None)
        if session is not None:  # z3 answered in this process
            orig_handle = session.handle

            def handle(se: Any, msg: Any) -> Any:
                got = orig_handle(se, msg)
                label = CHILD.format(_QUERY_NAMES.get(str(msg[0]), str(msg[0])))
                sink[label] += float(got[4])
                calls[label] += 1
                return got

            session.handle = handle
            self._restore.append((session, "handle", orig_handle))
        try:
            yield self
        finally:
            for owner, name, orig in reversed(self._restore):
                setattr(owner, name, orig)
            self._restore.clear()

    def report(self, total: float, paths: int) -> dict[str, Any]:
        ex = dict(self.excl)
        children = {k: ex.pop(k) for k in list(ex) if k.startswith("solver: ") and k.endswith("(inside the solver)")}
        rt = ex.pop("solver query overhead (encode, pipe, translate, push/pop, model)", 0.0)
        parts = {**children,
                 "solver query overhead (encode, pipe, translate, push/pop, model)": max(rt - sum(children.values()), 0.0),
                 **ex}
        parts["run_analysis other (setup, solver start, results)"] = max(total - sum(parts.values()), 0.0)
        return {"total_s": total, "paths": paths,
                "components": {k: {"s": round(v, 4), "share": round(v / total, 4) if total else None,
                                   "us_per_path": round(v / paths * 1e6, 1) if paths else None}
                               for k, v in sorted(parts.items(), key=lambda kv: -kv[1])},
                "calls": dict(self.calls)}


def breakdown(label: str, fn: Callable[[], Any]) -> dict[str, Any] | None:
    att = Attribution()
    try:
        with att.installed():
            t, r = timed(fn)
    except AttributeError as e:  # the engine's internals moved: skip rather than fail
        log(f"breakdown {label}: skipped ({e})")
        return None
    rep = att.report(t, len(r.partitions))
    rep["stats"] = r.stats.to_json()
    top = list(rep["components"].items())[:3]
    log(f"breakdown {label}: {t:.3f} s; " + ", ".join(f"{k} {v['share']:.0%}" for k, v in top))
    return {"label": label, **rep}


def cprofile_top(label: str, fn: Callable[[], Any], n: int = 15) -> dict[str, Any]:
    pr = cProfile.Profile()
    pr.enable()
    fn()
    pr.disable()
    buf = io.StringIO()
    st = pstats.Stats(pr, stream=buf)
    st.sort_stats("tottime").print_stats(n)
    return {"label": label, "text": buf.getvalue()}


# --------------------------------------------------------------------------- Markdown


def markdown(res: dict[str, Any]) -> str:
    L: list[str] = []
    m, pk, g = res["machine"], res["packages"], res["git"]
    L.append(f"symseed benchmarks — {res['date'][:10]}, commit {str(g['commit'])[:10]}"
             f"{' (src modified)' if g.get('src_dirty') else ''}, {res['mode']} run, "
             f"{m['cores']} cores ({m['cpu']}), Python {m['python']}, z3 {pk['z3-solver']}, "
             f"cvc5 {pk['cvc5']}, CrossHair {pk['crosshair-tool'] or 'not installed'}.")
    L.append("")
    s = res["safari"]
    L.append("| Benchmark | Wall time: median (min–max) | Partitions | Unknown | Solver calls | Partitions/s | Target |")
    L.append("|---|---|---:|---:|---:|---:|---|")
    verdict = ("meets aim" if s["meets_aim"] else "meets target" if s["meets_target"] else "MISSES target")
    L.append(f"| Safari Car, `symseed.partition`, 3 actions (N={s['n']} after 1 warm-up) | {fmt_range(s)} | "
             f"{spread(s['partitions_per_run'])} | {spread(s['unknown_per_run'])} | {spread(s['solver_calls_per_run'])} | "
             f"{s['partitions_per_s']:,.0f} | < 1 s, aim 0.3 s: {verdict} |")
    for e in res["envs"]:
        L.append(f"| `{e['env']}` (`env_target` + `run_analysis`, N={e['n']}) | {fmt_range(e)} | "
                 f"{spread(e['partitions_per_run'])} | {e['unknown']} | {spread(e['solver_calls_per_run'])} | "
                 f"{e['partitions'] / e['median_s']:,.0f} | — |")
    for c in res["cli"]:
        parts = c.get("partitions", "?")
        L.append(f"| `{c['command']}` (whole process, N={c['n']}) | {fmt_range(c)} | {parts} | "
                 f"{c.get('unknown', '?')} | {c.get('stats', {}).get('solver_calls', '?')} | "
                 f"{(parts / c['median_s']) if isinstance(parts, int) else 0:,.0f} | — |")
    for sc in res["scaling"]:
        last = sc["rows"][-1]
        L.append(f"| Scaling `{sc['family']}`, k={last['k']}: 2^{last['k']} = {last['expected_paths']:,} paths | "
                 f"{fmt_s(last['median_s'])} | {last['paths']:,} | {last['unknown']} | {last['solver_calls']:,} | "
                 f"{last['paths_per_s']:,.0f} | ≥ 300/s, aim 1,000/s: "
                 f"{'meets aim' if sc['meets_aim_rate'] else 'meets minimum' if sc['meets_min_rate'] else 'MISSES minimum'} |")
    L.append("")

    ch = res["crosshair"]
    if ch.get("runs"):
        L.append("Baseline, same run: CrossHair `crosshair cover --coverage_type=path` on the same Safari step "
                 "(inputs classified by symseed's partitioning; CrossHair's own wall time includes its interpreter start, "
                 "so it is compared with the symseed CLI's whole-process time).")
        L.append("")
        L.append("| Tool and configuration | Wall time | Inputs | NaN/inf | Out of bounds | In bounds | Distinct partitions hit | In no symseed partition | Partitions/s | symseed is faster by (partitions/s) |")
        L.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
        cli_safari = next((c for c in res["cli"] if c["label"] == "safari"), None)
        sym_wall = cli_safari["median_s"] if cli_safari else s["median_s"]
        sym_n = s["partitions"]
        L.append(f"| symseed CLI (`symseed partition examples/safari.py:step …`) | {fmt_s(sym_wall)} | {sym_n} witnesses | 0 | 0 | {sym_n} | "
                 f"{sym_n} of {sym_n} | — | {sym_n / sym_wall:,.1f} | — |")
        for run in ch["runs"]:
            if run.get("skipped"):
                L.append(f"| `{run['command']}` | skipped: {run['skipped']} | | | | | | | | |")
                continue
            name = f"`{run['command']}`" + (" (killed at hard limit)" if run["killed"] else "")
            pps = run["distinct_partitions_per_s"]
            ratio = (sym_n / sym_wall) / pps if pps else math.inf
            L.append(f"| {name} | {fmt_s(run['wall_s'])} | {run['inputs']} | {run['nan_inf']} | {run['out_of_bounds']} | "
                     f"{run['in_bounds']} | {run['distinct_partitions']} of {sym_n} | {run['missed_by_symseed'] + run['in_unknown']} | {pps:,.2f} | {fmt_ratio(ratio)} |")
        L.append("")
    elif ch.get("skipped"):
        L.append(f"CrossHair baseline: skipped ({ch['skipped']}).")
        L.append("")

    for sc in res["scaling"]:
        L.append(f"Scaling, `{sc['family']}`: {sc['description']}; every row checked: paths == 2^k, "
                 f"nothing unknown, 2^k distinct return values ({'all valid' if sc['all_valid'] else 'SOME INVALID'}).")
        L.append("")
        L.append("| k | Paths | Wall time | In-process floor | × floor | Paths/s | µs per path | µs per path per decision | Solver calls |")
        L.append("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for row in sc["rows"]:
            L.append(f"| {row['k']} | {row['paths']:,} | {fmt_s(row['median_s'])} | {fmt_s(row['floor_s'])} | "
                     f"{row['vs_floor']:.2f} | {row['paths_per_s']:,.0f} | "
                     f"{row['us_per_path']:,.0f} | {row['us_per_path_per_decision']:,.0f} | {row['solver_calls']:,} |")
        fb = sc["fit_k_ge_8"]
        L.append("")
        L.append(f"Log-log fit of time vs paths: slope {sc['fit_all']['slope']:.2f} over all k "
                 f"(R² {sc['fit_all']['r2']:.3f})"
                 + (f", {fb['slope']:.2f} over k ≥ 8 (R² {fb['r2']:.3f})" if fb else "")
                 + f" — {'linear' if sc['linear'] else 'NOT linear'} (threshold {LINEAR_SLOPE_MAX}); "
                 f"slowest rate at k ≥ 8: {sc['min_paths_per_s_k_ge_8']:,.0f} paths/s.")
        L.append("")

    dp = res.get("deep")
    if dp:
        L.append(f"Deep paths: {dp['description']}; every row checked: L + 1 partitions returning 0 … L, "
                 f"nothing unknown ({'all valid' if dp['all_valid'] else 'SOME INVALID'}). One run per row.")
        L.append("")
        L.append("| L | Paths | Solver calls | Calls per decision | Concolic runs | Wall time |")
        L.append("|---:|---:|---:|---:|---:|---:|")
        for row in dp["rows"]:
            L.append(f"| {row['L']} | {row['paths']:,} | {row['solver_calls']:,} | {row['calls_per_decision']:.2f} | "
                     f"{row['concolic_runs']:,} | {fmt_s(row['seconds'])} |")
        L.append("")
        fb = dp.get("fit_calls_L_ge_32")
        L.append(f"Log-log fit against L: solver calls slope {dp['fit_calls']['slope']:.2f} over all L (R² {dp['fit_calls']['r2']:.3f})"
                 + (f", {fb['slope']:.2f} over L ≥ 32 (R² {fb['r2']:.3f})" if fb else "")
                 + f" — {'linear' if dp['calls_linear'] else 'NOT linear'} (threshold {LINEAR_SLOPE_MAX}); wall time slope "
                 f"{dp['fit_time']['slope']:.2f} (R² {dp['fit_time']['r2']:.3f}: each of the L + 1 paths is a run of L "
                 "decisions, replayed to validate, so time grows as L²).")
        L.append("")

    sp = res.get("sampling")
    if sp:
        counts = sp["counts"]
        L.append(f"Sampling first (`Options(sample_first=N)`): off (0), automatic (None, the default: once 64 paths "
                 f"are known) and up to 100,000 runs before the solver, interleaved in the same run "
                 f"(median of {sp['n']} after a warm-up; × = time / time with sampling off):")
        L.append("")
        names = {"0": "off", "None": "auto (default)", "100000": "first"}
        L.append("| Target | " + " | ".join(f"{names.get(str(c), c)}: time (×), calls, runs" for c in counts) + " | Same partitions |")
        L.append("|---|" + "---:|" * len(counts) + "---|")
        for row in sp["rows"]:
            cells = []
            for c in counts:
                b = row["by_samples"][str(c)]
                cells.append(f"{fmt_s(b['median_s'])} ({b['vs_no_sampling']:.2f}), {b['solver_calls']:,}, {b['concolic_runs']:,}")
            L.append(f"| {row['target']} | " + " | ".join(cells) + f" | {'yes' if row['same_partitions'] else 'NO'} |")
        L.append("")

    if res.get("breakdown"):
        L.append("Where the time goes (exclusive wall time per component, instrumented re-runs):")
        L.append("")
        labels = [b["label"] for b in res["breakdown"]]
        comps: list[str] = []
        for b in res["breakdown"]:
            for k in b["components"]:
                if k not in comps:
                    comps.append(k)
        L.append("| Component | " + " | ".join(f"{lab} ({fmt_s(b['total_s'])})" for lab, b in zip(labels, res["breakdown"])) + " |")
        L.append("|---|" + "---:|" * len(labels))
        for k in comps:
            cells = []
            for b in res["breakdown"]:
                c = b["components"].get(k)
                cells.append(f"{c['share']:.0%} ({c['us_per_path']:,.0f} µs/path)" if c else "—")
            L.append(f"| {k} | " + " | ".join(cells) + " |")
        L.append("")
        L.append("Solver queries by kind: " + "; ".join(
            f"{b['label']}: " + ", ".join(f"{k[len('solver: '):-len(' (inside the solver)')]} {v}"
                                          for k, v in b["calls"].items() if k.startswith("solver: "))
            for b in res["breakdown"]) + ".")
        L.append("")
    fl = res.get("contention", {}).get("flagged") or {}
    if fl:
        L.append("**Perturbed:** other processes kept CPU busy during " + ", ".join(
            f"{k} ({v:.2f} cores)" for k, v in fl.items()) + "; those timings are not clean.")
        L.append("")
    w = res.get("contention", {}).get("waited_for_idle_s") or 0
    L.append(f"Whole benchmark run: {res['total_seconds']:.0f} s"
             + (f" (of which {w:.0f} s waiting for other processes to finish)." if w >= 1 else "."))
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="N=3, scaling to k=10, CrossHair only in its default configuration (~1 s each)")
    ap.add_argument("--out", default=None,
                    help="JSON file (default benchmarks/results.json, or benchmarks/results-quick.json with --quick); "
                         "the Markdown goes next to it as .md")
    ap.add_argument("--crosshair-budget", type=float, default=20.0,
                    help="--per_condition_timeout of the budgeted CrossHair runs (default 20: ~40 s of wall time each)")
    ap.add_argument("--no-crosshair", action="store_true", help="skip the CrossHair baseline")
    ap.add_argument("--cprofile", action="store_true",
                    help="also store cProfile's top functions for Safari and the largest scaling case")
    ap.add_argument("--wait-idle", type=float, default=0.0, metavar="SECONDS",
                    help="before each section, wait until other processes leave the machine idle, "
                         "spending at most SECONDS in all (default 0: do not wait)")
    ap.add_argument("--commit-label", default=None,
                    help="the commit that an exported (non-git) symseed tree on PYTHONPATH came from")
    args = ap.parse_args(argv)

    quick = args.quick
    out = Path(args.out) if args.out else HERE / ("results-quick.json" if quick else "results.json")
    n = 3 if quick else 5
    kmax = 10 if quick else 12
    ks = list(range(4, kmax + 1))
    t_start = time.perf_counter()

    res: dict[str, Any] = {
        "schema": "symseed.benchmarks/1",
        "mode": "quick" if quick else "full",
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "machine": machine_info(),
        "packages": package_versions(),
        "git": git_info(args.commit_label),
        "command": " ".join([Path(sys.executable).name, "benchmarks/run.py", *(argv if argv is not None else sys.argv[1:])]),
    }

    cont = Contention(args.wait_idle)
    # 1. Safari through the API.
    with cont.section("safari"):
        res["safari"], safari_result = bench_safari(n)

    # 5. Gymnasium environments through the API (cheap; before anything heavy).
    with cont.section("envs"):
        res["envs"] = [bench_env(e, n) for e in ENVS]

    # 2. The CLI, whole process.
    n_cli = 1 if quick else 3
    with cont.section("cli"):
        res["cli"] = [bench_cli("safari", ["examples/safari.py:step", *SAFARI_CLI_ARGS], n_cli)]
        res["cli"] += [bench_cli(e, ["--env", e], n_cli) for e in ENVS]

    # 3. CrossHair.
    if args.no_crosshair:
        res["crosshair"] = {"skipped": "--no-crosshair"}
    elif bin_path("crosshair") is None:
        res["crosshair"] = {"skipped": "crosshair is not installed: .venv/bin/pip install crosshair-tool "
                                       "(or pip install -e '.[bench]')"}
    else:
        runs = []
        configs: list[tuple[str, float | None, float]] = [("safari", None, 10.0), ("safari_guarded", None, 10.0)]
        if not quick:
            hard = max(3 * args.crosshair_budget + 30.0, 60.0)
            configs += [("safari", args.crosshair_budget, hard), ("safari_guarded", args.crosshair_budget, hard)]
        for target, budget, hard in configs:
            with cont.section(f"crosshair {target} budget={budget}"):
                runs.append(run_crosshair(target, budget, hard, safari_result))
        res["crosshair"] = {"runs": runs}
        res["crosshair"]["symseed_partitions_per_s_api"] = res["safari"]["partitions_per_s"]
        cli_s = res["cli"][0]["median_s"]
        res["crosshair"]["symseed_partitions_per_s_cli"] = res["safari"]["partitions"] / cli_s
        for run in runs:
            if run.get("skipped"):
                continue
            pps = run["distinct_partitions_per_s"]
            run["ratio_partitions_per_s_vs_symseed_cli"] = (
                res["crosshair"]["symseed_partitions_per_s_cli"] / pps if pps else None)
            run["ratio_partitions_per_s_vs_symseed_api"] = (
                res["safari"]["partitions_per_s"] / pps if pps else None)
            run["ratio_wall_vs_symseed_cli"] = run["wall_s"] / cli_s

    # 4. Scaling.
    mods = GeneratedModules()
    try:
        res["scaling"] = []
        for f in FAMILIES:
            with cont.section(f"scaling {f}"):
                res["scaling"].append(bench_scaling(f, ks, mods))

        Ls = [8, 16, 32, 64] if quick else [8, 16, 32, 64, 128]
        with cont.section("deep"):
            res["deep"] = bench_deep(Ls, mods)

        with cont.section("sampling"):
            res["sampling"] = bench_sampling(mods, 3, 10)

        # 6. Where the time goes.
        step = load_safari()
        cont.wait_idle("breakdown")
        bds = [breakdown("Safari", lambda: symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION))]
        cp = env_target("CartPole-v1")
        bds.append(breakdown("CartPole-v1", lambda: run_analysis(cp.call, cp.state, cp.action, symseed.Options(),
                                                                 cp.label, cp.module_globals)))
        for family, k in (("tree", 8), ("tree", kmax), ("independent", kmax)):
            src, state = FAMILIES[family][0](k)
            fn = mods.load(f"_symseed_bench_bd_{family}_{k}", src)
            bds.append(breakdown(f"{family} k={k}", lambda fn=fn, state=state: symseed.partition(fn, state=state)))
        res["breakdown"] = [b for b in bds if b is not None]
        res["breakdown_note"] = ("instrumented re-runs (monkeypatched timers add overhead); "
                                 "their times are not the benchmark's timings")

        if args.cprofile:
            src, state = source_tree(kmax)
            fn = mods.load(f"_symseed_bench_prof_tree_{kmax}", src)
            res["cprofile"] = [
                cprofile_top("Safari", lambda: symseed.partition(step, state=SAFARI_STATE, action=SAFARI_ACTION)),
                cprofile_top(f"tree k={kmax}", lambda: symseed.partition(fn, state=state)),
            ]
    finally:
        mods.close()

    res["total_seconds"] = time.perf_counter() - t_start
    res["contention"] = {"sections": cont.sections, "flagged": cont.flagged(), "waited_for_idle_s": round(cont.waited, 1),
                         "loadavg_at_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}
    md = markdown(res)
    res["markdown"] = md
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1, default=str) + "\n")
    out.with_suffix(".md").write_text(md)
    print(md)
    if args.cprofile:
        for p in res["cprofile"]:
            print(f"### cProfile: {p['label']}\n\n```\n{p['text']}\n```\n")
    log(f"wrote {out} and {out.with_suffix('.md')} ({res['total_seconds']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
