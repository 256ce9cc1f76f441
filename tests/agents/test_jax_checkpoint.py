"""The checkpoint files of a JAX program: written whole, resumed only by the same program, and a
damaged or foreign one is set aside in one line (training starts over) rather than used."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from symseed.agents.jax import checkpoint

LEAVES = [np.arange(6, dtype=np.float32).reshape(2, 3), np.array([7, 8], dtype=np.uint32)]
RECORDS = [{"log": {"episode_reward": [1.5]}, "steps": 64, "evals": []}]


def _saved(tmp_path: Path) -> Path:
    folder = tmp_path / "g"
    checkpoint.save(folder, "k1", LEAVES, 3, 12.5, RECORDS)
    return folder


def test_a_checkpoint_reads_back_exactly(tmp_path):
    got = checkpoint.load(_saved(tmp_path), "k1", [np.zeros_like(x) for x in LEAVES])
    assert got is not None
    assert all(a.dtype == b.dtype and (a == b).all() for a, b in zip(got.leaves, LEAVES))
    assert (got.chunks_done, got.seconds, got.records) == (3, 12.5, RECORDS)


def test_no_checkpoint_is_none(tmp_path):
    assert checkpoint.load(tmp_path / "none", "k1", LEAVES) is None


@pytest.mark.parametrize("spoil,why", [
    (lambda f: None, "another program"),  # loaded with another key
    (lambda f: (f / "state.npz").write_bytes((f / "state.npz").read_bytes()[:-9]), "not the state"),
    (lambda f: (f / "meta.json").write_text('{"schema": "x"'), "not JSON|damaged|JSON"),
    (lambda f: (f / "meta.json").write_text('{"schema": "symseed.run/1"}'), "not a symseed"),
])
def test_a_foreign_or_damaged_checkpoint_is_not_used(tmp_path, capsys, spoil, why):
    folder = _saved(tmp_path)
    spoil(folder)
    key = "k2" if why == "another program" else "k1"
    assert checkpoint.load(folder, key, LEAVES) is None
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not used, training from the start" in err
    assert re.search(why, err), err


def test_a_state_of_other_shapes_is_not_used(tmp_path, capsys):
    folder = _saved(tmp_path)
    assert checkpoint.load(folder, "k1", [np.zeros((2, 4), np.float32), LEAVES[1]]) is None
    assert "state leaf 0 is float32[2, 3], the program's is float32[2, 4]" in \
        capsys.readouterr().err


def test_the_key_covers_arrays_by_content():
    a = np.arange(4.0)
    assert checkpoint.group_key(["x", a]) == checkpoint.group_key(["x", a.copy()])
    assert checkpoint.group_key(["x", a]) != checkpoint.group_key(["x", a + 1e-12])


def test_records_of_another_group_size_or_shape_are_not_used(tmp_path, capsys):
    folder = _saved(tmp_path)
    assert checkpoint.load(folder, "k1", LEAVES, runs=2) is None
    assert "records of 1 runs, the group has 2" in capsys.readouterr().err

    def strict(r):
        raise KeyError("cells")

    assert checkpoint.load(folder, "k1", LEAVES, runs=1, check_record=strict) is None
    assert "'cells'" in capsys.readouterr().err
