"""The typed readers of symseed's own files: ``Partitioning.from_json``/``read`` and
``SeedSet.from_json``/``load``.

A document read back gives the same document and the same typed values; a document with one
field wrong (a wrong type, a missing key, a wrong schema string, a bad number) is refused with a
FileFormatError that names the file and the field, and the command line says so in one line
(exit 2)."""

from __future__ import annotations

import copy
import json
import math
import pickle
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings, strategies as st

import symseed
from symseed.cli import main
from symseed.core.documents import Field
from symseed.engine.spec import Var
from symseed.errors import FileFormatError, UsageError
from symseed.partitioning import SCHEMA, Partitioning, read_var
from symseed.seeding import SeedSet, make_seeds
from symseed.seeding.condition import literals_of

REPO = Path(__file__).resolve().parents[2]

SAFARI = str(REPO / "examples" / "safari.py") + ":step"
SAFARI_STATE = {"p": (-1.2, 2.4), "v": (-0.07, 0.07)}


@pytest.fixture(scope="module")
def safari_part() -> Partitioning:
    from symseed.targets import function_target

    t = function_target(SAFARI)
    assert t.function is not None
    return symseed.partition(t.function, SAFARI_STATE, {"a": [0, 1, 2]}, label=SAFARI)


@pytest.fixture(scope="module")
def safari_doc(safari_part: Partitioning) -> dict[str, Any]:
    doc = safari_part.to_json()
    doc["unknown"] = [{"action": {"a": 0}, "condition": "p > 1", "reason": "solver timeout"}]
    return doc


@pytest.fixture(scope="module")
def seeds_doc(safari_part: Partitioning) -> dict[str, Any]:
    return make_seeds(safari_part, k=2, seed=0).to_json()


# --------------------------------------------------------------------------- round trips


def test_a_partitioning_reads_back_to_the_same_document_and_values(safari_part):
    doc = safari_part.to_json()
    back = Partitioning.from_json(doc)
    assert json.dumps(back.to_json()) == json.dumps(doc)
    assert not back.runnable and safari_part.runnable
    assert (back.target, back.state, back.action, back.draws) == (
        safari_part.target, safari_part.state, safari_part.action, safari_part.draws)
    assert (back.infeasible, back.truncated, back.complete) == (
        safari_part.infeasible, safari_part.truncated, safari_part.complete)
    assert replace(back.stats, seconds=0.0) == replace(safari_part.stats, seconds=0.0)
    assert back.stats.seconds == round(safari_part.stats.seconds, 4)
    for p, q in zip(safari_part.partitions, back.partitions):
        assert (q.id, dict(q.action), dict(q.witness), q.status, q.delta, q.condition) == (
            p.id, dict(p.action), dict(p.witness), p.status, p.delta, p.condition)
        assert literals_of(q) == literals_of(p)  # the same (hash-consed) terms, parsed back
        assert q.smtlib == p.smtlib


def test_a_read_partitioning_pickles_as_its_document(safari_part):
    back = Partitioning.from_json(safari_part.to_json())
    again = pickle.loads(pickle.dumps(back))
    assert again.to_json() == back.to_json() and again.partitions == back.partitions


def test_large_conditions_with_shared_subterms_read_back(tmp_path):
    def step(x, v):
        for _ in range(10):
            v = v + 0.01 * math.cos(3 * x)
            x = x + v
            if x > 0.9:
                return -1
        return 1 if x > 0.3 else 0

    r = symseed.partition(step, {"x": (0.0, 1.0), "v": (-0.1, 0.1)})
    doc = r.to_json()
    assert "definitions" in doc
    assert any(p["smtlib"].startswith("(define-fun") for p in doc["partitions"])
    path = tmp_path / "loop.json"
    path.write_text(json.dumps(doc))
    back = Partitioning.read(path)
    assert back.to_json() == doc
    for p, q in zip(r.partitions, back.partitions):
        assert literals_of(q) == literals_of(p)


def test_a_seed_set_reads_back_to_the_same_document(seeds_doc, tmp_path):
    seeds = SeedSet.from_json(seeds_doc)
    assert json.dumps(seeds.to_json()) == json.dumps(seeds_doc)
    path = tmp_path / "seeds.json"
    seeds.save(path)
    loaded = SeedSet.load(path)
    assert loaded.to_json() == seeds_doc and loaded.seeds == seeds.seeds
    assert isinstance(loaded.partitioning, Partitioning)
    assert pickle.loads(pickle.dumps(loaded)).to_json() == seeds_doc


def test_a_read_partitioning_classifies_by_its_reloaded_target(safari_part):
    back = Partitioning.from_json(safari_part.to_json())
    with pytest.raises(UsageError, match="load_target=True"):
        back.classifier()
    c = back.classifier(load_target=True)
    for p in back.partitions:
        assert c.classify(p.witness, p.action) is p
        assert c.partition_id(p.witness, p.action) == p.id


def test_an_environment_partitioning_with_state_attributes_replays_from_its_file():
    """``--env FrozenLake-v1 --state-attr s``: the label is read back into its environment and
    attributes (its env id was once cut out of the label text, attributes and all)."""
    r = symseed.partition_env("FrozenLake-v1", state_attr="s")
    assert r.draws  # slippery: the witnesses' draw values are fed back on replay
    back = Partitioning.from_json(r.to_json())
    assert back.target_ref.env_id == "FrozenLake-v1" and back.target_ref.state_attrs == ("s",)
    c = back.classifier(load_target=True)
    assert all(c.partition_id(p.witness, p.action) == p.id for p in back.partitions)


@st.composite
def variables(draw: Callable[..., Any]) -> Var:
    name = draw(st.from_regex(r"[a-z_][a-z0-9_]{0,6}(\[[0-9]\])?", fullmatch=True))
    if draw(st.booleans()):
        ints = draw(st.booleans())
        elems = st.integers(-50, 50) if ints else st.floats(-1e6, 1e6, allow_nan=False)
        values = draw(st.lists(elems, min_size=1, max_size=4, unique=True))
        return Var(name, "int" if ints else "real", values=tuple(values))
    if draw(st.booleans()):
        lo = draw(st.integers(-100, 100))
        return Var(name, "int", lo, lo + draw(st.integers(0, 100)))
    lo = draw(st.floats(-1e6, 1e6, allow_nan=False))
    return Var(name, "real", lo, lo + draw(st.floats(0, 1e6, allow_nan=False)))


@given(variables())
@settings(max_examples=60, deadline=None)
def test_variables_round_trip(v):
    j = json.loads(json.dumps(v.to_json()))
    back = read_var(Field(j, "test"))
    assert back.to_json() == v.to_json()
    assert (back.name, back.type, back.symbolic) == (v.name, v.type, v.symbolic)


# --------------------------------------------------------------------------- one field wrong

Mutation = Callable[[dict[str, Any]], None]


def _set(path: str, value: Any) -> Mutation:
    def mutate(d: dict[str, Any]) -> None:
        *parents, last = _steps(path)
        for s in parents:
            d = d[s]
        d[last] = value
    return mutate


def _drop(path: str) -> Mutation:
    def mutate(d: dict[str, Any]) -> None:
        *parents, last = _steps(path)
        for s in parents:
            d = d[s]
        del d[last]
    return mutate


def _steps(path: str) -> list[Any]:
    out: list[Any] = []
    for part in path.replace("[", ".[").split("."):
        if part.startswith("["):
            out.append(int(part[1:-1]))
        elif part:
            out.append(part)
    return out


#: (mutation, the field the error names)
PARTITIONING_BREAKAGE: list[tuple[Mutation, str]] = [
    (_set("schema", "symseed.partitioning/2"), "schema"),
    (_drop("schema"), "schema"),
    (_set("target", 3), "target"),
    (_set("target", "--env Car-v0 (slip=)"), "target"),
    (_drop("state"), "state"),
    (_set("state", {"p": 1}), "state"),
    (_set("state[0].low", "-1.2"), "state[0].low"),
    (_set("state[0].high", math.inf), "state[0].high"),
    (_set("state[0].type", "float"), "state[0].type"),
    (_set("state[0].name", "2p"), "state[0]"),
    (_set("state[0].low", 5.0), "state[0]"),  # low > high
    (_set("action[0].values", [0, 0]), "action[0].values"),
    (_set("action[0].values", [0, True]), "action[0].values[1]"),
    (_set("partitions", {}), "partitions"),
    (_set("partitions[0].id", "0"), "partitions[0].id"),
    (_set("partitions[0].id", -1), "partitions[0].id"),
    (_set("partitions[1].id", 0), "partitions[1].id"),
    (_drop("partitions[0].action.a"), "partitions[0].action"),
    (_set("partitions[0].action.a", None), "partitions[0].action.a"),
    (_set("partitions[0].witness.p", "0.5"), "partitions[0].witness.p"),
    (_set("partitions[0].witness.p", math.nan), "partitions[0].witness.p"),
    (_drop("partitions[0].witness.v"), "partitions[0].witness"),
    (_drop("partitions[0].smtlib"), "partitions[0].smtlib"),
    (_set("partitions[0].smtlib", "(assert (> q 0))"), "partitions[0].smtlib"),
    (_set("partitions[0].smtlib", "(assert (> p 0)"), "partitions[0].smtlib"),
    (_set("partitions[0].condition", None), "partitions[0].condition"),
    (_set("partitions[0].status", "unsat"), "partitions[0].status"),
    (_set("partitions[0].delta", 0.5), "partitions[0].delta"),
    (_set("partitions[0].delta", -1), "partitions[0].delta"),
    (_drop("unknown[0].reason"), "unknown[0].reason"),
    (_set("unknown[0].action", {"a": "0"}), "unknown[0].action.a"),
    (_set("infeasible", -1), "infeasible"),
    (_set("infeasible", 1.5), "infeasible"),
    (_set("truncated", "no"), "truncated"),
    (_set("stats", []), "stats"),
    (_set("stats.runs", 2.5), "stats.runs"),
    (_set("stats.seconds", "fast"), "stats.seconds"),
    (_set("definitions", {"e1": 3}), "definitions.e1"),
    (_set("draws", [{"name": "a", "type": "int", "low": 0, "high": 1}]), "the document"),
]


def _broken_file(tmp_path: Path, doc: dict[str, Any], mutate: Mutation) -> Path:
    d = copy.deepcopy(doc)
    mutate(d)
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(d))  # NaN and infinities as JSON's extensions: read as floats
    return path


def _refused(path: Path, read: Callable[[Path], Any], field: str) -> FileFormatError:
    """The error of reading the broken file at ``path``: it names the file and the field."""
    with pytest.raises(FileFormatError) as e:
        read(path)
    assert str(path) in str(e.value) and f"{field} " in str(e.value)
    return e.value


@pytest.mark.parametrize("mutate,field", PARTITIONING_BREAKAGE,
                         ids=[f for _, f in PARTITIONING_BREAKAGE])
def test_a_partitioning_with_one_field_wrong_is_refused_naming_file_and_field(
        safari_doc, tmp_path, mutate, field):
    error = _refused(_broken_file(tmp_path, safari_doc, mutate), Partitioning.read, field)
    assert error.field == ("" if field == "the document" else field)
    assert "symseed partition" in str(error)  # how to get a good file


SEEDS_BREAKAGE: list[tuple[Mutation, str]] = [
    (_set("schema", "symseed.partitioning/1"), "schema"),
    (_drop("seeds"), "seeds"),
    (_drop("partitioning"), "partitioning"),
    (_set("partitioning.schema", "symseed.seeds/1"), "partitioning.schema"),
    (_set("partitioning.partitions[0].witness.p", "0.5"), "partitioning.partitions[0].witness.p"),
    (_set("seeds[0].origin", "guess"), "seeds[0].origin"),
    (_set("seeds[0].partition", 999), "seeds[0].partition"),
    (_set("seeds[0].partition", "0"), "seeds[0].partition"),
    (_drop("seeds[0].state"), "seeds[0].state"),
    (_set("seeds[0].state.p", "x"), "seeds[0].state.p"),
    (_set("seeds[0].delta_sat", "yes"), "seeds[0].delta_sat"),
    (_set("env_id", 5), "env_id"),
    (_set("sampler", [1]), "sampler"),
]


@pytest.mark.parametrize("mutate,field", SEEDS_BREAKAGE, ids=[f for _, f in SEEDS_BREAKAGE])
def test_a_seed_file_with_one_field_wrong_is_refused_naming_file_and_field(
        seeds_doc, tmp_path, mutate, field):
    error = _refused(_broken_file(tmp_path, seeds_doc, mutate), SeedSet.load, field)
    assert error.field == field


def test_not_a_json_object_is_refused(tmp_path):
    path = tmp_path / "list.json"
    path.write_text("[1, 2]")
    with pytest.raises(FileFormatError, match="the document .*JSON object"):
        Partitioning.read(path)
    with pytest.raises(FileFormatError, match=f"{SCHEMA}"):
        Partitioning.from_json({"schema": "symseed.seeds/1"})


def test_the_command_line_says_which_file_and_field_in_one_line(safari_doc, tmp_path, capsys):
    path = _broken_file(tmp_path, safari_doc, _set("partitions[2].witness.v", "fast"))
    out = tmp_path / "never.json"
    code = main(["seeds", "--from", str(path), "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and not out.exists()
    assert err.count("\n") == 1 and str(path) in err and "partitions[2].witness.v" in err
    code = main(["plot", str(path), "--out", str(tmp_path / "x.png")])
    err = capsys.readouterr().err
    assert code == 2 and "partitions[2].witness.v" in err
