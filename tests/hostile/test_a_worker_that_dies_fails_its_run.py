"""Issue 17, hostile pass: a run whose worker process died (the env's step called
``os._exit(0)``, a signal, the out-of-memory killer) ended ``symseed experiment`` in a
``BrokenProcessPool`` traceback. The runs in flight are now started again in a new pool once; a
run in flight at a second death fails in one line (``WorkerDied``) and gets no folder, and the
other runs go on."""

from __future__ import annotations

import concurrent.futures as cf
import os
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import pytest

from symseed.experiments.backends import LocalBackend, WorkerDied, _after_a_break


def _future(result: Any = None, error: BaseException | None = None) -> cf.Future[Any]:
    f: cf.Future[Any] = cf.Future()
    if error is not None:
        f.set_exception(error)
    else:
        f.set_result(result)
    return f


def test_a_break_retries_the_runs_in_flight_then_fails_them() -> None:
    broken = BrokenProcessPool("a process in the pool was terminated abruptly")
    ok, boom, waiting = _future(("ok", {"r": 1})), _future(error=broken), _future(error=broken)
    futures = {ok: ("ok", {}), boom: ("boom", {}), waiting: ("waiting", {})}
    breaks: dict[str, int] = {}

    def after(running: set[cf.Future[Any]]) -> tuple[list[Any], list[Any]]:
        gen = _after_a_break(futures, {ok, boom, waiting}, running, breaks, [])
        out: list[Any] = []
        try:
            while True:
                out.append(next(gen))
        except StopIteration as stop:
            return out, stop.value

    out, again = after({boom})  # first break: the finished run's result, both others again
    assert out == [("ok", {"r": 1})]
    assert again == [("boom", {}), ("waiting", {})]
    out, again = after({boom})  # second break with it in flight: it fails, the other goes on
    assert [k for k, _ in out] == ["ok", "boom"] and isinstance(out[1][1], WorkerDied)
    assert "ended abruptly twice" in str(out[1][1])
    assert again == [("waiting", {})]
    assert breaks == {"boom": 2}


def dies_on_boom(config: dict[str, Any]) -> dict[str, Any]:
    if config["name"] == "boom":
        os._exit(0)
    return {"name": config["name"]}


@pytest.mark.slow  # spawns three pools of workers
def test_a_run_that_kills_its_worker_fails_alone() -> None:
    items = [(n, {"name": n}) for n in ("a", "boom", "b", "c")]
    got = dict(LocalBackend(1).imap(dies_on_boom, items))
    assert got["a"] == {"name": "a"} and got["b"] == {"name": "b"} and got["c"] == {"name": "c"}
    assert isinstance(got["boom"], WorkerDied) and "exit code 0" in str(got["boom"])
