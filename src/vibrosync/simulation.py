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
step-size controller and 7th-order dense output for the samples (:mod:`vibrosync._dop853`);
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
not captured below the psi resonance near fig8's operating point (MODEL.md).  A rotor with
an :class:`~vibrosync.motors.IdealDrive` turns at its prescribed constant speed; the
dataset's Te then is the torque the drive must supply.  :class:`FreeRotor` applies no
torque at all.

Failures
--------
A run never passes NaNs on silently: non-finite states, a diverging run (a body moving
more than :data:`MAX_DISPLACEMENT` or swinging more than :data:`MAX_SWING`, or the step
size collapsing), a stalled motor (a motor-driven rotor that has reached 10 % of its
synchronous speed dropping below 2 %, or turning backwards faster than 2 %) and an
exhausted step budget end the run with ``status`` ("nonfinite", "diverged", "stalled";
"diverged" also for a collapsed step or exhausted step budget, see ``message``) and
``t_fail``; the data are kept up to the last good sample.  :meth:`SimulationResult.check`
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
from vibrosync._io import atomic_write_bytes
from vibrosync.dynamics import (
    COORDINATES,
    KIND_FREE,
    N_MECH,
    STATE_NAMES,
    Mount,
    check_mechanics,
    numpy_model,
    pack_params,
)
from vibrosync.errors import ParameterError, SimulationError
from vibrosync.params import Params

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
    "resolve_motors",
    "load_torques",
    "linear_steady_state",
    "operating_speeds",
    "DRIFT_TOL",
    "SWING_TOL",
    "SUMMARY_WINDOW",
    "MAX_DISPLACEMENT",
    "MAX_SWING",
]

#: Lock criterion: |drift| of theta (slope of a linear fit over the window) below this,
#: rad/s.  0.01 rad/s is one phase slip per 630 s; over a 5 s window theta moves 0.05 rad.
DRIFT_TOL = 0.01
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
#: Stall detection, fractions of the synchronous speed (module docstring).
STALL_ARM, STALL_BELOW = 0.10, 0.02
#: Step budget of one run of the compiled backend.
MAX_STEPS = 50_000_000

_STATUS = {0: "ok", 1: "nonfinite", 2: "diverged", 3: "diverged", 4: "stalled", 5: "diverged"}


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


def default_motors(
    params: Params, kind: str = "kloss", *, breakdown_ratio: float | None = None,
    speed_ratio: int | None = None,
) -> tuple[Any, Any]:
    """Table 2 motors of ``kind`` ("kloss", "dq", "ideal") sized to :func:`load_torques`.

    The rated torque equals the load at (wm, n wm), so each motor carries it at its rated
    speed (:func:`vibrosync.motors.size_rated_torque` with the rated slip).  "ideal" gives
    ideal drives at the Table 2 rated speeds.  ``speed_ratio`` (default None: Table 2's
    motor 2, 1410 r/min, whatever params.n is) is passed to
    :func:`vibrosync.motors.table2_motors`: ``speed_ratio=params.n`` gives motor 2 at n
    times motor 1's speed class (n x 15.8323 Hz, n x 470 r/min), e.g. for the ``n1``,
    ``n2``, ``n4`` presets: ``simulate(p, motors=default_motors(p, speed_ratio=p.n))``.
    """
    if kind == "ideal":
        return _motors.table2_motors(params, kind="ideal", speed_ratio=speed_ratio)
    if kind not in ("kloss", "dq"):
        raise ParameterError(f"motor kind = {kind!r}: expected 'kloss', 'dq' or 'ideal'")
    ratio = _motors.DEFAULT_BREAKDOWN_RATIO if breakdown_ratio is None else breakdown_ratio
    base = _motors.table2_motors(params, kind="kloss", breakdown_ratio=ratio,
                                 speed_ratio=speed_ratio)
    load = load_torques(params)
    rated = tuple(
        float(_motors.size_rated_torque(load[i], rated_slip=base[i].rated_slip,
                                        breakdown_ratio=ratio))
        for i in range(2)
    )
    return _motors.table2_motors(params, kind=kind, rated_torque=rated, breakdown_ratio=ratio,
                                 speed_ratio=speed_ratio)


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
    with light rotors, is not a drift); then theta = c + drift t is fitted by least
    squares; locked when |drift| < drift_tol and max |theta - fit| (``swing``) <
    swing_tol.  theta (rad, in [0, 2 pi)) is the circular mean of theta over the window
    when locked, else None; drift in rad/s.  A drift slower than drift_tol cannot be told
    from a lock in a finite window.
    """

    locked: bool
    theta: float | None
    drift: float
    swing: float
    t0: float
    t1: float
    criterion: str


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
        self, t0: float, t1: float, *, drift_tol: float = DRIFT_TOL, swing_tol: float = SWING_TOL
    ) -> LockResult:
        """Lock detection on theta = n phi1 - phi2 over [t0, t1] (criterion: LockResult)."""
        w = self._window(t0, t1)
        t, th = _period_mean(w["t"].values, w["theta"].values, w["dphi1"].values)
        tc = t - t.mean()
        drift = float(np.dot(tc, th - th.mean()) / np.dot(tc, tc))
        fit = th.mean() + drift * tc
        swing = float(np.max(np.abs(th - fit)))
        locked = abs(drift) < drift_tol and swing < swing_tol
        theta = None
        if locked:
            theta = float(np.arctan2(np.mean(np.sin(th)), np.mean(np.cos(th))) % (2 * np.pi))
        crit = (
            f"linear fit of the period-averaged theta over [{t0:g}, {t1:g}] s: locked if "
            f"|drift| < {drift_tol:g} rad/s and max |theta - fit| < {swing_tol:g} rad"
        )
        return LockResult(bool(locked), theta, drift, swing, float(t0), float(t1), crit)

    def amplitudes(self, t0: float, t1: float) -> SimulatedAmplitudes:
        """Largest |x|, |y|, |psi| of both bodies over [t0, t1] (Section 4.2)."""
        w = self._window(t0, t1)
        vals = [float(np.max(np.abs(w[v].values))) for v in ("x1", "y1", "psi1", "x2", "y2",
                                                             "psi2")]
        return SimulatedAmplitudes(*vals, float(t0), float(t1))

    def trajectory(self, body: int, t0: float, t1: float) -> xr.Dataset:
        """Centroid path (x, y) of body 1 (VB) or 2 (IB) over [t0, t1] (Fig. 8d-e, 9d-e)."""
        if body not in (1, 2):
            raise ParameterError(f"body = {body!r}: expected 1 (VB) or 2 (IB)")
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

    def summary(self) -> dict[str, Any]:
        """JSON-able digest: speeds, lock, theta, drift before/after the first kick.

        Keys: speeds_before, speeds_after ([EB1, EB2], rad/s), locked_before,
        locked_after, theta_before, theta_after (rad in [0, 2 pi) or None when not
        locked), drift_before, drift_after (rad/s), wall_s, n_rhs, n_steps.  A window the
        run did not reach (failed run) gives None values.
        """
        out: dict[str, Any] = {}
        for label, (t0, t1) in zip(("before", "after"), self.windows(), strict=True):
            try:
                sp = self.mean_speeds(t0, t1)
                lk = self.lock(t0, t1)
            except ValueError:
                out[f"speeds_{label}"] = None
                out[f"locked_{label}"] = None
                out[f"theta_{label}"] = None
                out[f"drift_{label}"] = None
                continue
            out[f"speeds_{label}"] = [float(sp[0]), float(sp[1])]
            out[f"locked_{label}"] = bool(lk.locked)
            out[f"theta_{label}"] = lk.theta
            out[f"drift_{label}"] = float(lk.drift)
        keys = ("speeds_before", "speeds_after", "locked_before", "locked_after",
                "theta_before", "theta_after", "drift_before", "drift_after")
        digest = {k: out[k] for k in keys}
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
        # Serialized in memory first, then written atomically: HDF5 writing straight to a
        # file that hits a full disk fails in its close and leaves the library in a state
        # that crashes the interpreter (SIGSEGV) at exit; an in-memory image cannot fail
        # that way, and the plain write of its bytes fails as an ordinary OSError.
        image = bytes(ds.to_netcdf(engine="h5netcdf"))
        atomic_write_bytes(path, image, what="NetCDF file")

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


def operating_speeds(params: Params, motors: tuple[Any, Any]) -> tuple[float, float]:
    """Steady speeds (rad/s) of the rotors: where each motor's steady torque equals the
    closed-form load of :func:`load_torques` at that speed (ideal drive: its speed; free
    rotor: wm, n wm)."""
    out = []
    for i, m in enumerate(motors):
        nominal = float(params.wm) if i == 0 else float(params.n * params.wm)
        if int(m.kind) == 0:
            out.append(float(m.speed))
        elif int(m.kind) in (1, 2):
            op = _motors.operating_point(m, lambda w, i=i: _rotor_load(params, i, w))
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
            speeds = operating_speeds(params, motors)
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


#: Tolerances accepted by :func:`simulate`.  rtol below 1e-14 is under the float64
#: rounding of a step; above 1e-2 the error control no longer resolves the response (a
#: "stall" or "divergence" then is an artefact of the tolerance, not of the machine).
RTOL_RANGE = (1e-14, 1e-2)
#: atol applies to every state in SI units: the body displacements are about 1e-3 m, so an
#: atol above 1e-4 leaves them unresolved; below 1e-16 it is under their rounding.
ATOL_RANGE = (1e-16, 1e-4)
#: |h lambda| at which DOP853 loses stability on the imaginary axis (5.96) and on the
#: negative real axis (6.39): an explicit run needs at least t_end |lambda|max / 6 steps.
DOP853_STABILITY = 6.0
#: Bytes of memory used per sample and state component (the sample array, the Dataset
#: built from it and one copy when it is written), to refuse runs that cannot fit.
_BYTES_PER_SAMPLE_STATE = 3 * 8


def _fastest_mode(params: Params) -> tuple[float, str]:
    """Largest |eigenvalue| (1/s) of the damped linear chains x, y, psi, and its chain.

    The explicit integrator's step is bounded by DOP853_STABILITY / |lambda|max whatever
    the tolerance, so this bounds the number of steps from below before a run starts.
    """
    from vibrosync.modal import chain

    best, where = 0.0, "y"
    for d in ("x", "y", "psi"):
        ch = chain(params, d)
        m = np.diag([float(ch.m1), float(ch.m2)])
        k1, k2, c1, c2 = (float(v) for v in (ch.k1, ch.k2, ch.c1, ch.c2))
        K = np.array([[k1, -k1], [-k1, k1 + k2]])
        C = np.array([[c1, -c1], [-c1, c1 + c2]])
        minv = np.linalg.inv(m)
        system = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ K, -minv @ C]])
        lam = float(np.max(np.abs(np.linalg.eigvals(system))))
        if lam > best:
            best, where = lam, d
    return best, where


def _check_budget(params: Params, t_end: float, rtol: float, atol: float) -> None:
    """Refuse tolerances outside the ranges above and runs that must exhaust the step
    budget (e.g. a body of 1e-9 kg on a 1e6 N/m spring), before any work is done."""
    for name, value, (lo, hi) in (("rtol", rtol, RTOL_RANGE), ("atol", atol, ATOL_RANGE)):
        if not lo <= value <= hi:
            raise ParameterError(
                f"{name} = {value!r}: must be in [{lo:g}, {hi:g}] (unit: 1)", field_name=name
            )
    lam, where = _fastest_mode(params)
    steps = t_end * lam / DOP853_STABILITY
    if steps > MAX_STEPS:
        names = {"x": ("M1", "kx1", "fx1"), "y": ("M1", "ky1", "fy1"),
                 "psi": ("J1", "kpsi1", "fpsi1")}[where]
        values = ", ".join(f"{k} = {getattr(params, k):g}" for k in names)
        raise ParameterError(
            f"the fastest mode of the {where} chain ({lam:.3g} 1/s at {values}) "
            f"needs at least {steps:.3g} integration steps for t_end = {t_end:g} s, more than "
            f"the step budget {MAX_STEPS:.3g}: shorten t_end or check the values and their units",
            field_name=where,
        )


def _check_memory(t_end: float, sample_dt: float, n_columns: int) -> None:
    """Refuse a sampling grid that does not fit in the available memory (before allocating)."""
    from vibrosync._io import available_memory

    samples = t_end / sample_dt + 2
    need = samples * n_columns * _BYTES_PER_SAMPLE_STATE
    have = available_memory()
    if have is not None and need > have:
        raise ParameterError(
            f"t_end / sample_dt = {t_end:g} s / {sample_dt:g} s = {samples:.3g} samples need "
            f"about {need / 1e9:.3g} GB, more than the {have / 1e9:.3g} GB available: shorten "
            "t_end or raise sample_dt (unit: s)",
            field_name="t_end",
        )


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
    _check_budget(params, t_end, rtol, atol)
    events = tuple(events)
    for ev in events:
        if not isinstance(ev, Kick):
            raise ParameterError(f"events: {ev!r} is not a Kick")
        if ev.t >= t_end:
            raise ParameterError(f"Kick.t = {ev.t!r}: must be < t_end = {t_end!r} (unit: s)")
    pair = resolve_motors(params, motors)
    n_states = [int(m.n_states) for m in pair]
    n = N_MECH + sum(n_states)
    _check_memory(t_end, sample_dt, n + 2)
    y0 = _initial_state(params, pair, initial_state, n, mount)
    P = pack_params(params, exact_rotation=exact_rotation, mount=mount)

    m_out = int(math.floor(t_end / sample_dt + 1e-9)) + 1
    t_out = np.arange(m_out) * sample_dt
    if t_end - t_out[-1] > 1e-9 * sample_dt:
        t_out = np.append(t_out, t_end)
    out = np.full((t_out.size, n + 2), np.nan)
    kicks = sorted(events, key=lambda k: k.t)

    run = _run_compiled if backend == "compiled" else _run_scipy
    status, t_fail, k_out, stats, message = run(
        params, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol, max_step,
        exact_rotation, mount, progress,
    )
    data = _dataset(params, pair, n_states, t_out[:k_out], out[:k_out])
    options = {
        "backend": backend, "rtol": rtol, "atol": atol, "exact_rotation": bool(exact_rotation),
        "mount": mount, "sample_dt": sample_dt, "t_end": t_end,
        "max_step": None if math.isinf(max_step) else max_step,
    }
    return SimulationResult(
        data=data, stats=stats, status=status, message=message, t_fail=t_fail, params=params,
        motors=tuple(pair), events=tuple(kicks), options=options,
    )


def _limits(pair: tuple[Any, Any]) -> np.ndarray:
    lim = np.zeros(6)
    lim[0] = MAX_DISPLACEMENT
    lim[1] = MAX_SWING
    for i, m in enumerate(pair):
        if int(m.kind) in (1, 2):
            ws = float(m.synchronous_speed)
            lim[2 + 2 * i] = STALL_ARM * ws
            lim[3 + 2 * i] = STALL_BELOW * ws
    return lim


_FAIL_TEXT = {
    1: "non-finite state or derivative (component {j})",
    2: "body coordinate {name} beyond the limit (|x|, |y| > {lim0} m or |psi| > {lim1} rad)",
    3: "step size collapsed below round-off (the solution blows up or the system is stiff)",
    4: "motor {rotor} stalled: rotor speed below {pct} % of synchronous",
    5: "step budget of {max_steps} steps exhausted",
}


def _fail_message(code: int, j: int, n: int) -> str:
    names = STATE_NAMES + tuple(f"motor_state{k}" for k in range(n - N_MECH))
    return _FAIL_TEXT[code].format(
        j=names[j] if 0 <= j < len(names) else j, name=names[j] if 0 <= j < len(names) else j,
        lim0=MAX_DISPLACEMENT, lim1=MAX_SWING, rotor=j - 13, pct=int(STALL_BELOW * 100),
        max_steps=MAX_STEPS,
    )


def _run_compiled(params, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol,
                  max_step, exact_rotation, mount, progress):
    from vibrosync import _dop853

    kinds = np.array([int(pair[0].kind), int(pair[1].kind), n_states[0], n_states[1]],
                     dtype=np.int64)
    mp1 = np.ascontiguousarray(pair[0].pack(), dtype=np.float64)
    mp2 = np.ascontiguousarray(pair[1].pack(), dtype=np.float64)
    lim = _limits(pair)
    armed = np.zeros(2, dtype=np.int64)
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
        np.zeros(2), max_step, 0.0, t_out[:0], out[:0], 0, lim, armed.copy(), 1,
        np.zeros(5, dtype=np.int64),
    )
    for seg, t1 in enumerate(bounds):
        n_seg += 1
        while True:
            t_pause = min(t1, math.floor(t) + 1.0) if progress is not None else t1
            tic = time.perf_counter()
            status, t, k_out = _dop853.integrate(
                _dop853.SYSTEM_MACHINE, y, t, t1, t_pause, P, kinds, mp1, mp2, rtol, atol, ctrl,
                max_step, 0.0, t_out, out, k_out, lim, armed, MAX_STEPS, stats,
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
    st = SolverStats(int(stats[0]), int(stats[1]), int(stats[2]), int(stats[3]), wall,
                     "compiled", n_seg)
    if status == 0:
        return "ok", None, k_out, st, ""
    msg = _fail_message(status, int(stats[4]), y.size) + f" at t = {t:.6g} s"
    return _STATUS[status], float(t), k_out, st, msg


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
        if bad.any():
            k = int(np.argmax(bad))
            status, t_fail = "diverged", float(t_out[k])
            msg = _fail_message(2, 0, n) + f" at t = {t_fail:.6g} s"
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
