"""``symseed seeds``: partition (or read a partitioning) and sample start states in every partition."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from typing import TYPE_CHECKING, Any, TextIO

from symseed.cli import partition as partition_cli
from symseed.cli._common import (
    EXIT_INCOMPLETE,
    EXIT_OK,
    _write_json,
    check_json_path,
    flag,
    non_negative_int,
    seconds,
)
from symseed.errors import TimeLimitReached, UsageError, check_deadline

if TYPE_CHECKING:
    from symseed.cli._common import Subparsers
    from symseed.partitioning import Partitioning
    from symseed.seeding import SeedSet
    from symseed.seeding.coverage import Coverage
    from symseed.seeding.goals import Goal
    from symseed.targets import TargetRef


def _partition_parser() -> argparse.ArgumentParser:
    """``symseed partition``'s own parser, used as the parent of this one: the target and
    partition options are the same, declared once."""
    holder = argparse.ArgumentParser(add_help=False)
    return partition_cli.add_parser(holder.add_subparsers())


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    from symseed.seeding import DEFAULT_K, DEFAULT_NOISE, METHODS

    sp = sub.add_parser(
        "seeds", parents=[_partition_parser()], conflict_handler="resolve",
        help="sample start states in every partition (symseed.seeds/1)",
        description="Partition a step function or environment (the options of `symseed "
                    "partition`), or read a saved partitioning with --from, and sample start "
                    "states in every partition: the witness, plus up to K states confirmed by "
                    "a replay of the step. Prints the partition coverage of the seeds.")
    sp.add_argument("--from", dest="from_file", metavar="PARTITIONING.json",
                    help="read the partitioning from this file instead of partitioning; name "
                         "the TARGET or --env ID it is of as well: the seeds are replayed "
                         "through that target's code, which symseed imports only when you name "
                         "it (a different target is refused)")
    sp.add_argument("--k", type=int, default=DEFAULT_K, metavar="N",
                    help="states sampled per partition besides its witness (default %(default)s)")
    sp.add_argument("--method", default="noise", metavar="|".join(METHODS),
                    help="noise (the paper's: Gaussian noise around the witness, rejection) or "
                         "walk (hit-and-run chains inside the partition, no scale) "
                         "(default %(default)s)")
    sp.add_argument("--noise", type=float, default=None, metavar="SCALE",
                    help="noise method: standard deviation as a fraction of each variable's bound "
                         f"width (default {DEFAULT_NOISE})")
    sp.add_argument("--seed", type=non_negative_int("--seed"), default=0,
                    help="seed of the sampling (and of the partition's numeric search); the same "
                         "seed gives the same seeds (default 0)")
    flag(sp, "--include-raising",
         "seed the partitions whose path raises too (by default they get no "
         "seeds: an episode would start where the step raises)")
    sp.add_argument("--horizon", type=int, default=None, metavar="K",
                    help="k-step seeds instead: states whose plan of k <= K actions reaches "
                         "--goal at step k and not before, computed backward from the "
                         "partitions, every plan replayed (K from 1 to 5; --k then counts the "
                         "states sampled per piece besides its witness)")
    flag(sp, "--backward",
         "with --horizon: compute the sets backward over a grid of boxes "
         "(interval contraction of every partition on every cell), K up to "
         "1000; the sets are over-approximate, and a seed is kept only if the "
         "plan a forward search finds from it replays")
    sp.add_argument("--cells", type=int, default=None, metavar="N",
                    help="with --backward: grid cells per state dimension (default 64; at most "
                         "1,000,000 cells in all)")
    sp.add_argument("--per-depth", type=int, default=None, metavar="M",
                    help="with --backward: states drawn in the cells of each depth (default 20)")
    sp.add_argument("--goal", default=None, metavar="success|terminated|reward>X",
                    help="with --horizon: what a plan must reach (default success: "
                         "info['is_success'] where the step gives it, else terminated)")
    sp.add_argument("--json", metavar="FILE",
                    help="write the seeds as JSON, schema symseed.seeds/1 ('-': stdout)")
    sp.add_argument("--timeout", type=seconds("--timeout"), default=None, metavar="SECONDS",
                    help="bound the whole command (partitioning, sampling, replays, k-step "
                         "sets, writing): past it, stop, write nothing, exit 1 (default: no "
                         "limit)")
    return sp


def _load_partitioning(path: str) -> Partitioning:
    from symseed.core.documents import read_json_file
    from symseed.partitioning import Partitioning

    return Partitioning.from_json(read_json_file(path, "--from: "), repr(path))


def _requested(args: argparse.Namespace) -> TargetRef | None:
    """The target the command line names (TARGET or --env ID), or None."""
    from symseed.cli._common import _kwargs
    from symseed.targets import TargetRef

    if args.env and args.target:
        raise UsageError("give either a TARGET or --env ID, not both")
    if args.env:
        attrs = (tuple(n for part in args.state_attr for n in part.split(","))
                 if args.state_attr else None)
        return TargetRef("env", args.env, tuple(_kwargs(args.env_kwarg).items()), attrs)
    if args.env_kwarg or args.state_attr:
        raise UsageError("--env-kwarg and --state-attr go with --env")
    if args.target:
        return TargetRef("function", args.target)
    return None


def _function_key(name: str) -> str:
    """``module:function`` as it is; ``path/to/file.py:function`` with its file made absolute."""
    where, _, fn = name.rpartition(":")
    if where.endswith(".py") or "/" in where or os.sep in where:
        return f"{os.path.realpath(where)}:{fn}"
    return name


def same_target(asked: TargetRef, found: TargetRef) -> bool:
    """Whether the target the user named is the one a partitioning is of: the same kind and
    name (a file path compared as an absolute path), and, for an environment, every
    ``--env-kwarg`` given with the file's value and ``--state-attr`` (if given) the file's."""
    if asked.kind != found.kind:
        return False
    if asked.kind == "function":
        return _function_key(asked.name) == _function_key(found.name)
    if asked.name != found.name:
        return False
    kwargs = dict(found.env_kwargs)
    if any(k not in kwargs or kwargs[k] != v for k, v in asked.env_kwargs):
        return False
    return asked.state_attrs is None or asked.state_attrs == found.state_attrs


def check_requested_target(args: argparse.Namespace, source: Partitioning) -> None:
    """``--from FILE`` replays seeds through the target the file names, which runs its code:
    only a target the user names on the command line is loaded. UsageError when none is named
    or the file's target is another one (before anything is imported)."""
    found = source.target_ref
    asked = _requested(args)
    if found.kind == "text":
        raise UsageError(f"--from {args.from_file!r}: its target {source.target!r} names no "
                         "--env ID or module:function to replay the seeds through")
    if asked is None:
        raise UsageError(f"--from {args.from_file!r} is a partitioning of {found.label}: name "
                         "that target on the command line (TARGET or --env ID) to let symseed "
                         "run its code (seeds are replayed through it); a file alone never "
                         "makes symseed import anything")
    if not same_target(asked, found):
        raise UsageError(f"--from {args.from_file!r} is a partitioning of {found.label}, not of "
                         f"{asked.label} (the target given): give the target it was made from, "
                         "or partition this one")


def _uniform_states(seeds: SeedSet, seed: int) -> list[tuple[float | int, ...]]:
    """As many states as there are seeds, uniform over the partitioning's state bounds (the
    paper's baseline; enumerated values uniformly among their values)."""
    import numpy as np

    rng = np.random.default_rng([seed, 1])
    out = []
    svars = seeds.partitioning.state
    for _ in range(len(seeds)):
        row: list[float | int] = []
        for v in svars:
            if v.values is not None:
                row.append(v.values[int(rng.integers(len(v.values)))])
            elif v.type == "int":
                row.append(int(rng.integers(int(v.bounds.low), int(v.bounds.high) + 1)))
            else:
                row.append(float(rng.uniform(float(v.bounds.low), float(v.bounds.high))))
        out.append(tuple(row))
    return out


def run(args: argparse.Namespace) -> int:
    # --timeout bounds the whole command: past it, TimeLimitReached (exit 1, nothing written)
    started = time.monotonic()
    from symseed.seeding import coverage, make_seeds
    from symseed.seeding.make import check_options

    horizon = _horizon_options(args)
    check_options(args.k, args.method, args.noise)
    if args.seed < 0:
        raise UsageError(f"--seed must be a whole number >= 0, got {args.seed}")
    check_json_path(args.json)
    _check_not_the_input(args)
    deadline = None if args.timeout is None else started + float(args.timeout)
    source, env_id = _source(args, deadline)
    complete = source.complete
    if horizon is not None:
        return _run_horizon(args, source, horizon, env_id, complete, deadline)
    classifier = source.classifier(load_target=True)
    check_deadline(deadline, "loading the target to replay the seeds")
    seeds = make_seeds(source, k=args.k, method=args.method, noise=args.noise, seed=args.seed,
                       replay=classifier, env_id=env_id, include_raising=args.include_raising,
                       deadline=deadline)
    if seeds.env_id is not None:
        from symseed.envs import state_spec

        try:
            state_spec(seeds.env_id)
        except UsageError:
            pass  # an environment without declared bounds: nothing to check against
        else:
            seeds.validate(seeds.env_id)
    cov = coverage(seeds.partitioning, [tuple(s.state.values()) for s in seeds.seeds],
                   classifier=classifier, deadline=deadline,
                   doing="measuring the seeds' coverage")
    uniform = coverage(seeds.partitioning, _uniform_states(seeds, args.seed),
                       classifier=classifier, deadline=deadline,
                       doing="measuring the coverage of as many uniform states")
    if args.json:
        data = seeds.to_json()
        data["sampler"]["coverage"] = cov.to_json()
        data["sampler"]["uniform_coverage"] = uniform.to_json()
        _write_seed_file(args.json, data, deadline)
    if not args.quiet:
        _print_summary(seeds, cov, uniform, args.include_raising,
                       sys.stderr if args.json == "-" else sys.stdout)
    failed = partition_cli.failed_on_raise(args, source)
    if seeds.sampler["replay_mismatches"]:
        print(f"symseed: warning: {seeds.sampler['replay_mismatches']} sampled states satisfied "
              "the path condition but replayed to another path (dropped); please report this",
              file=sys.stderr)
        return EXIT_INCOMPLETE
    return EXIT_OK if complete and not failed else EXIT_INCOMPLETE


def _check_not_the_input(args: argparse.Namespace) -> None:
    """``--json`` naming the ``--from`` file (through a link too) would replace the partitioning
    read with the seeds written: refused, before anything is read."""
    if not args.from_file or args.json in (None, "-"):
        return
    try:
        same = os.path.samefile(args.from_file, args.json)
    except OSError:  # one of them does not exist (yet): not the same file
        return
    if same:
        raise UsageError(f"--json {args.json!r} is the --from file: the partitioning would be "
                         "replaced by the seeds; give another name")


def _source(args: argparse.Namespace, deadline: float | None = None
            ) -> tuple[Partitioning, str | None]:
    """The partitioning to seed from (``--from`` FILE, or the analysis of the target) and the
    environment it names on the command line (None for a file). The analysis stops at
    ``deadline``; a partitioning it cut short is TimeLimitReached (no seeds of it)."""
    if args.from_file:
        if args.state or args.action:
            raise UsageError("--from reads the variables from its file: give no --state or "
                             "--action with it")
        source = _load_partitioning(args.from_file)  # data only: nothing is imported
        if not source.partitions:
            raise UsageError(f"--from: the partitioning in {args.from_file!r} has no partitions: "
                             "nothing to seed from")
        check_requested_target(args, source)  # before anything the file names is imported
        check_deadline(deadline, f"reading --from {args.from_file!r}")
        return source, None
    options = partition_cli.options_of(args)
    if deadline is not None:  # the search ends at the command's deadline, not --timeout after
        left = deadline - time.monotonic()
        check_deadline(deadline, "starting")
        options = dataclasses.replace(options, timeout=left)
    source = partition_cli.analyse(args, options)
    if not source.complete:
        check_deadline(deadline, lambda: f"partitioning ({len(source.partitions)} partitions "
                                         "found)")
    if not source.partitions:
        raise UsageError(f"{source.target} has no partitions within the limits: nothing to "
                         "seed from")
    return source, args.env


def _print_summary(seeds: SeedSet, cov: Coverage, uniform: Coverage, include_raising: bool,
                   out: TextIO) -> None:
    """The seeds made, the partitions their states hit (and as many uniform states'), and the
    raising partitions."""
    sm = seeds.sampler
    n_parts = len(seeds.partitioning.partitions)
    seeded = len(seeds.partition_ids)
    of = f"{seeded} of {n_parts}" if seeded != n_parts else f"{n_parts}"
    origins = {o: sum(s.origin == o for s in seeds.seeds) for o in ("witness", "noise", "walk")}
    made = ", ".join(f"{n} {o}" for o, n in origins.items() if n)
    print(f"{len(seeds)} seeds for {of} partitions ({made}); {sm['zero_measure']} "
          f"zero-measure and {sm['delta_sat']} delta-sat partitions keep their witness; "
          f"{sm['accepted']} sampled states replayed, {sm['replay_mismatches']} mismatches",
          file=out)
    print(f"{cov.line()} (the seeds' states, every action); as many uniform states: "
          f"{uniform.hit}/{uniform.total}, zero-measure {uniform.zero_measure_hit}/"
          f"{uniform.zero_measure_total}", file=out)
    for line in raising_report(seeds.partitioning, include_raising):
        print(line, file=out)


def _horizon_options(args: argparse.Namespace) -> tuple[int, Goal] | None:
    """``--horizon K`` and ``--goal``, checked before anything is analysed (None: no
    horizon)."""
    from symseed.seeding.goals import check_backward_horizon
    from symseed.seeding.horizon import check_horizon, parse_goal

    if args.horizon is None:
        for given, option in ((args.goal is not None, "--goal"), (args.backward, "--backward")):
            if given:
                raise UsageError(f"{option} goes with --horizon K (k-step seeds)")
    if not args.backward:
        for value, option in ((args.cells, "--cells"), (args.per_depth, "--per-depth")):
            if value is not None:
                raise UsageError(f"{option} goes with --horizon K --backward")
    if args.horizon is None:
        return None
    if args.method != "noise":
        raise UsageError("--horizon samples around each piece's witness by noise: drop "
                         f"--method {args.method}")
    if args.backward:
        _check_backward_options(args)
    k = check_backward_horizon(args.horizon) if args.backward else check_horizon(args.horizon)
    return k, parse_goal(args.goal if args.goal is not None else "success")


def _check_backward_options(args: argparse.Namespace) -> None:
    from symseed.seeding.backward import DEFAULT_CELLS, DEFAULT_PER_DEPTH, MAX_CELLS

    if args.noise is not None:
        raise UsageError("--backward draws states uniformly in the cells of each depth: drop "
                         "--noise")
    if args.cells is None:
        args.cells = DEFAULT_CELLS
    if args.per_depth is None:
        args.per_depth = DEFAULT_PER_DEPTH
    if not 1 <= args.cells <= MAX_CELLS:
        raise UsageError(f"--cells must be a whole number from 1 to {MAX_CELLS:,}, got "
                         f"{args.cells}")
    if args.per_depth < 0:
        raise UsageError(f"--per-depth must be a whole number >= 0, got {args.per_depth}")


def _run_horizon(args: argparse.Namespace, source: Partitioning, horizon: tuple[int, Goal],
                 env_id: str | None, complete: bool, deadline: float | None = None) -> int:
    from symseed.seeding.horizon import make_horizon_seeds

    k, goal = horizon
    if args.backward:
        return _run_backward(args, source, k, goal, env_id, deadline)
    check_deadline(deadline, "starting the k-step sets")
    seeds = make_horizon_seeds(source, k, goal, per_piece=args.k, noise=args.noise,
                               seed=args.seed, env_id=env_id, deadline=deadline)
    report = seeds.sampler["horizon"]
    if report["timed_out"]:
        raise TimeLimitReached(f"computing the k-step sets (depth {len(report['levels'])} of "
                               f"{report['horizon']}, {len(seeds)} seeds found)")
    if args.json:
        _write_seed_file(args.json, seeds.to_json(), deadline)
    out = sys.stderr if args.json == "-" else sys.stdout
    if not args.quiet:
        for line in horizon_lines(report):
            print(line, file=out)
    if not report["complete"]:
        why = []
        if not complete:
            why.append("the partitioning is incomplete")
        if report["unknown"]:
            why.append(f"{len(report['unknown'])} pieces unknown (listed in the JSON)")
        if report["leaves_bounds"]:
            why.append(f"partitions {report['leaves_bounds']} may step out of the bounds")
        print(f"symseed: incomplete k-step sets: {'; '.join(why)}", file=sys.stderr)
        return EXIT_INCOMPLETE
    return EXIT_OK if complete else EXIT_INCOMPLETE


def _write_seed_file(path: str, data: dict[str, Any], deadline: float | None) -> None:
    """Write a seed document to ``path`` (``-``: stdout), once it loads back as a seed file,
    unless ``deadline`` has passed (TimeLimitReached: nothing written)."""
    from symseed.seeding.seedset import SeedSet

    check_deadline(deadline, "checking the seed file before writing it")
    SeedSet.from_json(data)
    check_deadline(deadline, "about to write the seed file")
    _write_json(path, data)


def _run_backward(args: argparse.Namespace, source: Partitioning, k: int, goal: Any,
                  env_id: str | None, deadline: float | None) -> int:
    """``--horizon K --backward``: never complete (the sets are over-approximate), so exit 1
    always after writing; stderr says why in one line."""
    from symseed.seeding.backward import make_backward_seeds

    check_deadline(deadline, "starting the backward k-step sets")
    seeds = make_backward_seeds(source, k, goal, cells=args.cells, per_depth=args.per_depth,
                                seed=args.seed, env_id=env_id, deadline=deadline)
    report = seeds.sampler["horizon"]
    if report["timed_out"]:
        b = report["backward"]
        raise TimeLimitReached(f"computing the backward k-step sets ({b['contractions']:,} "
                               f"contractions, {b['samples']:,} states drawn, {len(seeds)} "
                               "seeds found)")
    if args.json:
        _write_seed_file(args.json, seeds.to_json(), deadline)
    if not args.quiet:
        for line in backward_lines(report):
            print(line, file=sys.stderr if args.json == "-" else sys.stdout)
    why = ["the labelled sets are over-approximate (every kept seed's plan replayed)"]
    if not source.complete:
        why.append("the partitioning is incomplete")
    print(f"symseed: incomplete k-step sets: {'; '.join(why)}", file=sys.stderr)
    return EXIT_INCOMPLETE


def backward_lines(report: dict[str, Any]) -> list[str]:
    """The grid, the cells per label, the draws and the seeds per plan length."""
    b = report["backward"]
    labels = b["cells_by_label"]
    deepest = max((int(d) for d in labels), default=0)
    shape = "x".join(map(str, b["cells_per_dimension"]))
    seeds = sum(level["seeds"] for level in report["levels"])
    lengths = [level["k"] for level in report["levels"]]
    span = f"k = {min(lengths)}..{max(lengths)}, {len(lengths)} depths" if lengths else "none"
    return [f"backward k-step seeds to {report['goal']}, horizon {report['horizon']}: grid "
            f"{shape} ({b['grid_cells']:,} cells, {b['contractions']:,} contractions, "
            f"{b['edges']:,} edges); {sum(labels.values()):,} cells labelled 1..{deepest}, "
            f"{b['unlabelled_cells']:,} not within the horizon",
            f"{b['samples']:,} states drawn ({b['per_depth']} per label): {seeds:,} seeds whose "
            f"plan replays ({span}); {b.get('no_plan', 0):,} without a plan found, "
            f"{b.get('replay_failures', 0):,} whose plan did not replay (dropped)"]


def horizon_lines(report: dict[str, Any]) -> list[str]:
    """One line per depth: pieces feasible, unknown, refuted, seeds."""
    lines = [f"k-step seeds to {report['goal']}, k = 1..{report['horizon']}:"]
    for level in report["levels"]:
        lines.append(f"  k={level['k']}: {level['seeds']} seeds in {level['feasible']} pieces; "
                     f"{level['unknown']} unknown, {level['refuted']} refuted")
    lines.append(f"{report['queries']} composed conditions decided ({report['pruned']} more "
                 f"refuted by their first two steps), {report['replays']} plans replayed, "
                 f"{report['sample_replay_failures']} sampled states whose plan did not replay "
                 "(dropped)")
    return lines


def raising_report(partitioning: Partitioning, included: bool) -> list[str]:
    """What became of the partitions whose path raises: excluded from the seeds (how many, and
    where the step raises) or seeded as asked."""
    raising = partitioning.raising
    if not raising:
        return []
    n = len(raising)
    what = "partition raises" if n == 1 else "partitions raise"
    if included:
        head = f"{n} {what}, seeded as asked (--include-raising):"
    else:
        head = (f"{n} {what} and got no seeds (an episode would start where the step raises; "
                "--include-raising seeds them):")
    return [head, *(f"  {line}" for line in partition_cli.raise_lines(raising))]
