"""Named sweeps shipped with symseed (YAML files beside this module) and their expected cost.

* ``paper-quick``: every (env, algo) pair of :data:`symseed.agents.PAPER_PAIRS` at 0%, two
  mixtures and 100%, 5 runs each, with budgets small enough for about 40 minutes on 2 cores
  (see the comments in ``paper-quick.yaml`` for each budget and why).
* ``demo``: ``./run demo``: fresh-seed replications of the paper-budget cases where seeding
  helps (CAT-RL on Office World 3 from its own start, 0% vs 40%; Q-learning on Braking Car, 0%
  vs 90%, both bases; 10 runs each), a few minutes.
* ``paper-budget``: the evidence that decides: the paper's budgets for the tabular pairs, the
  package budgets for the deep pairs on the JAX learners, both bases (uniform, standard), 10
  runs; its records are committed in ``docs/results/paper-budget/records``.
* ``paper-full``: the paper's budgets (100K episodes for CAT-RL on Safari Car, 5K on Office
  World), all 11 ratios, 10 runs: meant for a cluster through ``--backend ray``.

The expected cost of a sweep (:func:`estimate_cost`) uses, per (env, algo, impl), the env steps
per second and steps per episode measured in the paper-budget sweep where it has run such runs,
else in the paper-quick sweep (:func:`throughput`), else the median paper-budget rate of its
algorithm and impl on other environments (:func:`algo_rate`), falling back to a rate per
algorithm (:data:`STEPS_PER_SECOND`, :data:`JAX_STEPS_PER_SECOND`); measured, not guaranteed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache, lru_cache
from importlib import resources

import yaml

from symseed.errors import UsageError
from symseed.experiments.config import RunSpec, SweepConfig, expand

PRESETS: tuple[str, ...] = ("paper-quick", "paper-budget", "paper-full", "demo")

#: fallback env steps per second per algorithm (one torch thread, idle 2-core machine; BRIEF)
STEPS_PER_SECOND: dict[str, float] = {
    "q-learning": 100000.0, "cat-rl": 20000.0, "dqn": 1400.0, "ppo": 1600.0, "a2c": 1200.0,
    "sac": 75.0, "td3": 65.0,
}
#: env steps per second of a cell's ``impl: jax`` batch (all its runs together, one program,
#: compile included), per algorithm, from benchmarks/results-jax.md (busy 2-core machine):
#: PPO 16 x 200K on CartPole; DQN 16 x 5K, SAC and TD3 4 x 1K on Pendulum (short budgets,
#: compile-dominated: lower bounds); A2C not measured (PPO's rate: it does less per step).
#: A run's expected seconds are its steps over this rate (its share of the batch).
JAX_STEPS_PER_SECOND: dict[str, float] = {
    "ppo": 7600.0, "a2c": 7600.0, "dqn": 1300.0, "sac": 38.0, "td3": 30.0,
}
_DEFAULT_EPISODE_STEPS = 200.0


@lru_cache(maxsize=1)
def throughput() -> dict[str, dict[str, float]]:
    """Measured per ``env|algo|impl``: env steps per second of a run (training and evaluation;
    a JAX run's share of its cell's program) and training steps per episode, each from the
    sweep its ``measured_on`` names (``throughput.json`` beside this module, merged by
    ``benchmarks/experiments.py --throughput``)."""
    f = resources.files(__package__).joinpath("throughput.json")
    if not f.is_file():
        return {}
    return dict(json.loads(f.read_text()).get("pairs", {}))


def preset(name: str) -> SweepConfig:
    """The sweep of a named preset."""
    if name not in PRESETS:
        raise UsageError(f"`preset`: unknown preset {name!r}; known: {', '.join(PRESETS)}",
                         param="preset")
    text = resources.files(__package__).joinpath(f"{name}.yaml").read_text()
    return SweepConfig.from_dict(yaml.safe_load(text), f"preset {name!r}")


def expected_seconds(spec: RunSpec) -> float:
    """Expected seconds of one run on one busy core (also used to start the longest runs first):
    its budget in env steps (episodes x the measured steps per episode) over the measured
    steps per second of its (env, algo), else the algorithm's fallback rate."""
    from symseed.agents.config import default_impl

    cfg = dict(spec.config)
    impl = cfg.get("impl") or default_impl(spec.algo)
    m = throughput().get(f"{spec.env_id}|{spec.algo}|{impl}", {})
    if cfg.get("budget_steps"):
        steps = float(cfg["budget_steps"])
    else:
        steps = float(cfg.get("episodes") or 0) * m.get("episode_steps", _DEFAULT_EPISODE_STEPS)
    fallback = JAX_STEPS_PER_SECOND if impl == "jax" else STEPS_PER_SECOND
    rate = (m.get("steps_per_second") or algo_rate(spec.algo, impl)
            or fallback.get(spec.algo, 1000.0))
    return steps / rate


@cache
def algo_rate(algo: str, impl: str) -> float | None:
    """The median env steps per second measured on the paper-budget sweep for ``algo`` and
    ``impl`` over the environments it has run them on (None if none): the rate of a pair
    that has not run yet, closer than a constant (a JAX run's rate depends on its algorithm
    and networks far more than on its environment)."""
    rates = sorted(v["steps_per_second"] for k, v in throughput().items()
                   if k.split("|")[1:] == [algo, impl] and str(v.get("measured_on")) == "paper-budget"
                   and v.get("steps_per_second"))
    return rates[len(rates) // 2] if rates else None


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
                f"{self.wall_seconds / 3600:.2f} h wall on {self.workers} workers (estimate: "
                "each run's budget over the env steps/s measured for its (env, algo, impl) in "
                "the paper-budget sweep, else paper-quick, on a busy 2-core machine; learned "
                "policies change episode lengths, so take it as an order of magnitude)")


def estimate_cost(sweep: SweepConfig, workers: int, specs: list[RunSpec] | None = None) -> Cost:
    specs = expand(sweep) if specs is None else specs
    return Cost(len(specs), sum(expected_seconds(s) for s in specs), workers)
