"""Runs name the CPU they ran on (``versions.cpu``): XLA compiles the JAX learners for the host
CPU, so a JAX record re-done on another CPU may differ in its last bits, and
tools/rerun_record.py says so when the record names another CPU or none."""

from __future__ import annotations

import hashlib
import platform
from pathlib import Path

from symseed.agents.runinfo import cpu, versions
from symseed.targets import import_file

REPO = Path(__file__).resolve().parents[2]
RERUN = import_file(REPO / "tools" / "rerun_record.py", "rerun_record")


def test_versions_name_this_cpu_by_model_and_flags() -> None:
    name = versions()["cpu"]
    assert name == cpu()
    text = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    model = next((line.partition(":")[2].strip() for line in text.splitlines()
                  if line.partition(":")[0].strip() == "model name"), None)
    if model:
        assert name.startswith(model + " [")
    flags = next((line.partition(":")[2].split() for line in text.splitlines()
                  if line.partition(":")[0].strip() in ("flags", "Features")), None)
    if flags:
        digest = hashlib.sha256(" ".join(sorted(flags)).encode()).hexdigest()[:8]
        assert name.endswith(f"[{platform.machine()}, flags {digest}]")


def test_rerun_notes_a_jax_record_of_another_or_unnamed_cpu() -> None:
    here = cpu()
    jax = {"config": {"impl": "jax"}, "versions": {"cpu": here}}
    assert RERUN.cpu_note(jax, here) is None
    other = {"config": {"impl": "jax"}, "versions": {"cpu": "Intel(R) Xeon(R) [x86_64, flags 0]"}}
    note = RERUN.cpu_note(other, here)
    assert note is not None and "another CPU (Intel(R) Xeon(R) [x86_64, flags 0])" in note
    unnamed = {"config": {"impl": "jax"}, "versions": {"commit": "abc"}}
    note = RERUN.cpu_note(unnamed, here)
    assert note is not None and "does not name" in note and here in note
    tabular = {"config": {"algo": "q-learning"}, "versions": {}}
    assert RERUN.cpu_note(tabular, here) is None


def test_emulation_runs_symseed_under_qemu_with_a_known_cpu_model(tmp_path: Path,
                                                                   capsys) -> None:
    import sys

    import pytest

    qemu = tmp_path / "qemu-x86_64-static"
    qemu.write_text("#!/bin/sh\nprintf 'Available CPUs:\\nx86 Haswell-noTSX  Intel Core "
                    "Processor (Haswell, no TSX)\\nx86 EPYC-Milan  (alias)\\n'\n")
    qemu.chmod(0o755)
    assert RERUN.emulation_prefix("Haswell-noTSX", str(qemu)) == [
        str(qemu), "-cpu", "Haswell-noTSX", sys.executable]
    with pytest.raises(SystemExit) as e:
        RERUN.emulation_prefix("Haswel", str(qemu))
    assert e.value.code == 2
    assert "'Haswel' is not a CPU model of" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        RERUN.emulation_prefix("Haswell-noTSX", None)
    assert e.value.code == 2
    assert "qemu-user-static" in capsys.readouterr().err
