"""Where a sweep's tasks run: a local process pool, Dask, any Executor, or in-process
(layer 6).

:func:`backend_for` turns the ``executor=`` argument of :func:`vibrosync.sweep.sweep` into a
:class:`Backend` (``None`` or an int: a cached local ``spawn`` pool; ``"serial"``; a Dask
scheduler address or ``Client``; any :class:`concurrent.futures.Executor`), and
:func:`run_tasks` drives it: a bounded number of tasks in flight, each result handed to
``write`` as it completes (in chunk order among those finishing together).

Failure contract.  A task that raises as a whole (its worker died, a Dask worker lacks a
module) is recorded with ``status = "error"`` and not flagged complete; after a worker
death the sweep goes on on a fresh pool (once per broken pool) and warns at the end.
Ctrl-C (``KeyboardInterrupt``) terminates a cached pool's workers at once instead of
waiting for their tasks: completed chunks are already written.  Local workers ignore
SIGINT (the client stops them) and end themselves when their client dies (``kill -9``).
"""

from __future__ import annotations

import atexit
import concurrent.futures as cf
import multiprocessing
import os
import re
import signal
import threading
import time
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from vibrosync.errors import ParameterError, SchedulerError, SweepError
from vibrosync.sweep.tasks import ChunkResult, ChunkTask, failed_chunk, run_chunk

__all__ = ["PARENT_POLL_S", "SCHEDULER_TIMEOUT", "Backend", "backend_for", "run_task",
           "run_tasks", "shutdown_pools"]

#: Seconds to wait for a Dask scheduler to answer before giving up (distributed's own
#: default is 30 s; an address that answers at all answers within a second).
SCHEDULER_TIMEOUT = 5.0
#: Seconds between a local worker's checks that its client process is still alive.
PARENT_POLL_S = 0.5

_POOLS: dict[int, cf.ProcessPoolExecutor] = {}


def run_task(task: ChunkTask, threads: int = 1) -> ChunkResult:
    """Run one task where it lands: a quantity with a ``run_block(task, threads)`` method
    (:class:`~vibrosync.sweep.SimulationPoint`: the block in one compiled call on
    ``threads`` threads) takes the whole block, any other one runs point by point
    (:func:`~vibrosync.sweep.tasks.run_chunk`)."""
    block = getattr(task.fn, "run_block", None)
    if block is not None:
        return block(task, threads)
    return run_chunk(task)


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent_pid:
            # the client is gone (SIGKILL, crash): nobody will collect our results
            os._exit(0)


def _worker_init(parent_pid: int, numba_threads: int | None = None) -> None:
    """Start-up of each local worker process.

    SIGINT is ignored: Ctrl-C in a terminal reaches the whole process group, and the
    client stops its workers itself (terminate), so no worker prints a traceback.  A
    daemon thread ends the worker when its client dies without shutting the pool down
    (SIGKILL): the worker is then re-parented and its parent pid changes.
    ``numba_threads``: the workers' number of Numba threads (None: Numba's default).
    """
    if numba_threads is not None:
        import numba

        numba.set_num_threads(numba_threads)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(
        target=_watch_parent, args=(parent_pid,), daemon=True, name="vibrosync-watch-client"
    ).start()


def spawn_pool(n: int, numba_threads: int | None = None) -> cf.ProcessPoolExecutor:
    """A new pool of ``n`` ``spawn`` worker processes started by :func:`_worker_init`
    (Ctrl-C left to the client, exit when the client dies), each with ``numba_threads``
    Numba threads when given; :func:`terminate_pool` stops it at once."""
    return cf.ProcessPoolExecutor(
        max_workers=n,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_worker_init,
        initargs=(os.getpid(), numba_threads),
    )


def terminate_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a process pool now (Ctrl-C, a fatal error): cancel what has not started and
    terminate its workers instead of waiting for the tasks they run."""
    _quiet_aborted_pool_threads()
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()


def _local_pool(n: int) -> cf.ProcessPoolExecutor:
    """A cached process pool of ``n`` workers started with ``spawn``.

    ``spawn`` (not ``fork``): forking after Numba's threading layer started deadlocked on
    these machines (docs/PERFORMANCE.md).  The pool is kept for later sweeps so its
    workers' imported modules and compiled kernels are reused; :func:`shutdown_pools`
    (also run at exit) stops it.
    """
    pool = _POOLS.get(n)
    if pool is None:
        pool = spawn_pool(n)
        _POOLS[n] = pool
    return pool


def shutdown_pools() -> None:
    """Stop the cached local process pools."""
    while _POOLS:
        _, pool = _POOLS.popitem()
        pool.shutdown(wait=True, cancel_futures=True)


atexit.register(shutdown_pools)


_quiet_installed = False


def _quiet_aborted_pool_threads() -> None:
    """Keep the errors of a process pool's manager thread off stderr once abort() has
    terminated its workers.

    The manager thread then finds the pool broken and tears its queues down while the
    workers are being killed under it; what it raises there (a closed pipe, a handle
    gone) is the expected end of an interrupted sweep, not a bug, and the user has had
    the one-line message.  Errors of every other thread still reach the previous hook.
    """
    global _quiet_installed
    if _quiet_installed:
        return
    _quiet_installed = True
    previous = threading.excepthook

    def hook(args: Any) -> None:
        if type(args.thread).__name__ == "_ExecutorManagerThread":
            return
        previous(args)

    threading.excepthook = hook


class Backend:
    """Where tasks run.  The defaults are those of a backend without a pool of its own."""

    #: Tasks that run at once (the window of tasks in flight is three times this).
    n_workers: int = 1
    #: The pool futures are submitted to (None: no process pool that can break).
    executor: Any = None
    #: Workers of the cached local pool used (None: not a cached local pool).  Only such
    #: workers share the client's on-disk Numba cache, so only they gain from a warm-up.
    cached: int | None = None

    def submit(self, task: ChunkTask) -> Any:
        raise NotImplementedError

    def wait_first(self, futures: set[Any]) -> tuple[set[Any], set[Any]]:
        done, not_done = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        return set(done), set(not_done)

    def cancel(self, futures: Iterable[Any]) -> None:
        for f in futures:
            f.cancel()

    def close(self) -> None:
        pass

    def abort(self) -> None:
        """Stop now (Ctrl-C); nothing to stop unless the backend owns worker processes."""

    def broken(self) -> bool:
        """After a worker death: replace the pool and return True, or False when it is not
        ours to replace (the sweep then stops)."""
        return False


class SerialBackend(Backend):
    """Every task in the client process, at submission (a block of simulations on every
    core: :func:`run_task` with one thread per core)."""

    def submit(self, task: ChunkTask) -> Any:
        f: cf.Future[Any] = cf.Future()
        try:
            f.set_result(run_task(task, os.cpu_count() or 1))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            f.set_exception(exc)
        return f


class ExecutorBackend(Backend):
    """A :class:`concurrent.futures.Executor`: a cached local pool or the caller's own."""

    def __init__(self, executor: cf.Executor, n_workers: int, *, cached: int | None = None) -> None:
        self.executor = executor
        self.n_workers = n_workers
        self.cached = cached

    def submit(self, task: ChunkTask) -> Any:
        try:
            return self.executor.submit(run_task, task)
        except cf.process.BrokenProcessPool as exc:
            if not self.broken():
                raise SweepError(
                    f"the process pool is broken ({exc}); completed chunks are kept, run the "
                    "same sweep again to resume"
                ) from exc
            return self.executor.submit(run_task, task)

    def abort(self) -> None:
        """Stop a cached pool now (Ctrl-C): terminate its workers instead of waiting for
        the tasks they run; completed chunks are already in the store."""
        if self.cached is None:
            return
        if _POOLS.get(self.cached) is self.executor:
            del _POOLS[self.cached]
        terminate_pool(self.executor)

    def broken(self) -> bool:
        """Replace a broken cached pool by a fresh one; False if the pool is the caller's."""
        if self.cached is None:
            return False
        if _POOLS.get(self.cached) is self.executor:
            del _POOLS[self.cached]
            self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = _local_pool(self.cached)
        return True


class DaskBackend(Backend):
    """A Dask ``distributed`` client (closed at the end when the sweep opened it)."""

    def __init__(self, client: Any, own: bool) -> None:
        self.client = client
        self.own = own
        self.token = uuid.uuid4().hex[:12]
        nthreads = client.nthreads()
        self.n_workers = max(1, sum(nthreads.values()))

    def submit(self, task: ChunkTask) -> Any:
        return self.client.submit(
            run_task, task, key=f"vibrosync-chunk-{self.token}-{task.chunk}", pure=False
        )

    def wait_first(self, futures: set[Any]) -> tuple[set[Any], set[Any]]:
        from distributed import wait

        done, not_done = wait(list(futures), return_when="FIRST_COMPLETED")
        return set(done), set(not_done)

    def cancel(self, futures: Iterable[Any]) -> None:
        futures = list(futures)
        if futures:
            self.client.cancel(futures)

    def close(self) -> None:
        if self.own:
            self.client.close()


def _is_dask_client(obj: Any) -> bool:
    cls = type(obj)
    return cls.__name__ == "Client" and cls.__module__.startswith("distributed")


def backend_for(executor: Any) -> Backend:
    """The backend of ``sweep(..., executor=...)`` (see :func:`vibrosync.sweep.sweep`)."""
    if executor is None:
        n = os.cpu_count() or 1
        return ExecutorBackend(_local_pool(n), n, cached=n)
    if isinstance(executor, bool):
        raise ParameterError(f"executor = {executor!r}: not understood")
    if isinstance(executor, int):
        if executor < 1:
            raise ParameterError(f"executor = {executor}: number of workers must be >= 1")
        return ExecutorBackend(_local_pool(executor), executor, cached=executor)
    if isinstance(executor, str):
        if executor in ("serial", "sync"):
            return SerialBackend()
        if "://" in executor or re.match(r"^[\w.\-]+:\d+$", executor):
            from distributed import Client

            try:
                client = Client(executor, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError) as exc:
                reason = " ".join(str(exc).split()) or type(exc).__name__
                raise SchedulerError(
                    f"cannot reach the Dask scheduler at {executor!r} ({reason}); check the "
                    "address and that `dask scheduler` runs there"
                ) from None
            return DaskBackend(client, own=True)
        raise ParameterError(
            f"executor = {executor!r}: expected 'serial', a scheduler address "
            "'tcp://HOST:PORT', a number of workers, a dask Client or an Executor"
        )
    if _is_dask_client(executor):
        return DaskBackend(executor, own=False)
    if isinstance(executor, cf.Executor):
        n = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
        return ExecutorBackend(executor, int(n))
    raise ParameterError(f"executor = {executor!r}: not understood")


class _WorkerDied(Exception):
    """A task lost with its worker process (recorded, not flagged complete)."""

    def __str__(self) -> str:
        return (
            "a worker process died while this task was in flight (this chunk or another "
            "one on the same pool crashed it)"
        )


def run_tasks(
    backend: Backend,
    tasks: Iterator[ChunkTask],
    n_tasks: int,
    write: Callable[[int, ChunkResult], None],
) -> None:
    """Submit tasks with a bounded number in flight, write each result as it completes."""
    window = max(2, 3 * backend.n_workers)
    in_flight: dict[Any, ChunkTask] = {}
    exhausted = False
    origin: dict[Any, Any] = {}  # future -> the pool it was submitted to
    task_failures: list[str] = []
    try:
        while True:
            while not exhausted and len(in_flight) < window:
                task = next(tasks, None)
                if task is None:
                    exhausted = True
                    break
                fut = backend.submit(task)
                in_flight[fut] = task
                origin[fut] = backend.executor
            if not in_flight:
                break
            finished, _ = backend.wait_first(set(in_flight))
            for fut in sorted(finished, key=lambda f: in_flight[f].chunk):
                task = in_flight.pop(fut)
                try:
                    result = fut.result()
                    origin.pop(fut, None)
                except cf.process.BrokenProcessPool as exc:
                    # A worker died (crash, out of memory, killed): every task in flight on
                    # that pool is lost.  Record them as not complete and go on with a
                    # fresh pool (once per broken pool); a rerun retries them.
                    pool = origin.pop(fut, None)
                    if pool is backend.executor and not backend.broken():
                        raise SweepError(
                            f"a worker process died ({exc}); completed chunks are kept, run "
                            "the same sweep again to resume"
                        ) from exc
                    result = failed_chunk(task, _WorkerDied())
                    task_failures.append(result.message[0])
                except Exception as exc:  # noqa: BLE001 - recorded, retried by a rerun
                    origin.pop(fut, None)
                    result = failed_chunk(task, exc)
                    task_failures.append(result.message[0])
                write(task.chunk, result)
    except KeyboardInterrupt:
        backend.abort()
        raise
    finally:
        if in_flight:
            backend.cancel(in_flight)
    if task_failures:
        warnings.warn(
            f"{len(task_failures)} task(s) failed as a whole (first: {task_failures[0]}); their "
            "points are recorded as errors but not marked complete: run the same sweep on "
            "the same store again to retry them",
            UserWarning,
            stacklevel=3,
        )

