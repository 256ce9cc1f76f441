"""Hostile tests of ``symseed report`` and the table built from records: bad input is one line
and exit 2, never a report silently built from something else."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main
from symseed.targets import import_file


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A one-cell sweep (two runs at 0%) with its run folders and records."""
    from symseed.experiments import LocalBackend, SweepConfig, run_sweep
    from symseed.experiments.runner import agents_task

    out = tmp_path_factory.mktemp("hostile-report")
    sweep = SweepConfig.from_dict({
        "name": "hostile-report", "runs": 2, "p_seeds": [0.0],
        "defaults": {"episodes": 10, "eval_every": 5, "eval_episodes": 2,
                     "hyperparams": {"batch": 5}},
        "grid": [{"envs": ["symseed/SafariCar-v0"], "algos": ["q-learning"]}]})
    run_sweep(sweep, out, backend=LocalBackend(1), task=agents_task, progress=False)
    return out


@pytest.mark.parametrize("kind", ["file", "missing"])
def test_hostile_report_records_not_a_directory_is_refused(swept: Path, tmp_path: Path,
                                                           capsys: Any, kind: str) -> None:
    """``--records`` naming a file, or a folder that does not exist (a typo), was ignored: the
    report was built from the run folders, exit 0."""
    records = tmp_path / "records.txt"
    if kind == "file":
        records.write_text("not a folder\n")
    before = (swept / "results.parquet").read_bytes()
    code = main(["report", str(swept), "--out", str(tmp_path / "rep"), "--records", str(records)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "--records" in err
    assert not (tmp_path / "rep").exists()
    assert (swept / "results.parquet").read_bytes() == before


def test_hostile_write_table_refuses_records_that_are_a_file(swept: Path, tmp_path: Path) -> None:
    from symseed.errors import UsageError
    from symseed.experiments.runner import write_table

    f = tmp_path / "records"
    f.write_text("x")
    with pytest.raises(UsageError, match="not a directory"):
        write_table(swept, f)


def test_hostile_report_of_a_sweep_resumed_from_committed_records_covers_them(
        swept: Path, tmp_path: Path, capsys: Any) -> None:
    """A sweep resumed on a fresh machine from committed records (``--records DIR``) and then
    reported as the sweep itself advises (``next: symseed report OUT``) reported only the runs
    run on this machine, exit 0: the default records folder OUT/records holds only those."""
    import shutil

    from symseed.experiments import LocalBackend, run_sweep
    from symseed.experiments.runner import agents_task, expand, load_sweep

    sweep = load_sweep(swept)
    specs = expand(sweep)
    committed = tmp_path / "committed"
    committed.mkdir()
    shutil.copy(swept / "records" / f"{specs[0].run_id}.json.gz", committed)
    out = tmp_path / "fresh"
    outcome = run_sweep(sweep, out, backend=LocalBackend(1), task=agents_task, progress=False,
                        records=committed)
    assert outcome.skipped == 1 and outcome.done == 1
    from symseed.experiments.runner import load_records

    assert len(list(load_records(out))) == 2  # the API reads the sweep's records folder too
    try:
        code = main(["report", str(out), "--out", str(tmp_path / "rep")])
    except SystemExit as e:  # pragma: no cover
        code = e.code
    err = capsys.readouterr()
    if code == 0:  # then it must cover every finished run of the sweep, both of them
        import pyarrow.parquet as pq

        t = pq.read_table(out / "results.parquet")
        assert len(set(t["run_id"].to_pylist())) == 2, err.err
    else:
        assert code == 2 and str(committed) in err.err, err.err


@pytest.mark.parametrize("content", ["{\"schema\": \"symseed.sweep/1\", \"sess", "[1, 2]"])
def test_hostile_a_damaged_manifest_is_refused_not_overwritten(swept: Path, tmp_path: Path,
                                                               capsys: Any, content: str) -> None:
    """A damaged manifest.json (the sweep's history of sessions): the report raised a
    traceback, and the next sweep session silently replaced it with its own session alone."""
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(swept, out)
    (out / "manifest.json").write_text(content)
    (tmp_path / "sw.yaml").write_text((out / "sweep.yaml").read_text())
    capsys.readouterr()
    for argv in (["report", str(out), "--out", str(tmp_path / "rep")],
                 ["experiment", str(tmp_path / "sw.yaml"), "--out", str(out), "--no-progress"]):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1 and "manifest.json" in err, err
    assert (out / "manifest.json").read_text() == content


@pytest.mark.parametrize("where", ["file", "below a file"])
def test_hostile_report_out_that_cannot_be_a_folder_is_one_line(swept: Path, tmp_path: Path,
                                                                capsys: Any, where: str) -> None:
    """``symseed report R --out FILE`` (or FILE/sub): FileExistsError / NotADirectoryError
    tracebacks, after results.parquet had been rewritten."""
    f = tmp_path / "afile"
    f.write_text("x")
    out = f if where == "file" else f / "sub"
    capsys.readouterr()
    code = main(["report", str(swept), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "--out" in err, err
    assert f.read_text() == "x"


@pytest.mark.parametrize("content", [b"name: [unclosed\n", b"\xff\xfe"])
def test_hostile_a_damaged_sweep_yaml_is_one_line(swept: Path, tmp_path: Path, capsys: Any,
                                                  content: bytes) -> None:
    """OUT/sweep.yaml not valid YAML (or not text): yaml.YAMLError / UnicodeDecodeError
    tracebacks from symseed report."""
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(swept, out)
    (out / "sweep.yaml").write_bytes(content)
    capsys.readouterr()
    code = main(["report", str(out), "--out", str(tmp_path / "rep")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "sweep.yaml" in err, err
    assert (out / "sweep.yaml").read_bytes() == content


def test_hostile_results_moved_elsewhere_still_report(swept: Path, tmp_path: Path,
                                                      capsys: Any) -> None:
    """Results committed and reported from another path (another machine): the manifest's
    records folder must not pin the old location."""
    import shutil

    from symseed.experiments import LocalBackend, run_sweep
    from symseed.experiments.runner import agents_task, load_sweep

    orig = tmp_path / "orig"
    shutil.copytree(swept, orig)
    shutil.rmtree(orig / "runs")  # only what is committed: records, sweep, manifest
    run_sweep(load_sweep(orig), orig, backend=LocalBackend(1), task=agents_task,
              progress=False)  # a session here (nothing to run)
    moved = tmp_path / "elsewhere" / "results"
    moved.parent.mkdir()
    orig.rename(moved)
    capsys.readouterr()
    assert main(["report", str(moved), "--out", str(tmp_path / "rep")]) == 0, \
        capsys.readouterr().err


@pytest.mark.parametrize("what", ["no such folder", "no comparisons.json", "damaged json"])
def test_hostile_verify_comparisons_bad_input_is_exit_2(swept: Path, tmp_path: Path,
                                                        capsys: Any, what: str) -> None:
    """tools/verify_comparisons.py exits 1 for 'mismatches found': a missing or damaged input
    raised a traceback, exit 1, read as a mismatch."""
    import shutil

    tool = Path(__file__).resolve().parents[2] / "tools" / "verify_comparisons.py"
    mod = import_file(tool, "verify_comparisons_h")
    d = tmp_path / "r"
    if what != "no such folder":
        shutil.copytree(swept, d)
        shutil.rmtree(d / "report", ignore_errors=True)
        if what == "damaged json":
            (d / "comparisons.json").write_text("{\"pairs\": [")
    capsys.readouterr()
    assert mod.main([str(d)]) == 2
    out = capsys.readouterr()
    assert len((out.err + out.out).strip().splitlines()) == 1


def test_hostile_report_of_a_sweep_without_finished_runs_writes_nothing(
        tmp_path: Path, capsys: Any) -> None:
    """A sweep folder with its sweep.yaml but no finished run: the report was refused (exit 2)
    after it had written an empty results.parquet into the sweep's folder."""
    from symseed.experiments.presets import preset

    sweep_dir = tmp_path / "sweep"
    sweep_dir.mkdir()
    (sweep_dir / "sweep.yaml").write_text(preset("demo").to_yaml())
    code = main(["report", str(sweep_dir), "--out", str(tmp_path / "rep")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.strip().splitlines() == [f"symseed: error: {str(sweep_dir)!r}: no finished runs "
                                        "to report on"]
    assert sorted(p.name for p in sweep_dir.iterdir()) == ["sweep.yaml"]
    assert not (tmp_path / "rep").exists()


def test_hostile_report_of_a_single_ratio_says_there_is_nothing_to_compare(
        swept: Path, tmp_path: Path, capsys: Any) -> None:
    """A sweep at 0% alone: the report printed the header of the '0% vs the best mixture' table
    over no row, and the verdicts said 'inconclusive' without saying why."""
    assert main(["report", str(swept), "--out", str(tmp_path / "rep")]) == 0, \
        capsys.readouterr().err
    md = (tmp_path / "rep" / "report.md").read_text()
    section = md.split("## Per environment x algorithm: 0% vs the best mixture")[1]
    section = section.split("\n## ")[0]
    assert "| env / algo / base |" not in section
    assert "No environment x algorithm has both 0% and a mixture (0 < p) in these results: " \
           "nothing to compare." in section
    assert "- symseed/SafariCar-v0 / q-learning: inconclusive (no mixture of this claim in " \
           "these results)" in md
