"""``symseed train``: one training run, its metrics written to ``--out``.

The run is given by flags (``--env``, ``--algo``, ``--p-seed``, a budget, ``--seed``, ...) or
by ``--config FILE``: a RunConfig as YAML or JSON (a run's ``config.yaml``, a record's
``config``, or the ``config`` column of a results table), which re-runs that run exactly.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import TYPE_CHECKING, Any

from symseed.cli._common import EXIT_OK, _kwargs, flag, seconds
from symseed.errors import UsageError, check_deadline

if TYPE_CHECKING:
    from symseed.agents.config import RunConfig
    from symseed.cli._common import Subparsers


#: ``symseed train --help``'s description (argparse rewraps it)
_DESCRIPTION = """\
Train one learner on an environment, starting episodes from SymSeed seeds with probability
--p-seed (else from --base: uniformly over the state bounds, or the environment's own
reset), and write run.json (metrics, schema symseed.run/1) and config.yaml to --out.
--config FILE re-runs a run from its configuration instead of the flags."""


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    from symseed.agents.config import ALGOS
    from symseed.seeding.distribution import BASES
    from symseed.seeding.strategies import STRATEGIES

    pp = sub.add_parser("train", help="train one learner with seeded initial states and write its metrics",
                        description=_DESCRIPTION)
    pp.add_argument("--config", metavar="FILE",
                    help="a run's configuration, YAML or JSON (e.g. a run's config.yaml, or the "
                         "config column of results.parquet); replaces --env, --algo, --p-seed, "
                         "the budget, --seed and the other run flags")
    pp.add_argument("--env", metavar="ID",
                    help="environment id, e.g. symseed/SafariCar-v0 or CartPole-v1")
    pp.add_argument("--algo", metavar="NAME",
                    help=f"one of {', '.join(ALGOS)} (a2c is SB3's synchronous A3C)")
    pp.add_argument("--p-seed", type=float, metavar="X",
                    help="probability of starting from a seed; 0 = the base alone")
    pp.add_argument("--base", choices=BASES, default=None,
                    help="where the other episodes start: uniform over the state bounds (the "
                         "paper's baseline; default) or standard (the environment's own reset)")
    pp.add_argument("--strategy", choices=STRATEGIES, default=None,
                    help="how the seeded episodes draw their starts: symseed (the paper's fixed "
                         "seeds; default), fresh (a new state inside the partition), k-step (a "
                         "reverse curriculum over a --horizon seed file given with --seeds), "
                         "learning-progress (partitions by learning progress) and combinations; "
                         "the numpy and sb3 learners, not jax (docs/strategies.md)")
    pp.add_argument("--strategy-option", metavar="KEY=VALUE", action="append", default=[],
                    help="a strategy option (repeatable), e.g. expand_at=0.8")
    pp.add_argument("--impl", choices=("numpy", "sb3", "jax"), default=None,
                    help="the learner's implementation: numpy (tabular), sb3 (the deep "
                         "algorithms' default) or jax (batched JAX learners)")
    budget = pp.add_mutually_exclusive_group()
    budget.add_argument("--budget", type=int, metavar="STEPS", help="budget in environment steps")
    budget.add_argument("--episodes", type=int, metavar="N", help="budget in episodes")
    pp.add_argument("--seed", type=int, metavar="S", help="the run seed")
    pp.add_argument("--seeds", metavar="FILE", help="a symseed.seeds/1 file (default: computed "
                    "with symseed.seeding.seeds_for_env and cached)")
    pp.add_argument("--out", metavar="DIR", help="output folder (default: runs/ENV_ALGO_pX_sS)")
    pp.add_argument("--eval-every", type=int, metavar="N",
                    help="evaluate every N episodes (default from the algorithm's config)")
    pp.add_argument("--eval-unit", choices=("episodes", "steps"), help="unit of --eval-every")
    pp.add_argument("--eval-episodes", type=int, metavar="N",
                    help="episodes of the standard evaluation (default 10)")
    pp.add_argument("--hyper", metavar="KEY=VALUE", action="append", default=[],
                    help="override a hyperparameter (repeatable), e.g. alpha=0.2")
    pp.add_argument("--env-kwarg", metavar="KEY=VALUE", action="append", default=[],
                    help="keyword argument for gymnasium.make (repeatable), e.g. slip=0")
    pp.add_argument("--k", type=int, metavar="N", help="seeds per partition (default 20)")
    pp.add_argument("--cache-dir", metavar="DIR", help="seed cache (default $SYMSEED_CACHE or "
                    "~/.cache/symseed)")
    flag(pp, "--no-progress", "no progress bar")
    pp.add_argument("--timeout", type=seconds("--timeout"), default=None, metavar="SECONDS",
                    help="bound the whole command (seed set, training, evaluations): past it, "
                         "stop, write nothing, exit 1 (default: no limit)")
    return pp


#: the flags a --config file replaces
_RUN_FLAGS = ("env", "algo", "p_seed", "base", "impl", "budget", "episodes", "seed", "seeds",
              "eval_every", "eval_unit", "eval_episodes", "k", "strategy")


def _default_out(config: RunConfig) -> str:
    name = config.env_id.replace("/", "-")
    from symseed.agents.config import default_impl

    base = "" if config.base == "uniform" else f"_{config.base}"
    if config.strategy != "symseed":
        from symseed.seeding.strategies import strategy_label

        base += f"_{strategy_label(config.strategy, config.strategy_options)}"
    impl = "" if config.impl == default_impl(config.algo) else f"_{config.impl}"
    return os.path.join("runs", f"{name}_{config.algo}{impl}{base}_p{config.p_seed:g}_"
                        f"s{config.seed}")


def config_from_file(path: str) -> RunConfig:
    """A RunConfig from a YAML or JSON file (JSON is YAML), validated."""
    from symseed.agents.config import RunConfig
    from symseed.io import from_working_directory, load_yaml, read_text, unreadable_reason

    try:
        text = read_text(path)
    except FileNotFoundError:
        raise UsageError(f"--config: no such file {path!r}") from None
    except OSError as e:
        raise UsageError(f"--config {path!r}: cannot read it ({e.strerror})") from None
    except ValueError as e:
        raise UsageError(f"--config {path!r}: cannot read it ({e})") from None
    try:
        data = load_yaml(text)
    except ValueError as e:  # not YAML, a key given twice, an alias bomb (one line)
        raise UsageError(f"--config {path!r}: not valid YAML or JSON ({e})") from None
    seeds = data.get("seeds_file") if isinstance(data, dict) else None
    if isinstance(seeds, str) and seeds and unreadable_reason(seeds):
        raise UsageError(f"--config {path!r}: seeds_file {seeds!r}: {unreadable_reason(seeds)}"
                         f"{from_working_directory(seeds)}")
    try:
        return RunConfig.from_dict(data)
    except UsageError as e:
        raise UsageError(f"--config {path!r}: {e}") from None
    except TypeError as e:
        raise UsageError(f"--config {path!r}: a field has the wrong type ({e})") from None


def config_from_args(args: argparse.Namespace) -> RunConfig:
    from symseed.agents.config import default_config

    if args.config is not None:
        given = [f for f in _RUN_FLAGS if getattr(args, f) is not None] + \
            [f for f in ("hyper", "env_kwarg", "strategy_option") if getattr(args, f)]
        if given:
            flag = "--" + given[0].replace("_", "-")
            raise UsageError(f"--config fixes the whole run; drop {flag} (or edit the file)")
        return config_from_file(args.config)
    missing = [flag for flag, v in (("--env", args.env), ("--algo", args.algo),
                                    ("--p-seed", args.p_seed), ("--seed", args.seed))
               if v is None]
    if args.budget is None and args.episodes is None:
        missing.append("--budget or --episodes")
    if missing:
        raise UsageError(f"symseed train needs {', '.join(missing)} (or --config FILE)")
    overrides: dict[str, Any] = {"p_seed": args.p_seed, "seed": args.seed}
    for flag in ("base", "impl", "strategy"):
        if getattr(args, flag) is not None:
            overrides[flag] = getattr(args, flag)
    if args.budget is not None:
        overrides["budget_steps"] = args.budget
    else:
        overrides["episodes"] = args.episodes
    for flag in ("eval_every", "eval_unit", "eval_episodes", "k"):
        if getattr(args, flag) is not None:
            overrides[flag] = getattr(args, flag)
    if args.seeds is not None:
        from symseed.io import unreadable_reason

        problem = unreadable_reason(args.seeds)
        if problem == "no such file":
            raise UsageError(f"--seeds: no such file {args.seeds!r}")
        if problem:
            raise UsageError(f"--seeds {args.seeds!r}: {problem}")
        overrides["seeds_file"] = args.seeds
    if args.hyper:
        overrides["hyperparams"] = _kwargs(args.hyper, "--hyper")
    if args.env_kwarg:
        overrides["env_kwargs"] = _kwargs(args.env_kwarg)
    if args.strategy_option:
        overrides["strategy_options"] = _kwargs(args.strategy_option, "--strategy-option")
    return default_config(args.env, args.algo, **overrides)


def run(args: argparse.Namespace) -> int:
    started = time.monotonic()  # --timeout bounds the whole command
    from symseed.agents.result import RunResult
    from symseed.agents.run import (
        check_config,
        check_hyperparams_of,
        run as run_config,
    )

    config = config_from_args(args)
    try:
        check_config(config)  # every input problem surfaces here, before anything is written
        check_hyperparams_of(config)
    except UsageError as e:
        if args.config is None:
            raise  # printed with the flags of the fields it names
        raise UsageError(f"--config {args.config!r}: {e}") from None  # the file's fields
    out = args.out or _default_out(config)
    RunResult.check_destination(out, config)
    deadline = None if args.timeout is None else started + args.timeout
    # past the deadline: TimeLimitReached, one line and exit 1 (symseed.cli.main)
    result = run_config(config, progress=not args.no_progress, cache_dir=args.cache_dir,
                        deadline=deadline)
    check_deadline(deadline, "about to write the run")
    result.save(out)
    s = result.summary

    def fmt(x: float | None) -> str:
        return "n/a" if x is None else f"{x:.3g}"

    from symseed.seeding.strategies import strategy_label

    label = strategy_label(config.strategy, config.strategy_options)
    strategy = "" if config.strategy == "symseed" else f", strategy {label}"
    print(f"{config.algo} on {config.env_id}, p_seed={config.p_seed:g} (base {config.base}"
          f"{strategy}): "
          f"{s['episodes']} episodes, "
          f"{s['env_steps']} steps in {s['wall_seconds']:.1f} s; training success "
          f"{fmt(s['train_success_rate'])}; final evaluation: standard success "
          f"{fmt(s['final_standard_success'])} (mean reward {fmt(s['final_standard_mean_reward'])}), "
          f"paper10 success {fmt(s['final_paper10_success'])}; wrote {out}/run.json")
    sys.stdout.flush()
    return EXIT_OK
