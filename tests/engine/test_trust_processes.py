"""Fault injection: no process outlives the command, however the command ends (issue 6)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from symseed.solvers.worker import SolverProcess

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")

SLOW_STEP = textwrap.dedent("""
    import math
    import time

    def step(x):
        time.sleep(0.02)
        k = int(x * 1000)  # 2,001 pinned values, solver queries each: long mid-analysis
        # z3 answers in-process; a branch that only cvc5 can try brings up the solver child
        if math.sin(math.exp(x) ** 2 + k) > 0.99999999999 and math.cos(x) < 0.7:
            return -1
        return k
""")


def _stat(pid: int) -> tuple[int, int, str] | None:
    """(ppid, pgid, state) of a live process, None when gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    fields = text.rsplit(")", 1)[1].split()
    return int(fields[1]), int(fields[2]), fields[0]


def _group(pgid: int) -> list[int]:
    """Live (not zombie) processes of the process group."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            st = _stat(int(d))
            if st is not None and st[1] == pgid and st[2] not in ("Z", "X"):
                out.append(int(d))
    return out


def _wait_for(cond, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_solver_child_dies_with_the_command(tmp_path, sig):
    target = tmp_path / "slow_step.py"
    target.write_text(SLOW_STEP)
    exe = Path(sys.executable).with_name("symseed")
    proc = subprocess.Popen([str(exe), "partition", f"{target}:step", "--state", "x=-1:1", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        # mid-analysis: the solver child is up
        assert _wait_for(lambda: len(_group(proc.pid)) >= 2, 60), "the solver child never started"
        assert proc.poll() is None
        os.kill(proc.pid, sig)
        proc.wait(10)
        assert _wait_for(lambda: not _group(proc.pid), 5), _group(proc.pid)
        # nobody holds the command's stdout any more: reading it ends (``| tee`` does not hang)
        assert proc.stdout is not None
        proc.stdout.read()
    finally:
        for pid in _group(proc.pid):
            os.kill(pid, signal.SIGKILL)
        proc.wait(5)


def test_solver_child_exits_when_its_pipe_closes():
    sp = SolverProcess()
    sp._ensure()
    child = sp._proc.pid
    sp._conn.close()  # as if the parent had gone: the child sees EOF, having closed its copy
    assert _wait_for(lambda: _stat(child) is None or _stat(child)[2] in ("Z", "X"), 5)
    sp._proc.join(1)
