"""Finite domains against plain enumeration, both modes (issue 18, part 2): Gymnasium's toy-text
environments and the grid world of ``finite_grid.py``.

    .venv/bin/python benchmarks/finite_domains.py [--cases NAME,...] [-n 3] [--label TEXT]
        [--out benchmarks/results-finite-domains.json]

For every case, in one run: **plain**, the step run on every (state, action) input the cheapest
way a user would (toy text: ``env.unwrapped.s = s; env.unwrapped.step(a)`` on one environment;
the grid: ``GridWorld.step``), median of 5 passes; **concolic pass**, one concolic run of the
engine per input inside one patched context, no tree and no replay (the floor of any mode that
runs every input concolically); then ``symseed`` in each mode (median of ``-n`` runs after a
warm-up): ``symbolic`` (branch after branch), ``enumerate`` (every input run or placed,
witnesses replayed as always) and ``enumerate`` with ``validate=False`` (no replays: what the
pass itself costs). Ratios are against plain in the same run; net ratios leave out what an
analysis of a one-branch function costs (the start of any analysis: the issue's target does not
count it). Every result must be complete,
the two validated modes must give the same partitions (action and condition), and on the grid
every input is classified into a partition with the step's own returns.

MiniGrid (``pip install minigrid``, the ``bench`` extra): MiniGrid-Empty-5x5-v0 and -8x8-v0
unmodified, state ``agent_pos`` (the 3x3 or 6x6 cells inside the walls) and ``agent_dir``, every
action; plain sets them
(and ``step_count`` to 0) on one unwrapped environment and calls ``step(a)``.

Toy-text inputs are (state, action); FrozenLake's slip is a random draw on top of them (a
partition per outcome), which the plain pass draws once per input. The JSON keeps how many cores
other processes kept busy (``benchlib.py``'s ``Contention``): compare ratios within one run.
"""

from __future__ import annotations

import importlib.util
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import symseed
from symseed.engine.concolic import ConcolicRunner, RunCount
from symseed.engine.deadline import Interrupter
from symseed.engine.explorer import Explorer
from symseed.engine.libimpl import patched
from symseed.engine.spec import Options, Var
from symseed.partitioning import as_vars

HERE = Path(__file__).resolve().parent


def _load(name: str, file: str) -> Any:
    spec = importlib.util.spec_from_file_location(name, HERE / file)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


benchlib = _load("benchlib", "benchlib.py")
finite_grid = _load("finite_grid", "finite_grid.py")

MODES = (("symbolic", {"mode": "symbolic"}), ("enumerate", {"mode": "enumerate"}),
         ("enumerate, no replays", {"mode": "enumerate", "validate": False}))


@dataclass
class Case:
    name: str
    inputs: list[dict[str, int]]
    plain: Callable[[], Any]
    analyse: Callable[..., Any]
    #: the step as the engine calls it, its variables and the modules it patches
    call: Callable[[list[Any]], Any]
    state: tuple[Var, ...]
    action: tuple[Var, ...]
    module_globals: list[dict[str, Any]]
    check: Callable[[Any], int] | None = None


def toy_text(name: str, env_id: str, kwargs: dict[str, Any]) -> Case:
    import gymnasium as gym

    from symseed.targets import env_target

    u = gym.make(env_id, **kwargs).unwrapped
    u.reset(seed=0)
    inputs = [{"s": s, "a": a} for s in range(u.observation_space.n) for a in range(u.action_space.n)]

    def plain() -> None:
        for i in inputs:
            u.s = i["s"]
            u.step(i["a"])

    target = env_target(env_id, env_kwargs=dict(kwargs), state_attrs=["s"])

    def analyse(**options: Any) -> Any:
        return symseed.partition_env(env_id, state_attr="s", env_kwargs=kwargs, **options)

    return Case(name, inputs, plain, analyse, target.call, target.state, target.action,
                target.module_globals)


def minigrid_state(n: int) -> dict[str, range]:
    """MiniGrid-Empty-NxN-v0's state: the agent's cell (the walls take the border) and
    direction."""
    return {"agent_pos[0]": range(1, n - 1), "agent_pos[1]": range(1, n - 1), "agent_dir": range(0, 4)}


#: MiniGrid-Empty-5x5-v0's state
MINIGRID_STATE = minigrid_state(5)


def minigrid(name: str, env_id: str, n: int) -> Case:
    """An unmodified MiniGrid environment (``pip install minigrid``): the state is
    ``agent_pos`` and ``agent_dir``, every action; its step builds the agent's partial view."""
    import gymnasium as gym

    from symseed.targets import env_target

    u: Any = gym.make(env_id).unwrapped
    u.reset(seed=0)
    box = minigrid_state(n)
    inputs = [{"agent_pos[0]": x, "agent_pos[1]": y, "agent_dir": d, "a": a}
              for x in box["agent_pos[0]"] for y in box["agent_pos[1]"] for d in box["agent_dir"]
              for a in range(u.action_space.n)]

    def plain() -> None:
        for i in inputs:
            u.agent_pos, u.agent_dir, u.step_count = (i["agent_pos[0]"], i["agent_pos[1]"]), i["agent_dir"], 0
            u.step(i["a"])

    state = as_vars(box, "state")
    target = env_target(env_id, state, state_attrs=["agent_pos", "agent_dir"])

    def analyse(**options: Any) -> Any:
        return symseed.partition_env(env_id, state_attr="agent_pos,agent_dir", state=box, **options)

    return Case(name, inputs, plain, analyse, target.call, target.state, target.action,
                target.module_globals)


def grid(n: int) -> Case:
    env = finite_grid.GridWorld(n)
    state, action = env.bounds()
    raw = env.inputs()
    inputs = [{"x": x, "y": y, "d": d, "a": a} for x, y, d, a in raw]

    def analyse(**options: Any) -> Any:
        return symseed.partition(env.step, state=state, action=action, **options)

    svars, avars = as_vars(state, "state"), as_vars(action, "action")
    return Case(f"own grid {n}x{n}", inputs, lambda: finite_grid.enumerate_all(env, raw), analyse,
                lambda args: env.step(*args), svars, avars, [finite_grid.__dict__],
                lambda r: finite_grid.check_complete(r, env, raw))


CASES: dict[str, Callable[[], Case]] = {
    "frozenlake4": lambda: toy_text("FrozenLake 4x4", "FrozenLake-v1", {}),
    "frozenlake8": lambda: toy_text("FrozenLake 8x8", "FrozenLake-v1", {"map_name": "8x8"}),
    "cliffwalking": lambda: toy_text("CliffWalking", "CliffWalking-v1", {}),
    "taxi": lambda: toy_text("Taxi", "Taxi-v4", {}),
    "minigrid5": lambda: minigrid("MiniGrid Empty 5x5", "minigrid:MiniGrid-Empty-5x5-v0", 5),
    "minigrid8": lambda: minigrid("MiniGrid Empty 8x8", "minigrid:MiniGrid-Empty-8x8-v0", 8),
    "grid5": lambda: grid(5),
    "grid8": lambda: grid(8),
    "grid16": lambda: grid(16),
}


#: the cases whose environment comes from an optional package (the ``bench`` extra)
NEEDS = {"minigrid5": "minigrid", "minigrid8": "minigrid"}


def concolic_pass(case: Case) -> None:
    """One concolic run per input, the step's modules patched once (no tree, no replay)."""
    runners: dict[tuple, ConcolicRunner] = {}
    enumerated = [v for v in case.state + case.action if not v.symbolic]
    with patched(case.module_globals):
        for i in case.inputs:
            fixed = {v.name: i[v.name] for v in enumerated}
            k = tuple(fixed.values())
            if k not in runners:
                runners[k] = ConcolicRunner(case.call, case.state, case.action, fixed, Options(),
                                            RunCount(), Interrupter(None))
            runners[k].run(dict(i))


def one_branch(x: Any) -> int:
    return 1 if x > 0 else 0


def start_cost() -> float:
    """What an analysis costs before it reaches the step (not counted in the net ratios): the
    median of 5 analyses of a one-branch function over three integers, after a warm-up."""
    def analyse() -> Any:
        return symseed.partition(one_branch, state={"x": range(-1, 2)})

    analyse()
    return statistics.median(benchlib.timed(analyse)[0] for _ in range(5))


def bench_case(key: str, runs: int, cont: Any, start_s: float) -> dict[str, Any]:
    case = CASES[key]()
    with cont.section(f"plain {key}"):
        case.plain()
        plain, plain_cpu = [], []
        for _ in range(5):
            wall, cpu, _out = benchlib.timed_cpu(case.plain)
            plain.append(wall)
            plain_cpu.append(cpu)
    with cont.section(f"concolic pass {key}"):
        concolic_pass(case)
        conc = [benchlib.timed(lambda: concolic_pass(case))[0] for _ in range(3)]
    plain_s, plain_cpu_s = statistics.median(plain), statistics.median(plain_cpu)
    row: dict[str, Any] = {"case": case.name, "key": key, "inputs": len(case.inputs), "start_s": start_s,
                           "plain": benchlib.summary(plain), "plain_cpu": benchlib.summary(plain_cpu),
                           "concolic_pass": benchlib.summary(conc),
                           "concolic_ratio": statistics.median(conc) / plain_s, "modes": {}}
    conditions = {}
    for label, options in MODES:
        with cont.section(f"{label} {key}"):
            case.analyse(**options)  # warm-up
            times, cpus, results = [], [], []
            for _ in range(runs):
                dt, cpu, r = benchlib.timed_cpu(lambda o=options: case.analyse(**o))
                times.append(dt)
                cpus.append(cpu)
                results.append(r)
        r = results[-1]
        sym_s = statistics.median(times)
        paths = max(len(r.partitions), 1)
        conditions[label] = {(tuple(sorted(p.action.items())), p.condition) for p in r.partitions}
        row["modes"][label] = {
            "seconds": benchlib.summary(times), "ratio": sym_s / plain_s,
            "cpu_seconds": benchlib.summary(cpus),
            "cpu_ratio": statistics.median(cpus) / plain_cpu_s,
            "net_ratio": max(sym_s - start_s, 0.0) / plain_s,
            "counts": benchlib.result_counts(r), "ms_per_path": 1000 * sym_s / paths,
            "runs_per_path": r.stats.runs / paths, "solver_calls": r.stats.solver_calls,
            "mode": r.stats.mode, "enumerated_inputs": r.stats.enumerated_inputs,
            "missed_inputs": case.check(r) if case.check is not None else None}
    row["modes_agree"] = conditions["symbolic"] == conditions["enumerate"]
    with cont.section(f"breakdown {key}"):
        row["breakdown"] = breakdown(case)
    return row


def breakdown(case: Case) -> dict[str, float]:
    """Where the enumeration mode's time goes, from one analysis with its concolic runs (the
    pass's and the replays') and its plain replays timed, and within both the fresh copies of
    an environment (toy text: one per run); the rest: the tree, the masks, the exact checks,
    the branches no input took."""
    from symseed.envs.attributes import FreshCopies

    spent = {"concolic_runs": 0.0, "plain_replays": 0.0, "env_copies": 0.0}

    def timing(fn: Callable[..., Any], what: str) -> Callable[..., Any]:
        def timed(*args: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args)
            finally:
                spent[what] += time.perf_counter() - t0
        return timed

    run, plain, fresh = ConcolicRunner.run, Explorer.plain_run, FreshCopies.copy
    ConcolicRunner.run = timing(run, "concolic_runs")  # type: ignore[method-assign]
    Explorer.plain_run = timing(plain, "plain_replays")  # type: ignore[method-assign]
    FreshCopies.copy = timing(fresh, "env_copies")  # type: ignore[method-assign]
    try:
        total, _r = benchlib.timed(lambda: case.analyse(mode="enumerate"))
    finally:
        ConcolicRunner.run, Explorer.plain_run, FreshCopies.copy = run, plain, fresh  # type: ignore[method-assign]
    rest = total - spent["concolic_runs"] - spent["plain_replays"]
    return {"total_s": total, **{f"{k}_s": v for k, v in spent.items()}, "rest_s": rest}


def _ok(row: dict[str, Any], m: dict[str, Any]) -> bool:
    return bool(m["counts"]["complete"] and not m["missed_inputs"] and row["modes_agree"])


def markdown(res: dict[str, Any]) -> str:
    start = benchlib.fmt_s(res["rows"][0]["start_s"]) if res["rows"] else "—"
    out = [f"## Finite domains vs plain enumeration, both modes ({res['label']})", "",
           f"{res['git'].get('describe') or 'symseed from ' + res['git']['symseed_imported_from']}; "
           f"{res['machine']['cpu']}, {res['machine']['cores']} cores; {res['date']}", "",
           "| case | inputs | plain | concolic pass | mode | symseed | ratio | net ratio | CPU ratio | "
           "paths | ms / path | runs / path | solver calls | complete |",
           "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for row in res["rows"]:
        first = True
        for label, m in row["modes"].items():
            head = (f"| {row['case']} | {row['inputs']:,} | {benchlib.fmt_s(row['plain']['median_s'])} | "
                    f"{benchlib.fmt_s(row['concolic_pass']['median_s'])} "
                    f"({benchlib.fmt_ratio(row['concolic_ratio'])}) |") if first else "| | | | |"
            first = False
            ok = "yes" if _ok(row, m) else "NO"
            out.append(f"{head} {label} | {benchlib.fmt_range(m['seconds'])} | "
                       f"{benchlib.fmt_ratio(m['ratio'])} | {benchlib.fmt_ratio(m['net_ratio'])} | "
                       f"{benchlib.fmt_ratio(m['cpu_ratio']) if 'cpu_ratio' in m else '—'} | "
                       f"{m['counts']['partitions']:,} | "
                       f"{m['ms_per_path']:.2f} | {m['runs_per_path']:.2f} | {m['solver_calls']} | {ok} |")
    out += ["", "plain: the step on every (state, action) input, the cheapest way (toy text: one "
            "unwrapped environment, `s` set and `step(a)` called; MiniGrid: `agent_pos`, "
            "`agent_dir` and `step_count` set, `step(a)`; the grid: `GridWorld.step`); "
            "concolic pass: one concolic run of the engine per input, nothing else (its ratio to "
            "plain in brackets: the floor of a mode that runs every input concolically); ratio: "
            "symseed / plain; net ratio: the same less what an analysis of a one-branch function "
            f"over three integers takes ({start}: the start of an analysis, which the issue's "
            "target does not count); CPU ratio: the same in this process's CPU time (medians of "
            "the same runs), the steadier of the two when other processes share the cores; runs: concolic runs (replays included; plain replays are not "
            "counted); complete: no truncation, nothing unknown, the symbolic and enumerate modes "
            "give the same partitions (action and condition), and on the grid every input is "
            "classified into a partition with the step's own returns."]
    out += ["", "Where the enumeration mode's time goes (one analysis, its runs timed; shares of "
            "its total):", "", "| case | total | concolic runs (pass and replays) | plain replays "
            "| of both, environment copies | the rest (tree, masks, exact checks, bookkeeping) |",
            "|---|---:|---:|---:|---:|---:|"]
    for row in res["rows"]:
        b = row["breakdown"]
        shares = [f"{100 * b[k] / b['total_s']:.0f}%"
                  for k in ("concolic_runs_s", "plain_replays_s", "env_copies_s", "rest_s")]
        out.append(f"| {row['case']} | {benchlib.fmt_s(b['total_s'])} | " + " | ".join(shares) + " |")
    out += benchlib.perturbed_note(res["contention"], "counts are deterministic, timings are not (compare ratios within a row)")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = benchlib.bench_parser(__doc__, "timed symseed runs per case and mode", HERE / "results-finite-domains.json")
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args(argv)
    cont = benchlib.Contention()
    rows = []
    with cont.section("start"):
        start_s = start_cost()
    for key in args.cases.split(","):
        if key in NEEDS and importlib.util.find_spec(NEEDS[key]) is None:
            benchlib.log(f"{key}: skipped ({NEEDS[key]} is not installed: pip install -e '.[bench]')")
            continue
        rows.append(bench_case(key, args.n, cont, start_s))
        modes = rows[-1]["modes"]
        benchlib.log(f"{key}: " + ", ".join(f"{k} {m['ratio']:.1f}x" for k, m in modes.items()))
    print(benchlib.write_results(args.out, args.label, rows, cont, markdown))
    return 0 if all(_ok(r, m) for r in rows for m in r["modes"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
