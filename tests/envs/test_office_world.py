"""Office Worlds: walls and doors, pickups, deliveries, the slip, and the shortest deliveries."""

from __future__ import annotations

import re
from collections import deque

import gymnasium as gym
import numpy as np
import pytest

import symseed  # noqa: F401
from symseed.envs import get_state, office_world, set_state
from symseed.envs.office_world import DOWN, LEFT, RIGHT, UP, move

IDS = ["symseed/OfficeWorld1-v0", "symseed/OfficeWorld2-v0", "symseed/OfficeWorld3-v0"]


def _step(env_id, state, action):
    env = gym.make(env_id, slip=0.0)
    env.reset(options={"state": state})
    _, reward, terminated, _, info = env.step(action)
    return get_state(env), reward, terminated, info["is_success"]


# -- walls and doors (hand-checked cells) ------------------------------------------------------


@pytest.mark.parametrize(
    ("cell", "action", "expected"),
    [
        ((4, 4), UP, (3, 4)),  # inside a room
        ((4, 4), DOWN, (5, 4)),
        ((4, 4), LEFT, (4, 3)),
        ((4, 4), RIGHT, (4, 5)),
        ((3, 5), UP, (3, 5)),  # top row of a room, not the door column: wall
        ((3, 4), UP, (2, 4)),  # door between room rows 0 and 1, room column 1
        ((5, 3), DOWN, (5, 3)),  # bottom row, not the door column
        ((5, 4), DOWN, (6, 4)),  # door
        ((4, 3), LEFT, (4, 2)),  # door in the middle of the left wall
        ((3, 3), LEFT, (3, 3)),  # wall
        ((4, 5), RIGHT, (4, 6)),  # door
        ((5, 5), RIGHT, (5, 5)),  # wall
        ((0, 4), UP, (0, 4)),  # grid edge
        ((26, 4), DOWN, (26, 4)),
        ((13, 0), LEFT, (13, 0)),  # grid edge at a door row
        ((13, 26), RIGHT, (13, 26)),
    ],
)
def test_moves(cell, action, expected):
    assert move(*cell, action) == expected


def test_corner_rooms_have_a_single_door_each():
    """The vertical doors of the four corner rooms are closed; their side doors are open."""
    closed = [((2, 1), DOWN), ((3, 1), UP), ((2, 25), DOWN), ((3, 25), UP),
              ((23, 1), DOWN), ((24, 1), UP), ((23, 25), DOWN), ((24, 25), UP)]
    for cell, action in closed:
        assert move(*cell, action) == cell
    open_ = [((1, 2), RIGHT, (1, 3)), ((1, 24), LEFT, (1, 23)),
             ((25, 2), RIGHT, (25, 3)), ((25, 24), LEFT, (25, 23))]
    for cell, action, target in open_:
        assert move(*cell, action) == target
    # the neighbouring rooms keep their vertical doors
    assert move(2, 4, DOWN) == (3, 4) and move(23, 22, DOWN) == (24, 22)


def _doors():
    """Every pair of adjacent cells in different rooms that a move connects."""
    pairs = set()
    for r in range(27):
        for c in range(27):
            for a in range(4):
                r2, c2 = move(r, c, a)
                if (r // 3, c // 3) != (r2 // 3, c2 // 3):
                    pairs.add(frozenset({(r, c), (r2, c2)}))
    return pairs


def test_the_walls_have_doors_in_their_middle_only():
    doors = _doors()
    # 9 x 9 rooms: 2 * 9 * 8 = 144 walls between rooms, minus the 4 closed corner doors
    assert len(doors) == 140
    for pair in doors:
        (r1, c1), (r2, c2) = sorted(pair)
        assert (r1 == r2 and r1 % 3 == 1 and c1 % 3 == 2) or (c1 == c2 and c1 % 3 == 1 and r1 % 3 == 2)
    # moves are symmetric: a door works both ways
    for r in range(27):
        for c in range(27):
            for a, back in ((UP, DOWN), (DOWN, UP), (LEFT, RIGHT), (RIGHT, LEFT)):
                target = move(r, c, a)
                if target != (r, c):
                    assert move(*target, back) == (r, c)


def test_bad_action_is_refused():
    env = gym.make("symseed/OfficeWorld1-v0", slip=0.0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"OfficeWorld1-v0: action 4 is not in Discrete\(4\)"):
        env.step(4)
    with pytest.raises(ValueError, match="is not an integer"):
        env.step(1.0)


# -- pickups and deliveries --------------------------------------------------------------------


@pytest.mark.parametrize(("world", "state", "action", "expected"), [
    pytest.param(0, (2, 1, 0, 0), DOWN, ((2, 1, 0, 0), 0.0, False, False),
                 id="blocked-move-into-a-wall-from-the-start"),
    pytest.param(0, (7, 12, 0, 0), UP, ((6, 12, 1, 0), 0.0, False, False), id="coffee-pickup"),
    pytest.param(0, (10, 7, 1, 0), RIGHT, ((10, 8, 1, 1), 0.0, False, False), id="mail-pickup"),
    pytest.param(0, (6, 12, 1, 1), RIGHT, ((6, 13, 1, 1), 0.0, False, False),
                 id="picked-up-items-stay-picked-up"),
    pytest.param(0, (16, 18, 1, 1), UP, ((15, 18, 1, 1), 1000.0, True, True),
                 id="delivery-in-office-world-1"),
    pytest.param(0, (16, 18, 1, 0), UP, ((15, 18, 1, 0), 0.0, False, False),
                 id="no-delivery-without-the-mail"),
    pytest.param(0, (16, 18, 0, 1), UP, ((15, 18, 0, 1), 0.0, False, False),
                 id="no-delivery-without-the-coffee"),
    # the office cell is reached from the left only through a wall: blocked
    pytest.param(0, (15, 17, 1, 1), RIGHT, ((15, 17, 1, 1), 0.0, False, False),
                 id="office-walled-on-its-left"),
    pytest.param(1, (26, 25, 1, 1), RIGHT, ((26, 26, 1, 1), 1000.0, True, True),
                 id="office-world-2-delivers-at-the-far-corner"),
    pytest.param(1, (16, 18, 1, 1), UP, ((15, 18, 1, 1), 0.0, False, False),
                 id="office-world-2-has-no-office-at-world-1s"),
    pytest.param(2, (16, 18, 1, 1), UP, ((15, 18, 1, 1), 100.0, True, False),
                 id="office-world-3-local-office"),
    pytest.param(2, (26, 25, 1, 1), RIGHT, ((26, 26, 1, 1), 1000.0, True, True),
                 id="office-world-3-global-office"),
])
def test_pickups_and_deliveries(world, state, action, expected):
    assert _step(IDS[world], state, action) == expected


def test_default_start():
    env = gym.make(IDS[0])
    env.reset(seed=5)
    assert get_state(env) == (2, 1, 0, 0) and office_world.START == (2, 1, 0, 0)


# -- shortest deliveries (BFS over the environment's own step) ---------------------------------


def _bfs(env_id):
    """Shortest deterministic delivery from the start, per delivery reward, and all distances."""
    env = gym.make(env_id, slip=0.0)
    start, _ = env.reset(seed=0)
    start = get_state(env)
    dist = {start: 0}
    queue = deque([start])
    deliveries: dict[float, int] = {}
    while queue:
        state = queue.popleft()
        for action in range(4):
            set_state(env, state)
            _, reward, terminated, _, _ = env.step(action)
            if terminated:
                deliveries.setdefault(reward, dist[state] + 1)
                continue
            nxt = get_state(env)
            if nxt not in dist:
                dist[nxt] = dist[state] + 1
                queue.append(nxt)
    return deliveries, dist


def _documented_steps(env_id):
    doc = gym.make(env_id).unwrapped.__doc__
    match = re.search(r"shortest\s+deterministic\s+delivery\s+\(slip=0\)\s+from\s+the\s+start\s+"
                      r"takes\s+(\d+)\s+steps", doc)
    assert match, "the docstring states the shortest delivery"
    return int(match.group(1))


@pytest.mark.parametrize(
    ("env_id", "expected"),
    [(IDS[0], {1000.0: 42}), (IDS[1], {1000.0: 59}), (IDS[2], {1000.0: 59, 100.0: 42})],
)
def test_shortest_delivery_matches_the_docstring(env_id, expected):
    deliveries, _ = _bfs(env_id)
    assert deliveries == expected
    env = gym.make(env_id).unwrapped
    assert _documented_steps(env_id) == env.SHORTEST_DELIVERY_STEPS == deliveries[1000.0]
    if 100.0 in deliveries:
        assert deliveries[100.0] == env.SHORTEST_LOCAL_DELIVERY_STEPS
        assert "42 steps to the near one" in env.__doc__


def test_the_office_of_world_2_is_farthest_from_the_start():
    dist = {(2, 1): 0}
    queue = deque([(2, 1)])
    while queue:
        cell = queue.popleft()
        for a in range(4):
            nxt = move(*cell, a)
            if nxt not in dist:
                dist[nxt] = dist[cell] + 1
                queue.append(nxt)
    assert len(dist) == 27 * 27  # every cell is reachable
    farthest = max(dist.values())
    assert farthest == 51
    assert sorted(c for c, d in dist.items() if d == farthest) == [(24, 26), (26, 26)]
    assert symseed.envs.office_world_2.OFFICE == (26, 26)


# -- the slip ----------------------------------------------------------------------------------


def test_slip_zero_is_deterministic():
    env = gym.make(IDS[0], slip=0.0)
    env.reset(seed=0)
    for _ in range(200):
        set_state(env, (4, 4, 0, 0))
        _, _, _, _, info = env.step(RIGHT)
        assert get_state(env) == (4, 5, 0, 0) and info["action"] == RIGHT


@pytest.mark.parametrize(("action", "perpendicular"), [(UP, {LEFT, RIGHT}), (DOWN, {LEFT, RIGHT}),
                                                       (LEFT, {UP, DOWN}), (RIGHT, {UP, DOWN})])
def test_slip_replaces_the_action_by_a_perpendicular_one(action, perpendicular):
    env = gym.make(IDS[0])  # default slip 0.2
    env.reset(seed=1)
    counts: dict[int, int] = {}
    n = 4000
    for _ in range(n):
        set_state(env, (4, 4, 0, 0))
        _, _, _, _, info = env.step(action)
        applied = info["action"]
        counts[applied] = counts.get(applied, 0) + 1
        assert get_state(env)[:2] == move(4, 4, applied)
    assert set(counts) == {action} | perpendicular
    assert counts[action] / n == pytest.approx(0.8, abs=0.03)
    for other in perpendicular:
        assert counts[other] / n == pytest.approx(0.1, abs=0.02)


def test_slip_is_drawn_from_the_env_rng():
    def actions(seed):
        env = gym.make(IDS[2], slip=0.5)
        env.reset(seed=seed)
        return [env.step(UP)[4]["action"] for _ in range(50)]

    assert actions(3) == actions(3)
    assert actions(3) != actions(4)


def test_observation_is_the_state_as_float32():
    env = gym.make(IDS[0], slip=0.0)
    obs, _ = env.reset(options={"state": (7, 8, 1, 0)})
    assert obs.dtype == np.float32 and obs.tolist() == [7.0, 8.0, 1.0, 0.0]
