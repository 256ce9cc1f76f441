"""The layering of the package, as pyproject.toml's import-linter contracts state it: every
module imports only from its own layer and the layers below (core, solvers, engine, envs,
partitioning/targets, seeding, agents, experiments, cli), the contract names every top-level
module (``exhaustive``), and no sibling modules import each other in a cycle (deferred imports
inside functions included)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_are_kept():
    code = ("import sys; from importlinter.cli import lint_imports; "
            "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True, no_logo=True))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "2 kept, 0 broken" in r.stdout, r.stdout
