"""The worker side of a sweep: one task is one block of points (layer 6).

:func:`run_chunk` runs in a worker process (a local pool, a Dask worker, or the client for
the serial executor).  It evaluates the quantity at every point of its block, each point
with the swept fields replaced in the base :class:`~vibrosync.theory.params.Params`, and
returns a :class:`ChunkResult`: one float64 column per output, and per point a status,
a message and the wall time.

Contract of a point: an exception is data, not a crash (``status = "error"``, the message
is ``"Type: text"`` cut to :data:`MAX_MESSAGE` characters), so the worker stays alive and
the modules it imported (and the kernels they compiled) serve the next task.  An output is
a number, a bool (1.0 / 0.0), None (NaN) or a 1-d sequence (stored as ``name_1``,
``name_2``, ...); ``"status"`` and ``"message"`` of the mapping go to the status
variables; a string output is refused.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync.theory.params import Params

__all__ = ["MAX_MESSAGE", "ChunkResult", "ChunkTask", "as_number",
           "failed_chunk", "normalize", "run_chunk"]

#: Longest error message kept per point (characters).
MAX_MESSAGE = 2000


@dataclass(frozen=True, eq=False)
class ChunkTask:
    """One block of points: chunk number, quantity, base parameters, the swept values of
    the block's ``n`` points (Params fields, and the extra axes the quantity accepts)."""

    chunk: int
    fn: Callable[..., Any]
    base: Params | Any  # or a described machine (field paths as the swept names)
    fields: dict[str, np.ndarray]
    extra: dict[str, np.ndarray]
    n: int


@dataclass(frozen=True, eq=False)
class ChunkResult:
    """What one task returns: a column per output, status, message, wall time per point."""

    chunk: int
    values: dict[str, np.ndarray]
    status: list[str]
    message: list[str]
    wall: np.ndarray
    #: False when the task itself failed (worker died, module missing on a Dask worker...):
    #: the error is recorded but the chunk is not flagged complete, so a rerun retries it.
    final: bool = True


def as_number(value: Any) -> float:
    """An output as the float stored: None -> NaN, bools -> 1.0 / 0.0."""
    if value is None:
        return math.nan
    if isinstance(value, (bool, np.bool_)):
        return 1.0 if value else 0.0
    return float(value)


def normalize(out: Mapping[str, Any]) -> tuple[dict[str, float], str, str]:
    """``(values, status, message)`` of one point's output (see the module docstring)."""
    if not isinstance(out, Mapping):
        # outside the quantity protocol (a plain callable is wrapped to return a mapping)
        return {"value": as_number(out)}, "ok", ""
    values: dict[str, float] = {}
    status = str(out.get("status", "ok") or "ok")
    message = str(out.get("message", "") or "")
    for key, value in out.items():
        if key in ("status", "message"):
            continue
        if isinstance(value, str):
            raise TypeError(f"output {key!r} is a string; only numbers are stored")
        if isinstance(value, (list, tuple, np.ndarray)) and np.ndim(value) > 0:
            for j, v in enumerate(np.ravel(value)):
                values[f"{key}_{j + 1}"] = as_number(v)
        else:
            values[str(key)] = as_number(value)
    return values, status, message


def run_chunk(task: ChunkTask) -> ChunkResult:
    """Evaluate ``task.fn`` at every point of one chunk (runs in a worker process).

    Exceptions of a point are caught and recorded; the worker process stays alive, so
    modules it imported (and kernels they compiled) serve the next task.
    """
    columns: dict[str, np.ndarray] = {}
    status: list[str] = []
    message: list[str] = []
    wall = np.empty(task.n)
    for i in range(task.n):
        t0 = time.perf_counter()
        try:
            changes = {k: float(v[i]) for k, v in task.fields.items()}
            params = task.base.replace(**changes) if changes else task.base
            if task.extra:
                out = task.fn(params, extra={k: float(v[i]) for k, v in task.extra.items()})
            else:
                out = task.fn(params)
            values, st, msg = normalize(out)
        except Exception as exc:  # noqa: BLE001 - a failed point is data, not a crash
            values, st, msg = {}, "error", f"{type(exc).__name__}: {exc}"
        wall[i] = time.perf_counter() - t0
        for key, value in values.items():
            col = columns.get(key)
            if col is None:
                col = columns[key] = np.full(task.n, np.nan)
            col[i] = value
        status.append(st)
        message.append(msg[:MAX_MESSAGE])
    return ChunkResult(task.chunk, columns, status, message, wall)


def failed_chunk(task: ChunkTask, exc: BaseException) -> ChunkResult:
    """The result of a task that failed as a whole: every point an error, not final."""
    msg = f"task failed: {type(exc).__name__}: {exc}"[:MAX_MESSAGE]
    return ChunkResult(
        task.chunk, {}, ["error"] * task.n, [msg] * task.n, np.full(task.n, np.nan), final=False
    )
