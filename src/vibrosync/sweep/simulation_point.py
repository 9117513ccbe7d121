"""One time simulation per sweep point (Section 7 of Hou et al., *Machines* 2025, 13, 534)
(layer 6).

:class:`SimulationPoint` is a per-point sweep quantity
(:class:`vibrosync.sweep.quantities.SweepQuantity`): it runs
:func:`vibrosync.simulation.simulate` with its options at each point and stores the run's
summary, the amplitudes of the summary's "after" window (the Section 4.2 definition: the
largest |coordinate|) and the run's status and message.  Besides :class:`Params` fields it
accepts the axes ``motor1.<field>`` and ``motor2.<field>`` (any init field of the motor
dataclasses of :mod:`vibrosync.machine.motors`, e.g. ``motor2.f_supply``, changed at
constant V/f).  The simulator is imported when a point first runs, so a sweep that only
builds its quantity stays fast.

A sweep task (a block of points) runs through :meth:`SimulationPoint.run_block`: every
point of the block in ONE call of :func:`vibrosync.simulation.simulate_batch` (one thread
in a pool or Dask worker process, every core in the client with the serial executor),
whose runs equal ``simulate``'s to the last bit, so a block gives the numbers of the
per-point path (``SimulationPoint(options)(params)``); a point that cannot be set up or
whose outputs fail is recorded with its error, as :func:`vibrosync.sweep.tasks.run_chunk`
records it, and the other points still run.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from vibrosync.sweep.tasks import (
    MAX_MESSAGE,
    ChunkResult,
    ChunkTask,
    as_number,
    normalize,
    run_chunk,
)
from vibrosync.theory.params import ParameterError, Params

__all__ = ["SimulationPoint"]


@dataclass(frozen=True, eq=False)
class SimulationPoint:
    """One time simulation per point (Section 7): ``simulate(params, **options).summary()``.

    ``options`` are keyword arguments of :func:`vibrosync.simulation.simulate` (``motors``,
    ``t_end``, ``events``, ``rtol``, ...), plus ``motor_kind`` ("kloss", "dq", "ideal": the
    Table 2 motors of that model sized to the point's load,
    :func:`vibrosync.simulation.default_motors`, when ``motors`` is not given) and
    ``motor_overrides`` ({"motor1.FIELD": value}: applied to every point's motors before
    the axes, :func:`vibrosync.machine.motors.apply_motor_overrides`).  Axes
    ``motor1.<attr>`` / ``motor2.<attr>`` replace that field of the motor (the ``motors``
    option, or those default motors for the point's parameters).  Amplitudes ``X1_after``
    ... ``Psi2_after`` are the largest |coordinate| over the summary's "after" window.
    The summary's lists (``speeds_before`` etc.) are returned as ``speeds_before_1``,
    ``speeds_before_2``; booleans as 1.0/0.0; None as NaN; the result's ``status`` and
    ``message`` go to the sweep's status variables.
    """

    options: Mapping[str, Any] = field(default_factory=dict)
    vectorized: ClassVar[bool] = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "options", dict(self.options or {}))

    def accepts_axis(self, name: str) -> bool:
        """True for ``motor1.<field>`` / ``motor2.<field>`` of the motor dataclasses."""
        from vibrosync.machine.motors import motor_fields, split_motor_key, table2_motors

        parsed = split_motor_key(name)
        if parsed is None:
            return False
        i, attr = parsed
        motors = self.options.get("motors")
        if motors is None or isinstance(motors, str):
            kind = motors or self.options.get("motor_kind") or "kloss"
            motors = table2_motors(kind=kind)
        return attr in motor_fields(motors[i])

    def _motors(self, params: Params, extra: Mapping[str, float]) -> Any:
        motors = self.options.get("motors")
        if motors is None:
            motors = self.options.get("motor_kind")  # None or "kloss" / "dq" / "ideal"
        changes = {**dict(self.options.get("motor_overrides") or {}), **dict(extra)}
        if not changes:
            return motors
        if motors is None or isinstance(motors, str):
            from vibrosync.simulation import default_motors

            motors = default_motors(params, motors or "kloss")
        from vibrosync.machine.motors import apply_motor_overrides, split_motor_key

        for name in changes:
            if split_motor_key(name) is None:
                raise ParameterError(f"unknown sweep axis {name!r}", field_name=name)

        # f_supply is detuned as a constant-V/f inverter would (the curve shifts with the
        # synchronous speed; replacing f_supply alone would pivot a Kloss curve)
        return apply_motor_overrides(motors, changes)

    def warmup(self, params: Params) -> None:
        """Run a very short simulation so that Numba writes its on-disk cache once; local
        pool workers then load the compiled kernels instead of each compiling them."""
        from vibrosync.simulation import simulate

        options = {k: v for k, v in self.options.items()
                   if k not in ("motor_kind", "motor_overrides", "events")}
        options["motors"] = self._motors(params, {})
        options["t_end"] = 0.01
        try:
            simulate(params, **options)
        except Exception:  # noqa: BLE001 - the real points report their own errors
            pass

    def __call__(self, params: Params, extra: Mapping[str, float] | None = None) -> dict[str, Any]:
        return self.outputs(self.run(params, extra))

    def run(self, params: Params, extra: Mapping[str, float] | None = None) -> Any:
        """The point's :class:`~vibrosync.simulation.SimulationResult`."""
        from vibrosync.simulation import simulate

        options = {k: v for k, v in self.options.items()
                   if k not in ("motor_kind", "motor_overrides")}
        options["motors"] = self._motors(params, extra or {})
        return simulate(params, **options)

    def run_block(self, task: ChunkTask, threads: int = 1) -> ChunkResult:
        """Every point of one sweep task in one :func:`simulate_batch` call on ``threads``
        Numba threads (see the module docstring).  A subclass that changes ``__call__``
        (what a point computes) runs point by point instead."""
        if (type(self).__call__ is not SimulationPoint.__call__
                or self.options.get("backend", "compiled") != "compiled"
                or self.options.get("progress") is not None):
            return run_chunk(task)
        from vibrosync.simulation.batch import simulate_each

        t0 = time.perf_counter()
        n = task.n
        errors: dict[int, str] = {}
        points, motors, where = [], [], []
        for i in range(n):
            try:
                changes = {k: float(v[i]) for k, v in task.fields.items()}
                params = task.base.replace(**changes) if changes else task.base
                motors.append(self._motors(params, {k: float(v[i])
                                                    for k, v in task.extra.items()}))
                points.append(params)
                where.append(i)
            except Exception as exc:  # noqa: BLE001 - a failed point is data, not a crash
                errors[i] = f"{type(exc).__name__}: {exc}"
        options = {k: v for k, v in self.options.items()
                   if k not in ("motor_kind", "motor_overrides", "motors")}
        try:
            runs = simulate_each(points, threads=threads, point_motors=motors, **options)
        except Exception as exc:  # noqa: BLE001 - options every point shares are wrong
            runs = [exc] * len(points)
        columns: dict[str, np.ndarray] = {}
        status, message = ["error"] * n, [""] * n
        for i, run in zip(where, runs, strict=True):
            try:
                if isinstance(run, Exception):
                    raise run
                values, status[i], msg = normalize(self.outputs(run))
                message[i] = msg[:MAX_MESSAGE]
            except Exception as exc:  # noqa: BLE001 - a failed point is data, not a crash
                errors[i] = f"{type(exc).__name__}: {exc}"
                continue
            for key, value in values.items():
                col = columns.get(key)
                if col is None:
                    col = columns[key] = np.full(n, np.nan)
                col[i] = value
        for i, msg in errors.items():
            status[i], message[i] = "error", msg[:MAX_MESSAGE]
        wall = np.full(n, (time.perf_counter() - t0) / max(n, 1))
        return ChunkResult(task.chunk, columns, status, message, wall)

    def outputs(self, result: Any) -> dict[str, Any]:
        """The numbers a sweep stores for one run (see the class docstring)."""
        out: dict[str, Any] = {}
        summary = result.summary()
        for key, value in summary.items():
            if isinstance(value, (list, tuple, np.ndarray)):
                for j, v in enumerate(np.ravel(value)):
                    out[f"{key}_{j + 1}"] = as_number(v)
            elif isinstance(value, str):
                continue
            else:
                out[key] = as_number(value)
        if result.status == "ok":
            # Largest |coordinate| over the summary's "after" window (Section 4.2 definition).
            amp = result.amplitudes(*result.windows()[1])
            for name in ("X1", "Y1", "Psi1", "X2", "Y2", "Psi2"):
                out[f"{name}_after"] = float(getattr(amp, name))
        out["status"] = str(result.status)
        out["message"] = str(result.message or "")
        return out

    @property
    def units(self) -> dict[str, str]:
        return {
            "speeds_before_1": "rad/s",
            "speeds_before_2": "rad/s",
            "speeds_after_1": "rad/s",
            "speeds_after_2": "rad/s",
            "theta_before": "rad",
            "theta_after": "rad",
            "drift_before": "rad/s",
            "drift_after": "rad/s",
            "wall_s": "s",
            "X1_after": "m",
            "Y1_after": "m",
            "Psi1_after": "rad",
            "X2_after": "m",
            "Y2_after": "m",
            "Psi2_after": "rad",
        }

    @property
    def key(self) -> str:
        """Identity recorded in a sweep store.  Equivalent spellings of the default motors
        (``motors=None``, ``motor_kind="kloss"``, ``motors="kloss"``) give the same key."""
        opts = dict(self.options)
        kind = opts.pop("motor_kind", None)
        if opts.get("motors") is None:
            opts["motors"] = kind or "kloss"
        items = ", ".join(f"{k}={opts[k]!r}" for k in sorted(opts))
        return f"simulate({items})"
