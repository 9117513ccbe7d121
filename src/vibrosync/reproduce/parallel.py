"""Running the stages of ``vibrosync reproduce`` side by side in worker processes.

Contract
--------
:func:`run_parallel` runs the steps of :func:`vibrosync.reproduce.plan.steps` on an
executor: a step starts as soon as every step it needs is done and a worker is free; of
the steps ready, the one heading the longest remaining chain of work
(:data:`~vibrosync.reproduce.plan.COST`) goes first.  Each runs through
:func:`vibrosync.reproduce.execution.execute` in its worker, which saves the stage's
figures and runs there and sends back its record, quantities and its output without the
drawn figures and results.  The caller receives every stage's
:class:`~vibrosync.reproduce.execution.Finished` by name and merges them in the order of
the stages, so the report and ``summary.json`` are those of the serial run (the wall
times apart); a stage that failed or was not available is recorded as in the serial run.
:class:`~vibrosync.errors.OutputError` from a worker stops the run, as there.

Progress is reported through the serial runner's own calls (``on_start`` when a stage is
handed to a worker, ``on_end`` with its record when it comes back), so the stages appear
in the order they start and end, each with its index in the stage list.

Workers are ``spawn`` processes (never forked from a process whose Numba threads may have
started, docs/PERFORMANCE.md), each with one Numba thread: the workers are the
parallelism.  An executor may also be passed in (e.g. threads, for a test).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from pathlib import Path

from vibrosync.reproduce.execution import Finished, execute
from vibrosync.reproduce.outcome import StageRecord
from vibrosync.reproduce.plan import COST, Done, Step, steps
from vibrosync.reproduce.settings import settings_for
from vibrosync.sweep import shutdown_pools
from vibrosync.sweep.executors import spawn_pool

__all__ = ["run_parallel", "process_pool"]


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes with one Numba thread each, started as the
    sweeps' local workers are (:func:`vibrosync.sweep.executors.spawn_pool`: Ctrl-C left
    to this process, which terminates them; they exit if it dies)."""
    return spawn_pool(workers, numba_threads=1)


def _work(name: str, title: str, done: Mapping[str, Done], out_dir: Path,
          quick: bool) -> Finished:
    """Run step ``name`` of the plan in this process (a worker)."""
    from vibrosync import plotting

    step = {s.name: s for s in steps(quick, settings_for(quick))}[name]
    try:
        with plotting.style():
            return execute(name, title, lambda: step.call(done), out_dir).portable()
    finally:
        # a stage's sweep (the motor map) leaves its local pool cached; a worker process
        # does not run atexit handlers and would wait for those processes at its exit
        shutdown_pools()


def _priorities(plan: list[Step]) -> dict[str, float]:
    """Cost of the longest chain of steps from each step to the end."""
    after: dict[str, list[str]] = {s.name: [] for s in plan}
    for s in plan:
        for n in s.needs:
            after[n].append(s.name)
    prio: dict[str, float] = {}
    for s in reversed(plan):  # the plan lists every step after the steps it needs
        prio[s.name] = COST.get(s.name, 0.0) + max((prio[n] for n in after[s.name]),
                                                   default=0.0)
    return prio


def run_parallel(
    plan: list[Step],
    titles: Mapping[str, str],
    out_dir: Path,
    quick: bool,
    executor: Executor,
    workers: int,
    on_start: Callable[[str], None] | None = None,
    on_end: Callable[[StageRecord], None] | None = None,
) -> dict[str, Finished]:
    """Run every step of ``plan`` on ``executor`` (at most ``workers`` at a time);
    ``on_start(name)`` as a step is handed to a worker, ``on_end(record)`` as it comes
    back (the serial runner's progress calls)."""
    prio = _priorities(plan)
    waiting = list(plan)
    running: dict[Future, str] = {}
    finished: dict[str, Finished] = {}
    try:
        while waiting or running:
            ready = [s for s in waiting if all(n in finished for n in s.needs)]
            ready.sort(key=lambda s: -prio[s.name])
            for s in ready[: max(workers - len(running), 0)]:
                waiting.remove(s)
                if on_start is not None:
                    on_start(s.name)
                done = {n: Done(finished[n].output, finished[n].record) for n in s.needs}
                running[executor.submit(_work, s.name, titles[s.name], done, out_dir,
                                        quick)] = s.name
            if not running:
                raise AssertionError(f"steps wait for steps that never run: {waiting}")
            ended, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in ended:
                name = running.pop(fut)
                fin = fut.result()  # OutputError (or a broken worker) stops the run
                finished[name] = fin
                if on_end is not None:
                    on_end(fin.record)
    except BaseException:
        for fut in running:
            fut.cancel()
        raise
    return finished
