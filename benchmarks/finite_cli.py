"""The command line on finite domains, end to end, against a user's enumeration script (issue
18, part 2, as its acceptance check times it): each a fresh process, in one run.

    .venv/bin/python benchmarks/finite_cli.py [--cases NAME,...] [-n 5] [--label TEXT]
        [--out benchmarks/results-finite-cli.json]

For every case (an unmodified environment id): **symseed**, ``symseed partition --env ID ...``
printing its table to a pipe, and with ``--json FILE --quiet``; **start**, the same command on a
one-branch function over three integers (the process's own start, which the issue does not
count); **script**, a Python process that imports the environment's package, makes the
environment and steps every (state, action) input the cheapest way (``enumerate.py`` below),
less a process that only starts Python (``python -c pass``); **loop**, the stepping alone, timed
inside that script. Medians of ``-n`` runs after a warm-up, wall and CPU (the children's user
and system time). Ratios: (symseed - start) / script, and the harsher (symseed - start) / loop,
which also counts the import of the environment's package against symseed. Every command must
exit 0 with the same partition count as the library gives.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import benchlib  # noqa: E402  (benchmarks/ is this script's folder)

PYTHON = sys.executable
SYMSEED = str(Path(PYTHON).with_name("symseed"))

#: key: (name, env id and its keyword arguments, --state-attr, --state flags, the inputs as Python source, the package to
#: import, the statement that sets an input ``i`` on the unwrapped env ``u`` before ``u.step(a)``)
CASES: dict[str, tuple[str, str, str, list[str], str, str | None, str]] = {
    "frozenlake8": ("FrozenLake 8x8", "FrozenLake-v1 map_name=8x8", "s", [],
                    "[(s, a) for s in range(64) for a in range(4)]", None, "u.s = i[0]"),
    "cliffwalking": ("CliffWalking", "CliffWalking-v1", "s", [],
                     "[(s, a) for s in range(48) for a in range(4)]", None, "u.s = i[0]"),
    "taxi": ("Taxi", "Taxi-v4", "s", [], "[(s, a) for s in range(500) for a in range(6)]", None,
             "u.s = i[0]"),
    **{f"minigrid{n}": (f"MiniGrid Empty {n}x{n}", f"minigrid:MiniGrid-Empty-{n}x{n}-v0",
                        "agent_pos,agent_dir",
                        [f"agent_pos[0]=1..{n - 2}", f"agent_pos[1]=1..{n - 2}", "agent_dir=0..3"],
                        f"[((x, y, d), a) for x in range(1, {n - 1}) for y in range(1, {n - 1}) "
                        "for d in range(4) for a in range(7)]", "minigrid",
                        "u.agent_pos, u.agent_dir, u.step_count = i[0][:2], i[0][2], 0")
       for n in (5, 8)},
}

ENUMERATE = """\
import sys, time
import gymnasium as gym
{imp}
env = gym.make({env_id!r}, **{kwargs!r})
u = env.unwrapped
u.reset(seed=0)
inputs = {inputs}
t0 = time.perf_counter()
for i in inputs:
    {set_input}
    u.step(i[1])
print(time.perf_counter() - t0, len(inputs))
"""

ONE_BRANCH = "def step(a, b, c):\n    if a > 0:\n        return 1\n    return 0\n"


def timed_process(cmd: list[str], env: dict[str, str]) -> tuple[float, float, str]:
    """Wall and CPU seconds (user + system of the child) of one process, and its stdout."""
    before = os.times()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    wall = time.perf_counter() - t0
    after = os.times()
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)}: exit {proc.returncode}\n{proc.stderr[-2000:]}")
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    return wall, cpu, proc.stdout


def medians(cmd: list[str], env: dict[str, str], n: int) -> dict[str, Any]:
    timed_process(cmd, env)  # warm-up (file caches, bytecode)
    runs = [timed_process(cmd, env) for _ in range(n)]
    return {"wall": benchlib.summary([r[0] for r in runs]),
            "cpu": benchlib.summary([r[1] for r in runs]), "stdout": runs[-1][2]}


def bench_case(key: str, n: int, cont: Any, start: dict[str, Any], python: dict[str, Any],
               tmp: Path, env: dict[str, str]) -> dict[str, Any]:
    name, env_spec, attrs, states, inputs, package, set_input = CASES[key]
    env_id, *pairs = env_spec.split()
    kwargs = dict(p.split("=", 1) for p in pairs)
    script = tmp / f"enumerate_{key}.py"
    script.write_text(ENUMERATE.format(imp=f"import {package}" if package else "", env_id=env_id,
                                       kwargs=kwargs, inputs=inputs, set_input=set_input))
    flags = ["partition", "--env", env_id, "--state-attr", attrs, "--no-progress"]
    for p in pairs:
        flags += ["--env-kwarg", p]
    for s in states:
        flags += ["--state", s]
    out_json = tmp / f"{key}.json"
    with cont.section(f"script {key}"):
        enum = medians([PYTHON, str(script)], env, n)
    loop_s, inputs_n = enum["stdout"].split()
    with cont.section(f"table {key}"):
        table = medians([SYMSEED, *flags], env, n)
    with cont.section(f"json {key}"):
        js = medians([SYMSEED, *flags, "--quiet", "--json", str(out_json)], env, n)
    doc = json.loads(out_json.read_text())
    import symseed
    from symseed.cli._common import parse_var

    lib = symseed.partition_env(env_id, state_attr=attrs.split(","), env_kwargs=kwargs,
                                state=[parse_var(s, "state") for s in states] or None)
    row: dict[str, Any] = {"case": name, "key": key, "inputs": int(inputs_n),
                           "partitions": len(doc["partitions"]),
                           "same_partitions": len(doc["partitions"]) == len(lib.partitions),
                           "mode": doc["stats"]["mode"], "loop_s": float(loop_s)}
    for what, m in (("script", enum), ("table", table), ("json", js)):
        row[what] = {"wall": m["wall"], "cpu": m["cpu"]}
    for unit in ("wall", "cpu"):
        script_net = enum[unit]["median_s"] - python[unit]["median_s"]
        for what, m in (("table", table), ("json", js)):
            net = max(m[unit]["median_s"] - start[unit]["median_s"], 0.0)
            row[f"{what}_net_{unit}_s"] = net
            row[f"{what}_per_script_{unit}"] = net / script_net
            row[f"{what}_per_loop_{unit}"] = net / float(loop_s)
        row[f"script_net_{unit}_s"] = script_net
    return row


def markdown(res: dict[str, Any]) -> str:
    rows = res["rows"]
    out = [f"## The command line on finite domains, end to end ({res['label']})", "",
           f"{res['git'].get('describe') or 'symseed from ' + res['git']['symseed_imported_from']}; "
           f"{res['machine']['cpu']}, {res['machine']['cores']} cores; {res['date']}", "",
           "| case | inputs | partitions | loop | script (net) | symseed, table (net) | "
           "symseed, --json --quiet (net) | table / script | json / script | table / loop | "
           "json / loop | same count |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        out.append(
            f"| {r['case']} | {r['inputs']:,} | {r['partitions']:,} | {benchlib.fmt_s(r['loop_s'])} | "
            f"{benchlib.fmt_s(r['script_net_wall_s'])} | {benchlib.fmt_s(r['table_net_wall_s'])} | "
            f"{benchlib.fmt_s(r['json_net_wall_s'])} | "
            f"{benchlib.fmt_ratio(r['table_per_script_wall'])} ({benchlib.fmt_ratio(r['table_per_script_cpu'])} CPU) | "
            f"{benchlib.fmt_ratio(r['json_per_script_wall'])} ({benchlib.fmt_ratio(r['json_per_script_cpu'])} CPU) | "
            f"{benchlib.fmt_ratio(r['table_per_loop_wall'])} | {benchlib.fmt_ratio(r['json_per_loop_wall'])} | "
            f"{'yes' if r['same_partitions'] else 'NO'} |")
    s, p = res["start"], res["python"]
    out += ["", f"Each a fresh process, medians of {res['n']} after a warm-up. net: less the start "
            f"(`symseed partition` of a one-branch function over three integers: "
            f"{benchlib.fmt_s(s['wall']['median_s'])}, {benchlib.fmt_s(s['cpu']['median_s'])} CPU) "
            f"for symseed, less `python -c pass` ({benchlib.fmt_s(p['wall']['median_s'])}) for the "
            "script. script: a Python process that imports gymnasium (and the environment's "
            "package), makes the environment and steps every input on its unwrapped copy; loop: "
            "that stepping alone, timed inside it (the harsher ratio: it also counts the import "
            "of the environment's package against symseed). Ratios in wall time, CPU in brackets. "
            "same count: the command's JSON has as many partitions as the library's analysis."]
    out += benchlib.perturbed_note(res["contention"], "the counts are deterministic, the timings are not")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = benchlib.bench_parser(__doc__, "timed processes per command", HERE / "results-finite-cli.json")
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args(argv)
    cont = benchlib.Contention()
    env = {**os.environ, "COLUMNS": "160", "PYTHONWARNINGS": "ignore"}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        (tmp / "one_branch.py").write_text(ONE_BRANCH)
        with cont.section("start"):
            start = medians([SYMSEED, "partition", f"{tmp / 'one_branch.py'}:step", "--state", "a=0..2",
                             "--state", "b=0..2", "--state", "c=0..2", "--no-progress"], env, args.n)
            python = medians([PYTHON, "-c", "pass"], env, args.n)
        rows = []
        for key in args.cases.split(","):
            package = CASES[key][5]
            if package and importlib.util.find_spec(package) is None:
                benchlib.log(f"{key}: skipped ({package} is not installed: pip install -e '.[bench]')")
                continue
            rows.append(bench_case(key, args.n, cont, start, python, tmp, env))
            r = rows[-1]
            benchlib.log(f"{key}: table {r['table_per_script_wall']:.1f}x, json {r['json_per_script_wall']:.1f}x "
                         f"of the script; {r['table_per_loop_wall']:.1f}x, {r['json_per_loop_wall']:.1f}x of the loop")
    for d_ in (start, python):
        d_.pop("stdout", None)
    print(benchlib.write_results(args.out, args.label, rows, cont, markdown,
                                 extra={"start": start, "python": python, "n": args.n}))
    return 0 if all(r["same_partitions"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
