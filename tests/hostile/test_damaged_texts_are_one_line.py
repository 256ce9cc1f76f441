"""Issue 17, classes 4 and 5: a file that is not UTF-8 text, JSON nested deeper than the parser
recurses, a YAML tag that would construct an object, a YAML key given twice, an alias bomb and
a gzip bomb each got a Python traceback (UnicodeDecodeError, RecursionError, a multi-line YAML
message), silently took the last of two keys, or took the memory. Every reader of a seed file,
partitioning, run config, sweep file, sweep manifest, run.json and run record now refuses them
in one line (exit 2 from the command line), before anything is run or written; so does each
for a device given as a file (``--from /dev/zero`` read zeros until the memory was gone)."""

from __future__ import annotations

import gzip
import json
import os
from pathlib import Path
from typing import Any

import pytest
import yaml

from symseed.cli import main
from symseed.errors import UsageError
from symseed.experiments.records import MAX_RECORD_BYTES, read_record
from symseed.io import DocumentError, load_yaml, parse_json, read_text

NOT_UTF8 = b'{"schema": "\xff\xfe"}'
TOO_DEEP = b"[" * 100_000
TOO_DEEP_YAML = "a: " + "[" * 1000  # the YAML parser recurses sooner, and parses slower


def _one_line(capsys: Any) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    return err[0]


@pytest.mark.parametrize(("data", "says"), [(NOT_UTF8, "not UTF-8 text (byte 0xff at offset 12)"),
                                            (TOO_DEEP, "nested too deeply")])
@pytest.mark.parametrize("command", ["seeds", "plot", "train"])
def test_json_files_a_command_reads(command: str, data: bytes, says: str, tmp_path: Path,
                                    capsys: Any) -> None:
    bad = tmp_path / "bad.json"
    bad.write_bytes(data)
    argv = {"seeds": ["seeds", "--env", "symseed/BrakingCar-v0", "--from", str(bad)],
            "plot": ["plot", str(bad), "--out", str(tmp_path / "p.png")],
            "train": ["train", "--env", "symseed/BrakingCar-v0", "--algo", "q-learning",
                      "--p-seed", "0.5", "--episodes", "8", "--seed", "0", "--seeds", str(bad),
                      "--out", str(tmp_path / "run"), "--no-progress"]}[command]
    assert main(argv) == 2
    line = _one_line(capsys)
    assert "bad.json" in line and says in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]


def _sweep_dir(tmp_path: Path) -> Path:
    out = tmp_path / "sw"
    out.mkdir()
    (out / "sweep.yaml").write_text(yaml.safe_dump({
        "name": "d", "runs": 1, "p_seeds": [0.0],
        "defaults": {"episodes": 8, "eval_every": 0, "hyperparams": {"batch": 8}},
        "grid": [{"envs": ["symseed/BrakingCar-v0"], "algos": ["q-learning"]}]}))
    return out


@pytest.mark.parametrize(("text", "says"), [
    (TOO_DEEP, "nested too deeply"),
    (NOT_UTF8, "not UTF-8 text"),
    (b'{"sessions": ["x"]}', "sessions[0] is 'x', not an object"),
    (b'{"sessions": [{"wall_seconds": "x"}]}', "sessions[0].wall_seconds is 'x'"),
    (b'{"sessions": [{"command": [1, 2]}]}', "sessions[0].command is not a list of text"),
    (b'{"sessions": [{"records": 5}]}', "sessions[0].records is 5"),
])
def test_a_damaged_manifest_is_refused_by_report(text: bytes, says: str, tmp_path: Path,
                                                 capsys: Any) -> None:
    out = _sweep_dir(tmp_path)
    (out / "manifest.json").write_bytes(text)
    assert main(["report", str(out)]) == 2
    line = _one_line(capsys)
    assert "manifest.json" in line and says in line, line
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "sweep.yaml"]


def test_a_deep_sweep_file_is_refused_by_report(tmp_path: Path, capsys: Any) -> None:
    out = _sweep_dir(tmp_path)
    (out / "sweep.yaml").write_text(TOO_DEEP_YAML)
    assert main(["report", str(out)]) == 2
    assert "nested too deeply" in _one_line(capsys)


@pytest.mark.parametrize(("data", "says"), [
    (gzip.compress(TOO_DEEP, mtime=0), "nested too deeply"),
    (gzip.compress(b"\xff\xfe", mtime=0), "not UTF-8 text"),
    (gzip.compress(b" " * (MAX_RECORD_BYTES + 1), mtime=0), "inflates past 64 MB"),
    (gzip.compress(b"{}", mtime=0)[:-4], "ended before the end-of-stream marker"),
    (b"plain text", "not a gzip file"),
], ids=["too-deep", "not-utf8", "bomb", "truncated", "not-gzip"])
def test_damaged_records_are_refused_in_one_line(data: bytes, says: str,
                                                 tmp_path: Path) -> None:
    f = tmp_path / "r.json.gz"
    f.write_bytes(data)
    with pytest.raises(UsageError, match="damaged") as e:
        read_record(f)
    assert says in str(e.value) and "\n" not in str(e.value)


def test_a_gzip_bomb_is_not_inflated_past_the_cap(tmp_path: Path) -> None:
    """Zeros past the cap, compressed 1000:1: refused after at most MAX_RECORD_BYTES were
    inflated (gzip.decompress inflated all of it: 2 GB in 2 MB took the memory)."""
    import tracemalloc

    f = tmp_path / "bomb.json.gz"
    with gzip.open(f, "wb", compresslevel=1) as g:
        block = b"\0" * 2**24
        for _ in range(MAX_RECORD_BYTES // 2**24 + 1):
            g.write(block)
    tracemalloc.start()
    with pytest.raises(UsageError, match="a gzip bomb"):
        read_record(f)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 4 * MAX_RECORD_BYTES, peak


@pytest.mark.parametrize(("text", "says"), [
    ('p_seed: !!python/object/apply:os.system ["echo PWNED"]\n',
     "could not determine a constructor for the tag 'tag:yaml.org,2002:python/object/apply:"
     "os.system' at line 1, column 9"),
    ("algo: q-learning\nalgo: cat-rl\n", "key 'algo' is given twice at line 2, column 1"),
    ("a: &a [*a]\n", "an alias refers to a value that contains it"),
    ("".join(f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]\n" for i in range(1, 9))
     .replace("*l0", "x"), "more than 200,000 values once its aliases are expanded"),
    (TOO_DEEP_YAML, "nested too deeply"),
    ("a: [1\n", "expected ',' or ']', but got '<stream end>'"),
])
@pytest.mark.parametrize("command", ["train", "experiment"])
def test_yaml_a_user_gives_is_refused_in_one_line(command: str, text: str, says: str,
                                                  tmp_path: Path, capsys: Any) -> None:
    f = tmp_path / "c.yaml"
    f.write_text(text)
    argv = (["train", "--config", str(f), "--out", str(tmp_path / "run"), "--no-progress"]
            if command == "train" else ["experiment", str(f), "--dry-run"])
    assert main(argv) == 2
    line = _one_line(capsys)
    assert "c.yaml" in line and says in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_the_readers_themselves() -> None:
    assert parse_json(b'{"a": [1, 2.5]}') == {"a": [1, 2.5]}
    assert load_yaml("d: &d {x: 1}\ne: *d\n") == {"d": {"x": 1}, "e": {"x": 1}}  # aliases ok
    assert load_yaml("b: &b {x: 1}\nc:\n  <<: *b\n  x: 2\n") == {"b": {"x": 1}, "c": {"x": 2}}
    for bad in (TOO_DEEP, NOT_UTF8, b"{"):
        with pytest.raises(DocumentError):
            parse_json(bad)
    assert json.loads("[1]") == [1]


@pytest.mark.parametrize("argv", [
    ["seeds", "--env", "symseed/BrakingCar-v0", "--from", "/dev/zero"],
    ["train", "--config", "/dev/zero"],
    ["plot", "/dev/zero", "--out", "OUT/p.png"],
])
def test_a_device_is_not_read_until_the_memory_is_gone(argv: list[str], tmp_path: Path,
                                                       capsys: Any) -> None:
    """``--from /dev/zero`` read zeros until the memory was gone."""
    assert main([a.replace("OUT", str(tmp_path)) for a in argv]) == 2
    line = _one_line(capsys)
    assert "'/dev/zero'" in line and "a device or socket, not a file" in line, line


def test_a_pipe_is_still_read(tmp_path: Path) -> None:
    r, w = os.pipe()
    os.write(w, b'{"a": 1}')
    os.close(w)
    try:
        assert parse_json(read_text(f"/proc/self/fd/{r}")) == {"a": 1}
    finally:
        os.close(r)


@pytest.mark.parametrize("blank", [b"", b" \n\n"])
@pytest.mark.parametrize("reader", ["seeds --from", "train --seeds", "train --config",
                                    "report: manifest.json", "report: sweep.yaml",
                                    "experiment: sweep.yaml"])
def test_an_empty_file_is_named_as_empty(reader: str, blank: bytes, tmp_path: Path,
                                         capsys: Any) -> None:
    """A file left empty (a crash or a full disk while it was written) was read as another
    sweep ("holds the results of another sweep (?)") or as a JSON syntax error at char 0."""
    says = "empty (0 bytes)" if not blank else "empty (only blank space)"
    bad = tmp_path / "bad"
    bad.write_bytes(blank)
    train = ["train", "--env", "symseed/BrakingCar-v0", "--algo", "q-learning", "--p-seed",
             "0.5", "--episodes", "8", "--seed", "0", "--out", str(tmp_path / "run"),
             "--no-progress"]
    if reader.startswith(("report", "experiment")):
        out = _sweep_dir(tmp_path)
        sweep = tmp_path / "sweep.yaml"
        sweep.write_bytes((out / "sweep.yaml").read_bytes())
        name = reader.partition(": ")[2]
        (out / name).write_bytes(blank)
        bad = out / name
        argv = ["report", str(out)] if reader.startswith("report") else \
            ["experiment", str(sweep), "--out", str(out), "--no-progress"]
    else:
        argv = {"seeds --from": ["seeds", "--env", "symseed/BrakingCar-v0", "--from", str(bad)],
                "train --seeds": [*train, "--seeds", str(bad)],
                "train --config": ["train", "--config", str(bad), "--no-progress"]}[reader]
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    assert main(argv) == 2
    line = _one_line(capsys)
    assert str(bad) in line and says in line, line
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before


@pytest.mark.parametrize("kind", ["folder", "FIFO"])
@pytest.mark.parametrize("which", ["run.json", "record", "sweep.yaml"])
@pytest.mark.parametrize("command", ["experiment", "report"])
def test_a_folder_or_fifo_in_place_of_a_sweep_file(command: str, which: str, kind: str,
                                                   tmp_path: Path, capsys: Any) -> None:
    """A folder in place of a run's run.json made the sweep take the run for one not done and
    replace its folder (deleting what that folder held); one in place of a record was skipped
    by `report`, which covered the other runs alone (exit 0); a sweep.yaml folder was found
    only when the sweep wrote it. Each is refused in one line, before anything is run."""
    from symseed.experiments import SweepConfig, expand
    from symseed.experiments.records import record_path
    from symseed.experiments.runner import run_dir

    out = _sweep_dir(tmp_path)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_bytes((out / "sweep.yaml").read_bytes())
    config = SweepConfig.load(sweep)
    (out / "sweep.yaml").write_text(config.to_yaml())  # as a sweep writes it: the same sweep
    (spec,) = expand(config)
    place = {"run.json": run_dir(out, spec) / "run.json",
             "record": record_path(out / "records", spec.run_id),
             "sweep.yaml": out / "sweep.yaml"}[which]
    if which == "sweep.yaml":
        place.unlink()
    place.parent.mkdir(parents=True, exist_ok=True)
    if kind == "folder":
        place.mkdir()
        (place / "precious").write_text("mine")
    else:
        os.mkfifo(place)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    argv = ["report", str(out)] if command == "report" else \
        ["experiment", str(sweep), "--out", str(out), "--no-progress"]
    assert main(argv) == 2
    line = _one_line(capsys)
    assert str(place) in line and ("a directory" if kind == "folder" else "a FIFO") in line, line
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
