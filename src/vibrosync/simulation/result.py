"""The result of a run: data, statistics, status, and the steady-state analysis.

:class:`SimulationResult` holds the sampled states as an xarray Dataset with units (built
on first access from the run's NumPy samples, :mod:`vibrosync.simulation.samples`), the
solver statistics and the status, and analyses windows of them: mean speeds, the lock test
of theta = n phi1 - phi2 (:class:`LockResult`: locked / settling / drifting), speed
indicators (minimum, swing, hunting), amplitudes (Section 4.2 definition) and the
before/after-kick digest of :meth:`SimulationResult.digest` (:mod:`vibrosync.simulation.summary`);
NetCDF in and out.  The results carry their units in the field metadata and give
``to_dict()`` under the package's JSON policy (:mod:`vibrosync._json`).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vibrosync._io import atomic_write_bytes
from vibrosync._json import ResultMixin, dumps, jsonable, quantity
from vibrosync._numeric import wrap_pi
from vibrosync.errors import SimulationError
from vibrosync.machine import motors as _motors
from vibrosync.machine.motors import FreeRotor
from vibrosync.simulation.events import Kick
from vibrosync.simulation.samples import RunSamples
from vibrosync.simulation.summary import WINDOWS, RunSummary, WindowSummary
from vibrosync.theory.params import Params

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "LOCK_DRIFT_TOL",
    "DRIFT_TOL",
    "RETURN_TOL",
    "SWING_TOL",
    "SUMMARY_WINDOW",
    "HUNTING_SWING",
    "SimulationError",
    "SolverStats",
    "LockResult",
    "SimulatedAmplitudes",
    "SimulationResult",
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


#: Hunting indicator of :meth:`SimulationResult.summary`: the peak-to-peak swing of a
#: rotor speed over a window above this fraction of its mean speed.  The within-period
#: ripple of the sized Table 2 rotors (gravity and the vibration load) is a few per cent.
HUNTING_SWING = 0.5


@dataclass(frozen=True)
class SolverStats(ResultMixin):
    """Integrator statistics of one run.

    n_steps, n_rejected: accepted and rejected steps; n_rhs: right-hand-side evaluations
    of the integrator (stages, dense output, initial step); n_rhs_output: extra
    evaluations for the torques at the samples; wall_s: wall-clock time of the
    integration (s, compile time excluded when cached); backend; n_segments.
    """

    n_steps: int = quantity("", "accepted steps")
    n_rejected: int = quantity("", "rejected steps")
    n_rhs: int = quantity("", "right-hand-side evaluations of the integrator")
    n_rhs_output: int = quantity("", "extra evaluations for the torques at the samples")
    wall_s: float = quantity("s", "wall-clock time of the integration")
    backend: str = quantity("", "'compiled' or 'scipy'")
    n_segments: int = quantity("", "integration segments (between kicks)")


@dataclass(frozen=True)
class LockResult(ResultMixin):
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

    locked: bool = quantity("", "state == 'locked'")
    theta: float | None = quantity("rad", "locked phase difference in [0, 2 pi), else None")
    drift: float = quantity("rad/s", "slope of the period-averaged theta")
    swing: float = quantity("rad", "largest |period-averaged theta - fit|")
    t0: float = quantity("s", "start of the window")
    t1: float = quantity("s", "end of the window")
    criterion: str = quantity("", "the rule applied, in words")
    state: str = quantity("", "'locked', 'settling' or 'drifting'", default="locked")
    theta_mean: float | None = quantity("rad", "circular mean of the period-averaged theta",
                                        default=None)
    relaxation_time: float | None = quantity("s", "time constant of a settling phase",
                                             default=None)
    t_needed: float | None = quantity("s", "run length after which the drift falls below "
                                      "drift_tol", default=None)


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
class SimulatedAmplitudes(ResultMixin):
    """Largest |coordinate| over a window (Section 4.2 definition): m for x, y; rad for psi."""

    X1: float = quantity("m", "VB, x")
    Y1: float = quantity("m", "VB, y")
    Psi1: float = quantity("rad", "VB, psi")
    X2: float = quantity("m", "IB, x")
    Y2: float = quantity("m", "IB, y")
    Psi2: float = quantity("rad", "IB, psi")
    t0: float = quantity("s", "start of the window")
    t1: float = quantity("s", "end of the window")


class _Data:
    """The ``data`` field of :class:`SimulationResult`: the Dataset given, or the one built
    from the run's :class:`~vibrosync.simulation.samples.RunSamples` at the first access
    (then kept).  The analysis methods read the samples without building it."""

    def __get__(self, obj: Any, owner: Any = None) -> Any:
        if obj is None:  # no class-level default: the field stays required
            raise AttributeError("data")
        value = obj.__dict__["_data"]
        if isinstance(value, RunSamples):
            value = value.to_dataset()
            obj.__dict__["_data"] = value
        return value

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__["_data"] = value  # the dataclass __init__; frozen otherwise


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
        Given as a Dataset or as the run's
        :class:`~vibrosync.simulation.samples.RunSamples`, from which the Dataset is
        built at the first access (the digest, lock test and amplitudes do not need it).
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

    data: xr.Dataset = _Data()  # type: ignore[assignment]
    stats: SolverStats
    status: str
    message: str
    t_fail: float | None
    params: Params
    motors: tuple[Any, ...]
    events: tuple[Kick, ...]
    options: dict[str, Any]

    # ------------------------------------------------------------------ windows
    def _column(self, name: str) -> np.ndarray:
        """One variable's samples (NumPy), from the Dataset once built, else the samples."""
        data = self.__dict__["_data"]
        if isinstance(data, RunSamples):
            return data.column(name)
        return data[name].values

    @property
    def t_end(self) -> float:
        """Last sampled time, s."""
        return float(self._column("t")[-1])

    def _window(self, t0: float, t1: float) -> slice:
        """The samples in [t0, t1] (s) as one slice of the sample index."""
        t = self._column("t")
        if not (t1 > t0):
            raise ValueError(f"window [{t0}, {t1}] s: need t1 > t0")
        if t0 < t[0] - 1e-12 or t1 > t[-1] + 1e-9:
            raise ValueError(
                f"window [{t0}, {t1}] s outside the simulated interval [{t[0]}, {t[-1]}] s"
            )
        # the samples are in time order, so the window is one slice (a slice also spares
        # xarray's check for dask arrays, which imports dask at a process's first window)
        i0 = int(np.searchsorted(t, t0 - 1e-12, side="left"))  # first t >= t0 - 1e-12
        i1 = int(np.searchsorted(t, t1 + 1e-12, side="right"))  # past the last t <= t1 + ...
        if i1 - i0 < 3:
            raise ValueError(f"window [{t0}, {t1}] s holds fewer than 3 samples")
        return slice(i0, i1)

    def mean_speeds(self, t0: float, t1: float) -> np.ndarray:
        """Mean rotor speeds [EB1, EB2] over [t0, t1] (rad/s; trapezoidal mean of dphi)."""
        w = self._window(t0, t1)
        t = self._column("t")[w]
        return np.array(
            [float(np.trapezoid(self._column(v)[w], t) / (t[-1] - t[0]))
             for v in ("dphi1", "dphi2")]
        )

    def lock(
        self, t0: float, t1: float, *, drift_tol: float = LOCK_DRIFT_TOL,
        swing_tol: float = SWING_TOL, slip_tol: float = DRIFT_TOL,
    ) -> LockResult:
        """Lock detection on theta = n phi1 - phi2 over [t0, t1] (criterion: LockResult)."""
        w = self._window(t0, t1)
        t, th = _period_mean(self._column("t")[w], self._column("theta")[w],
                             self._column("dphi1")[w])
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
        vals = [float(np.max(np.abs(self._column(v)[w]))) for v in ("x1", "y1", "psi1", "x2",
                                                                    "y2", "psi2")]
        return SimulatedAmplitudes(*vals, float(t0), float(t1))

    def trajectory(self, body: int, t0: float, t1: float) -> xr.Dataset:
        """Centroid path (x, y) of body 1 (VB) or 2 (IB) over [t0, t1] (Fig. 8d-e, 9d-e)."""
        if body not in (1, 2):
            raise ValueError(f"body = {body!r}: expected 1 (VB) or 2 (IB)")
        import xarray as xr

        w = self.data.isel(t=self._window(t0, t1))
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
            x = self._column(v)[w]
            mean = float(np.mean(x))
            mins.append(float(np.min(x)))
            swings.append(float(np.max(x) - np.min(x)))
            hunting.append(bool(swings[-1] > HUNTING_SWING * abs(mean)))
        return {"speed_min": mins, "speed_swing": swings, "hunting": hunting}

    def digest(self) -> RunSummary:
        """Speeds, lock state, theta and drift before and after the first kick.

        For each window of :meth:`windows` a :class:`~vibrosync.simulation.summary.
        WindowSummary`: mean speeds, the lock test (:meth:`lock`: "locked", "settling",
        "drifting"; theta None unless locked), the relaxation time and the run length
        needed of a settling phase, and :meth:`speed_indicators`; None for a window the run
        did not reach (failed run).  For a settling window the relaxation time comes from
        the drifts of it and of the window of the same length before it (same segment).
        ``returned``: a kick was applied to a bounded phase, locked or settling before it,
        and the phase is locked after it within :data:`RETURN_TOL` of its mean before it
        (None when the phase was drifting before the kick or there was none).  A lock after
        the kick farther than that is state "moved", not locked, theta None: the kick moved
        the phase and nothing brought it back within the run.
        """
        windows: dict[str, WindowSummary | None] = {}
        locks: dict[str, LockResult | None] = {}
        for label, (t0, t1) in zip(WINDOWS, self.windows(), strict=True):
            try:
                sp = self.mean_speeds(t0, t1)
                lk = self.lock(t0, t1)
                ind = self.speed_indicators(t0, t1)
            except ValueError:
                windows[label] = locks[label] = None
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
            windows[label] = WindowSummary(
                speeds=(float(sp[0]), float(sp[1])), locked=bool(lk.locked), state=lk.state,
                theta=lk.theta, drift=float(lk.drift), relaxation_time=lk.relaxation_time,
                t_needed=lk.t_needed, speed_min=tuple(ind["speed_min"]),
                speed_swing=tuple(ind["speed_swing"]), hunting=tuple(ind["hunting"]),
            )
        before, after = locks["before"], locks["after"]
        returned = None
        if (self.events and before is not None and after is not None
                and before.state in ("locked", "settling")):
            # the phase before the kick was bounded: a lock after it must be back there
            returned = False
            if after.locked:
                gap = abs(wrap_pi(float(after.theta) - float(before.theta_mean)))
                returned = bool(gap <= RETURN_TOL)
                if not returned:
                    windows["after"] = dataclasses.replace(
                        windows["after"], state="moved", locked=False, theta=None
                    )
        return RunSummary(
            before=windows["before"], after=windows["after"], returned=returned,
            wall_s=float(self.stats.wall_s), n_rhs=int(self.stats.n_rhs),
            n_steps=int(self.stats.n_steps),
        )

    def summary(self) -> dict[str, Any]:
        """JSON-able digest: :meth:`digest` as its flat record
        (:meth:`~vibrosync.simulation.summary.RunSummary.to_dict`).

        Keys, each for the windows "before" and "after" (:meth:`windows`):
        ``speeds_*`` (mean [EB1, EB2], rad/s); ``locked_*``; ``state_*`` ("locked",
        "settling", "drifting" of :class:`LockResult`, or "moved": bounded before the kick
        and locked after it, but more than :data:`RETURN_TOL` away from the phase before
        it, so the kick moved the phase and nothing brought it back within the run);
        ``theta_*`` (rad in [0, 2 pi), None unless locked); ``drift_*`` (rad/s);
        ``relaxation_time_*`` and ``t_needed_*`` (s, of a settling phase, else None: the
        estimated time constant and the run length needed to decide); ``speed_min_*``,
        ``speed_swing_*`` (rad/s) and ``hunting_*`` (:meth:`speed_indicators`); then
        ``returned``, ``wall_s``, ``n_rhs``, ``n_steps``.  ``locked_after`` is False when
        the state is "moved".  A window the run did not reach (failed run) gives None
        values.
        """
        return self.digest().to_dict()

    def to_dict(self) -> dict[str, Any]:
        """The run's record as ``vibrosync simulate --json`` prints it (without its
        warnings): :meth:`summary`, then ``status`` (with ``message`` and ``t_fail`` when it
        is not "ok") and ``motors`` (each model's ``to_dict()``: its data and the rotor
        inertia used).  The sampled data are not in it (:meth:`to_netcdf`)."""
        out = self.summary()
        out["status"] = self.status
        if self.status != "ok":
            out["message"] = self.message
            out["t_fail"] = self.t_fail
        out["motors"] = [m.to_dict() for m in self.motors]
        return jsonable(out)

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
            "stats": dumps(self.stats, indent=None),
            "params": dumps(self.params.to_dict(), indent=None),
            "motors": dumps([_motor_to_dict(m) for m in self.motors], indent=None),
            "events": dumps([dataclasses.asdict(k) for k in self.events], indent=None),
            "options": dumps(self.options, indent=None),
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
        import xarray as xr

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
    # the JSON policy writes nan (a KlossMotor's catalogue rotor inertia) as null; files
    # of earlier versions hold the NaN literal, which json.loads reads as nan
    return cls(**{k: math.nan if v is None else v for k, v in d["fields"].items()})
