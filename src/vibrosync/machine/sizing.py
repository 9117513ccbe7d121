"""Motors sized to the machine: loads, operating points, defaults, stability (layer 2).

The paper gives the Table 2 motors' supply frequencies, pole pairs and rated speeds only
(Hou et al., Machines 2025, 13, 534, Section 7).  This module turns them into motors that
can drive a given machine:

* :func:`load_torques`: the mean load on each rotor at constant speed, friction plus the
  power the dampers dissipate in the exact damped linear response (Eq. 7, 10-11);
  :func:`ripple_torques`: the oscillating torque the other exciter imposes;
* :func:`default_motors`: the Table 2 motors (Kloss, d-q or ideal) with rated torques sized
  to those loads, supplies scaled to the operating speed wm, catalogue rotor inertias;
* :func:`operating_speeds`, :func:`motor_stability` (hunting check),
  :func:`with_motor_inertia` (the motors' own rotors on the EB shafts),
  :func:`linear_steady_state` (the closed-form steady state used as initial state).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync._json import ResultMixin, jsonable, quantity
from vibrosync.machine import motors as _motors
from vibrosync.machine.dynamics import KIND_FREE, N_MECH, Mount
from vibrosync.theory.params import ParameterError, Params

__all__ = [
    "load_torques",
    "ripple_torques",
    "RIPPLE_COVER",
    "linear_steady_state",
    "TABLE2_OPERATING_SPEED",
    "supply_scale",
    "default_motors",
    "motor_inertias",
    "with_motor_inertia",
    "MotorStability",
    "motor_stability",
    "resolve_motors",
    "operating_speeds",
    "rotor_load",
]


def rotor_load(params: Params, i: int, w: float) -> float:
    """Mean load torque (N*m) on rotor i (0, 1) turning at constant speed w (rad/s)."""
    from vibrosync.theory.damped import frf
    from vibrosync.theory.modal import chain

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
    receptances of :func:`vibrosync.theory.response.frf`.  Cross terms between the two
    frequencies average to zero; the theta-dependent coupling (third order, MODEL.md) is
    neglected.  Closed form, first order in the small parameter: an estimate used to size
    the motors and to start them at their operating speeds.
    """
    if speeds is None:
        speeds = (float(params.wm), float(params.n * params.wm))
    return np.array([rotor_load(params, i, float(speeds[i])) for i in range(2)])


#: Sizing rule against the torque ripple (:func:`default_motors`): the breakdown torque
#: covers at least this fraction of :func:`ripple_torques`; the rest the rotor's inertia
#: absorbs as a speed swing.  Measured (Kloss, fig8): at wm = 45 rad/s the load-sized
#: motor 1 (breakdown torque 0.28 of the 21 N*m ripple) falls off its curve to 33.5 rad/s,
#: with 0.41 it holds 44.8 rad/s; at wm = 49.23 the load-sized motor (0.65) holds.
RIPPLE_COVER = 0.5


def ripple_torques(params: Params, speeds: tuple[float, float] | None = None) -> np.ndarray:
    """Amplitude estimate (N*m) of the oscillating torque on each rotor from the other one.

    The other EB (speed w_j) shakes the IB at w_j (exact damped linear response,
    :func:`vibrosync.theory.response.frf`: amplitudes X2, Y2, Psi2 to the forces mo_j r w_j^2 and
    the moment mo_j r l w_j^2 of Eq. 7); the shaft of rotor i then feels the inertia
    torques of its block, mo_i r w_j^2 (X2 + Y2) + (Jo_i + mo_i r l) w_j^2 Psi2 (the body-
    acceleration terms of the phi_i equation of Eq. 7, amplitudes added: an upper bound),
    at the frequencies w_j +- w_i, which average to zero over time.  Same-speed rotors
    (n = 1) give 0: their mutual torque is the synchronizing torque, not a ripple.
    """
    from vibrosync.theory.damped import frf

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
    response (:func:`vibrosync.theory.response.frf`) to the first-order EB forces of the derived
    equations: x2: mo r w^2 sin(phi), y2: mo r w^2 cos(phi), psi2: mo r w^2 (s_x cos phi -
    s_y sin phi) (= mo r l w^2 cos(phi - beta) for the paper mount).  Used by
    ``initial_state="steady"`` and to check the simulator against the closed form.
    """
    from vibrosync.machine.dynamics import shaft_positions
    from vibrosync.theory.damped import frf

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
    speed (:func:`vibrosync.machine.motors.size_rated_torque` with the rated slip), unless the
    breakdown torque would then cover less than :data:`RIPPLE_COVER` of the torque ripple
    the other exciter imposes (:func:`ripple_torques`); the rated torque is raised to that
    bound (this happens off the paper's operating point, e.g. fig8 at wm = 45 rad/s).  "ideal" gives
    ideal drives at the Table 2 rated speeds.  ``speed_ratio`` is passed to
    :func:`vibrosync.machine.motors.table2_motors`; None (default) gives Table 2's motor 2 (47.5006
    Hz, 1410 r/min) when params.n == 3 and motor 1's design at n times its supply
    frequency (n x 15.8323 Hz, n x 470 r/min) for any other n.

    ``wm`` is the operating speed: the supply frequencies are Table 2's scaled by
    :func:`supply_scale` = wm / 49.23 rad/s at constant V/f
    (:func:`vibrosync.machine.motors.with_supply_frequency`: the torque-speed curves shift with
    the synchronous speeds, rated slip speeds kept), so that the rotors run near wm and
    n wm; the presets (wm = 49.23) keep Table 2's supplies exactly.  Ideal drives are
    scaled likewise.  The motor rotor inertias are the catalogue values for the sized
    rated torques (:func:`vibrosync.machine.motors.catalogue_rotor_inertia`).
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
class MotorStability(ResultMixin):
    """Small-signal stability of one motor driving its rotor at the operating point.

    The rotor is a rigid inertia J = Jo_i + motor rotor inertia under the load torque
    T_load(omega) of :func:`load_torques` (slope by central difference).  Kloss motor:
    one eigenvalue (dT/d omega - dT_load/d omega) / J.  d-q motor: the five eigenvalues
    of :meth:`vibrosync.machine.motors.DQMotor.electromechanical_eigenvalues`.  ``hunting``: an
    eigenvalue with a positive real part (a self-excited speed oscillation of the motor,
    or, for a Kloss motor, the Sommerfeld capture of a load falling faster with speed than
    the motor's torque).  The body dynamics are left out: a check of the motor sizing.
    """

    rotor: int = quantity("", "1 or 2")
    omega: float = quantity("rad/s", "operating speed (nan: none)")
    inertia: float = quantity("kg*m^2", "J = Jo_i + the motor's rotor")
    eigenvalues: tuple[complex, ...] = quantity("1/s", "electromechanical eigenvalues")
    max_real: float = quantity("1/s", "largest real part (inf: no operating point)")
    hunting: bool = quantity("", "an eigenvalue with a positive real part")

    def to_dict(self) -> dict[str, Any]:
        """rotor, omega, inertia, max_real, hunting, and the eigenvalues as [real, imag]
        pairs (JSON policy: nan and inf as None)."""
        return jsonable({
            "rotor": self.rotor, "omega": self.omega, "inertia": self.inertia,
            "max_real": self.max_real, "hunting": self.hunting,
            "eigenvalues": [[e.real, e.imag] for e in self.eigenvalues],
        })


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
            w = float(_motors.operating_point(m, lambda v, i=i: rotor_load(params, i, v)).omega)
        except _motors.MotorParameterError:
            out.append(MotorStability(i + 1, math.nan, J, (), math.inf, True))
            continue
        h = 1e-4 * w
        slope = (rotor_load(params, i, w + h) - rotor_load(params, i, w - h)) / (2 * h)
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
                op = _motors.operating_point(m, lambda w, i=i: rotor_load(params, i, w))
            except _motors.MotorParameterError:
                if overloaded != "nominal":
                    raise
                out.append(nominal)
                continue
            out.append(float(op.omega))
        else:
            out.append(nominal)
    return out[0], out[1]
