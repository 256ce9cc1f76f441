"""Sweep configurations: a grid of environments x algorithms x mixing ratios x runs, from YAML.

A sweep file (every field documented in ``docs/experiments.md``)::

    name: my-sweep            # names the results; required
    description: free text    # optional
    runs: 5                   # runs per (env, algo, p_seed) cell; run i has seed `seed + i`
    seed: 0                   # base seed (default 0)
    p_seeds: [0.0, 0.5, 1.0]  # mixing ratios in [0, 1]; 0 = the base alone, 1 = seeds only
    bases: [uniform, standard]  # where non-seed episodes start (default [uniform]): uniform
                              # over the state bounds, or the environment's own reset()
    defaults:                 # RunConfig fields applied to every run (symseed.agents.RunConfig)
      eval_every: 100
    grid:                     # one entry per group of cells
      - envs: [symseed/SafariCar-v0]
        algos: [q-learning, cat-rl]
        episodes: 2000        # any RunConfig field, overriding `defaults`
      - envs: [Pendulum-v1]
        algos: [sac]
        budget_steps: 3000
        runs: 3               # an entry may override runs, p_seeds, bases and seed
        p_seeds: [0.0, 1.0]

Everything is checked when the file is loaded, before any run starts: an unknown key, an unknown
environment or algorithm, a ratio outside [0, 1], zero runs, or a RunConfig field the agents
package refuses each raise :class:`~symseed.errors.UsageError` naming the key and where it is.
Each run's full configuration is the agents' own ``RunConfig`` (``default_config(env, algo,
**fields)``), stored as plain data; a run is a pure function of it.
"""

from __future__ import annotations

import copy
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from symseed.errors import SymseedError, UsageError
from symseed.io import from_working_directory, load_yaml, read_text, unreadable_reason

#: fields of a run's configuration that the sweep itself sets
SWEEP_SET_FIELDS = ("env_id", "algo", "p_seed", "seed", "base")
_TOP_KEYS = ("name", "description", "runs", "seed", "p_seeds", "bases", "defaults", "grid")
_ENTRY_KEYS = ("envs", "algos", "runs", "seed", "p_seeds", "bases")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


class SweepConfigError(UsageError):
    """A sweep configuration is malformed (the message names the key)."""


@dataclass(frozen=True)
class GridEntry:
    """A group of cells: every env x every algo of the entry, with shared run settings."""

    envs: tuple[str, ...]
    algos: tuple[str, ...]
    #: RunConfig fields of this entry (merged over the sweep's ``defaults``)
    settings: Mapping[str, Any] = field(default_factory=dict)
    runs: int | None = None
    seed: int | None = None
    p_seeds: tuple[float, ...] | None = None
    bases: tuple[str, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"envs": list(self.envs), "algos": list(self.algos)}
        for k in ("runs", "seed"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        if self.p_seeds is not None:
            d["p_seeds"] = list(self.p_seeds)
        if self.bases is not None:
            d["bases"] = list(self.bases)
        d.update(_plain(self.settings))
        return d


@dataclass(frozen=True)
class SweepConfig:
    """A whole sweep (see the module docstring for the file format)."""

    name: str
    grid: tuple[GridEntry, ...]
    p_seeds: tuple[float, ...] = (0.0, 1.0)
    bases: tuple[str, ...] = ("uniform",)
    runs: int = 5
    seed: int = 0
    defaults: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "description": self.description,
            "runs": self.runs,
            "seed": self.seed,
            "p_seeds": list(self.p_seeds),
            "bases": list(self.bases),
            "defaults": _plain(self.defaults),
            "grid": [e.to_dict() for e in self.grid],
        }

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    @classmethod
    def from_dict(cls, d: object, where: str = "sweep config") -> SweepConfig:
        return _parse(d, where)

    @classmethod
    def load(cls, path: str | Path) -> SweepConfig:
        p = Path(path)
        problem = unreadable_reason(p)
        if problem:
            raise SweepConfigError(f"sweep config {str(p)!r}: {problem}")
        try:
            data = load_yaml(read_text(p))
        except OSError as e:
            raise SweepConfigError(f"sweep config {str(p)!r}: cannot be read ({e.strerror})"
                                   ) from None
        except ValueError as e:  # not UTF-8, not YAML, a key given twice, an alias bomb
            raise SweepConfigError(f"sweep config {str(p)!r}: not valid YAML ({e})") from None
        return _parse(_check_seed_files(data, p), f"sweep config {str(p)!r}")


def _check_seed_files(data: object, path: Path) -> object:
    """``data`` unchanged, once every ``seeds_file`` it names (in ``defaults`` or a grid entry)
    is a file: checked before any run starts."""
    if not isinstance(data, dict):
        return data
    grid = data.get("grid")
    named = [("defaults", data.get("defaults"))] + \
        [(f"grid[{i}]", e) for i, e in enumerate(grid if isinstance(grid, list) else [])]
    for key, section in named:
        f = section.get("seeds_file") if isinstance(section, dict) else None
        if isinstance(f, str) and f and unreadable_reason(f):
            raise SweepConfigError(f"sweep config {str(path)!r}: {key}: seeds_file {f!r}: "
                                   f"{unreadable_reason(f)}{from_working_directory(f)}")
    return data


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its id (the name of its result folder) and its full configuration."""

    run_id: str
    #: the agents' RunConfig as plain data (``RunConfig.to_dict()``)
    config: Mapping[str, Any]

    @property
    def env_id(self) -> str:
        return str(self.config["env_id"])

    @property
    def algo(self) -> str:
        return str(self.config["algo"])

    @property
    def p_seed(self) -> float:
        return float(self.config["p_seed"])

    @property
    def seed(self) -> int:
        return int(self.config["seed"])

    @property
    def base(self) -> str:
        return str(self.config.get("base", "uniform"))

    @property
    def strategy(self) -> str:
        """The seeding strategy; a run without seeded starts (0%) is its base's."""
        from symseed.seeding.strategies import strategy_label

        if self.p_seed == 0:
            return self.base
        return strategy_label(str(self.config.get("strategy", "symseed")),
                              self.config.get("strategy_options"))


def run_id(env_id: str, algo: str, p_seed: float, seed: int, base: str = "uniform",
           strategy: str = "symseed") -> str:
    """``symseed-SafariCar-v0__q-learning__uniform__p0.3__s2``: readable, filesystem-safe, one
    id per (env, algo, base, ratio, seed) (the ratio as its shortest exact decimal); a strategy
    other than the paper's follows the base (``..__standard__fresh+learning-progress__p0.5..``;
    its options that name it too: ``..__learning-progress@td-error__..``, :func:`strategy_label`)."""
    env = env_id.replace("/", "-").replace(":", "-")
    strat = "" if strategy == "symseed" else f"__{strategy}"
    return f"{env}__{algo}__{base}{strat}__p{float(p_seed)!r}__s{seed}"


def _jax_installed() -> bool:
    """Whether the [jax] extra imports: without it a sweep still loads (a report of committed
    JAX runs needs no jax), and its runs refuse to start, saying which extra to install."""
    import importlib.util

    return all(importlib.util.find_spec(m) is not None for m in ("jax", "rejax", "gymnax"))


def _check_seeds_file(path: str, env_id: str, checked: set[tuple[str, str]]) -> None:
    """UsageError unless the seed file at ``path`` reads as a seed file for ``env_id`` (as the
    run will read it), before any run starts; each (file, environment) pair read once."""
    from symseed.seeding.seedset import load_seed_file

    if (path, env_id) in checked:
        return
    load_seed_file(path, env_id)
    checked.add((path, env_id))


def expand(sweep: SweepConfig) -> list[RunSpec]:
    """Every run of the sweep, in a fixed order, each with its full RunConfig (validated)."""
    from symseed.agents import default_config
    from symseed.agents.config import LATER_FIELDS
    from symseed.agents.run import check_hyperparams_of
    from symseed.seeding.strategies import strategy_label

    specs: list[RunSpec] = []
    seen: dict[str, tuple[str, dict[str, Any]]] = {}
    checked: set[tuple[str, str]] = set()
    for i, entry in enumerate(sweep.grid):
        where = f"grid[{i}]"
        settings = {**sweep.defaults, **entry.settings}
        runs = sweep.runs if entry.runs is None else entry.runs
        seed0 = sweep.seed if entry.seed is None else entry.seed
        p_seeds = sweep.p_seeds if entry.p_seeds is None else entry.p_seeds
        bases = sweep.bases if entry.bases is None else entry.bases
        for env_id in entry.envs:
            for algo in entry.algos:
                try:  # one default_config per cell; ratio and seed replaced (and re-validated)
                    # built at a seeded ratio if there is one: at 0% the strategy is dropped
                    cell = default_config(env_id, algo, seed=seed0,
                                          p_seed=next((p for p in p_seeds if p > 0), p_seeds[0]),
                                          **copy.deepcopy(settings))
                    check_hyperparams_of(cell)
                    if cell.impl == "jax" and _jax_installed():  # the schedule's grain, as
                        from symseed.agents.jax import check_jax_config  # the run checks it

                        check_jax_config(cell)
                    if cell.seeds_file is not None:  # read and matched once per file and env
                        _check_seeds_file(cell.seeds_file, env_id, checked)
                except (SymseedError, TypeError) as e:
                    raise SweepConfigError(f"{where} ({env_id}, {algo}): {e}") from None
                for b, p, r in ((b, p, r) for b in bases for p in p_seeds for r in range(runs)):
                    seed = seed0 + r
                    try:  # a seed past the learners' limit (seed + runs)
                        cfg = cell.replace(p_seed=p, seed=seed, base=b)
                    except SymseedError as e:
                        raise SweepConfigError(f"{where} ({env_id}, {algo}): run {r}: {e}"
                                               ) from None
                    rid = run_id(env_id, algo, p, seed, b,
                                 strategy_label(cfg.strategy, cfg.strategy_options))
                    plain = _plain(cfg.to_dict())
                    if rid in seen:
                        if seen[rid][1] == plain:  # the same run (a 0% of two strategies)
                            continue
                        other = seen[rid][1]
                        key = next(k for k in sorted({*plain, *other})
                                   if plain.get(k) != other.get(k))
                        here, there = (c.get(key, LATER_FIELDS.get(key)) for c in (plain, other))
                        fix = ("list 0.0 in the p_seeds of one of the entries only" if p == 0
                               else "run ids name a strategy, not its options: give the other "
                               "options a sweep of their own" if key == "strategy_options"
                               else "give each (env, algo) pair one grid entry per strategy")
                        raise SweepConfigError(
                            f"{where}: run {rid} is also produced by {seen[rid][0]} with another "
                            f"configuration ({key} {here!r} here, {there!r} there); {fix}")
                    seen[rid] = (where, plain)
                    specs.append(RunSpec(rid, plain))
    return specs


# -- parsing ---------------------------------------------------------------------------------

def _known_envs() -> tuple[str, ...]:
    from symseed.envs import KNOWN_IDS

    return KNOWN_IDS


def _known_algos() -> tuple[str, ...]:
    from symseed.agents import ALGOS

    return tuple(ALGOS)


def _parse(d: object, where: str) -> SweepConfig:
    if not isinstance(d, Mapping):
        raise SweepConfigError(f"{where}: expected a mapping with keys {', '.join(_TOP_KEYS)}, "
                               f"got {type(d).__name__}")
    unknown = [k for k in d if k not in _TOP_KEYS]
    if unknown:
        raise SweepConfigError(f"{where}: unknown key {unknown[0]!r}; known keys: "
                               f"{', '.join(_TOP_KEYS)}")
    if "name" not in d:
        raise SweepConfigError(f"{where}: key 'name' is required (it names the results)")
    name = d["name"]
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise SweepConfigError(f"{where}: key 'name' must be letters, digits, '.', '_' or '-', "
                               f"got {name!r}")
    description = d.get("description", "")
    if not isinstance(description, str):
        raise SweepConfigError(f"{where}: key 'description' must be text, got {description!r}")
    runs = _runs(d.get("runs", 5), f"{where}: key 'runs'")
    seed = _int(d.get("seed", 0), f"{where}: key 'seed'")
    p_seeds = _p_seeds(d.get("p_seeds", [0.0, 1.0]), f"{where}: key 'p_seeds'")
    bases = _bases(d.get("bases", ["uniform"]), f"{where}: key 'bases'")
    defaults = _settings(d.get("defaults", {}), f"{where}: key 'defaults'")
    grid_raw = d.get("grid")
    if not isinstance(grid_raw, Sequence) or isinstance(grid_raw, (str, bytes)) or not grid_raw:
        raise SweepConfigError(f"{where}: key 'grid' must be a non-empty list of entries "
                               "(each with 'envs' and 'algos')")
    envs_known, algos_known = _known_envs(), _known_algos()
    grid = []
    for i, e in enumerate(grid_raw):
        w = f"{where}: grid[{i}]"
        if not isinstance(e, Mapping):
            raise SweepConfigError(f"{w}: expected a mapping with 'envs' and 'algos', got {e!r}")
        for k in ("envs", "algos"):
            if k not in e:
                raise SweepConfigError(f"{w}: key {k!r} is required")
        envs = _names(e["envs"], f"{w}: key 'envs'")
        for env in envs:
            if env not in envs_known:
                raise SweepConfigError(f"{w}: key 'envs': unknown environment {env!r}; known: "
                                       f"{', '.join(envs_known)}")
        algos = _names(e["algos"], f"{w}: key 'algos'")
        for a in algos:
            if a not in algos_known:
                raise SweepConfigError(f"{w}: key 'algos': unknown algorithm {a!r}; known: "
                                       f"{', '.join(algos_known)}")
        settings = _settings({k: v for k, v in e.items() if k not in _ENTRY_KEYS}, w)
        grid.append(GridEntry(
            envs=envs, algos=algos, settings=settings,
            runs=None if e.get("runs") is None else _runs(e["runs"], f"{w}: key 'runs'"),
            seed=None if e.get("seed") is None else _int(e["seed"], f"{w}: key 'seed'"),
            p_seeds=None if e.get("p_seeds") is None else _p_seeds(e["p_seeds"],
                                                                    f"{w}: key 'p_seeds'"),
            bases=None if e.get("bases") is None else _bases(e["bases"], f"{w}: key 'bases'"),
        ))
    sweep = SweepConfig(name=name, description=description, runs=runs, seed=seed,
                        p_seeds=p_seeds, bases=bases, defaults=defaults, grid=tuple(grid))
    expand(sweep)  # every run's RunConfig is built (and so checked) before anything runs
    return sweep


#: most runs per cell (the paper's protocol has 10; a typo such as 100000000 would make a
#: sweep whose listing alone never ends)
MAX_RUNS = 10_000


def _runs(v: object, where: str) -> int:
    n = _int(v, where)
    if n < 1:
        raise SweepConfigError(f"{where} must be at least 1 (runs per cell), got {v!r}")
    if n > MAX_RUNS:
        raise SweepConfigError(f"{where} must be at most {MAX_RUNS:,} (runs per cell), got {v!r}")
    return n


def _int(v: object, where: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise SweepConfigError(f"{where} must be an integer, got {v!r}")
    return int(v)


def _p_seeds(v: object, where: str) -> tuple[float, ...]:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        v = [v]
    if not isinstance(v, Sequence) or isinstance(v, (str, bytes)) or not v:
        raise SweepConfigError(f"{where} must be a non-empty list of ratios in [0, 1], got {v!r}")
    out = []
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) \
                or not 0.0 <= x <= 1.0:
            raise SweepConfigError(f"{where}: mixing ratio {x!r} is outside [0, 1] (0 = uniform "
                                   "starts only, 1 = seeds only)")
        out.append(float(x))
    if len(set(out)) != len(out):
        raise SweepConfigError(f"{where}: a mixing ratio is listed twice in {list(v)!r}")
    return tuple(out)


def _bases(v: object, where: str) -> tuple[str, ...]:
    from symseed.seeding.distribution import BASES

    names = _names(v, where)
    for b in names:
        if b not in BASES:
            raise SweepConfigError(f"{where}: unknown base {b!r}; known: {', '.join(BASES)} "
                                   "(uniform: over the state bounds; standard: the "
                                   "environment's own reset())")
    return names


def _names(v: object, where: str) -> tuple[str, ...]:
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, Sequence) or not v or not all(isinstance(x, str) for x in v):
        raise SweepConfigError(f"{where} must be a non-empty list of names, got {v!r}")
    if len(set(v)) != len(v):
        raise SweepConfigError(f"{where}: a name is listed twice in {list(v)!r}")
    return tuple(v)


def _settings(v: object, where: str) -> dict[str, Any]:
    if not isinstance(v, Mapping):
        raise SweepConfigError(f"{where} must be a mapping of RunConfig fields, got {v!r}")
    for k in v:
        if k in SWEEP_SET_FIELDS:
            raise SweepConfigError(
                f"{where}: key {k!r} is set by the sweep (use 'envs', 'algos', 'p_seeds', "
                "'bases' and 'seed'/'runs' instead)")
    return dict(v)


def _plain(d: Mapping[str, Any]) -> dict[str, Any]:
    """A JSON round-trip: tuples become lists, so stored and fresh configs compare equal."""
    plain: dict[str, Any] = json.loads(json.dumps(dict(d), sort_keys=True))
    return plain
