"""The one-period map of the whole electromechanical model (the engine of the averaging).

Fixed-step DOP853 (the tableau and stage kernel of :mod:`vibrosync.integrate`) over one
fundamental period with the machine's compiled right-hand side and the motors in the
loop, the period means of the drive torques and of theta integrated with the same stages,
and the damped Newton method on it.  See :mod:`vibrosync.analysis.averaging` for the
method.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from vibrosync._numeric import TWO_PI
from vibrosync.errors import AveragingError, ParameterError
from vibrosync.integrate.kernel import combine, stage_state
from vibrosync.integrate.tableau import DOP853 as _TAB
from vibrosync.machine.dynamics import IDX_PHI, N_MECH, Mount, machine_rhs, pack_params
from vibrosync.machine.motors import (
    DQMotor,
    KlossMotor,
    with_supply_frequency,
)
from vibrosync.theory.params import Params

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

#: The fractions of that extra inertia the continuation steps through, large to zero.
HOMOTOPY_FRACTIONS = (0.3, 0.1, 0.03, 0.01, 3e-3, 1e-3, 3e-4, 1e-4, 0.0)


# The DOP853 tableau (vibrosync.integrate.tableau): the 12 stages of the 8th-order solution.
_A = np.ascontiguousarray(_TAB.A[:12, :12])


_B = np.ascontiguousarray(_TAB.B)


_C = np.ascontiguousarray(_TAB.C[:12])


_BODY = np.array([0, 1, 2, 3, 4, 5, 8, 9, 10, 11, 12, 13])  # body states in y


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


def continue_to_zero(solve: Any, first: Any,
                     fractions: tuple[float, ...] = HOMOTOPY_FRACTIONS) -> Any:
    """Continuation of a converged orbit ``first`` (at fraction 1) down to fraction 0.

    ``solve(frac, previous)`` solves at ``frac`` starting from ``previous`` and returns an
    orbit with a ``converged`` flag.  A step that fails is halved geometrically (towards
    the last converged fraction) and tried again; when the steps become too small
    (< 1e-9) or too many, the failed orbit is returned.  Returns the orbit at 0.
    """
    orbit, done, queue = first, 1.0, list(fractions)
    while queue:
        frac = queue[0]
        trial = solve(frac, orbit)
        if trial.converged:
            orbit, done = trial, frac
            queue.pop(0)
            continue
        mid = math.sqrt(done * frac) if frac > 0 else 0.5 * done
        if done - mid < 1e-9 or len(queue) > 40:
            return trial
        queue.insert(0, mid)
    return orbit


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


def _wrap_pi(a: float) -> float:
    return float(np.angle(np.exp(1j * a)))

