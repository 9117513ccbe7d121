"""Phase-locking range: bracketing search on the locked/unlocked edges and the Adler fit.

Two exciters driven by real motors lock only while the residual torque difference between
them (the detuning) stays inside the capture range of the coupling.  Inside that range the
phase difference follows the classical phase-locking (Adler) law

    theta(delta) = theta_c - arcsin((delta - c) / h),     |delta - c| <= h,

with theta_c the phase difference with balanced motors (the SPD of the theory), c the centre
of the range and h its half-width (Adler, Proc. IRE 34, 1946; Blekhman, *Synchronization in
Science and Technology*, 1988, ch. 3).

:func:`bracket_lock_range` finds the two edges of the locked interval of any detuning
parameter by expanding a bracket from a locked start point and bisecting each edge (no blind
scan); :func:`fit_adler` fits the law above to the locked points.  Both work on any callable
``probe(delta) -> LockProbe``: a full simulation (:mod:`vibrosync.simulation`) or a model.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator
from dataclasses import dataclass, fields

import numpy as np

from vibrosync._json import ResultMixin, jsonable, quantity
from vibrosync._numeric import TWO_PI, wrap_pi
from vibrosync.errors import ParameterError

__all__ = [
    "LockProbe",
    "LockRange",
    "AdlerFit",
    "bracket_lock_range",
    "bracket_steps",
    "fit_adler",
    "adler_theta",
    "simulated_lock_range",
    "parameter_unit",
    "PARAMETER_ALIASES",
]

#: The unit of the detuning parameter in the field metadata of the results below: a
#: placeholder for the parameter's own unit (Hz for a supply frequency; :func:`parameter_unit`).
DELTA = "(unit of delta)"


@dataclass(frozen=True)
class LockProbe(ResultMixin):
    """Outcome of one evaluation of the detuning parameter (each field's unit and meaning
    in its metadata: :meth:`units`)."""

    delta: float = quantity(DELTA, "value of the detuning parameter (its own unit, e.g. Hz "
                                   "for a supply frequency)")
    locked: bool = quantity("", "the phase difference is locked at this value")
    theta: float | None = quantity("rad", "locked phase difference in [0, 2 pi); None when "
                                          "not locked", default=None)
    drift: float = quantity("rad/s", "mean drift rate of the phase difference (0 when "
                                     "locked)", default=0.0)
    error: str | None = quantity("", "why the evaluation failed (then locked is False)",
                                 default=None)


@dataclass(frozen=True)
class AdlerFit(ResultMixin):
    """Least-squares fit of theta = theta_c - arcsin((delta - c)/h) to locked points.

    Attributes
    ----------
    theta_center : float
        theta_c, the phase difference at the centre of the range [rad, in [0, 2 pi)].
    center : float
        c, centre of the locking range [unit of delta].
    half_width : float
        h, half-width of the locking range [unit of delta].
    rms : float
        Root-mean-square residual of the fit [rad].
    """

    theta_center: float = quantity("rad", "theta_c, phase difference at the centre")
    center: float = quantity(DELTA, "c, centre of the locking range")
    half_width: float = quantity(DELTA, "h, half-width of the locking range")
    rms: float = quantity("rad", "root-mean-square residual of the fit")


@dataclass(frozen=True)
class LockRange(ResultMixin):
    """Locked interval of a detuning parameter found by :func:`bracket_lock_range`.

    Attributes
    ----------
    locked_min, locked_max : float
        Smallest and largest locked values found; the true edges lie within ``tolerance``
        outside them (between them and ``unlocked_below`` / ``unlocked_above``).
    unlocked_below, unlocked_above : float or None
        Nearest unlocked values found beyond each edge (None if the search hit its bound).
    tolerance : float
        Bracket width at which bisection stopped [unit of delta].
    points : tuple of LockProbe
        Every evaluation, in the order made.
    fit : AdlerFit or None
        Adler-law fit to the locked points (None when fewer than 3 locked points).
    """

    locked_min: float = quantity(DELTA, "smallest locked value found")
    locked_max: float = quantity(DELTA, "largest locked value found")
    unlocked_below: float | None = quantity(DELTA, "nearest unlocked value below")
    unlocked_above: float | None = quantity(DELTA, "nearest unlocked value above")
    tolerance: float = quantity(DELTA, "bracket width at which bisection stopped")
    points: tuple[LockProbe, ...] = quantity("", "every evaluation", repr=False)
    fit: AdlerFit | None = quantity("", "Adler-law fit", in_dict=False, default=None)

    @property
    def width(self) -> float:
        """Width of the locked interval found, locked_max - locked_min."""
        return self.locked_max - self.locked_min

    def warnings(self) -> list[str]:
        """What the reader must know before trusting the fit's numbers: a misfit above
        :data:`FIT_RMS_WARN` (the locked probes do not follow the Adler law: near the
        edges the phase had not settled, or it is not one locked branch), or no fit."""
        if self.fit is None:
            return ["fewer than 3 locked probes: no Adler fit (theta_center, center and "
                    "half_width are None); the edges are the search's own"]
        if self.fit.rms > FIT_RMS_WARN:
            return [f"the Adler law fits the locked probes poorly (rms {self.fit.rms:.3g} "
                    f"rad > {FIT_RMS_WARN:g} rad): theta_center, center and half_width "
                    "are rough; the edges (locked_min, locked_max) are the search's own"]
        return []

    def to_dict(self) -> dict[str, object]:
        """JSON-ready record (keys as printed by ``vibrosync lock-range --json``): the
        edges and tolerance, the fit's ``theta_center``, ``center``, ``half_width`` and
        ``fit_rms`` (None without a fit), the ``points`` ordered by delta."""
        fit = self.fit.to_dict() if self.fit is not None else dict.fromkeys(AdlerFit.units())
        out: dict[str, object] = {k: jsonable(getattr(self, k)) for k in _EDGE_KEYS}
        out.update({_FIT_KEYS.get(k, k): v for k, v in fit.items()})
        out["points"] = [p.to_dict() for p in sorted(self.points, key=lambda p: p.delta)]
        return out

    @classmethod
    def units(cls, delta: str = DELTA) -> dict[str, str]:
        """The unit of each key of :meth:`to_dict`, with ``delta`` the detuning
        parameter's (:func:`parameter_unit`)."""
        own = {f.name: f.metadata["unit"] for f in fields(cls) if f.name in _EDGE_KEYS}
        fit = {_FIT_KEYS.get(k, k): u for k, u in AdlerFit.units().items()}
        return {k: delta if u == DELTA else u for k, u in {**own, **fit, "points": ""}.items()}


#: Misfit of the Adler fit above which :meth:`LockRange.warnings` warns [rad]: about 10 %
#: of the pi a locked branch spans.  Measured: fig9 0.11 rad, the linear screen 0.075,
#: two-to-one 0.20 (20 s probes), against 0.61 and 0.83 rad on the co-rotating pair and
#: the three-exciter box, whose near-edge probes drift and whose theta is not monotonic.
FIT_RMS_WARN = 0.3

#: Keys of :meth:`LockRange.to_dict` taken from its own fields, and the fit's renamed ones.
_EDGE_KEYS = ("locked_min", "locked_max", "unlocked_below", "unlocked_above", "tolerance")
_FIT_KEYS = {"rms": "fit_rms"}


def adler_theta(delta: np.ndarray | float, theta_c: float, c: float, h: float) -> np.ndarray:
    """theta = theta_c - arcsin((delta - c)/h), NaN outside |delta - c| <= h [rad]."""
    u = (np.asarray(delta, dtype=float) - c) / h
    with np.errstate(invalid="ignore"):
        return theta_c - np.arcsin(np.where(np.abs(u) <= 1.0, u, np.nan))


def fit_adler(
    delta: np.ndarray,
    theta: np.ndarray,
    *,
    edges: tuple[float, float] | None = None,
) -> AdlerFit:
    """Fit the Adler law theta = theta_c - arcsin((delta - c)/h) to locked points.

    theta is compared modulo 2 pi.  With ``edges`` (the bracketed ends of the locked range,
    known to the bisection tolerance) c and h follow from them directly and only theta_c is
    fitted: the circular mean of theta + arcsin(u), weighted by sqrt(1 - u^2) because the
    law is steepest, and so least informative, at the edges.  Without ``edges`` all three
    are fitted by nonlinear least squares (scipy.optimize.least_squares).
    """
    d = np.asarray(delta, dtype=float)
    th = np.asarray(theta, dtype=float)
    if d.size < 3:
        raise ParameterError(f"fit_adler needs at least 3 locked points, got {d.size}")

    def theta_c_for(c: float, h: float) -> tuple[float, np.ndarray]:
        u = np.clip((d - c) / h, -1.0, 1.0)
        w = np.sqrt(np.maximum(1.0 - u * u, 0.0)) + 1e-12
        tc = float(np.angle(np.sum(w * np.exp(1j * (th + np.arcsin(u))))))
        return tc, wrap_pi(th - (tc - np.arcsin(u)))

    if edges is not None:
        lo, hi = float(min(edges)), float(max(edges))
        c, h = 0.5 * (lo + hi), max(0.5 * (hi - lo), float(np.max(np.abs(d - 0.5 * (lo + hi)))))
        if h <= 0:
            raise ParameterError("fit_adler: the locked range has zero width")
        tc, res = theta_c_for(c, h)
    else:
        from scipy.optimize import least_squares

        lo, hi = float(d.min()), float(d.max())
        span = max(hi - lo, 1e-300)

        def unpack(x: np.ndarray) -> tuple[float, float]:
            c = x[0] * span + 0.5 * (lo + hi)
            return c, float(np.max(np.abs(d - c))) + span * math.exp(x[1])

        def residual(x: np.ndarray) -> np.ndarray:
            return theta_c_for(*unpack(x))[1]

        sol = least_squares(residual, x0=[0.0, math.log(0.05)], method="trf")
        c, h = unpack(sol.x)
        tc, res = theta_c_for(c, h)
    rms = float(np.sqrt(np.mean(res**2)))
    return AdlerFit(theta_center=float(tc % TWO_PI), center=float(c), half_width=float(h), rms=rms)


def _seek_lock(
    ev: Callable[[float], LockProbe],
    first: LockProbe,
    step: float,
    lo_b: float,
    hi_b: float,
    max_expand: int,
) -> float | None:
    """A locked point near an unlocked start, guided by the drift rate.

    Outside the range the drift of theta varies smoothly with the detuning and vanishes
    at the centre of the range (Adler: drift ~ sqrt((delta - c)^2 - h^2)), so secant steps
    on the drift move towards the range; each step is limited to 8x the previous one and
    falls back to doubling outward steps on both sides when the drift gives no direction.
    """
    x0, d0 = first.delta, first.drift
    x1 = float(np.clip(x0 + step, lo_b, hi_b))
    p1 = ev(x1)
    if p1.locked:
        return x1
    x_prev, d_prev, x_cur, d_cur = x0, d0, x1, p1.drift
    width = step
    for k in range(max_expand):
        slope = (d_cur - d_prev) / (x_cur - x_prev) if x_cur != x_prev else 0.0
        if slope != 0.0 and math.isfinite(slope) and math.isfinite(d_cur):
            x_new = x_cur - d_cur / slope
            limit = 8.0 * max(width, abs(x_cur - x_prev))
            x_new = x_cur + float(np.clip(x_new - x_cur, -limit, limit))
        else:
            x_new = x0 + (1 if k % 2 == 0 else -1) * step * 2 ** (k // 2 + 1)
        x_new = float(np.clip(x_new, lo_b, hi_b))
        width = abs(x_new - x_cur)
        p = ev(x_new)
        if p.locked:
            return x_new
        x_prev, d_prev, x_cur, d_cur = x_cur, d_cur, x_new, p.drift
    return None


def bracket_lock_range(
    probe: Callable[[float], LockProbe],
    start: float,
    step: float,
    *,
    tolerance: float,
    bounds: tuple[float, float] = (-math.inf, math.inf),
    max_expand: int = 12,
    n_interior: int = 5,
    on_probe: Callable[[LockProbe], None] | None = None,
    probe_many: Callable[[list[float]], list[LockProbe]] | None = None,
) -> LockRange:
    """Find the locked interval of a detuning parameter around ``start``.

    The search (1) makes sure ``start`` is locked (if not, it follows the drift rate of the
    phase difference towards its zero by secant steps, up to ``max_expand`` probes, and
    continues from the first locked point), (2) walks
    outwards on each side with doubling steps until an unlocked point (or a bound) is
    found, (3) bisects each [locked, unlocked] bracket until it is narrower than
    ``tolerance``, and (4) adds ``n_interior`` evenly spaced interior points for the
    theta(delta) curve and fits the Adler law to all locked points.

    ``probe_many(deltas) -> probes``, when given, evaluates several values at once (e.g.
    in one multi-threaded call): the two edges are then searched side by side, one probe
    of each per call, and the interior points in one call.  Every edge search depends
    only on its own probes, so the probes made and the result are those of the one-by-one
    search; only the order of ``points`` differs (the upper edge's and the lower edge's
    probes alternate).

    Raises ValueError when no locked point is found.
    """
    if not (step > 0 and tolerance > 0):
        raise ParameterError(f"step = {step!r} and tolerance = {tolerance!r} must be > 0")
    points: list[LockProbe] = []
    cache: dict[float, LockProbe] = {}

    def record(x: float, res: LockProbe) -> LockProbe:
        if res.delta != x:
            res = LockProbe(x, res.locked, res.theta, res.drift, res.error)
        cache[x] = res
        points.append(res)
        if on_probe is not None:
            on_probe(res)
        return res

    def failed(x: float, exc: Exception) -> LockProbe:
        # a failed point is recorded, never fatal
        return LockProbe(delta=x, locked=False, error=f"{type(exc).__name__}: {exc}")

    def ev(x: float) -> LockProbe:
        x = float(x)
        if x in cache:
            return cache[x]
        try:
            res = probe(x)
        except Exception as exc:
            res = failed(x, exc)
        return record(x, res)

    def ev_many(xs: list[float]) -> dict[float, LockProbe]:
        todo = list(dict.fromkeys(float(x) for x in xs if float(x) not in cache))
        if len(todo) > 1 and probe_many is not None:
            try:
                got = list(probe_many(todo))
                if len(got) != len(todo):
                    raise ValueError(f"probe_many returned {len(got)} probes for {len(todo)}")
            except Exception:  # noqa: BLE001 - then one by one, each failure recorded
                got = None
            if got is not None:
                for x, res in zip(todo, got, strict=True):
                    record(x, res)
        return {float(x): ev(x) for x in xs}

    lo_b, hi_b = bounds
    centre = float(np.clip(start, lo_b, hi_b))
    first = ev(centre)
    if not first.locked:
        centre = _seek_lock(ev, first, step, lo_b, hi_b, max_expand)
        if centre is None:
            errors = [q.error for q in points if q.error]
            why = f"; the probes failed, first: {errors[0]}" if errors else ""
            raise ParameterError(
                f"no locked point found in {max_expand} drift-guided probes from {start:g} "
                f"(step {step:g}){why}"
            )

    def edge(direction: int) -> Generator[float, LockProbe, tuple[float, float | None]]:
        """Walk outwards from the centre, then bisect the edge: yields each value to
        probe and receives its probe; returns (locked, unlocked or None)."""
        locked_x, unlocked_x = centre, None
        s = step
        for _ in range(max_expand):
            x = locked_x + direction * s
            if not (lo_b <= x <= hi_b):
                x = hi_b if direction > 0 else lo_b
                if x != locked_x:
                    if (yield x).locked:
                        locked_x = x
                    else:
                        unlocked_x = x
                break
            if (yield x).locked:
                locked_x = x
                s *= 2.0
            else:
                unlocked_x = x
                break
        if unlocked_x is None:
            return locked_x, None
        a, b = locked_x, unlocked_x
        while abs(b - a) > tolerance:
            mid = 0.5 * (a + b)
            if (yield mid).locked:
                a = mid
            else:
                b = mid
        return a, b

    searches = [edge(+1), edge(-1)]
    ends: list[tuple[float, float | None]] = [(centre, None), (centre, None)]
    if probe_many is None:  # one edge after the other, one probe at a time
        for k, search in enumerate(searches):
            try:
                x = next(search)
                while True:
                    x = search.send(ev(x))
            except StopIteration as stop:
                ends[k] = stop.value
    else:  # both edges side by side, their next probes in one call
        wanted: dict[int, float] = {}
        for k, search in enumerate(searches):
            try:
                wanted[k] = next(search)
            except StopIteration as stop:
                ends[k] = stop.value
        while wanted:
            got = ev_many(list(wanted.values()))
            for k in list(wanted):
                try:
                    wanted[k] = searches[k].send(got[float(wanted[k])])
                except StopIteration as stop:
                    ends[k] = stop.value
                    del wanted[k]
    (hi_locked, hi_unlocked), (lo_locked, lo_unlocked) = ends
    if n_interior > 0 and hi_locked > lo_locked:
        ev_many([float(x) for x in np.linspace(lo_locked, hi_locked, n_interior + 2)[1:-1]])
    # in order of delta: the fit does not depend on the order the probes were made in
    locked_pts = sorted((p for p in points if p.locked and p.theta is not None),
                        key=lambda p: p.delta)
    fit = None
    if len(locked_pts) >= 3:
        edges = (
            lo_locked if lo_unlocked is None else 0.5 * (lo_locked + lo_unlocked),
            hi_locked if hi_unlocked is None else 0.5 * (hi_locked + hi_unlocked),
        )
        fit = fit_adler(
            np.array([p.delta for p in locked_pts]),
            np.array([p.theta for p in locked_pts]),
            edges=edges,
        )
    return LockRange(
        locked_min=lo_locked,
        locked_max=hi_locked,
        unlocked_below=lo_unlocked,
        unlocked_above=hi_unlocked,
        tolerance=tolerance,
        points=tuple(points),
        fit=fit,
    )


# ---------------------------------------------------------------------- by simulation

#: Short aliases of the detuning parameters of the Table 2 motors.
PARAMETER_ALIASES = {"f1": "motor1.f_supply", "f2": "motor2.f_supply"}


def _motor_parameter(name: str) -> tuple[int, str]:
    full = PARAMETER_ALIASES.get(name, name)
    head, _, attr = full.partition(".")
    if head not in ("motor1", "motor2") or not attr:
        raise ParameterError(
            f"parameter = {name!r}: expected f1, f2 or motor1.FIELD / motor2.FIELD "
            "(e.g. motor2.f_supply, motor1.rated_torque)"
        )
    return int(head[-1]) - 1, attr


def parameter_unit(motors: object, parameter: str) -> str:
    """The unit of the detuning parameter ``parameter`` (f1, f2 or motorI.FIELD) of the motor
    pair ``motors``, from the motor field's metadata ("" when it declares none)."""
    i, attr = _motor_parameter(parameter)
    model = list(motors)[i]  # type: ignore[call-overload]
    for f in fields(model):
        if f.name == attr:
            return str(f.metadata.get("unit", ""))
    return ""


def bracket_steps(parameter: str, start: float, step: float | None,
                  tolerance: float | None) -> tuple[float, float]:
    """The first step of the bracket search and the edge tolerance of a locking-range
    search from ``start``: the given ones (finite and > 0), else 2e-4 of ``start`` and
    step/32 (units of ``parameter``)."""
    for name, value in (("step", step), ("tolerance", tolerance)):
        if value is not None and not (math.isfinite(float(value)) and float(value) > 0):
            raise ParameterError(f"{name} = {value!r}: must be finite and > 0 (unit of "
                                 f"{parameter})", field_name=name)
    step = abs(start) * 2e-4 if step is None else float(step)
    if step == 0:
        raise ParameterError(f"parameter {parameter!r} is 0, so the default step (2e-4 of "
                             "it) is 0: give an explicit step", field_name="step")
    return step, step / 32 if tolerance is None else float(tolerance)


def simulated_lock_range(
    params: object,
    *,
    motors: object = "kloss",
    parameter: str = "f2",
    step: float | None = None,
    tolerance: float | None = None,
    t_end: float = 30.0,
    window: float = 10.0,
    n_interior: int = 5,
    simulate_options: dict[str, object] | None = None,
    on_probe: Callable[[LockProbe], None] | None = None,
    threads: int | None = None,
) -> LockRange:
    """Locking range of a motor parameter found by full simulations (Section 7 model).

    Each probe runs :func:`vibrosync.simulation.simulate` for ``t_end`` seconds (no kick)
    with the chosen motor parameter replaced, and judges the lock on the last ``window``
    seconds with :meth:`vibrosync.simulation.SimulationResult.lock`.  ``parameter`` is
    ``"f2"`` (motor 2's supply frequency, Hz; the default), ``"f1"`` or any field of a
    motor dataclass as ``"motor1.rated_torque"``.  A supply frequency is changed as a
    constant-V/f inverter would (:func:`vibrosync.machine.motors.with_supply_frequency`: the
    torque-speed curve shifts with the synchronous speed).  The search starts at the motor's current
    value; ``step`` defaults to 2e-4 of it and ``tolerance`` to step/32.

    The probes of the two edges (and the interior points) run side by side in one call of
    :func:`vibrosync.simulation.simulate_batch` on ``threads`` Numba threads (default: one
    per core); its runs equal ``simulate``'s to the last bit, so the verdicts are those of
    probing one value at a time (:func:`bracket_lock_range`).  Simulation options that
    ``simulate_batch`` does not take (``backend="scipy"``, ``progress``) probe one value at
    a time.
    """
    from vibrosync import simulation

    if not 0 < window < t_end:
        raise ParameterError(f"window = {window!r} s must be in (0, t_end = {t_end!r} s)")
    from vibrosync.machine.dynamics import check_mechanics

    check_mechanics(params)  # type: ignore[arg-type]  # one machine for every probe
    i, attr = _motor_parameter(parameter)
    pair = list(simulation.resolve_motors(params, motors))
    if not hasattr(pair[i], attr):
        raise ParameterError(
            f"parameter = {parameter!r}: {type(pair[i]).__name__} has no {attr!r}"
        )
    start = float(getattr(pair[i], attr))
    step, tolerance = bracket_steps(parameter, start, step, tolerance)
    opts = dict(simulate_options or {})

    from vibrosync.machine.motors import replace_motor_field

    def trial(value: float) -> tuple[object, ...]:
        out = list(pair)
        out[i] = replace_motor_field(pair[i], attr, value, label=f"motor{i + 1}")
        return tuple(out)

    def verdict(value: float, res: simulation.SimulationResult) -> LockProbe:
        if res.status != "ok":
            return LockProbe(value, False, error=f"{res.status}: {res.message}")
        # a bounded phase (locked or still settling, |drift| < DRIFT_TOL) counts as inside
        # the range: near an edge the relaxation takes longer than a probe run
        lk = res.lock(t_end - window, t_end, drift_tol=simulation.DRIFT_TOL)
        return LockProbe(value, bool(lk.locked), lk.theta, float(lk.drift))

    def probe(value: float) -> LockProbe:
        return verdict(value, simulation.simulate(params, motors=trial(value), t_end=t_end,
                                                  **opts))

    def probe_many(values: list[float]) -> list[LockProbe]:
        from vibrosync.simulation.batch import simulate_each

        out = []
        pairs = []
        for v in values:  # a value that makes no motor fails alone
            try:
                pairs.append(trial(v))
            except Exception as exc:  # noqa: BLE001 - recorded as the probe's error
                pairs.append(exc)
        good = [k for k, m in enumerate(pairs) if not isinstance(m, Exception)]
        runs = simulate_each([params] * len(good), threads=threads,
                             point_motors=[pairs[k] for k in good], t_end=t_end, **opts)
        by_index = dict(zip(good, runs, strict=True))
        for k, v in enumerate(values):
            res = by_index.get(k, pairs[k])
            if isinstance(res, Exception):
                out.append(LockProbe(v, False, error=f"{type(res).__name__}: {res}"))
            else:
                out.append(verdict(v, res))
        return out

    batched = opts.get("backend", "compiled") == "compiled" and opts.get("progress") is None
    return bracket_lock_range(
        probe, start, step, tolerance=tolerance, n_interior=n_interior, on_probe=on_probe,
        probe_many=probe_many if batched else None,
    )
