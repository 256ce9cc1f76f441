"""``symseed partition``: the feasible execution paths of a step function."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from symseed.cli._common import EXIT_INCOMPLETE, EXIT_OK, _env_kwarg, _write_json, parse_var
from symseed.engine.spec import Options
from symseed.errors import UsageError

def add_parser(sub: Any) -> argparse.ArgumentParser:
    pp = sub.add_parser("partition", help="partition a step function's state space by its paths",
                        description="Partition a step function (or an unmodified Gymnasium "
                                    "environment's step) into its feasible execution paths.")
    pp.add_argument("target", nargs="?", help="package.module:function or path/to/file.py:function")
    pp.add_argument("--env", metavar="ID", help="a Gymnasium environment id, analysed unmodified")
    pp.add_argument("--env-kwarg", metavar="KEY=VALUE", action="append", default=[],
                    help="keyword argument for gymnasium.make (repeatable), e.g. slip=0")
    pp.add_argument("--state", metavar="NAME=LO:HI", action="append", default=[],
                    help="a real (LO:HI) or integer (LO..HI) state variable, in parameter order")
    pp.add_argument("--action", metavar="NAME=V1,V2|LO:HI", action="append", default=[],
                    help="an enumerated (V1,V2,...), real (LO:HI) or integer (LO..HI) action variable")
    pp.add_argument("--max-paths", type=int, default=Options.max_paths, metavar="N",
                    help="stop after N partitions (default %(default)s)")
    pp.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                    help="wall-clock limit of the whole analysis")
    pp.add_argument("--solver-timeout", type=float, default=Options.solver_timeout, metavar="SECONDS",
                    help="hard limit of one solver query (default %(default)s)")
    pp.add_argument("--max-depth", type=int, default=Options.max_depth, metavar="N",
                    help="decisions on one path before it is cut (default %(default)s)")
    pp.add_argument("--seed", type=int, default=0, help="seed of the numeric search (default 0)")
    pp.add_argument("--assume-real-arithmetic", action="store_true",
                    help="count branches infeasible over the reals but not proven infeasible in "
                         "float64 as infeasible (stats.rounding_unverified) instead of searching "
                         "them for a float64 witness and listing the rest under 'unknown'")
    pp.add_argument("--strict-rounding", action="store_true",
                    help="the default now (kept for compatibility): such branches are searched "
                         "and, if unresolved, listed under 'unknown'")
    pp.add_argument("--json", metavar="FILE", help="write the partitioning as JSON ('-': stdout)")
    pp.add_argument("--quiet", action="store_true", help="no table, no progress")
    pp.add_argument("--no-progress", action="store_true", help="no progress display")
    return pp




def _load(args: argparse.Namespace):
    from symseed.targets import check_arity, env_target, function_target

    states = [parse_var(s, "state") for s in args.state]
    actions = [parse_var(a, "action") for a in args.action]
    if args.env and args.target:
        raise UsageError("give either a TARGET or --env ID, not both")
    if args.env:
        kwargs = dict(_env_kwarg(k) for k in args.env_kwarg)
        return env_target(args.env, states, actions, kwargs)
    if not args.target:
        raise UsageError("partition needs a TARGET (module:function or file.py:function) or --env ID")
    if args.env_kwarg:
        raise UsageError("--env-kwarg goes with --env")
    t = function_target(args.target)
    if not states and not actions:
        raise UsageError(f"declare the parameters of {args.target} with --state and --action "
                         "(e.g. --state p=-1.2:2.4 --action a=0,1,2)")
    check_arity(t.function, len(states) + len(actions), args.target)
    t.state, t.action = tuple(states), tuple(actions)
    return t


class _Progress:
    """Progress on stderr: a live line on a terminal, a line every few seconds otherwise."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.last = 0.0

    def __call__(self, paths: int, seconds: float) -> None:
        if not self.enabled:
            return
        if self.tty:
            if seconds - self.last >= 0.1:
                self.last = seconds
                sys.stderr.write(f"\r  exploring: {paths} paths, {seconds:.1f} s")
                sys.stderr.flush()
        elif seconds - self.last >= 5.0:
            self.last = seconds
            sys.stderr.write(f"  exploring: {paths} paths, {seconds:.1f} s\n")
            sys.stderr.flush()

    def done(self) -> None:
        if self.enabled and self.tty and self.last > 0:
            sys.stderr.write("\r" + " " * 60 + "\r")
            sys.stderr.flush()


def _fmt_num(x: Any) -> str:
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def _fmt_returns(x: Any) -> str:
    from symseed.partitioning import jsonable

    j = jsonable(x)

    def f(v: Any) -> str:
        if isinstance(v, list):
            return "(" + ", ".join(f(e) for e in v) + ")"
        if isinstance(v, str):
            return v if len(v) < 30 else v[:27] + "..."
        return _fmt_num(v)
    return f(j)


def print_table(result: Any, out: Any = None) -> None:
    from rich.console import Console
    from rich.table import Table

    from symseed.engine import terms as T

    console = Console(file=out or sys.stdout, soft_wrap=False)
    all_lits = [l for p in result.partitions for l in p.literals]
    shared = T.shared_subterms(all_lits)
    names = {t.id: f"e{i + 1}" for i, t in enumerate(shared)}
    table = Table(title=f"{len(result.partitions)} partitions of {result.target}", show_lines=False)
    table.add_column("id", justify="right")
    if any(p.action for p in result.partitions):
        table.add_column("action")
    table.add_column("status")
    table.add_column("witness")
    table.add_column("returns")
    table.add_column("condition", overflow="fold")
    for p in result.partitions:
        row = [str(p.id)]
        if any(q.action for q in result.partitions):
            row.append(", ".join(f"{k}={_fmt_num(v)}" for k, v in p.action.items()))
        row.append(p.status if p.status == "sat" else f"{p.status} ({p.delta:.1g})")
        row.append(", ".join(f"{k}={_fmt_num(v)}" for k, v in p.witness.items()))
        row.append(_fmt_returns(p.returns))
        row.append(" && ".join(T.to_infix(l, names) for l in p.literals) or "true")
        table.add_row(*row)
    console.print(table)
    for t in shared:
        console.print(f"  {names[t.id]} = {T.to_infix(t, {k: v for k, v in names.items() if k != t.id})}",
                      highlight=False)
    for u in result.unknown:
        console.print(f"[yellow]unknown[/yellow] {', '.join(f'{k}={v}' for k, v in u.action.items())}"
                      f" {u.condition}\n  reason: {u.reason}", highlight=False)
    s = result.stats
    console.print(
        f"{len(result.partitions)} partitions, {result.infeasible} infeasible branches, "
        f"{len(result.unknown)} unknown{', TRUNCATED' if result.truncated else ''}; "
        f"{s.solver_calls} solver calls, {s.runs} runs, {s.seconds:.2f} s", highlight=False)


def run(args: argparse.Namespace) -> int:
    from symseed.partitioning import run_analysis

    options = Options(max_paths=args.max_paths, timeout=args.timeout,
                      solver_timeout=args.solver_timeout, max_depth=args.max_depth, seed=args.seed,
                      assume_real_arithmetic=args.assume_real_arithmetic)
    if args.strict_rounding and args.assume_real_arithmetic:
        raise UsageError("--strict-rounding and --assume-real-arithmetic contradict each other: "
                         "give at most one")
    target = _load(args)
    progress = _Progress(enabled=not (args.quiet or args.no_progress))
    try:
        result = run_analysis(target.call, target.state, target.action, options, target.label,
                              target.module_globals, progress)
    finally:
        progress.done()
    if args.json:
        _write_json(args.json, result.to_json())
    if not args.quiet and args.json != "-":
        print_table(result)
    return EXIT_OK if result.complete else EXIT_INCOMPLETE


