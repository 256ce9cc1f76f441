"""The ``--json`` file: written atomically with the usual permissions, never half-written, never
through a symbolic link or into a FIFO, and ``--json -`` carries JSON only, whatever the step
prints."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys

import pytest

from symseed.cli import main
from symseed.cli._common import _write_json

from symseed_testkit import REPO, check_schema

STEP = "def step(x):\n    return 1 if x > 0.5 else 0\n"


@pytest.fixture
def step_file(tmp_path):
    p = tmp_path / "step.py"
    p.write_text(STEP)
    return p


def partition(step_file, json_path, *extra):
    return main(["partition", f"{step_file}:step", "--state", "x=0:1", "--json", str(json_path),
                 "--quiet", *extra])


def leftovers(d):
    return [n for n in os.listdir(d) if n.startswith(".symseed-")]


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_a_new_file_honours_the_umask(tmp_path, step_file, umask_022):
    out = tmp_path / "out.json"
    assert partition(step_file, out) == 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o644
    os.umask(0o027)
    out2 = tmp_path / "out2.json"
    assert partition(step_file, out2) == 0
    assert stat.S_IMODE(out2.stat().st_mode) == 0o640
    check_schema(json.loads(out.read_text()))


def test_a_replaced_file_keeps_its_mode(tmp_path, step_file, umask_022):
    out = tmp_path / "out.json"
    out.write_text("old")
    out.chmod(0o640)
    assert partition(step_file, out) == 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    assert json.loads(out.read_text())["schema"] == "symseed.partitioning/1"


@pytest.mark.parametrize("failure", [OSError(28, "No space left on device"), KeyboardInterrupt()],
                         ids=["disk-full", "interrupt"])
def test_no_temporary_file_is_left_behind_on_failure(tmp_path, monkeypatch, failure):
    out = tmp_path / "out.json"
    out.write_text("previous")

    def fail(*args, **kwargs):
        raise failure
    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises((type(failure), Exception)):
        _write_json(str(out), {"schema": "x"})
    assert leftovers(tmp_path) == []
    assert out.read_text() == "previous"  # the old file stays whole


def test_a_symlink_is_refused_not_replaced(tmp_path, step_file, capsys):
    real = tmp_path / "real.json"
    real.write_text("mine")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    assert partition(step_file, link) == 2
    err = capsys.readouterr().err
    assert err.strip() == (f"symseed: error: --json {str(link)!r} is a symbolic link: symseed does "
                           "not replace links (give the file it points to, or another name)")
    assert link.is_symlink() and real.read_text() == "mine"
    assert leftovers(tmp_path) == []


def test_a_dangling_symlink_is_refused(tmp_path, step_file, capsys):
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "nowhere.json")
    assert partition(step_file, link) == 2
    assert "is a symbolic link" in capsys.readouterr().err
    assert link.is_symlink() and not (tmp_path / "nowhere.json").exists()


def test_a_fifo_is_refused_not_replaced(tmp_path, step_file, capsys):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    assert partition(step_file, fifo) == 2
    err = capsys.readouterr().err
    assert f"--json {str(fifo)!r} is a FIFO: symseed writes regular files only" in err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert leftovers(tmp_path) == []


PRINTS = '''\
import os
import sys


def step(x):
    print("print from the step", x > 0.5)
    sys.stdout.write("sys.stdout.write from the step\\n")
    os.write(1, b"fd 1 from the step\\n")
    return 1 if x > 0.5 else 0
'''


def test_what_the_step_prints_goes_to_stderr_not_into_json_stdout(tmp_path):
    src = tmp_path / "prints.py"
    src.write_text(PRINTS)
    exe = os.path.join(os.path.dirname(sys.executable), "symseed")
    proc = subprocess.run([exe, "partition", f"{src}:step", "--state", "x=0:1", "--json", "-"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    j = json.loads(proc.stdout)  # nothing but the JSON
    check_schema(j)
    assert len(j["partitions"]) == 2
    for line in ("print from the step", "sys.stdout.write from the step", "fd 1 from the step"):
        assert line in proc.stderr


def test_what_the_step_prints_in_process(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    src = tmp_path / "prints2.py"
    src.write_text(PRINTS.replace('    os.write(1, b"fd 1 from the step\\n")\n', ""))
    code = main(["partition", f"{src}:step", "--state", "x=0:1", "--json", "-", "--no-progress"])
    out, err = capsys.readouterr()
    assert code == 0
    assert json.loads(out)["schema"] == "symseed.partitioning/1"
    assert "print from the step" in err and "print from the step" not in out
