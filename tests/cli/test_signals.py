"""SIGTERM and SIGHUP stop ``symseed partition`` like Ctrl-C: exit 128 + the signal's number
(130 SIGINT, 143 SIGTERM, 129 SIGHUP), one line on stderr, no JSON or temporary file written,
and no process of the command left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

SLOW = '''\
import os
import time


def step(x, a):
    open(os.environ["SYMSEED_TEST_MARK"], "a").close()
    time.sleep(0.01)
    return 1 if x > 0.5 else 0
'''


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("sig,code,line", [
    (signal.SIGTERM, 143, "symseed: terminated by SIGTERM"),
    (signal.SIGHUP, 129, "symseed: terminated by SIGHUP"),
    (signal.SIGINT, 130, "symseed: interrupted"),
], ids=["SIGTERM", "SIGHUP", "SIGINT"])
def test_signal_stops_the_command_cleanly(tmp_path, sig, code, line):
    src = tmp_path / "slow.py"
    src.write_text(SLOW)
    mark = tmp_path / "started"
    out = tmp_path / "out.json"
    exe = os.path.join(os.path.dirname(sys.executable), "symseed")
    values = ",".join(str(i) for i in range(2000))  # far more work than the test waits for
    proc = subprocess.Popen([exe, "partition", f"{src}:step", "--state", "x=0:1", "--action",
                             f"a={values}", "--json", str(out), "--no-progress"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, SYMSEED_TEST_MARK=str(mark)), start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while not mark.exists():  # the analysis (and its solver process) has started
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the analysis never started"
            time.sleep(0.05)
        time.sleep(0.5)
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == code, stderr
    assert stderr.strip().splitlines()[-1] == line, stderr
    assert "Traceback" not in stderr
    assert stdout == ""
    assert not out.exists()
    assert [n for n in os.listdir(tmp_path) if n.startswith(".symseed-")] == []
    deadline = time.monotonic() + 5  # the solver child goes with the command
    while _group_alive(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _group_alive(proc.pid), "a process of the command outlived it"


def test_stdout_closed_early_exits_141_without_a_traceback(tmp_path):
    """``symseed partition ... | head -1``: SIGPIPE style (128 + 13), not 1 ("incomplete")."""
    exe = os.path.join(os.path.dirname(sys.executable), "symseed")
    proc = subprocess.Popen([exe, "partition", "--env", "symseed/OfficeWorld1-v0", "--no-progress"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=dict(os.environ, COLUMNS="80"))
    proc.stdout.close()  # before the table is written (startup alone takes a second)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 141, stderr
    assert b"Traceback" not in stderr and b"Exception ignored" not in stderr
