"""What a run records about its inputs: its seed set (loaded or made) and the versions of what
it ran on. Shared by the learners' run (:mod:`symseed.agents.run`) and the batched JAX learners
(:mod:`symseed.agents.jax`)."""

from __future__ import annotations

import functools
import hashlib
import json
import platform
from collections.abc import Sequence
from importlib import metadata
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from symseed.agents.config import RunConfig

if TYPE_CHECKING:
    from symseed.seeding import SeedSet


def load_seeds(config: RunConfig, cache_dir: str | None, deadline: float | None = None
               ) -> SeedSet | None:
    """The run's seed set, or None for the uniform baseline without a seed file; a seed set
    computed here stops at ``deadline`` (:func:`symseed.seeding.seeds_for_env`)."""
    from symseed import seeding

    if config.seeds_file is not None:
        from symseed.seeding.seedset import load_seed_file

        return load_seed_file(config.seeds_file, config.env_id)
    if config.p_seed == 0.0:
        return None
    options = dict(config.partition_options)
    return seeding.seeds_for_env(
        config.env_id, k=config.k, method=config.method, noise=config.noise,
        seed=config.seeds_seed, cache_dir=cache_dir, deadline=deadline, **options,
    )


def seeds_summary(seeds: SeedSet | None) -> dict[str, Any]:
    if seeds is None:
        return {"partitions": 0, "seeds": 0, "cache_key": ""}
    key = (getattr(seeds, "sampler", None) or {}).get("cache_key")
    if not key:  # a seed file not made by seeds_for_env: a digest of its content
        text = json.dumps(seeds.to_json(), sort_keys=True, allow_nan=False)
        key = hashlib.sha256(text.encode()).hexdigest()[:16]
    return {"partitions": len(seeds.partition_ids), "seeds": len(seeds.seeds),
            "cache_key": str(key)}


def versions() -> dict[str, str | None]:
    def v(dist: str) -> str | None:
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return None

    from symseed.version import __version__

    return {"symseed": __version__, "commit": source_commit(),
            "python": platform.python_version(),
            "numpy": np.__version__, "gymnasium": gym.__version__,
            "stable_baselines3": v("stable-baselines3"), "torch": v("torch"),
            "cpu": cpu()}


@functools.cache
def cpu() -> str:
    """The processor this runs on: its model name and a digest of its instruction-set flags
    (``/proc/cpuinfo``; else :func:`platform.processor` and the machine). XLA compiles the JAX
    learners for the host CPU, so a JAX run re-done on another CPU may differ in its last bits,
    and then in its learning curve."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError:
        text = ""
    fields: dict[str, str] = {}
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() not in fields:
            fields[key.strip()] = value.strip()
    model = fields.get("model name") or platform.processor() or platform.machine() or "unknown"
    flags = " ".join(sorted((fields.get("flags") or fields.get("Features") or "").split()))
    digest = hashlib.sha256(flags.encode()).hexdigest()[:8] if flags else "no-flags"
    return f"{model} [{platform.machine()}, flags {digest}]"


@functools.cache
def source_commit() -> str | None:
    """The commit of the symseed source tree running this, ``+dirty`` appended when the
    package's files have uncommitted changes (the dirty flag), or None outside a git
    checkout (an installed package). Read once per process, at its first call (a run asks
    before it trains): the code a process runs is the code it imported then, so a checkout
    that moves on while a sweep's worker lives does not rename the worker's later runs."""
    import subprocess
    from pathlib import Path

    package = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=package, capture_output=True,
                              text=True, timeout=10, check=False).stdout.strip()
        if not head:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "."], cwd=package,
                               capture_output=True, text=True, timeout=10, check=False).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("+dirty" if dirty.strip() else "")


def run_summary(rewards: Sequence[float], success: Sequence[bool], evals: list[dict[str, Any]],
                steps: int, wall: float) -> dict[str, Any]:
    """The ``summary`` of a run (schema ``symseed.run/1``) from its training episodes'
    rewards and successes, its evaluation records, its env steps and wall time; the same for
    every implementation."""

    def last(protocol: str, key: str) -> float | None:
        for e in reversed(evals):
            if e["protocol"] == protocol:
                return float(e[key])
        return None

    return {
        "episodes": len(rewards),
        "env_steps": int(steps),
        "wall_seconds": wall,
        "mean_train_reward": float(np.mean(rewards)) if len(rewards) else None,
        "max_train_reward": float(np.max(rewards)) if len(rewards) else None,
        "train_success_rate": float(np.mean(success)) if len(success) else None,
        "final_standard_mean_reward": last("standard", "mean_reward"),
        "final_standard_success": last("standard", "success_rate"),
        "final_paper10_mean_reward": last("paper10", "mean_reward"),
        "final_paper10_success": last("paper10", "success_rate"),
    }
