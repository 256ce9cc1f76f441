"""Where runs execute: a local process pool (default) or a Ray cluster through Ray's own API.

Both take a picklable ``task(config_dict) -> result_dict`` and a list of ``(key, config_dict)``
and yield ``(key, result_dict)`` as runs finish, in completion order (``(key, exception)``
for a run that raised: the other runs go on). A run is a pure function
of its configuration, so the backend changes when results arrive, never what they are.

* :class:`LocalBackend`: ``concurrent.futures.ProcessPoolExecutor`` with the ``spawn`` start
  method (no state inherited from the driver), one torch/BLAS thread per worker, and workers that
  die with the driver (``symseed.lifetime``: Linux ``PR_SET_PDEATHSIG`` and a parent watch),
  so no process outlives the command.
* :class:`RayBackend`: ``ray.init(address=$RAY_ADDRESS or a local instance)``, one
  ``@ray.remote(num_cpus=1)`` task per run. Needs the optional extra ``symseed[ray]`` and, on a
  cluster, the same symseed version installed on every node.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Generator, Iterator, Sequence
from types import FrameType
from typing import Any, Protocol

from symseed.errors import UsageError
from symseed.lifetime import die_with_parent

Task = Callable[[dict[str, Any]], dict[str, Any]]
Item = tuple[str, dict[str, Any]]
#: a signal's disposition, as ``signal.signal`` takes and returns it (a function, SIG_DFL,
#: SIG_IGN, or None when it was not set from Python)
SignalHandler = Callable[[int, FrameType | None], Any] | int | None

_THREAD_VARS = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


class Backend(Protocol):
    name: str
    workers: int

    def imap(self, task: Task, items: Sequence[Item]
             ) -> Iterator[tuple[str, dict[str, Any] | BaseException]]:
        ...


def init_worker(parent_pid: int | None = None) -> None:
    """One thread per worker (torch, OpenMP, BLAS); die with the parent process ``parent_pid``."""
    for var in _THREAD_VARS:
        os.environ[var] = "1"
    if "torch" in sys.modules:  # otherwise torch reads OMP_NUM_THREADS=1 when a run imports it
        import torch

        torch.set_num_threads(1)
        with contextlib.suppress(RuntimeError):  # already set in this process
            torch.set_num_interop_threads(1)
    if parent_pid is not None:
        die_with_parent(parent_pid)


def _call(task: Task, key: str, config: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    return key, task(config)


def _worker_count(workers: int | None) -> int:
    """``workers``, checked, or this machine's CPU count."""
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise UsageError(f"`workers` must be at least 1, got {n}", param="workers")
    return n


class LocalBackend:
    """A pool of ``workers`` spawned processes on this machine."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = _worker_count(workers)

    def imap(self, task: Task, items: Sequence[Item]
             ) -> Iterator[tuple[str, dict[str, Any] | BaseException]]:
        if not items:
            return
        saved = {v: os.environ.get(v) for v in _THREAD_VARS}
        for v in _THREAD_VARS:  # inherited by the spawned children before their imports
            os.environ[v] = "1"
        try:
            left = list(items)
            breaks: dict[str, int] = {}
            while left:
                left = yield from self._pool_run(task, left, breaks)
        finally:
            for v, old in saved.items():
                if old is None:
                    os.environ.pop(v, None)
                else:
                    os.environ[v] = old

    def _pool_run(self, task: Task, items: list[Item], breaks: dict[str, int]
                  ) -> Generator[tuple[str, dict[str, Any] | BaseException], None, list[Item]]:
        """Run ``items`` in one pool; returns (as the generator's value) the items to run again
        in a new pool when a worker process died (os._exit, a signal, the out-of-memory
        killer): the runs in flight then get a :class:`WorkerDied` failure, the others go on."""
        ctx = multiprocessing.get_context("spawn")
        # the workers start with SIGINT ignored (an ignored signal stays ignored across exec,
        # and Python then leaves it so): Ctrl-C reaches the whole process group, and a worker
        # caught in its start-up imports printed a traceback. The parent alone handles it, and
        # stops them; it ignores SIGINT only while it spawns them (milliseconds).
        pool: cf.ProcessPoolExecutor | None = None
        try:  # entered before the pool exists: an interrupt at any point after stops it
            previous = _ignore_sigint()
            try:
                pool = cf.ProcessPoolExecutor(max_workers=min(self.workers, len(items)),
                                              mp_context=ctx, initializer=init_worker,
                                              initargs=(os.getpid(),))
                futures = {pool.submit(_call, task, key, cfg): (key, cfg) for key, cfg in items}
            finally:
                _restore_sigint(previous)
            procs = list(getattr(pool, "_processes", {}).values())
            pending = set(futures)
            while pending:
                running = {f for f in pending if f.running()}
                done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
                if any(isinstance(f.exception(), cf.process.BrokenProcessPool) for f in done):
                    cf.wait(pending)  # the pool marks every unfinished run broken at once
                    return (yield from _after_a_break(futures, done | pending, running,
                                                      breaks, procs))
                for fut in done:
                    try:
                        yield fut.result()
                    except Exception as e:  # the run failed; the sweep goes on
                        yield futures[fut][0], e
            return []
        finally:
            if pool is not None:
                _stop_pool(pool)


class WorkerDied(RuntimeError):
    """The worker process that ran a run ended without a result."""


def _after_a_break(futures: dict[cf.Future[Any], Item], ended: set[cf.Future[Any]],
                   running: set[cf.Future[Any]], breaks: dict[str, int],
                   procs: list[Any]
                   ) -> Generator[tuple[str, dict[str, Any] | BaseException], None, list[Item]]:
    """The runs of ``ended`` after a worker process died: the results and failures of those
    that finished, a :class:`WorkerDied` failure for each run that was in flight at two breaks
    (a run that always kills its worker ends the retries; with no run known to be in flight,
    every unfinished one counts), and (returned) the runs to start again in a new pool."""
    broken = [f for f in ended if isinstance(f.exception(), cf.process.BrokenProcessPool)]
    for fut in ended:
        if fut not in broken:
            try:
                yield fut.result()
            except Exception as e:  # the run failed; the sweep goes on
                yield futures[fut][0], e
    suspects = [f for f in broken if f in running] or broken
    for fut in suspects:
        key = futures[fut][0]
        breaks[key] = breaks.get(key, 0) + 1
    for p in procs:  # the pool has stopped the others (SIGTERM): each ends at once
        p.join(timeout=2)
    codes = sorted({p.exitcode for p in procs if p.exitcode is not None
                    and p.exitcode != -signal.SIGTERM})
    how = f" (exit code {', '.join(map(str, codes))})" if codes else ""
    again: list[Item] = []
    for fut in sorted(broken, key=lambda f: futures[f][0]):
        key, cfg = futures[fut]
        if breaks.get(key, 0) < 2:
            again.append((key, cfg))
            continue
        yield key, WorkerDied(
            f"the worker process running it ended abruptly twice{how}: the run called "
            "os._exit(), got a signal, or the out-of-memory killer ended it; it has no result "
            "(run the same command again to retry it)")
    return again


def _ignore_sigint() -> SignalHandler:
    """Ignore SIGINT; the handler it had (None when this is not the main thread, where
    signals cannot be set: the workers then inherit what the process has)."""
    try:
        return signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:
        return None


def _restore_sigint(previous: SignalHandler) -> None:
    if previous is not None:
        signal.signal(signal.SIGINT, previous)


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers now (an interrupted sweep resumes).
    Then wait for the pool's own thread: nothing of the pool is left running."""
    procs = list(getattr(pool, "_processes", {}).values())
    # taken before the shutdown, which drops the pool's reference to it: a manager thread left
    # running drops the last reference to the pool's queues later, and their semaphores'
    # finalizers then ran in it while the command exited (os._exit), one cut short between
    # its unlink and its unregister: "1 leaked semaphore" from the resource tracker
    thread = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=10)
        if p.is_alive():
            p.kill()
            p.join()
    if thread is not None:
        thread.join(timeout=10)


def _ray_call(task: Task, key: str, config: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    init_worker()
    return key, task(config)


class RayBackend:
    """Runs as Ray tasks: on the cluster at ``address`` / ``$RAY_ADDRESS``, else a local instance
    of ``workers`` CPUs started (and stopped) here."""

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        try:
            import ray  # noqa: F401
        except ImportError:
            raise UsageError("`backend` ray needs Ray: pip install 'symseed[ray]'",
                             param="backend") from None
        self.address = address or os.environ.get("RAY_ADDRESS") or None
        self.workers = _worker_count(workers)

    def imap(self, task: Task, items: Sequence[Item]
             ) -> Iterator[tuple[str, dict[str, Any] | BaseException]]:
        import ray

        if not items:
            return
        started_here = False
        if not ray.is_initialized():
            env = {"env_vars": {v: "1" for v in _THREAD_VARS}}
            if self.address:
                ray.init(address=self.address, runtime_env=env, log_to_driver=False)
            else:
                ray.init(num_cpus=self.workers, runtime_env=env, include_dashboard=False,
                         log_to_driver=False)
            started_here = True
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_call)
        keys = {}
        for key, cfg in items:
            keys[remote.remote(task, key, cfg)] = key
        pending = list(keys)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayTaskError as e:
                        yield keys[ref], e
                    else:
                        yield result
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
            if started_here:
                ray.shutdown()


def make_backend(backend: str | None, workers: int | None) -> Backend:
    """``local`` (default), or ``ray`` (also chosen when ``RAY_ADDRESS`` is set and no name is)."""
    if backend is None:
        backend = "ray" if os.environ.get("RAY_ADDRESS") else "local"
    if backend == "local":
        return LocalBackend(workers)
    if backend == "ray":
        return RayBackend(workers)
    raise UsageError(f"`backend` must be 'local' or 'ray', got {backend!r}", param="backend")
