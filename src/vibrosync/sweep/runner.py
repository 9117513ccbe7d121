"""``sweep()``: evaluate a quantity at every point of a design (layer 6).

The runner resolves the quantity (:mod:`vibrosync.sweep.quantities`), chooses the block shape,
opens the sink (:mod:`vibrosync.sweep.store`), finds the chunks still to do and evaluates
them: a *vectorized* quantity (the closed forms of Eq. 10-27 of Hou et al., *Machines*
2025, 13, 534) in one call over the whole design, falling back to one point at a time when
that call raises; a per-point quantity (one simulation of Section 7 per point) in tasks of
one block each on a backend (:mod:`vibrosync.sweep.executors`).  Each result is written as
it arrives and reported to ``progress(done, total)``.
"""

from __future__ import annotations

import difflib
import math
import os
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.sweep.designs import Design, Grid, MonteCarlo, block_shape, block_size, blocks
from vibrosync.sweep.executors import Backend, backend_for, run_tasks
from vibrosync.sweep.quantities import SweepQuantity, resolve
from vibrosync.sweep.store import MemorySink, ZarrSink, open_sweep, spec_json, sweep_spec
from vibrosync.sweep.tasks import ChunkResult, ChunkTask, run_chunk
from vibrosync.theory.params import Params, field_names

__all__ = ["MAX_AUTO_CHUNK", "TASKS_PER_WORKER", "VECTORIZED_CHUNK", "ProgressCallback",
           "sweep"]

#: Points per Zarr chunk for vectorized (closed-form) sweeps.
VECTORIZED_CHUNK = 1 << 18
#: Automatic chunking aims at this many tasks per worker: enough to balance points of
#: unequal cost (a stalled simulation ends early), few enough that the ~1 ms per task and
#: the few ms per chunk written to a store stay small against simulations of 20 ms or more.
TASKS_PER_WORKER = 8
#: Largest number of points per task chosen automatically for per-point sweeps.
MAX_AUTO_CHUNK = 256
#: Bytes of memory a vectorized (closed-form) sweep holds per point and output, with the
#: broadcast inputs and NumPy temporaries of one evaluation (measured: about 10 arrays).
_VECTOR_BYTES_PER_POINT_OUTPUT = 10 * 8


class ProgressCallback(Protocol):
    """``progress(done, total)``: points finished so far (resumed ones included) of ``total``.

    Called once before any work (with the points already in the store) and after every
    chunk written.  Enough for a progress bar with rate and ETA.
    """

    def __call__(self, done: int, total: int) -> None: ...


@dataclass(frozen=True, eq=False)
class _Plan:
    """What every chunk of one sweep shares: the quantity, how it runs, the points."""

    fn: SweepQuantity
    is_vec: bool
    backend: Backend | None
    base: Any  # a Params, or a vibrosync.machines.Machine (axes: its field paths)
    design: Design
    #: swept names that are Params fields, and the other axes the quantity accepts
    fields: list[str]
    extra: list[str]

    def task(self, i: int, block: tuple[slice, ...]) -> ChunkTask:
        values = self.design.block_values(block)
        return ChunkTask(
            chunk=i,
            fn=self.fn,
            base=self.base,
            fields={k: values[k] for k in self.fields},
            extra={k: values[k] for k in self.extra},
            n=block_size(block),
        )


def _split_axes(design: Design, fn: SweepQuantity) -> tuple[list[str], list[str]]:
    """Swept names that are Params fields, and the others the quantity accepts."""
    known = field_names()
    fields, extra = [], []
    for name in design.names:
        if name in known:
            fields.append(name)
        elif fn.accepts_axis(name):
            extra.append(name)
        else:
            close = difflib.get_close_matches(name, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ParameterError(
                f"sweep axis {name!r} is not a Params field nor an axis the quantity accepts"
                f"{hint} (simulations accept motor1.<field>, motor2.<field>)",
                field_name=name,
            )
    return fields, extra


def sweep(
    base_params: Any,
    grid: Grid | MonteCarlo | Mapping[str, Any],
    *,
    quantity: None | str | Iterable[str] | Callable[..., Any] = None,
    simulate_options: Mapping[str, Any] | None = None,
    store: str | os.PathLike[str] | None = None,
    executor: Any = None,
    chunk_size: int | None = None,
    progress: ProgressCallback | None = None,
) -> Any:
    """Evaluate a quantity at every point of ``grid`` around ``base_params``.

    Parameters
    ----------
    base_params : Params or Machine
        Scalar parameter set; each point replaces the swept fields.  Or a described
        machine (:class:`vibrosync.machines.Machine`): the axes are its field paths
        (``body.screen.mass``, ``exciter.e2.motor.f_supply``, ...,
        :mod:`vibrosync.machines.paths`), each point the machine with them replaced, and
        the quantity a machine's (:mod:`vibrosync.sweep.machine_quantities`: closed-form
        names, or None for one :func:`~vibrosync.machines.simulate_machine` run per point,
        ``simulate_options`` its keywords); closed forms run in the client unless
        ``executor`` says otherwise.
    grid : Grid, MonteCarlo or mapping
        The points (a mapping is taken as ``Grid(mapping)``).
    quantity : None, names or callable
        None: one simulation per point (:class:`~vibrosync.sweep.SimulationPoint` with
        ``simulate_options``; Section 7).  Names (``["theta_stable", "H1", "zeta"]`` or
        ``"theta_stable,H1,zeta"``): closed-form quantities of
        :mod:`vibrosync.sweep.closed_forms` (Eq. 10-27), evaluated vectorized in one call.  A
        :class:`~vibrosync.sweep.quantities.SweepQuantity`.  A plain callable: per point
        ``fn(params) -> {name: number}`` (plus optional ``"status"`` and ``"message"``), or
        vectorized if it has ``vectorized = True`` (see :func:`vectorized`).
    simulate_options : mapping, optional
        Keyword arguments of :func:`vibrosync.simulation.simulate` (``t_end``, ``motors``,
        ``events``, ...) for ``quantity=None``.
    store : path, optional
        Zarr directory.  Written chunk by chunk; an existing store of the same sweep is
        resumed (completed chunks are not recomputed); a store of another sweep raises
        :class:`StoreMismatchError`.
    executor : None, int, "serial", "tcp://HOST:PORT", dask Client or Executor
        None: a local process pool over all cores (``spawn`` context, kept for later
        sweeps).  An int: a pool of that many processes.  A scheduler address or a
        ``dask.distributed.Client``: Dask.  Unused by vectorized quantities.
    chunk_size : int, optional
        Points per task (and per Zarr chunk).  Default ``ceil(n / (8 workers))`` capped at
        256 for per-point quantities, 2**18 for vectorized ones.  A resumed store keeps the
        chunking it was created with.
    progress : callable, optional
        ``progress(done, total)`` in points (:class:`ProgressCallback`).

    Returns
    -------
    xarray.Dataset
        Coordinates: the grid axes (``Grid``), or ``point`` with the sampled values as
        coordinates (``MonteCarlo``).  Variables: the quantity's outputs (float64, NaN where
        not available), ``status`` ("ok", "error", a simulation status, "" = not computed),
        ``message``, ``wall_time`` (s per point).  With a store the dataset is read back
        from it (:func:`open_sweep`, lazy).

    Notes
    -----
    Store layout and crash safety.  Every array is chunked by the task block (a
    rectangular block of the grid; block ``i`` in C order is Zarr chunk ``i``), so a task's
    results are written as whole Zarr chunk files that no other task touches.  Zarr's
    local store writes each file to a temporary name and renames it (atomic on POSIX).  For
    each finished task the main process writes the data variables, then ``wall_time``,
    ``message``, ``status``, and only then the task's flag in ``_sweep/done`` (one file per
    flag).  A ``kill -9`` at any moment therefore leaves each chunk either flagged with
    complete data or unflagged; unflagged chunks are recomputed on resume and their files
    overwritten in place (positions are fixed by the grid, nothing is appended), so
    nothing is lost or duplicated.  A new store is marked ``initializing`` until its
    specification (grid, base parameters, quantity, block shape) is written last; a store
    killed during creation is recreated.  One process writes a store at a time (an
    advisory ``flock``, released by the kernel when the writer dies); temporary files of
    writes cut short by a kill are removed on resume.

    A point that raises is data (``status = "error"``, flagged complete).  A task that fails
    as a whole (its worker process died, a Dask worker lacks a module) is recorded with
    ``status = "error"`` but left unflagged, the sweep goes on (on a fresh pool after a
    worker death) and warns at the end; running the sweep again retries those chunks.
    The quantity is identified by its ``key`` attribute or its qualified name, not by its
    code: change the function, change the store.
    """
    t_start = time.perf_counter()
    design: Design = grid if isinstance(grid, (Grid, MonteCarlo)) else Grid(grid)
    if isinstance(base_params, Params):
        if not base_params.is_scalar:
            raise ParameterError(
                f"base_params must be scalar (array fields found, shape {base_params.shape}); "
                "put the arrays in the grid"
            )
        fn = resolve(quantity, simulate_options)
        fields, extra = _split_axes(design, fn)
    elif _is_machine(base_params):
        from vibrosync.sweep.machine_quantities import resolve_machine, split_machine_axes

        fn = resolve_machine(base_params, quantity, simulate_options)
        fields, extra = split_machine_axes(base_params, design.names, fn)
    else:
        raise ParameterError(f"base_params must be a Params or a vibrosync.machines.Machine, "
                             f"got {type(base_params).__name__}")
    is_vec = bool(fn.vectorized)
    if is_vec:
        _check_memory(design, len(fn.units) or 1)
    if executor is None:
        # a quantity of cheap points (a machine's closed forms) runs in the client
        executor = getattr(fn, "default_executor", None)
    backend = None if is_vec else backend_for(executor)
    plan = _Plan(fn, is_vec, backend, base_params, design, fields, extra)
    try:
        sink, spec_text = _run(plan, store, chunk_size, progress)
    finally:
        if backend is not None:
            backend.close()
    if isinstance(sink, ZarrSink):
        ds = open_sweep(store)  # type: ignore[arg-type]
    else:
        ds = sink.dataset(spec_text)
    ds.attrs["sweep_wall_s"] = time.perf_counter() - t_start
    return ds


def _is_machine(base: Any) -> bool:
    """A described machine (:class:`vibrosync.machines.Machine`), imported only when the base
    is not a Params."""
    from vibrosync.machines.description import Machine

    return isinstance(base, Machine)


def _check_memory(design: Design, n_outputs: int) -> None:
    """Refuse a closed-form grid whose one vectorized evaluation cannot fit in memory."""
    from vibrosync._io import available_memory

    need = design.size * (n_outputs + 4) * _VECTOR_BYTES_PER_POINT_OUTPUT
    have = available_memory()
    if have is not None and need > have:
        raise ParameterError(
            f"a grid of {design.size:.3g} points ({design.describe()}) needs about "
            f"{need / 1e9:.3g} GB for one vectorized evaluation, more than the "
            f"{have / 1e9:.3g} GB available: use fewer points"
        )


def _chunk_size(plan: _Plan, chunk_size: int | None) -> int:
    """Points per task: the caller's, or automatic (see :func:`sweep`)."""
    if chunk_size is None:
        if plan.is_vec:
            return VECTORIZED_CHUNK
        n_workers = plan.backend.n_workers if plan.backend is not None else 1
        return max(1, min(MAX_AUTO_CHUNK, math.ceil(plan.design.size
                                                    / (TASKS_PER_WORKER * n_workers))))
    if int(chunk_size) != chunk_size or chunk_size < 1:
        raise ParameterError(f"chunk_size = {chunk_size!r}: must be a positive integer")
    return int(chunk_size)


def _run(
    plan: _Plan,
    store: str | os.PathLike[str] | None,
    chunk_size: int | None,
    progress: ProgressCallback | None,
) -> tuple[MemorySink | ZarrSink, str]:
    """Open the sink, find the pending chunks, evaluate them and write the results."""
    design = plan.design
    total = design.size
    block = block_shape(design.shape, _chunk_size(plan, chunk_size))
    units = dict(plan.fn.units)
    spec = sweep_spec(design, plan.base, plan.fn.key)
    sink: MemorySink | ZarrSink
    if store is None:
        sink = MemorySink(design, units)
    else:
        sink = ZarrSink(store, design, block, len(blocks(design.shape, block)), spec, units)
        block = sink.block
    parts = blocks(design.shape, block)
    spec_text = spec_json(dict(spec, block=list(block)))
    done = sink.pending(len(parts))
    n_done = sum(block_size(parts[i]) for i in np.flatnonzero(done))
    if progress is not None:
        progress(n_done, total)

    def write(i: int, result: ChunkResult) -> None:
        nonlocal n_done
        sink.write(i, parts[i], result)
        n_done += block_size(parts[i])
        if progress is not None:
            progress(n_done, total)

    todo = [i for i in range(len(parts)) if not done[i]]
    try:
        if todo and plan.is_vec:
            _run_vectorized(plan, parts, todo, write)
        elif todo:
            assert plan.backend is not None
            _warm_up(plan)
            tasks = (plan.task(i, parts[i]) for i in todo)
            run_tasks(plan.backend, tasks, len(todo), write)
    finally:
        if isinstance(sink, ZarrSink):
            sink.close()
    return sink, spec_text


def _warm_up(plan: _Plan) -> None:
    """Compile once here (spawned workers load the on-disk Numba cache) rather than once in
    every worker."""
    if plan.backend is not None and plan.backend.cached:
        plan.fn.warmup(plan.base)


def _run_vectorized(
    plan: _Plan,
    parts: list[tuple[slice, ...]],
    todo: list[int],
    write: Callable[[int, ChunkResult], None],
) -> None:
    """One call over the whole grid; if it raises, points are evaluated one by one so the
    failing ones are recorded with their error."""
    design, fn = plan.design, plan.fn
    shape = design.shape
    t0 = time.perf_counter()
    try:
        params = plan.base.replace(**design.broadcast_values())
        out = fn(params)
        full = {k: np.broadcast_to(np.asarray(v, dtype=float), shape) for k, v in out.items()}
    except Exception as exc:  # noqa: BLE001 - fall back to per-point evaluation
        warnings.warn(
            f"vectorized evaluation failed ({type(exc).__name__}: {exc}); evaluating the "
            f"{design.size} points one by one to record which fail",
            UserWarning,
            stacklevel=3,
        )
        full = None
    per_point = (time.perf_counter() - t0) / max(1, design.size)
    if full is None:
        plan = _Plan(_PointOf(fn), False, None,  # type: ignore[arg-type]
                     plan.base, design, list(design.names), [])
    for i in todo:
        b = parts[i]
        if full is None:
            write(i, run_chunk(plan.task(i, b)))
            continue
        n = block_size(b)
        values = {k: np.ascontiguousarray(v[b]).ravel() for k, v in full.items()}
        write(i, ChunkResult(i, values, ["ok"] * n, [""] * n, np.full(n, per_point)))


@dataclass(frozen=True, eq=False)
class _PointOf:
    """A vectorized quantity applied to one scalar point (run in the client only)."""

    fn: SweepQuantity

    def __call__(self, params: Params) -> dict[str, float]:
        return {k: float(np.asarray(v, dtype=float)) for k, v in self.fn(params).items()}
