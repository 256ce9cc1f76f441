"""Issue 17, class 6: Ctrl-C on a sweep (SIGINT to the whole process group, as a terminal and
``timeout -s INT`` send it) printed a traceback from each worker caught in its start-up imports
and, from multiprocessing's resource tracker, "There appear to be 5 leaked semaphore objects".
The workers now start with SIGINT blocked (the command alone handles it and stops them) and
the command releases the stopped pool's semaphores before it exits: stderr has the sweep's own
lines and ``symseed: interrupted``, nothing else, and no worker outlives it."""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from symseed.experiments.backends import _stop_pool

SRC = str(Path(__file__).resolve().parents[2] / "src")
SWEEP = {"name": "cc", "runs": 4, "p_seeds": [0.0],
         "defaults": {"episodes": 64, "eval_every": 0, "eval_episodes": 1,
                      "hyperparams": {"batch": 8}},
         "grid": [{"envs": ["symseed/BrakingCar-v0"], "algos": ["q-learning"]}]}


def test_ctrl_c_on_a_sweep_whose_workers_are_starting(tmp_path: Path) -> None:
    (tmp_path / "sw.yaml").write_text(json.dumps(SWEEP))
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-m", "symseed.cli", "experiment",
                             str(tmp_path / "sw.yaml"), "--out", str(tmp_path / "out"),
                             "--workers", "2", "--no-progress"], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 60
    while not (tmp_path / "out" / "runs").exists() and time.time() < deadline:
        time.sleep(0.02)  # the runs folder is made just before the workers are spawned
    time.sleep(0.3)  # the workers are importing (a spawned worker takes a second or more)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    noise = [line for line in err.splitlines()
             if not line.startswith(("sweep", "[", "symseed: interrupted"))]
    assert noise == [], err
    assert err.strip().splitlines()[-1] == "symseed: interrupted", err
    deadline = time.time() + 10  # the resource tracker ends when it reads the command's end
    while time.time() < deadline:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    raise AssertionError("a process of the sweep outlived it")


def test_a_stopped_pool_leaves_no_thread_to_finalize_its_queues() -> None:
    """The flaky "1 leaked semaphore": the pool's manager thread was never joined (its
    reference was read after ``shutdown`` had dropped it), so it dropped the last reference to
    the pool's queues after the command's own cleanup, and a semaphore's finalizer running in
    it was cut short by the command's exit. The thread has ended when the pool is stopped."""
    for _ in range(3):  # the old race lost the thread about 6 times in 10
        pool = cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        pool.submit(time.sleep, 5)
        thread = pool._executor_manager_thread  # type: ignore[attr-defined]
        assert thread is not None
        _stop_pool(pool)
        assert not thread.is_alive()
