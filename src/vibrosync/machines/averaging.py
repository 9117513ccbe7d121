"""Numerical averaging of any described machine: the locking curve of two exciters at
integer harmonics, with the motors in the loop (shooting on the generated equations).

The method of :mod:`vibrosync.analysis.averaging` (Hou et al., *Machines* 2025, 13, 534,
Section 5, Eq. 16-27, computed from the full model instead of the eps expansion) for a
machine of :mod:`vibrosync.machines` with two exciters at harmonic numbers n_i, n_j (any
positive integers: 1:1, 1:2, 1:3, 2:3 ...).  Read that module's docstring for the
reasoning; what differs here is the machine (the generated right-hand side of
:mod:`vibrosync.machines.compiled`, any bodies and supports) and the ratio.

Phase difference (convention)
-----------------------------
With p = n_i / g, q = n_j / g (g = gcd(n_i, n_j), the ratio in lowest terms)

    theta = q phi_i - p phi_j,

phi_k the exciter phases of :mod:`vibrosync.machines.description` (measured in each
rotor's own direction of rotation).  In a state where exciter k turns at n_k times a base
speed, theta is constant on average.  For the paper's machine (EB1 at n = 1 = i, EB2 at
n = 3 = j, :func:`vibrosync.machines.paper`) theta = 3 phi1 - phi2, the paper's theta
(Eq. 8); for 1:1 it is phi_i - phi_j.

Method (shooting on frozen phase differences)
---------------------------------------------
The fundamental period of a state at base speed Omega is T = 2 pi / (g Omega): over it
phi_i advances 2 pi p and phi_j 2 pi q.  For each frozen theta the periodic orbit of the
WHOLE machine (every body, both rotors, the motors' electrical states) is found:

* unknowns: y(0) except phi_i (fixed at 0), the period T and the detuning parameter f of
  exciter j's motor (its supply frequency at constant V/f, Hz:
  :func:`vibrosync.analysis.averaging.detune`, the parameter of the existing averaging
  and of :mod:`vibrosync.analysis.locking`: the Kloss curve shifted with the synchronous
  speed, the d-q voltage scaled with f);
* conditions: y(T) = y(0) for every component except phi_i(T) = 2 pi p and
  phi_j(T) = phi_j(0) + 2 pi q, and the period mean of theta equal to the frozen value
  (the mean is what a simulation reports for a locked state; it does not fold back along
  the family of orbits as theta(0) can).

A periodic orbit with that mean phase difference exists only for one f, f(theta): the
curve of detunings that hold each theta.  At motor j's nominal supply f0 the phase
difference drifts unless f(theta) = f0; the locked states are the crossings with f0, the
locking range is [min f, max f].  A higher supply speeds rotor j up, so the drift
d theta/dt = q omega_i - p omega_j falls with f and a crossing is stable where
f'(theta) < 0 (the Adler picture of :mod:`vibrosync.analysis.averaging`, valid while the
speeds relax faster than theta moves; the tests check it against simulation).
theta_c, the stable phase difference with motor j at the centre of the range, is the
falling-branch theta where the curve is at its centre.

Numerics.  One period is integrated with the generated module's own DOP853 stepper
(:func:`vibrosync.machines.compiled.load`: the package's one stepper loop, here with its
``fixed_step`` argument) in a fixed number of steps per period, so that the period map is
a smooth function of (y(0), T, f) and finite differences give a clean Jacobian; the
period means of theta and of the motor torques are the averages of the stepper's samples
at the N step points (the trapezoidal rule on a periodic function, spectrally accurate).
Newton's method (damped, finite-difference Jacobian in scaled variables, the solver of
:mod:`vibrosync.analysis.period_map`) converges to the orbit; continuation in theta starts
each orbit from the previous one; the first orbit starts from the linear steady state of
the bodies with both rotors at constant speeds (:func:`vibrosync.machines.linear.
single_response`), a few periods of warm-up, and if Newton fails there a continuation in
an added rotor inertia, large to zero (as :mod:`vibrosync.analysis.orbits` does).  A
Fourier series through the converged points gives the range, the crossings and theta_c
(the fit of :mod:`vibrosync.analysis.averaging`).

Assumptions: exactly two exciters, each driven by a Kloss or d-q motor (ideal drives and
free rotors have no torque-speed characteristic to be held by); the system is autonomous
(the motor models in their synchronous frames are).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import optimize

from vibrosync._json import ResultMixin, quantity
from vibrosync._numeric import TWO_PI
from vibrosync.analysis.averaging import (
    LockingCurve,
    _curve_roots,
    _extrema,
    _fourier_eval,
    _fourier_fit,
    detune,
    torque_per_hz,
)
from vibrosync.analysis.period_map import (
    HOMOTOPY_INERTIA,
    WARMUP_PERIODS,
    _newton,
    continue_to_zero,
)
from vibrosync.errors import AveragingError
from vibrosync.machine.motors import DQMotor, KlossMotor
from vibrosync.machines.description import Machine
from vibrosync.machines.equations import structure
from vibrosync.machines.linear import linear_model, single_response
from vibrosync.machines.motors import operating_speeds, sized_motors
from vibrosync.machines.simulate import make_run
from vibrosync.machines.sync import vibration_loads

__all__ = ["LockedState", "MachineAveraging", "machine_averaging", "STEPS_PER_PERIOD"]

#: Fixed steps per fundamental period (least; doubled for fast modes, :func:`_auto_steps`),
#: the choice of :data:`vibrosync.analysis.period_map.STEPS_PER_PERIOD`.
STEPS_PER_PERIOD = 256

#: Newton stops when the largest scaled residual is below this.
NEWTON_TOL = 1e-10

MAX_NEWTON = 12

#: Halvings of a failed continuation step in theta before a fresh start is tried.
CONTINUATION_DEPTH = 4

#: Default number of frozen phase differences.
DEFAULT_N_THETA = 24


@dataclass(frozen=True)
class LockedState(ResultMixin):
    """A crossing of the curve f(theta) with motor j's nominal supply frequency."""

    theta: float = quantity("rad", "period-mean phase difference, in [0, 2 pi)")
    stable: bool = quantity("", "the curve falls there (f'(theta) < 0)")
    slope: float = quantity("Hz/rad", "f'(theta) of the fit")


@dataclass(frozen=True)
class MachineAveraging(LockingCurve, ResultMixin):
    """The locking curve of exciter j's motor against exciter i (module docstring)."""

    machine: str = quantity("", "machine name")
    exciters: tuple[str, str] = quantity("", "(i, j): the reference and the detuned exciter")
    harmonics: tuple[int, int] = quantity("1", "(n_i, n_j); theta = q phi_i - p phi_j with "
                                               "(p, q) = (n_i, n_j) / gcd")
    thetas: np.ndarray = quantity("rad", "frozen period means of theta (ascending)")
    f_supply: np.ndarray = quantity("Hz", "supply frequency of exciter j's motor that holds "
                                          "each theta (NaN where not converged)")
    period: np.ndarray = quantity("s", "fundamental period T of each orbit")
    mean_torque: np.ndarray = quantity("N*m", "period-mean motor torques (i, j) on each orbit")
    converged: np.ndarray = quantity("", "Newton converged at each theta")
    residuals: np.ndarray = quantity("1", "largest scaled periodicity residual of each orbit")
    f_nominal: float = quantity("Hz", "exciter j's motor's own supply frequency f0")
    locked_range: tuple[float, float] = quantity("Hz", "(min, max) of the fitted curve: the "
                                                       "supply frequencies that can be held")
    theta_center: float = quantity("rad", "falling-branch theta at the centre of the range")
    locked: tuple[LockedState, ...] = quantity("", "crossings of the curve with f_nominal")
    fourier: np.ndarray = quantity("Hz", "[a0, a1, b1, ...] of f = a0 + sum a_k cos k theta "
                                         "+ b_k sin k theta")
    fit_rms: float = quantity("Hz", "RMS misfit of the Fourier fit at the converged points")
    torque_per_hz: float = quantity("N*m/Hz", "d T_j / d f of motor j's static curve at the "
                                              "operating point")
    steps: int = quantity("1", "fixed integration steps per period")
    orbits: tuple[Any, ...] = quantity("", "the orbits (state, period, f, ...)", in_dict=False,
                                       repr=False)

    @property
    def torque_amplitude(self) -> float:
        """Half-width times torque_per_hz [N*m]: the theta-dependent torque amplitude."""
        return self.half_width * self.torque_per_hz


@dataclass(frozen=True)
class _Orbit:
    theta0: float  # q phi_i(0) - p phi_j(0)
    state: np.ndarray
    period: float
    f: float
    theta_mean: float
    mean_torque: np.ndarray
    converged: bool
    residual: float
    iterations: int


class _Shooter:
    """The machine's compiled module, packed data and the one-period map (internal)."""

    def __init__(self, machine: Machine, motors: tuple[Any, Any], i: int, j: int,
                 exact_rotation: bool, steps: int, extra_inertia: float = 0.0) -> None:
        self.machine, self.motors, self.i, self.j = machine, motors, i, j
        ni, nj = machine.exciters[i].harmonic, machine.exciters[j].harmonic
        g = math.gcd(ni, nj)
        self.p, self.q, self.g = ni // g, nj // g, g
        self.n_q = machine.n_coordinates
        self.nb3 = 3 * len(machine.bodies)
        self.size = 2 * self.n_q + sum(int(m.n_states) for m in motors)
        st = structure(machine, exact_rotation=exact_rotation)
        self.run = make_run(machine, st, motors, extra_inertia=extra_inertia)  # stall off
        inertia = tuple(float(getattr(m, "inertia", 0.0)) + extra_inertia for m in motors)
        self.steps = int(steps)
        self.iphi, self.jphi = self.nb3 + i, self.nb3 + j
        self.iw, self.jw = self.n_q + self.iphi, self.n_q + self.jphi
        self.rotor_inertia = [
            machine.exciters[k].inertia + machine.exciters[k].mass * machine.exciters[k].radius
            ** 2 + inertia[k] for k in (0, 1)]

    def mp(self, f: float) -> np.ndarray:
        MP = self.run.MP.copy()
        row = np.asarray(detune(self.motors[self.j], f).pack(), dtype=np.float64)
        MP[self.j, :] = 0.0
        MP[self.j, :row.size] = row
        return MP

    def flow(self, y0: np.ndarray, T: float, f: float, samples: bool = False
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(y(T), period means [theta, te_0, te_1], samples or None) by ``steps`` fixed
        steps of the generated stepper (NaN when the stepper stops early)."""
        run = self.run
        N = self.steps
        y = np.array(y0, dtype=np.float64)
        t_out = np.arange(N) * (T / N)
        out = np.full((N, self.size + 2), np.nan)
        stats = np.zeros(5, dtype=np.int64)
        status, _, k = run.module.integrate(
            y, 0.0, float(T), float(T), run.P, run.kinds, self.mp(f), 1e-8, 1e-10,
            np.zeros(2), math.inf, float(T) / N, t_out, out, 0, run.limits.copy(),
            np.zeros(4), N + 8, stats)
        if status != 0 or k != N:
            return np.full_like(y, np.nan), np.full(3, np.nan), None
        th = self.q * out[:, self.iphi] - self.p * out[:, self.jphi]
        means = np.array([th.mean(), out[:, self.size].mean(), out[:, self.size + 1].mean()])
        return y, means, (out if samples else None)

    def shift(self) -> np.ndarray:
        s = np.zeros(self.size)
        s[self.iphi], s[self.jphi] = TWO_PI * self.p, TWO_PI * self.q
        return s


def _check(machine: Any, motors: tuple[Any, ...], detuned: Any) -> tuple[int, int]:
    if not isinstance(machine, Machine):
        raise AveragingError(f"machine: expected a Machine, got {type(machine).__name__}",
                             field_name="machine")
    if len(machine.exciters) != 2:
        raise AveragingError(f"machine {machine.name!r}: the averaging needs exactly two "
                             f"exciters, it has {len(machine.exciters)}", field_name="machine")
    if isinstance(detuned, str):
        j = machine.exciter_index(detuned)
    else:
        j = int(detuned)
        if j not in (0, 1):
            raise AveragingError(f"detuned = {detuned!r}: expected an exciter name or 0 / 1",
                                 field_name="detuned")
    for e, m in zip(machine.exciters, motors, strict=True):
        if not isinstance(m, (KlossMotor, DQMotor)):
            raise AveragingError(
                f"exciter {e.name!r}: {type(m).__name__} is not a Kloss or d-q motor (the "
                "averaging needs a torque-speed characteristic) (unit: -)",
                field_name="motors")
    return 1 - j, j


def _auto_steps(machine: Machine, sh: _Shooter, omega_i: float) -> int:
    """STEPS_PER_PERIOD doubled until h * rate <= 0.4, rate the fastest of: 4 x the faster
    exciter's speed, the rotor-motor poles |dT/d omega| / J, the d-q electrical
    eigenvalues, the machine's fastest linear mode (the rule of
    :func:`vibrosync.analysis.period_map.auto_steps`, plus the bodies' modes)."""
    ws = [omega_i * machine.exciters[k].harmonic / machine.exciters[sh.i].harmonic
          for k in (0, 1)]
    rate = 4.0 * max(ws)
    for k, m in enumerate(sh.motors):
        J = sh.rotor_inertia[k]
        if isinstance(m, KlossMotor):
            rate = max(rate, abs(float(m.torque_slope(m.rated_speed))) / J)
        else:
            w = 0.99 * m.synchronous_speed
            rate = max(rate, abs(float(m.torque_slope(w))) / J,
                       float(np.max(np.abs(m.electrical_eigenvalues(w)))))
    lm = linear_model(machine)
    n = lm.M.shape[0]
    Minv = np.linalg.inv(lm.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lm.K, -Minv @ lm.C]])
    rate = max(rate, float(np.max(np.abs(np.linalg.eigvals(A)))))
    T = TWO_PI * sh.p / omega_i
    steps = STEPS_PER_PERIOD
    while T * rate / steps > 0.4 and steps < 1 << 16:
        steps *= 2
    return steps


def _scales(sh: _Shooter, samples: np.ndarray, omega: float) -> np.ndarray:
    """Typical magnitudes of the state components (scaling of unknowns and residuals)."""
    n_q, nb3 = sh.n_q, sh.nb3
    amp = np.max(np.abs(samples[:, :sh.size]), axis=0)
    s = np.ones(sh.size)
    for part in (0, n_q):  # coordinates, then velocities
        for c in range(3):
            idx = np.arange(c, nb3, 3) + part
            top = max(float(np.max(amp[idx], initial=0.0)), 1e-9 * (omega if part else 1.0))
            s[idx] = np.maximum(amp[idx], 1e-3 * top)
    s[nb3:n_q] = 1.0
    s[n_q + nb3:2 * n_q] = 1e-2 * omega
    if sh.size > 2 * n_q:
        el = amp[2 * n_q:]
        s[2 * n_q:] = np.maximum(el, 1e-3 * max(float(np.max(el)), 1.0))
    return s


def _start(sh: _Shooter, theta: float) -> tuple[np.ndarray, float, float, np.ndarray]:
    """(y0, T, f, scales): constant-speed start at theta(0) = theta, then a warm-up."""
    m, e = sh.machine, sh.machine.exciters
    speeds = operating_speeds(m, sh.motors)
    omega_i = float(speeds[sh.i])
    base = omega_i / e[sh.i].harmonic
    w = [base * e[k].harmonic for k in (0, 1)]
    load = float(vibration_loads(m, speed=base, gravity=False)[sh.j])
    mj = sh.motors[sh.j]
    f0 = float(mj.f_supply)
    try:
        f = optimize.brentq(lambda x: float(detune(mj, x).torque(w[sh.j])) - load,
                            0.9 * f0, 1.1 * f0, xtol=1e-13)
    except ValueError:
        f = f0
    phases = [0.0, 0.0]
    phases[sh.j] = -theta / sh.p
    y = np.zeros(sh.size)
    nb3, n_q = sh.nb3, sh.n_q
    for k in (0, 1):
        z = single_response(m, k, w[k], phases[k], gravity=False)
        y[:nb3] += z.real
        y[n_q:n_q + nb3] += (1j * w[k] * z).real
        y[nb3 + k] = phases[k]
        y[n_q + nb3 + k] = w[k]
    off = 2 * n_q
    for k in (0, 1):
        mk = sh.motors[k] if k == sh.i else detune(mj, f)
        ns = int(mk.n_states)
        if ns:
            y[off:off + ns] = np.asarray(mk.initial_states(w[k]))
            off += ns
    T = TWO_PI * sh.p / omega_i
    samples = None
    for _ in range(WARMUP_PERIODS):
        y_new, _, smp = sh.flow(y, T, f, samples=True)
        if not np.all(np.isfinite(y_new)):
            break
        y, samples = y_new - sh.shift(), smp  # phi_i(T) - 2 pi p is small: reset it
        y[sh.iphi] = 0.0
    y[sh.jphi] = -theta / sh.p
    if samples is None:
        _, _, samples = sh.flow(y, T, f, samples=True)
    s = _scales(sh, samples if samples is not None else y[None, :], base * sh.g)
    return y, T, f, s


def _solve(sh: _Shooter, theta: float, y0: np.ndarray, T0: float, f0: float,
           s: np.ndarray, theta0: float, tol: float) -> _Orbit:
    """Newton on the shooting equations (module docstring) from (y0, T0, f0), with the
    period mean of theta held at ``theta`` and theta(0) started at ``theta0``."""
    free = np.array([k for k in range(sh.size) if k not in (sh.iphi, sh.jphi)])
    nf = free.size
    mj = sh.motors[sh.j]
    try:
        tph = abs(torque_per_hz(mj, float(y0[sh.jw]), f0))
    except ValueError:
        tph = 0.0
    Jj = sh.rotor_inertia[sh.j]
    f_scale = min(s[sh.jw] * Jj / (T0 * tph) if tph > 0 else 1e-3 * f0, 1e-2 * f0)
    zscale = np.r_[s[free], 1e-3 * T0, f_scale, 1e-3]
    shift = sh.shift()
    base = np.array(y0, dtype=float)
    base[sh.iphi] = 0.0

    def unpack(zs: np.ndarray) -> tuple[np.ndarray, float, float, float]:
        z = zs * zscale
        y = base.copy()
        y[free] = z[:nf]
        y[sh.jphi] = -z[nf + 2] / sh.p
        return y, float(z[nf]), float(z[nf + 1]), float(z[nf + 2])

    def fun(zs: np.ndarray) -> np.ndarray:
        y, T, f, _ = unpack(zs)
        if not (T > 0 and f > 0):
            return np.full(sh.size + 1, np.inf)
        try:
            yT, means, _ = sh.flow(y, T, f)
        except ValueError:  # a detuned motor model that is invalid
            return np.full(sh.size + 1, np.inf)
        return np.r_[(yT - y - shift) / s, means[0] - theta]

    z0 = np.r_[y0[free], T0, f0, theta0]
    z, res, it, ok = _newton(fun, z0 / zscale, np.ones(z0.size), tol=tol, max_iter=MAX_NEWTON)
    y, T, f, th0 = unpack(z)
    means = np.full(3, np.nan)
    if T > 0 and f > 0 and np.isfinite(res):
        try:
            _, means, _ = sh.flow(y, T, f)
        except ValueError:
            ok = False
    ok = ok and bool(np.all(np.isfinite(means)))
    return _Orbit(th0, y, T, f, float(means[0]), means[1:], bool(ok), float(res), int(it))


def _fresh(sh: _Shooter, theta: float, tol: float, exact_rotation: bool) -> _Orbit:
    """The first orbit: from the constant-speed start, else by continuation in an added
    rotor inertia (large to zero)."""
    y0, T0, f0, s = _start(sh, theta)
    orb = _solve(sh, theta, y0, T0, f0, s, theta, tol)
    if orb.converged:
        return orb
    extra = HOMOTOPY_INERTIA * max(sh.rotor_inertia)

    def at(frac: float) -> _Shooter:
        return _Shooter(sh.machine, sh.motors, sh.i, sh.j, exact_rotation, sh.steps,
                        frac * extra)

    big = at(1.0)
    y0, T0, f0, s = _start(big, theta)
    orb = _solve(big, theta, y0, T0, f0, s, theta, tol)
    if not orb.converged:
        return orb
    return continue_to_zero(
        lambda frac, prev: _solve(at(frac) if frac > 0 else sh, theta, prev.state,
                                  prev.period, prev.f, s, prev.theta0, tol), orb)


def machine_averaging(
    machine: Machine,
    *,
    motors: Any = None,
    detuned: str | int = 1,
    thetas: Sequence[float] | np.ndarray | None = None,
    exact_rotation: bool = True,
    steps: int | None = None,
    harmonics: int | None = None,
    tol: float = NEWTON_TOL,
) -> MachineAveraging:
    """Numerical averaging of ``machine``: the curve f(theta) of the detuned exciter's
    motor and what follows from it (module docstring).

    ``motors``: None (each exciter's own, names sized as by :func:`vibrosync.machines.
    simulate_machine`) or one Kloss or d-q motor per exciter.  ``detuned``: exciter j
    (name or index; default the second); the other is i.  ``thetas``: frozen period means
    of theta = q phi_i - p phi_j (default 24 points on [0, 2 pi)); ``steps``: fixed steps
    per fundamental period (default :func:`_auto_steps`); ``harmonics``: of the Fourier
    fit (default a third of the points, at most 12).  Points where Newton fails are
    recorded (``converged`` False, NaN), not fatal.
    """
    mots = sized_motors(machine) if motors is None else tuple(motors)
    if isinstance(machine, Machine) and len(mots) != len(machine.exciters):
        raise AveragingError(f"motors: expected one per exciter ({len(machine.exciters)}), "
                             f"got {len(mots)}", field_name="motors")
    i, j = _check(machine, mots, detuned)
    pair = (mots[0], mots[1])
    if thetas is None:
        th = np.linspace(0.0, TWO_PI, DEFAULT_N_THETA, endpoint=False)
    else:
        th = np.atleast_1d(np.asarray(thetas, dtype=float))
        if th.ndim != 1 or th.size == 0 or not np.all(np.isfinite(th)):
            raise AveragingError(f"thetas = {thetas!r}: expected a 1-D array of finite angles "
                                 "(unit: rad)", field_name="thetas")
    th = np.sort(np.mod(th, TWO_PI))
    if harmonics is None:
        harmonics = max(1, min(12, (th.size - 1) // 3))
    if th.size < 2 * harmonics + 1:
        raise AveragingError(f"thetas: {th.size} points cannot carry a fit with {harmonics} "
                             f"harmonics (need >= {2 * harmonics + 1}) (unit: 1)",
                             field_name="thetas")
    sh = _Shooter(machine, pair, i, j, exact_rotation, STEPS_PER_PERIOD)
    if steps is None:
        steps = _auto_steps(machine, sh, float(operating_speeds(machine, pair)[i]))
    if int(steps) < 16:
        raise AveragingError(f"steps = {steps!r}: at least 16 steps per period (unit: 1)",
                             field_name="steps")
    sh.steps = int(steps)

    def step_to(start: _Orbit, target: float, depth: int, s: np.ndarray) -> _Orbit:
        # continuation with the step halved where Newton fails (up to 2^depth sub-steps)
        d = float(np.angle(np.exp(1j * (target - start.theta_mean))))
        orb = _solve(sh, start.theta_mean + d, start.state, start.period, start.f, s,
                     start.theta0 + d, tol)
        if orb.converged or depth == 0:
            return orb
        mid = step_to(start, start.theta_mean + 0.5 * d, depth - 1, s)
        if not mid.converged:
            return orb
        return step_to(mid, target, depth - 1, s)

    orbits: list[_Orbit] = []
    prev: _Orbit | None = None
    scales: np.ndarray | None = None
    for t in th:
        orb = None
        if prev is not None and scales is not None:
            orb = step_to(prev, float(t), CONTINUATION_DEPTH, scales)
        if orb is None or not orb.converged:
            orb = _fresh(sh, float(t), tol, exact_rotation)
        orbits.append(orb)
        if orb.converged:
            prev = orb
            _, _, smp = sh.flow(orb.state, orb.period, orb.f, samples=True)
            if smp is not None:
                scales = _scales(sh, smp, TWO_PI / orb.period)
    return _result(machine, pair, i, j, th, orbits, harmonics, sh.steps)


def _result(machine: Machine, pair: tuple[Any, Any], i: int, j: int, th: np.ndarray,
            orbits: list[_Orbit], harmonics: int, steps: int) -> MachineAveraging:
    conv = np.array([o.converged for o in orbits])
    f = np.array([o.f if o.converged else np.nan for o in orbits])
    T = np.array([o.period if o.converged else np.nan for o in orbits])
    mte = np.array([o.mean_torque if o.converged else np.full(2, np.nan) for o in orbits])
    res = np.array([o.residual for o in orbits])
    thm = np.array([np.mod(o.theta_mean, TWO_PI) if o.converged else np.nan for o in orbits])
    # the imposed means: the curve's abscissa (equal to th at convergence)
    f_nom = float(pair[j].f_supply)
    nan = float("nan")
    names = (machine.exciters[i].name, machine.exciters[j].name)
    harm = (machine.exciters[i].harmonic, machine.exciters[j].harmonic)
    common = dict(machine=machine.name, exciters=names, harmonics=harm, thetas=th,
                  f_supply=f, period=T, mean_torque=mte, converged=conv, residuals=res,
                  f_nominal=f_nom, steps=int(steps), orbits=tuple(orbits))
    if conv.sum() < 2 * harmonics + 1:
        return MachineAveraging(**common, locked_range=(nan, nan), theta_center=nan,
                                locked=(), fourier=np.full(2 * harmonics + 1, nan),
                                fit_rms=nan, torque_per_hz=nan)
    c = _fourier_fit(thm[conv], f[conv], harmonics)
    fit_rms = float(np.sqrt(np.mean((_fourier_eval(c, thm[conv]) - f[conv]) ** 2)))
    _, f_min, _, f_max = _extrema(c)
    mid = 0.5 * (f_min + f_max)
    cand = _curve_roots(c, mid)
    falling = cand[_fourier_eval(c, cand, derivative=True) < 0]
    theta_c = float(falling[0]) if falling.size else nan
    cross = np.sort(_curve_roots(c, f_nom))
    sl = _fourier_eval(c, cross, derivative=True)
    locked = tuple(LockedState(float(t), bool(d < 0), float(d))
                   for t, d in zip(cross, sl, strict=True))
    k = int(np.argmin(np.where(conv, np.abs(np.angle(np.exp(1j * (thm - theta_c)))),
                               np.inf))) if np.isfinite(theta_c) else int(np.argmax(conv))
    w_j = TWO_PI * (harm[1] // math.gcd(*harm)) / T[k]  # rotor j's mean speed
    tph = torque_per_hz(pair[j], w_j, mid)
    return MachineAveraging(**common, locked_range=(f_min, f_max), theta_center=theta_c,
                            locked=locked, fourier=c, fit_rms=fit_rms, torque_per_hz=tph)
