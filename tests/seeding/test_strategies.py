"""Seeding strategies beyond the paper's: fresh states, k-step schedules, learning progress."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from symseed.envs import is_terminal, state_spec, terminal_test
from symseed.errors import UsageError
from symseed.seeding import SeedSet, StartDistribution
from symseed.seeding.make import region_of
from symseed.seeding.strategies import (
    OPTIONS,
    STRATEGIES,
    LearningProgress,
    SeededStarts,
    parse_strategy,
    strategy_label,
)

SAFARI = "symseed/SafariCar-v0"


def test_every_name_parses_to_itself_with_its_defaults():
    for name in STRATEGIES:
        s = parse_strategy(name)
        assert s.name == name
        if "learning-progress" in name:
            assert s.options["temperature"] == 0.1 and s.options["staleness"] == 0.1
        if name.startswith("k-step"):
            assert s.options["schedule"] == "expand" and s.options["window"] == 50
    assert parse_strategy("symseed").options == {}
    assert not parse_strategy("fresh").adaptive and parse_strategy("k-step").adaptive
    assert not parse_strategy("k-step", {"schedule": "fixed"}).adaptive


@pytest.mark.parametrize("name, options, says", [
    ("greedy", {}, "unknown strategy 'greedy'"),
    ("fresh", {"window": 10}, "applies to k-step, not to strategy 'fresh'"),
    ("k-step", {"expand_at": 1.5}, "expand_at: the success rate"),
    ("k-step", {"window": 2.5}, "window"),
    ("learning-progress", {"temperature": 0}, "temperature"),
    ("learning-progress", {"tempo": 1}, "unknown strategy option 'tempo'"),
    ("learning-progress", {"score": "value"}, "score: what ranks a task"),
    ("fresh", {"score": "td-error"}, "applies to learning-progress, not to strategy 'fresh'"),
])
def test_bad_names_and_options_are_refused_by_name(name, options, says):
    with pytest.raises(UsageError, match=says):
        parse_strategy(name, options)


def test_options_document_their_strategies():
    assert set(OPTIONS) == {"schedule", "expand_at", "window", "expand_by", "temperature",
                            "staleness", "score", "fast", "slow", "period", "new_starts", "walk_steps", "r_min",
                            "r_max", "replay", "bandit_block", "bandit_explore",
                            "bandit_temperature", "bandit_rate"}
    text = (Path(__file__).parents[2] / "docs/strategies.md").read_text()
    assert all(f"`{k}`" in text for k in OPTIONS), "docs/strategies.md lists every option"


def _seeded(seeds, name, **options):
    spec = state_spec(SAFARI)
    return SeededStarts(parse_strategy(name, options), seeds, spec.names, spec.integer,
                        terminal_test(SAFARI))


def test_fresh_states_lie_in_their_partition_and_are_new(safari_seeds):
    starts = _seeded(safari_seeds, "fresh")
    rng = np.random.default_rng(0)
    part = safari_seeds.partitioning
    by_id = {p.id: p for p in part.partitions}
    fixed = {tuple(float(v) for v in s.state.values()) for s in safari_seeds.seeds}
    spec = state_spec(SAFARI)
    drawn: dict[int, list[tuple]] = {}
    for _ in range(3000):
        state, pid, task = starts.draw(rng)
        assert starts.tasks[task].partition == pid
        drawn.setdefault(pid, []).append(state)
    assert set(drawn) == set(starts.partitions)
    new = 0
    for pid, states in drawn.items():
        region = region_of(part, by_id[pid])
        x = np.array(states, dtype=float)
        assert np.all((x >= spec.low) & (x <= spec.high))
        assert not any(is_terminal(SAFARI, s) for s in states)
        if not region.zero_measure:
            assert region.accept(x).all(), f"a fresh state outside partition {pid}"
        new += sum(s not in fixed for s in states)
    # wide partitions give a new state at (almost) every draw, not one of the fixed seeds
    assert new > 0.5 * 3000


def test_fresh_draws_are_reproducible(safari_seeds):
    a, b = _seeded(safari_seeds, "fresh"), _seeded(safari_seeds, "fresh")
    ra, rb = np.random.default_rng(7), np.random.default_rng(7)
    assert [a.draw(ra) for _ in range(500)] == [b.draw(rb) for _ in range(500)]


def test_learning_progress_tries_every_task_then_prefers_the_one_still_changing():
    lp = LearningProgress(3, parse_strategy("learning-progress").options)
    rng = np.random.default_rng(0)
    eligible = np.arange(3)
    assert sorted(lp.pick(eligible, rng) for _ in range(3)) == [0, 1, 2]
    for t in range(200):  # task 0: always succeeds from the start; task 1: starts to succeed
        lp.observe(0, True)
        lp.observe(1, t > 150)
        lp.observe(2, False)
    picks = np.bincount([lp.pick(eligible, rng) for _ in range(2000)], minlength=3)
    assert picks[1] > 0.8 * picks.sum()
    assert picks[0] > 0 and picks[2] > 0  # staleness keeps the others in play


def _kstep_seeds(seeds: SeedSet) -> SeedSet:
    """A stand-in k-step set: depth 1 for the even partitions' seeds, 2 for the odd ones."""
    out = [dataclasses.replace(s, k=1 + s.partition % 2, plan=({"a": 0},) * (1 + s.partition % 2),
                               path=(s.partition,) * (1 + s.partition % 2))
           for s in seeds.seeds]
    return SeedSet(seeds.partitioning, tuple(out), seeds.env_id, seeds.sampler)


def test_k_step_opens_the_next_depth_when_the_deepest_is_mastered(safari_seeds):
    starts = _seeded(_kstep_seeds(safari_seeds), "k-step", window=20, expand_at=0.5)
    rng = np.random.default_rng(0)
    assert starts.depth == 1 and starts.max_depth == 2
    tasks = [starts.draw(rng)[2] for _ in range(200)]
    assert {starts.tasks[t].depth for t in tasks} == {1}
    starts.observe(np.array(tasks[:19]), np.ones(19, dtype=bool))
    assert starts.depth == 1  # 19 of a window of 20
    starts.observe(np.array(tasks[19:29]), np.r_[np.ones(1), np.zeros(9)].astype(bool))
    assert starts.depth == 2 and starts.expansions == [(20, 2)]
    deep = {starts.tasks[starts.draw(rng)[2]].depth for _ in range(400)}
    assert deep == {1, 2}


def test_k_step_fixed_schedule_opens_every_depth_at_once(safari_seeds):
    starts = _seeded(_kstep_seeds(safari_seeds), "k-step", schedule="fixed")
    rng = np.random.default_rng(1)
    assert {starts.tasks[starts.draw(rng)[2]].depth for _ in range(300)} == {1, 2}


def test_k_step_refuses_a_seed_set_without_depths(safari_seeds):
    with pytest.raises(UsageError, match="needs a k-step seed file"):
        _seeded(safari_seeds, "k-step")


def test_the_paper_strategy_draws_exactly_as_before(safari_seeds):
    a = StartDistribution(SAFARI, safari_seeds, 0.5)
    b = StartDistribution(SAFARI, safari_seeds, 0.5, strategy="symseed")
    ra, rb = np.random.default_rng(3), np.random.default_rng(3)
    assert [a.sample(ra) for _ in range(300)] == [b.sample_task(rb)[:2] for _ in range(300)]
    assert a.seeded is None and not a.adaptive


def test_the_base_share_is_the_same_for_every_strategy(safari_seeds):
    for name in ("fresh", "learning-progress"):
        d = StartDistribution(SAFARI, safari_seeds, 0.3, base="uniform", strategy=name)
        rng = np.random.default_rng(5)
        sources = [d.sample_task(rng)[1] for _ in range(4000)]
        share = sum(s == "uniform" for s in sources) / len(sources)
        assert abs(share - 0.7) < 0.03


class _Line:
    """A reversible toy: x moves by -0.1 or +0.1, terminal past 1.0."""

    n_actions = 2

    def step(self, states, actions, rng):
        nxt = states + np.where(actions[:, None] == 1, 0.1, -0.1)
        term = nxt[:, 0] >= 1.0
        return nxt, term.astype(float), term, term


def _rc(goals, **options):
    from symseed.seeding.strategies import ReverseCurriculum

    opts = parse_strategy("reverse-curriculum", options).options
    return ReverseCurriculum(goals, _Line(), opts, lambda s: s[0] >= 1.0, [False])


def test_reverse_curriculum_walks_away_from_the_goal_and_keeps_good_starts():
    rc = _rc([((0.95,), 7)], period=10, new_starts=20, walk_steps=5)
    rng = np.random.default_rng(0)
    for _ in range(200):
        state, origin, i = rc.draw(rng)
        assert origin == 7 and not state[0] >= 1.0
        rc.observe(i, state[0] > 0.6, rng)  # the learner masters starts near the goal only
    assert rc.generations >= 5
    assert min(s[0] for s in rc.states) < 0.6  # starts spread away from the goal
    # good starts (success in [0.1, 0.9]) seed the next generation; none is terminal
    assert all(not s[0] >= 1.0 for s in rc.states)


def test_reverse_curriculum_is_stuck_where_forward_walks_only_reach_the_goal(safari_seeds):
    """On Safari Car every random walk from a state one step before the summit ends on the
    summit: no start is generated (the black-box baseline needs walks that move away)."""
    from symseed.agents.dynamics import vec_dynamics
    from symseed.seeding.strategies import ReverseCurriculum

    opts = parse_strategy("reverse-curriculum", {"period": 5}).options
    goal = (2.3842837799408167, 0.06217968749999996)  # a k = 1 seed of the k-step file
    rc = ReverseCurriculum([(goal, 0)], vec_dynamics(SAFARI, {}), opts, terminal_test(SAFARI),
                           [False, False])
    rng = np.random.default_rng(0)
    for _ in range(50):
        rc.observe(rc.draw(rng)[2], True, rng)
    assert rc.generations == 0 and rc.states == [goal]


def test_reverse_curriculum_needs_dynamics_and_goal_states(safari_seeds):
    with pytest.raises(UsageError, match="walks the environment.s dynamics"):
        _seeded(safari_seeds, "reverse-curriculum")


def test_the_wrapper_draws_a_strategy_on_every_reset(safari_seeds):
    import gymnasium as gym

    from symseed.envs import get_state
    from symseed.seeding import SymSeedReset

    env = SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=1.0, strategy="fresh")
    env.reset(seed=0)
    starts = {tuple(get_state(env))}
    for _ in range(200):
        _, info = env.reset()
        assert isinstance(info["symseed"], int)
        starts.add(tuple(get_state(env)))
    assert len(starts) > 150  # fresh states, not a few fixed seeds
    with pytest.raises(UsageError, match="unknown strategy"):
        SymSeedReset(gym.make(SAFARI), safari_seeds, p_seed=1.0, strategy="sideways")


# -- the ratio bandit (+bandit) -------------------------------------------------------------

def _bandit(**options):
    from symseed.seeding.ratio import RatioBandit

    return RatioBandit(0.5, parse_strategy("symseed+bandit", options).options)


def test_bandit_names_parse_and_are_adaptive():
    s = parse_strategy("fresh+learning-progress+bandit", {"bandit_block": 20, "temperature": 0.2})
    assert (s.states, s.learning_progress, s.bandit) == ("fresh", True, True)
    assert s.name == "fresh+learning-progress+bandit" and s.adaptive
    assert s.options["bandit_explore"] == 0.1 and s.options["bandit_block"] == 20
    with pytest.raises(UsageError, match="applies to bandit, not to strategy 'fresh'"):
        parse_strategy("fresh", {"bandit_block": 20})
    with pytest.raises(UsageError, match="bandit_temperature"):
        parse_strategy("symseed+bandit", {"bandit_temperature": 0})


def test_bandit_keeps_the_first_ratio_for_a_block_then_draws_arms():
    from symseed.seeding.ratio import ARMS

    b = _bandit(bandit_block=10)
    rng = np.random.default_rng(0)
    assert b.use(rng) == 0.5
    b.observe(np.ones(9, bool), np.zeros(9, bool))
    assert b.p == 0.5 and b.blocks == 0
    b.observe(np.ones(1, bool), np.zeros(1, bool))
    assert b.blocks == 1 and b.p in ARMS and b.pulls.sum() == 1


def test_bandit_prefers_the_ratio_under_which_the_base_improves():
    """A toy learner whose base success is 0.7 in a block at ratio 0.3 and 0.3 at any other:
    moving to 0.3 is the only progress, and the bandit comes to pull 0.3 most."""
    from symseed.seeding.ratio import ARMS

    b = _bandit(bandit_block=100)
    rng = np.random.default_rng(1)
    for _ in range(300):
        p = b.use(rng)
        from_base = rng.random(100) >= p
        b.observe(from_base, rng.random(100) < (0.7 if p == 0.3 else 0.3))
    best = ARMS.index(0.3)
    assert int(np.argmax(b.pulls)) == best
    assert b.pulls[best] > 2 * np.delete(b.pulls, best).max()
    assert b.probabilities()[best] > 0.5


def test_bandit_draws_are_reproducible_and_reported(safari_seeds):
    def run():
        d = StartDistribution(SAFARI, safari_seeds, 0.5, base="uniform",
                              strategy="symseed+bandit", strategy_options={"bandit_block": 20})
        rng = np.random.default_rng(7)
        out = []
        for _ in range(200):
            out.append(d.sample_task(rng))
            d.observe(np.array([out[-1][2]]), np.array([rng.random() < 0.5]))
        return out, d.stats()

    (a, sa), (b, sb) = run(), run()
    assert a == b and sa == sb
    assert sa["strategy"] == "symseed+bandit" and sa["ratio_blocks"] == 10
    assert sum(sa["ratio_pulls"]) == 10


def _gapped_seeds(seeds: SeedSet) -> SeedSet:
    """A stand-in deep file: depths 1, 3, 4 and 7 (by partition), none at 2, 5 or 6."""
    depth_of = {0: 1, 1: 3, 2: 4, 3: 7}
    out = []
    for s in seeds.seeds:
        k = depth_of[s.partition % 4]
        out.append(dataclasses.replace(s, k=k, plan=({"a": 0},) * k, path=(s.partition,) * k))
    return SeedSet(seeds.partitioning, tuple(out), seeds.env_id, seeds.sampler)


def test_k_step_expands_by_groups_of_present_depths(safari_seeds):
    starts = _seeded(_gapped_seeds(safari_seeds), "k-step", window=10, expand_at=0.5,
                     expand_by=2)
    rng = np.random.default_rng(0)
    assert starts.present == [1, 3, 4, 7] and starts.depth == 3
    tasks = np.array([starts.draw(rng)[2] for _ in range(400)])
    assert {starts.tasks[t].depth for t in tasks} == {1, 3}
    starts.observe(tasks[:9], np.ones(9, dtype=bool))
    assert starts.depth == 3  # 9 of a window of 10, episodes of depths 1 and 3 both counted
    starts.observe(tasks[9:10], np.ones(1, dtype=bool))
    assert starts.depth == 7 and starts.expansions == [(10, 7)]
    assert {starts.tasks[starts.draw(rng)[2]].depth for _ in range(800)} == {1, 3, 4, 7}


def test_k_step_expand_by_one_steps_over_absent_depths(safari_seeds):
    starts = _seeded(_gapped_seeds(safari_seeds), "k-step", window=4, expand_at=1.0)
    rng = np.random.default_rng(2)
    opened = [starts.depth]
    for _ in range(3):
        group = [i for i in range(len(starts.tasks)) if starts.tasks[i].depth == starts.depth]
        starts.observe(np.array(group[:4] * 4)[:4], np.ones(4, dtype=bool))
        opened.append(starts.depth)
    assert opened == [1, 3, 4, 7]
    failing = _seeded(_gapped_seeds(safari_seeds), "k-step", window=4, expand_at=1.0)
    depth1 = [i for i in range(len(failing.tasks)) if failing.tasks[i].depth == 1][:4]
    failing.observe(np.array(depth1), np.array([True, True, True, False]))
    assert failing.depth == 1 and {failing.tasks[failing.draw(rng)[2]].depth
                                   for _ in range(100)} == {1}


#: the draws below on the committed k <= 5 file, as the code before ``expand_by`` and the
#: skipping of absent depths made them (computed with it): a gap-free file, ``expand_by`` 1
K5_DRAWS_SHA256 = "ad2aa417a3f305e5f3558d11e8aa19bb37eb180bf7dea5e5ba11a687c5432566"


def test_k_step_draws_on_the_committed_file_are_as_before():
    seeds = SeedSet.load(Path(__file__).parents[2] / "docs/results/beyond/safari_k5_seeds.json")
    out: list[object] = []
    for name, opts in (("k-step", {"window": 10, "expand_at": 0.3}),
                       ("k-step+learning-progress", {"window": 10})):
        starts = _seeded(seeds, name, **opts)
        rng, obs = np.random.default_rng(7), np.random.default_rng(8)
        for _ in range(1500):
            s, pid, i = starts.draw(rng)
            out.append([list(s), pid, i])
            starts.observe(np.array([i]), np.array([obs.random() < 0.3 + 0.1 * starts.depth]))
        out.append(starts.expansions)
    assert len(out[-1]) == 4  # the schedule went through every depth
    assert hashlib.sha256(json.dumps(out).encode()).hexdigest() == K5_DRAWS_SHA256


def test_td_error_score_prefers_the_task_whose_values_still_move():
    lp = LearningProgress(3, parse_strategy("learning-progress", {"score": "td-error"}).options)
    rng = np.random.default_rng(0)
    eligible = np.arange(3)
    assert sorted(lp.pick(eligible, rng) for _ in range(3)) == [0, 1, 2]
    lp.observe(0, True, 0.5)  # the first episode sets the score; success plays no part
    lp.observe(1, False, 2.0)
    lp.observe(2, True, 1.0)
    lp.observe(2, True, float("nan"))  # an episode without an update leaves the score
    assert lp.scores().tolist() == [0.5, 2.0, 1.0]
    lp.observe(1, False, 0.0)  # then a moving average at rate fast (0.1)
    assert lp.scores()[1] == pytest.approx(1.8)
    picks = np.bincount([lp.pick(eligible, rng) for _ in range(2000)], minlength=3)
    assert picks[1] > 0.8 * picks.sum() and picks[0] > 0 and picks[2] > 0


def test_td_error_score_needs_each_episodes_td_error(safari_seeds):
    starts = _seeded(safari_seeds, "learning-progress", score="td-error")
    i = starts.draw(np.random.default_rng(0))[2]
    with pytest.raises(UsageError, match=r"needs each episode's TD error: observe\(tasks, "
                                         r"successes, td_errors\).*or use score 'success'"):
        starts.observe(np.array([i]), np.array([True]))


def test_strategy_labels_name_a_non_default_score_only():
    assert strategy_label("learning-progress") == "learning-progress"
    assert strategy_label("learning-progress", {"score": "success"}) == "learning-progress"
    assert strategy_label("fresh+learning-progress", {"score": "td-error", "fast": 0.2}) == \
        "fresh+learning-progress@td-error"
    assert parse_strategy("learning-progress", {"score": "td-error"}).label == \
        "learning-progress@td-error"


#: learning-progress draws on the committed k <= 5 file (its partitions), as the code before
#: option ``score`` made them (computed with it): the default score changes nothing
LP_DRAWS_SHA256 = "e04ae55de34d1375695c31e7130e8e01feb1095ecef2b7605d8b27c9b53549fc"
#: the same draws scored by TD error (told a stand-in TD error per episode)
LP_TD_DRAWS_SHA256 = "6245724fe64e00289f661290805522a06f492d4019a6f2edddb15ac90ca975dd"


def _lp_draws(score: str | None) -> str:
    seeds = SeedSet.load(Path(__file__).parents[2] / "docs/results/beyond/safari_k5_seeds.json")
    out: list[object] = []
    starts = _seeded(seeds, "learning-progress", **({} if score is None else {"score": score}))
    rng, obs = np.random.default_rng(7), np.random.default_rng(8)
    for _ in range(400):
        s, pid, i = starts.draw(rng)
        out.append([list(s), pid, i])
        ok = obs.random() < 0.5
        if score is None:
            starts.observe(np.array([i]), np.array([ok]))
        else:
            starts.observe(np.array([i]), np.array([ok]), np.array([abs(s[0]) + float(ok)]))
    return hashlib.sha256(json.dumps(out).encode()).hexdigest()


def test_learning_progress_draws_on_the_committed_file_are_as_before():
    assert _lp_draws(None) == LP_DRAWS_SHA256


def test_the_td_error_score_changes_the_draws():
    assert _lp_draws("td-error") == LP_TD_DRAWS_SHA256 != LP_DRAWS_SHA256
