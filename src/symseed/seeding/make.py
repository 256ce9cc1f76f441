"""From a partitioning to a seed set: :func:`make_seeds`, and :func:`seeds_for_env` (cached).

Every partition gets its witness as a seed (origin ``"witness"``; a ``delta-sat`` witness is
kept as it is, because the float program takes its path there, and marked ``delta_sat``). A
zero-measure partition (its condition forces an equality of real terms) keeps the witness alone.
Every other partition adds up to ``k`` states from the sampler (``noise`` or ``walk``, see
:mod:`symseed.seeding.samplers`): candidates accepted by the vectorised path condition are each
replayed once through the step function, and kept only if the run takes the partition's path;
a replay that disagrees is dropped and counted in ``sampler["replay_mismatches"]`` (the float64
evaluation of the real-valued condition and the program's own float arithmetic can differ in
the last bit at a boundary; anything more would be a bug).

Default noise scale: 0.05, i.e. a standard deviation of 5% of each variable's bound width. The
paper gives none. 5% keeps most candidates around a witness inside a partition that spans a
tenth of the bounds or more, while still spreading seeds over a visible part of it (on Safari
Car: sigma = 0.18 in p, 0.007 in v); the benchmark (``benchmarks/seeding.py``) reports
acceptance and spread for 1%, 5% and 20%, and the ``walk`` method needs no scale at all.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib.metadata
import inspect
import json
import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from symseed.engine.spec import Options
from symseed.errors import TimeLimitReached, UsageError, check_deadline
from symseed.io import check_replaceable, check_writable_folder, parse_json, read_text
from symseed.partitioning import Partition, Partitioning, PathClassifier, partition_env
from symseed.seeding.condition import Condition, is_zero_measure, literals_of
from symseed.seeding.samplers import Box, noise as noise_sampler, walk as walk_sampler
from symseed.seeding.seedset import Origin, Seed, SeedSet

METHODS = ("noise", "walk")
DEFAULT_K = 20
DEFAULT_NOISE = 0.05
#: moves of each walk chain (hit-and-run mixes in a handful of moves in low dimension)
WALK_STEPS = 20
#: seeds per partition at most: a seed set holds k states per partition in memory and in its
#: file, and noise sampling draws candidates in blocks of 2 k
MAX_K = 100_000
#: the largest noise scale (standard deviation in bound widths) the noise method accepts
MAX_NOISE = 100.0


def check_options(k: Any, method: Any, noise: Any) -> float | None:
    """Validate the sampler options; return the noise scale to use (None for ``walk``)."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k <= 0:
        raise UsageError(f"k (seeds per partition) must be a positive integer, got {k!r}")
    if k > MAX_K:
        raise UsageError(f"k (seeds per partition) must be at most {MAX_K:,}, got {k!r}: a seed "
                         f"set holds k states per partition in memory and in its file")
    if method not in METHODS:
        raise UsageError(f"unknown sampling method {method!r}: use one of {', '.join(METHODS)}")
    if method == "walk":
        if noise is not None:
            raise UsageError("the walk method has no noise scale: drop `noise` (or use `method` noise)",
                             param=("noise", "method"))
        return None
    if noise is None:
        return DEFAULT_NOISE
    return check_noise(noise)


def check_noise(noise: Any) -> float:
    """``noise`` as a float in (0, :data:`MAX_NOISE`], else a UsageError saying why."""
    if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not 0 < noise < float("inf"):
        raise UsageError(f"noise must be a positive number (a fraction of each bound width), got {noise!r}")
    if noise > MAX_NOISE:
        raise UsageError(f"noise must be at most {MAX_NOISE:g} (a standard deviation of "
                         f"{MAX_NOISE:g} bound widths: beyond it almost no sample lands inside the "
                         f"bounds and each partition keeps its witness alone), got {noise!r}")
    return float(noise)


@dataclass(frozen=True)
class Region:
    """A partition as a region to sample: its *box* (the symbolic state and continuous action
    variables, with their bounds), its condition as a predicate over candidate rows of the box,
    the values it keeps fixed (enumerated variables and the witness's random draws: a state
    sampled in it is on the same path given those draws) and its witness's box values."""

    partition: Partition
    box: Box
    accept: Callable[[np.ndarray], np.ndarray]
    fixed: Mapping[str, Any]
    witness: np.ndarray
    #: the condition forces an equality of real terms (:func:`is_zero_measure`): the witness
    #: alone stands for it
    zero_measure: bool

    def point(self, row: np.ndarray) -> dict[str, Any]:
        """The values of one row of the box (integers as ints) with the fixed ones."""
        point: dict[str, Any] = {n: (int(v) if self.box.integer[i] else float(v))
                                 for i, (n, v) in enumerate(zip(self.box.names, row))}
        point.update(self.fixed)
        return point


def region_of(part: Partitioning, p: Partition) -> Region:
    """Partition ``p`` of ``part`` as a :class:`Region`."""
    sym = [v for v in part.state + part.action if v.symbolic]
    box = Box(tuple(v.name for v in sym), np.array([float(v.bounds.low) for v in sym]),
              np.array([float(v.bounds.high) for v in sym]), np.array([v.type == "int" for v in sym]))
    real_names = {v.name for v in sym if v.type == "real"}
    witness = dict(p.witness)
    lits = literals_of(p)
    fixed = {v.name: witness[v.name] for v in part.state if v.name not in box.names}
    fixed.update({v.name: witness[v.name] for v in part.draws if v.name in witness})
    cond = Condition(lits)

    def accept(x: np.ndarray) -> np.ndarray:
        pts = {n: (x[:, i].astype(np.int64) if box.integer[i] else x[:, i])
               for i, n in enumerate(box.names)}
        for n, val in fixed.items():
            pts[n] = np.full(len(x), val)
        return cond(pts)

    x0 = np.array([float(witness[n]) for n in box.names])
    return Region(p, box, accept, fixed, x0, is_zero_measure(lits, real_names))


def make_seeds(partitioning: Partitioning | Mapping[str, Any], *, k: int = DEFAULT_K,
               method: str = "noise", noise: float | None = None, seed: int = 0,
               replay: PathClassifier | bool = True, env_id: str | None = None,
               include_raising: bool = False, deadline: float | None = None) -> SeedSet:
    """The seed set of a :class:`~symseed.partitioning.Partitioning` or of its JSON document.

    Partitions whose path raises (``Partition.raises``) get no seeds, unless
    ``include_raising``: an episode would start where the step raises. They are counted in
    ``sampler["raising_excluded"]``.

    ``replay``: True confirms every sampled state by a run of the step function (the
    partitioning's own, or its target loaded again for one read from a file); a
    :class:`~symseed.partitioning.PathClassifier` to use; False skips the confirmation (then
    ``sampler["replayed"]`` is False). Deterministic: the same partitioning, options and
    ``seed`` give the same seeds. ``deadline`` (a ``time.monotonic()`` value):
    :class:`~symseed.errors.TimeLimitReached` once it passes (checked before every partition
    and every replay), never a seed set cut short.
    """
    scale = check_options(k, method, noise)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise UsageError(f"seed must be an integer, got {seed!r}")
    part = (partitioning if isinstance(partitioning, Partitioning)
            else Partitioning.from_json(partitioning))
    if not part.partitions:
        raise UsageError(f"the partitioning of {part.target!r} has no partitions: "
                         "nothing to seed from (see its 'unknown' and 'truncated')")
    seeded = [p for p in part.partitions if include_raising or p.raises is None]
    if not seeded:
        n = len(part.partitions)
        which = (f"the only partition of {part.target!r} raises" if n == 1 else
                 f"all {n} partitions of {part.target!r} raise")
        raise UsageError(f"{which}: nothing to seed from (`include_raising` seeds them anyway)",
                         param="include_raising")
    if replay is True:
        classifier: PathClassifier | None = part.classifier(load_target=True)
    elif replay is False:
        classifier = None
    else:
        classifier = replay
    sampling = _Sampling(method, k, scale, seed, classifier,
                         [v.name for v in part.state], [v.name for v in part.action if v.symbolic],
                         deadline, len(seeded))
    seeds: list[Seed] = []
    counts = {"candidates": 0, "accepted": 0, "replay_mismatches": 0, "zero_measure": 0,
              "delta_sat": 0, "raising_excluded": len(part.partitions) - len(seeded)}
    sym = [v for v in part.state + part.action if v.symbolic]
    for i, p in enumerate(seeded):
        sampling.check_time(i)
        delta = p.status == "delta-sat"
        counts["delta_sat"] += delta
        seeds.append(sampling.seed_of(p.id, dict(p.witness), "witness", delta))
        region = region_of(part, p)
        if region.zero_measure:
            counts["zero_measure"] += 1
            continue
        if sym:
            seeds += sampling.sampled(region, counts, i)
    sampler = {"method": method, "k": int(k), "noise": scale, "seed": int(seed),
               "replayed": classifier is not None, "include_raising": bool(include_raising),
               **counts}
    if method == "walk":
        sampler["steps"] = WALK_STEPS
    return SeedSet(part, tuple(seeds), env_id or part.target_ref.env_id, sampler)


@dataclass(frozen=True)
class _Sampling:
    """How :func:`make_seeds` samples the states of a partition and makes them seeds."""

    method: str
    k: int
    scale: float | None
    seed: int
    classifier: PathClassifier | None
    state_names: list[str]
    sym_actions: list[str]
    #: TimeLimitReached past it (``time.monotonic()``), before each partition and replay
    deadline: float | None = None
    #: the partitions to seed (for the message of TimeLimitReached)
    total: int = 0

    def check_time(self, i: int) -> None:
        check_deadline(self.deadline, lambda: f"sampling seeds (partition {i + 1} of "
                                              f"{self.total})")

    def sampled(self, region: Region, counts: dict[str, int], i: int = 0) -> list[Seed]:
        """The states sampled in ``region`` other than its witness, each once, that replay to
        its partition (every one when there is no classifier); ``counts`` counts them. ``i``:
        the partition's place among those seeded (for :meth:`check_time`)."""
        pid = region.partition.id
        action_fixed = dict(region.partition.action)
        box, accept, x0 = region.box, region.accept, region.witness
        rng = np.random.default_rng([int(self.seed), pid, 0 if self.method == "noise" else 1])
        if self.method == "noise":
            cand, drawn = noise_sampler(x0, box, accept, k=self.k, scale=self.scale, rng=rng)  # type: ignore[arg-type]  # noise has a scale
        else:
            cand, drawn = walk_sampler(x0, box, accept, k=self.k, steps=WALK_STEPS, rng=rng)
        counts["candidates"] += drawn
        seeds: list[Seed] = []
        seen = {tuple(x0)}
        for row in cand:
            key = tuple(row)
            if key in seen:
                continue
            seen.add(key)
            point = region.point(row)
            counts["accepted"] += 1
            self.check_time(i)
            if self.classifier is not None and \
                    self.classifier.partition_id(point, action_fixed) != pid:
                counts["replay_mismatches"] += 1
                continue
            seeds.append(self.seed_of(pid, point, self.method, False))  # type: ignore[arg-type]  # noise or walk: an origin
        return seeds

    def seed_of(self, pid: int, point: Mapping[str, Any], origin: Origin, delta: bool) -> Seed:
        return _seed(pid, point, self.state_names, self.sym_actions, origin, delta)


def _seed(pid: int, point: Mapping[str, Any], state_names: list[str], sym_actions: list[str],
          origin: Origin, delta: bool) -> Seed:
    state = {n: point[n] for n in state_names}
    action = {n: point[n] for n in sym_actions} or None
    return Seed(pid, state, origin, action, delta)


# --------------------------------------------------------------------------- per environment


def default_cache_dir() -> Path:
    env = os.environ.get("SYMSEED_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "symseed"


def _env_fingerprint(env_id: str) -> dict[str, Any]:
    """What identifies the environment's code: its registered id and the source of its class's
    modules (a changed step function gives a new cache key)."""
    import gymnasium as gym

    spec = gym.spec(env_id)
    env = gym.make(env_id)
    try:
        h = hashlib.sha256()
        for cls in type(env.unwrapped).__mro__:
            mod = sys.modules.get(cls.__module__)
            if mod is None or cls.__module__ == "builtins":
                continue
            try:
                h.update(inspect.getsource(mod).encode())
            except (OSError, TypeError):
                h.update(cls.__module__.encode())
    finally:
        env.close()
    return {"id": env_id, "version": spec.version, "entry_point": str(spec.entry_point),
            "source": h.hexdigest()[:16]}


@functools.lru_cache(maxsize=1)
def _code_fingerprint() -> str:
    """A digest of the code that computes seed sets (engine, solvers, seeding, partitioning),
    so that a changed engine never serves a seed set computed by another one."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for sub in ("engine", "solvers", "seeding", "partitioning"):
        for f in sorted((root / sub).rglob("*.py")):
            h.update(f.relative_to(root).as_posix().encode())
            h.update(f.read_bytes())
    h.update((root / "targets.py").read_bytes())
    return h.hexdigest()[:16]


def cache_key(env_id: str, partition_options: Mapping[str, Any], k: int, method: str,
              noise: float | None, seed: int) -> str:
    from symseed.version import __version__

    try:
        gym_version = importlib.metadata.version("gymnasium")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        gym_version = "?"
    payload = {"env": _env_fingerprint(env_id), "symseed": __version__, "code": _code_fingerprint(),
               "gymnasium": gym_version,
               "partition": {k_: partition_options[k_] for k_ in sorted(partition_options)},
               "k": int(k), "method": method, "noise": noise, "seed": int(seed)}
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def _options_of(partition_options: Mapping[str, Any]) -> Options:
    """The engine options of ``seeds_for_env``'s keyword arguments (fields of
    :class:`symseed.engine.spec.Options`)."""
    try:
        return Options(**partition_options)
    except TypeError as e:
        raise UsageError(f"unknown partition option: {e}") from None


def seeds_for_env(env_id: str, *, k: int = DEFAULT_K, method: str = "noise",
                  noise: float | None = None, seed: int = 0,
                  cache_dir: str | os.PathLike[str] | Literal[False] | None = None,
                  include_raising: bool = False, deadline: float | None = None,
                  **partition_options: Any) -> SeedSet:
    """Partition environment ``env_id`` and sample its seeds, cached on disk.

    The cache file is ``cache_dir/seeds-<key>.json`` (default folder: ``$SYMSEED_CACHE`` or
    ``~/.cache/symseed``); the key covers the environment (id, version, source of its code),
    the symseed version and the source of the code that computes seeds, the Gymnasium version,
    the partition options and k/method/noise/seed. The file carries its key and a SHA-256 of its
    content (``"cache": {"key", "sha256"}``); one that is damaged, edited or does not match is
    recomputed (and replaced) with a one-line warning on stderr, never used.
    ``cache_dir=False`` disables the cache. ``seed`` seeds the sampling and the partition's
    numeric search, as ``symseed seeds --env ID --seed S`` does (same seeds).
    ``include_raising``: seed the partitions whose path raises too (:func:`make_seeds`; part of
    the cache key). ``deadline`` (a ``time.monotonic()`` value; not part of the key): the
    partitioning stops there, and :class:`~symseed.errors.TimeLimitReached` is raised instead of
    returning (or caching) a seed set cut short by it, in the partitioning, the sampling or
    before the cache file is written.
    """
    scale = check_options(k, method, noise)
    from symseed.envs import state_spec

    state_spec(env_id)  # a known id, with bounds (UsageError otherwise)
    if not isinstance(include_raising, bool):
        raise UsageError(f"include_raising must be True or False, got {include_raising!r}")
    key = cache_key(env_id, {**partition_options, **({"include_raising": True}
                                                      if include_raising else {})},
                    k, method, scale, seed)
    path: Path | None = None
    if cache_dir is not False:
        folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
        path = folder / f"seeds-{key}.json"
        check_replaceable(path, "seed cache file", param="cache_dir")  # a folder, a FIFO, a link
        if path.exists():
            cached, problem = _read_cache(path, key, env_id)
            if cached is not None:
                return cached
            print(f"symseed: warning: the seed cache file {str(path)!r} {problem}; recomputing "
                  "it", file=sys.stderr, flush=True)
        check_writable_folder(folder, "seed cache folder", param="cache_dir")  # before the work
    options = _options_of({"seed": seed, **partition_options})
    if deadline is not None:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeLimitReached("computing the seed set")
        options = dataclasses.replace(options, timeout=left if options.timeout is None
                                      else min(options.timeout, left))
    result = partition_env(env_id, options=options)
    if deadline is not None and not result.complete and time.monotonic() >= deadline:
        raise TimeLimitReached(f"computing the seed set (partitioning: "
                               f"{len(result.partitions)} partitions found)")
    seeds = make_seeds(result, k=k, method=method, noise=noise, seed=seed, env_id=env_id,
                       include_raising=include_raising, deadline=deadline)
    seeds = SeedSet(seeds.partitioning, seeds.seeds, env_id,
                    {**seeds.sampler, "cache_key": key, "complete": result.complete})
    check_deadline(deadline, "computing the seed set (before caching it)")
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        _write_cache(path, seeds, key)
    return seeds


def content_digest(document: Mapping[str, Any]) -> str:
    """SHA-256 of a seed document's content (every field but ``cache``), canonical JSON."""
    body = {k: v for k, v in document.items() if k != "cache"}
    text = json.dumps(body, sort_keys=True, allow_nan=False, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _write_cache(path: Path, seeds: SeedSet, key: str) -> None:
    from symseed.io import atomic_write

    doc = seeds.to_json()
    doc["cache"] = {"key": key, "sha256": content_digest(doc)}
    atomic_write(path, json.dumps(doc, indent=1, allow_nan=False) + "\n", what="seed cache file")


def _read_cache(path: Path, key: str, env_id: str) -> tuple[SeedSet | None, str]:
    """The cached seed set, or None and what is wrong with the file."""
    try:
        doc = parse_json(read_text(path))
    except (OSError, ValueError) as e:  # ValueError: not UTF-8, not JSON, nested too deeply
        return None, f"cannot be read ({type(e).__name__}: {str(e).splitlines()[0]})"
    stamp = doc.get("cache") if isinstance(doc, dict) else None
    if not isinstance(stamp, dict) or not isinstance(stamp.get("sha256"), str):
        return None, "has no content hash (written by an older symseed, or not by the cache)"
    if stamp.get("key") != key:
        return None, f"is of another cache key ({stamp.get('key')!r})"
    try:
        digest = content_digest(doc)
    except (TypeError, ValueError) as e:
        return None, f"cannot be hashed ({e})"
    if digest != stamp["sha256"]:
        return None, (f"does not match its content hash (sha256 {digest[:12]}..., recorded "
                      f"{str(stamp['sha256'])[:12]}...): it was damaged or edited")
    try:
        seeds = SeedSet.from_json(doc, repr(str(path)))
    except UsageError as e:
        return None, f"is not a valid seed file ({e})"
    if seeds.env_id != env_id:
        return None, f"holds seeds of {seeds.env_id!r}, not {env_id!r}"
    return seeds, ""
