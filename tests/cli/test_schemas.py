"""Real ``symseed partition --json`` output validates against docs/schemas/*.schema.json, and the
schemas reject what the formats forbid (docs/formats.md)."""

from __future__ import annotations

import copy
import json

import pytest
from jsonschema import Draft202012Validator
from referencing import Registry, Resource

from symseed.cli import main

from symseed_testkit import REPO

SCHEMAS = REPO / "docs" / "schemas"


def _load(name: str) -> dict:
    return json.loads((SCHEMAS / name).read_text())


@pytest.fixture(scope="module")
def validators():
    part, seeds = _load("partitioning.schema.json"), _load("seeds.schema.json")
    for s in (part, seeds):
        Draft202012Validator.check_schema(s)
    registry = Registry().with_resources([(s["$id"], Resource.from_contents(s)) for s in (part, seeds)])
    return (Draft202012Validator(part, registry=registry),
            Draft202012Validator(seeds, registry=registry))


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """symseed partition --json on targets that exercise every field: enumerated and symbolic
    actions, integer states, unknown paths, truncation."""
    d = tmp_path_factory.mktemp("schemas")
    loop = d / "loop.py"
    loop.write_text("def step(x, k):\n    while x > 1:\n        x = x - k\n    return (x, x > 0.5, 'done')\n")
    runs = {
        "safari": ["examples/safari.py:step", "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07",
                   "--action", "a=0,1,2"],
        "unknown": [f"{loop}:step", "--state", "x=0:20", "--state", "k=1..2", "--max-depth", "3"],
        "truncated": ["--env", "MountainCarContinuous-v0", "--max-paths", "2"],
        "cartpole": ["--env", "CartPole-v1"],
        "raising": ["examples/raising.py:grid_step", "--state", "x=0..4", "--state", "y=0..4",
                    "--action", "a=0,1,2,3"],
    }
    mp = pytest.MonkeyPatch()
    mp.chdir(REPO)
    out = {}
    try:
        for name, argv in runs.items():
            path = d / f"{name}.json"
            code = main(["partition", *argv, "--json", str(path), "--quiet"])
            assert code in (0, 1), name
            out[name] = (code, json.loads(path.read_text()))
    finally:
        mp.undo()
    return out


def test_schemas_are_valid_json_schemas(validators):
    assert validators  # check_schema ran in the fixture


@pytest.mark.parametrize("name,code", [("safari", 0), ("unknown", 1), ("truncated", 1), ("cartpole", 0),
                                       ("raising", 0)])
def test_real_output_validates(validators, outputs, name, code):
    part, _ = validators
    got_code, j = outputs[name]
    assert got_code == code
    errors = [e.message for e in part.iter_errors(j)]
    assert errors == []
    if name == "unknown":
        assert j["unknown"] and j["state"][1] == {"name": "k", "type": "int", "low": 1, "high": 2}
    if name == "truncated":
        assert j["truncated"] and "low" in j["action"][0]
    if name == "raising":
        assert sum("raises" in p for p in j["partitions"]) == 6


def _mutants(j: dict, mutations: tuple, part: int | None = None) -> list[dict]:
    """A deep copy of ``j`` per mutation, applied to the whole document or to its partition
    ``part``."""
    out = []
    for mutate in mutations:
        d = copy.deepcopy(j)
        mutate(d if part is None else d["partitions"][part])
        out.append(d)
    return out


def _raising_broken(j: dict) -> list[dict]:
    i = next(k for k, p in enumerate(j["partitions"]) if "raises" in p)
    return _mutants(j, (
        lambda p: p["raises"].pop("line"),
        lambda p: p["raises"].update(line=0),
        lambda p: p["raises"].update(type=""),
        lambda p: p["raises"].update(frame="step"),
        lambda p: p.update(returns=[0, 0, -1.0]),  # a raising path returns nothing
        lambda p: p.update(raises="IndexError"),
    ), part=i)


def test_the_schema_rejects_a_malformed_raise(validators, outputs):
    part, _ = validators
    _, j = outputs["raising"]
    for k, d in enumerate(_raising_broken(j)):
        assert list(part.iter_errors(d)), f"mutation {k} was accepted"


def _broken(j: dict) -> list[dict]:
    return _mutants(j, (
        lambda d: d.pop("stats"),
        lambda d: d.update(schema="symseed.partitioning/2"),
        lambda d: d.update(extra=1),
        lambda d: d["partitions"][0].update(status="unsat"),
        lambda d: d["partitions"][0].update(delta=0.5),  # sat with a delta
        lambda d: d["partitions"][0].pop("smtlib"),
        lambda d: d["partitions"][0]["witness"].update(p="0.5"),
        lambda d: d["state"][0].update(values=[0, 1]),
        lambda d: d["action"][0].update(values=[0, 0]),
        lambda d: d["unknown"].append({"condition": "x > 1"}),
        lambda d: d.update(infeasible=-1),
    ))


def test_the_schema_rejects_what_the_format_forbids(validators, outputs):
    part, _ = validators
    _, j = outputs["safari"]
    for i, d in enumerate(_broken(j)):
        assert list(part.iter_errors(d)), f"mutation {i} was accepted"


def test_definitions_of_shared_subterms_validate(validators, outputs):
    part, _ = validators
    _, j = outputs["safari"]
    d = copy.deepcopy(j)
    d["definitions"] = {"e1": "0.0025 * cos(3 * p)", "e2": "v - 0.001 - e1"}
    d["partitions"][0]["smtlib"] = "(define-fun e1 () Real (* 0.0025 (cos (* 3 p))))(assert (> e1 0))"
    assert [e.message for e in part.iter_errors(d)] == []
    d["definitions"] = {"x1": "p + v"}
    assert list(part.iter_errors(d))


def test_a_seeds_document_validates(validators, outputs):
    _, seeds = validators
    _, j = outputs["safari"]
    doc = {"schema": "symseed.seeds/1", "partitioning": j, "env_id": None,
           "seeds": [{"partition": p["id"], "state": p["witness"], "origin": "witness"} for p in j["partitions"]]
           + [{"partition": 0, "state": {"p": 0.64, "v": -0.069}, "origin": "noise"}]}
    assert [e.message for e in seeds.iter_errors(doc)] == []
    bad = copy.deepcopy(doc)
    bad["seeds"][0]["origin"] = "guess"
    assert list(seeds.iter_errors(bad))
    bad = copy.deepcopy(doc)
    bad["partitioning"]["partitions"][0].pop("witness")  # the embedded partitioning is checked too
    assert list(seeds.iter_errors(bad))


def test_real_seeds_output_validates(validators, outputs, tmp_path):
    """``symseed seeds --from`` writes a file that the seeds schema accepts, and one that breaks
    a seed's origin is rejected."""
    _, seeds_v = validators
    part_file = tmp_path / "safari.json"
    part_file.write_text(json.dumps(outputs["safari"][1]))
    out = tmp_path / "seeds.json"
    assert main(["seeds", "examples/safari.py:step", "--from", str(part_file), "--k", "3",
                 "--json", str(out), "--quiet"]) == 0
    j = json.loads(out.read_text())
    assert [e.message for e in seeds_v.iter_errors(j)] == []
    assert len({s["partition"] for s in j["seeds"]}) == len(j["partitioning"]["partitions"])
    bad = copy.deepcopy(j)
    bad["seeds"][0]["origin"] = "guess"
    assert list(seeds_v.iter_errors(bad))
