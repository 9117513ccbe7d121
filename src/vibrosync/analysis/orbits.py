"""Periodic orbits at a frozen phase difference: constant-speed (mechanical) and with the
motors in the loop, their Floquet multipliers, and an independent check of an orbit.
See :mod:`vibrosync.analysis.averaging` for the method.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from vibrosync.analysis.period_map import (
    _BODY,
    DEFAULT_N_THETA,
    FD_STEP,
    HOMOTOPY_INERTIA,
    MAX_NEWTON,
    NEWTON_TOL,
    STEPS_PER_PERIOD,
    TWO_PI,
    WARMUP_PERIODS,
    AveragingError,
    _check_motors,
    _check_scalar_params,
    _Machine,
    _newton,
    _state_scales,
    _wrap_pi,
    auto_steps,
    continue_to_zero,
    detune,
    torque_per_hz,
)
from vibrosync.machine.dynamics import N_MECH, Mount, machine_rhs
from vibrosync.machine.motors import (
    IdealDrive,
    operating_point,
)
from vibrosync.theory.params import Params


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

    def with_extra(frac: float) -> Params:
        return params.replace(jo1=float(params.jo1) + frac * extra,
                              jo2=float(params.jo2) + frac * extra)

    def solve(frac: float, prev: PeriodicOrbit) -> PeriodicOrbit:
        return _solve_orbit(with_extra(frac), pair, theta, prev.state, prev.period,
                            prev.f_supply2, exact_rotation, mount, steps, tol, max_iter,
                            mean_phase=mean_phase, theta0=prev.theta)

    y0, T0, f0 = _initial_guess(with_extra(1.0), pair, theta, exact_rotation, mount, steps)
    orbit = _solve_orbit(with_extra(1.0), pair, theta, y0, T0, f0, exact_rotation, mount,
                         steps, tol, max_iter, mean_phase=mean_phase)
    if not orbit.converged:
        return orbit
    return continue_to_zero(solve, orbit)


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
