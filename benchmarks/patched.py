"""The cost of one ``libimpl.patched()`` (entered once per concolic run), with and without the
JAX stack imported: the number of module bindings it rebinds, and microseconds per call.

    .venv/bin/python benchmarks/patched.py      # writes benchmarks/results-patched.md

Each measurement runs in a fresh interpreter (what is imported decides the bindings).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

PROBE = """
import sys, time
if {jax}:
    import jax, flax, optax, rejax, gymnax  # noqa: F401
import symseed  # noqa: F401
from symseed.engine import libimpl
n = len(libimpl._module_bindings())
t = time.perf_counter()
for _ in range(2000):
    with libimpl.patched([]):
        pass
print(n, (time.perf_counter() - t) / 2000 * 1e6)
"""


def measure(with_jax: bool) -> tuple[int, float]:
    out = subprocess.run([sys.executable, "-c", PROBE.format(jax=with_jax)], check=True,
                         capture_output=True, text=True).stdout.split()
    return int(out[0]), float(out[1])


def main() -> int:
    rows = [("without jax", *measure(False)), ("with the JAX stack imported", *measure(True))]
    base = rows[0][2]
    lines = ["# `libimpl.patched()`: the cost of one concolic run's patching (benchmarks/patched.py)",
             "", "| process | bindings | us per patched() | ratio |", "|---|---:|---:|---:|"]
    lines += [f"| {name} | {n} | {us:.1f} | {us / base:.2f} |" for name, n, us in rows]
    lines += ["", "Before the JAX stack was skipped (commit 6132592, same machine, same day): "
              "1,520 bindings and 2,356 us with jax imported, 76 and 116 us without (20x).", ""]
    text = "\n".join(lines)
    Path(__file__).with_name("results-patched.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
