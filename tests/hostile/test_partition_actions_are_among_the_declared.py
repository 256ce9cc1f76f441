"""Issue 17, classes 2 and 5: a partitioning whose partition names an action value that its
``action`` variables do not declare (``{"a": 9}`` of values 0..6) or an action variable it
does not have was read as it was: ``plot`` drew a panel for it and ``seeds --from`` failed
later with a misleading replay error ("its witness replayed raises ValueError ... the
partitioning is not of this code"). The reader now refuses it, naming the field and value."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.errors import FileFormatError
from symseed.partitioning import Partitioning


@pytest.fixture(scope="module")
def doc(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    path = tmp_path_factory.mktemp("part") / "p.json"
    assert main(["partition", "--env", "symseed/BrakingCar-v0", "--json", str(path),
                 "--quiet"]) == 0
    return json.loads(path.read_text())


CASES = [({"a": 9}, "partitions[0].action.a must be one of the values [0, 1, 2, 3, 4, 5, 6] of "
                    "variable 'a', got 9"),
         ({"a": 0, "zz": 1}, "partitions[0].action names 'zz', which is not an enumerated "
                             "action variable, got {'a': 0, 'zz': 1}; its enumerated action "
                             "variables: a")]


@pytest.mark.parametrize(("action", "message"), CASES)
def test_the_reader_refuses_it(doc: dict[str, Any], action: dict[str, int],
                               message: str) -> None:
    bad = json.loads(json.dumps(doc))
    bad["partitions"][0]["action"] = action
    with pytest.raises(FileFormatError) as e:
        Partitioning.from_json(bad, "'p.json'")
    assert str(e.value).startswith(f"'p.json': {message}"), e.value


@pytest.mark.parametrize("command", ["seeds", "plot"])
def test_the_commands_refuse_it(doc: dict[str, Any], command: str, tmp_path: Path,
                                capsys: Any) -> None:
    if command == "plot" and importlib.util.find_spec("matplotlib") is None:
        pytest.skip("needs the [plot] extra")
    bad = json.loads(json.dumps(doc))
    bad["partitions"][0]["action"] = {"a": 9}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(bad))
    argv = (["seeds", "--env", "symseed/BrakingCar-v0", "--from", str(path), "--quiet"]
            if command == "seeds" else ["plot", str(path), "--out", str(tmp_path / "p.png")])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and CASES[0][1] in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]
