"""Finite integer domains against plain enumeration (issue 18, part 2): a grid world of our own.

    .venv/bin/python benchmarks/finite_grid.py [--sizes 5,8,16] [-n 3] [--label TEXT]
        [--out benchmarks/results-finite-grid.json]

The environment (:class:`GridWorld`, below) is written the way MiniGrid writes its empty map:
walls around an n x n grid, the goal in the far corner, the grid a flat list read through
``get(i, j)`` with its bound assertions, the position a numpy array plus a direction vector, seven
actions (turn left, turn right, forward; pickup, drop, toggle and done do nothing here). The state
is (x, y, d): the interior cells and four directions, so 5x5 has 9 x 4 x 7 = 252 inputs.

For every size, in one run: **enumerate**, the plain step run on every (state, action) input
(median of 5 passes); **symseed**, ``symseed.partition`` over the same bounds (median of ``-n``
runs after a warm-up), with its paths, solver calls and ``stats``. The ratio is symseed /
enumerate; per path: milliseconds and solver calls. Each result is checked complete against the
enumeration (every input classified by ``Partitioning.classifier()`` into a partition with the
step's own returns). Timings depend on the machine's load: the JSON keeps how many cores other
processes kept busy (``benchlib.py``'s ``Contention``); compare ratios within one run. The Markdown
is written next to the JSON.
"""

from __future__ import annotations

import importlib.util
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np

import symseed

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("benchlib", HERE / "benchlib.py")
assert _spec is not None and _spec.loader is not None
benchlib = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(benchlib)

DIR_TO_VEC = [np.array((1, 0)), np.array((0, 1)), np.array((-1, 0)), np.array((0, -1))]
ACTIONS = 7


class Wall:
    def can_overlap(self) -> bool:
        return False


class Goal:
    def can_overlap(self) -> bool:
        return True


class Grid:
    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height
        self.grid: list[Any] = [None] * (width * height)

    def set(self, i: int, j: int, v: Any) -> None:
        self.grid[j * self.width + i] = v

    def get(self, i: Any, j: Any) -> Any:
        assert 0 <= i < self.width
        assert 0 <= j < self.height
        return self.grid[j * self.width + i]


class GridWorld:
    """An empty n x n room: walls around, the goal at (n - 2, n - 2)."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.grid = Grid(n, n)
        for i in range(n):
            for j in (0, n - 1):
                self.grid.set(i, j, Wall())
                self.grid.set(j, i, Wall())
        self.grid.set(n - 2, n - 2, Goal())
        self.max_steps = 4 * n * n

    def step(self, x: Any, y: Any, d: Any, a: Any) -> Any:
        agent_pos, agent_dir = np.array((x, y)), d
        reward, terminated = 0.0, False
        fwd_pos = agent_pos + DIR_TO_VEC[agent_dir]
        fwd_cell = self.grid.get(*fwd_pos)
        if a == 0:
            agent_dir -= 1
            if agent_dir < 0:
                agent_dir += 4
        elif a == 1:
            agent_dir = (agent_dir + 1) % 4
        elif a == 2:
            if fwd_cell is None or fwd_cell.can_overlap():
                agent_pos = fwd_pos
            if isinstance(fwd_cell, Goal):
                terminated = True
                reward = 1 - 0.9 * (1 / self.max_steps)
        return (int(agent_pos[0]), int(agent_pos[1]), int(agent_dir)), reward, terminated

    def bounds(self) -> tuple[dict[str, range], dict[str, list[int]]]:
        inner = range(1, self.n - 1)
        return {"x": inner, "y": inner, "d": range(4)}, {"a": list(range(ACTIONS))}

    def inputs(self) -> list[tuple[int, int, int, int]]:
        inner = range(1, self.n - 1)
        return [(x, y, d, a) for x in inner for y in inner for d in range(4) for a in range(ACTIONS)]


def enumerate_all(env: GridWorld, inputs: list[tuple[int, int, int, int]]) -> list[Any]:
    step = env.step
    return [step(*i) for i in inputs]


def check_complete(r: Any, env: GridWorld, inputs: list[tuple[int, int, int, int]]) -> int:
    """How many inputs the partitioning misses or classifies with other returns than the step's."""
    classify = r.classifier().classify
    bad = 0
    for x, y, d, a in inputs:
        got = classify({"x": x, "y": y, "d": d, "a": a})
        if got is None or got == "unknown" or tuple(got.returns) != tuple(env.step(x, y, d, a)):
            bad += 1
    return bad


def bench_size(n: int, runs: int, cont: Any) -> dict[str, Any]:
    env = GridWorld(n)
    inputs = env.inputs()
    state, action = env.bounds()
    with cont.section(f"enumerate {n}x{n}"):
        enumerate_all(env, inputs)  # warm-up
        enum = [benchlib.timed_cpu(lambda: enumerate_all(env, inputs))[:2] for _ in range(5)]
        enum_times, enum_cpu = [w for w, _ in enum], [c for _, c in enum]
    with cont.section(f"symseed {n}x{n}"):
        symseed.partition(env.step, state=state, action=action)  # warm-up
        times, cpus, results = [], [], []
        for _ in range(runs):
            dt, cpu, r = benchlib.timed_cpu(lambda: symseed.partition(env.step, state=state, action=action))
            times.append(dt)
            cpus.append(cpu)
            results.append(r)
    r = results[-1]
    enum_s, sym_s = statistics.median(enum_times), statistics.median(times)
    sym_cpu = statistics.median(cpus)
    paths = len(r.partitions)
    return {"size": n, "inputs": len(inputs), "enumerate": benchlib.summary(enum_times),
            "symseed": benchlib.summary(times), "counts": benchlib.result_counts(r),
            "solver_calls": [x.stats.solver_calls for x in results],
            "missed_inputs": check_complete(r, env, inputs),
            "ratio": sym_s / enum_s, "ms_per_path": 1000 * sym_s / paths,
            "symseed_cpu": benchlib.summary(cpus), "cpu_ratio": sym_cpu / statistics.median(enum_cpu),
            "cpu_ms_per_path": 1000 * sym_cpu / paths,
            "solver_calls_per_path": r.stats.solver_calls / paths}


def markdown(res: dict[str, Any]) -> str:
    out = [f"## Finite grid world vs plain enumeration ({res['label']})", "",
           f"{res['git'].get('describe') or 'symseed from ' + res['git']['symseed_imported_from']}; "
           f"{res['machine']['cpu']}, "
           f"{res['machine']['cores']} cores; {res['date']}", "",
           "| grid | inputs | enumerate | symseed | ratio | CPU ratio | paths | ms / path | "
           "CPU ms / path | solver calls | calls / path | complete |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    notes = ["", "enumerate: the plain step on every (state, action) input, in this process (no "
             "environment wrapper); ratio: symseed / enumerate; CPU ratio, CPU ms / path: the same "
             "in this process's CPU time (the steadier when other processes share the cores); "
             "complete: every input classified "
             "into a partition with the step's own returns."]
    for row in res["rows"]:
        c = row["counts"]
        ok = "yes" if c["complete"] and row["missed_inputs"] == 0 else f"no ({row['missed_inputs']} missed)"
        out.append(f"| {row['size']}x{row['size']} | {row['inputs']:,} | "
                   f"{benchlib.fmt_s(row['enumerate']['median_s'])} | "
                   f"{benchlib.fmt_range(row['symseed'])} | {benchlib.fmt_ratio(row['ratio'])} | "
                   f"{benchlib.fmt_ratio(row['cpu_ratio']) if 'cpu_ratio' in row else '—'} | "
                   f"{c['partitions']:,} | {row['ms_per_path']:.2f} | "
                   f"{format(row['cpu_ms_per_path'], '.2f') if 'cpu_ms_per_path' in row else '—'} | "
                   f"{benchlib.spread(row['solver_calls'])} | {row['solver_calls_per_path']:.2f} | {ok} |")
    out += notes
    out += benchlib.perturbed_note(res["contention"], "solver calls and path counts are deterministic, timings are not")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = benchlib.bench_parser(__doc__, "timed symseed runs per size", HERE / "results-finite-grid.json")
    ap.add_argument("--sizes", default="5,8,16")
    args = ap.parse_args(argv)
    cont = benchlib.Contention()
    rows = []
    for n in (int(s) for s in args.sizes.split(",")):
        rows.append(bench_size(n, args.n, cont))
        benchlib.log(f"{n}x{n}: {rows[-1]['ratio']:.1f}x enumeration, "
                      f"{rows[-1]['solver_calls_per_path']:.2f} solver calls a path")
    print(benchlib.write_results(args.out, args.label, rows, cont, markdown))
    return 0 if all(r["counts"]["complete"] and r["missed_inputs"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
