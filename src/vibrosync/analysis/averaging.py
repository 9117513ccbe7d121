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

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from vibrosync.machine.dynamics import Mount
from vibrosync.theory.params import Params

__all__ = [
    "PeriodicOrbit",
    "AveragingResult",
    "LockingCurve",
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
from vibrosync.analysis.orbits import (
    MechanicalCoupling,
    PeriodicOrbit,
    _nontrivial_max,
    _solve_orbit,
    _theta_grid,
    floquet_multipliers,
    mechanical_coupling,
    orbit_return_error,
    periodic_orbit,
)
from vibrosync.analysis.period_map import (
    CONTINUATION_DEPTH,
    MAX_NEWTON,
    NEWTON_TOL,
    TWO_PI,
    AveragingError,
    _check_motors,
    _check_scalar_params,
    _wrap_pi,
    auto_steps,
    detune,
    torque_per_hz,
)


class LockingCurve:
    """What a fitted locking curve gives (a base of the averaging results): the range's
    half-width and centre and the fit f(theta) and its slope, from ``locked_range`` (Hz) and
    ``fourier`` ([a0, a1, b1, ...] of f = a0 + sum a_k cos k theta + b_k sin k theta)."""

    __slots__ = ()
    locked_range: tuple[float, float]
    fourier: np.ndarray
    theta_center: float

    @property
    def half_width(self) -> float:
        """Half-width of the locking range [Hz]."""
        return 0.5 * (self.locked_range[1] - self.locked_range[0])

    @property
    def center(self) -> float:
        """Centre of the locking range [Hz]."""
        return 0.5 * (self.locked_range[0] + self.locked_range[1])

    def curve(self, theta: Any) -> np.ndarray:
        """The Fourier fit f(theta) [Hz] at ``theta`` [rad]."""
        return _fourier_eval(self.fourier, np.asarray(theta, dtype=float))

    def slope(self, theta: Any) -> np.ndarray:
        """d f / d theta of the fit [Hz/rad] (< 0: the stable branch)."""
        return _fourier_eval(self.fourier, np.asarray(theta, dtype=float), derivative=True)

    def locked_theta(self, f_supply: float) -> float:
        """Stable locked theta [rad, in [0, 2 pi)] with the detuned motor supplied at
        ``f_supply`` [Hz]: the crossing of the fitted curve with f_supply on its falling
        branch (the Adler picture, module docstring); NaN outside the locking range.  With
        several falling crossings (a curve with strong harmonics) the one nearest to
        theta_center."""
        if not np.all(np.isfinite(self.fourier)):
            return float("nan")
        cross = _curve_roots(self.fourier, float(f_supply))
        cross = cross[_fourier_eval(self.fourier, cross, derivative=True) < 0]
        if cross.size == 0:
            return float("nan")
        d = np.abs(np.angle(np.exp(1j * (cross - self.theta_center))))
        return float(cross[int(np.argmin(d))])


@dataclass(frozen=True)
class AveragingResult(LockingCurve):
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
