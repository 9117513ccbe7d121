"""Time simulation of any described machine with its motors.

:func:`simulate_machine` integrates the generated equations (:mod:`vibrosync.machines.
equations`, compiled by :mod:`vibrosync.machines.compiled`) with the DOP853 stepper of
the simulator (same tableau, controller, dense output, health limits and stall rule as
:func:`vibrosync.simulation.simulate`), applies phase kicks, samples the state and returns
a :class:`~vibrosync.machines.results.MachineSimulation`.

For the paper's machine (:func:`vibrosync.machines.paper`) every choice is the one
:func:`vibrosync.simulation.simulate` makes: the same motors (sized to the load), the same
starting state (rotors at phase 0 turning at their operating speeds, bodies on the
closed-form linear steady state of the centrifugal forces), the motors' own rotors added
to the rotors' inertia, the same tolerances, limits and sampling; so the run is the same
run (tests/test_machines_simulation.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.machines import compiled
from vibrosync.machines.description import Machine
from vibrosync.machines.equations import pack, structure
from vibrosync.machines.linear import linear_model, single_response
from vibrosync.machines.motors import operating_speeds, sized_motors
from vibrosync.machines.results import MachineSimulation, Run
from vibrosync.simulation.backends import (
    MAX_DISPLACEMENT,
    MAX_STEPS,
    MAX_SWING,
    STALL_BELOW,
    STALL_PERIODS,
)
from vibrosync.simulation.core import ATOL_RANGE, DOP853_STABILITY, RTOL_RANGE
from vibrosync.simulation.events import Kick

__all__ = ["MachineKick", "simulate_machine", "initial_state", "make_run"]


@dataclass(frozen=True)
class MachineKick:
    """Add ``dphi`` (rad) to exciter ``exciter``'s phase (name or index) at ``t`` (s); all
    velocities kept (the ``conserve="velocities"`` rule of :class:`vibrosync.simulation.
    Kick`)."""

    t: float
    exciter: str | int
    dphi: float = math.pi / 2

    def __post_init__(self) -> None:
        if not (isinstance(self.t, (int, float)) and math.isfinite(self.t) and self.t > 0):
            raise ParameterError(f"MachineKick.t = {self.t!r}: must be finite and > 0 "
                                 "(unit: s)", field_name="t")
        if not (isinstance(self.dphi, (int, float)) and math.isfinite(self.dphi)):
            raise ParameterError(f"MachineKick.dphi = {self.dphi!r}: must be finite "
                                 "(unit: rad)", field_name="dphi")


def _kick_index(machine: Machine, ev: Any) -> tuple[float, int, float]:
    if isinstance(ev, Kick):
        if ev.conserve != "velocities":
            raise ParameterError(f"Kick.conserve = {ev.conserve!r}: a machine run keeps the "
                                 "velocities ('velocities')", field_name="conserve")
        if ev.rotor > len(machine.exciters):
            raise ParameterError(f"Kick.rotor = {ev.rotor}: the machine has "
                                 f"{len(machine.exciters)} exciters", field_name="rotor")
        return float(ev.t), ev.rotor - 1, float(ev.dphi)
    if isinstance(ev, MachineKick):
        if isinstance(ev.exciter, str):
            i = machine.exciter_index(ev.exciter)
        else:
            i = int(ev.exciter)
            if not 0 <= i < len(machine.exciters):
                raise ParameterError(f"MachineKick.exciter = {ev.exciter!r}: no such exciter",
                                     field_name="exciter")
        return float(ev.t), i, float(ev.dphi)
    raise ParameterError(f"events: {ev!r} is not a MachineKick or Kick", field_name="events")


def _positive(name: str, value: Any, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r}: expected a number (unit: {unit})",
                             field_name=name) from None
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} = {value!r}: must be finite and > 0 (unit: {unit})",
                             field_name=name)
    return v


def _resolve_motors(machine: Machine, motors: Any) -> tuple[Any, ...]:
    if motors is None:
        return sized_motors(machine)
    if isinstance(motors, str):
        return sized_motors(machine.replace(exciters=tuple(
            _with_motor(e, motors) for e in machine.exciters)))
    pair = tuple(motors)
    if len(pair) != len(machine.exciters):
        raise ParameterError(f"motors: expected {len(machine.exciters)} motors, one per "
                             f"exciter, got {len(pair)}", field_name="motors")
    for m in pair:
        if not all(hasattr(m, a) for a in ("kind", "n_states", "pack", "initial_states")):
            raise ParameterError(f"motors: {m!r} is not a motor model", field_name="motors")
    return pair


def _with_motor(e: Any, name: str) -> Any:
    import dataclasses

    return dataclasses.replace(e, motor=name)


def initial_state(machine: Machine, motors: tuple[Any, ...], mode: Any = "steady") -> np.ndarray:
    """The mechanical state [q, q'] at t = 0 (``"steady"``, ``"spin"``, ``"rest"`` or an
    array of 2 x coordinates), as :func:`vibrosync.simulation.simulate` starts."""
    n = machine.n_coordinates
    nb = 3 * len(machine.bodies)
    y = np.zeros(2 * n)
    if isinstance(mode, str) or mode is None:
        mode = mode or "steady"
        if mode not in ("rest", "spin", "steady"):
            raise ParameterError(f"initial_state = {mode!r}: expected 'rest', 'spin', "
                                 "'steady' or an array", field_name="initial_state")
        if mode == "rest":
            for i, m in enumerate(motors):
                y[n + nb + i] = float(m.speed) if int(m.kind) == 0 else 0.0
            return y
        speeds = operating_speeds(machine, motors)
        y[n + nb:] = speeds
        if mode == "spin":
            return y
        # bodies on the linear steady state of each exciter at its own speed
        for i in range(len(machine.exciters)):
            z = single_response(machine, i, speeds[i], gravity=False)
            y[:nb] += z.real
            y[n:n + nb] += (1j * speeds[i] * z).real
        return y
    arr = np.asarray(mode, dtype=float).ravel()
    if arr.size != 2 * n or not np.all(np.isfinite(arr)):
        raise ParameterError(f"initial_state has {arr.size} values: expected {2 * n} finite "
                             "values [q, q']", field_name="initial_state")
    return arr


def _fastest_mode(machine: Machine) -> float:
    lm = linear_model(machine)
    Minv = np.linalg.inv(lm.M)
    k = lm.M.shape[0]
    sysm = np.block([[np.zeros((k, k)), np.eye(k)], [-Minv @ lm.K, -Minv @ lm.C]])
    return float(np.max(np.abs(np.linalg.eigvals(sysm))))


def make_run(machine: Machine, st: Any, motors: Sequence[Any], *,
             extra_inertia: float = 0.0) -> Run:
    """The compiled module of structure ``st`` with ``machine``'s packed data for
    ``motors`` (one per exciter): each motor's own rotor inertia, plus ``extra_inertia``
    (kg*m^2), added to its exciter's; the motors' electrical states in exciter order after
    q and q'; limits: the simulator's largest displacement and swing, stall windows off
    (0; :func:`simulate_machine` sets them for real motors)."""
    n_q, ne = machine.n_coordinates, len(motors)
    n_states = [int(m.n_states) for m in motors]
    offsets = [2 * n_q + sum(n_states[:i]) for i in range(ne)]
    inertia = tuple(float(getattr(m, "inertia", 0.0)) + extra_inertia for m in motors)
    P = pack(machine, st, extra_inertia=inertia)
    kinds = np.array([int(m.kind) for m in motors] + n_states + offsets, dtype=np.int64)
    width = max([int(np.asarray(m.pack()).size) for m in motors] + [1])
    MP = np.zeros((max(ne, 1), width))
    for i, m in enumerate(motors):
        p = np.asarray(m.pack(), dtype=np.float64)
        MP[i, :p.size] = p
    lim = np.zeros(2 + 2 * max(ne, 1))
    lim[0], lim[1] = MAX_DISPLACEMENT, MAX_SWING
    return Run(compiled.load(st), P, kinds, MP, lim, n_q, 3 * len(machine.bodies))


def simulate_machine(
    machine: Machine,
    *,
    motors: Any = None,
    t_end: float = 40.0,
    events: Sequence[Any] = (),
    initial_state_: Any = "steady",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    exact_rotation: bool = True,
    sample_dt: float = 1e-3,
    max_step: float = math.inf,
    progress: Callable[[float], None] | None = None,
) -> MachineSimulation:
    """Simulate ``machine`` from t = 0 to ``t_end`` (module docstring).

    ``motors``: None (each exciter's own, names sized), a name for all ("kloss", "dq",
    "ideal", "free") or one motor model per exciter.  ``events``: :class:`MachineKick` (or
    :class:`vibrosync.simulation.Kick`, rotor k = exciter k - 1).  ``initial_state_``:
    "steady" (default), "spin", "rest" or [q, q'].  The other options are those of
    :func:`vibrosync.simulation.simulate`.
    """
    if not isinstance(machine, Machine):
        raise ParameterError(f"machine: expected a Machine, got {type(machine).__name__}")
    t_end = _positive("t_end", t_end, "s")
    rtol = _positive("rtol", rtol, "1")
    atol = _positive("atol", atol, "1")
    sample_dt = _positive("sample_dt", sample_dt, "s")
    max_step = _positive("max_step", max_step, "s") if math.isfinite(max_step) else math.inf
    for name, value, (lo, hi) in (("rtol", rtol, RTOL_RANGE), ("atol", atol, ATOL_RANGE)):
        if not lo <= value <= hi:
            raise ParameterError(f"{name} = {value!r}: must be in [{lo:g}, {hi:g}] (unit: 1)",
                                 field_name=name)
    lam = _fastest_mode(machine)
    if t_end * lam / DOP853_STABILITY > MAX_STEPS:
        raise ParameterError(f"the fastest mode ({lam:.3g} 1/s) needs more than {MAX_STEPS:.3g} "
                             f"steps for t_end = {t_end:g} s: shorten t_end or check the values "
                             "and their units", field_name="t_end")
    kicks = sorted((_kick_index(machine, ev) for ev in events), key=lambda k: k[0])
    for t_k, _, _ in kicks:
        if t_k >= t_end:
            raise ParameterError(f"kick at t = {t_k!r}: must be < t_end = {t_end!r} (unit: s)",
                                 field_name="events")
    mots = _resolve_motors(machine, motors)
    ne = len(machine.exciters)
    n_q = machine.n_coordinates
    nb3 = 3 * len(machine.bodies)
    n_states = [int(m.n_states) for m in mots]
    n = 2 * n_q + sum(n_states)
    mech = initial_state(machine, mots, initial_state_)
    for i, m in enumerate(mots):
        if int(m.kind) == 0 and mech[n_q + nb3 + i] != float(m.speed):
            name = machine.exciters[i].name
            raise ParameterError(f"initial_state: the speed of exciter {name!r} differs from "
                                 f"its ideal drive's {float(m.speed)!r} (unit: rad/s)",
                                 field_name="initial_state")
    st = structure(machine, exact_rotation=exact_rotation)
    run = make_run(machine, st, mots)
    y0 = np.zeros(n)
    y0[:2 * n_q] = mech
    for i, m in enumerate(mots):
        if m.n_states:
            k = int(run.kinds[2 * ne + i])  # where the motor's electrical states start
            y0[k:k + m.n_states] = np.asarray(m.initial_states(float(mech[n_q + nb3 + i])))
    for i, m in enumerate(mots):  # the stall rule of the simulator for real motors
        if int(m.kind) in (1, 2):
            ws = float(m.synchronous_speed)
            run.limits[2 + 2 * i] = STALL_PERIODS * 2.0 * math.pi / ws
            run.limits[3 + 2 * i] = STALL_BELOW * ws
    m_out = int(math.floor(t_end / sample_dt + 1e-9)) + 1
    t_out = np.arange(m_out) * sample_dt
    if t_end - t_out[-1] > 1e-9 * sample_dt:
        t_out = np.append(t_out, t_end)
    out = np.full((t_out.size, n + ne), np.nan)
    status, t_fail, k_out, stats, message = run.integrate(
        y0, t_end, kicks, t_out, out, rtol, atol, max_step, progress)
    options = {"rtol": rtol, "atol": atol, "exact_rotation": bool(exact_rotation),
               "sample_dt": sample_dt, "t_end": t_end,
               "max_step": None if math.isinf(max_step) else max_step,
               "motor_inertia": [float(getattr(m, "inertia", 0.0)) for m in mots],
               "structure": st.key}
    return MachineSimulation(machine=machine, motors=mots, t=t_out[:k_out],
                             states=out[:k_out], n_states=tuple(n_states), stats=stats,
                             status=status, message=message, t_fail=t_fail,
                             kicks=tuple(kicks), options=options, run=run)
