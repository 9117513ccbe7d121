"""A machine run: the integration driver and the result with its analyses.

:class:`Run` drives the generated stepper the way the simulator's compiled backend drives
its own (:mod:`vibrosync.simulation.backends`: a warm-up call that compiles or loads the
cached code, segments between kicks, a pause about once per simulated second for the
progress callback, stall windows restarted at each kick).  :class:`MachineSimulation`
holds the samples and analyses windows of them: mean speeds, the phase differences of
exciters of equal harmonic and, across harmonics, theta = (n/g) phi_i - (n0/g) phi_j of
the first exciters of two harmonic groups (n0 the lowest, g = gcd(n, n0)), with their
drift (the lock rule of
:class:`vibrosync.simulation.LockResult`: |drift| < LOCK_DRIFT_TOL), the path of any point
(exact rotation) with its stroke, axis ratio, angle and peak acceleration
(the definitions of :mod:`vibrosync.machines.linear`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from vibrosync._json import ResultMixin, jsonable, quantity
from vibrosync._numeric import wrap_pi
from vibrosync.errors import ParameterError, SimulationError
from vibrosync.integrate.status import Status
from vibrosync.machines.description import Machine
from vibrosync.machines.linear import STANDARD_GRAVITY, PathMetrics, diameter
from vibrosync.simulation.events import run_segments
from vibrosync.simulation.result import LOCK_DRIFT_TOL, SolverStats, _linear_fit, _period_mean
from vibrosync.simulation.samples import RunSamples, time_coordinate

__all__ = ["Run", "MachineSimulation", "PhaseLock", "PathMetrics", "phase_formula",
           "lock_pairs"]


@dataclass
class Run:
    """The compiled module of a structure with one machine's packed data."""

    module: Any
    P: np.ndarray
    kinds: np.ndarray
    MP: np.ndarray
    limits: np.ndarray
    n_q: int
    nb3: int

    def derivative(self, y: np.ndarray, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(dy, te) of the generated right-hand side at state y."""
        dy = np.empty_like(y)
        te = np.zeros(max(len(self.kinds) // 3, 1))
        self.module.rhs(t, np.ascontiguousarray(y, dtype=float), self.P, self.kinds, self.MP,
                        dy, te)
        return dy, te

    def integrate(self, y0, t_end, kicks, t_out, out, rtol, atol, max_step, progress):
        mod = self.module
        ne = len(self.kinds) // 3
        i_phi = self.nb3
        window = np.zeros(2 * max(ne, 1))
        for i in range(ne):
            window[2 * i + 1] = y0[i_phi + i]
        stats = np.zeros(5, dtype=np.int64)
        ctrl = np.zeros(2)
        y = y0.copy()
        mod.integrate(y.copy(), 0.0, 0.0, 0.0, self.P, self.kinds, self.MP, rtol, atol,
                      np.zeros(2), max_step, 0.0, t_out[:0], out[:0], 0, self.limits,
                      window.copy(), 1, np.zeros(5, dtype=np.int64))
        k_out = 0

        def advance(t: float, t1: float, t_pause: float) -> tuple[int, float]:
            nonlocal k_out
            status, t, k_out = mod.integrate(
                y, t, t1, t_pause, self.P, self.kinds, self.MP, rtol, atol, ctrl, max_step,
                0.0, t_out, out, k_out, self.limits, window, _max_steps(), stats)
            return status, t

        def between(seg: int, t: float) -> None:
            _, i, dphi = kicks[seg]
            y[i_phi + i] += dphi
            for j in range(ne):  # stall windows restart at a kick
                window[2 * j] = t
                window[2 * j + 1] = y[i_phi + j]

        status, t, wall, n_seg = run_segments(advance, [k[0] for k in kicks] + [t_end],
                                              progress, between)
        st = SolverStats(int(stats[0]), int(stats[1]), int(stats[2]), int(stats[3]), wall,
                         "generated", n_seg)
        if status == 0:
            return "ok", None, k_out, st, ""
        j = int(stats[4])
        label = Status(status).label
        if status == Status.STALLED:
            i = j - (self.n_q + self.nb3)
            return "stalled", float(window[2 * i]), k_out, st, (
                f"exciter {i}: mean speed below {100 * 0.02:.0f} % of synchronous from "
                f"t = {window[2 * i]:.6g} s to {t:.6g} s")
        return label, float(t), k_out, st, f"{label} (state {j}) at t = {t:.6g} s"


def _max_steps() -> int:
    from vibrosync.simulation.backends import MAX_STEPS

    return MAX_STEPS


def phase_formula(terms: Any) -> str:
    """A weighted sum of rotor phases as text, the positive terms first: ``((-1, "fast"),
    (3, "slow"))`` gives ``3 phi(slow) - phi(fast)``."""
    text = ""
    for k, (w, name) in enumerate(sorted(terms, key=lambda wn: -wn[0])):
        sign = "-" if w < 0 else ("+" if k else "")
        mag = "" if abs(w) == 1 else f"{abs(w)} "
        text += f"{' ' if k else ''}{sign}{' ' if k else ''}{mag}phi({name})"
    return text


def lock_pairs(machine: Machine) -> tuple[tuple[int, int, tuple[int, int], int], ...]:
    """The phase differences :meth:`MachineSimulation.phase_locks` reports, in its order:
    (exciter, reference, weights, rotor whose speed over its harmonic sets the averaging
    period) as exciter indices -- within each harmonic group, ascending, every exciter but
    the first against the first, weights (1, -1); then the first exciter of each higher
    harmonic n against the first of the lowest n0, weights (-n0/g, n/g), g = gcd(n, n0)."""
    ex = machine.exciters
    groups = [[i for i, e in enumerate(ex) if e.harmonic == n]
              for n in sorted({e.harmonic for e in ex})]
    out = [(i, idx[0], (1, -1), idx[0]) for idx in groups for i in idx[1:]]
    for idx in groups[1:]:
        base = groups[0][0]
        n, n0 = ex[idx[0]].harmonic, ex[base].harmonic
        g = math.gcd(n, n0)
        out.append((idx[0], base, (-(n0 // g), n // g), base))
    return tuple(out)


@dataclass(frozen=True)
class PhaseLock(ResultMixin):
    """Phase difference of an exciter to a reference exciter over a window:
    ``weights[0] phi_exciter + weights[1] phi_reference`` (module docstring).

    Within a harmonic group: the exciter against the first of its group, weights (1, -1).
    Across groups: the first exciter of a group of harmonic n against the first exciter of
    the lowest harmonic n0, theta = (n/g) phi_reference - (n0/g) phi_exciter with g =
    gcd(n, n0) (the theta of :func:`vibrosync.machines.machine_averaging` and the paper's
    theta = 3 phi1 - phi2), weights (-n0/g, n/g).
    """

    exciter: str = quantity("", "exciter")
    reference: str = quantity("", "first exciter of its group (of the lowest harmonic "
                              "across groups)")
    mean: float = quantity("rad", "period-mean phase difference, in [-pi, pi)")
    drift: float = quantity("rad/s", "slope of a linear fit")
    locked: bool = quantity("", f"|drift| < {LOCK_DRIFT_TOL} rad/s")
    weights: tuple[int, int] = quantity("", "the difference is weights[0] phi_exciter + "
                                        "weights[1] phi_reference", default=(1, -1))

    @property
    def definition(self) -> str:
        """The phase difference as a formula, e.g. ``3 phi(slow) - phi(fast)``."""
        return phase_formula(((self.weights[0], self.exciter), (self.weights[1], self.reference)))

    def to_dict(self) -> dict[str, Any]:
        """The fields, and the difference as a formula (``definition``)."""
        return {**super().to_dict(), "definition": self.definition}


@dataclass(frozen=True)
class MachineSimulation:
    """A run of a described machine (samples, statistics, status, analyses)."""

    machine: Machine
    motors: tuple[Any, ...]
    t: np.ndarray
    states: np.ndarray
    n_states: tuple[int, ...]
    stats: SolverStats
    status: str
    message: str
    t_fail: float | None
    kicks: tuple[tuple[float, int, float], ...]
    options: dict[str, Any]
    run: Run = field(repr=False)

    # ------------------------------------------------------------------ access
    @property
    def n_q(self) -> int:
        return self.machine.n_coordinates

    def coordinate(self, name: str) -> np.ndarray:
        """Samples of a coordinate (``"IB.x"``) or velocity (``"IB.dx"``)."""
        names = list(self.machine.coordinates)
        if name in names:
            return self.states[:, names.index(name)]
        body, _, c = name.rpartition(".")
        if c.startswith("d") and f"{body}.{c[1:]}" in names:
            return self.states[:, self.n_q + names.index(f"{body}.{c[1:]}")]
        raise ParameterError(f"coordinate = {name!r}: expected one of {', '.join(names)} or "
                             "their velocities (d prefix)", field_name="coordinate")

    def torque(self, exciter: str) -> np.ndarray:
        """Motor torque on an exciter (N*m)."""
        n = self.states.shape[1] - len(self.machine.exciters)
        return self.states[:, n + self.machine.exciter_index(exciter)]

    def to_dataset(self) -> xr.Dataset:
        """The samples as an xarray Dataset with units."""
        data: dict[str, Any] = {}
        for c in self.machine.coordinates:
            unit = "rad" if c.endswith((".psi", ".phi")) else "m"
            data[c] = ("t", self.coordinate(c), {"units": unit})
            body, _, k = c.rpartition(".")
            data[f"{body}.d{k}"] = ("t", self.coordinate(f"{body}.d{k}"), {"units": unit + "/s"})
        for e in self.machine.exciters:
            data[f"{e.name}.Te"] = ("t", self.torque(e.name), {"units": "N*m"})
        t = xr.Variable("t", np.asarray(self.t, dtype=float), {"units": "s"})
        return xr.Dataset(data, coords=time_coordinate(t))

    def to_simulation_result(self, params: Any, mount: str = "paper") -> Any:
        """A run of the paper's machine as :class:`vibrosync.simulation.SimulationResult`
        (its state names and theta = n phi1 - phi2, the same state order), so that it has
        the digest, lock test and NetCDF of a run of :func:`vibrosync.simulation.simulate`.
        ``params``, ``mount``: the machine's (:func:`vibrosync.machines.paper_params`)."""
        from vibrosync.simulation.events import Kick
        from vibrosync.simulation.result import SimulationResult

        if self.machine.coordinates != ("VB.x", "VB.y", "VB.psi", "IB.x", "IB.y", "IB.psi",
                                        "EB1.phi", "EB2.phi"):
            raise ParameterError("to_simulation_result: not a run of the paper's machine "
                                 "(vibrosync.machines.paper)", field_name="machine")
        # the run's samples; the Dataset is built when first asked for, as for simulate()
        data = RunSamples.of_run(params, self.n_states, self.t, self.states)
        events = tuple(Kick(t=t, rotor=i + 1, dphi=d) for t, i, d in self.kicks)
        opts = {"backend": "generated", "rtol": self.options["rtol"],
                "atol": self.options["atol"], "exact_rotation": self.options["exact_rotation"],
                "mount": mount, "sample_dt": self.options["sample_dt"],
                "t_end": self.options["t_end"], "max_step": self.options["max_step"],
                "motor_inertia": self.options["motor_inertia"]}
        return SimulationResult(data=data, stats=self.stats, status=self.status,
                                message=self.message, t_fail=self.t_fail, params=params,
                                motors=tuple(self.motors), events=events, options=opts)

    def to_netcdf(self, path: Any) -> None:
        """Write the samples (:meth:`to_dataset`) with the machine (its TOML text), status,
        statistics and options as attributes (h5netcdf, atomic)."""
        import dataclasses
        import json

        from vibrosync._io import atomic_write_bytes
        from vibrosync.machines.files import machine_to_toml

        ds = self.to_dataset()
        ds.attrs = {"machine": machine_to_toml(self.machine), "status": self.status,
                    "message": self.message,
                    "t_fail": math.nan if self.t_fail is None else float(self.t_fail),
                    "stats": json.dumps(dataclasses.asdict(self.stats)),
                    "options": json.dumps(jsonable(self.options)),
                    "source": "vibrosync.machines.simulate_machine"}
        atomic_write_bytes(path, bytes(ds.to_netcdf(engine="h5netcdf")), what="NetCDF file")

    def check(self) -> MachineSimulation:
        """self, or SimulationError when the run ended early."""
        if self.status != "ok":
            raise SimulationError(f"the run ended with status {self.status!r}: {self.message}")
        return self

    # ------------------------------------------------------------------ analyses
    def _window(self, t0: float, t1: float) -> np.ndarray:
        sel = np.flatnonzero((self.t >= t0 - 1e-12) & (self.t <= t1 + 1e-12))
        if sel.size < 3:
            raise ParameterError(f"window [{t0:g}, {t1:g}] s holds {sel.size} samples of the run "
                                 f"(0 .. {self.t[-1] if self.t.size else 0:g} s)",
                                 field_name="window")
        return sel

    def default_window(self) -> tuple[float, float]:
        """The last quarter of the run after the last kick (at least 1 s when possible)."""
        t_end = float(self.t[-1])
        start = max([k[0] for k in self.kicks] + [0.0])
        span = t_end - start
        return t_end - max(min(span, max(span / 4, 1.0)), 0.0), t_end

    def mean_speeds(self, t0: float, t1: float) -> np.ndarray:
        """Mean speed of each rotor over [t0, t1] (phase advance / time), rad/s."""
        sel = self._window(t0, t1)
        a, b = sel[0], sel[-1]
        i0 = 3 * len(self.machine.bodies)
        ph = self.states[:, i0:i0 + len(self.machine.exciters)]
        return (ph[b] - ph[a]) / (self.t[b] - self.t[a])

    def phase_locks(self, t0: float, t1: float) -> tuple[PhaseLock, ...]:
        """Phase differences over [t0, t1] (:class:`PhaseLock`): phi_k - phi_first within
        each harmonic group, then the first exciter of every higher harmonic against the
        first of the lowest, theta = (n/g) phi_first_lowest - (n0/g) phi_first_n; each
        the mean over whole periods and the drift of a line through the period means (the
        simulator's lock rule)."""
        sel = self._window(t0, t1)
        i0 = 3 * len(self.machine.bodies)
        ex = self.machine.exciters

        def lock(i: int, ref: int, weights: tuple[int, int], period_of: int) -> PhaseLock:
            d = (weights[0] * self.states[sel, i0 + i]
                 + weights[1] * self.states[sel, i0 + ref])
            # the period of the ripple: of rotor period_of's speed over its harmonic
            speed = self.states[sel, self.n_q + i0 + period_of] / ex[period_of].harmonic
            tt, dm = _period_mean(self.t[sel], d, speed)
            slope, _ = _linear_fit(tt, dm)
            # circular mean (robust to a wrap inside the window)
            mean = math.atan2(float(np.mean(np.sin(dm))), float(np.mean(np.cos(dm))))
            return PhaseLock(ex[i].name, ex[ref].name, float(wrap_pi(mean)), float(slope),
                             bool(abs(slope) < LOCK_DRIFT_TOL), weights)

        return tuple(lock(*pair) for pair in lock_pairs(self.machine))

    def point_path(self, body: str, at: tuple[float, float] | None = None, t0: float = 0.0,
                   t1: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(t, displacement (k, 2)) of a point of a body (exact rotation); default point:
        the static centre of mass of the body with its exciters."""
        b = self.machine.body_index(body)
        if at is None:
            tot = self.machine.totals()[b]
            at = (tot.static_moment[0] / tot.mass, tot.static_moment[1] / tot.mass)
        sel = self._window(t0, float(self.t[-1]) if t1 is None else t1)
        x, y, p = (self.states[sel, 3 * b + k] for k in range(3))
        c, s = np.cos(p), np.sin(p)
        px, py = at
        return self.t[sel], np.column_stack([x + (c - 1) * px - s * py,
                                             y + s * px + (c - 1) * py])

    def stroke(self, body: str, at: tuple[float, float] | None = None,
               window: tuple[float, float] | None = None) -> float:
        """The stroke of :meth:`path_metrics` alone (m): the largest chord of the point's
        path over the window, without its axes and accelerations."""
        t0, t1 = window or self.default_window()
        _, u = self.point_path(body, at, t0, t1)
        return diameter(u - u.mean(axis=0))

    def path_metrics(self, body: str, at: tuple[float, float] | None = None,
                     window: tuple[float, float] | None = None) -> PathMetrics:
        """Stroke, axis ratio, angle and peak acceleration of a point over a window
        (default :meth:`default_window`)."""
        t0, t1 = window or self.default_window()
        b = self.machine.body_index(body)
        if at is None:
            tot = self.machine.totals()[b]
            at = (tot.static_moment[0] / tot.mass, tot.static_moment[1] / tot.mass)
        t, u = self.point_path(body, at, t0, t1)
        v = u - u.mean(axis=0)
        cov = v.T @ v / len(v)
        lam, vec = np.linalg.eigh(cov)
        angle = math.atan2(vec[1, 1], vec[0, 1]) % math.pi
        ratio = math.sqrt(max(lam[0], 0.0) / lam[1]) if lam[1] > 0 else 0.0
        stroke = diameter(v)
        acc = self._point_acceleration(b, at, self._window(t0, t1))
        return PathMetrics(body, (float(at[0]), float(at[1])), stroke, ratio, angle,
                           float(np.max(np.hypot(acc[:, 0], acc[:, 1]))) / STANDARD_GRAVITY)

    def _point_acceleration(self, b: int, at: tuple[float, float], sel: np.ndarray
                            ) -> np.ndarray:
        """a = X'' + (psi'' J R - psi'^2 R) p, from the right-hand side at the samples."""
        n_q = self.n_q
        width = self.states.shape[1] - len(self.machine.exciters)
        out = np.zeros((sel.size, 2))
        px, py = at
        for r, k in enumerate(sel):
            dy, _ = self.run.derivative(self.states[k, :width], float(self.t[k]))
            ax, ay, al = dy[n_q + 3 * b], dy[n_q + 3 * b + 1], dy[n_q + 3 * b + 2]
            p, w = self.states[k, 3 * b + 2], self.states[k, n_q + 3 * b + 2]
            c, s = math.cos(p), math.sin(p)
            rx, ry = c * px - s * py, s * px + c * py
            out[r] = (ax - al * ry - w * w * rx, ay + al * rx - w * w * ry)
        return out

    def summary(self, window: tuple[float, float] | None = None) -> dict[str, Any]:
        """What ``simulate --machine`` reports: status, statistics, mean speeds, phase
        locks, and the path of every body's centre of mass over the window."""
        out: dict[str, Any] = {"machine": self.machine.name, "status": self.status,
                               "message": self.message, "t_fail": self.t_fail,
                               "stats": jsonable(self.stats), "options": self.options}
        if self.t.size < 3:
            return out
        t0, t1 = window or self.default_window()
        out["window"] = [t0, t1]
        speeds = self.mean_speeds(t0, t1)
        out["mean_speeds"] = {e.name: float(v) for e, v in zip(self.machine.exciters, speeds,
                                                               strict=True)}
        out["phase_differences"] = [p.to_dict() for p in self.phase_locks(t0, t1)]
        out["paths"] = {b.name: self.path_metrics(b.name, None, (t0, t1)).to_dict()
                        for b in self.machine.bodies}
        return out
