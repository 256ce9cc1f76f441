"""Hostile tests of the compact run records (symseed.record/1): a damaged record is refused in
one line (UsageError naming the file) before it is used, never a traceback in the table, the
report or the sweep, and never a silently wrong table."""

from __future__ import annotations

import copy
import gzip
import json
from pathlib import Path
from typing import Any

import pytest

from symseed.errors import UsageError
from symseed.experiments.records import compact_record, read_record, write_record

RID = "symseed-SafariCar-v0__q-learning__uniform__p0.0__s0"


@pytest.fixture(scope="module")
def record() -> dict[str, Any]:
    from symseed.agents import default_config
    from symseed.experiments.runner import agents_task

    cfg = default_config("symseed/SafariCar-v0", "q-learning", episodes=10, eval_every=5,
                         eval_episodes=2, hyperparams={"batch": 5})
    return compact_record(RID, agents_task(cfg.to_dict()), None)


def _set(path: tuple[Any, ...], value: Any):
    def f(r: dict[str, Any]) -> None:
        d = r
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value
    return f


MUTATIONS = {
    "eval not a list": _set(("eval",), 5),
    "eval episode text": _set(("eval", 0, "episode"), "x"),
    "eval protocol a number": _set(("eval", 0, "protocol"), 3),
    "eval protocol unknown": _set(("eval", 0, "protocol"), "mine"),
    "eval success above 1": _set(("eval", 0, "success_rate"), 7.0),
    "eval min_reward text": _set(("eval", 0, "min_reward"), "x"),
    "no evaluation point": _set(("eval",), []),
    "block value text": _set(("train_blocks", "mean_reward", 0), "x"),
    "block value null": _set(("train_blocks", "success_rate", 0), None),
    "block episode float": _set(("train_blocks", "episode", 0), 4.5),
    "first success a number": _set(("first_train_success",), 5),
    "first success lacks step": _set(("first_train_success",), {"episode": 1}),
    "seeds a list": _set(("seeds",), [1]),
    "versions a list": _set(("versions",), [1]),
    "config text": _set(("config",), "ab"),
    "config a list of pairs": _set(("config",), [["env_id", "x"]]),
    "coarse counts short": _set(("visits", "coarse", "counts"), [1]),
    "coarse bins text": _set(("visits", "coarse", "bins"), "ab"),
    "visits distinct text": _set(("visits", "distinct"), "many"),
    "summary episodes text": _set(("summary", "episodes"), "ten"),
    "run_id a number": _set(("run_id",), 5),
    "seeds cache_key a number": _set(("seeds", "cache_key"), 5),
    "seeds partitions text": _set(("seeds", "partitions"), "all"),
    "commit a number": _set(("commit",), 5),
}


@pytest.mark.parametrize("name", sorted(MUTATIONS))
def test_hostile_a_record_with_wrong_types_is_refused(record: dict[str, Any], tmp_path: Path,
                                                       name: str) -> None:
    rec = copy.deepcopy(record)
    MUTATIONS[name](rec)
    path = tmp_path / f"{RID}.json.gz"
    path.write_bytes(gzip.compress(json.dumps(rec).encode()))
    with pytest.raises(UsageError, match="run record"):
        read_record(path)


@pytest.mark.parametrize("where", [("train_blocks", "mean_reward", 0), ("summary", "episodes"),
                                   ("visits", "mean_freq")])
def test_hostile_a_record_with_a_non_finite_number_is_refused(record: dict[str, Any],
                                                              tmp_path: Path,
                                                              where: tuple[Any, ...]) -> None:
    """The writer refuses NaN (allow_nan=False), so a NaN in a record is damage; json.loads
    would accept it and the table would hold NaN."""
    rec = copy.deepcopy(record)
    _set(where, float("nan"))(rec)
    path = tmp_path / f"{RID}.json.gz"
    path.write_bytes(gzip.compress(json.dumps(rec).encode()))
    with pytest.raises(UsageError, match="run record"):
        read_record(path)


def test_hostile_the_real_record_still_validates(record: dict[str, Any], tmp_path: Path) -> None:
    path = write_record(tmp_path, record)
    assert read_record(path, RID) == json.loads(json.dumps(record))


def test_hostile_a_record_with_corrupt_deflate_data_is_refused(record: dict[str, Any],
                                                               tmp_path: Path) -> None:
    """Bytes flipped inside the deflate stream: gzip raises zlib.error (neither OSError nor
    ValueError), which escaped as a traceback."""
    path = write_record(tmp_path, record)
    raw = bytearray(path.read_bytes())
    for i in range(20, 40):
        raw[i] ^= 0xFF
    path.write_bytes(bytes(raw))
    with pytest.raises(UsageError, match="damaged"):
        read_record(path)


def test_hostile_corrupt_record_is_one_line_exit_2_in_the_cli(record: dict[str, Any],
                                                              tmp_path: Path, capsys: Any
                                                              ) -> None:
    sweep = {"name": "hz", "runs": 1, "p_seeds": [0.0],
             "defaults": {"episodes": 10, "eval_every": 5, "eval_episodes": 2,
                     "hyperparams": {"batch": 5}},
             "grid": [{"envs": ["symseed/SafariCar-v0"], "algos": ["q-learning"]}]}
    (tmp_path / "sw.yaml").write_text(json.dumps(sweep))
    records = tmp_path / "records"
    path = write_record(records, record)
    raw = bytearray(path.read_bytes())
    for i in range(20, 40):
        raw[i] ^= 0xFF
    path.write_bytes(bytes(raw))
    from symseed.cli import main

    code = main(["experiment", str(tmp_path / "sw.yaml"), "--out", str(tmp_path / "out"),
                 "--records", str(records), "--dry-run"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "damaged" in err
    assert path.read_bytes() == bytes(raw)  # nothing overwritten


@pytest.mark.parametrize("damage", ["truncated", "train lacks episode_end_step", "eval text"])
def test_hostile_a_damaged_run_folder_is_one_line_exit_2(tmp_path: Path, capsys: Any,
                                                         damage: str) -> None:
    """A run folder whose run.json is damaged (a truncated copy, a section of the wrong shape):
    the sweep and the report read it (to check it, to compact it into a record) and raised
    JSONDecodeError / KeyError tracebacks."""
    from symseed.cli import main
    from symseed.experiments import LocalBackend, SweepConfig, run_sweep
    from symseed.experiments.runner import agents_task, expand

    sweep = SweepConfig.from_dict({
        "name": "hz", "runs": 1, "p_seeds": [0.0],
        "defaults": {"episodes": 10, "eval_every": 5, "eval_episodes": 2,
                     "hyperparams": {"batch": 5}},
        "grid": [{"envs": ["symseed/SafariCar-v0"], "algos": ["q-learning"]}]})
    out = tmp_path / "out"
    run_sweep(sweep, out, backend=LocalBackend(1), task=agents_task, progress=False)
    (tmp_path / "sw.yaml").write_text(sweep.to_yaml())
    spec = expand(sweep)[0]
    (out / "records" / f"{spec.run_id}.json.gz").unlink()  # an older sweep: folders only
    f = out / "runs" / spec.run_id / "run.json"
    text = f.read_text()
    if damage == "truncated":
        f.write_text(text[: len(text) // 2])
    else:
        data = json.loads(text)
        if damage == "eval text":
            data["eval"] = "none"
        else:
            del data["train"]["episode_end_step"]
        f.write_text(json.dumps(data))
    damaged = f.read_bytes()
    capsys.readouterr()
    for argv in (["report", str(out)],
                 ["experiment", str(tmp_path / "sw.yaml"), "--out", str(out), "--no-progress"]):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1 and "run.json" in err, err
    assert f.read_bytes() == damaged
    assert not (out / "records" / f"{spec.run_id}.json.gz").exists()
