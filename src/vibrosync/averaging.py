"""Numerical averaging of the full electromechanical model (slow phase dynamics by shooting).

Hou et al., *Machines* 2025, 13, 534, Section 5 (Eq. 16-27) obtain the slow dynamics of the
phase difference theta = n phi1 - phi2 by an asymptotic expansion in eps = mo1/M2 that is
truncated after the first phase-dependent term and treats the motor torques as constants
(Eq. 16: T_ei / (Jo_i wm^2) = eps T_i(1) + eps^2 T_i(2)).  At n = 3 that term is of high
order, and with real motors the rotors' speed ripple acts back through the motors'
torque-speed characteristics (docs/MODEL.md, Simulation).  This module computes the
averaged phase dynamics from the full model instead, without truncating any series.

Method (shooting on frozen phase differences)
---------------------------------------------
For each frozen theta the periodic steady state of the WHOLE system -- both bodies, both
rotors and the motors' electrical states, with the right-hand side
:func:`vibrosync.machine.dynamics.machine_rhs` and the motor models of
:mod:`vibrosync.machine.motors` -- is found over one fundamental period T = 2 pi / omega_1:

* unknowns: the initial state y(0) except the two phases, which are fixed at
  phi1(0) = 0 and phi2(0) = -theta (so n phi1 - phi2 = theta at t = 0), plus the period
  T, plus the supply frequency f of motor 2 (the detuning parameter, Hz);
* conditions: y(T) = y(0) for every state component except phi1(T) = 2 pi and
  phi2(T) = 2 n pi (16 + electrical states equations in as many unknowns).

The frozen theta is a one-parameter family of periodic orbits of the autonomous system;
a periodic orbit with that phase difference exists only for one value of motor 2's
supply frequency, f(theta): the curve of detunings that hold each theta.  The slow
dynamics follow: at the nominal supply frequency f0 the phase difference drifts unless
f(theta) = f0, the locked states are the crossings of f(theta) with f0 and the locking
range is [min f, max f] (a motor-2 supply frequency outside it cannot be held by the
coupling).

Stability (the Adler picture).  Let G(theta, f) = n omega1 - omega2 be the mean drift of
theta when the phase difference is momentarily theta and motor 2 is supplied at f.
A higher supply frequency speeds rotor 2 up, so dG/df < 0, and G(theta, f(theta)) = 0 by
definition.  Near the curve, d theta/dt = G ~ (dG/df) (f0 - f(theta)); linearized about a
crossing theta* this is d theta/dt = -(dG/df) f'(theta*) (theta - theta*), so a locked
state is stable where f'(theta*) < 0 (the Adler law theta = theta_c - arcsin((f - c)/h)
of :mod:`vibrosync.locking` with h > 0 describes exactly the falling branch).  This holds
when the speeds relax faster than theta moves (overdamped phase dynamics), which is the
case for induction motors on their stable branch; it is checked against a time
simulation in the tests.

theta_c (the stable phase difference with balanced motors, the theory's SPD) is the
theta on the falling branch where f(theta) is at the centre of the range.  The
theta-dependent part is also expressed as an equivalent torque amplitude (N*m): the
half-width of the range in Hz times motor 2's torque per Hz of supply frequency at its
operating point (the steady-state curve, d T_m2 / d f at omega2 = n omega1).

Mechanical-only variant.  With both rotors held at exactly constant speeds (ideal drives,
no speed ripple) the periodic response of the bodies is found by the same shooting (12
unknowns: the body states), and the mean torque each drive must supply is averaged over
one period (:func:`mechanical_coupling`).  Its theta-dependent part is the purely
mechanical coupling, which nearly vanishes at 3:1 (MODEL.md).

Numerics.  One period is integrated by the explicit 12-stage, 8th-order Runge-Kutta
method of Dormand and Prince (the DOP853 tableau, Hairer-Norsett-Wanner, *Solving ODEs I*,
Sec. II.5) with a fixed number of steps per period, so that the period map is a smooth
function of (y0, T, f) and finite differences give a clean Jacobian; the mean drive
torques are integrated with the same stages.  Newton's method (damped, finite-difference
Jacobian in scaled variables) converges to the orbit; continuation in theta uses the
previous orbit as the starting point, the first orbit starts from the constant-speed
solution.  :func:`orbit_return_error` checks an orbit with an independent adaptive
integrator (``scipy.integrate.solve_ivp``, DOP853, tight tolerances).

Phase differences are reported as period means of n phi1 - phi2 on the orbit (what a
simulation reports for a locked state); the imposed theta(0) differs from it by the
rotors' ripple.  The locked orbits at motor 2's own supply are solved with the supply held
and theta(0) free, and their Floquet multipliers (:func:`floquet_multipliers`) say
whether they are stable in all directions, not only along the slow phase.  In a machine
without body damping the body modes are neutral (multipliers on the unit circle), so the
multipliers then carry no information beyond the Adler slope.  A stable locked orbit need
not be the state a simulation from rest reaches: with the bare blocks of the fig8 preset a
drifting state coexists with it (tests).

Assumptions: the detuning is the supply frequency of motor 2 fed by a constant-V/f
inverter (:func:`detune`: the Kloss curve shifted with the synchronous speed, the d-q
voltage scaled with f); the system is autonomous (the motor models in their synchronous frames
are); n is an integer.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from scipy import optimize

from vibrosync.integrate.kernel import combine, stage_state
from vibrosync.integrate.tableau import DOP853 as _TAB
from vibrosync.machine.dynamics import IDX_PHI, N_MECH, Mount, machine_rhs, pack_params
from vibrosync.machine.motors import (
    DQMotor,
    IdealDrive,
    KlossMotor,
    operating_point,
    with_supply_frequency,
)
from vibrosync.params import ParameterError, Params

__all__ = [
    "PeriodicOrbit",
    "AveragingResult",
    "MechanicalCoupling",
    "AveragingError",
    "detune",
    "periodic_orbit",
    "averaged_phase_dynamics",
    "mechanical_coupling",
    "orbit_return_error",
    "floquet_multipliers",
    "torque_per_hz",
    "auto_steps",
]

TWO_PI = 2.0 * math.pi

#: Fixed Runge-Kutta steps per fundamental period (least; :func:`auto_steps` doubles it
#: for stiff rotor poles).  At the paper's operating point (omega_1 = 49 rad/s, highest
#: natural frequency 186 rad/s) 256 steps of the 8th-order method give orbits that return
#: to themselves within 3e-13 - 5e-12 relative under an adaptive integrator (measured,
#: jo = 0.02 kg*m^2 with Kloss and d-q motors).
STEPS_PER_PERIOD = 256
#: Newton stops when the largest scaled residual is below this (scales: _state_scales).
NEWTON_TOL = 1e-10
#: Relative finite-difference step of the Jacobian (of the scaled unknowns).
FD_STEP = 1e-6
MAX_NEWTON = 12
#: Halvings of a failed continuation step in theta before a fresh start is tried.
CONTINUATION_DEPTH = 4
#: Number of frozen phase differences of the default grid.
DEFAULT_N_THETA = 36
#: Periods integrated forward from the constant-speed start before Newton.
WARMUP_PERIODS = 8
#: Extra rotor inertia at the start of the continuation of the first orbit, in units of
#: the larger rotor inertia Jo_i.
HOMOTOPY_INERTIA = 100.0

# The DOP853 tableau (vibrosync.integrate.tableau): the 12 stages of the 8th-order solution.
_A = np.ascontiguousarray(_TAB.A[:12, :12])
_B = np.ascontiguousarray(_TAB.B)
_C = np.ascontiguousarray(_TAB.C[:12])

_BODY = np.array([0, 1, 2, 3, 4, 5, 8, 9, 10, 11, 12, 13])  # body states in y


class AveragingError(ParameterError):
    """Invalid input of the numerical averaging (a ValueError naming field, value, unit)."""


# ======================================================================================
# Compiled one-period flow
# ======================================================================================
@numba.njit(cache=True, nogil=True)
def _flow(y0, T, nsteps, P, kinds, mp1, mp2, A, B, C, nn, mean_te):  # pragma: no cover
    """y(T) from y(0) = y0 by nsteps fixed DOP853 (8th-order) steps; period means.

    mean_te (3,) receives (1/T) * integral over [0, T] of te1, te2 (N*m; the torques that
    :func:`machine_rhs` writes: motor torques, or the constraint torques of ideal drives)
    and of nn phi1 - phi2 (rad), integrated with the same stages (an augmented ODE).
    """
    n = y0.shape[0]
    K = np.zeros((12, n))
    y = y0.copy()
    ytmp = np.empty(n)
    te = np.zeros(2)
    h = T / nsteps
    q1 = 0.0
    q2 = 0.0
    q3 = 0.0
    for k in range(nsteps):
        t = k * h
        for s in range(12):
            stage_state(s, h, y, K, A, ytmp)
            machine_rhs(t + C[s] * h, ytmp, P, kinds, mp1, mp2, K[s], te)
            q1 += B[s] * te[0]
            q2 += B[s] * te[1]
            q3 += B[s] * (nn * ytmp[IDX_PHI] - ytmp[IDX_PHI + 1])
        combine(h, y, K, B, 12, y)
    mean_te[0] = q1 / nsteps
    mean_te[1] = q2 / nsteps
    mean_te[2] = q3 / nsteps
    return y


# ======================================================================================
# Helpers
# ======================================================================================
def detune(motor: Any, f_supply: float) -> Any:
    """``motor`` fed at supply frequency ``f_supply`` (Hz) by a constant-V/f inverter.

    The detuning parameter of the averaging: :func:`vibrosync.machine.motors.with_supply_frequency`
    (the torque-speed curve shifts with the synchronous speed).  Raises AveragingError for
    a motor without a supply frequency.
    """
    try:
        return with_supply_frequency(motor, f_supply)
    except ParameterError as exc:
        raise AveragingError(f"motors: {exc}", field_name="motors") from None


def torque_per_hz(motor: Any, omega: float, f_supply: float | None = None) -> float:
    """d T / d f of the steady-state curve at speed omega (rad/s), N*m per Hz.

    Central difference of ``detune(motor, f).torque(omega)`` (the static Kloss or d-q
    equivalent-circuit curve, :mod:`vibrosync.machine.motors`) with a step of 1e-6 f.
    """
    f = float(motor.f_supply if f_supply is None else f_supply)
    h = 1e-6 * f
    return float(
        (detune(motor, f + h).torque(omega) - detune(motor, f - h).torque(omega)) / (2.0 * h)
    )


def _check_scalar_params(params: Params) -> int:
    if not isinstance(params, Params):
        raise AveragingError(f"params: expected a Params, got {type(params).__name__}")
    if not params.is_scalar:
        raise AveragingError(
            f"params: one parameter set expected, got array fields of shape {params.shape}"
        )
    n = params.n
    if not (float(n) == int(n) and int(n) >= 1):
        raise AveragingError(
            f"n = {n!r}: the shooting needs an integer frequency ratio >= 1 (unit: 1)",
            field_name="n",
        )
    return int(n)


class _Machine:
    """Packed machine + motors and the one-period map (internal)."""

    def __init__(self, params: Params, motors: tuple[Any, Any], exact_rotation: bool,
                 mount: Mount, steps: int) -> None:
        self.params = params
        self.n = _check_scalar_params(params)
        from vibrosync.integrate.dop853 import refresh_cache
        from vibrosync.simulation import with_motor_inertia

        refresh_cache()

        # the rotors carry the motors' own rotors, as in the simulator
        self.P = pack_params(with_motor_inertia(params, motors), exact_rotation=exact_rotation,
                             mount=mount)
        self.m1, self.m2 = motors
        ns = (int(self.m1.n_states), int(self.m2.n_states))
        self.kinds = np.array([int(self.m1.kind), int(self.m2.kind), ns[0], ns[1]],
                              dtype=np.int64)
        self.ns = ns
        self.size = N_MECH + ns[0] + ns[1]
        self.mp1 = np.ascontiguousarray(self.m1.pack(), dtype=np.float64)
        self.mp2_nominal = np.ascontiguousarray(self.m2.pack(), dtype=np.float64)
        if int(steps) < 16:
            raise AveragingError(f"steps = {steps!r}: at least 16 steps per period (unit: 1)",
                                 field_name="steps")
        self.steps = int(steps)

    def mp2(self, f: float | None) -> np.ndarray:
        if f is None:
            return self.mp2_nominal
        return np.ascontiguousarray(detune(self.m2, f).pack(), dtype=np.float64)

    def flow(self, y0: np.ndarray, T: float, f: float | None) -> tuple[np.ndarray, np.ndarray]:
        means = np.zeros(3)
        y = _flow(np.ascontiguousarray(y0, dtype=np.float64), float(T), self.steps, self.P,
                  self.kinds, self.mp1, self.mp2(f), _A, _B, _C, float(self.n), means)
        return y, means


def _state_scales(y: np.ndarray, omega: float) -> np.ndarray:
    """Typical magnitudes of the state components (scaling of unknowns and residuals)."""
    s = np.ones(y.size)
    amp = max(float(np.max(np.abs(y[[0, 1, 3, 4]]))), 1e-7)  # m
    ang = max(float(np.max(np.abs(y[[2, 5]]))), 1e-7)  # rad
    s[[0, 1, 3, 4]] = amp
    s[[2, 5]] = ang
    s[[8, 9, 11, 12]] = amp * omega
    s[[10, 13]] = ang * omega
    s[6:8] = 1.0
    s[14:16] = 1e-2 * omega
    if y.size > N_MECH:
        s[N_MECH:] = np.maximum(np.abs(y[N_MECH:]), 1e-3 * max(np.max(np.abs(y[N_MECH:])), 1.0))
    return s


def _newton(fun, z0: np.ndarray, zscale: np.ndarray, *, tol: float, max_iter: int
            ) -> tuple[np.ndarray, float, int, bool]:
    """Damped Newton on fun(z) (scaled residual vector) with a forward-difference Jacobian.

    Returns (z, max |residual|, iterations, converged).
    """
    z = np.array(z0, dtype=float)
    r = fun(z)
    norm = float(np.max(np.abs(r)))
    it = 0
    while norm > tol and it < max_iter:
        it += 1
        J = np.empty((r.size, z.size))
        for j in range(z.size):
            dz = FD_STEP * zscale[j]
            zp = z.copy()
            zp[j] += dz
            J[:, j] = (fun(zp) - r) / dz
        try:
            step = -np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            step = -np.linalg.lstsq(J, r, rcond=None)[0]
        lam = 1.0
        while True:
            z_new = z + lam * step
            r_new = fun(z_new)
            n_new = float(np.max(np.abs(r_new)))
            if np.isfinite(n_new) and (n_new < norm or lam < 1e-3):
                break
            lam *= 0.5
        z, r, norm = z_new, r_new, n_new
        if not np.isfinite(norm):
            return z, norm, it, False
    return z, norm, it, bool(norm <= tol)


# ======================================================================================
# Constant-speed (ideal-drive) orbits
# ======================================================================================
def _ideal_orbit(params: Params, omega: float, theta: float, exact_rotation: bool,
                 mount: Mount, steps: int, guess: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray, float, bool]:
    """Periodic body response with both rotors at constant speeds (omega, n omega).

    Returns (y0 (16,), mean drive torques (2,) N*m, residual, converged).
    """
    n = _check_scalar_params(params)
    mach = _Machine(params, (IdealDrive(omega), IdealDrive(n * omega)), exact_rotation,
                    mount, steps)
    T = TWO_PI / omega
    base = np.zeros(N_MECH)
    base[6], base[7], base[14], base[15] = 0.0, -theta, omega, n * omega
    if guess is not None:
        base[_BODY] = guess[_BODY]
    # the scale of the body response: eccentric force over the IB mass, static estimate
    amp = float(params.mo1 + params.mo2) * float(params.r) / float(params.M2)
    sc = _state_scales(np.r_[np.full(6, amp), np.zeros(10)], omega)[_BODY]

    def fun(zs: np.ndarray) -> np.ndarray:
        y0 = base.copy()
        y0[_BODY] = zs * sc
        yT, _ = mach.flow(y0, T, None)
        return (yT[_BODY] - y0[_BODY]) / sc

    z, res, _, ok = _newton(fun, base[_BODY] / sc, np.ones(_BODY.size), tol=NEWTON_TOL,
                            max_iter=MAX_NEWTON)
    y0 = base.copy()
    y0[_BODY] = z * sc
    _, means = mach.flow(y0, T, None)
    return y0, means[:2], res, ok


@dataclass(frozen=True)
class MechanicalCoupling:
    """Mean drive torques with both rotors at exactly constant speeds (ideal drives).

    Attributes
    ----------
    thetas : ndarray (m,)
        Frozen phase differences theta = n phi1 - phi2 [rad].
    speeds : tuple of float
        The constant rotor speeds (omega, n omega) [rad/s].
    torque : ndarray (m, 2)
        Mean torque each drive supplies over one period [N*m]: shaft friction + vibration
        load + the theta-dependent mechanical coupling.
    coupling : ndarray (m, 2)
        torque minus its mean over theta [N*m]: the purely mechanical coupling.
    amplitude : ndarray (2,)
        Half the peak-to-peak of ``coupling`` over the thetas [N*m].
    converged : ndarray of bool (m,)
    residuals : ndarray (m,)
        Largest scaled periodicity residual of each orbit.
    """

    thetas: np.ndarray
    speeds: tuple[float, float]
    torque: np.ndarray
    coupling: np.ndarray
    amplitude: np.ndarray
    converged: np.ndarray
    residuals: np.ndarray


def mechanical_coupling(
    params: Params,
    thetas: Sequence[float] | np.ndarray | None = None,
    speeds: tuple[float, float] | float | None = None,
    *,
    exact_rotation: bool = True,
    mount: Mount = "paper",
    steps: int = STEPS_PER_PERIOD,
) -> MechanicalCoupling:
    """Averaged torques at prescribed constant speeds and frozen phase difference theta.

    The rotors turn at exactly omega and n omega (``speeds`` = omega, or the pair
    (omega, n omega); default params.wm), phi1 = omega t, phi2 = n omega t - theta; the
    bodies' periodic response (Eq. 6 with T, V, D of Eq. 5, no truncation) is found by
    shooting and the torque each ideal drive must supply (``machine_rhs``'s constraint
    torque) is averaged over one period.  The theta-dependent part is the purely
    mechanical coupling, without any speed ripple (the eps expansion behind Eq. 20 gets
    its coupling from the ripple).
    """
    n = _check_scalar_params(params)
    if speeds is None:
        omega = float(params.wm)
    elif np.ndim(speeds) == 0:
        omega = float(speeds)  # type: ignore[arg-type]
    else:
        w1, w2 = (float(s) for s in speeds)  # type: ignore[union-attr]
        if abs(w2 - n * w1) > 1e-9 * w2:
            raise AveragingError(
                f"speeds = ({w1!r}, {w2!r}): must be (omega, n omega) with n = {n} for a "
                "periodic steady state (unit: rad/s)", field_name="speeds")
        omega = w1
    if not omega > 0:
        raise AveragingError(f"speeds = {omega!r}: must be > 0 (unit: rad/s)",
                             field_name="speeds")
    th = _theta_grid(thetas)
    torque = np.full((th.size, 2), np.nan)
    conv = np.zeros(th.size, dtype=bool)
    res = np.full(th.size, np.nan)
    guess = None
    for k, t in enumerate(th):
        y0, mte, r, ok = _ideal_orbit(params, omega, float(t), exact_rotation, mount, steps,
                                      guess)
        torque[k], conv[k], res[k] = mte, ok, r
        if ok:
            guess = y0
    good = conv & np.all(np.isfinite(torque), axis=1)
    mean = np.mean(torque[good], axis=0) if good.any() else np.full(2, np.nan)
    coup = torque - mean
    amp = (0.5 * (np.max(coup[good], axis=0) - np.min(coup[good], axis=0)) if good.any()
           else np.full(2, np.nan))
    return MechanicalCoupling(th, (omega, n * omega), torque, coup, amp, conv, res)


def _theta_grid(thetas: Any) -> np.ndarray:
    if thetas is None:
        return np.linspace(0.0, TWO_PI, DEFAULT_N_THETA, endpoint=False)
    th = np.atleast_1d(np.asarray(thetas, dtype=float))
    if th.ndim != 1 or th.size == 0 or not np.all(np.isfinite(th)):
        raise AveragingError(f"thetas = {thetas!r}: expected a 1-D array of finite angles "
                             "(unit: rad)", field_name="thetas")
    return th


# ======================================================================================
# Full electromechanical orbits
# ======================================================================================
@dataclass(frozen=True)
class PeriodicOrbit:
    """Periodic steady state of the whole machine at a frozen phase difference theta.

    Attributes
    ----------
    theta : float
        n phi1(0) - phi2(0) [rad].
    state : ndarray
        y(0) = [q (8), qdot (8), motor-1 states, motor-2 states] with phi1(0) = 0,
        phi2(0) = -theta.
    period : float
        T [s]; omega1 = 2 pi / T is rotor 1's mean speed.
    f_supply2 : float
        Supply frequency of motor 2 that holds theta [Hz].
    mean_torque : ndarray (2,)
        Motor torques averaged over the period [N*m].
    converged : bool
    residual : float
        Largest scaled periodicity residual (scales of ``_state_scales``).
    iterations : int
    theta_mean : float
        Mean of n phi1(t) - phi2(t) over the period [rad]: with the rotors' speed ripple
        it differs slightly from theta (the value at t = 0); it is the phase difference
        a simulation reports for a locked state and the slow phase of Eq. 8.
    """

    theta: float
    state: np.ndarray = field(repr=False)
    period: float
    f_supply2: float
    mean_torque: np.ndarray
    converged: bool
    residual: float
    iterations: int
    theta_mean: float = float("nan")

    @property
    def omega1(self) -> float:
        """Mean speed of rotor 1, 2 pi / T [rad/s]."""
        return TWO_PI / self.period


def auto_steps(params: Params, motors: tuple[Any, Any]) -> int:
    """Fixed steps per period: STEPS_PER_PERIOD, doubled until h * rate <= 0.4.

    rate is the fastest decay of the rotor-motor subsystem, |dT/d omega| / Jo_i of each
    motor's static curve at its rated (Kloss) or synchronous-minus-1 % (d-q) speed, and
    the d-q electrical eigenvalues; h = T / steps with T = 2 pi / wm.  (A Kloss rotor pole
    of -1.5e3 1/s, as for fig8 with the bare blocks, needs 512 steps: at 256 the orbit's
    return error against an adaptive integrator is 2e-8, at 512 it is 4e-11.)
    """
    rate = 4.0 * float(params.n) * float(params.wm)
    for m, jo in zip(motors, (float(params.Jo1), float(params.Jo2)), strict=True):
        jo += float(getattr(m, "inertia", 0.0))  # the motor's own rotor turns with the EB
        if isinstance(m, KlossMotor):
            rate = max(rate, abs(float(m.torque_slope(m.rated_speed))) / jo)
        elif isinstance(m, DQMotor):
            w = 0.99 * m.synchronous_speed
            rate = max(rate, abs(float(m.torque_slope(w))) / jo,
                       float(np.max(np.abs(m.electrical_eigenvalues(w)))))
    T = TWO_PI / float(params.wm)
    steps = STEPS_PER_PERIOD
    while T * rate / steps > 0.4 and steps < 1 << 16:
        steps *= 2
    return steps


def _check_motors(motors: Any) -> tuple[Any, Any]:
    try:
        pair = tuple(motors)
    except TypeError:
        raise AveragingError(f"motors = {motors!r}: expected a pair (motor1, motor2)",
                             field_name="motors") from None
    if len(pair) != 2:
        raise AveragingError(f"motors: expected a pair, got {len(pair)} items",
                             field_name="motors")
    for m in pair:
        if not isinstance(m, (KlossMotor, DQMotor)):
            raise AveragingError(
                f"motors: {type(m).__name__} is not a KlossMotor or DQMotor (the averaging "
                "needs a torque-speed characteristic; for ideal drives use "
                "mechanical_coupling) (unit: -)", field_name="motors")
    return pair  # type: ignore[return-value]


def _initial_guess(params: Params, motors: tuple[Any, Any], theta: float,
                   exact_rotation: bool, mount: Mount, steps: int
                   ) -> tuple[np.ndarray, float, float]:
    """Constant-speed start: speeds from the motor-1 operating point under the load."""
    n = int(params.n)
    m1, m2 = motors
    omega = float(params.wm)
    y_id = None
    mte = np.zeros(2)
    for _ in range(3):
        y_id, mte, _, _ = _ideal_orbit(params, omega, theta, exact_rotation, mount, steps,
                                       y_id)
        omega = operating_point(m1, float(mte[0])).omega
    y_id, mte, _, _ = _ideal_orbit(params, omega, theta, exact_rotation, mount, steps, y_id)
    w2 = n * omega
    f0 = float(m2.f_supply)

    def g(f: float) -> float:
        return float(detune(m2, f).torque(w2)) - float(mte[1])

    # supply frequency at which motor 2 carries its load at exactly n omega
    lo, hi = 0.98 * f0, 1.02 * f0
    try:
        f2 = optimize.brentq(g, lo, hi, xtol=1e-13)
    except ValueError:
        f2 = f0
    y0 = np.concatenate([y_id, m1.initial_states(omega),
                         detune(m2, f2).initial_states(w2)])
    y0[14], y0[15] = omega, w2
    # Warm-up: the rotors' speed ripple (and the motors' electrical states) settle within a
    # few periods on top of the constant-speed body response; then move to the next
    # instant with phi1 = 0 (mod 2 pi) and put theta back.
    mach = _Machine(params, motors, exact_rotation, mount, steps)
    T = TWO_PI / omega
    y = y0
    for _ in range(WARMUP_PERIODS):
        y_new, _ = mach.flow(y, T, f2)
        if not np.all(np.isfinite(y_new)):
            break
        y = y_new
        y[6] -= TWO_PI
        y[7] -= TWO_PI * n
        dt = -y[6] / y[14]
        if abs(dt) < 0.25 * T:
            y, _ = mach.flow(y, dt, f2)
        y[6] = 0.0
    y[7] = -theta
    return y, T, f2


def _solve_orbit(params: Params, pair: tuple[Any, Any], theta: float, y0: np.ndarray,
                 T0: float, f0: float, exact_rotation: bool, mount: Mount, steps: int,
                 tol: float, max_iter: int, *, fixed_f: bool = False,
                 mean_phase: bool = False, theta0: float | None = None) -> PeriodicOrbit:
    """Newton on the shooting equations from the start (y0, T0, f0) (module docstring).

    Default: theta(0) = theta imposed, unknowns y(0) without phases, T, f.
    ``mean_phase``: the period mean of n phi1 - phi2 is imposed to equal theta (one more
    equation) and theta(0) is one more unknown, started at ``theta0``.
    ``fixed_f``: motor 2's supply frequency is held at f0 and theta(0) is the unknown
    instead of f (the locked orbit at a given supply, started from theta(0) = theta).
    """
    mach = _Machine(params, pair, exact_rotation, mount, steps)
    n = mach.n
    th0 = float(theta if theta0 is None else theta0)
    y0 = np.array(y0, dtype=float)
    y0[6], y0[7] = 0.0, -th0
    free = np.r_[0:6, 8:mach.size]
    nf = free.size
    s = _state_scales(y0, TWO_PI / T0)
    # f scale: the supply-frequency change that moves rotor 2's speed by its scale within
    # one period (through motor 2's torque per Hz), so that finite differences in f are
    # neither lost in round-off nor nonlinear, whatever the motor's size
    try:
        tph = abs(torque_per_hz(pair[1], float(y0[15]), f0))
    except ValueError:
        tph = 0.0
    f_scale = min(s[15] * float(params.Jo2) / (T0 * tph) if tph > 0 else 1e-3 * f0, 1e-2 * f0)
    if fixed_f:
        zscale = np.r_[s[free], 1e-3 * T0, 1e-3]
    elif mean_phase:
        zscale = np.r_[s[free], 1e-3 * T0, f_scale, 1e-3]
    else:
        zscale = np.r_[s[free], 1e-3 * T0, f_scale]
    shift = np.zeros(mach.size)
    shift[6], shift[7] = TWO_PI, TWO_PI * n
    base = y0.copy()

    def unpack(zs: np.ndarray) -> tuple[np.ndarray, float, float]:
        z = zs * zscale
        y = base.copy()
        y[free] = z[:nf]
        T = z[nf]
        if fixed_f:
            y[7] = -z[nf + 1]
            return y, T, f0
        if mean_phase:
            y[7] = -z[nf + 2]
        return y, T, z[nf + 1]

    size = mach.size + (1 if mean_phase and not fixed_f else 0)

    def fun(zs: np.ndarray) -> np.ndarray:
        y, T, f = unpack(zs)
        if not (T > 0 and f > 0):
            return np.full(size, np.inf)
        try:
            yT, means = mach.flow(y, T, f)
        except ValueError:  # a detuned motor model that is invalid (e.g. Kloss rated slip)
            return np.full(size, np.inf)
        r = (yT - y - shift) / s
        if size > mach.size:
            r = np.r_[r, means[2] - theta]
        return r

    if fixed_f:
        z0 = np.r_[y0[free], T0, th0]
    elif mean_phase:
        z0 = np.r_[y0[free], T0, f0, th0]
    else:
        z0 = np.r_[y0[free], T0, f0]
    z, res, it, ok = _newton(fun, z0 / zscale, np.ones(z0.size), tol=tol, max_iter=max_iter)
    y, T, f = unpack(z)
    means = np.full(3, np.nan)
    if T > 0 and f > 0 and np.isfinite(res):
        try:
            _, means = mach.flow(y, T, f)
        except ValueError:
            ok = False
    return PeriodicOrbit(float(-y[7]), y, float(T), float(f), np.asarray(means[:2]),
                         bool(ok), float(res), int(it), float(means[2]))


def floquet_multipliers(
    params: Params,
    orbit: PeriodicOrbit,
    *,
    motors: tuple[Any, Any],
    exact_rotation: bool = True,
    mount: Mount = "paper",
    steps: int | None = None,
) -> np.ndarray:
    """Floquet multipliers of ``orbit`` as an orbit of the machine at its supply frequency.

    Eigenvalues of the monodromy matrix d y(T) / d y(0) (all states, phases included,
    motor 2 at orbit.f_supply2), by forward differences of the period map in scaled
    variables, sorted by decreasing modulus.  One multiplier is 1 (the system is
    autonomous: a shift along the orbit); the slow phase mode of the Adler picture is the
    real one near 1; the orbit is asymptotically stable when all others lie inside the
    unit circle.  (Floquet theory, e.g. Hairer-Norsett-Wanner, *Solving ODEs I*,
    Sec. I.16; Guckenheimer-Holmes, Sec. 1.5.)
    """
    pair = _check_motors(motors)
    steps = auto_steps(params, pair) if steps is None else int(steps)
    mach = _Machine(params, pair, exact_rotation, mount, steps)
    y0 = np.asarray(orbit.state, dtype=float)
    s = _state_scales(y0, orbit.omega1)
    base, _ = mach.flow(y0, orbit.period, orbit.f_supply2)
    M = np.empty((mach.size, mach.size))
    for j in range(mach.size):
        yp = y0.copy()
        yp[j] += FD_STEP * s[j]
        yT, _ = mach.flow(yp, orbit.period, orbit.f_supply2)
        M[:, j] = (yT - base) / (FD_STEP * s[j]) * s[j] / s
    ev = np.linalg.eigvals(M)
    return ev[np.argsort(-np.abs(ev))]


def _nontrivial_max(ev: np.ndarray) -> float:
    """Largest |multiplier| after removing the one nearest to 1 (the trivial one)."""
    if ev.size == 0 or not np.all(np.isfinite(ev)):
        return float("nan")
    k = int(np.argmin(np.abs(ev - 1.0)))
    rest = np.delete(ev, k)
    return float(np.max(np.abs(rest))) if rest.size else float("nan")


def _homotopy_start(params: Params, pair: tuple[Any, Any], theta: float,
                    exact_rotation: bool, mount: Mount, steps: int, tol: float,
                    max_iter: int, mean_phase: bool) -> PeriodicOrbit:
    """First orbit by continuation in an added rotor inertia, large to zero.

    With a large extra inertia on both rotors their speed ripple vanishes and the
    constant-speed solution is an excellent start; the extra inertia is then removed in
    geometric steps (halved again where Newton fails), each orbit starting the next.
    """
    extra = HOMOTOPY_INERTIA * max(float(params.Jo1), float(params.Jo2))
    fracs = [1.0, 0.3, 0.1, 0.03, 0.01, 3e-3, 1e-3, 3e-4, 1e-4, 0.0]

    def with_extra(frac: float) -> Params:
        return params.replace(jo1=float(params.jo1) + frac * extra,
                              jo2=float(params.jo2) + frac * extra)

    y0, T0, f0 = _initial_guess(with_extra(1.0), pair, theta, exact_rotation, mount, steps)
    orbit = _solve_orbit(with_extra(1.0), pair, theta, y0, T0, f0, exact_rotation, mount,
                         steps, tol, max_iter, mean_phase=mean_phase)
    if not orbit.converged:
        return orbit
    done = 1.0
    queue = fracs[1:]
    while queue:
        frac = queue[0]
        trial = _solve_orbit(with_extra(frac), pair, theta, orbit.state, orbit.period,
                             orbit.f_supply2, exact_rotation, mount, steps, tol, max_iter,
                             mean_phase=mean_phase, theta0=orbit.theta)
        if trial.converged:
            orbit, done = trial, frac
            queue.pop(0)
            continue
        mid = math.sqrt(done * frac) if frac > 0 else 0.5 * done
        if done - mid < 1e-9 or len(queue) > 40:
            return trial
        queue.insert(0, mid)
    return orbit


def periodic_orbit(
    params: Params,
    *,
    motors: tuple[Any, Any],
    theta: float,
    guess: PeriodicOrbit | None = None,
    phase: str = "mean",
    exact_rotation: bool = True,
    mount: Mount = "paper",
    steps: int | None = None,
    tol: float = NEWTON_TOL,
    max_iter: int = MAX_NEWTON,
) -> PeriodicOrbit:
    """Periodic orbit of the whole machine with theta = n phi1 - phi2 frozen (shooting).

    Unknowns y(0) without phi1 (phi1(0) = 0), the period T and motor 2's supply
    frequency; conditions y(T) = y(0) + (2 pi, 2 n pi) on the phases (module docstring;
    Eq. 6 of the paper with T, V, D of Eq. 5, no truncation).  ``phase="mean"``
    (default): the period mean of n phi1 - phi2 is held at theta (the slow phase of Eq. 8;
    phi2(0) is one more unknown); ``phase="initial"``: phi2(0) = -theta is imposed.  The
    mean is the better parameter: with a large speed ripple theta(0) can turn back along
    the family of orbits (a fold, seen at fig8 with the bare blocks), the mean does not.
    ``guess`` (an orbit at a nearby theta) starts Newton there; otherwise a continuation
    from a large added rotor inertia (constant speeds) down to the true inertia does.  A
    failed Newton is reported in ``converged``/``residual``, never raised.
    """
    pair = _check_motors(motors)
    _check_scalar_params(params)
    if phase not in ("mean", "initial"):
        raise AveragingError(f"phase = {phase!r}: expected 'mean' or 'initial' (unit: -)",
                             field_name="phase")
    mean = phase == "mean"
    steps = auto_steps(params, pair) if steps is None else int(steps)
    if guess is None:
        return _homotopy_start(params, pair, float(theta), exact_rotation, mount, steps,
                               tol, max_iter, mean)
    th0 = guess.theta + _wrap_pi(float(theta) - guess.theta_mean) if mean else None
    return _solve_orbit(params, pair, float(theta), guess.state, guess.period,
                        guess.f_supply2, exact_rotation, mount, steps, tol, max_iter,
                        mean_phase=mean, theta0=th0)


def _wrap_pi(a: float) -> float:
    return float(np.angle(np.exp(1j * a)))


# ======================================================================================
# The curve f(theta) and the slow phase dynamics
# ======================================================================================
@dataclass(frozen=True)
class AveragingResult:
    """Slow phase dynamics of the full model from periodic orbits at frozen theta.

    Attributes
    ----------
    thetas : ndarray (m,)
        Imposed (frozen) phase differences [rad] (ascending): the period means of
        n phi1 - phi2 with phase="mean" (default), n phi1(0) - phi2(0) with "initial".
    theta_mean : ndarray (m,)
        Period means of n phi1 - phi2 on each orbit [rad, in [0, 2 pi)]; the curve and
        every phase difference below (theta_center, theta_stable, locked_theta) use this
        abscissa, which is what a simulation reports for a locked state.
    f_supply2 : ndarray (m,)
        Supply frequency of motor 2 that holds each theta [Hz] (NaN where not converged).
    period : ndarray (m,)
        Period T of each orbit [s] (rotor 1 mean speed 2 pi / T).
    mean_torque : ndarray (m, 2)
        Mean motor torques on the orbits [N*m].
    converged : ndarray of bool (m,)
    residuals : ndarray (m,)
        Largest scaled periodicity residual of each orbit.
    f_nominal : float
        Motor 2's own supply frequency [Hz] (the crossings of the curve with it are the
        locked states at that supply).
    locked_range : tuple of float
        (min, max) of the curve [Hz]: the predicted locking range of motor 2's supply
        frequency (from a Fourier fit through the converged points).
    theta_center : float
        theta on the falling branch where the curve is at the centre of the range [rad]:
        the stable phase difference with balanced motors (the SPD).
    theta_stable, theta_unstable : ndarray
        Crossings of the curve with f_nominal where it falls (stable) / rises (unstable)
        [rad, in [0, 2 pi)]; empty when f_nominal lies outside the locking range.
    torque_per_hz : float
        d T_m2 / d f of motor 2's steady-state curve at the operating point [N*m/Hz].
    torque_amplitude : float
        Half-width of the range times torque_per_hz [N*m]: the amplitude of the
        theta-dependent torque that motor 2 can be detuned by and still be held.
    omega : tuple of float
        Mean speeds (omega1, n omega1) at theta_center [rad/s].
    fourier : ndarray
        Coefficients [a0, a1, b1, a2, b2, ...] of the fit f = a0 + sum a_k cos k theta +
        b_k sin k theta [Hz].
    fit_rms : float
        Root-mean-square misfit of the Fourier fit at the converged points [Hz] (small
        next to the half-width for a trustworthy range; a curve with sharp features, as
        at fig8 with the bare blocks, needs more points).
    orbits : tuple of PeriodicOrbit
        The orbits themselves (states for restarts and checks).
    locked_orbits : tuple of PeriodicOrbit
        For each theta_stable: the periodic orbit at exactly f_nominal (Newton with the
        supply held and theta(0) free), i.e. the predicted locked steady state.
    locked_multiplier : ndarray
        For each of them the largest nontrivial Floquet multiplier modulus
        (:func:`floquet_multipliers`): < 1 means the locked state is dynamically stable
        in the full model, not only on the slow phase direction of the Adler picture.
        NaN where the orbit did not converge.
    """

    thetas: np.ndarray
    theta_mean: np.ndarray
    f_supply2: np.ndarray
    period: np.ndarray
    mean_torque: np.ndarray
    converged: np.ndarray
    residuals: np.ndarray
    f_nominal: float
    locked_range: tuple[float, float]
    theta_center: float
    theta_stable: np.ndarray
    theta_unstable: np.ndarray
    torque_per_hz: float
    torque_amplitude: float
    omega: tuple[float, float]
    fourier: np.ndarray
    orbits: tuple[PeriodicOrbit, ...] = field(repr=False)
    fit_rms: float = float("nan")
    locked_orbits: tuple[PeriodicOrbit, ...] = field(default=(), repr=False)
    locked_multiplier: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def half_width(self) -> float:
        """Half-width of the locking range [Hz]."""
        return 0.5 * (self.locked_range[1] - self.locked_range[0])

    @property
    def center(self) -> float:
        """Centre of the locking range [Hz]."""
        return 0.5 * (self.locked_range[0] + self.locked_range[1])

    def curve(self, theta: Any) -> np.ndarray:
        """The Fourier fit of f_supply2(theta) [Hz] at ``theta`` [rad]."""
        return _fourier_eval(self.fourier, np.asarray(theta, dtype=float))

    def locked_theta(self, f_supply2: float) -> float:
        """Stable locked theta [rad, in [0, 2 pi)] at motor-2 supply ``f_supply2`` [Hz].

        The crossing of the fitted curve with f_supply2 on its falling branch (Adler
        picture, module docstring); NaN outside the locking range.  With several falling
        crossings (a curve with strong harmonics) the one nearest to theta_center.
        """
        if not np.all(np.isfinite(self.fourier)):
            return float("nan")
        cross = _curve_roots(self.fourier, float(f_supply2))
        cross = cross[_fourier_eval(self.fourier, cross, derivative=True) < 0]
        if cross.size == 0:
            return float("nan")
        d = np.abs(np.angle(np.exp(1j * (cross - self.theta_center))))
        return float(cross[int(np.argmin(d))])

    def slope(self, theta: Any) -> np.ndarray:
        """d f_supply2 / d theta of the fit [Hz/rad] (< 0: stable branch)."""
        return _fourier_eval(self.fourier, np.asarray(theta, dtype=float), derivative=True)


def _fourier_fit(theta: np.ndarray, f: np.ndarray, k_max: int) -> np.ndarray:
    cols = [np.ones_like(theta)]
    for k in range(1, k_max + 1):
        cols += [np.cos(k * theta), np.sin(k * theta)]
    M = np.stack(cols, axis=1)
    return np.linalg.lstsq(M, f, rcond=None)[0]


def _fourier_eval(c: np.ndarray, theta: np.ndarray, derivative: bool = False) -> np.ndarray:
    k_max = (c.size - 1) // 2
    out = np.zeros_like(theta) if derivative else np.full_like(theta, c[0])
    for k in range(1, k_max + 1):
        a, b = c[2 * k - 1], c[2 * k]
        if derivative:
            out = out + k * (-a * np.sin(k * theta) + b * np.cos(k * theta))
        else:
            out = out + a * np.cos(k * theta) + b * np.sin(k * theta)
    return out


def _curve_roots(c: np.ndarray, level: float, n_dense: int = 4096) -> np.ndarray:
    """All theta in [0, 2 pi) with fit(theta) = level (sign changes refined by brentq)."""
    th = np.linspace(0.0, TWO_PI, n_dense + 1)
    g = _fourier_eval(c, th) - level
    roots = []
    for i in range(n_dense):
        if g[i] == 0.0:
            roots.append(th[i])
        elif g[i] * g[i + 1] < 0.0:
            roots.append(optimize.brentq(lambda t: float(_fourier_eval(c, np.array(t)) - level),
                                         th[i], th[i + 1], xtol=1e-14))
    return np.array(roots) % TWO_PI


def _extrema(c: np.ndarray) -> tuple[float, float, float, float]:
    """(theta_min, f_min, theta_max, f_max) of the Fourier fit."""
    th = np.linspace(0.0, TWO_PI, 4097)[:-1]
    f = _fourier_eval(c, th)
    out = []
    for k, sign in ((int(np.argmin(f)), 1.0), (int(np.argmax(f)), -1.0)):
        d = TWO_PI / th.size
        r = optimize.minimize_scalar(lambda t, sg=sign: sg * float(_fourier_eval(c, np.array(t))),
                                     bounds=(th[k] - d, th[k] + d), method="bounded",
                                     options={"xatol": 1e-12})
        out += [float(r.x % TWO_PI), float(_fourier_eval(c, np.array(r.x)))]
    return out[0], out[1], out[2], out[3]


def averaged_phase_dynamics(
    params: Params,
    *,
    motors: tuple[Any, Any],
    thetas: Sequence[float] | np.ndarray | None = None,
    exact_rotation: bool = True,
    mount: Mount = "paper",
    steps: int | None = None,
    harmonics: int | None = None,
    tol: float = NEWTON_TOL,
    check_stability: bool = True,
    phase: str = "mean",
) -> AveragingResult:
    """Numerical averaging: the curve f_supply2(theta) and what follows from it.

    For every frozen theta (default: 36 points on [0, 2 pi)) the periodic orbit of the
    whole machine is found (:func:`periodic_orbit`, continuation in theta from the
    first); a Fourier series with ``harmonics`` harmonics (default: a third of the
    number of points, at most 12) is fitted through the
    converged points; its extrema give the locking range, its crossings with motor 2's
    own supply frequency the locked states (stable where the curve falls, module
    docstring), the falling-branch theta at the centre of the range theta_c.  This is
    the averaged Eq. 20-21 of the paper (synchronization condition and Eq. 27 stability)
    without the eps truncation and with the motors' characteristics.  Failed points are
    recorded (``converged`` False, NaN), not fatal.  ``check_stability``: also solve the
    locked orbits at the nominal supply and their Floquet multipliers.  ``phase``: the
    frozen theta is the period mean of n phi1 - phi2 ("mean", default) or its value at
    t = 0 ("initial"), see :func:`periodic_orbit`.
    """
    pair = _check_motors(motors)
    n = _check_scalar_params(params)
    steps = auto_steps(params, pair) if steps is None else int(steps)
    th = np.sort(np.mod(_theta_grid(thetas), TWO_PI))
    if harmonics is None:
        harmonics = max(1, min(12, (th.size - 1) // 3))
    if th.size < 2 * harmonics + 1:
        raise AveragingError(
            f"thetas: {th.size} points cannot carry a fit with {harmonics} harmonics "
            f"(need >= {2 * harmonics + 1}) (unit: 1)", field_name="thetas")
    orbits: list[PeriodicOrbit] = []
    prev: PeriodicOrbit | None = None
    def step_to(start: PeriodicOrbit, target: float, depth: int) -> PeriodicOrbit:
        # continuation with the step halved where Newton fails (up to 2^depth sub-steps)
        orb = periodic_orbit(params, motors=pair, theta=target, guess=start, phase=phase,
                             exact_rotation=exact_rotation, mount=mount, steps=steps, tol=tol)
        if orb.converged or depth == 0:
            return orb
        here = start.theta_mean if phase == "mean" else start.theta
        mid = step_to(start, here + 0.5 * _wrap_pi(target - here), depth - 1)
        if not mid.converged:
            return orb
        return step_to(mid, target, depth - 1)

    for t in th:
        if prev is None:
            orb = periodic_orbit(params, motors=pair, theta=float(t), guess=None,
                                 phase=phase, exact_rotation=exact_rotation, mount=mount,
                                 steps=steps, tol=tol)
        else:
            orb = step_to(prev, float(t), CONTINUATION_DEPTH)
            if not orb.converged:
                orb = periodic_orbit(params, motors=pair, theta=float(t), guess=None,
                                     phase=phase, exact_rotation=exact_rotation, mount=mount,
                                     steps=steps, tol=tol)
        orbits.append(orb)
        if orb.converged:
            prev = orb
    conv = np.array([o.converged for o in orbits])
    f = np.array([o.f_supply2 if o.converged else np.nan for o in orbits])
    T = np.array([o.period if o.converged else np.nan for o in orbits])
    mte = np.array([o.mean_torque if o.converged else np.full(2, np.nan) for o in orbits])
    res = np.array([o.residual for o in orbits])
    # the curve is parameterized by the period-mean phase difference (what a simulation
    # reports for a locked state); it differs from the imposed theta(0) by the ripple
    thm = np.array([np.mod(o.theta_mean, TWO_PI) if o.converged else np.nan
                    for o in orbits])
    f_nom = float(pair[1].f_supply)
    nan = float("nan")
    if conv.sum() < 2 * harmonics + 1:
        return AveragingResult(th, thm, f, T, mte, conv, res, f_nom, (nan, nan), nan,
                               np.array([]), np.array([]), nan, nan, (nan, nan),
                               np.full(2 * harmonics + 1, np.nan), tuple(orbits))
    c = _fourier_fit(thm[conv], f[conv], harmonics)
    fit_rms = float(np.sqrt(np.mean((_fourier_eval(c, thm[conv]) - f[conv]) ** 2)))
    t_min, f_min, t_max, f_max = _extrema(c)
    mid = 0.5 * (f_min + f_max)
    # the falling branch runs from the maximum to the minimum in increasing theta
    cand = _curve_roots(c, mid)
    slopes = _fourier_eval(c, cand, derivative=True)
    falling = cand[slopes < 0]
    theta_c = float(falling[0]) if falling.size else nan
    cross = _curve_roots(c, f_nom)
    sl = _fourier_eval(c, cross, derivative=True)
    stable, unstable = np.sort(cross[sl < 0]), np.sort(cross[sl > 0])
    # operating point at theta_c: the orbit nearest to it
    k = int(np.argmin(np.where(conv, np.abs(np.angle(np.exp(1j * (thm - theta_c)))), np.inf)))
    w1 = TWO_PI / T[k]
    tph = torque_per_hz(pair[1], n * w1, mid)
    amp = 0.5 * (f_max - f_min) * tph
    # the locked states at the nominal supply, and their full stability
    locked, mult = [], []
    if check_stability:
        for ts in stable:
            j = int(np.argmin(np.where(conv, np.abs(np.angle(np.exp(1j * (thm - ts)))),
                                       np.inf)))
            start = orbits[j]
            theta0 = ts - (thm[j] - start.theta)
            lo = _solve_orbit(params, pair, float(theta0), start.state, start.period, f_nom,
                              exact_rotation, mount, steps, tol, MAX_NEWTON, fixed_f=True)
            locked.append(lo)
            mult.append(_nontrivial_max(floquet_multipliers(
                params, lo, motors=pair, exact_rotation=exact_rotation, mount=mount,
                steps=steps)) if lo.converged else float("nan"))
    return AveragingResult(th, thm, f, T, mte, conv, res, f_nom, (f_min, f_max), theta_c,
                           stable, unstable, tph, float(amp), (w1, n * w1), c, tuple(orbits),
                           fit_rms, tuple(locked), np.array(mult, dtype=float))


def orbit_return_error(
    params: Params,
    orbit: PeriodicOrbit,
    *,
    motors: tuple[Any, Any],
    exact_rotation: bool = True,
    mount: Mount = "paper",
    rtol: float = 1e-12,
    atol: float = 1e-14,
) -> float:
    """Relative return error of ``orbit`` over one more period, independent integrator.

    Integrates y(0) -> y(T) with ``scipy.integrate.solve_ivp`` (DOP853, adaptive,
    ``rtol``/``atol``) calling the compiled :func:`machine_rhs`, with motor 2 at the
    orbit's supply frequency, and returns max_j |y_j(T) - y_j(0) - shift_j| / scale_j
    with scale_j = max |y_j| over the period (at least 1e-300; the phases' shift 2 pi,
    2 n pi and scale 2 pi n).
    """
    from scipy.integrate import solve_ivp

    pair = _check_motors(motors)
    mach = _Machine(params, pair, exact_rotation, mount, STEPS_PER_PERIOD)
    mp2 = mach.mp2(orbit.f_supply2)
    dy = np.empty(mach.size)
    te = np.empty(2)

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        machine_rhs(t, y, mach.P, mach.kinds, mach.mp1, mp2, dy, te)
        return dy.copy()

    sol = solve_ivp(fun, (0.0, orbit.period), orbit.state, method="DOP853", rtol=rtol,
                    atol=atol, dense_output=True)
    yT = sol.y[:, -1]
    shift = np.zeros(mach.size)
    shift[6], shift[7] = TWO_PI, TWO_PI * mach.n
    tt = np.linspace(0.0, orbit.period, 257)
    scale = np.max(np.abs(sol.sol(tt)), axis=1)
    scale[6:8] = TWO_PI * mach.n
    scale = np.maximum(scale, 1e-300)
    return float(np.max(np.abs(yT - orbit.state - shift) / scale))
