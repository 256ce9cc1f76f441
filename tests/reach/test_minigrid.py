"""An unmodified MiniGrid environment (``pip install minigrid``, the ``test`` extra), state
``agent_pos`` and ``agent_dir``: its step builds the agent's 7x7 view by slicing the grid around
the agent (``Grid.get`` with its bound assertions at every cell), so every (cell, direction,
action) is a path of its own. Both modes give the same partitions, and every input of the box is
classified into the partition whose returns the real environment's step gives."""

from __future__ import annotations

import itertools

import gymnasium as gym
import minigrid  # noqa: F401  (a test dependency: registers the MiniGrid environments)
import numpy as np
import pytest
from test_enumeration import same_partitions

import symseed

ENV = "minigrid:MiniGrid-Empty-5x5-v0"
ATTRS = "agent_pos,agent_dir"
#: the 3x3 cells inside the walls, every direction
BOX = {"agent_pos[0]": range(1, 4), "agent_pos[1]": range(1, 4), "agent_dir": range(0, 4)}


def real_step(x: int, y: int, d: int, a: int):
    u = gym.make("MiniGrid-Empty-5x5-v0").unwrapped
    u.reset(seed=0)
    u.agent_pos, u.agent_dir = (x, y), d
    return u.step(a)


def same_returns(got, want) -> bool:
    (obs, *rest), (wobs, *wrest) = got, want
    return (np.array_equal(obs["image"], wobs["image"]) and obs["direction"] == wobs["direction"]
            and obs["mission"] == wobs["mission"] and list(rest) == list(wrest))


def every_input_classified(r, actions) -> None:
    classify = r.classifier().classify
    for x, y, d, a in itertools.product(*BOX.values(), actions):
        got = classify({"agent_pos[0]": x, "agent_pos[1]": y, "agent_dir": d}, {"a": a})
        assert got is not None and got != "unknown" and got.raises is None, (x, y, d, a)
        assert same_returns(got.returns, real_step(x, y, d, a)), (x, y, d, a)


def test_minigrid_enumerated_every_input_its_own_partition():
    """Turning left and moving forward: 36 states, 72 inputs, each its own path (the view's
    cells pin the position), found with no solver call."""
    r = symseed.partition_env(ENV, state_attr=ATTRS, state=BOX, action={"a": [0, 2]},
                              mode="enumerate")
    assert r.complete and r.stats.mode == "enumerated" and r.stats.enumerated_inputs == 72
    assert len(r.partitions) == 72 and r.stats.solver_calls == 0
    every_input_classified(r, [0, 2])
    # forward from (2, 3) facing right (direction 0) reaches the goal at (3, 3)
    goal = r.classifier().classify({"agent_pos[0]": 2, "agent_pos[1]": 3, "agent_dir": 0}, {"a": 2})
    assert goal.returns[2] is True and goal.returns[1] > 0


@pytest.mark.slow
def test_minigrid_both_modes_give_the_same_252_partitions():
    enum = symseed.partition_env(ENV, state_attr=ATTRS, state=BOX, mode="enumerate")
    sym = symseed.partition_env(ENV, state_attr=ATTRS, state=BOX, mode="symbolic")
    assert enum.complete and sym.complete
    assert enum.stats.mode == "enumerated" and sym.stats.mode == "symbolic"
    assert len(enum.partitions) == len(sym.partitions) == 252
    assert same_partitions(sym, enum)
    every_input_classified(enum, range(7))
