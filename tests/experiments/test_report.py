"""Reports: files of a real sweep, and verdicts that follow the intervals of crafted results."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.experiments import analysis as an
from symseed.experiments.config import RunSpec, run_id
from symseed.experiments.results import build_table
from symseed.experiments.stats import INCONCLUSIVE, NOT_SUPPORTED, SUPPORTED
from symseed.experiments.tables import headline_table
from symseed.targets import import_file


def test_report_of_a_sweep_writes_figures_tables_and_verdicts(
        uninterrupted: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "report"
    assert main(["report", str(uninterrupted), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    for name in ("report.md", "summary.md", "comparisons.json", "visits_table.md",
                 "eval_reward_paper10.png", "eval_reward_standard.png",
                 "success_by_ratio.png", "officeworld_eval_reward.png",
                 "officeworld_train_success.png",
                 "visits_SafariCar-v0_q-learning_uniform.png"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    data = json.loads((out / "comparisons.json").read_text())
    assert {(p["env_id"], p["algo"], p["base"]) for p in data["pairs"]} == {
        ("symseed/SafariCar-v0", "q-learning", "uniform"),
        ("symseed/OfficeWorld1-v0", "q-learning", "uniform")}
    assert all(c["verdict"] in (SUPPORTED, NOT_SUPPORTED, INCONCLUSIVE) for c in data["claims"])
    assert all(c["verdict"] in printed for c in data["claims"])
    md = (out / "report.md").read_text()
    assert "symseed commit" in md and "wall" in md


def test_report_of_a_folder_without_a_sweep_is_refused(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path)]) == 2
    assert "sweep.yaml" in capsys.readouterr().err


def _result(env: str, algo: str, p: float, seed: int, reward: float, success: float,
            distinct: int, train_reward: float, base: str = "uniform") -> dict[str, Any]:
    evals = [{"episode": ep, "step": ep * 10, "protocol": proto,
              "mean_reward": reward * ep / 100, "min_reward": 0.0, "max_reward": reward,
              "success_rate": success * ep / 100, "n": 10}
             for ep in (50, 100) for proto in ("paper10", "standard")]
    return {
        "schema": "symseed.run/1",
        "config": {"env_id": env, "algo": algo, "p_seed": p, "seed": seed, "episodes": 100,
                   "base": base},
        "versions": {"symseed": "0.1.0"}, "seeds": {"partitions": 3, "seeds": 60, "cache_key": "k"},
        "train": {"episode_reward": [train_reward] * 4, "episode_length": [5] * 4,
                  "episode_success": [True, False, False, True], "episode_start": [-1] * 4,
                  "episode_end_step": [5, 10, 15, 20]},
        "eval": evals,
        "visits": {"distinct": distinct, "max_freq": 9, "mean_freq": 2.0, "std_freq": 1.0},
        "summary": {"episodes": 4, "env_steps": 20, "wall_seconds": 1.0,
                    "mean_train_reward": train_reward, "max_train_reward": train_reward,
                    "train_success_rate": 0.5},
    }


def _table(cells: dict[tuple[Any, ...], tuple[list[float], list[float], list[int],
                                              list[float]]]) -> Any:
    """Crafted runs per (env, algo, p) or (env, algo, p, base) cell."""
    runs = []
    for key, (rew, succ, distinct, train) in cells.items():
        env, algo, p, base = (*key, "uniform")[:4]
        for s, (r, sc, d, t) in enumerate(zip(rew, succ, distinct, train, strict=True)):
            res = _result(env, algo, p, s, r, sc, d, t, base)
            runs.append((RunSpec(run_id(env, algo, p, s, base), res["config"]), res))
    return build_table("crafted", runs)


SAFARI, OW2, OW3 = "symseed/SafariCar-v0", "symseed/OfficeWorld2-v0", "symseed/OfficeWorld3-v0"
LOW, HIGH, SAME = [0.0, 1.0, 0.5, 0.2, 0.8], [10.0, 11.0, 10.5, 12.0, 11.2], [5.0] * 5


def test_claims_follow_the_intervals() -> None:
    s_lo, s_hi = [0.1, 0.2, 0.0, 0.1, 0.2], [0.9, 1.0, 0.8, 0.9, 1.0]
    t = _table({
        # CAT-RL on Safari: SymSeed visits fewer states, reaches more reward, a mixture wins
        (SAFARI, "cat-rl", 0.0): (LOW, s_lo, [900, 950, 920, 910, 940], LOW),
        (SAFARI, "cat-rl", 0.5): (HIGH, s_hi, [600, 620, 610, 630, 615], HIGH),
        (SAFARI, "cat-rl", 1.0): (HIGH, s_hi, [500, 520, 510, 530, 515], HIGH),
        # Office World 2: seeding changes nothing (identical results)
        (OW2, "cat-rl", 0.0): (SAME, [0.5] * 5, [50] * 5, SAME),
        (OW2, "cat-rl", 0.5): (SAME, [0.5] * 5, [50] * 5, SAME),
        (OW2, "cat-rl", 1.0): (SAME, [0.5] * 5, [50] * 5, SAME),
        # Office World 3: the mixture is worse than 0%
        (OW3, "cat-rl", 0.0): (HIGH, s_hi, [50] * 5, HIGH),
        (OW3, "cat-rl", 0.5): (LOW, s_lo, [50] * 5, LOW),
        (OW3, "cat-rl", 1.0): (LOW, s_lo, [50] * 5, LOW),
    })
    comps = {(c.env_id, c.algo): c for c in an.compare_all(t)}
    assert comps[(SAFARI, "cat-rl")].best == 0.5
    assert comps[(SAFARI, "cat-rl")].verdicts["final_reward_standard"] == SUPPORTED
    assert comps[(OW2, "cat-rl")].verdicts["final_reward_standard"] == NOT_SUPPORTED
    assert comps[(OW3, "cat-rl")].verdicts["final_reward_paper10"] == NOT_SUPPORTED
    claims = {c.key: c for c in an.claims(t)}
    assert claims["rq1_table1_uniform"].verdict == SUPPORTED
    # a mixture wins on Safari only: "everywhere" is contradicted by Office World 2 and 3
    assert claims["rq1_fig6_standard_uniform"].verdict == NOT_SUPPORTED
    assert claims["rq2_fig8_paper10_uniform"].verdict == NOT_SUPPORTED
    assert claims["rq3_fig9_10_uniform"].verdict == NOT_SUPPORTED
    assert any("SafariCar-v0 / cat-rl: supported" in e for e in claims["rq1_fig6_standard_uniform"].evidence)


def test_overlapping_intervals_are_inconclusive() -> None:
    noisy0, noisy1 = [0.0, 10.0, 5.0, 2.0, 8.0], [1.0, 11.0, 4.0, 3.0, 9.0]
    t = _table({(SAFARI, "q-learning", 0.0): (noisy0, [0.5] * 5, [10] * 5, noisy0),
                (SAFARI, "q-learning", 0.5): (noisy1, [0.5] * 5, [10] * 5, noisy1)})
    (c,) = an.compare_all(t)
    assert c.verdicts["final_reward_standard"] == INCONCLUSIVE
    claims = {k.key: k for k in an.claims(t)}
    assert claims["rq1_fig6_standard_uniform"].verdict == INCONCLUSIVE
    assert claims["rq1_table1_uniform"].verdict == INCONCLUSIVE  # no CAT-RL runs at 0% and 100%


def test_every_comparison_is_within_one_base() -> None:
    """The same mixture wins against the uniform base and loses against the standard base: each
    base's verdict comes from its own 0%."""
    t = _table({
        (SAFARI, "q-learning", 0.0, "uniform"): (LOW, [0.5] * 5, [10] * 5, LOW),
        (SAFARI, "q-learning", 0.5, "uniform"): (HIGH, [0.5] * 5, [10] * 5, HIGH),
        (SAFARI, "q-learning", 0.0, "standard"): ([20.0, 21.0, 22.0, 20.5, 21.5], [0.5] * 5,
                                                  [10] * 5, LOW),
        (SAFARI, "q-learning", 0.5, "standard"): (HIGH, [0.5] * 5, [10] * 5, HIGH),
    })
    comps = {(c.env_id, c.algo, c.base): c for c in an.compare_all(t)}
    assert set(comps) == {(SAFARI, "q-learning", "uniform"), (SAFARI, "q-learning", "standard")}
    assert comps[(SAFARI, "q-learning", "uniform")].verdicts["final_reward_standard"] == SUPPORTED
    assert comps[(SAFARI, "q-learning", "standard")].verdicts["final_reward_standard"] == \
        NOT_SUPPORTED
    claims = {c.key: c for c in an.claims(t)}
    assert claims["rq1_fig6_standard_uniform"].verdict == SUPPORTED
    assert claims["rq1_fig6_standard_standard"].verdict == NOT_SUPPORTED
    assert "base standard" in claims["rq1_fig6_standard_standard"].text


def test_time_to_success_counts_a_run_that_never_succeeds_past_the_budget() -> None:
    assert an.time_to([100, 200, 300], [0.0, 0.5, 1.0], lambda v: v > 0, 300) == 200.0
    assert an.time_to([100, 200, 300], [0.0, 0.5, 0.8], lambda v: v >= 0.9, 300) == 400.0


def test_an_independent_script_recomputes_the_comparisons(uninterrupted: Path,
                                                          tmp_path: Path) -> None:
    """tools/verify_comparisons.py (pyarrow and numpy only) gets every point estimate of
    comparisons.json from results.parquet, and catches a tampered one."""
    tool = Path(__file__).resolve().parents[2] / "tools" / "verify_comparisons.py"
    verify = import_file(tool, "verify_comparisons")
    out = tmp_path / "report"
    assert main(["report", str(uninterrupted), "--out", str(out)]) == 0
    checked, bad = verify.check(uninterrupted, out / "comparisons.json")
    assert bad == [] and checked >= 2 * 10 * 3
    data = json.loads((out / "comparisons.json").read_text())
    est = data["pairs"][0]["means"]["final_reward_standard"]["0.5"]
    est["value"] += 1.0
    (tmp_path / "tampered.json").write_text(json.dumps(data))
    checked, bad = verify.check(uninterrupted, tmp_path / "tampered.json")
    assert len(bad) >= 1 and "final_reward_standard p=0.5 mean" in bad[0]


def test_a_strategy_is_its_own_cell_against_its_base_0_percent() -> None:
    """Two strategies at the same ratio are never pooled: each has a cell holding the base's 0%
    runs as its reference, and each gets its own verdict."""
    runs = []
    for p, strategy, rew in ((0.0, "symseed", LOW), (0.5, "symseed", LOW),
                             (0.5, "fresh", HIGH)):
        for s, r in enumerate(rew):
            res = _result(SAFARI, "q-learning", p, s, r, 0.5, 10, r, "standard")
            if p > 0 and strategy != "symseed":
                res["config"]["strategy"] = strategy
            runs.append((RunSpec(run_id(SAFARI, "q-learning", p, s, "standard", strategy),
                                 res["config"]), res))
    t = build_table("crafted", runs)
    assert set(t.column("strategy").to_pylist()) == {"standard", "symseed", "fresh"}
    comps = {c.base: c for c in an.compare_all(t)}
    assert set(comps) == {"standard", "standard-fresh"}
    assert comps["standard"].verdicts["final_reward_standard"] == INCONCLUSIVE  # the same runs
    assert comps["standard-fresh"].verdicts["final_reward_standard"] == SUPPORTED
    assert comps["standard-fresh"].ratios == [0.0, 0.5]
    curves = an.eval_curves(t, SAFARI, "q-learning", "standard", "mean_reward",
                            "standard-fresh")
    assert set(curves) == {0.0, 0.5} and curves[0.5][1].shape[0] == 5
    headline = headline_table(list(comps.values()))
    assert "Base `standard-fresh`: the seeded episodes drawn by strategy `fresh`" in headline


@pytest.mark.parametrize("cell_base, says", [
    ("standard", "environment's own reset()"),
    ("uniform", "uniformly over the state bounds"),
    ("standard-fresh", "strategy `fresh`, the others from base `standard` (non-seeded episodes "
                       "start from the environment's own reset()); against base `standard` at 0%"),
    ("uniform-k-step+learning-progress", "strategy `k-step+learning-progress`, the others from "
                                         "base `uniform`"),
    ("custom", "custom"),
])
def test_a_cells_base_is_described_in_words(cell_base: str, says: str) -> None:
    """What a cell's base means, a strategy's cell included (the headline heads its tables
    with it, where it once repeated the label: "Base `standard-fresh`: standard-fresh.")."""
    assert says in an.base_text(cell_base)

def test_the_strategy_table_compares_every_strategy_with_both_bases_0_percent() -> None:
    from symseed.experiments.report import strategies_table

    runs = []
    for base, p, strategy, rew, succ in (
            ("uniform", 0.0, "symseed", HIGH, 0.9), ("standard", 0.0, "symseed", LOW, 0.1),
            ("standard", 0.5, "symseed", LOW, 0.1), ("standard", 0.5, "fresh", HIGH, 0.9)):
        for s, r in enumerate(rew):
            res = _result(SAFARI, "q-learning", p, s, r, succ + 0.01 * s, 10, r, base)
            if strategy != "symseed":
                res["config"]["strategy"] = strategy
            runs.append((RunSpec(run_id(SAFARI, "q-learning", p, s, base, strategy),
                                 res["config"]), res))
    rows = an.strategy_rows(an.cells(an.per_run(build_table("crafted", runs))))
    assert [(r.cell, r.p_seed) for r in rows] == [("standard", 0.0), ("standard", 0.5),
                                                  ("uniform", 0.0), ("standard-fresh", 0.5)]
    by = {(r.cell, r.p_seed): r for r in rows}
    d_base, d_unif = by[("standard-fresh", 0.5)].against["final_success_standard"]
    assert d_base is not None and d_base.low > 0  # fresh beats its base's 0%
    assert d_unif is not None and abs(d_unif.value) < 1e-9  # and ties the uniform base
    assert by[("standard", 0.0)].against["final_success_standard"][0] is None
    assert by[("uniform", 0.0)].against["final_success_standard"] == (None, None)
    md = strategies_table(rows)
    assert md.count("\n| Safari") == 4 and "standard-fresh" in md and "inconclusive" in md
    assert strategies_table(an.strategy_rows(an.cells(an.per_run(_table(
        {(SAFARI, "q-learning", 0.0): (LOW, [0.5] * 5, [10] * 5, LOW)}))))) == ""
