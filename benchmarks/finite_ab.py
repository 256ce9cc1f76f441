"""Finite domains, two source trees in one run: the same-run ratio of a change against a baseline
(the cases of ``finite_domains.py``).

    rm -rf /tmp/base && mkdir /tmp/base && git archive BASE_REV src | tar -x -C /tmp/base
    .venv/bin/python benchmarks/finite_ab.py /tmp/base/src src [--cases taxi,...] [--rounds 3]
        [-n 2] [--modes enumerate,symbolic] [--label TEXT] [--out benchmarks/results-finite-ab.json]

Each round analyses every case once per tree, each in a fresh process with that tree's ``src``
first on the path, the two in alternating order (a load that drifts weighs on both alike): a
warm-up, then the fastest of ``-n`` runs, in wall-clock time and in the process's CPU time (the
steadier of the two when other processes share the cores). Prints and writes the medians over
the rounds and the ratios new / base; the partitions of both trees (a digest of each one's
action, condition, SMT-LIB, status, delta, witness, returns, raises and path) and their
completeness must be the same (exit 1 otherwise); their concolic runs are listed side by side (a change may
make fewer). The JSON keeps how many cores other processes kept busy during each
measurement (``benchlib.py``'s ``Contention``), and the Markdown flags a perturbed run.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent


def _benchlib() -> Any:
    spec = importlib.util.spec_from_file_location("benchlib", HERE / "benchlib.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod

CHILD = """
import hashlib, importlib.util, json, sys, time
spec = importlib.util.spec_from_file_location("finite_domains", {script!r})
fd = importlib.util.module_from_spec(spec)
sys.modules["finite_domains"] = fd
spec.loader.exec_module(fd)
case = fd.CASES[{case!r}]()
out = {{}}
for mode in {modes!r}:
    case.analyse(mode=mode)
    wall, cpu = [], []
    for _ in range({n}):
        w, c = time.perf_counter(), time.process_time()
        r = case.analyse(mode=mode)
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    rows = sorted(json.dumps([p.to_json(), repr(p.path)], sort_keys=True, default=repr)
                  for p in r.partitions)
    out[mode] = {{"wall": min(wall), "cpu": min(cpu), "paths": len(r.partitions),
                 "runs": r.stats.runs, "complete": r.complete,
                 "digest": hashlib.sha256("\\n".join(rows).encode()).hexdigest()[:16]}}
print(json.dumps(out))
"""


def measure(src: str, case: str, modes: list[str], n: int) -> dict[str, Any]:
    code = CHILD.format(script=str(HERE / "finite_domains.py"), case=case, modes=modes, n=n)
    env = {**os.environ, "PYTHONPATH": src}
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"{case} with {src}: exit {p.returncode}\n{p.stderr[-3000:]}")
    out: dict[str, Any] = json.loads(p.stdout.strip().splitlines()[-1])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base")
    ap.add_argument("new")
    ap.add_argument("--cases", default="frozenlake4,frozenlake8,cliffwalking,taxi,minigrid5,minigrid8,grid8")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("-n", type=int, default=2)
    ap.add_argument("--modes", default="enumerate,symbolic")
    ap.add_argument("--label", default="")
    ap.add_argument("--out", default=str(HERE / "results-finite-ab.json"))
    args = ap.parse_args(argv)
    trees = {"base": args.base, "new": args.new}
    cases, modes = args.cases.split(","), args.modes.split(",")
    got: dict[str, dict[str, list[dict[str, Any]]]] = {c: {"base": [], "new": []} for c in cases}
    benchlib = _benchlib()
    cont = benchlib.Contention()
    for i in range(args.rounds):
        for case in cases:
            for t in (("base", "new") if i % 2 == 0 else ("new", "base")):
                with cont.section(f"{case} {t} round {i + 1}"):
                    got[case][t].append(measure(trees[t], case, modes, args.n))
        print(f"round {i + 1} of {args.rounds}", file=sys.stderr, flush=True)
    rows, same = [], True
    for case in cases:
        for mode in modes:
            b = [r[mode] for r in got[case]["base"]]
            a = [r[mode] for r in got[case]["new"]]
            counts = {(x["paths"], x["complete"], x["digest"]) for x in a + b}
            same &= len(counts) == 1
            med = {f"{t}_{k}": statistics.median(x[k] for x in xs)
                   for t, xs in (("base", b), ("new", a)) for k in ("wall", "cpu")}
            runs = {t: sorted({x["runs"] for x in xs}) for t, xs in (("base", b), ("new", a))}
            rows.append({"case": case, "mode": mode, **med, "counts": sorted(counts), "runs": runs})
    lines = [f"## Finite domains, base vs new, same run ({args.label or args.new})", "",
             f"{args.rounds} rounds, alternating; per process the fastest of {args.n} runs after a "
             "warm-up; medians over the rounds; new / base; paths: the partitions, identical in "
             "both trees (a digest of every field of each and its path)", "",
             "| case | mode | paths | runs base | runs new | wall base | wall new | new / base | CPU base | CPU new | new / base |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        (paths, _complete, _digest), *rest = r["counts"]
        flag = "" if not rest else " (partitions differ!)"
        runs = " | ".join("/".join(f"{n:,}" for n in r["runs"][t]) for t in ("base", "new"))
        lines.append(f"| {r['case']} | {r['mode']} | {paths:,}{flag} | {runs} | {r['base_wall']:.3f} s | "
                     f"{r['new_wall']:.3f} s | {r['new_wall'] / r['base_wall']:.2f} | "
                     f"{r['base_cpu']:.3f} s | {r['new_cpu']:.3f} s | {r['new_cpu'] / r['base_cpu']:.2f} |")
    contention = {"sections": cont.sections, "flagged": cont.flagged()}
    lines += benchlib.perturbed_note(contention, "counts are deterministic; the two trees shared "
                                     "the load alike (alternating), so compare their ratio")
    md = "\n".join(lines) + "\n"
    print(md)
    out = Path(args.out)
    out.write_text(json.dumps({"label": args.label, "base": args.base, "new": args.new,
                               "rounds": args.rounds, "n": args.n, "rows": rows,
                               "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                               "contention": contention}, indent=1) + "\n")
    out.with_suffix(".md").write_text(md)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
