"""The package is fully typed (it ships py.typed): ``mypy``, configured in pyproject.toml's
``[tool.mypy]`` (the same check as ``./run typecheck``), checks every module of src/symseed and
reports no error; each ``# type: ignore`` names the error it silences and says why."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_checks_every_module_and_reports_no_error():
    # cwd=ROOT: mypy reads pyproject.toml (files, python_version, the untyped packages) and keeps
    # its incremental cache in .mypy_cache (about 25 s from a cold cache on one core here)
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-color-output"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    errors = [line for line in r.stdout.splitlines() if ": error:" in line]
    assert r.returncode == 0 and not errors, r.stdout + r.stderr
    m = re.search(r"no issues found in (\d+) source files", r.stdout)
    assert m is not None, r.stdout + r.stderr
    assert int(m.group(1)) == len(list((ROOT / "src" / "symseed").rglob("*.py")))


#: ``# type: ignore[code, ...]`` then, after two spaces, ``# why`` on the same line
_IGNORE = re.compile(r"# type: ignore(?P<codes>\[[a-z-]+(, [a-z-]+)*\])?(?P<rest>.*)$")


def test_every_type_ignore_names_its_error_and_says_why():
    bare = []
    for path in sorted((ROOT / "src" / "symseed").rglob("*.py")):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = _IGNORE.search(line)
            if m and (m["codes"] is None or not re.match(r"  # \S", m["rest"])):
                bare.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not bare, "a type: ignore needs [its-code]  # and a reason:\n" + "\n".join(bare)
