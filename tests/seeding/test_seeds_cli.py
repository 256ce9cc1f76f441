"""``symseed seeds`` and ``symseed plot``: outputs, determinism, and bad input (exit 2, nothing written)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from symseed.cli import main
from symseed.seeding import SeedSet

REPO = Path(__file__).resolve().parents[2]
SAFARI_ARGS = ["examples/safari.py:step", "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07",
               "--action", "a=0,1,2"]


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def safari_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    assert main(["partition", "--env", "symseed/SafariCar-v0", "--json", str(d / "part.json"),
                 "--seed", "4", "--quiet"]) == 0
    assert main(["seeds", "--env", "symseed/SafariCar-v0", "--k", "6", "--seed", "4",
                 "--json", str(d / "seeds.json"), "--quiet"]) == 0
    return d


def test_seeds_env_writes_a_seed_file_and_prints_coverage(tmp_path, capsys):
    out_file = tmp_path / "s.json"
    code, out, err = run(["seeds", "--env", "symseed/BrakingCar-v0", "--k", "5", "--json",
                          str(out_file)], capsys)
    assert code == 0, err
    assert "coverage: 25/25 partitions hit (100.0%), zero-measure 0/0" in out
    data = json.loads(out_file.read_text())
    assert data["schema"] == "symseed.seeds/1" and data["env_id"] == "symseed/BrakingCar-v0"
    seeds = SeedSet.from_json(data).validate("symseed/BrakingCar-v0")
    assert {s["origin"] for s in data["seeds"]} == {"witness", "noise"}
    assert all(len(seeds.seeds_of(pid)) <= 6 for pid in seeds.partition_ids)


def test_same_seed_same_file_other_seed_other_seeds(safari_files, tmp_path, capsys):
    again = tmp_path / "again.json"
    assert run(["seeds", "--env", "symseed/SafariCar-v0", "--k", "6", "--seed", "4", "--json",
                str(again), "--quiet"], capsys)[0] == 0
    first = json.loads((safari_files / "seeds.json").read_text())
    second = json.loads(again.read_text())
    assert first["seeds"] == second["seeds"]
    other = tmp_path / "other.json"
    assert run(["seeds", "--env", "symseed/SafariCar-v0", "--k", "6", "--seed", "5", "--json",
                str(other), "--quiet"], capsys)[0] == 0
    assert json.loads(other.read_text())["seeds"] != first["seeds"]


def test_from_a_saved_partitioning_gives_the_same_seeds(safari_files, tmp_path, capsys):
    out_file = tmp_path / "from.json"
    code, out, err = run(["seeds", "--env", "symseed/SafariCar-v0", "--from",
                          str(safari_files / "part.json"), "--k", "6", "--seed", "4", "--json",
                          str(out_file)], capsys)
    assert code == 0, err
    assert "coverage: 42/42" in out
    assert (json.loads(out_file.read_text())["seeds"]
            == json.loads((safari_files / "seeds.json").read_text())["seeds"])


def test_cli_and_seeds_for_env_agree(safari_files, tmp_path):
    from symseed.seeding import seeds_for_env

    api = seeds_for_env("symseed/SafariCar-v0", k=6, seed=4, cache_dir=tmp_path)
    assert (api.to_json()["seeds"]
            == json.loads((safari_files / "seeds.json").read_text())["seeds"])


def test_function_target_and_walk(tmp_path, capsys):
    out_file = tmp_path / "walk.json"
    code, out, err = run(["seeds", *SAFARI_ARGS, "--method", "walk", "--k", "4", "--json",
                          str(out_file)], capsys)
    assert code == 0, err
    data = json.loads(out_file.read_text())
    assert data["env_id"] is None and data["sampler"]["method"] == "walk"
    assert {s["origin"] for s in data["seeds"]} == {"witness", "walk"}


def test_json_to_stdout_keeps_stdout_clean(capsys):
    code, out, err = run(["seeds", "--env", "symseed/BrakingCar-v0", "--k", "2", "--json", "-"],
                         capsys)
    assert code == 0
    assert json.loads(out)["schema"] == "symseed.seeds/1"
    assert "coverage:" in err


@pytest.mark.parametrize("extra, message", [
    (["--k", "0"], "k (seeds per partition) must be a positive integer, got 0"),
    (["--k", "-2"], "must be a positive integer"),
    (["--method", "mcmc"], "unknown sampling method 'mcmc': use one of noise, walk"),
    (["--method", "walk", "--noise", "0.1"], "the walk method has no noise scale"),
    (["--noise", "0"], "noise must be a positive number"),
    (["--noise", "1e308"], "noise must be at most 100 (a standard deviation of 100 bound widths"),
])
def test_bad_options_exit_2_and_write_nothing(tmp_path, capsys, extra, message):
    out_file = tmp_path / "never.json"
    code, out, err = run(["seeds", "--env", "symseed/SafariCar-v0", "--json", str(out_file),
                          *extra], capsys)
    assert code == 2 and message in err
    assert err.count("\n") <= 2
    assert not out_file.exists() and list(tmp_path.iterdir()) == []


def test_bad_from_files_exit_2_and_write_nothing(safari_files, tmp_path, capsys):
    out_file = tmp_path / "never.json"
    part = json.loads((safari_files / "part.json").read_text())
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({**part, "partitions": []}))
    cases = [
        (["--from", str(tmp_path / "missing.json")], "no such file"),
        (["--from", str(empty)], "has no partitions: nothing to seed from"),
        (["--from", str(safari_files / "seeds.json")], "is not a symseed.partitioning/1 file"),
        # the file alone names no target to run; another target than the file's is refused
        (["--from", str(safari_files / "part.json")], "name that target on the command line"),
        (["--from", str(safari_files / "part.json"), "--env", "symseed/BrakingCar-v0"],
         "is a partitioning of --env symseed/SafariCar-v0, not of --env symseed/BrakingCar-v0"),
        (["--from", str(safari_files / "part.json"), "--env", "symseed/SafariCar-v0",
          "--state", "p=0:1"], "give no --state or --action"),
    ]
    for extra, message in cases:
        code, _out, err = run(["seeds", *extra, "--json", str(out_file)], capsys)
        assert code == 2 and message in err, (extra, err)
        assert not out_file.exists()


def test_plot_writes_a_png_and_refuses_bad_axes(safari_files, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png = tmp_path / "safari.png"
    code, out, err = run(["plot", str(safari_files / "seeds.json"), "--out", str(png),
                          "--resolution", "60"], capsys)
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {png}" in out
    part_png = tmp_path / "part.png"
    assert run(["plot", str(safari_files / "part.json"), "--out", str(part_png), "--resolution",
                "40"], capsys)[0] == 0
    bad = [
        (["--x", "p", "--y", "p"], "--x and --y must differ"),
        (["--x", "p", "--y", "w"], "'w' is not a symbolic state variable"),
        (["--fix", "v=0.0"], "not a variable to fix"),
    ]
    never = tmp_path / "never.png"
    for extra, message in bad:
        code, _out, err = run(["plot", str(safari_files / "seeds.json"), "--out", str(never),
                               *extra], capsys)
        assert code == 2 and message in err, err
        assert not never.exists()
    code, _out, err = run(["plot", str(safari_files / "seeds.json"), "--out",
                           str(tmp_path / "x.jpg")], capsys)
    assert code == 2 and "must name a .png file" in err


def test_plot_more_than_two_variables_needs_axes(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from symseed.seeding import make_seeds

    from seeding_cache import partitioning_of

    seeds = tmp_path / "ow.json"
    make_seeds(partitioning_of("symseed/OfficeWorld1-v0"), k=1, env_id="symseed/OfficeWorld1-v0").save(seeds)
    code, _out, err = run(["plot", str(seeds), "--out", str(tmp_path / "a.png")], capsys)
    assert code == 2 and "choose two with --x NAME --y NAME" in err
    code, _out, err = run(["plot", str(seeds), "--out", str(tmp_path / "b.png"), "--x", "col",
                           "--y", "row", "--fix", "has_coffee=1", "--fix", "has_mail=7"], capsys)
    assert code == 2 and "has_mail=7.0 is outside its bounds" in err
    assert run(["plot", str(seeds), "--out", str(tmp_path / "c.png"), "--x", "col", "--y", "row",
                "--fix", "has_coffee=1"], capsys)[0] == 0
