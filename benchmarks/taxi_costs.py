"""Where Taxi's enumeration time goes, per input, in CPU time (issue 18, part 2: Taxi at ~13x
plain, the target 10x): the pieces of ``symseed.partition_env("Taxi-v4", state_attr="s",
mode="enumerate")`` timed one by one in one process, each the best of ``-n`` rounds.

    .venv/bin/python benchmarks/taxi_costs.py [-n 7] [--out benchmarks/results-taxi-costs.md]

plain: ``u.s = s; u.step(a)`` on one unwrapped environment (the benchmark's plain); copy: one
fresh copy of the environment (``FreshCopies.copy``, one per concolic run and one per replay);
replay: a witness's plain replay as the explorer runs it (draw source, fresh copy, state
written, step), inside the patched modules and outside them; reused env: the step and its draw
on one environment reused (no copy), outside the patches (the floor of a cheaper replay);
concolic pass: one concolic run per input (patched once); enumerate: the whole analysis, with
and without replays. Ratios are against plain in the same run.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym

import symseed
from symseed.engine.concolic import ConcolicRunner, RunCount
from symseed.engine.deadline import Interrupter
from symseed.engine.libimpl import patched, randomlib
from symseed.engine.spec import Options
from symseed.envs.attributes import FreshCopies
from symseed.targets import env_target


def best(fn: Callable[[], Any], rounds: int) -> float:
    got = []
    for _ in range(rounds):
        c0 = time.process_time()
        fn()
        got.append(time.process_time() - c0)
    return min(got)


def _fresh_copies(call: Callable[..., Any], depth: int = 0) -> FreshCopies:
    for cell in getattr(call, "__closure__", None) or ():
        v = cell.cell_contents
        if isinstance(v, FreshCopies):
            return v
        if callable(v) and depth < 4:
            try:
                return _fresh_copies(v, depth + 1)
            except LookupError:
                pass
    raise LookupError("no FreshCopies in the target's call")


def measure(rounds: int) -> list[tuple[str, float]]:
    target = env_target("Taxi-v4", env_kwargs={}, state_attrs=["s"])
    inputs = [(s, a) for s in range(500) for a in range(6)]
    u: Any = gym.make("Taxi-v4").unwrapped
    u.reset(seed=0)
    fresh = _fresh_copies(target.call)
    registry: dict[str, Any] = {}
    reused: Any = fresh.copy()

    def plain() -> None:
        for s, a in inputs:
            u.s = s
            u.step(a)

    def copies() -> None:
        for _ in inputs:
            fresh.copy()

    def replays() -> None:
        for s, a in inputs:
            prev = randomlib.activate(randomlib.DrawSource({}, False, registry))
            try:
                target.call([s, a])
            finally:
                randomlib.activate(prev)

    def reused_env() -> None:
        for s, a in inputs:
            prev = randomlib.activate(randomlib.DrawSource({}, False, registry))
            try:
                reused.s = s
                reused.step(a)
            finally:
                randomlib.activate(prev)

    def concolic_pass() -> None:
        runners: dict[int, ConcolicRunner] = {}
        for s, a in inputs:
            r = runners.get(a)
            if r is None:
                r = runners[a] = ConcolicRunner(target.call, target.state, target.action,
                                                {"a": a}, Options(), RunCount(), Interrupter(None))
            r.run({"s": s, "a": a})

    def enumerate_(validate: bool) -> Callable[[], Any]:
        return lambda: symseed.partition_env("Taxi-v4", state_attr="s", mode="enumerate",
                                             validate=validate)

    rows = [("plain step", best(plain, rounds)),
            ("fresh copy", best(copies, rounds)),
            ("replay, unpatched", best(replays, rounds)),
            ("step + draw on a reused env, unpatched", best(reused_env, rounds))]
    with patched(target.module_globals):
        rows += [("replay, patched (as the explorer runs it)", best(replays, rounds)),
                 ("concolic pass", best(concolic_pass, rounds))]
    rows += [("enumerate, no replays", best(enumerate_(False), max(2, rounds // 2))),
             ("enumerate", best(enumerate_(True), max(2, rounds // 2)))]
    return rows


def markdown(rows: list[tuple[str, float]], rounds: int) -> str:
    plain = rows[0][1]
    n = 3000
    lines = [f"## Taxi's enumeration, piece by piece (CPU, best of {rounds} rounds; "
             f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())})", "",
             "| piece | 3,000 inputs | µs / input | / plain |", "|---|---:|---:|---:|"]
    for what, s in rows:
        lines.append(f"| {what} | {s * 1e3:.0f} ms | {s / n * 1e6:.1f} | {s / plain:.2f}× |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-n", type=int, default=7)
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    text = markdown(measure(args.n), args.n)
    print(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(__doc__.split("\n\n")[1].strip().join(("<!-- ", " -->\n\n")) + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
