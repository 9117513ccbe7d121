"""The two integration backends of :func:`vibrosync.simulation.simulate` and the health
checks they share.

``"compiled"``: the Numba DOP853 of :mod:`vibrosync.integrate.dop853`, calling the
machine's reference right-hand side (:mod:`vibrosync.machine.rhs`, method ``"dop853"``:
the same results to the last bit as before the fast one existed) or the fast one
(:mod:`vibrosync.machine.fast_rhs`, method ``"dop853-fast"``); :data:`AUTO_METHOD` is
the one ``method="auto"`` picks.  ``"scipy"``: ``scipy.integrate.solve_ivp(method=
"DOP853")`` on the SymPy-derived equations evaluated by NumPy (an independent
cross-check).  Both apply
the same limits: a body beyond :data:`MAX_DISPLACEMENT` / :data:`MAX_SWING` has diverged,
and a rotor whose mean speed over :data:`STALL_PERIODS` synchronous periods is below
:data:`STALL_BELOW` of synchronous has stalled (the compiled one on its accepted steps,
the SciPy one on the samples).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.integrate.status import Status
from vibrosync.machine import motors as _motors
from vibrosync.machine.dynamics import (
    IDX_DISPLACEMENTS,
    IDX_DPHI,
    IDX_PHI,
    IDX_SWINGS,
    N_MECH,
    STATE_NAMES,
    numpy_model,
)
from vibrosync.machine.fast_rhs import pack_fast
from vibrosync.simulation.events import _apply_kick, run_segments
from vibrosync.simulation.result import SolverStats

__all__ = ["MAX_DISPLACEMENT", "MAX_SWING", "STALL_PERIODS", "STALL_BELOW", "MAX_STEPS",
           "METHODS", "AUTO_METHOD", "resolve_method", "limits", "compiled_inputs",
           "compiled_outcome"]


#: A body displacement beyond this ends the run as "diverged", m.
MAX_DISPLACEMENT = 1.0


#: A body swing angle beyond this ends the run as "diverged", rad.
MAX_SWING = 1.0


#: Stall detection (module docstring): a motor-driven rotor is stalled when its mean speed
#: over a window of STALL_PERIODS periods of its motor's synchronous speed (2 pi / ws each:
#: 0.63 s for EB1, 0.21 s for EB2 of Table 2) is below STALL_BELOW times that speed.  The
#: mean over a window is the phase advance divided by the window length, so a speed that
#: dips below zero for a moment (start-up, a kick, a hunting motor) is not a stall; a rotor
#: that rocks about a position or turns backwards is.
STALL_PERIODS = 5.0


STALL_BELOW = 0.02


#: Step budget of one run of the compiled backend.
MAX_STEPS = 50_000_000


def limits(pair: tuple[Any, Any]) -> np.ndarray:
    """[max displacement, max swing, stall window 1 (s), threshold 1 (rad/s), window 2,
    threshold 2] of a motor pair: the health limits of :mod:`vibrosync.integrate.dop853`
    (window 0: no check)."""
    lim = np.zeros(6)
    lim[0] = MAX_DISPLACEMENT
    lim[1] = MAX_SWING
    for i, m in enumerate(pair):
        if int(m.kind) in (1, 2):
            ws = float(m.synchronous_speed)
            lim[2 + 2 * i] = STALL_PERIODS * 2.0 * math.pi / ws
            lim[3 + 2 * i] = STALL_BELOW * ws
    return lim


def _stall_scan(t: np.ndarray, phi: np.ndarray, window: float, threshold: float,
                t_start: float) -> tuple[int, float] | None:
    """The stall rule of :func:`limits` applied to samples (the SciPy backend).

    Windows start at t_start and close at the first sample at least ``window`` later;
    returns (index of the closing sample, start time of the window) of the first window
    whose mean speed (phase advance / elapsed time) is below ``threshold``, else None.
    """
    if window <= 0.0 or t.size == 0:
        return None
    k0 = int(np.searchsorted(t, t_start - 1e-12))
    if k0 >= t.size:
        return None
    t0, p0 = float(t[k0]), float(phi[k0])
    while True:
        k = int(np.searchsorted(t, t0 + window - 1e-12))
        if k >= t.size:
            return None
        mean = (float(phi[k]) - p0) / (float(t[k]) - t0)
        if mean < threshold:
            return k, t0
        t0, p0 = float(t[k]), float(phi[k])


def _fail_message(code: int, j: int, n: int) -> str:
    names = STATE_NAMES + tuple(f"motor_state{k}" for k in range(n - N_MECH))
    return Status(code).template.format(
        j=names[j] if 0 <= j < len(names) else j, name=names[j] if 0 <= j < len(names) else j,
        lim0=MAX_DISPLACEMENT, lim1=MAX_SWING, rotor=j - 13, pct=int(STALL_BELOW * 100),
        max_steps=MAX_STEPS, periods=STALL_PERIODS,
    )


#: Integration methods of the compiled backend (:func:`vibrosync.simulation.simulate`).
METHODS = ("auto", "dop853", "dop853-fast")


#: The method "auto" stands for (compiled backend): the fast right-hand side, whose runs
#: keep the reference's accuracy against a rtol 1e-12 reference (tests/test_methods.py).
AUTO_METHOD = "dop853-fast"


def resolve_method(method: str, backend: str) -> str:
    """The method a run uses: "auto" is :data:`AUTO_METHOD` (compiled) or "scipy-dop853"."""
    if backend == "scipy":
        if method != "auto":
            raise ParameterError(
                f"method = {method!r}: the scipy backend has one method (use 'auto')",
                field_name="method",
            )
        return "scipy-dop853"
    if method not in METHODS:
        raise ParameterError(
            f"method = {method!r}: expected one of {', '.join(map(repr, METHODS))}",
            field_name="method",
        )
    return AUTO_METHOD if method == "auto" else method


def compiled_inputs(P: np.ndarray, pair: tuple[Any, Any], n_states: list[int],
                    method: str) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(system, packed parameters, kinds, mp1, mp2): the compiled stepper's arguments for
    the machine ``P`` (:func:`vibrosync.machine.dynamics.pack_params`) and its motors."""
    from vibrosync.integrate import dop853 as _dop853

    kinds = np.array([int(pair[0].kind), int(pair[1].kind), n_states[0], n_states[1]],
                     dtype=np.int64)
    mp1 = np.ascontiguousarray(pair[0].pack(), dtype=np.float64)
    mp2 = np.ascontiguousarray(pair[1].pack(), dtype=np.float64)
    if method == "dop853":
        return _dop853.SYSTEM_MACHINE, P, kinds, mp1, mp2
    return _dop853.SYSTEM_FAST, pack_fast(P, kinds, mp1, mp2), kinds, mp1, mp2


def compiled_outcome(status: int, t: float, k_out: int, stats: np.ndarray, y: np.ndarray,
                     window: np.ndarray, lim: np.ndarray, wall: float,
                     n_seg: int) -> tuple[str, float | None, int, SolverStats, str]:
    """(status, t_fail, k_out, SolverStats, message) of a run of the compiled stepper from
    its outcome code, final time and state, stall windows and statistics."""
    st = SolverStats(int(stats[0]), int(stats[1]), int(stats[2]), int(stats[3]), wall,
                     "compiled", n_seg)
    if status == 0:
        return "ok", None, k_out, st, ""
    j = int(stats[4])
    msg = _fail_message(status, j, y.size)
    if status == Status.STALLED:
        i = j - IDX_DPHI
        t_began = float(window[2 * i])
        mean = (y[IDX_PHI + i] - window[2 * i + 1]) / (t - t_began)
        msg += (f": {mean:.4g} rad/s from t = {t_began:.6g} s to {t:.6g} s "
                f"(threshold {lim[3 + 2 * i]:.4g} rad/s)")
        return "stalled", t_began, k_out, st, msg
    return Status(status).label, float(t), k_out, st, msg + f" at t = {t:.6g} s"


def _run_compiled(params, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol,
                  max_step, exact_rotation, mount, progress, method="dop853-fast"):
    from vibrosync.integrate import dop853 as _dop853

    _dop853.refresh_cache()

    system, P, kinds, mp1, mp2 = compiled_inputs(P, pair, n_states, method)
    lim = limits(pair)
    window = np.array([0.0, y0[IDX_PHI], 0.0, y0[IDX_PHI + 1]])
    stats = np.zeros(5, dtype=np.int64)
    ctrl = np.zeros(2)
    y = y0.copy()
    k_out = 0
    # compile (or load from the disk cache) outside the timed region: a call that takes
    # no step (t1 = t0) on scratch copies
    work = np.empty((_dop853.WORK_ROWS, y.size))
    _dop853.integrate(
        system, y.copy(), 0.0, 0.0, 0.0, P, kinds, mp1, mp2, rtol, atol,
        np.zeros(2), max_step, 0.0, t_out[:0], out[:0], 0, lim, window.copy(), 1,
        np.zeros(5, dtype=np.int64), work,
    )

    def advance(t: float, t1: float, t_pause: float) -> tuple[int, float]:
        nonlocal k_out
        status, t, k_out = _dop853.integrate(
            system, y, t, t1, t_pause, P, kinds, mp1, mp2, rtol, atol, ctrl,
            max_step, 0.0, t_out, out, k_out, lim, window, MAX_STEPS, stats, work,
        )
        return status, t

    def between(seg: int, t: float) -> None:
        y[:] = _apply_kick(kicks[seg], y, params, pair, exact_rotation, mount)
        window[:] = (t, y[IDX_PHI], t, y[IDX_PHI + 1])  # stall windows restart at a kick

    status, t, wall, n_seg = run_segments(advance, [k.t for k in kicks] + [t_end], progress,
                                          between)
    return compiled_outcome(status, t, k_out, stats, y, window, lim, wall, n_seg)


def _run_scipy(params, P, pair, n_states, y0, t_end, kicks, t_out, out, rtol, atol,
               max_step, exact_rotation, mount, progress, method="scipy-dop853"):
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
                te[i] = _motors.motor_torque(kinds[i], packs[i], y[IDX_DPHI + i], xs)
                if n_states[i]:
                    dx = np.empty(n_states[i])
                    _motors.motor_derivs(kinds[i], packs[i], y[IDX_DPHI + i], xs, dx)
                    dy[offs[i]:offs[i] + n_states[i]] = dx
        qdd, te_out = nm.accelerations(y[:8], y[8:16], (te[0], te[1]), ideal)
        dy[8:16] = qdd
        return dy, te_out

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return f(t, y)[0]

    lim = limits(pair)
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
        bad |= np.any(np.abs(out[:k_out, list(IDX_DISPLACEMENTS)]) > lim[0], axis=1)
        bad |= np.any(np.abs(out[:k_out, list(IDX_SWINGS)]) > lim[1], axis=1)
        k_bad = int(np.argmax(bad)) if bad.any() else k_out
        # the stall rule on the samples, window by window, restarting at each kick
        stall: tuple[int, float, int] | None = None
        starts = [0.0] + [k.t for k in kicks]
        ends = [k.t for k in kicks] + [t_end]
        ts = t_out[:k_out]
        for i in range(2):
            for a, b in zip(starts, ends, strict=True):
                # a sample at a kick time holds the state before the kick: segment
                # [0, b] first, then (a, b]
                lo = int(np.searchsorted(ts, a, side="right" if a > 0.0 else "left"))
                hi = int(np.searchsorted(ts, b + 1e-12, side="right"))
                hit = _stall_scan(ts[lo:hi], out[lo:hi, IDX_PHI + i], lim[2 + 2 * i],
                                  lim[3 + 2 * i], a)
                if hit is not None:
                    k = lo + hit[0]
                    if stall is None or k < stall[0]:
                        stall = (k, hit[1], i)
                    break
        if stall is not None and stall[0] < k_bad:
            k, t_began, i = stall
            t_det = float(t_out[k])
            phi = out[:k_out, IDX_PHI + i]
            mean = (phi[k] - np.interp(t_began, t_out[:k_out], phi)) / (t_det - t_began)
            status, t_fail = "stalled", t_began
            msg = _fail_message(Status.STALLED, IDX_DPHI + i, n) + (
                f": {mean:.4g} rad/s from t = {t_began:.6g} s to {t_det:.6g} s "
                f"(threshold {lim[3 + 2 * i]:.4g} rad/s)")
            k_out = k + 1
        elif bad.any():
            k = k_bad
            status, t_fail = "diverged", float(t_out[k])
            msg = _fail_message(Status.DIVERGED, 0, n) + f" at t = {t_fail:.6g} s"
            k_out = k
    stats = SolverStats(n_steps, n_rej, n_rhs, int(k_out), wall, "scipy", len(bounds))
    return status, t_fail, k_out, stats, msg
