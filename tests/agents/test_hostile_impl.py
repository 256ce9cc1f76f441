"""Hostile test of ``RunConfig.impl``: a run whose config says ``impl: jax`` must run the JAX
learners (or be refused), never silently the Stable-Baselines3 path with a record that says
jax (the paper-budget preset's deep pairs are impl: jax)."""

from __future__ import annotations

import contextlib
import sys
import types
from typing import Any

import pytest

from symseed.errors import UsageError


def test_hostile_impl_jax_never_runs_the_sb3_path(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    agents_run = importlib.import_module("symseed.agents.run")
    from symseed.agents import default_config

    def sb3_path(*a: Any, **k: Any) -> None:
        raise AssertionError("the SB3 path ran a run of impl jax")

    fake = types.ModuleType("symseed.agents.jax")
    fake.run = lambda config, cache_dir=None, deadline=None: "jax ran"  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "symseed.agents.jax", fake)
    monkeypatch.setattr(agents_run, "make_learner", sb3_path)
    cfg = default_config("CartPole-v1", "dqn", impl="jax", budget_steps=100)
    with contextlib.suppress(UsageError):  # refused in one line: fine too
        assert agents_run.run(cfg) == "jax ran"
