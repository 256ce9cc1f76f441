"""Batched JAX training: every run of a cell as one jit-compiled, vmapped program.

``train_batch(configs)`` trains runs that share the environment, algorithm, hyperparameters,
budget and evaluation schedule (a *cell*; they may differ in ``seed``, ``p_seed``, ``base`` and
the seed set) together: the training state of every run is stacked on a leading axis and one
compiled program (``jax.jit(jax.vmap(...))`` over the run keys and the environment parameters,
which carry each run's seed arrays, ``p_seed`` and base) advances all of them. ``run(config)``
is ``train_batch([config])[0]``.

The program is called once per *chunk* of training iterations (the iterations between two
evaluation points, at most :data:`MAX_CHUNK_ROWS` environment steps per environment): the number
of iterations is an argument, so it compiles once. Between chunks the host reads each run's step
log (:class:`~symseed.agents.jax.ports.RecordingEnv`) into the same records as the SB3 path:

* ``train``: per finished episode its reward, length, success, start (partition id, -1 for the
  base) and the environment step at which it ended (the vector environment's order: step by
  step, environment by environment, as SB3's ``DummyVecEnv``);
* ``visits``: the start state of every episode and the state after every step, counted on the
  environment's visit grid (:func:`symseed.agents.metrics.visit_grid`, binned on the host with
  the same code as every other run);
* ``eval``: both protocols of :mod:`symseed.agents.evaluation` from the very same start states
  (``paper10``: :func:`paper_eval_states`; ``standard``: the Gymnasium environment's
  ``reset(seed=STANDARD_EVAL_SEED + i)``, read and replayed in the JAX port), greedy actions,
  to termination or the time limit.

Budget and schedule: training runs whole iterations (PPO/A2C: ``n_envs x n_steps`` steps; DQN,
SAC: ``n_envs x train_freq``; TD3: ``n_envs x policy_delay``), ``ceil(budget / iteration)`` of
them, so a run takes up to one iteration more than ``budget_steps`` (``summary.env_steps`` says
how many). An evaluation is due at every multiple of ``eval_every`` steps; it runs at the end of
the iteration that reaches it (SB3 evaluates mid-rollout, at the step itself) and is labelled
with the scheduled step; a closing evaluation follows unless the last one was at the end. Only
step budgets are supported (``budget_steps``, ``eval_unit: steps``): the runs of a batch advance
in lockstep, and an episode budget ends each run at a different step.

Determinism: a run's records (train, visits, eval) are identical whether it is trained alone or
in any cell, at any position (pinned by ``tests/agents/test_jax_learners.py``). XLA compiles a
vmapped program differently for different batch widths (measured on CartPole PPO: widths 2 to 7
agree, 1, 8 and 16 each round differently, and RL amplifies the last bits into different
learning curves), but computes the runs of one width independently of each other (their seeds,
ratios and bases do not matter). So every program runs exactly :data:`LANES` runs: a cell is trained in groups of
``LANES`` runs (one compiled program, called once per group), and the last group, or a lone
run, is filled with copies of its first run, whose results are dropped (a lone run costs
``LANES`` runs' work: the price of results that do not depend on the company a run keeps).
Only ``summary.wall_seconds`` (the group's wall time over its runs) and the ``batch_*`` keys
differ.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from symseed.agents.config import RunConfig, hyperparams_for
from symseed.agents.deep_ranges import check_deep_hyperparams
from symseed.agents.jax import checkpoint
from symseed.errors import TimeLimitReached, UsageError

if TYPE_CHECKING:
    import jax

    from symseed.agents.jax.algos import JaxAlgorithm, RejaxState
    from symseed.agents.jax.ports import EnvState, Port, RecParams
    from symseed.agents.metrics import Grid, TrainLog, VisitCounter
    from symseed.agents.result import RunResult
    from symseed.seeding import SeedSet

    #: the greedy evaluation's loop: (observations, states, returns, done, success, step)
    _Carry = tuple[jax.Array, EnvState, jax.Array, jax.Array, jax.Array, jax.Array | int]

#: the algorithms with a JAX learner
JAX_ALGOS: tuple[str, ...] = ("dqn", "ppo", "a2c", "sac", "td3")
#: at most this many environment steps per environment in one chunk (the step log's length)
MAX_CHUNK_ROWS = 2048
#: the runs of every compiled program (see the module doc: a run's results depend on it); 16
#: saturates two cores (issue 15: rejax PPO on Safari Car, 47K env steps/s at 16 runs, 42K at 64)
LANES = 16
#: fields in which the runs of one batch may differ
RUN_FIELDS: tuple[str, ...] = ("seed", "p_seed", "base", "k", "method", "noise", "seeds_seed",
                               "partition_options", "seeds_file")


# -- checks ------------------------------------------------------------------------------------

JAX_EXTRA_HINT = "install it with: pip install 'symseed[jax]' (jax, rejax, gymnax)"


def require_jax_extra() -> None:
    """UsageError unless jax, rejax and gymnax import."""
    import importlib

    for name in ("jax", "rejax", "gymnax"):
        try:
            importlib.import_module(name)
        except ImportError as e:
            raise UsageError(f"impl 'jax' needs the [jax] extra, which is not installed "
                             f"({e.name or e}); {JAX_EXTRA_HINT}") from None


def check_jax_config(config: RunConfig) -> None:
    """UsageError unless ``config`` can run on the JAX learners (one line, says how to fix)."""
    config.validate()
    if config.impl != "jax":
        raise UsageError(f"the JAX learners run impl 'jax' configs, got impl {config.impl!r}")
    if config.algo not in JAX_ALGOS:
        raise UsageError(f"{config.algo} has no JAX learner; impl 'jax' is for "
                         f"{', '.join(JAX_ALGOS)}")
    if config.budget_steps is None:
        raise UsageError("impl 'jax' needs a step budget: give `budget_steps`, not `episodes`",
                         param=("budget_steps", "episodes"))
    if config.eval_unit != "steps":
        raise UsageError("impl 'jax' evaluates on a step schedule: set eval_unit: steps")
    check_deep_hyperparams(config.algo, hyperparams_for(config), "jax")
    require_jax_extra()
    from symseed.agents.jax.hyperparams import ITERATION_KEY, steps_per_iteration

    iteration = steps_per_iteration(config.algo, hyperparams_for(config))
    if 0 < config.eval_every < iteration:
        key = ITERATION_KEY[config.algo]
        raise UsageError(
            f"impl 'jax' {config.algo}: eval_every {config.eval_every} steps is below one "
            f"training iteration of {iteration} steps (n_envs x {key}); it evaluates at most "
            "once per iteration, so the schedule would be coarser than asked: give eval_every "
            f">= {iteration} (or a smaller n_envs or {key})")


def cell_key(config: RunConfig) -> str:
    """What the runs of one batch share: the config without :data:`RUN_FIELDS`, with the
    effective hyperparameters (a canonical string)."""
    import json

    d = config.to_dict()
    for k in RUN_FIELDS:
        d.pop(k, None)
    d["hyperparams"] = hyperparams_for(config)
    return json.dumps(d, sort_keys=True, default=str)


def _check_action_space(config: RunConfig, port: Port) -> None:
    from gymnax.environments import spaces

    from symseed.agents.config import CONTINUOUS_ALGOS, DISCRETE_ALGOS

    space = port.env.action_space(port.params)
    discrete = isinstance(space, spaces.Discrete)
    suited = DISCRETE_ALGOS if discrete else CONTINUOUS_ALGOS
    if config.algo not in suited:
        kind = "a discrete" if discrete else "a continuous"
        raise UsageError(f"algorithm {config.algo!r} does not fit {config.env_id}, which has "
                         f"{kind} action; use one of {', '.join(a for a in suited if a in JAX_ALGOS)}")


# -- the plan of a batch -----------------------------------------------------------------------

@dataclass(frozen=True)
class Chunk:
    iterations: int
    #: the scheduled evaluation step this chunk ends at, or None (no evaluation, or the closing)
    mark: int | None
    evaluate: bool


def plan_chunks(budget: int, iteration: int, eval_every: int, max_iterations: int) -> list[Chunk]:
    """The chunks of a run: iterations up to each evaluation point (module doc)."""
    total = max(1, math.ceil(budget / iteration))
    chunks: list[Chunk] = []
    done = 0
    next_mark = eval_every if eval_every > 0 else None
    while done < total:
        stop = total
        if next_mark is not None and next_mark <= total * iteration:
            stop = min(total, math.ceil(next_mark / iteration))
        n = min(stop - done, max_iterations)
        done += n
        steps = done * iteration
        mark = None
        if next_mark is not None and steps >= next_mark:
            while next_mark is not None and steps >= next_mark:
                mark = next_mark
                next_mark += eval_every
        chunks.append(Chunk(n, mark, mark is not None))
    if not chunks[-1].evaluate:
        chunks[-1] = Chunk(chunks[-1].iterations, None, True)
    return chunks


# -- records of one run ------------------------------------------------------------------------

@dataclass
class _Records:
    log: TrainLog
    visits: VisitCounter
    evals: list[dict[str, Any]] = field(default_factory=list)
    steps: int = 0


def _host_leaves(ts: RejaxState) -> list[np.ndarray]:
    """The leaves of a training state as host arrays (a checkpoint's; its template)."""
    import jax

    return [np.asarray(x) for x in jax.device_get(jax.tree.leaves(ts))]


def _records_json(rec: _Records) -> dict[str, Any]:
    """A run's records so far as plain data (a checkpoint's; :func:`_records_from`)."""
    counts = rec.visits.dense()
    nz = np.flatnonzero(counts)
    return {"log": rec.log.to_json(), "cells": nz.tolist(), "counts": counts[nz].tolist(),
            "evals": rec.evals, "steps": rec.steps}


def _records_from(data: dict[str, Any], grid: Grid) -> _Records:
    """The records :func:`_records_json` wrote (ValueError, KeyError or TypeError if ``data``
    is not such records for ``grid``)."""
    from symseed.agents.metrics import TrainLog, VisitCounter

    log = {k: list(v) for k, v in data["log"].items()}
    if len({len(v) for v in log.values()}) > 1:
        raise ValueError("a checkpoint's training log has lists of different lengths")
    rec = _Records(TrainLog(**log), VisitCounter(grid), list(data["evals"]), int(data["steps"]))
    cells = np.asarray(data["cells"], np.int64)
    counts = np.asarray(data["counts"], np.int64)
    if cells.shape != counts.shape or cells.ndim != 1 or (cells.size and (
            cells.min() < 0 or cells.max() >= grid.size or counts.min() < 1)):
        raise ValueError("a checkpoint's visit counts do not fit the grid")
    rec.visits.counts[cells] = counts
    return rec


def _read_chunk(rec: _Records, log: dict[str, np.ndarray], rows: int, n_envs: int) -> None:
    """Append one run's chunk log (arrays (n_envs, capacity, ...)) to its records."""
    def steps_major(a: np.ndarray) -> np.ndarray:
        a = a[:, :rows]
        return np.swapaxes(a, 0, 1).reshape(rows * n_envs, *a.shape[2:])

    done = steps_major(log["done"])
    idx = np.flatnonzero(done)
    end_step = rec.steps + idx + 1
    tl = rec.log
    tl.episode_reward.extend(steps_major(log["ret"])[idx].astype(np.float64).tolist())
    tl.episode_length.extend(steps_major(log["length"])[idx].astype(np.int64).tolist())
    tl.episode_success.extend(steps_major(log["success"])[idx].astype(bool).tolist())
    tl.episode_start.extend(steps_major(log["start"])[idx].astype(np.int64).tolist())
    tl.episode_end_step.extend(end_step.astype(np.int64).tolist())
    after = steps_major(log["after"]).astype(np.float64)
    restart = steps_major(log["restart"])[idx].astype(np.float64)
    # the state after each step, then (where an episode ended) the next start, as SB3's recorder
    rec.visits.add(after)
    rec.visits.add(restart)
    rec.steps += rows * n_envs


# -- the batched program -----------------------------------------------------------------------

@dataclass(frozen=True)
class RunInput:
    """One run of a batch: its key seed, base, mixture and seeds ``[(pid, states)]``."""

    seed: int
    p_seed: float
    base: str
    partitions: list[tuple[int, list[tuple[float, ...]]]]


@dataclass(frozen=True)
class BatchOutput:
    train: list[dict[str, list[Any]]]
    evals: list[list[dict[str, Any]]]
    visits: list[dict[str, Any]]
    steps: int
    wall_seconds: float
    compile_seconds: float


def train_runs(port: Port, algo: str, hyperparams: dict[str, Any], budget_steps: int,
               eval_every: int, eval_states: dict[str, np.ndarray], runs: list[RunInput],
               grid: Grid, deadline: float | None = None, checkpoints: Path | None = None,
               identity: Any = None) -> BatchOutput:
    """Train ``runs`` on ``port`` in groups of :data:`LANES` runs, each group one call of the
    same vmapped program (module doc); ``eval_states`` maps a protocol name to its start states
    (n, d); ``grid`` is the visit grid. ``wall_seconds`` is the whole batch's (the seconds of
    a resumed group's earlier processes included). ``deadline`` (``time.monotonic()``):
    :class:`TimeLimitReached` after the first chunk that ends past it. ``checkpoints``: a
    folder where each group keeps its checkpoint (:mod:`.checkpoint`) and resumes from it;
    ``identity``: plain data naming what else the results depend on (e.g. the versions)."""
    t0 = time.perf_counter()
    params_list = _run_params(port, runs)
    program = _Program.of(port, algo, hyperparams, budget_steps, eval_every, eval_states,
                          params_list[0])
    recs: list[_Records] = []
    compile_s = earlier = 0.0
    for g in range(0, len(runs), LANES):
        members = list(range(g, min(g + LANES, len(runs))))
        ckpt = None
        if checkpoints is not None:
            key = checkpoint.group_key([identity, algo, hyperparams, budget_steps, eval_every,
                                        eval_states, grid.to_json(), LANES,
                                        [dataclasses.asdict(runs[i]) for i in members]])
            ckpt = (checkpoints / key, key)
        group, first_chunk_s, before = program.train_group(runs, params_list, members, grid,
                                                           deadline, ckpt)
        recs += group
        compile_s = compile_s or first_chunk_s
        earlier += before
    wall = time.perf_counter() - t0 + earlier
    return BatchOutput([r.log.to_json() for r in recs], [r.evals for r in recs],
                       [r.visits.to_json() for r in recs], recs[0].steps, wall, compile_s)


def _run_params(port: Port, runs: list[RunInput]) -> list[RecParams]:
    """Each run's environment parameters: its base, and its seeds padded to the batch's
    largest (partitions x states per partition)."""
    from symseed.agents.jax.ports import BASE_CODES, RecParams, starts_arrays

    d = port.state_dim
    P = max([len(r.partitions) for r in runs] + [1])
    M = max([len(s) for r in runs for _, s in r.partitions] + [1])
    return [
        RecParams(port.base_params(port.params, BASE_CODES[r.base]),
                  starts_arrays(r.partitions, r.p_seed, (P, M, d)), port.max_steps)
        for r in runs
    ]


@dataclass(frozen=True)
class _Program:
    """The compiled program of a batch, each piece over the :data:`LANES` runs of a group: the
    training state's init, a chunk of training iterations, both protocols' evaluation and the
    environments' start states."""

    agent: JaxAlgorithm
    chunks: list[Chunk]
    per_env: int
    eval_states: dict[str, np.ndarray]
    #: (run keys, stacked params) -> the stacked training states
    init: Callable[[jax.Array, RecParams], RejaxState]
    #: (states, params, iterations) -> the states after that many training iterations
    run_chunk: Callable[[RejaxState, RecParams, jax.Array], RejaxState]
    #: states -> (returns, successes) of every run from every evaluation start state
    evaluate: Callable[[RejaxState], tuple[jax.Array, jax.Array]]
    #: states -> the true states the environments of every run start in
    start_states: Callable[[RejaxState], jax.Array]

    @classmethod
    def of(cls, port: Port, algo: str, hyperparams: dict[str, Any], budget_steps: int,
           eval_every: int, eval_states: dict[str, np.ndarray], params: RecParams) -> _Program:
        import jax
        import jax.numpy as jnp

        from symseed.agents.jax.hyperparams import build
        from symseed.agents.jax.ports import RecordingEnv

        # the algorithm (static config) on a recording env sized for the largest chunk
        template = build(algo, RecordingEnv(port, 1), params, hyperparams, budget_steps)
        per_env = template.env_steps_per_iteration
        iteration = template.steps_per_iteration
        max_iters = max(1, MAX_CHUNK_ROWS // per_env)
        chunks = plan_chunks(budget_steps, iteration, eval_every, max_iters)
        capacity = max(c.iterations for c in chunks) * per_env
        rec_env = RecordingEnv(port, capacity)
        agent = build(algo, rec_env, params, hyperparams, budget_steps)

        def init(key: jax.Array, params: RecParams) -> RejaxState:
            return agent.replace(env_params=params).init_state(key)

        def chunk(ts: RejaxState, params: RecParams, n: jax.Array) -> RejaxState:
            a = agent.replace(env_params=params)
            ts = ts.replace(env_state=ts.env_state.replace(t=jnp.zeros_like(ts.env_state.t)))
            return jax.lax.fori_loop(0, n, lambda _, s: a.train_iteration(s), ts)

        all_states = jnp.asarray(np.concatenate([eval_states[k] for k in eval_states]),
                                 jnp.float32)
        evaluate = _greedy_evaluation(port, agent, all_states)

        def start_states(ts: RejaxState) -> jax.Array:
            states: jax.Array = jax.vmap(jax.vmap(port.state_vector))(ts.env_state.inner)
            return states

        return cls(agent, chunks, per_env, eval_states, jax.jit(jax.vmap(init)),
                   jax.jit(jax.vmap(chunk, in_axes=(0, 0, None))),
                   # lax.map, not vmap: each run is evaluated by the same unbatched program
                   # whatever the batch
                   jax.jit(lambda ts: jax.lax.map(evaluate, ts)), jax.jit(start_states))

    def train_group(self, runs: list[RunInput], params_list: list[RecParams], members: list[int],
                    grid: Grid, deadline: float | None = None,
                    ckpt: tuple[Path, str] | None = None
                    ) -> tuple[list[_Records], float, float]:
        """The records of ``members`` (indices into ``runs``, at most LANES of them), trained
        as one call of the program; the seconds of its first chunk (the compile, once); the
        seconds an earlier process trained it (from the checkpoint ``ckpt``: its folder and
        key, where the group resumes and saves itself every ``checkpoint.EVERY_SECONDS``)."""
        import jax
        import jax.numpy as jnp

        from symseed.agents.metrics import TrainLog, VisitCounter

        lanes = members + [members[0]] * (LANES - len(members))
        stacked = jax.tree.map(lambda *xs: jnp.stack([jnp.asarray(x) for x in xs]),
                               *[params_list[i] for i in lanes])
        ts = self.init(jnp.stack([jax.random.PRNGKey(runs[i].seed) for i in lanes]), stacked)
        recs = [_Records(TrainLog(), VisitCounter(grid)) for _ in members]
        start, earlier = 0, 0.0
        resumed = None if ckpt is None else checkpoint.load(
            ckpt[0], ckpt[1], _host_leaves(ts),
            len(members), functools.partial(_records_from, grid=grid))
        if resumed is not None:
            ts = jax.tree.unflatten(jax.tree.structure(ts),
                                    [jnp.asarray(x) for x in resumed.leaves])
            recs = [_records_from(r, grid) for r in resumed.records]
            start, earlier = resumed.chunks_done, resumed.seconds
        else:
            first = np.asarray(self.start_states(ts), np.float64)
            for i, rec in enumerate(recs):
                rec.visits.add(first[i])
        first_chunk_s = 0.0
        n_envs = self.agent.num_envs
        t_start = t_saved = time.perf_counter()
        for ci, c in enumerate(self.chunks):
            if ci < start:
                continue
            tc = time.perf_counter()
            ts = self.run_chunk(ts, stacked, jnp.asarray(c.iterations, jnp.int32))
            log = jax.device_get(ts.env_state.log)
            if ci == start:
                first_chunk_s = time.perf_counter() - tc
            rows = c.iterations * self.per_env
            for i, rec in enumerate(recs):
                _read_chunk(rec, {k: np.asarray(getattr(log, k))[i] for k in
                                  ("done", "ret", "length", "success", "start", "after",
                                   "restart")}, rows, n_envs)
            if c.evaluate:
                self._record_evaluation(ts, recs, c)
            late = deadline is not None and time.monotonic() >= deadline
            now = time.perf_counter()
            if ckpt is not None and ci + 1 < len(self.chunks) and (
                    late or now - t_saved >= checkpoint.EVERY_SECONDS):
                checkpoint.save(ckpt[0], ckpt[1],
                                _host_leaves(ts),
                                ci + 1, earlier + now - t_start, [_records_json(r) for r in recs])
                t_saved = time.perf_counter()
            if late:
                raise TimeLimitReached(f"training ({recs[0].steps} steps done)")
        if ckpt is not None:
            checkpoint.remove(ckpt[0])
        return recs, first_chunk_s, earlier

    def _record_evaluation(self, ts: RejaxState, recs: list[_Records], c: Chunk) -> None:
        """Both protocols' evaluation of every run of the group, appended to its records."""
        import jax

        from symseed.agents.evaluation import _summary

        ret, ok = jax.device_get(self.evaluate(ts))
        for i, rec in enumerate(recs):
            step = rec.steps if c.mark is None else min(c.mark, rec.steps)
            off = 0
            for name in self.eval_states:
                m = len(self.eval_states[name])
                rec.evals.append(_summary(name, len(rec.log), step,
                                          np.asarray(ret[i, off:off + m], np.float64),
                                          np.asarray(ok[i, off:off + m], bool)))
                off += m


def _greedy_evaluation(port: Port, agent: JaxAlgorithm, all_states: jax.Array
                       ) -> Callable[[RejaxState], tuple[jax.Array, jax.Array]]:
    """The evaluation of one run from every state of ``all_states`` on the standard base:
    greedy actions, to termination or the time limit; the returns and the successes."""
    import jax
    import jax.numpy as jnp

    from symseed.agents.jax.ports import BASE_CODES

    eval_params = port.base_params(port.params, BASE_CODES["standard"])
    max_steps = port.max_steps

    def evaluate(ts: RejaxState) -> tuple[jax.Array, jax.Array]:
        key = jax.random.PRNGKey(0)
        obs, st = jax.vmap(lambda s: port.reset_to(key, eval_params, s))(all_states)
        n = all_states.shape[0]
        step = jax.vmap(port.env.step_env, in_axes=(None, 0, 0, None))

        def body(c: _Carry) -> _Carry:
            obs, st, ret, done, ok, t = c
            a = agent.greedy(ts, obs)
            obs2, st2, r, d2, info = step(key, st, a, eval_params)
            active = jnp.logical_not(done)
            ret = ret + jnp.where(active, jnp.asarray(r, jnp.float32).reshape(n), 0.0)
            ok = jnp.where(active & d2, port.success(info, st2, d2), ok)
            st = jax.tree.map(lambda new, old: jnp.where(
                active.reshape((n,) + (1,) * (new.ndim - 1)), new, old), st2, st)
            obs = jnp.where(active[:, None], obs2, obs)
            return obs, st, ret, done | d2, ok, t + 1

        def cond(c: _Carry) -> jax.Array:
            return jnp.logical_and(c[5] < max_steps, jnp.logical_not(jnp.all(c[3])))

        c0: _Carry = (obs, st, jnp.zeros(n, jnp.float32), jnp.zeros(n, bool), jnp.zeros(n, bool),
                      0)
        out = jax.lax.while_loop(cond, body, c0)
        return out[2], out[4]

    return evaluate


# -- RunConfig level ---------------------------------------------------------------------------

def summarise(train: dict[str, list[Any]], evals: list[dict[str, Any]], steps: int,
              wall: float) -> dict[str, Any]:
    """The ``summary`` of a run, as the other implementations' (``wall``: the batch's wall time
    shared equally by its runs)."""
    from symseed.agents.runinfo import run_summary

    return run_summary(train["episode_reward"], train["episode_success"], evals, steps, wall)


def versions() -> dict[str, str | None]:
    from importlib import metadata

    from symseed.agents.runinfo import versions as base_versions

    out = dict(base_versions())
    for dist in ("jax", "jaxlib", "rejax", "gymnax", "flax", "optax"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def eval_start_states(env_id: str, env_kwargs: dict[str, Any], eval_episodes: int
                      ) -> dict[str, np.ndarray]:
    """Both protocols' start states, exactly those of :mod:`symseed.agents.evaluation`."""
    import gymnasium as gym

    from symseed.agents.evaluation import STANDARD_EVAL_SEED, paper_eval_states
    from symseed.envs import get_state

    paper = np.asarray(paper_eval_states(env_id), np.float64)
    env = gym.make(env_id, **env_kwargs)
    try:
        std = []
        for i in range(eval_episodes):
            env.reset(seed=STANDARD_EVAL_SEED + i)
            std.append(tuple(get_state(env)))
    finally:
        env.close()
    return {"paper10": paper, "standard": np.asarray(std, np.float64)}


def _partitions(config: RunConfig, seeds: SeedSet | None
                ) -> list[tuple[int, list[tuple[float, ...]]]]:
    if seeds is None or config.p_seed == 0.0:
        return []
    from symseed.seeding import StartDistribution

    dist = StartDistribution(config.env_id, seeds, config.p_seed)
    return [(int(pid), [tuple(float(x) for x in s) for s in states])
            for pid, states in zip(dist._pids, dist._states)]


def train_batch(configs: list[RunConfig], *, cache_dir: str | None = None,
                deadline: float | None = None, checkpoints: str | os.PathLike[str] | None = None
                ) -> list[RunResult]:
    """Train the runs of one cell as one vmapped program; their RunResults, in order.
    ``deadline`` (``time.monotonic()``): :class:`TimeLimitReached` once it passes (checked while
    computing seed sets and after every chunk of training iterations). ``checkpoints``: a
    folder where each group of runs checkpoints itself and resumes (:mod:`.checkpoint`)."""
    from symseed.agents.jax.ports import make_port
    from symseed.agents.metrics import visit_grid
    from symseed.agents.result import RunResult
    from symseed.agents.runinfo import load_seeds, seeds_summary
    from symseed.envs import state_spec

    if not configs:
        return []
    for c in configs:
        check_jax_config(c)
    key = cell_key(configs[0])
    for c in configs[1:]:
        if cell_key(c) != key:
            raise UsageError("train_batch: the runs of a batch must share env, algo, "
                             "hyperparameters, budget and evaluation schedule (they may differ "
                             f"in {', '.join(RUN_FIELDS)}); group them with cell_key()")
    first = configs[0]
    port = make_port(first.env_id, first.env_kwargs)
    _check_action_space(first, port)
    hyper = hyperparams_for(first)
    from symseed.agents.jax.hyperparams import effective

    effective(first.algo, hyper)  # unknown hyperparameters: UsageError before any work
    seeds = [load_seeds(c, cache_dir, deadline) for c in configs]
    runs = [RunInput(c.seed, c.p_seed, c.base, _partitions(c, s)) for c, s in zip(configs, seeds)]
    eval_states = eval_start_states(first.env_id, first.env_kwargs, first.eval_episodes)
    grid = visit_grid(first.env_id, state_spec(first.env_id))
    assert first.budget_steps is not None
    vers = versions()
    out = train_runs(port, first.algo, hyper, first.budget_steps, first.eval_every, eval_states,
                     runs, grid, deadline, None if checkpoints is None else Path(checkpoints),
                     [key, vers])
    results = []
    for i, (c, s) in enumerate(zip(configs, seeds)):
        summary = summarise(out.train[i], out.evals[i], out.steps,
                            out.wall_seconds / len(runs))
        summary.update({"batch_runs": len(runs), "batch_wall_seconds": out.wall_seconds,
                        "batch_compile_seconds": out.compile_seconds})
        results.append(RunResult(config=c.replace(hyperparams=hyper), versions=vers,
                                 seeds=seeds_summary(s), train=out.train[i], eval=out.evals[i],
                                 visits=out.visits[i], summary=summary))
    return results


def run(config: RunConfig, *, cache_dir: str | None = None, deadline: float | None = None
        ) -> RunResult:
    """One JAX run: ``train_batch([config])[0]``."""
    return train_batch([config], cache_dir=cache_dir, deadline=deadline)[0]
