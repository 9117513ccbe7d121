"""Time simulation of the machine with its motors (Hou et al., Machines 2025, 13, 534, Sec. 7).

:func:`simulate` integrates the equations of motion of :mod:`vibrosync.dynamics` (derived
from Eq. 5-6, exact rotation R(psi2) by default, shaft mount ``"paper"`` by default) with
the motor models of :mod:`vibrosync.motors`, applies events such as the paper's
perturbation (:func:`paper_kick`: pi/2 added to EB2's phase at t = 20 s), samples the
state on a uniform grid, and returns a :class:`SimulationResult`: an xarray Dataset plus
solver statistics, a status, and the steady-state analysis (mean speeds, lock detection,
stable phase difference theta = n phi1 - phi2, amplitudes).

Backends
--------
``"compiled"`` (default): DOP853 written in Numba with the right-hand side inlined, a PI
step-size controller and 7th-order dense output for the samples
(:mod:`vibrosync.integrate.dop853`);
compiled once and cached on disk.  ``"scipy"``: ``scipy.integrate.solve_ivp(method=
"DOP853")`` with the SymPy-derived equations evaluated by NumPy and ``np.linalg.solve``
(slow; an independent cross-check of the hand-written right-hand side and the integrator).

Motors
------
``motors=None`` (or ``"kloss"``, ``"dq"``, ``"ideal"``) uses the Table 2 motors with their
rated torque sized to the load at the operating speeds (wm, n wm):
:func:`load_torques` = shaft friction f_i w_i + the vibration load, computed in closed form
from the exact damped linear response (:func:`vibrosync.response.frf`): the power the
dampers dissipate at the rotor's own frequency divided by its speed.  The motors then
carry the load at their rated speeds 470 and 1410 r/min (49.22, 147.65 rad/s), so EB1 is
not captured below the psi resonance near fig8's operating point (MODEL.md).  ``wm`` is
the operating speed: other values scale both Table 2 supplies at constant V/f
(:func:`default_motors`).  Each motor's own rotor inertia (catalogue value by default,
:func:`vibrosync.motors.catalogue_rotor_inertia`) is added to its EB's jo_i
(:func:`with_motor_inertia`); :func:`motor_stability` says whether a motor would hunt at
its operating point.  A rotor with
an :class:`~vibrosync.motors.IdealDrive` turns at its prescribed constant speed; the
dataset's Te then is the torque the drive must supply.  :class:`FreeRotor` applies no
torque at all.

Failures
--------
A run never passes NaNs on silently: non-finite states, a diverging run (a body moving
more than :data:`MAX_DISPLACEMENT` or swinging more than :data:`MAX_SWING`, or the step
size collapsing), a stalled motor and an exhausted step budget end the run with ``status``
("nonfinite", "diverged", "stalled"; "diverged" also for a collapsed step or exhausted
step budget, see ``message``) and ``t_fail``; the data are kept up to the last good sample.
A stall is sustained, not momentary: a motor-driven rotor is stalled when its mean speed
over a window of :data:`STALL_PERIODS` periods of its synchronous speed (the phase advance
over the window divided by its length; windows restart at every kick) is below
:data:`STALL_BELOW` of the synchronous speed.  ``t_fail`` of a stall is the start of that
window (the time the stall began).  Both backends apply this rule, the compiled one on its
accepted steps, the SciPy one on the output samples.  Transient dips and hunting are not
failures: :meth:`SimulationResult.summary` reports them (minimum speed and peak-to-peak
speed swing per window).  :meth:`SimulationResult.check`
raises :class:`SimulationError` for such a result.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from vibrosync import motors as _motors
from vibrosync.dynamics import (
    COORDINATES,
    IDX_DPHI,
    KIND_FREE,
    N_MECH,
    STATE_NAMES,
    Mount,
    check_mechanics,
    numpy_model,
    pack_params,
)
from vibrosync.integrate.status import Status
from vibrosync.params import ParameterError, Params

__all__ = [
    "Kick",
    "paper_kick",
    "FreeRotor",
    "SolverStats",
    "LockResult",
    "SimulatedAmplitudes",
    "SimulationResult",
    "SimulationError",
    "simulate",
    "default_motors",
    "ripple_torques",
    "RIPPLE_COVER",
    "supply_scale",
    "TABLE2_OPERATING_SPEED",
    "motor_inertias",
    "with_motor_inertia",
    "MotorStability",
    "motor_stability",
    "resolve_motors",
    "load_torques",
    "linear_steady_state",
    "operating_speeds",
    "DRIFT_TOL",
    "LOCK_DRIFT_TOL",
    "RETURN_TOL",
    "STALL_PERIODS",
    "STALL_BELOW",
    "HUNTING_SWING",
    "SWING_TOL",
    "SUMMARY_WINDOW",
    "MAX_DISPLACEMENT",
    "MAX_SWING",
]

#: Lock criterion: |drift| of theta (slope of a linear fit of the period-averaged theta
#: over the window) below this, rad/s: over a 5 s window theta moves less than 2.5 mrad.
#: Locked runs of the paper machines drift by 1e-6 .. 1e-5 rad/s; a phase still relaxing
#: after a kick or creeping through a bottleneck near the edge of the locking range drifts
#: by 1e-4 .. 1e-2 rad/s for tens of seconds (fig9, d-q motors, jo = 0.02: 2e-3 .. 8e-3 rad/s
#: over 150 s), which a looser bound would call locked.
LOCK_DRIFT_TOL = 5e-4
#: Phase-slip bound: a |drift| at or above this (rad/s; one slip per 630 s) is "drifting";
#: between LOCK_DRIFT_TOL and this the phase is bounded but still moving: "settling".
DRIFT_TOL = 0.01
#: A lock after a kick counts as the same lock when its theta is within this of the lock
#: before the kick, rad; otherwise the summary says the phase "moved".
RETURN_TOL = 0.05
#: Lock criterion: largest deviation of the period-averaged theta from its linear fit over
#: the window, rad.  The within-period ripple of a locked theta (over 1 rad with light
#: rotors and d-q motors) is averaged out first; a phase slip inside the window deviates by
#: about pi/2 or more.
SWING_TOL = 0.5
#: Length of the analysis windows of :meth:`SimulationResult.summary`, s.
SUMMARY_WINDOW = 5.0
#: A body displacement beyond this ends the run as "diverged", m.
MAX_DISPLACEMENT = 1.0
#: A body swing angle beyond this ends the run as "diverged", rad.
MAX_SWING = 1.0
#: Stall detection (module docstring): a motor-driven rotor is stalled when its mean speed
#: over a window of STALL_PERIODS periods of its motor's synchronous speed (2 pi / ws each:
#: 0.63 s for EB1, 0.21 s for EB2 of Table 2) is below STALL_BELOW times that speed.  The
#: mean over a window is the phase advance divided by the window length, so a speed that
#: dips below zero for a moment (start-up, a kick, a hunting motor) is not a stall; a rotor
#: that rocks about a position or turns backwards is.
STALL_PERIODS = 5.0
STALL_BELOW = 0.02
#: Hunting indicator of :meth:`SimulationResult.summary`: the peak-to-peak swing of a
#: rotor speed over a window above this fraction of its mean speed.  The within-period
#: ripple of the sized Table 2 rotors (gravity and the vibration load) is a few per cent.
HUNTING_SWING = 0.5
#: Step budget of one run of the compiled backend.
MAX_STEPS = 50_000_000



class SimulationError(RuntimeError):
    """A simulation did not finish: status, message and the time of failure."""


# ======================================================================================
# Events and rotor models
# ======================================================================================
@dataclass(frozen=True)
class Kick:
    """Instantaneous phase perturbation: add ``dphi`` (rad) to EB ``rotor``'s phase at ``t`` (s).

    The paper's perturbation (Section 7.1, 7.2) is ``Kick(t=20.0, rotor=2, dphi=pi/2)``.
    ``conserve="velocities"`` (default, the literal operation on the state of Eq. 7):
    all generalized velocities are kept.  Because the EB's absolute velocity turns with
    its phase, this injects linear momentum mo r phi' |2 sin(dphi/2)| into the bodies
    (about 31 N*s for pi/2 at 147 rad/s) and excites their free vibration.
    ``conserve="momenta"``: the generalized momenta M(q) qdot of all coordinates that are
    not speed-constrained are kept instead (an impulsive repositioning of the block that
    leaves the machine's momentum unchanged).  The integration restarts from the kicked
    state.
    """

    t: float = 20.0
    rotor: int = 2
    dphi: float = math.pi / 2
    conserve: str = "velocities"

    def __post_init__(self) -> None:
        if not (isinstance(self.t, (int, float)) and math.isfinite(self.t) and self.t > 0):
            raise ParameterError(f"Kick.t = {self.t!r}: must be finite and > 0 (unit: s)")
        if self.rotor not in (1, 2):
            raise ParameterError(f"Kick.rotor = {self.rotor!r}: must be 1 or 2 (unit: -)")
        if not (isinstance(self.dphi, (int, float)) and math.isfinite(self.dphi)):
            raise ParameterError(f"Kick.dphi = {self.dphi!r}: must be finite (unit: rad)")
        if self.conserve not in ("velocities", "momenta"):
            raise ParameterError(
                f"Kick.conserve = {self.conserve!r}: expected 'velocities' or 'momenta'"
            )


def _apply_kick(kick: Kick, y: np.ndarray, params: Params, pair: tuple[Any, Any],
                exact_rotation: bool, mount: str) -> np.ndarray:
    """The state just after ``kick`` (see :class:`Kick`)."""
    y = y.copy()
    q_old = y[:8].copy()
    y[6 + kick.rotor - 1] += kick.dphi
    if kick.conserve == "momenta":
        nm = numpy_model(params, exact_rotation=exact_rotation, mount=mount)  # type: ignore[arg-type]
        p = nm.mass_matrix(q_old) @ y[8:16]
        M = nm.mass_matrix(y[:8])
        free = [j for j in range(8) if not (j >= 6 and int(pair[j - 6].kind) == 0)]
        fixed = [j for j in range(8) if j not in free]
        rhs = p[free] - M[np.ix_(free, fixed)] @ y[8:16][fixed]
        y[8:16][free] = np.linalg.solve(M[np.ix_(free, free)], rhs)
    return y


def paper_kick() -> Kick:
    """The perturbation of Section 7: pi/2 added to EB2's phase at t = 20 s."""
    return Kick(t=20.0, rotor=2, dphi=math.pi / 2)


@dataclass(frozen=True)
class FreeRotor:
    """A rotor driven by no torque (motor switched off); for checks such as energy balance."""

    kind: int = field(default=KIND_FREE, init=False, repr=False)
    n_states: int = field(default=0, init=False, repr=False)

    @property
    def synchronous_speed(self) -> float:
        """None: a free rotor has no synchronous speed (nan)."""
        return math.nan

    def pack(self) -> np.ndarray:
        return np.zeros(1, dtype=np.float64)

    def initial_states(self, omega0: float | None = None) -> np.ndarray:
        return np.zeros(0, dtype=np.float64)

    def torque(self, omega: Any, states: Any = None) -> Any:
        return 0.0


def _rotor_load(params: Params, i: int, w: float) -> float:
    """Mean load torque (N*m) on rotor i (0, 1) turning at constant speed w (rad/s)."""
    from vibrosync.modal import chain
    from vibrosync.response import frf

    mo = (params.mo1, params.mo2)[i]
    fric = (params.f1, params.f2)[i]
    total = 0.0
    for direction, arm in (("x", 1.0), ("y", 1.0), ("psi", float(params.l))):
        ch = chain(params, direction)
        h = frf(params, direction, w)
        F = float(mo * params.r * arm * w * w)
        H1 = complex(np.asarray(h.H1))
        H2 = complex(np.asarray(h.H2))
        power = 0.5 * w * w * F * F * (float(ch.c1) * abs(H1 - H2) ** 2
                                       + float(ch.c2) * abs(H2) ** 2)
        total += power / w
    return float(fric) * w + total


def load_torques(params: Params, speeds: tuple[float, float] | None = None) -> np.ndarray:
    """Mean load torque (N*m) on each rotor at constant speeds (default wm, n wm).

    Friction f_i w_i (Eq. 5, D_M) plus the vibration load: the power dissipated by the
    dampers of the linear response to rotor i's own excitation (force amplitude
    mo_i r w_i^2 in x and y, moment mo_i r l w_i^2 in psi, Eq. 7), divided by w_i:
    P = 1/2 w^2 F^2 [c1 |H1 - H2|^2 + c2 |H2|^2] per direction with the exact damped
    receptances of :func:`vibrosync.response.frf`.  Cross terms between the two
    frequencies average to zero; the theta-dependent coupling (third order, MODEL.md) is
    neglected.  Closed form, first order in the small parameter: an estimate used to size
    the motors and to start them at their operating speeds.
    """
    if speeds is None:
        speeds = (float(params.wm), float(params.n * params.wm))
    return np.array([_rotor_load(params, i, float(speeds[i])) for i in range(2)])


#: Sizing rule against the torque ripple (:func:`default_motors`): the breakdown torque
#: covers at least this fraction of :func:`ripple_torques`; the rest the rotor's inertia
#: absorbs as a speed swing.  Measured (Kloss, fig8): at wm = 45 rad/s the load-sized
#: motor 1 (breakdown torque 0.28 of the 21 N*m ripple) falls off its curve to 33.5 rad/s,
#: with 0.41 it holds 44.8 rad/s; at wm = 49.23 the load-sized motor (0.65) holds.
RIPPLE_COVER = 0.5


def ripple_torques(params: Params, speeds: tuple[float, float] | None = None) -> np.ndarray:
    """Amplitude estimate (N*m) of the oscillating torque on each rotor from the other one.

    The other EB (speed w_j) shakes the IB at w_j (exact damped linear response,
    :func:`vibrosync.response.frf`: amplitudes X2, Y2, Psi2 to the forces mo_j r w_j^2 and
    the moment mo_j r l w_j^2 of Eq. 7); the shaft of rotor i then feels the inertia
    torques of its block, mo_i r w_j^2 (X2 + Y2) + (Jo_i + mo_i r l) w_j^2 Psi2 (the body-
    acceleration terms of the phi_i equation of Eq. 7, amplitudes added: an upper bound),
    at the frequencies w_j +- w_i, which average to zero over time.  Same-speed rotors
    (n = 1) give 0: their mutual torque is the synchronizing torque, not a ripple.
    """
    from vibrosync.response import frf

    if speeds is None:
        speeds = (float(params.wm), float(params.n * params.wm))
    out = np.zeros(2)
    if math.isclose(speeds[0], speeds[1], rel_tol=1e-9):
        return out
    for i in range(2):
        j = 1 - i
        w = float(speeds[j])
        force = float((params.mo1, params.mo2)[j] * params.r) * w * w
        amp = {d: abs(complex(np.asarray(frf(params, d, w).H2))) * force
               for d in ("x", "y", "psi")}
        amp["psi"] *= float(params.l)
        a_i = float((params.mo1, params.mo2)[i] * params.r)
        jo_i = float((params.Jo1, params.Jo2)[i])
        out[i] = w * w * (a_i * (amp["x"] + amp["y"])
                          + (jo_i + a_i * float(params.l)) * amp["psi"])
    return out


def linear_steady_state(
    params: Params, speeds: tuple[float, float], phases: tuple[float, float] = (0.0, 0.0),
    *, mount: Mount = "paper",
) -> np.ndarray:
    """Mechanical state [q, qdot] (16) at t = 0 of the linear steady state (Eq. 10-11).

    Rotors at constant speeds w_i and phases phases_i; bodies on the exact damped linear
    response (:func:`vibrosync.response.frf`) to the first-order EB forces of the derived
    equations: x2: mo r w^2 sin(phi), y2: mo r w^2 cos(phi), psi2: mo r w^2 (s_x cos phi -
    s_y sin phi) (= mo r l w^2 cos(phi - beta) for the paper mount).  Used by
    ``initial_state="steady"`` and to check the simulator against the closed form.
    """
    from vibrosync.dynamics import shaft_positions
    from vibrosync.response import frf

    s = shaft_positions(params, mount)
    y = np.zeros(N_MECH)
    for i in range(2):
        w = float(speeds[i])
        a = float((params.mo1, params.mo2)[i] * params.r)
        e = complex(math.cos(phases[i]), math.sin(phases[i]))
        forces = {
            "x": a * w * w * (-1j) * e,
            "y": a * w * w * e,
            "psi": a * w * w * complex(s[i][0], s[i][1]) * e,
        }
        for direction, (j1, j2) in (("x", (0, 3)), ("y", (1, 4)), ("psi", (2, 5))):
            h = frf(params, direction, w)
            for j, H in ((j1, complex(np.asarray(h.H1))), (j2, complex(np.asarray(h.H2)))):
                z = H * forces[direction]
                y[j] += z.real
                y[8 + j] += (1j * w * z).real
        y[6 + i] = phases[i]
        y[14 + i] = w
    return y


#: The operating speed that Table 2's supply frequencies produce, rad/s (Section 6.1 and
#: Fig. 8f: 49.23 rad/s): the reference of the supply scaling of :func:`default_motors`.
TABLE2_OPERATING_SPEED = 49.23


def supply_scale(params: Params) -> float:
    """wm / TABLE2_OPERATING_SPEED: the factor :func:`default_motors` applies to the Table 2
    supply frequencies (1 for the presets)."""
    return float(params.wm) / TABLE2_OPERATING_SPEED


def default_motors(
    params: Params, kind: str = "kloss", *, breakdown_ratio: float | None = None,
    speed_ratio: int | None = None,
) -> tuple[Any, Any]:
    """Table 2 motors of ``kind`` ("kloss", "dq", "ideal") sized to :func:`load_torques`.

    The rated torque equals the load at (wm, n wm), so each motor carries it at its rated
    speed (:func:`vibrosync.motors.size_rated_torque` with the rated slip), unless the
    breakdown torque would then cover less than :data:`RIPPLE_COVER` of the torque ripple
    the other exciter imposes (:func:`ripple_torques`); the rated torque is raised to that
    bound (this happens off the paper's operating point, e.g. fig8 at wm = 45 rad/s).  "ideal" gives
    ideal drives at the Table 2 rated speeds.  ``speed_ratio`` is passed to
    :func:`vibrosync.motors.table2_motors`; None (default) gives Table 2's motor 2 (47.5006
    Hz, 1410 r/min) when params.n == 3 and motor 1's design at n times its supply
    frequency (n x 15.8323 Hz, n x 470 r/min) for any other n.

    ``wm`` is the operating speed: the supply frequencies are Table 2's scaled by
    :func:`supply_scale` = wm / 49.23 rad/s at constant V/f
    (:func:`vibrosync.motors.with_supply_frequency`: the torque-speed curves shift with
    the synchronous speeds, rated slip speeds kept), so that the rotors run near wm and
    n wm; the presets (wm = 49.23) keep Table 2's supplies exactly.  Ideal drives are
    scaled likewise.  The motor rotor inertias are the catalogue values for the sized
    rated torques (:func:`vibrosync.motors.catalogue_rotor_inertia`).
    """
    if kind not in ("kloss", "dq", "ideal"):
        raise ParameterError(f"motor kind = {kind!r}: expected 'kloss', 'dq' or 'ideal'")
    if speed_ratio is None and int(np.asarray(params.n)) != 3:
        speed_ratio = int(np.asarray(params.n))
    scale = supply_scale(params)
    if kind == "ideal":
        pair = _motors.table2_motors(params, kind="ideal", speed_ratio=speed_ratio)
        return tuple(_motors.IdealDrive(m.speed * scale) for m in pair)  # type: ignore[return-value]
    ratio = _motors.DEFAULT_BREAKDOWN_RATIO if breakdown_ratio is None else breakdown_ratio
    base = _motors.table2_motors(params, kind="kloss", breakdown_ratio=ratio,
                                 speed_ratio=speed_ratio)
    load = load_torques(params)
    ripple = ripple_torques(params)
    rated = tuple(
        max(float(_motors.size_rated_torque(load[i], rated_slip=base[i].rated_slip,
                                            breakdown_ratio=ratio)),
            RIPPLE_COVER * float(ripple[i]) / ratio)
        for i in range(2)
    )
    pair = _motors.table2_motors(params, kind=kind, rated_torque=rated, breakdown_ratio=ratio,
                                 speed_ratio=speed_ratio)
    if scale != 1.0:
        pair = tuple(_motors.with_supply_frequency(m, m.f_supply * scale) for m in pair)
    if kind == "kloss":  # make the catalogue inertia explicit (it is part of the motor data)
        pair = tuple(dataclasses.replace(m, rotor_inertia=m.inertia) for m in pair)
    return pair  # type: ignore[return-value]


def motor_inertias(motors: Sequence[Any]) -> tuple[float, float]:
    """The motors' own rotor inertias (kg*m^2; 0 for ideal drives and free rotors)."""
    return tuple(float(getattr(m, "inertia", 0.0)) for m in motors)  # type: ignore[return-value]


def with_motor_inertia(params: Params, motors: Sequence[Any]) -> Params:
    """``params`` with each motor's rotor inertia added to its EB's jo_i.

    The motor rotor sits on the EB's shaft and turns with it, relative to the IB, as the EB
    does: its kinetic energy is that of an extra moment of inertia about the EB's centroid
    axis, so it enters the equations exactly as jo_i (Eq. 5).  This is what the simulator
    integrates.
    """
    j1, j2 = motor_inertias(motors)
    if j1 == 0.0 and j2 == 0.0:
        return params
    return params.replace(jo1=params.jo1 + j1, jo2=params.jo2 + j2)


@dataclass(frozen=True)
class MotorStability:
    """Small-signal stability of one motor driving its rotor at the operating point.

    The rotor is a rigid inertia J = Jo_i + motor rotor inertia under the load torque
    T_load(omega) of :func:`load_torques` (slope by central difference).  Kloss motor:
    one eigenvalue (dT/d omega - dT_load/d omega) / J.  d-q motor: the five eigenvalues
    of :meth:`vibrosync.motors.DQMotor.electromechanical_eigenvalues`.  ``hunting``: an
    eigenvalue with a positive real part (a self-excited speed oscillation of the motor,
    or, for a Kloss motor, the Sommerfeld capture of a load falling faster with speed than
    the motor's torque).  The body dynamics are left out: a check of the motor sizing.
    """

    rotor: int  #: 1 or 2
    omega: float  #: operating speed, rad/s
    inertia: float  #: J, kg*m^2
    eigenvalues: tuple[complex, ...]  #: 1/s
    max_real: float  #: largest real part, 1/s
    hunting: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            "rotor": self.rotor, "omega": self.omega, "inertia": self.inertia,
            "max_real": self.max_real, "hunting": self.hunting,
            "eigenvalues": [[e.real, e.imag] for e in self.eigenvalues],
        }


def motor_stability(params: Params, motors: Sequence[Any]) -> tuple[MotorStability, ...]:
    """:class:`MotorStability` of every Kloss or d-q motor of the pair (others skipped).

    A motor without a stable operating point under the load (breakdown torque below it)
    gets omega = nan, no eigenvalues, max_real = inf and hunting = True: it cannot run.
    """
    inertia = (float(params.Jo1), float(params.Jo2))
    out = []
    for i, m in enumerate(motors):
        if int(m.kind) not in (1, 2):
            continue
        J = inertia[i] + float(m.inertia)
        try:
            w = float(_motors.operating_point(m, lambda v, i=i: _rotor_load(params, i, v)).omega)
        except _motors.MotorParameterError:
            out.append(MotorStability(i + 1, math.nan, J, (), math.inf, True))
            continue
        h = 1e-4 * w
        slope = (_rotor_load(params, i, w + h) - _rotor_load(params, i, w - h)) / (2 * h)
        if int(m.kind) == 1:
            ev = np.array([(float(m.torque_slope(w)) - slope) / J], dtype=complex)
        else:
            ev = m.electromechanical_eigenvalues(w, J, load_slope=slope)
        mr = float(np.max(ev.real))
        out.append(MotorStability(i + 1, w, J, tuple(complex(e) for e in ev), mr, mr > 0.0))
    return tuple(out)


def resolve_motors(params: Params, motors: Any) -> tuple[Any, Any]:
    """The motor pair ``simulate(params, motors=...)`` would use (validated).

    None or a name ("kloss", "dq", "ideal") gives :func:`default_motors`; a pair is checked.
    """
    if motors is None:
        return default_motors(params, "kloss")
    if isinstance(motors, str):
        return default_motors(params, motors)
    try:
        pair = tuple(motors)
    except TypeError:
        raise ParameterError(
            f"motors = {motors!r}: expected None, 'kloss', 'dq', 'ideal' or a pair of motors"
        ) from None
    if len(pair) != 2:
        raise ParameterError(f"motors: expected a pair (motor1, motor2), got {len(pair)} items")
    for m in pair:
        if not all(hasattr(m, a) for a in ("kind", "n_states", "pack", "initial_states")):
            raise ParameterError(f"motors: {m!r} is not a motor model")
        if int(m.kind) not in (KIND_FREE, 0, 1, 2):
            raise ParameterError(f"motors: {m!r} has unknown kind {m.kind!r}")
    return pair  # type: ignore[return-value]


# ======================================================================================
# Results
# ======================================================================================
@dataclass(frozen=True)
class SolverStats:
    """Integrator statistics of one run.

    n_steps, n_rejected: accepted and rejected steps; n_rhs: right-hand-side evaluations
    of the integrator (stages, dense output, initial step); n_rhs_output: extra
    evaluations for the torques at the samples; wall_s: wall-clock time of the
    integration (s, compile time excluded when cached); backend; n_segments.
    """

    n_steps: int
    n_rejected: int
    n_rhs: int
    n_rhs_output: int
    wall_s: float
    backend: str
    n_segments: int


@dataclass(frozen=True)
class LockResult:
    """Lock test of theta = n phi1 - phi2 over a window [t0, t1] (s).

    Criterion: theta(t) is first averaged over one fundamental period 2 pi / phi1'
    (a moving mean; the within-period ripple of a locked state, which can exceed a radian
    with light rotors and d-q motors, is not a drift); then theta = c + drift t is fitted
    by least squares, and ``swing`` = max |theta - fit|.  ``state``:

    * "locked": |drift| < drift_tol (:data:`LOCK_DRIFT_TOL`) and swing < swing_tol;
    * "settling": swing < swing_tol and drift_tol <= |drift| < slip_tol
      (:data:`DRIFT_TOL`): the phase is bounded over the window but still moves;
    * "drifting": |drift| >= slip_tol or swing >= swing_tol (phase slips).

    ``locked`` is state == "locked".  theta (rad, in [0, 2 pi)) is the circular mean of
    the period-averaged theta when locked, else None; ``theta_mean`` is that mean in every
    state.  For a settling phase, the drifts of the two halves of the window give the
    relaxation time of an exponential approach, tau = dt / ln(d1/d2) (when the motion
    slows down), and ``t_needed`` = t2 + tau ln(|d2| / drift_tol) (t2 the centre of the
    second half), the run length after which the drift would fall below drift_tol; both
    None when the motion does not slow down within the window, or when its second half
    already drifts less than drift_tol (a turning point cannot be told from the end of an
    approach).  A drift slower than drift_tol cannot be told from a lock in a finite
    window.
    """

    locked: bool
    theta: float | None
    drift: float
    swing: float
    t0: float
    t1: float
    criterion: str
    state: str = "locked"
    theta_mean: float | None = None
    relaxation_time: float | None = None
    t_needed: float | None = None


def _period_mean(
    t: np.ndarray, theta: np.ndarray, speed1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Moving mean of theta over one fundamental period 2 pi / mean(speed1) (LockResult).

    Returns the centred times and means of the windows that fit inside the data; the
    samples unchanged when the data hold fewer than two periods.
    """
    w1 = float(np.mean(speed1)) if speed1.size else math.nan
    if t.size < 3 or not math.isfinite(w1) or w1 <= 0:
        return t, theta
    k = int(round(2 * math.pi / w1 / float(t[1] - t[0])))
    if k < 2 or 2 * k > t.size:
        return t, theta
    c = np.cumsum(np.concatenate(([0.0], theta)))
    mean = (c[k:] - c[:-k]) / k  # mean of theta[j : j + k]
    tc = np.cumsum(np.concatenate(([0.0], t)))
    return (tc[k:] - tc[:-k]) / k, mean


def _relaxation(d1: float, d2: float, dt: float, t2: float,
                drift_tol: float) -> tuple[float | None, float | None]:
    """(tau, t_needed) of an exponential approach whose drift falls from d1 to d2 over dt.

    d1, d2 are the drifts of two fits centred dt apart, the second at t2.  tau = dt /
    ln(d1/d2); t_needed = t2 + tau ln(|d2| / drift_tol), the time the drift reaches
    drift_tol, when the phase keeps its direction, slows down and still drifts faster
    than drift_tol; else (None, None).
    """
    if d1 * d2 > 0 and drift_tol <= abs(d2) < abs(d1):
        tau = dt / math.log(d1 / d2)
        return tau, t2 + tau * math.log(abs(d2) / drift_tol)
    return None, None


def _linear_fit(t: np.ndarray, th: np.ndarray) -> tuple[float, float]:
    """(slope, max |residual|) of the least-squares line through (t, th)."""
    tc = t - t.mean()
    den = float(np.dot(tc, tc))
    drift = float(np.dot(tc, th - th.mean()) / den) if den > 0 else 0.0
    swing = float(np.max(np.abs(th - th.mean() - drift * tc))) if th.size else 0.0
    return drift, swing


@dataclass(frozen=True)
class SimulatedAmplitudes:
    """Largest |coordinate| over a window (Section 4.2 definition): m for x, y; rad for psi."""

    X1: float
    Y1: float
    Psi1: float
    X2: float
    Y2: float
    Psi2: float
    t0: float
    t1: float


#: Per-window keys of :meth:`SimulationResult.summary` (each with _before and _after).
_SUMMARY_WINDOW_KEYS = ("speeds", "locked", "state", "theta", "drift", "relaxation_time",
                        "t_needed", "speed_min", "speed_swing", "hunting")


def _wrap_pi(a: float) -> float:
    """Angle wrapped to [-pi, pi), rad."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One simulation run (Section 7): data, statistics, status and analysis.

    Attributes
    ----------
    data : xarray.Dataset
        Coordinate ``t`` (s); variables x1 y1 psi1 x2 y2 psi2 phi1 phi2 (m, rad), their
        rates dx1 ... dphi2 (m/s, rad/s), Te1 Te2 (N*m, motor torque or, for an ideal
        drive, the torque it must supply), theta = n phi1 - phi2 (rad, continuous; kicks
        show as jumps), motor1_states / motor2_states when the motors have states.
    stats : SolverStats
    status : str
        "ok", "nonfinite", "diverged" or "stalled".
    message : str
    t_fail : float or None
        Time (s) of the failure, None when status is "ok".
    params : Params
    motors : tuple
        The two rotor models.
    events : tuple of Kick
    options : dict
        backend, rtol, atol, exact_rotation, mount, sample_dt, t_end.
    """

    data: xr.Dataset
    stats: SolverStats
    status: str
    message: str
    t_fail: float | None
    params: Params
    motors: tuple[Any, ...]
    events: tuple[Kick, ...]
    options: dict[str, Any]

    # ------------------------------------------------------------------ windows
    @property
    def t_end(self) -> float:
        """Last sampled time, s."""
        return float(self.data["t"].values[-1])

    def _window(self, t0: float, t1: float) -> xr.Dataset:
        t = self.data["t"].values
        if not (t1 > t0):
            raise ValueError(f"window [{t0}, {t1}] s: need t1 > t0")
        if t0 < t[0] - 1e-12 or t1 > t[-1] + 1e-9:
            raise ValueError(
                f"window [{t0}, {t1}] s outside the simulated interval [{t[0]}, {t[-1]}] s"
            )
        sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
        if sel.sum() < 3:
            raise ValueError(f"window [{t0}, {t1}] s holds fewer than 3 samples")
        return self.data.isel(t=np.flatnonzero(sel))

    def mean_speeds(self, t0: float, t1: float) -> np.ndarray:
        """Mean rotor speeds [EB1, EB2] over [t0, t1] (rad/s; trapezoidal mean of dphi)."""
        w = self._window(t0, t1)
        t = w["t"].values
        return np.array(
            [float(np.trapezoid(w[v].values, t) / (t[-1] - t[0])) for v in ("dphi1", "dphi2")]
        )

    def lock(
        self, t0: float, t1: float, *, drift_tol: float = LOCK_DRIFT_TOL,
        swing_tol: float = SWING_TOL, slip_tol: float = DRIFT_TOL,
    ) -> LockResult:
        """Lock detection on theta = n phi1 - phi2 over [t0, t1] (criterion: LockResult)."""
        w = self._window(t0, t1)
        t, th = _period_mean(w["t"].values, w["theta"].values, w["dphi1"].values)
        drift, swing = _linear_fit(t, th)
        if swing >= swing_tol or abs(drift) >= max(slip_tol, drift_tol):
            state = "drifting"
        elif abs(drift) < drift_tol:
            state = "locked"
        else:
            state = "settling"
        theta_mean = float(np.arctan2(np.mean(np.sin(th)), np.mean(np.cos(th))) % (2 * np.pi))
        tau = t_needed = None
        if state == "settling" and t.size >= 8:
            half = t.size // 2
            d1, _ = _linear_fit(t[:half], th[:half])
            d2, _ = _linear_fit(t[half:], th[half:])
            t2 = float(np.mean(t[half:]))
            tau, t_needed = _relaxation(d1, d2, t2 - float(np.mean(t[:half])), t2, drift_tol)
        crit = (
            f"linear fit of the period-averaged theta over [{t0:g}, {t1:g}] s: locked if "
            f"|drift| < {drift_tol:g} rad/s and max |theta - fit| < {swing_tol:g} rad; "
            f"drifting if |drift| >= {slip_tol:g} rad/s or the swing is larger; else settling"
        )
        return LockResult(
            state == "locked", theta_mean if state == "locked" else None, drift, swing,
            float(t0), float(t1), crit, state, theta_mean, tau, t_needed,
        )

    def amplitudes(self, t0: float, t1: float) -> SimulatedAmplitudes:
        """Largest |x|, |y|, |psi| of both bodies over [t0, t1] (Section 4.2)."""
        w = self._window(t0, t1)
        vals = [float(np.max(np.abs(w[v].values))) for v in ("x1", "y1", "psi1", "x2", "y2",
                                                             "psi2")]
        return SimulatedAmplitudes(*vals, float(t0), float(t1))

    def trajectory(self, body: int, t0: float, t1: float) -> xr.Dataset:
        """Centroid path (x, y) of body 1 (VB) or 2 (IB) over [t0, t1] (Fig. 8d-e, 9d-e)."""
        if body not in (1, 2):
            raise ValueError(f"body = {body!r}: expected 1 (VB) or 2 (IB)")
        w = self._window(t0, t1)
        return xr.Dataset({"x": w[f"x{body}"], "y": w[f"y{body}"]})

    def windows(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The summary's (before, after) windows relative to the first kick.

        With a kick at t_k: [t_k - 5, t_k] and [t_end - 5, t_end] (clipped to the data);
        without a kick: the first and second halves of the requested run.
        """
        t_req = float(self.options.get("t_end", self.t_end))
        kicks = sorted(k.t for k in self.events)
        if kicks:
            tk = kicks[0]
            before = (max(0.0, tk - SUMMARY_WINDOW), tk)
            after = (max(tk, t_req - SUMMARY_WINDOW), t_req)
        else:
            before = (0.0, t_req / 2)
            after = (t_req / 2, t_req)
        return before, after

    def speed_indicators(self, t0: float, t1: float) -> dict[str, list[Any]]:
        """Minimum speed and peak-to-peak speed swing of each rotor over [t0, t1], rad/s.

        Keys ``speed_min`` and ``speed_swing`` ([EB1, EB2]), and ``hunting`` ([bool,
        bool]: swing above :data:`HUNTING_SWING` times the mean speed).  A dip below zero
        or a large swing is reported here, not as a stall (module docstring).
        """
        w = self._window(t0, t1)
        mins, swings, hunting = [], [], []
        for v in ("dphi1", "dphi2"):
            x = w[v].values
            mean = float(np.mean(x))
            mins.append(float(np.min(x)))
            swings.append(float(np.max(x) - np.min(x)))
            hunting.append(bool(swings[-1] > HUNTING_SWING * abs(mean)))
        return {"speed_min": mins, "speed_swing": swings, "hunting": hunting}

    def summary(self) -> dict[str, Any]:
        """JSON-able digest: speeds, lock state, theta, drift before/after the first kick.

        Keys, each for the windows "before" and "after" (:meth:`windows`):
        ``speeds_*`` (mean [EB1, EB2], rad/s); ``locked_*``; ``state_*`` ("locked",
        "settling", "drifting" of :class:`LockResult`, or "moved": bounded before the kick
        and locked after it, but more than :data:`RETURN_TOL` away from the phase before
        it, so the kick moved the phase and nothing brought it back within the run);
        ``theta_*`` (rad in [0, 2 pi), None unless locked); ``drift_*`` (rad/s);
        ``relaxation_time_*`` and ``t_needed_*`` (s, of a settling phase, else None: the
        estimated time constant and the run length needed to decide); ``speed_min_*``,
        ``speed_swing_*`` (rad/s) and ``hunting_*`` (:meth:`speed_indicators`); then
        ``returned`` (a kick was applied to a bounded phase, locked or settling before it,
        and the phase is locked after it within RETURN_TOL of its mean before it; None
        when the phase was drifting before the kick or there was none), ``wall_s``,
        ``n_rhs``, ``n_steps``.  For a settling window the relaxation time comes from the
        drifts of it and of the window of the same length before it (same segment).
        ``locked_after`` is False when the state is "moved".  A window the run did not
        reach (failed run) gives None values.
        """
        out: dict[str, Any] = {}
        locks: dict[str, LockResult | None] = {}
        for label, (t0, t1) in zip(("before", "after"), self.windows(), strict=True):
            try:
                sp = self.mean_speeds(t0, t1)
                lk = self.lock(t0, t1)
                ind = self.speed_indicators(t0, t1)
            except ValueError:
                locks[label] = None
                for k in _SUMMARY_WINDOW_KEYS:
                    out[f"{k}_{label}"] = None
                continue
            locks[label] = lk
            if lk.state == "settling":
                # the drift of the window before this one (same length, same segment)
                # measures the relaxation better than the halves of one window
                start = ([0.0] + [k.t for k in self.events if k.t <= t0])[-1]
                if t0 - (t1 - t0) >= start - 1e-9:
                    prev = self.lock(t0 - (t1 - t0), t0)
                    tau, need = _relaxation(prev.drift, lk.drift, t1 - t0, 0.5 * (t0 + t1),
                                            LOCK_DRIFT_TOL)
                    if tau is not None:
                        lk = dataclasses.replace(lk, relaxation_time=tau, t_needed=need)
            out[f"speeds_{label}"] = [float(sp[0]), float(sp[1])]
            out[f"locked_{label}"] = bool(lk.locked)
            out[f"state_{label}"] = lk.state
            out[f"theta_{label}"] = lk.theta
            out[f"drift_{label}"] = float(lk.drift)
            out[f"relaxation_time_{label}"] = lk.relaxation_time
            out[f"t_needed_{label}"] = lk.t_needed
            out[f"speed_min_{label}"] = ind["speed_min"]
            out[f"speed_swing_{label}"] = ind["speed_swing"]
            out[f"hunting_{label}"] = ind["hunting"]
        before, after = locks["before"], locks["after"]
        returned = None
        if (self.events and before is not None and after is not None
                and before.state in ("locked", "settling")):
            # the phase before the kick was bounded: a lock after it must be back there
            returned = False
            if after.locked:
                gap = abs(_wrap_pi(float(after.theta) - float(before.theta_mean)))
                returned = bool(gap <= RETURN_TOL)
                if not returned:
                    out["state_after"] = "moved"
                    out["locked_after"] = False
                    out["theta_after"] = None
        digest = {f"{k}_{label}": out[f"{k}_{label}"] for label in ("before", "after")
                  for k in _SUMMARY_WINDOW_KEYS}
        digest["returned"] = returned
        digest["wall_s"] = float(self.stats.wall_s)
        digest["n_rhs"] = int(self.stats.n_rhs)
        digest["n_steps"] = int(self.stats.n_steps)
        return digest

    def check(self) -> SimulationResult:
        """Return self if the run finished, else raise :class:`SimulationError`."""
        if self.status != "ok":
            raise SimulationError(
                f"simulation {self.status} at t = {self.t_fail} s: {self.message}"
            )
        return self

    # ------------------------------------------------------------------ files
    def to_netcdf(self, path: str | Path) -> None:
        """Write data, statistics, status, parameters, motors and events (h5netcdf)."""
        ds = self.data.copy()
        ds.attrs = {
            "status": self.status,
            "message": self.message,
            "t_fail": math.nan if self.t_fail is None else float(self.t_fail),
            "stats": json.dumps(dataclasses.asdict(self.stats)),
            "params": json.dumps(self.params.to_dict()),
            "motors": json.dumps([_motor_to_dict(m) for m in self.motors]),
            "events": json.dumps([dataclasses.asdict(k) for k in self.events]),
            "options": json.dumps(self.options),
            "source": "vibrosync.simulation.simulate (Hou et al., Machines 2025, 13, 534, Sec. 7)",
        }
        ds.to_netcdf(path, engine="h5netcdf")

    @classmethod
    def from_netcdf(cls, path: str | Path) -> SimulationResult:
        """Read a result written by :meth:`to_netcdf`."""
        with xr.open_dataset(path, engine="h5netcdf") as f:
            ds = f.load()
        a = dict(ds.attrs)
        ds.attrs = {}
        t_fail = float(a["t_fail"])
        return cls(
            data=ds,
            stats=SolverStats(**json.loads(a["stats"])),
            status=str(a["status"]),
            message=str(a["message"]),
            t_fail=None if math.isnan(t_fail) else t_fail,
            params=Params(**json.loads(a["params"])),
            motors=tuple(_motor_from_dict(d) for d in json.loads(a["motors"])),
            events=tuple(Kick(**d) for d in json.loads(a["events"])),
            options=json.loads(a["options"]),
        )


def _motor_to_dict(m: Any) -> dict[str, Any]:
    fields = {f.name: getattr(m, f.name) for f in dataclasses.fields(m) if f.init}
    return {"class": type(m).__name__, "fields": fields}


def _motor_from_dict(d: dict[str, Any]) -> Any:
    name = d["class"]
    cls = FreeRotor if name == "FreeRotor" else getattr(_motors, name)
    return cls(**d["fields"])


# ======================================================================================
# simulate
# ======================================================================================
def _positive(name: str, value: Any, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r}: expected a number (unit: {unit})") from None
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} = {value!r}: must be finite and > 0 (unit: {unit})")
    return v


def operating_speeds(
    params: Params, motors: tuple[Any, Any], *, overloaded: str = "raise"
) -> tuple[float, float]:
    """Steady speeds (rad/s) of the rotors: where each motor's steady torque equals the
    closed-form load of :func:`load_torques` at that speed (ideal drive: its speed; free
    rotor: wm, n wm).  A motor whose breakdown torque is below the load has no such
    point: ``overloaded="raise"`` raises MotorParameterError, ``"nominal"`` uses wm or
    n wm for it (the run then shows what the motor does)."""
    out = []
    for i, m in enumerate(motors):
        nominal = float(params.wm) if i == 0 else float(params.n * params.wm)
        if int(m.kind) == 0:
            out.append(float(m.speed))
        elif int(m.kind) in (1, 2):
            try:
                op = _motors.operating_point(m, lambda w, i=i: _rotor_load(params, i, w))
            except _motors.MotorParameterError:
                if overloaded != "nominal":
                    raise
                out.append(nominal)
                continue
            out.append(float(op.omega))
        else:
            out.append(nominal)
    return out[0], out[1]


def _initial_state(
    params: Params, motors: tuple[Any, Any], initial_state: Any, n: int, mount: Mount
) -> np.ndarray:
    """The state at t = 0 (see :func:`simulate`, ``initial_state``)."""
    y = np.zeros(n)
    if isinstance(initial_state, str) or initial_state is None:
        mode = initial_state or "steady"
        if mode not in ("rest", "spin", "steady"):
            raise ParameterError(
                f"initial_state = {initial_state!r}: expected 'rest', 'spin', 'steady' or "
                "an array"
            )
        if mode == "rest":
            speeds = tuple(float(m.speed) if int(m.kind) == 0 else 0.0 for m in motors)
            y[14], y[15] = speeds
        else:
            speeds = operating_speeds(params, motors, overloaded="nominal")
            if mode == "spin":
                y[14], y[15] = speeds
            else:
                y[:N_MECH] = linear_steady_state(params, speeds, mount=mount)
        arr = y[:N_MECH].copy()
    else:
        arr = np.asarray(initial_state, dtype=float).ravel()
        if arr.size == n:
            y[:] = arr
            arr = None
        elif arr.size == N_MECH:
            y[:N_MECH] = arr
        else:
            raise ParameterError(
                f"initial_state has {arr.size} values: expected {N_MECH} (mechanical) or {n} "
                "(with the motors' states)"
            )
    if arr is not None:
        k = N_MECH
        for i, m in enumerate(motors):
            if m.n_states:
                y[k:k + m.n_states] = np.asarray(m.initial_states(float(arr[14 + i])),
                                                 dtype=float)
                k += m.n_states
    if not np.all(np.isfinite(y)):
        j = int(np.flatnonzero(~np.isfinite(y))[0])
        raise ParameterError(f"initial_state[{j}] = {y[j]!r}: must be finite")
    for i, m in enumerate(motors):
        if int(m.kind) == 0 and y[14 + i] != float(m.speed):
            raise ParameterError(
                f"initial_state: dphi{i + 1} = {y[14 + i]!r} differs from the ideal drive's "
                f"prescribed speed {float(m.speed)!r} (unit: rad/s)"
            )
    return y


def simulate(
    params: Params,
    *,
    motors: Any = None,
    t_end: float = 40.0,
    events: Sequence[Kick] = (),
    initial_state: Any = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    backend: str = "compiled",
    exact_rotation: bool = True,
    mount: Mount = "paper",
    sample_dt: float = 1e-3,
    max_step: float = math.inf,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the machine from t = 0 to t_end (Section 7).

    Parameters
    ----------
    params : Params
        One (scalar) parameter set; n (frequency ratio) only enters theta = n phi1 - phi2.
    motors : None, "kloss", "dq", "ideal" or (motor1, motor2)
        None = "kloss": Table 2 motors sized to :func:`load_torques` (:func:`default_motors`).
        A pair of :mod:`vibrosync.motors` models or :class:`FreeRotor`.
    t_end : float
        End time, s.
    events : sequence of Kick
        Phase perturbations, e.g. ``(paper_kick(),)``.
    initial_state : None, "steady", "spin", "rest" or array
        The paper does not say how its runs start.  None = "steady" (default): rotors at
        phases 0 turning at their operating speeds (:func:`operating_speeds`), bodies on
        the closed-form linear steady state for those speeds
        (:func:`linear_steady_state`), so that the run starts near its operating point
        without a long free-vibration transient or a passage through resonances.
        "spin": rotors at the operating speeds, bodies at rest.  "rest": everything at
        rest at static equilibrium, phases 0 (ideal drives at their speed): a start-up
        through the resonances, where sized Table 2 motors can be captured (Sommerfeld
        effect).  Motor states: ``initial_states(speed)``.  Array: 16 mechanical values
        [q, qdot] (motor states then from initial_states at those speeds) or the full
        state.
    rtol, atol : float
        Integrator tolerances (error per step, DOP853 norm).
    backend : "compiled" or "scipy"
    exact_rotation : bool
        Exact R(psi2) (default) or the linearized form of Eq. 7.
    mount : "paper" or "eq1"
        Shaft mount geometry (:mod:`vibrosync.dynamics`); default "paper".
    sample_dt : float
        Output sampling interval, s (dense output, not a step size).
    max_step : float
        Largest step, s.
    progress : callable, optional
        Called with the simulated time (s) about once per simulated second.

    Returns
    -------
    SimulationResult
    """
    if not isinstance(params, Params):
        raise ParameterError(f"params: expected a Params, got {type(params).__name__}")
    check_mechanics(params, mount)
    t_end = _positive("t_end", t_end, "s")
    rtol = _positive("rtol", rtol, "1")
    atol = _positive("atol", atol, "1")
    sample_dt = _positive("sample_dt", sample_dt, "s")
    max_step = _positive("max_step", max_step, "s") if math.isfinite(max_step) else math.inf
    if backend not in ("compiled", "scipy"):
        raise ParameterError(f"backend = {backend!r}: expected 'compiled' or 'scipy'")
    events = tuple(events)
    for ev in events:
        if not isinstance(ev, Kick):
            raise ParameterError(f"events: {ev!r} is not a Kick")
        if ev.t >= t_end:
            raise ParameterError(f"Kick.t = {ev.t!r}: must be < t_end = {t_end!r} (unit: s)")
    pair = resolve_motors(params, motors)
    n_states = [int(m.n_states) for m in pair]
    n = N_MECH + sum(n_states)
    y0 = _initial_state(params, pair, initial_state, n, mount)
    machine = with_motor_inertia(params, pair)  # the rotors carry the motors' own rotors
    P = pack_params(machine, exact_rotation=exact_rotation, mount=mount)

    m_out = int(math.floor(t_end / sample_dt + 1e-9)) + 1
    t_out = np.arange(m_out) * sample_dt
    if t_end - t_out[-1] > 1e-9 * sample_dt:
        t_out = np.append(t_out, t_end)
    out = np.full((t_out.size, n + 2), np.nan)
    kicks = sorted(events, key=lambda k: k.t)

    run = _run_compiled if backend == "compiled" else _run_scipy
    status, t_fail, k_out, stats, message = run(
        machine, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol, max_step,
        exact_rotation, mount, progress,
    )
    data = _dataset(params, pair, n_states, t_out[:k_out], out[:k_out])
    options = {
        "backend": backend, "rtol": rtol, "atol": atol, "exact_rotation": bool(exact_rotation),
        "mount": mount, "sample_dt": sample_dt, "t_end": t_end,
        "max_step": None if math.isinf(max_step) else max_step,
        "motor_inertia": list(motor_inertias(pair)),
    }
    return SimulationResult(
        data=data, stats=stats, status=status, message=message, t_fail=t_fail, params=params,
        motors=tuple(pair), events=tuple(kicks), options=options,
    )


def _limits(pair: tuple[Any, Any]) -> np.ndarray:
    """[max displacement, max swing, stall window 1 (s), threshold 1 (rad/s), window 2,
    threshold 2]: the health limits of :mod:`vibrosync.integrate.dop853` (window 0: no
    check)."""
    lim = np.zeros(6)
    lim[0] = MAX_DISPLACEMENT
    lim[1] = MAX_SWING
    for i, m in enumerate(pair):
        if int(m.kind) in (1, 2):
            ws = float(m.synchronous_speed)
            lim[2 + 2 * i] = STALL_PERIODS * 2.0 * math.pi / ws
            lim[3 + 2 * i] = STALL_BELOW * ws
    return lim


def _stall_scan(t: np.ndarray, phi: np.ndarray, window: float, threshold: float,
                t_start: float) -> tuple[int, float] | None:
    """The stall rule of :func:`_limits` applied to samples (the SciPy backend).

    Windows start at t_start and close at the first sample at least ``window`` later;
    returns (index of the closing sample, start time of the window) of the first window
    whose mean speed (phase advance / elapsed time) is below ``threshold``, else None.
    """
    if window <= 0.0 or t.size == 0:
        return None
    k0 = int(np.searchsorted(t, t_start - 1e-12))
    if k0 >= t.size:
        return None
    t0, p0 = float(t[k0]), float(phi[k0])
    while True:
        k = int(np.searchsorted(t, t0 + window - 1e-12))
        if k >= t.size:
            return None
        mean = (float(phi[k]) - p0) / (float(t[k]) - t0)
        if mean < threshold:
            return k, t0
        t0, p0 = float(t[k]), float(phi[k])




def _fail_message(code: int, j: int, n: int) -> str:
    names = STATE_NAMES + tuple(f"motor_state{k}" for k in range(n - N_MECH))
    return Status(code).template.format(
        j=names[j] if 0 <= j < len(names) else j, name=names[j] if 0 <= j < len(names) else j,
        lim0=MAX_DISPLACEMENT, lim1=MAX_SWING, rotor=j - 13, pct=int(STALL_BELOW * 100),
        max_steps=MAX_STEPS, periods=STALL_PERIODS,
    )


def _run_compiled(params, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol,
                  max_step, exact_rotation, mount, progress):
    from vibrosync.integrate import dop853 as _dop853

    _dop853.refresh_cache()

    kinds = np.array([int(pair[0].kind), int(pair[1].kind), n_states[0], n_states[1]],
                     dtype=np.int64)
    mp1 = np.ascontiguousarray(pair[0].pack(), dtype=np.float64)
    mp2 = np.ascontiguousarray(pair[1].pack(), dtype=np.float64)
    lim = _limits(pair)
    window = np.array([0.0, y0[6], 0.0, y0[7]])
    stats = np.zeros(5, dtype=np.int64)
    ctrl = np.zeros(2)
    y = y0.copy()
    k_out = 0
    t = 0.0
    status = 0
    n_seg = 0
    bounds = [k.t for k in kicks] + [t_end]
    wall = 0.0
    # compile (or load from the disk cache) outside the timed region: a call that takes
    # no step (t1 = t0) on scratch copies
    _dop853.integrate(
        _dop853.SYSTEM_MACHINE, y.copy(), 0.0, 0.0, 0.0, P, kinds, mp1, mp2, rtol, atol,
        np.zeros(2), max_step, 0.0, t_out[:0], out[:0], 0, lim, window.copy(), 1,
        np.zeros(5, dtype=np.int64),
    )
    for seg, t1 in enumerate(bounds):
        n_seg += 1
        while True:
            t_pause = min(t1, math.floor(t) + 1.0) if progress is not None else t1
            tic = time.perf_counter()
            status, t, k_out = _dop853.integrate(
                _dop853.SYSTEM_MACHINE, y, t, t1, t_pause, P, kinds, mp1, mp2, rtol, atol, ctrl,
                max_step, 0.0, t_out, out, k_out, lim, window, MAX_STEPS, stats,
            )
            wall += time.perf_counter() - tic
            if progress is not None:
                progress(float(t))
            if status != 0 or t >= t1:
                break
        if status != 0:
            break
        if seg < len(kicks):
            y[:] = _apply_kick(kicks[seg], y, params, pair, exact_rotation, mount)
            window[:] = (t, y[6], t, y[7])  # stall windows restart at a kick
    st = SolverStats(int(stats[0]), int(stats[1]), int(stats[2]), int(stats[3]), wall,
                     "compiled", n_seg)
    if status == 0:
        return "ok", None, k_out, st, ""
    j = int(stats[4])
    msg = _fail_message(status, j, y.size)
    if status == Status.STALLED:
        i = j - 14
        t_began = float(window[2 * i])
        mean = (y[6 + i] - window[2 * i + 1]) / (t - t_began)
        msg += (f": {mean:.4g} rad/s from t = {t_began:.6g} s to {t:.6g} s "
                f"(threshold {lim[3 + 2 * i]:.4g} rad/s)")
        return "stalled", t_began, k_out, st, msg
    return Status(status).label, float(t), k_out, st, msg + f" at t = {t:.6g} s"


def _run_scipy(params, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol,
               max_step, exact_rotation, mount, progress):
    """solve_ivp(DOP853) on the SymPy-derived equations solved with np.linalg.solve."""
    from scipy.integrate import solve_ivp

    nm = numpy_model(params, exact_rotation=exact_rotation, mount=mount)
    kinds = [int(m.kind) for m in pair]
    packs = [np.ascontiguousarray(m.pack(), dtype=np.float64) for m in pair]
    offs = [N_MECH, N_MECH + n_states[0]]
    ideal = (kinds[0] == 0, kinds[1] == 0)
    n = y0.size

    def f(t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        te = [0.0, 0.0]
        dy = np.empty(n)
        dy[:8] = y[8:16]
        for i in range(2):
            if kinds[i] > 0:
                xs = np.ascontiguousarray(y[offs[i]:offs[i] + n_states[i]])
                te[i] = _motors.motor_torque(kinds[i], packs[i], y[14 + i], xs)
                if n_states[i]:
                    dx = np.empty(n_states[i])
                    _motors.motor_derivs(kinds[i], packs[i], y[14 + i], xs, dx)
                    dy[offs[i]:offs[i] + n_states[i]] = dx
        qdd, te_out = nm.accelerations(y[:8], y[8:16], (te[0], te[1]), ideal)
        dy[8:16] = qdd
        return dy, te_out

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return f(t, y)[0]

    lim = _limits(pair)
    y = y0.copy()
    t = 0.0
    n_steps = n_rhs = n_rej = 0
    wall = 0.0
    bounds = [k.t for k in kicks] + [t_end]
    k_out = 0
    status, t_fail, msg = "ok", None, ""
    for seg, t1 in enumerate(bounds):
        tic = time.perf_counter()
        sol = solve_ivp(fun, (t, t1), y, method="DOP853", rtol=rtol, atol=atol,
                        max_step=max_step, dense_output=True)
        wall += time.perf_counter() - tic
        n_rhs += int(sol.nfev)
        steps = max(len(sol.t) - 1, 0)
        n_steps += steps
        # scipy's DOP853 spends 2 evaluations to start, 12 per attempted step and 3 per
        # dense-output interpolant (one per accepted step): the rest are rejections
        n_rej += max((int(sol.nfev) - 2 - 3 * steps) // 12 - steps, 0)
        t_last = float(sol.t[-1])
        sel = np.flatnonzero((t_out >= t - 1e-12) & (t_out <= t_last + 1e-12))
        sel = sel[sel >= k_out]
        if sel.size:
            ys = sol.sol(t_out[sel]).T
            for row, yy in zip(sel, ys, strict=True):
                if not np.all(np.isfinite(yy)):
                    status, t_fail, msg = "nonfinite", float(t_out[row]), "non-finite state"
                    break
                out[row, :n] = yy
                out[row, n:] = f(t_out[row], yy)[1]
                k_out = row + 1
        if status == "ok" and sol.status != 0:
            status, t_fail = "diverged", t_last
            msg = f"solve_ivp: {sol.message} at t = {t_last:.6g} s"
        if status != "ok":
            break
        y = sol.y[:, -1].copy()
        t = t_last
        if progress is not None:
            progress(t)
        if seg < len(kicks):
            y = _apply_kick(kicks[seg], y, params, pair, exact_rotation, mount)
    # health checks on the samples (the scipy path checks after the fact)
    if status == "ok" and k_out:
        bad = np.zeros(k_out, dtype=bool)
        bad |= np.any(np.abs(out[:k_out, [0, 1, 3, 4]]) > lim[0], axis=1)
        bad |= np.any(np.abs(out[:k_out, [2, 5]]) > lim[1], axis=1)
        k_bad = int(np.argmax(bad)) if bad.any() else k_out
        # the stall rule on the samples, window by window, restarting at each kick
        stall: tuple[int, float, int] | None = None
        starts = [0.0] + [k.t for k in kicks]
        ends = [k.t for k in kicks] + [t_end]
        ts = t_out[:k_out]
        for i in range(2):
            for a, b in zip(starts, ends, strict=True):
                # a sample at a kick time holds the state before the kick: segment
                # [0, b] first, then (a, b]
                lo = int(np.searchsorted(ts, a, side="right" if a > 0.0 else "left"))
                hi = int(np.searchsorted(ts, b + 1e-12, side="right"))
                hit = _stall_scan(ts[lo:hi], out[lo:hi, 6 + i], lim[2 + 2 * i],
                                  lim[3 + 2 * i], a)
                if hit is not None:
                    k = lo + hit[0]
                    if stall is None or k < stall[0]:
                        stall = (k, hit[1], i)
                    break
        if stall is not None and stall[0] < k_bad:
            k, t_began, i = stall
            t_det = float(t_out[k])
            mean = (out[k, 6 + i] - np.interp(t_began, t_out[:k_out], out[:k_out, 6 + i])) / (
                t_det - t_began)
            status, t_fail = "stalled", t_began
            msg = _fail_message(Status.STALLED, IDX_DPHI + i, n) + (
                f": {mean:.4g} rad/s from t = {t_began:.6g} s to {t_det:.6g} s "
                f"(threshold {lim[3 + 2 * i]:.4g} rad/s)")
            k_out = k + 1
        elif bad.any():
            k = k_bad
            status, t_fail = "diverged", float(t_out[k])
            msg = _fail_message(Status.DIVERGED, 0, n) + f" at t = {t_fail:.6g} s"
            k_out = k
    stats = SolverStats(n_steps, n_rej, n_rhs, int(k_out), wall, "scipy", len(bounds))
    return status, t_fail, k_out, stats, msg


def _dataset(params, pair, n_states, t, arr) -> xr.Dataset:
    n = N_MECH + sum(n_states)
    units = {"x1": "m", "y1": "m", "psi1": "rad", "x2": "m", "y2": "m", "psi2": "rad",
             "phi1": "rad", "phi2": "rad"}
    data: dict[str, Any] = {}
    for j, name in enumerate(STATE_NAMES):
        base = name[1:] if j >= 8 else name
        u = units[base] + ("/s" if j >= 8 else "")
        data[name] = ("t", arr[:, j], {"units": u})
    data["Te1"] = ("t", arr[:, n], {"units": "N*m", "long_name": "torque on EB1"})
    data["Te2"] = ("t", arr[:, n + 1], {"units": "N*m", "long_name": "torque on EB2"})
    theta = params.n * arr[:, 6] - arr[:, 7]
    data["theta"] = ("t", theta, {"units": "rad", "long_name": "n phi1 - phi2 (continuous)"})
    k = N_MECH
    for i in range(len(pair)):
        if n_states[i]:
            dims = ("t", f"motor{i + 1}_state")
            data[f"motor{i + 1}_states"] = (dims, arr[:, k:k + n_states[i]])
            k += n_states[i]
    ds = xr.Dataset(data, coords={"t": ("t", t, {"units": "s"})})
    return ds


# keep the coordinate list importable from here as well
COORDINATE_NAMES = COORDINATES
