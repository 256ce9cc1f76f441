"""The presets cover the paper's pairs as the issue asks, and their cost is estimated."""

from __future__ import annotations

import pytest

from symseed.agents import PAPER_PAIRS
from symseed.cli import main
from symseed.experiments import PRESETS, estimate_cost, expand, preset


@pytest.mark.parametrize("name", [p for p in PRESETS if p.startswith("paper-")])
def test_preset_covers_every_paper_pair(name: str) -> None:
    specs = expand(preset(name))
    pairs = {(s.env_id, s.algo) for s in specs}
    assert pairs == set(PAPER_PAIRS)
    for pair in PAPER_PAIRS:
        ratios = {s.p_seed for s in specs if (s.env_id, s.algo) == pair}
        assert {0.0, 1.0} <= ratios and len(ratios - {0.0, 1.0}) >= 2, pair
        bases = {s.base for s in specs}
        assert bases == ({"uniform", "standard"} if name == "paper-budget" else {"uniform"})
        for p in ratios:
            for base in bases:
                seeds = [s.seed for s in specs
                         if (s.env_id, s.algo, s.p_seed, s.base) == (*pair, p, base)]
                assert len(seeds) >= (10 if name == "paper-full" else 5)
                # the same seeds for every ratio and base
                assert sorted(seeds) == list(range(len(seeds)))


def test_paper_full_has_the_papers_budgets() -> None:
    specs = expand(preset("paper-full"))
    assert {s.p_seed for s in specs} == {round(0.1 * i, 1) for i in range(11)}
    for s in specs:
        if s.env_id == "symseed/SafariCar-v0" and s.algo == "cat-rl":
            assert s.config["episodes"] == 100_000
        if "OfficeWorld" in s.env_id:
            assert s.config["episodes"] == 5_000


def test_cost_is_printed_before_anything_runs(tmp_path: object,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    cost = estimate_cost(preset("paper-full"), workers=64)
    assert cost.runs == len(expand(preset("paper-full")))
    assert cost.cpu_seconds > estimate_cost(preset("paper-quick"), workers=2).cpu_seconds
    out = tmp_path / "full"  # type: ignore[operator]
    assert main(["experiment", "--preset", "paper-full", "--out", str(out), "--dry-run",
                 "--workers", "64"]) == 0
    err = capsys.readouterr().err
    assert "expected cost" in err and "CPU-hours" in err
    assert not (out / "runs").exists()


def test_paper_budget_has_the_papers_tabular_budgets_and_both_bases() -> None:
    specs = expand(preset("paper-budget"))
    tabular = [s for s in specs if s.algo in ("q-learning", "cat-rl")]
    for s in tabular:
        budget = 100_000 if s.env_id == "symseed/SafariCar-v0" else 5_000
        assert (s.config["episodes"], s.config["eval_every"]) == (budget, 100), s.run_id
    assert {s.p_seed for s in tabular} == {round(0.1 * i, 1) for i in range(11)}
    assert len(tabular) == 12 * 11 * 2 * 10
    deep = [s for s in specs if s not in tabular]
    assert {s.config["impl"] for s in deep} == {"jax"}
    assert {s.p_seed for s in deep} == {0.0, 0.2, 0.5, 1.0}


def test_expected_seconds_use_the_rate_measured_for_the_runs_implementation() -> None:
    """A JAX run and an SB3 run of one config cost their own measured rates (the estimate once
    charged every run of a pair one rate, whatever its implementation)."""
    from symseed.agents import default_config
    from symseed.experiments.config import RunSpec
    from symseed.experiments.presets import expected_seconds, throughput

    rates = throughput()

    def spec(impl: str) -> RunSpec:
        cfg = default_config("CartPole-v1", "ppo", impl=impl, budget_steps=100_000)
        return RunSpec(run_id=f"r-{impl}", config=cfg.to_dict())

    for impl in ("jax", "sb3"):
        measured = rates[f"CartPole-v1|ppo|{impl}"]["steps_per_second"]
        assert expected_seconds(spec(impl)) == pytest.approx(100_000 / measured)
    assert expected_seconds(spec("jax")) < expected_seconds(spec("sb3")) / 5
