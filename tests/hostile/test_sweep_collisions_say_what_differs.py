"""Hostile: two grid entries that produce the same run id with different configurations are
refused, but the line told a user who had done just that to "give each (env, algo) pair one grid
entry per strategy": a ``k-step`` entry (it needs ``seeds_file``) beside a ``fresh`` one
collides at 0%, whose run is the base's whatever the strategy, and two option sets of one
strategy collide at every ratio (run ids name the strategy, not its options). The line now
names the field that differs, both values, and the fix that applies."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from symseed.experiments import SweepConfig, expand
from symseed.experiments.config import SweepConfigError

SAFARI = "symseed/SafariCar-v0"
#: a real k-step file of that environment: a sweep reads its seed files when it loads
K_STEP = str(Path(__file__).parents[2] / "docs/results/beyond/safari_k5_seeds.json")


def _sweep(entries: list[dict[str, Any]], p_seeds: list[float]) -> SweepConfig:
    """The sweep (loading it expands it: a collision is refused at load)."""
    return SweepConfig.from_dict({
        "name": "clash", "runs": 1, "p_seeds": p_seeds,
        "defaults": {"episodes": 64, "eval_every": 64},
        "grid": [{"envs": [SAFARI], "algos": ["q-learning"], **e} for e in entries]})


def _refusal(entries: list[dict[str, Any]], p_seeds: list[float]) -> str:
    with pytest.raises(SweepConfigError) as e:
        _sweep(entries, p_seeds)
    return str(e.value)


def test_a_zero_percent_collision_says_to_list_it_once() -> None:
    seeds = K_STEP
    line = _refusal([{"strategy": "fresh"}, {"strategy": "k-step", "seeds_file": seeds}],
                    [0.0, 0.5])
    assert line == (
        f"grid[1]: run symseed-SafariCar-v0__q-learning__uniform__p0.0__s0 is also produced by "
        f"grid[0] with another configuration (seeds_file {seeds!r} here, None there); list 0.0 "
        "in the p_seeds of one of the entries only")
    fixed = _sweep([{"strategy": "fresh"},
                    {"strategy": "k-step", "seeds_file": seeds, "p_seeds": [0.5]}], [0.0, 0.5])
    assert len(expand(fixed)) == 3


def test_two_option_sets_of_one_strategy_say_so() -> None:
    seeds = K_STEP
    line = _refusal([{"strategy": "k-step", "seeds_file": seeds},
                     {"strategy": "k-step", "seeds_file": seeds,
                      "strategy_options": {"expand_at": 0.9}}], [0.5])
    assert "(strategy_options {'expand_at': 0.9} here, {} there); run ids name a strategy, " \
           "not its options: give the other options a sweep of their own" in line


def test_other_collisions_keep_the_general_advice() -> None:
    line = _refusal([{}, {"episodes": 128}], [0.5])
    assert "(episodes 128 here, 64 there); give each (env, algo) pair one grid entry per " \
           "strategy" in line
