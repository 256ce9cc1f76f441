"""Issue 17, class 6: Ctrl-C during the first second of a command, while its modules import
(``timeout -s INT 0.5 symseed ...``), printed a KeyboardInterrupt traceback from whichever
module was importing. The command now handles it from its first import of symseed on: exit
130 and ``symseed: interrupted``. Imported as a library, symseed leaves SIGINT alone.

(Python's own start-up, before the console script imports symseed, is a few tens of
milliseconds no package can reach.)"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SRC = str(Path(__file__).resolve().parents[2] / "src")
ENV = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _run(code: str, *argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code, *argv], env=ENV, capture_output=True,
                          text=True, timeout=60)


def test_an_interrupt_while_importing_is_one_line(tmp_path: Path) -> None:
    """Deterministic: SIGINT 50 ms into a console script's import of symseed (which takes
    several times that); the script is named ``symseed``, as the installed one is."""
    script = tmp_path / "symseed"
    script.write_text("import os, signal, threading\n"
                      "threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()\n"
                      "import symseed.cli\n"
                      "import time; time.sleep(5); print('not reached')\n")
    done = subprocess.run([sys.executable, str(script)], env=ENV, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 130, done
    assert done.stderr == "symseed: interrupted\n" and done.stdout == "", done


def test_a_library_import_leaves_sigint_alone_and_main_takes_it_back() -> None:
    """Imported by a program, symseed does not touch SIGINT; in the command, main() makes
    Ctrl-C a KeyboardInterrupt again once it runs (the command's cleanup relies on it)."""
    code = ("import signal, sys; import symseed; import symseed.lifetime as L\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)\n"
            "sys.orig_argv[1:] = ['/usr/bin/symseed']; L.quiet_interrupts_while_starting()\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)\n"
            "L.starting_done()\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    done = _run(code)
    assert done.returncode == 0 and done.stdout == "True\nFalse\nTrue\n", done


@pytest.mark.parametrize("delay", [0.3, 0.8])
def test_the_command_interrupted_early(delay: float) -> None:
    """The real command, interrupted at a time that falls in its imports on a busy machine
    (or just after them, where main() answers the same). Acrobot's partition runs to its
    timeout (a minute), so on an idle machine too the signal comes before the end."""
    proc = subprocess.Popen([sys.executable, "-m", "symseed.cli", "partition", "--env",
                             "Acrobot-v1", "--timeout", "60", "--quiet"], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "symseed: interrupted", err
