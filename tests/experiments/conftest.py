"""Shared fixtures of the experiments tests: a tiny sweep and the task that runs it."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from sweep_tasks import tiny_sweep  # noqa: E402 (after the path)


@pytest.fixture(scope="session", autouse=True)
def _seed_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    import os

    os.environ.setdefault("SYMSEED_CACHE", str(tmp_path_factory.mktemp("symseed-cache")))


@pytest.fixture
def task() -> Any:
    """The real task: ``symseed.agents.run`` on each run's config."""
    from symseed.experiments.runner import agents_task

    return agents_task


@pytest.fixture(scope="session")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tiny sweep run once, start to end, on the local backend (2 workers)."""
    from symseed.experiments import LocalBackend, SweepConfig, run_sweep
    from symseed.experiments.runner import agents_task

    out = tmp_path_factory.mktemp("uninterrupted")
    run_sweep(SweepConfig.from_dict(tiny_sweep()), out, backend=LocalBackend(2), task=agents_task,
              progress=False)
    return out
