"""Issue 17, hostile pass: a step function that calls ``sys.exit(3)`` on some path ended
``symseed partition`` (and ``seeds``) with exit code 3, no line, no JSON: SystemExit is no
Exception and went past every handler; ``os._exit(0)`` ended it with exit 0 and nothing
written (a wrong answer), ``os.abort()`` and a signal to its own process killed it. Each is
now an unsupported construct at the step's line (exit 2, one line, nothing written)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

import symseed
from symseed.cli import main
from symseed.errors import UnsupportedConstruct

STEP = '''import sys


def step(x):
    if x > 0.5:
        sys.exit(3)
    return x
'''


def exits(x: float) -> float:
    if x > 0.5:
        sys.exit(3)
    return x


def test_partition_refuses_a_step_that_exits() -> None:
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(exits, state={"x": (0.0, 1.0)})
    assert e.value.filename is not None and e.value.filename.endswith(Path(__file__).name)
    assert e.value.lineno == exits.__code__.co_firstlineno + 2
    assert "the step ends the program (SystemExit 3" in str(e.value)


def _refused_in_one_line(command: str, source: str, tmp_path: Path, capsys: Any) -> str:
    """Run ``command`` on a step made of ``source``: exit 2, one line, no file; the line."""
    (tmp_path / "exiting.py").write_text(source)
    out = tmp_path / "p.json"
    assert main([command, f"{tmp_path / 'exiting.py'}:step", "--state", "x=0:1", "--quiet",
                 "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("symseed: error: unsupported construct at "), err
    assert not out.exists()
    return err[0]


def test_the_command_says_it_in_one_line(tmp_path: Path, capsys: Any) -> None:
    line = _refused_in_one_line("partition", STEP, tmp_path, capsys)
    assert line.endswith("exiting.py:6: the step ends the program (SystemExit 3: sys.exit() "
                         "or exit()); symseed cannot follow a run past it"), line


def _exits_by(how: str) -> Any:
    import os
    import signal

    calls = {"os._exit": lambda: os._exit(0), "os.abort": lambda: os.abort(),
             "os.kill": lambda: os.kill(os.getpid(), signal.SIGTERM),
             "os.killpg": lambda: os.killpg(os.getpgrp(), signal.SIGTERM),
             "signal.raise_signal": lambda: signal.raise_signal(signal.SIGINT)}
    end = calls[how]

    def step(x: float) -> float:
        if x > 0.5:
            end()
        return x
    return step


@pytest.mark.parametrize("how", ["os._exit", "os.abort", "os.kill", "os.killpg",
                                 "signal.raise_signal"])
def test_a_step_that_ends_its_process_is_refused(how: str) -> None:
    """``os._exit(0)`` in a step ended ``symseed partition`` with exit 0 and nothing written
    (the analysis runs the step in symseed's own process); os.abort and a signal to its own
    pid ended it too."""
    import os
    import signal

    originals = (os._exit, os.abort, os.kill, os.killpg, signal.raise_signal)
    with pytest.raises(UnsupportedConstruct) as e:
        symseed.partition(_exits_by(how), state={"x": (0.0, 1.0)})
    assert f"the step ends the program ({how}" in str(e.value), str(e.value)
    assert e.value.filename is not None and e.value.filename.endswith(Path(__file__).name)
    assert (os._exit, os.abort, os.kill, os.killpg, signal.raise_signal) == originals


def test_a_signal_to_another_process_is_no_exit(tmp_path: Path) -> None:
    """Only a call that reaches symseed's own process is refused: a probe (signal 0) and a
    signal to another pid go through as the step asked."""
    import os
    import signal
    import subprocess

    child = subprocess.Popen(["sleep", "30"])
    try:
        def step(x: float) -> float:
            os.kill(os.getpid(), 0)
            if x > 0.5:
                os.kill(child.pid, signal.SIGTERM)
            return x

        result = symseed.partition(step, state={"x": (0.0, 1.0)})
        assert len(result.partitions) == 2
        assert child.wait(timeout=10) == -signal.SIGTERM
    finally:
        child.kill()
        child.wait()


OS_EXIT = '''import os


def step(x):
    if x > 0.5:
        os._exit(0)
    return x
'''


@pytest.mark.parametrize("command", ["partition", "seeds"])
def test_os_exit_0_is_one_line_and_exit_2(command: str, tmp_path: Path, capsys: Any) -> None:
    line = _refused_in_one_line(command, OS_EXIT, tmp_path, capsys)
    assert line.endswith("exiting.py:6: the step ends the program (os._exit(0)); symseed "
                         "cannot follow a run past it"), line


def test_training_refuses_an_env_that_ends_the_process() -> None:
    """Training runs the env's step in symseed's process: its ``os._exit(0)`` ended ``symseed
    train`` with exit 0 and nothing written. It is a UsageError at the env's line now, and the
    originals are back afterwards."""
    import os

    from symseed.agents.config import default_config
    from symseed.agents.run import _no_process_end
    from symseed.engine.libimpl.oslib import exits_refused
    from symseed.errors import UsageError

    config = default_config("CartPole-v1", "dqn", p_seed=0.0, budget_steps=100, seed=0)
    original = os._exit
    with pytest.raises(UsageError) as e, exits_refused(), _no_process_end(config):
        os._exit(0)
    assert os._exit is original
    assert str(e.value).startswith("CartPole-v1: the environment ends the process (os._exit(0)) "
                                   f"at {Path(__file__).name}:"), str(e.value)


@pytest.mark.slow  # trains a small DQN (torch)
def test_train_with_an_env_that_calls_os_exit(monkeypatch: Any, tmp_path: Path,
                                              capsys: Any) -> None:
    import os

    from gymnasium.envs.classic_control import cartpole

    original = cartpole.CartPoleEnv.step
    calls = {"n": 0}

    def step(self: Any, action: Any) -> Any:
        calls["n"] += 1
        if calls["n"] > 300:
            os._exit(0)
        return original(self, action)

    monkeypatch.setattr(cartpole.CartPoleEnv, "step", step)
    out = tmp_path / "run"
    assert main(["train", "--env", "CartPole-v1", "--algo", "dqn", "--p-seed", "0", "--budget",
                 "2000", "--seed", "0", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the environment ends the process (os._exit(0))" in err[0], err
    assert not out.exists()
