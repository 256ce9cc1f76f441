"""Issue 17, class 2 (wrong answers with exit 0): a damaged seed cache was used silently (68
seeds became 3: the file still parsed). The cache file now carries its key and a SHA-256 of its
content; a file that is damaged, edited, of another key or of an older symseed is recomputed
and replaced, with one warning line on stderr, and never used."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from symseed.seeding import seeds_for_env

ENV = "CartPole-v1"


@pytest.fixture
def cached(tmp_path: Path) -> tuple[Path, dict[str, Any]]:
    seeds = seeds_for_env(ENV, k=3, cache_dir=tmp_path)
    (path,) = tmp_path.glob("seeds-*.json")
    doc = json.loads(path.read_text())
    assert doc["cache"]["key"] == seeds.sampler["cache_key"] and len(doc["cache"]["sha256"]) == 64
    return path, doc


def _edit_seeds(doc: dict[str, Any]) -> None:
    doc["seeds"] = doc["seeds"][:3]  # the hostile case: a valid file with fewer seeds


def _edit_key(doc: dict[str, Any]) -> None:
    doc["cache"]["key"] = "0" * 24


def _older(doc: dict[str, Any]) -> None:
    del doc["cache"]


def _restamped_fewer(doc: dict[str, Any]) -> None:
    from symseed.seeding.make import content_digest

    doc["seeds"] = doc["seeds"][:3]
    doc["cache"]["sha256"] = content_digest(doc)  # consistent, but another environment's?
    doc["env_id"] = "symseed/SafariCar-v0"
    doc["cache"]["sha256"] = content_digest(doc)


DAMAGE = {
    "fewer seeds (still valid JSON)": (_edit_seeds, "does not match its content hash"),
    "another key": (_edit_key, "another cache key"),
    "no content hash (older symseed)": (_older, "has no content hash"),
    "re-hashed, another environment": (_restamped_fewer, "holds seeds of 'symseed/SafariCar-v0'"),
}


@pytest.mark.parametrize("case", sorted(DAMAGE))
def test_a_damaged_cache_is_recomputed_with_one_warning(cached: tuple[Path, dict[str, Any]],
                                                        tmp_path: Path, capfd: Any,
                                                        case: str) -> None:
    path, doc = cached
    good = seeds_for_env(ENV, k=3, cache_dir=tmp_path)
    capfd.readouterr()
    edit, fragment = DAMAGE[case]
    bad = json.loads(json.dumps(doc))
    edit(bad)
    path.write_text(json.dumps(bad))
    again = seeds_for_env(ENV, k=3, cache_dir=tmp_path)
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("symseed: warning: the seed cache file"), err
    assert str(path) in err[0] and fragment in err[0] and "recomputing it" in err[0]
    # the same seeds (a recomputation: only the partitioning's timing may differ)
    assert again.to_json()["seeds"] == good.to_json()["seeds"] and len(again) == len(doc["seeds"])
    rewritten = json.loads(path.read_text())  # replaced by the recomputed file
    assert rewritten["seeds"] == doc["seeds"] and rewritten["cache"]["key"] == doc["cache"]["key"]
    seeds_for_env(ENV, k=3, cache_dir=tmp_path)
    assert capfd.readouterr().err == ""  # and that one is used, silently


@pytest.mark.parametrize("content", [b"", b"{\"schema\": \"symseed.seeds/1\", \"seeds\": [",
                                     b"\xff\xfe not text", b"[1, 2, 3]"],
                         ids=["empty", "truncated", "binary", "a list"])
def test_an_unreadable_cache_is_recomputed(cached: tuple[Path, dict[str, Any]], tmp_path: Path,
                                           capfd: Any, content: bytes) -> None:
    path, doc = cached
    capfd.readouterr()
    path.write_bytes(content)
    again = seeds_for_env(ENV, k=3, cache_dir=tmp_path)
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "symseed: warning: the seed cache file" in err[0], err
    assert len(again) == len(doc["seeds"])


def test_train_from_a_damaged_cache_trains_on_the_recomputed_seeds(
        cached: tuple[Path, dict[str, Any]], tmp_path: Path, capfd: Any) -> None:
    from symseed.cli import main

    path, doc = cached
    bad = json.loads(json.dumps(doc))
    _edit_seeds(bad)
    path.write_text(json.dumps(bad))
    out = tmp_path / "run"
    capfd.readouterr()
    assert main(["train", "--env", ENV, "--algo", "q-learning", "--p-seed", "1", "--episodes",
                 "64", "--seed", "0", "--k", "3", "--cache-dir", str(tmp_path), "--out",
                 str(out), "--no-progress"]) == 0
    err = capfd.readouterr().err
    assert "does not match its content hash" in err
    run = json.loads((out / "run.json").read_text())
    assert run["seeds"]["seeds"] == len(doc["seeds"])  # not 3


def _train_refused(cache: Path, out: Path, capsys: Any, monkeypatch: Any) -> str:
    from symseed.cli import main
    from symseed.seeding import make

    def no_work(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("partitioned before the cache folder was checked")

    monkeypatch.setattr(make, "partition_env", no_work)
    capsys.readouterr()
    assert main(["train", "--env", ENV, "--algo", "q-learning", "--p-seed", "1", "--episodes",
                 "64", "--seed", "0", "--k", "3", "--cache-dir", str(cache), "--out", str(out),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("symseed: error: seed cache f"), err
    assert not out.exists()
    return err[0]


@pytest.mark.parametrize("where", ["a file's child", "/proc"])
def test_a_cache_that_cannot_be_written_is_one_line_before_work(where: str, tmp_path: Path,
                                                                capsys: Any,
                                                                monkeypatch: Any) -> None:
    """`train --cache-dir` into a folder that cannot be made or written ended in a
    NotADirectoryError or PermissionError traceback (exit 1) once the seeds were computed."""
    (tmp_path / "afile").write_text("")
    cache = tmp_path / "afile" / "cache" if where == "a file's child" else \
        Path("/proc/symseed-cache")
    line = _train_refused(cache, tmp_path / "run", capsys, monkeypatch)
    assert str(cache) in line, line


def test_a_cache_file_that_is_a_folder_is_one_line_before_work(
        cached: tuple[Path, dict[str, Any]], tmp_path: Path, capsys: Any,
        monkeypatch: Any) -> None:
    """It got a warning ("cannot be read"), then, after the seeds were computed, the error."""
    path, _doc = cached
    path.unlink()
    path.mkdir()
    line = _train_refused(tmp_path, tmp_path / "run", capsys, monkeypatch)
    assert line == f"symseed: error: seed cache file {str(path)!r} is a directory: give a file name"
