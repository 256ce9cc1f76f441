"""``symseed partition``: the feasible execution paths of a step function."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np

from symseed.cli._common import (
    EXIT_INCOMPLETE,
    EXIT_OK,
    _kwargs,
    _write_json,
    check_json_path,
    check_unique,
    flag,
    non_negative_int,
    parse_var,
    seconds,
    stdout_to_stderr,
)
from symseed.cli.text_table import hanging, printable, table_lines, width_of, wrapped
from symseed.engine.spec import MAX_BOX, MAX_INPUTS, MAX_SOLVER_TIMEOUT, MODES, Options, Var
from symseed.errors import UsageError

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

    from rich.console import Console
    from rich.progress import Progress, TaskID

    from symseed.cli._common import Subparsers
    from symseed.core.terms import Term
    from symseed.partitioning import Partition, Partitioning
    from symseed.partitioning.paths import PathText, Stats
    from symseed.targets import Target

def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    pp = sub.add_parser("partition", help="partition a step function's state space by its paths",
                        description="Partition a step function (or an unmodified Gymnasium "
                                    "environment's step) into its feasible execution paths.")
    pp.add_argument("target", nargs="?", help="package.module:function or path/to/file.py:function")
    pp.add_argument("--env", metavar="ID", help="a Gymnasium environment id, analysed unmodified")
    pp.add_argument("--env-kwarg", metavar="KEY=VALUE", action="append", default=[],
                    help="keyword argument for gymnasium.make (repeatable), e.g. slip=0")
    pp.add_argument("--state-attr", metavar="NAME[,NAME...]", action="append", default=[],
                    help="with --env: the attributes of env.unwrapped that hold the true state "
                         "(scalars, tuples, numpy arrays; default: env.unwrapped.state), e.g. "
                         "--state-attr agent_pos or --state-attr s; variables are named NAME or "
                         "NAME[i]")
    pp.add_argument("--state", metavar="NAME=LO:HI", action="append", default=[],
                    help="a real (LO:HI) or integer (LO..HI) state variable, in parameter order")
    pp.add_argument("--action", metavar="NAME=V1,V2|LO:HI", action="append", default=[],
                    help="an enumerated (V1,V2,...), real (LO:HI) or integer (LO..HI) action variable")
    pp.add_argument("--max-paths", type=int, default=Options.max_paths, metavar="N",
                    help="stop after N partitions (default %(default)s)")
    pp.add_argument("--timeout", type=seconds("--timeout"), default=None, metavar="SECONDS",
                    help="wall-clock limit of the whole analysis; each action gets an equal share "
                         "of the time left, then those cut short go on (default: none)")
    pp.add_argument("--solver-timeout", type=seconds("--solver-timeout", MAX_SOLVER_TIMEOUT),
                    default=Options.solver_timeout, metavar="SECONDS",
                    help=f"hard limit of one solver query, at most {MAX_SOLVER_TIMEOUT:g} "
                         "(default %(default)s)")
    pp.add_argument("--max-depth", type=int, default=Options.max_depth, metavar="N",
                    help="decisions on one path before it is cut (default %(default)s)")
    pp.add_argument("--seed", type=non_negative_int("--seed"), default=0,
                    help="seed of the numeric search, a whole number >= 0 (default 0)")
    flag(pp, "--assume-real-arithmetic",
         "count branches infeasible over the reals but not proven infeasible in "
         "float64 as infeasible (stats.rounding_unverified) instead of searching "
         "them for a float64 witness and listing the rest under 'unknown'")
    flag(pp, "--strict-rounding",
         "the default now (kept for compatibility): such branches are searched "
         "and, if unresolved, listed under 'unknown'")
    pp.add_argument("--mode", choices=MODES, default="auto",
                    help="how paths are found: 'enumerate' runs every input of a small integer box "
                         "(every variable an integer or enumerated, at most "
                         f"{MAX_BOX:,} points per action and {MAX_INPUTS:,} inputs in all), "
                         "'symbolic' reaches branch after branch with the strategies and "
                         "solvers; 'auto' (default) enumerates where that applies")
    flag(pp, "--fail-on-raise",
         "exit 1 when the step raises on some path (each such path is a "
         "partition marked 'raises', with its witness; without this flag a "
         "complete analysis exits 0 whatever its paths do)")
    pp.add_argument("--json", metavar="FILE",
                    help="write the partitioning as JSON, schema symseed.partitioning/1 "
                         "(docs/formats.md; '-': stdout)")
    flag(pp, "--quiet",
         "no table, no progress (an incomplete result still gets one line on stderr)")
    flag(pp, "--no-progress", "no progress display")
    return pp

def _partition(args: argparse.Namespace, options: Options, progress: _Progress) -> Partitioning:
    """The partitioning of the environment or function the flags name."""
    from symseed.partitioning import partition_env, partition_target

    states = [parse_var(s, "state") for s in args.state]
    actions = [parse_var(a, "action") for a in args.action]
    check_unique(states, actions)
    if args.env and args.target:
        raise UsageError("give either a TARGET or --env ID, not both")
    if args.env:
        kwargs = _kwargs(args.env_kwarg)
        attrs = [n for part in args.state_attr for n in part.split(",")] if args.state_attr else None
        return partition_env(args.env, state_attr=attrs, state=states, action=actions,
                             env_kwargs=kwargs, options=options, on_progress=progress)
    return partition_target(_function(args, states, actions), options, progress)


def _function(args: argparse.Namespace, states: list[Var], actions: list[Var]) -> Target:
    from symseed.targets import check_arity, function_target

    if not args.target:
        raise UsageError("partition needs a TARGET (module:function or file.py:function) or --env ID")
    if args.env_kwarg:
        raise UsageError("--env-kwarg goes with --env")
    if args.state_attr:
        raise UsageError("--state-attr goes with --env (a function's state is its parameters)")
    t = function_target(args.target)
    if not states and not actions:
        raise UsageError(f"declare the parameters of {args.target} with --state and --action "
                         "(e.g. --state p=-1.2:2.4 --action a=0,1,2)")
    assert t.function is not None  # function_target always sets it
    check_arity(t.function, len(states) + len(actions), args.target)
    t.state, t.action = tuple(states), tuple(actions)
    return t


class _Progress:
    """A live progress line on stderr (paths found, time) while exploring, with rich; off when
    stderr is not a terminal, and gone once the analysis ends."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self._bar: Progress | None = None
        self._task: TaskID | None = None

    def __call__(self, paths: int, seconds: float) -> None:
        if not self.enabled:
            return
        if self._bar is None:
            from rich.console import Console
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            self._bar = Progress(SpinnerColumn(), TextColumn("exploring: {task.completed} paths"),
                                 TimeElapsedColumn(), console=Console(file=sys.stderr),
                                 transient=True)
            self._bar.start()
            self._task = self._bar.add_task("explore", total=None)
        assert self._task is not None  # (added with the bar)
        self._bar.update(self._task, completed=paths)

    def done(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None


def _fmt_num(x: object) -> str:
    """Short text for a value the step returned."""
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def _fmt_exact(x: object) -> str:
    """Exact text for a witness or an action value: ``repr`` digits round-trip to the same
    float, so a witness never appears to contradict its condition."""
    if isinstance(x, np.generic):
        x = x.item()
    return repr(x) if isinstance(x, float) else str(x)


def _fmt_returns(x: object, text: PathText) -> str:
    j = text.returns(x)

    def f(v: object) -> str:
        if isinstance(v, list):
            return "(" + ", ".join(f(e) for e in v) + ")"
        if isinstance(v, str):
            return v if len(v) < 30 else v[:27] + "..."
        return _fmt_num(v)
    return f(j)


def _fmt_ending(p: Partition, text: PathText) -> str:
    """The returns column: what the step returned, or what it raised."""
    if p.raises is None:
        return _fmt_returns(p.returns, text)
    message = p.raises.message if len(p.raises.message) < 60 else p.raises.message[:57] + "..."
    return f"raises {p.raises.type}" + (f": {message}" if message else "")


def raise_lines(partitions: Iterable[Partition]) -> list[str]:
    """One line per place the step raises, in the order of the first partition raising there:
    ``3 partitions raise IndexError at env.py:142 (ids 4, 9, 17)``."""
    groups: dict[str, list[int]] = {}
    for p in partitions:
        if p.raises is not None:
            groups.setdefault(p.raises.site, []).append(p.id)
    return [f"{_count(len(ids), 'partition raises', 'partitions raise')} {site} "
            f"({'id' if len(ids) == 1 else 'ids'} {_id_list(ids)})" for site, ids in groups.items()]


def _count(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def _id_list(ids: list[int], shown: int = 8) -> str:
    text = ", ".join(str(i) for i in ids[:shown])
    return text if len(ids) <= shown else f"{text}, ... ({len(ids)} in all)"


def _unique(lits: Iterable[Term]) -> list[Term]:
    """The conjuncts of a condition, each once (terms are hash-consed: equal means identical)."""
    seen: set[int] = set()
    out = []
    for lit in lits:
        if lit.id not in seen:
            seen.add(lit.id)
            out.append(lit)
    return out


def _assignments(values: Mapping[str, object]) -> list[str]:
    return [f"{k}={_fmt_exact(v)}" for k, v in values.items()]


def print_table(result: Partitioning, out: TextIO | None = None, width: int | None = None
                ) -> None:
    """The partitions on the terminal: the legend of shared subexpressions (``e1 = ...``) first,
    then one row per partition, then the unknown paths and a summary line.

    Text wraps at spaces only, so no number is ever broken: every column is at least as wide as
    its longest word. When that leaves the condition column narrower than
    :data:`MIN_CONDITION_WIDTH` (or the table cannot fit at all), each partition is printed as a
    block of lines instead.
    """
    from symseed.core import terms as T
    from symseed.partitioning.paths import PathText

    console = _Console(file=out or sys.stdout, width=width, soft_wrap=False, highlight=False)
    width = console.width
    parts = result.partitions
    lits_of = [_unique(p.literals) for p in parts]
    shared = T.shared_subterms([l for ls in lits_of for l in ls])
    names = {t.id: f"e{i + 1}" for i, t in enumerate(shared)}
    text = PathText(names)
    with_action = any(p.action for p in parts)
    conditions = [" && ".join(text.term(l) for l in ls) or "true" for ls in lits_of]
    endings = [_fmt_ending(p, text) for p in parts]

    def status(p: Partition) -> str:
        return p.status if p.status == "sat" else f"{p.status} (delta {p.delta:.1g})"

    lines = [printable(line) for line in raise_lines(parts)]
    title = f"{len(parts)} partitions of {result.target}"
    if shared:
        lines += wrapped(printable(f"{title}; shared subexpressions:"), width, fold=True)
        lines += [hanging(f"  {names[t.id]} = ", text.term(t), width) for t in shared]
    headers = ["id", *(["action"] if with_action else []), "status", "witness", "returns",
               "condition"]
    rows = []
    for p, ending, cond in zip(parts, endings, conditions):
        row = [str(p.id)]
        if with_action:
            row.append("\n".join(_assignments(p.action)))
        row += [status(p), "\n".join(_assignments(p.witness)) or "-", ending, cond]
        rows.append([printable(c) for c in row])
    widths = _column_widths(headers, rows, width)
    if widths is not None:
        lines += table_lines(title, headers, rows, widths, [h == "id" for h in headers])
    else:
        lines += wrapped(printable(title), width, fold=True)
        for p, ending, cond in zip(parts, endings, conditions):
            head = ", ".join(x for x in (", ".join(_assignments(p.action)), status(p)) if x)
            lines.append(f"partition {p.id}: {head}")
            lines += [hanging(f"  {label:<10}", body, width) for label, body in (
                ("witness", ", ".join(_assignments(p.witness)) or "-"), ("returns", ending),
                ("condition", cond))]
    for u in result.unknown:
        where = ", ".join(_assignments({**u.action, **u.fixed_state}))
        lines.append(hanging("unknown   ", (where + ": " if where else "") + u.condition, width))
        lines.append(hanging("  reason  ", u.reason, width))
    console.file.write("".join(line + "\n" for line in lines))
    s = result.stats
    raising = sum(p.raises is not None for p in parts)
    console.print(
        f"{len(parts)} partitions{f' ({raising} raise)' if raising else ''}, "
        f"{result.infeasible} infeasible branches, "
        f"{len(result.unknown)} unknown{', TRUNCATED' if result.truncated else ''}; "
        f"{mode_text(s)}{s.solver_calls} solver calls, {s.runs} runs, {s.seconds:.2f} s")


def mode_text(s: Stats) -> str:
    """How the paths were found, when the inputs were enumerated ("" otherwise)."""
    if s.mode != "enumerated":
        return ""
    return f"enumerated {s.enumerated_inputs:,} inputs (every path an input takes), "


def _Console(**kwargs: Any) -> Console:
    from rich.console import Console

    class _NoExitConsole(Console):
        def on_broken_pipe(self) -> None:  # rich would exit 1, which means "incomplete" here
            self.quiet = True
            raise BrokenPipeError

    return _NoExitConsole(**kwargs)


#: below this width of the condition column, partitions are printed as blocks instead of a table
MIN_CONDITION_WIDTH = 40


def _column_widths(headers: list[str], rows: list[list[str]], total: int) -> list[int] | None:
    """Widths (without padding) that give every column at least its longest word, so that text
    wraps at spaces only, and the rest to the columns that want it, the condition first; None
    when the narrowest such table is wider than ``total``."""
    cols = list(zip(headers, *rows))
    lo = [max(width_of(w) for c in col for w in c.split()) if any(c.split() for c in col) else 1
          for col in cols]
    hi = [max(width_of(line) for c in col for line in c.split("\n")) for col in cols]
    room = total - (3 * len(cols) + 1)  # a border left of each column and at the right, padding 1+1
    if sum(lo) > room:
        return None
    widths = list(lo)
    order = [len(cols) - 1] + list(range(len(cols) - 1))  # the condition first, then left to right
    for i in order:
        extra = min(hi[i] - widths[i], room - sum(widths))
        widths[i] += max(extra, 0)
    if widths[-1] < min(hi[-1], MIN_CONDITION_WIDTH):
        return None  # a condition squeezed into a narrow column reads worse than blocks
    return widths


def incomplete_reason(result: Partitioning, options: Options) -> str:
    """One line: why a result is incomplete (exit 1)."""
    why = []
    if result.truncated:
        if options.max_paths is not None and len(result.partitions) >= options.max_paths:
            why.append(f"stopped at --max-paths {options.max_paths}")
        elif options.timeout is not None:
            why.append(f"stopped at --timeout {options.timeout:g} s")
        else:
            why.append("the search was cut short")
    if result.unknown:
        reasons: dict[str, int] = {}
        for u in result.unknown:
            r = u.reason if len(u.reason) <= 100 else u.reason[:97] + "..."
            reasons[r] = reasons.get(r, 0) + 1
        listed = "; ".join(f"{n} x {r}" for r, n in list(reasons.items())[:3])
        more = f"; {len(reasons) - 3} other reasons" if len(reasons) > 3 else ""
        why.append(f"{len(result.unknown)} path condition(s) unknown ({listed}{more})")
    return (f"incomplete: {', and '.join(why)}; {len(result.partitions)} partitions found "
            "(the JSON lists what is missing)")


def options_of(args: argparse.Namespace) -> Options:
    """The engine options of the partition flags (shared by ``partition`` and ``seeds``)."""
    if args.strict_rounding and args.assume_real_arithmetic:
        raise UsageError("--strict-rounding and --assume-real-arithmetic contradict each other: "
                         "give at most one")
    return Options(max_paths=args.max_paths, timeout=args.timeout,
                   solver_timeout=args.solver_timeout, max_depth=args.max_depth, seed=args.seed,
                   assume_real_arithmetic=args.assume_real_arithmetic, mode=args.mode)


def analyse(args: argparse.Namespace, options: Options) -> Partitioning:
    """Load the target of the partition flags and partition it, the step's stdout on stderr."""
    progress = _Progress(enabled=not (args.quiet or args.no_progress))
    with stdout_to_stderr():  # the step's own prints (and the target's imports') go to stderr
        try:
            return _partition(args, options, progress)
        finally:
            progress.done()


def failed_on_raise(args: argparse.Namespace, result: Partitioning) -> bool:
    """With ``--fail-on-raise``: whether some path raises (then stderr says where)."""
    if not args.fail_on_raise or not result.raising:
        return False
    print(f"symseed: --fail-on-raise: {'; '.join(raise_lines(result.partitions))}",
          file=sys.stderr)
    return True


def run(args: argparse.Namespace) -> int:
    options = options_of(args)
    check_json_path(args.json)
    result = analyse(args, options)
    if args.json:
        _write_json(args.json, result.to_json())
    if not args.quiet and args.json != "-":
        print_table(result)
    if not result.complete:
        print(f"symseed: {incomplete_reason(result, options)}", file=sys.stderr)
    failed = failed_on_raise(args, result)
    return EXIT_OK if result.complete and not failed else EXIT_INCOMPLETE
