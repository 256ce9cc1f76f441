"""The code is lint-clean: ``ruff check``, configured in pyproject.toml's ``[tool.ruff]`` (rules,
line length, the ignores with their reasons), reports nothing in src, tests, benchmarks, tools
and examples."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_reports_no_finding():
    # cwd=ROOT: ruff reads pyproject.toml ([tool.ruff]'s include lists the folders it checks)
    r = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format",
                        "concise", "."], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "All checks passed" in r.stdout, r.stdout + r.stderr
