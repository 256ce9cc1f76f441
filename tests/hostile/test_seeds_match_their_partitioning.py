"""Issue 17, class 2 (wrong answers with exit 0): a seed file is checked against its own
partitioning when it is read. A seed whose partition id, variables or values do not match its
partitioning was accepted and trained from; each is now a FileFormatError naming the file, the
field and the value, in every consumer (``SeedSet.load``, ``SymSeedReset``, ``train --seeds``,
``plot``), and ``seeds --from`` refuses a partitioning whose witness lies outside the bounds."""

from __future__ import annotations

import copy
import importlib.util
import json
import os
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.errors import FileFormatError


def _seed_file(factory: pytest.TempPathFactory, env: str, k: int) -> dict[str, Any]:
    """A real seed file of ``env``, made by the command."""
    path = factory.mktemp("seeds") / "seeds.json"
    assert main(["seeds", "--env", env, "--k", str(k), "--json", str(path), "--quiet"]) == 0
    return json.loads(path.read_text())


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return _seed_file(tmp_path_factory, "symseed/SafariCar-v0", 5)


@pytest.fixture(scope="module")
def office(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return _seed_file(tmp_path_factory, "symseed/OfficeWorld1-v0", 3)


def _noise_seed(doc: dict[str, Any]) -> int:
    return next(i for i, s in enumerate(doc["seeds"]) if s["origin"] == "noise")


def _moved_to_another_partition(doc: dict[str, Any]) -> tuple[int, int]:
    """(i, j): seeds i and j of two partitions with the same action (disjoint in state)."""
    parts = {p["id"]: p for p in doc["partitioning"]["partitions"]}
    seeds = doc["seeds"]
    for i, a in enumerate(seeds):
        for j, b in enumerate(seeds):
            if (a["origin"] == "noise" and a["partition"] != b["partition"]
                    and parts[a["partition"]]["action"] == parts[b["partition"]]["action"]):
                return i, j
    raise AssertionError("no two partitions with the same action")


def _damage(doc: dict[str, Any], case: str) -> tuple[dict[str, Any], str, str]:
    """The damaged document, the field named and a fragment of the message."""
    d = copy.deepcopy(doc)
    i = _noise_seed(d)
    seed = d["seeds"][i]
    if case == "unknown partition id":
        seed["partition"] = 999
        return d, f"seeds[{i}].partition", "names no partition"
    if case == "value outside the bounds":
        seed["state"]["p"] = 5.0
        return d, f"seeds[{i}].state.p", "must lie in the bounds [-1.2, 2.4]"
    if case == "renamed variable":
        seed["state"]["position"] = seed["state"].pop("p")
        return d, f"seeds[{i}].state", "'position', which is not a state variable"
    if case == "missing variable":
        del seed["state"]["v"]
        return d, f"seeds[{i}].state", "no value for the state variable 'v'"
    if case == "state of another partition":
        i, j = _moved_to_another_partition(d)
        d["seeds"][i]["state"] = dict(d["seeds"][j]["state"])
        pid = d["seeds"][i]["partition"]
        return d, f"seeds[{i}].state", f"does not satisfy the path condition of partition {pid}"
    if case == "partition id of another partition":
        i, j = _moved_to_another_partition(d)
        d["seeds"][j]["partition"] = d["seeds"][i]["partition"]
        if d["seeds"][j]["origin"] == "witness":
            d["seeds"][j]["origin"] = "noise"
        pid = d["seeds"][i]["partition"]
        return d, f"seeds[{j}].state", f"does not satisfy the path condition of partition {pid}"
    if case == "action outside the bounds":  # Safari's action is enumerated: a stray name
        seed["action"] = {"a": 7}
        return d, f"seeds[{i}].action", "'a', which is not a symbolic action variable"
    raise AssertionError(case)


CASES = ["unknown partition id", "value outside the bounds", "renamed variable",
         "missing variable", "state of another partition", "partition id of another partition",
         "action outside the bounds"]


def test_the_good_file_reads_back(good: dict[str, Any]) -> None:
    from symseed.seeding import SeedSet

    assert len(SeedSet.from_json(good).seeds) == len(good["seeds"])


@pytest.mark.parametrize("case", CASES)
def test_reader_refuses_naming_file_field_and_value(good: dict[str, Any], tmp_path: Path,
                                                    case: str) -> None:
    from symseed.seeding import SeedSet

    doc, field, fragment = _damage(good, case)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(FileFormatError) as e:
        SeedSet.load(path)
    msg = str(e.value)
    assert str(path) in msg and field in msg and fragment in msg, msg
    assert e.value.field.startswith(field)
    assert "\n" not in msg


def test_integer_variable_off_its_lattice_is_refused(office: dict[str, Any],
                                                     tmp_path: Path) -> None:
    from symseed.seeding import SeedSet

    d = copy.deepcopy(office)
    ints = [v["name"] for v in d["partitioning"]["state"] if v["type"] == "int"]
    assert ints
    i = _noise_seed(d) if any(s["origin"] == "noise" for s in d["seeds"]) else 0
    d["seeds"][i]["state"][ints[0]] += 0.5
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    with pytest.raises(FileFormatError, match=rf"seeds\[{i}\]\.state\.{ints[0]} must be"):
        SeedSet.load(path)


def test_symseed_reset_refuses_a_mismatched_seed_file(good: dict[str, Any],
                                                      tmp_path: Path) -> None:
    import gymnasium as gym

    import symseed

    doc, field, _ = _damage(good, "state of another partition")
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(FileFormatError, match=field.replace("[", r"\[").replace("]", r"\]")):
        symseed.SymSeedReset(gym.make("symseed/SafariCar-v0"), str(path), p_seed=1.0)


def _one_line_exit_2(argv: list[str], capsys: Any, *fragments: str) -> None:
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("symseed: error: "), err
    for f in fragments:
        assert f in err[0], err[0]


@pytest.mark.parametrize("case", ["value outside the bounds", "state of another partition"])
def test_train_refuses_a_mismatched_seed_file(good: dict[str, Any], tmp_path: Path,
                                              capsys: Any, case: str) -> None:
    doc, field, fragment = _damage(good, case)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    out = tmp_path / "run"
    _one_line_exit_2(["train", "--env", "symseed/SafariCar-v0", "--algo", "q-learning",
                      "--p-seed", "1", "--episodes", "100", "--seed", "0", "--seeds", str(path),
                      "--out", str(out), "--no-progress"], capsys, field, fragment)
    assert not out.exists()


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None,
                    reason="needs the [plot] extra (matplotlib)")
def test_plot_refuses_a_mismatched_seed_file(good: dict[str, Any], tmp_path: Path,
                                             capsys: Any) -> None:
    doc, field, fragment = _damage(good, "value outside the bounds")
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    _one_line_exit_2(["plot", str(path), "--out", str(tmp_path / "p.png")], capsys, field,
                     fragment)
    assert not (tmp_path / "p.png").exists()


def test_partitioning_witness_outside_the_bounds_is_refused(good: dict[str, Any],
                                                            tmp_path: Path,
                                                            capsys: Any) -> None:
    """``seeds --from`` wrote the witness as a seed outside the bounds (exit 0)."""
    part = copy.deepcopy(good["partitioning"])
    part["partitions"][0]["witness"]["v"] = 0.5
    path = tmp_path / "part.json"
    path.write_text(json.dumps(part))
    out = tmp_path / "s.json"
    before = sorted(os.listdir(tmp_path))
    _one_line_exit_2(["seeds", "--env", "symseed/SafariCar-v0", "--from", str(path),
                      "--json", str(out)], capsys, str(path), "partitions[0].witness.v",
                     "must lie in the bounds [-0.07, 0.07]", "0.5")
    assert sorted(os.listdir(tmp_path)) == before
