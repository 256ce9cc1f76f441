"""The baseline: CrossHair's ``crosshair cover --coverage_type=path`` on the same Safari step
(``benchmarks/crosshair_safari.py``), as subprocesses: the inputs it produced, how many are out
of bounds / NaN / inf, and how many distinct symseed partitions the in-bounds ones hit
(benchmarks/README.md, "CrossHair baseline"). Part of ``run.py``."""

from __future__ import annotations

import ast
import math
import subprocess
import time
from collections import Counter
from typing import Any

from benchlib import HERE, bin_path, fmt_ratio, fmt_s, log
from safari_api import SAFARI_ACTION

from symseed.partitioning import Partition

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


def markdown(res: dict[str, Any]) -> list[str]:
    """The baseline's table (or why it was skipped)."""
    L: list[str] = []
    s = res["safari"]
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
    return L
