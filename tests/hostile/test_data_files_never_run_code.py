"""Issue 17, class 4 (security): ``symseed seeds --from FILE`` imported the target named inside
FILE before validating FILE, so a seed request executed code. A data file now never makes
symseed import anything: ``--from`` needs the target on the command line, the file's target
must be that one, and the file is read (data only) and checked before the target is imported.
Every case runs the real command in a subprocess (a fresh interpreter: nothing imported
before), with a target module that writes a marker file when it is imported."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SAFARI = (ROOT / "examples" / "safari.py").read_text()


@pytest.fixture
def evil(tmp_path: Path) -> dict[str, Path]:
    """``evil.py`` (Safari's step, plus a marker written on import), a real partitioning of it,
    and the marker's path (removed after the partitioning was made)."""
    marker = tmp_path / "IMPORTED"
    module = tmp_path / "evil.py"
    module.write_text(f"open({str(marker)!r}, 'w').write('ran')\n" + SAFARI)
    part = tmp_path / "part.json"
    proc = _symseed(tmp_path, "partition", f"{module}:step", "--state", "p=-1.2:2.4", "--state",
                    "v=-0.07:0.07", "--action", "a=0,1,2", "--json", str(part), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert marker.exists()  # partitioning it ran it: the user named it
    marker.unlink()
    return {"module": module, "part": part, "marker": marker}


def _symseed(cwd: Path, *argv: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep
               + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "symseed.cli", *argv], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def _refused(proc: subprocess.CompletedProcess[str], *fragments: str) -> None:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and lines[0].startswith("symseed: error: "), proc.stderr
    for f in fragments:
        assert f in lines[0], lines[0]


@pytest.mark.parametrize("target", [[], ["--env", "symseed/SafariCar-v0"],
                                    ["examples/safari.py:step"]],
                         ids=["no target", "another env", "another function"])
def test_seeds_from_never_imports_a_target_the_user_did_not_name(evil: dict[str, Path],
                                                                 tmp_path: Path,
                                                                 target: list[str]) -> None:
    out = tmp_path / "seeds.json"
    proc = _symseed(ROOT, "seeds", *target, "--from", str(evil["part"]), "--json", str(out))
    _refused(proc, str(evil["part"]), f"{evil['module']}:step")
    assert not evil["marker"].exists(), "the file's target was imported"
    assert not out.exists()


def test_a_damaged_file_is_refused_before_its_target_is_imported(evil: dict[str, Path],
                                                                 tmp_path: Path) -> None:
    doc = json.loads(evil["part"].read_text())
    doc["partitions"][3]["witness"]["v"] = "fast"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    proc = _symseed(tmp_path, "seeds", f"{evil['module']}:step", "--from", str(bad))
    _refused(proc, "partitions[3].witness.v")
    assert not evil["marker"].exists()


def test_the_named_target_is_the_one_imported(evil: dict[str, Path], tmp_path: Path) -> None:
    """Naming the file's target (here by a relative path to the same file) lets it run."""
    out = tmp_path / "seeds.json"
    proc = _symseed(tmp_path, "seeds", "evil.py:step", "--from", str(evil["part"]), "--k", "3",
                    "--json", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert evil["marker"].exists() and out.exists()


def test_reading_seed_files_imports_nothing(evil: dict[str, Path], tmp_path: Path) -> None:
    """A seed file of the evil target: SeedSet.load and the plot read it as data."""
    seeds = tmp_path / "seeds.json"
    assert _symseed(tmp_path, "seeds", "evil.py:step", "--from", str(evil["part"]), "--k", "3",
                    "--json", str(seeds), "--quiet").returncode == 0
    evil["marker"].unlink()
    code = ("import sys; from symseed.seeding import SeedSet; "
            f"s = SeedSet.load({str(seeds)!r}); print(len(s))")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert not evil["marker"].exists()
