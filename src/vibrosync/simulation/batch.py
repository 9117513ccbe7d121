"""simulate_batch(): many runs of the machine in one compiled, multi-threaded call.

:func:`simulate_batch` sets up every parameter point as :func:`simulate` does (the
checks, the motors sized to each point, the steady initial state), then integrates all
of them in one call of :func:`vibrosync.integrate.batch.integrate_many`, the points
shared out among Numba's threads with no Python between them, and returns one
:class:`SimulationResult` per point, in order.  Each result equals ``simulate(point,
**options)`` to the last bit (same stepper, same arguments, same segments), except that
``stats.wall_s`` is the point's share of the batch's integration time.

For a sweep or the locking-range search: ``simulate_batch(points, **simulate_options)``
with a list of scalar :class:`Params` (a chunk of the grid: one call per chunk, e.g. one
Dask task with ``threads=1``), then ``[r.summary() for r in results]``; points whose
motors differ (motor axes, the locking-range probes of motor 2's supply) pass one motors
value per point as ``point_motors``.  A Params with array fields is taken point by point
in C order of its broadcast shape.

Kicks that keep the velocities (the default :class:`Kick`) are applied inside the
compiled call; kicks that keep the momenta need the mass matrix (Python) and split the
call into one call per segment.  Progress callbacks and the SciPy backend are not
available here (use :func:`simulate`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.machine.dynamics import IDX_PHI
from vibrosync.simulation.backends import (
    MAX_STEPS,
    compiled_inputs,
    compiled_outcome,
    limits,
)
from vibrosync.simulation.core import (
    _check_memory,
    _finish,
    _prepare,
    _Run,
    sample_array,
    simulate_options,
)
from vibrosync.simulation.events import _apply_kick
from vibrosync.simulation.result import SimulationResult
from vibrosync.theory.params import Params

__all__ = ["simulate_batch", "simulate_each", "points_of", "PARALLEL_CHUNKSIZE"]

#: Runs handed to a thread at a time (Numba's parallel chunk size): 1 = each thread takes
#: the next run when it finishes one (dynamic scheduling), so that runs of unequal cost (a
#: run that stalls early, kpsi1 from 3e4 to 7e4: 9 % more right-hand sides in the upper
#: half) do not leave a thread idle at the end; 0 = Numba's default, equal contiguous
#: shares (benchmarks/bench_batch.py compares the two).
PARALLEL_CHUNKSIZE = 1


def points_of(points: Any) -> list[Params]:
    """The scalar parameter sets of ``points``: a sequence of Params, or one Params
    whose array fields broadcast to a shape (its points in C order)."""
    if isinstance(points, Params):
        if points.is_scalar:
            return [points]
        shape = points.shape
        names = [f for f, v in points.to_dict().items() if np.ndim(v)]
        arrays = {f: np.broadcast_to(np.asarray(getattr(points, f), dtype=float), shape)
                  for f in names}
        return [points.replace(**{f: float(a[idx]) for f, a in arrays.items()})
                for idx in np.ndindex(*shape)]
    try:
        out = list(points)
    except TypeError:
        raise ParameterError(
            f"points: expected a Params or a sequence of Params, got {type(points).__name__}"
        ) from None
    for k, p in enumerate(out):
        if not isinstance(p, Params):
            raise ParameterError(f"points[{k}]: expected a Params, got {type(p).__name__}")
    return out


def simulate_batch(
    points: Any,
    *,
    threads: int | None = None,
    point_motors: Sequence[Any] | None = None,
    **options: Any,
) -> list[SimulationResult]:
    """Simulate every point of ``points`` (see the module docstring) in one compiled call.

    ``options``: the keyword arguments of :func:`simulate` (``motors``, ``t_end``,
    ``events``, ``rtol``, ``method``, ...; not ``backend`` nor ``progress``), applied to
    every point; ``motors`` None or a name sizes the motors to each point.
    ``point_motors``: one ``motors`` value per point instead (e.g. the probes of a
    locking-range search, each with motor 2 at another supply frequency).
    ``threads``: Numba threads for the call (default: Numba's current setting, one per
    core).  Returns a list of :class:`SimulationResult`, one per point, in order; the
    first point that cannot be set up raises its error.
    """
    out = simulate_each(points, threads=threads, point_motors=point_motors, **options)
    for res in out:
        if isinstance(res, Exception):
            raise res
    return out  # type: ignore[return-value]


def simulate_each(
    points: Any,
    *,
    threads: int | None = None,
    point_motors: Sequence[Any] | None = None,
    **options: Any,
) -> list[SimulationResult | Exception]:
    """:func:`simulate_batch`, with the error of a point that cannot be set up (a
    :class:`ParameterError`, a motor that cannot be sized) in its place in the list
    instead of raised: a sweep records it and the other points still run."""
    from vibrosync.integrate import dop853 as _dop853
    from vibrosync.integrate.batch import integrate_many

    opts = simulate_options(options, refused=("backend", "progress"))
    motors = opts.pop("motors")
    pts = points_of(points)
    if not pts:
        return []
    if threads is not None and not (isinstance(threads, int) and threads >= 1):
        raise ParameterError(f"threads = {threads!r}: expected an integer >= 1 (unit: 1)")
    if point_motors is None:
        per_point = [motors] * len(pts)
    else:
        per_point = list(point_motors)
        if motors is not None or len(per_point) != len(pts):
            raise ParameterError(
                f"point_motors: expected one motors value per point ({len(pts)}), got "
                f"{len(per_point)}" + (" and motors as well" if motors is not None else ""),
                field_name="point_motors",
            )
    results: list[SimulationResult | Exception | None] = [None] * len(pts)
    runs: dict[int, _Run] = {}
    for k, (p, m) in enumerate(zip(pts, per_point, strict=True)):
        try:
            runs[k] = _prepare(p, motors=m, backend="compiled", allocate=False, **opts)
        except Exception as exc:  # noqa: BLE001 - the point's error is its result
            results[k] = exc
    if runs:
        _dop853.refresh_cache()
    # one compiled call per state size (d-q motors carry electrical states)
    groups: dict[int, list[int]] = {}
    for k, run in runs.items():
        groups.setdefault(run.y0.size, []).append(k)
    old_threads = numba.get_num_threads()
    old_chunk = numba.get_parallel_chunksize()
    try:
        if threads is not None:
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        numba.set_parallel_chunksize(PARALLEL_CHUNKSIZE)
        for idx in groups.values():
            group = [runs[k] for k in idx]
            for k, res in zip(idx, _integrate_group(group, integrate_many), strict=True):
                results[k] = res
    finally:
        numba.set_parallel_chunksize(old_chunk)
        numba.set_num_threads(old_threads)
    return results  # type: ignore[return-value]


def _integrate_group(runs: list[_Run], integrate_many: Any) -> list[SimulationResult]:
    """Integrate runs of one state size in one compiled call (or one per segment)."""
    from vibrosync.integrate.batch import PAD, WORK_ROWS
    first = runs[0]
    N, n = len(runs), first.y0.size
    t_out = first.t_out
    _check_memory(first.t_end, float(first.options["sample_dt"]), (n + 2) * N)
    inputs = [compiled_inputs(r.P, r.pair, r.n_states, r.method) for r in runs]
    system = inputs[0][0]
    P = np.stack([x[1] for x in inputs])
    kinds = np.stack([x[2] for x in inputs])
    mwidth = max(max(x[3].size, x[4].size) for x in inputs)
    MP1 = np.zeros((N, mwidth))
    MP2 = np.zeros((N, mwidth))
    for k, x in enumerate(inputs):
        MP1[k, :x[3].size] = x[3]
        MP2[k, :x[4].size] = x[4]
    # each run its own scratch block, small rows padded to cache lines (integrate_many)
    Y = np.stack([r.y0 for r in runs])
    T = np.zeros(N)
    CTRL = np.zeros((N, PAD))
    OUT = sample_array((N, t_out.size, n + 2))
    KOUT = np.zeros(N, dtype=np.int64)
    LIMITS = np.stack([limits(r.pair) for r in runs])
    WINDOWS = np.zeros((N, PAD))
    WINDOWS[:, :4] = [[0.0, y[IDX_PHI], 0.0, y[IDX_PHI + 1]] for y in Y]
    STATS = np.zeros((N, PAD), dtype=np.int64)
    STATUS = np.zeros(N, dtype=np.int64)
    NSEG = np.zeros(N, dtype=np.int64)
    WORK = np.zeros((N, WORK_ROWS, n))
    kicks = first.kicks
    bounds = np.array([k.t for k in kicks] + [first.t_end])

    def call(t_bounds: np.ndarray, kick_rotor: np.ndarray, kick_dphi: np.ndarray) -> float:
        tic = time.perf_counter()
        integrate_many(system, Y, T, t_bounds, kick_rotor, kick_dphi, P, kinds, MP1, MP2,
                       first.rtol, first.atol, CTRL, first.max_step, t_out, OUT, KOUT,
                       LIMITS, WINDOWS, MAX_STEPS, STATS, STATUS, NSEG, WORK)
        return time.perf_counter() - tic

    none_i = np.zeros(0, dtype=np.int64)
    none_f = np.zeros(0)
    # compile (or load from the disk cache) outside the timed region: no segment
    integrate_many(system, Y[:0], T[:0], bounds, none_i, none_f, P[:0], kinds[:0], MP1[:0],
                   MP2[:0], first.rtol, first.atol, CTRL[:0], first.max_step, t_out, OUT[:0],
                   KOUT[:0], LIMITS[:0], WINDOWS[:0], MAX_STEPS, STATS[:0], STATUS[:0],
                   NSEG[:0], WORK[:0])
    if all(k.conserve == "velocities" for k in kicks):
        wall = call(bounds, np.array([k.rotor - 1 for k in kicks], dtype=np.int64),
                    np.array([float(k.dphi) for k in kicks]))
    else:  # momenta-conserving kicks need the mass matrix: one call per segment
        wall = 0.0
        for seg in range(bounds.size):
            wall += call(bounds[seg:seg + 1], none_i, none_f)
            if seg < len(kicks):
                for k, r in enumerate(runs):
                    if STATUS[k] == 0:
                        Y[k] = _apply_kick(kicks[seg], Y[k], r.machine, r.pair,
                                           r.exact_rotation, r.mount)
                        WINDOWS[k, :4] = (T[k], Y[k, IDX_PHI], T[k], Y[k, IDX_PHI + 1])
    out = []
    for k, r in enumerate(runs):
        r.out = OUT[k]
        outcome = compiled_outcome(int(STATUS[k]), float(T[k]), int(KOUT[k]), STATS[k], Y[k],
                                   WINDOWS[k], LIMITS[k], wall / N, int(NSEG[k]))
        out.append(_finish(r, *outcome))
    return out
