"""Locking range of a motor parameter of any described machine, by simulations.

:func:`machine_lock_range` is :func:`vibrosync.analysis.locking.simulated_lock_range` for
a machine of :mod:`vibrosync.machines`: the same bracket search on the two edges of the
locked interval (:func:`vibrosync.analysis.locking.bracket_lock_range`: expand from the
file's own value, bisect each edge) and the same Adler-law fit of the locked points
(Adler, Proc. IRE 34, 1946; Blekhman, *Synchronization in Science and Technology*, 1988,
ch. 3), each probe a run of :func:`vibrosync.machines.simulate_machine` with one motor
field replaced (a supply frequency as a constant-V/f inverter changes it,
:func:`vibrosync.machine.motors.replace_motor_field`).

The lock is judged on the last ``window`` seconds of each probe:

* a machine laid out as the paper's (:func:`vibrosync.machines.paper_params`): on theta =
  n phi1 - phi2 with :meth:`vibrosync.simulation.SimulationResult.lock`, exactly as the
  paper machine's search does, so that a file of the paper's machine gives that search's
  range (the runs differ in round-off only);
* any other machine: on theta = phi_partner - phi_detuned, the phase of another exciter
  of the detuned one's harmonic (the first of its group, or the second when the detuned
  one is the first) less the detuned exciter's; for an exciter alone at its harmonic, on
  theta = (n/g) phi_partner - (n_partner/g) phi_detuned (g = gcd(n, n_partner)) against
  the first exciter of the lowest harmonic (of the next harmonic when the detuned one is
  that exciter): for one exciter at 1x and one at 2x, theta = 2 phi_slow - phi_fast with
  the fast one detuned, the theta of :func:`vibrosync.machines.machine_averaging`.  Both
  from the period means of
  :meth:`vibrosync.machines.MachineSimulation.phase_locks`; locked while its drift stays
  below :data:`vibrosync.simulation.DRIFT_TOL` (bounded phase: near an edge the
  relaxation takes longer than a probe run), theta its mean in [0, 2 pi).  The sign is
  the paper's (theta = n phi1 - phi2 with motor 2 detuned): a faster detuned motor
  lowers theta, as the Adler law of the fit has it.

``parameter``: ``fI`` (exciter I's supply frequency, Hz; I from 1 in the file's order),
``motorI.FIELD`` or ``EXCITER.FIELD`` (an exciter's name) for any field of its motor.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields
from typing import Any

from vibrosync._numeric import TWO_PI
from vibrosync.analysis.locking import LockProbe, LockRange, bracket_lock_range, bracket_steps
from vibrosync.errors import ParameterError

__all__ = ["machine_lock_range", "machine_parameter", "machine_parameter_unit"]


def machine_parameter(machine: Any, parameter: str) -> tuple[int, str]:
    """(exciter index, motor field) named by ``parameter`` (module docstring)."""
    ne = len(machine.exciters)
    names = [e.name for e in machine.exciters]
    if parameter.startswith("f") and parameter[1:].isdigit():
        head, attr = f"motor{parameter[1:]}", "f_supply"
    else:
        head, _, attr = parameter.partition(".")
    if head.startswith("motor") and head[5:].isdigit() and 1 <= int(head[5:]) <= ne:
        i = int(head[5:]) - 1
    elif head in names:
        i = names.index(head)
    else:
        i = -1
    if i < 0 or not attr:
        raise ParameterError(
            f"parameter = {parameter!r}: expected fI, motorI.FIELD (I = 1 .. {ne}) or "
            f"EXCITER.FIELD with an exciter of {', '.join(names)} (e.g. f{ne}, "
            f"{names[-1]}.f_supply)", field_name="parameter")
    return i, attr


def machine_parameter_unit(machine: Any, parameter: str) -> str:
    """The unit of ``parameter`` (fI, motorI.FIELD, EXCITER.FIELD) of the machine's own
    motors, from the motor field's metadata ("" when it declares none)."""
    from vibrosync.machines.motors import sized_motors

    i, attr = machine_parameter(machine, parameter)
    motor = sized_motors(machine)[i]
    return next((str(f.metadata.get("unit", "")) for f in fields(motor) if f.name == attr), "")


def machine_lock_range(
    machine: Any,
    parameter: str = "f2",
    *,
    t_end: float = 30.0,
    window: float = 10.0,
    step: float | None = None,
    tolerance: float | None = None,
    n_interior: int = 5,
    on_probe: Callable[[LockProbe], None] | None = None,
    **simulate_options: Any,
) -> LockRange:
    """Locking range of ``parameter`` of ``machine`` (module docstring; its unit:
    :func:`machine_parameter_unit`).

    Each probe runs ``t_end`` seconds and is judged on the last ``window``.  The motors
    are the machine's own (:func:`vibrosync.machines.motors.sized_motors`); ``step``
    defaults to 2e-4 of the start value and ``tolerance`` to step/32, ``n_interior`` and
    ``on_probe`` are those of :func:`~vibrosync.analysis.locking.bracket_lock_range`, as
    for the paper machine; further keywords go to :func:`simulate_machine` (rtol, ...).
    """
    from vibrosync.machine.motors import replace_motor_field
    from vibrosync.machines import paper_params
    from vibrosync.machines.motors import sized_motors
    from vibrosync.machines.simulate import simulate_machine
    from vibrosync.simulation import DRIFT_TOL

    if not 0 < window < t_end:
        raise ParameterError(f"window = {window!r} s must be in (0, t_end = {t_end!r} s)",
                             field_name="window")
    i, attr = machine_parameter(machine, parameter)
    motors = list(sized_motors(machine))
    label = machine.exciters[i].name
    if not hasattr(motors[i], attr):
        raise ParameterError(f"parameter = {parameter!r}: the motor of {label} "
                             f"({type(motors[i]).__name__}) has no {attr!r}",
                             field_name="parameter")
    try:
        layout: tuple[Any, Any] | None = paper_params(machine)
    except ParameterError:
        layout = None
    ex = machine.exciters
    if layout is None and len(ex) < 2:
        raise ParameterError(f"parameter = {parameter!r}: {label} has no other exciter to "
                             "lock to (it is the machine's only one)", field_name="parameter")
    start = float(getattr(motors[i], attr))
    step, tolerance = bracket_steps(parameter, start, step, tolerance)

    def probe(value: float) -> LockProbe:
        trial = list(motors)
        trial[i] = replace_motor_field(motors[i], attr, value, label=label)
        run = simulate_machine(machine, motors=tuple(trial), t_end=t_end,
                               **simulate_options)
        if run.status != "ok":
            return LockProbe(value, False, error=f"{run.status}: {run.message}")
        if layout is not None:
            res = run.to_simulation_result(*layout)
            lk = res.lock(t_end - window, t_end, drift_tol=DRIFT_TOL)
            return LockProbe(value, bool(lk.locked), lk.theta, float(lk.drift))
        # the first phase lock of the run that holds the detuned exciter (the order of
        # MachineSimulation.phase_locks: its harmonic group first, then across harmonics)
        pl = next(p for p in run.phase_locks(t_end - window, t_end)
                  if ex[i].name in (p.exciter, p.reference))
        # pl: weights[0] phi_exciter + weights[1] phi_reference; theta falls as the
        # detuned exciter speeds up
        w = pl.weights[0] if pl.exciter == ex[i].name else pl.weights[1]
        sign = -1.0 if w > 0 else 1.0
        locked = abs(pl.drift) < DRIFT_TOL
        theta = float((sign * pl.mean) % TWO_PI) if locked else None
        return LockProbe(value, locked, theta, sign * float(pl.drift))

    return bracket_lock_range(probe, start, step, tolerance=tolerance, n_interior=n_interior,
                              on_probe=on_probe)
