"""CAT-RL's abstraction tree: its leaf lookup is the lattice's cells, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from symseed.agents.catrl import AbstractionTree
from symseed.agents.metrics import Grid, lattice_or_bins
from symseed.envs import state_spec


@pytest.mark.parametrize("env_id,lattice", [
    ("symseed/SafariCar-v0", [360, 140]),  # the paper-budget runs' lattice
    ("symseed/OfficeWorld2-v0", 64),  # an integer lattice
])
def test_leaves_are_the_lattice_cells_leaves(env_id, lattice):
    grid: Grid = lattice_or_bins(state_spec(env_id), lattice, "lattice")
    tree = AbstractionTree(grid)
    tree.split(list(range(tree.n_leaves)))  # two levels: leaves of different sizes
    tree.split([0, 3])
    rng = np.random.default_rng(0)
    low, high = np.array(grid.low), np.array(grid.high)
    span = high - low
    # inside, on the edges and outside the bounds (clamped to the edge cells)
    states = low + rng.uniform(-0.1, 1.1, size=(500, len(low))) * span
    states = np.concatenate([states, low[None], high[None], (low + 0.5 * span)[None]])
    assert np.array_equal(tree.leaves(states), tree.leaf_of.reshape(-1)[grid.flat(states)])
    assert np.array_equal(tree.leaves(states[:1]), tree.leaf_of.reshape(-1)[grid.flat(states[:1])])
