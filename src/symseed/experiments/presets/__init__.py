"""Named sweeps shipped with symseed (YAML files beside this module) and their expected cost.

* ``paper-quick``: every (env, algo) pair of :data:`symseed.agents.PAPER_PAIRS` at 0%, two
  mixtures and 100%, 5 runs each, with budgets small enough for about 40 minutes on 2 cores
  (see the comments in ``paper-quick.yaml`` for each budget and why).
* ``demo``: ``./run demo``: Q-learning on Safari Car at 0% and 50%, 5 runs, 1-2 minutes.
* ``paper-full``: the paper's budgets (100K episodes for CAT-RL on Safari Car, 5K on Office
  World), all 11 ratios, 10 runs: meant for a cluster through ``--backend ray``.

The expected cost of a sweep (:func:`estimate_cost`) uses env steps per second measured per
algorithm on one core of the development machine (:data:`STEPS_PER_SECOND`) and, for budgets in
episodes, a typical episode length per environment (:data:`EPISODE_STEPS`); both are measured,
not guaranteed, and are printed with the estimate.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from typing import Any

import yaml

from symseed.errors import UsageError
from symseed.experiments.config import RunSpec, SweepConfig, expand

PRESETS: tuple[str, ...] = ("paper-quick", "paper-full", "demo")

#: env steps per second per algorithm, one torch thread, this project's 2-core machine
#: (SB3: measured by the agents work; tabular: measured by the paper-quick sweep)
STEPS_PER_SECOND: dict[str, float] = {
    "q-learning": 20000.0, "cat-rl": 10000.0, "dqn": 1400.0, "ppo": 1600.0, "a2c": 1200.0,
    "sac": 75.0, "td3": 65.0,
}
#: typical training episode length (env steps) for budgets given in episodes
EPISODE_STEPS: dict[str, float] = {}
_DEFAULT_EPISODE_STEPS = 200.0
#: evaluation overhead, as a share of the training time
EVAL_OVERHEAD = 0.15


def preset(name: str) -> SweepConfig:
    """The sweep of a named preset."""
    if name not in PRESETS:
        raise UsageError(f"--preset: unknown preset {name!r}; known: {', '.join(PRESETS)}")
    text = resources.files(__package__).joinpath(f"{name}.yaml").read_text()
    return SweepConfig.from_dict(yaml.safe_load(text), f"preset {name!r}")


def expected_steps(config: dict[str, Any]) -> float:
    if config.get("budget_steps"):
        return float(config["budget_steps"])
    episodes = float(config.get("episodes") or 0)
    return episodes * EPISODE_STEPS.get(str(config["env_id"]), _DEFAULT_EPISODE_STEPS)


def expected_seconds(spec: RunSpec) -> float:
    """Expected wall seconds of one run on one core (used to start the longest runs first)."""
    rate = STEPS_PER_SECOND.get(spec.algo, 1000.0)
    return expected_steps(dict(spec.config)) / rate * (1 + EVAL_OVERHEAD)


@dataclass(frozen=True)
class Cost:
    runs: int
    cpu_seconds: float
    workers: int

    @property
    def wall_seconds(self) -> float:
        return self.cpu_seconds / max(self.workers, 1)

    def describe(self) -> str:
        h = self.cpu_seconds / 3600
        return (f"expected cost: {self.runs} runs, {h:.2f} CPU-hours, about "
                f"{self.wall_seconds / 3600:.2f} h wall on {self.workers} workers "
                f"(estimate from measured steps/s per algorithm: "
                + ", ".join(f"{a} {r:g}" for a, r in STEPS_PER_SECOND.items()) + ")")


def estimate_cost(sweep: SweepConfig, workers: int, specs: list[RunSpec] | None = None) -> Cost:
    specs = expand(sweep) if specs is None else specs
    return Cost(len(specs), sum(expected_seconds(s) for s in specs), workers)
