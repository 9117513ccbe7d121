"""Adaptive DOP853 stepper written in Numba, with the machine's right-hand side inlined.

The explicit Runge-Kutta pair of order 8(5,3) of Dormand and Prince with its 7th-order
dense output (Hairer, Norsett, Wanner, *Solving Ordinary Differential Equations I*, 2nd
ed., Sec. II.5 and II.10, code DOP853): the tableau of :mod:`vibrosync.integrate.tableau`,
the stage arithmetic of :mod:`vibrosync.integrate.kernel`, the error norm of
``scipy.integrate.DOP853`` and a PI step-size controller (Gustafsson; Hairer-Wanner
Sec. IV.2) instead of SciPy's I controller.  Outcome codes: :class:`~vibrosync.integrate.
status.Status`.

The right-hand side is a module-level global (``dynamics.machine_rhs``, plus a test
problem with a known solution used to measure the convergence order), not a function
argument, so that Numba can cache the compiled integrator on disk.  Numba checks only a
cached function's own file; :func:`refresh_cache` (called by the simulator and the
averaging before their first compiled call) drops cached code when a file it inlines has
changed.

Everything here is private; :mod:`vibrosync.simulation` is the public entry point.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numba
import numpy as np

from vibrosync.integrate.kernel import stage_state, weighted_sum
from vibrosync.integrate.status import Status
from vibrosync.integrate.tableau import DOP853 as _TAB
from vibrosync.integrate.tableau import N_STAGES
from vibrosync.machine.dynamics import (
    IDX_DISPLACEMENTS,
    IDX_DPHI,
    IDX_PHI,
    IDX_SWINGS,
    machine_rhs,
    motor_torques,
)
from vibrosync.machine.fast_rhs import fast_rhs

__all__ = [
    "SYSTEM_MACHINE",
    "SYSTEM_TEST",
    "SYSTEM_FAST",
    "STATUS_OK",
    "STATUS_NONFINITE",
    "STATUS_DIVERGED",
    "STATUS_STEP_UNDERFLOW",
    "STATUS_STALLED",
    "STATUS_MAX_STEPS",
    "integrate",
    "WORK_ROWS",
    "rhs",
    "rhs_loop",
    "rhs_cost_loop",
    "refresh_cache",
]

# ---------------------------------------------------------------------- coefficients
# module globals: Numba freezes them into the compiled code as constants
A = np.array(_TAB.A)  # (16, 16), rows 13-15: dense output
B = np.array(_TAB.B)
C = np.array(_TAB.C)
E3 = np.array(_TAB.E3)
E5 = np.array(_TAB.E5)
E53 = np.array([_TAB.E5, _TAB.E3])  # (2, 13): the 5th- and 3rd-order estimators
D = np.array(_TAB.D)  # (4, 16)

SAFETY = 0.9  # fraction of the optimal step taken
MIN_FACTOR = 0.2  # largest decrease of the step in one go
MAX_FACTOR = 10.0  # largest increase of the step in one go
ERR_EXP = 1.0 / 8.0  # the error estimate behaves like h^8 (error_estimator_order 7)
PI_ALPHA = 0.9 * ERR_EXP  # PI controller: h_new = h SAFETY err^-alpha err_old^beta
PI_BETA = 0.4 * ERR_EXP  # tuned on the fig8/fig9 runs: 7 % fewer RHS than (0.7, 0.4)

SYSTEM_MACHINE = 0  # the machine, reference right-hand side (vibrosync.machine.rhs)
SYSTEM_TEST = 1  # a test problem with a known solution
SYSTEM_FAST = 2  # the machine, fast right-hand side (vibrosync.machine.fast_rhs)

#: Rows of the scratch array of :func:`integrate` (stages, dense output, work vectors).
WORK_ROWS = 31

# the codes of Status as plain ints (compile-time constants of the compiled code)
STATUS_OK = int(Status.OK)
STATUS_NONFINITE = int(Status.NONFINITE)
STATUS_DIVERGED = int(Status.DIVERGED)
STATUS_STEP_UNDERFLOW = int(Status.STEP_UNDERFLOW)
STATUS_STALLED = int(Status.STALLED)
STATUS_MAX_STEPS = int(Status.MAX_STEPS)


# ---------------------------------------------------------------------- cache hygiene
#: Modules whose compiled functions inline code of other files (the stepper, the
#: averaging's period map, the right-hand side): their cached code goes when any of the
#: files in _CACHE_DEPS changes.
_CACHE_DEPENDENTS = ("dop853.", "batch.", "rhs.", "fast_rhs.", "period_map.", "kernel.")
_CACHE_DEPS = ("machine/rhs.py", "machine/layout.py", "machine/motor_kernels.py",
               "machine/fast_rhs.py", "machine/trig.py", "integrate/batch.py",
               "analysis/period_map.py",
               "integrate/dop853.py", "integrate/kernel.py", "integrate/tableau.py")
_cache_checked = False


def refresh_cache() -> None:
    """Drop Numba's cached machine code when a module it inlines has changed (once per
    process).

    Numba checks only the source file of the cached function itself; the stepper inlines
    ``dynamics.machine_rhs``, ``motors.motor_torque``/``motor_derivs`` and the stage
    kernel, so an edit of those files would otherwise leave a stale binary.  A stamp of
    their contents is kept beside the cache; on mismatch the index files of the dependent
    modules are removed (best effort: a read-only install simply recompiles in memory).
    """
    global _cache_checked
    if _cache_checked:
        return
    _cache_checked = True
    _drop_stale_cache()


def _drop_stale_cache() -> None:
    pkg = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for name in _CACHE_DEPS:
        try:
            h.update((pkg / name).read_bytes())
        except OSError:
            return
    digest = h.hexdigest()
    dirs = [pkg / d / "__pycache__" for d in (".", "integrate", "machine", "analysis")]
    if os.environ.get("NUMBA_CACHE_DIR"):
        dirs.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    for d in dirs:
        stamp = d / "vibrosync-simulator.stamp"
        try:
            if stamp.exists() and stamp.read_text() == digest:
                continue
            if d.exists():
                for f in d.rglob("*.nb[ic]"):
                    if f.name.startswith(_CACHE_DEPENDENTS):
                        f.unlink(missing_ok=True)
            d.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            pass


# ---------------------------------------------------------------------- right-hand sides
@numba.njit(cache=True, nogil=True, _nrt=False)
def _test_problem(t, y, dy, te):  # pragma: no cover - compiled
    """Non-autonomous nonlinear test problem with a known solution.

    y0' = y0 cos t (y0 = exp(sin t)), y1' = -2 t y1^2 (y1 = 1/(1 + t^2)),
    y2' = y3, y3' = -y2 (y2 = cos t, y3 = -sin t) for y(0) = [1, 1, 1, 0].
    """
    dy[0] = y[0] * math.cos(t)
    dy[1] = -2.0 * t * y[1] * y[1]
    dy[2] = y[3]
    dy[3] = -y[2]
    te[0] = 0.0
    te[1] = 0.0


@numba.njit(cache=True, nogil=True, inline="always")
def _eval(system, t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """Right-hand side of the chosen system (SYSTEM_MACHINE, SYSTEM_TEST, SYSTEM_FAST; for
    SYSTEM_FAST, P is :func:`vibrosync.machine.fast_rhs.pack_fast`'s vector), inlined
    into its callers: the stepper calls the right-hand side directly (one call level)."""
    if system == SYSTEM_FAST:
        fast_rhs(t, y, P, dy, te)
    elif system == SYSTEM_MACHINE:
        machine_rhs(t, y, P, kinds, mp1, mp2, dy, te)
    else:
        _test_problem(t, y, dy, te)


@numba.njit(cache=True, nogil=True)
def rhs(system, t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """:func:`_eval` as a function of its own (callable from Python)."""
    _eval(system, t, y, P, kinds, mp1, mp2, dy, te)


@numba.njit(cache=True, nogil=True)
def rhs_loop(n_calls, y, P, kinds, mp1, mp2):  # pragma: no cover - compiled
    """Call the machine RHS n_calls times inside compiled code (benchmark of its cost)."""
    dy = np.empty_like(y)
    te = np.empty(2)
    acc = 0.0
    yy = y.copy()
    for k in range(n_calls):
        yy[IDX_PHI] = y[IDX_PHI] + 1e-9 * k  # defeat hoisting of the call out of the loop
        machine_rhs(0.0, yy, P, kinds, mp1, mp2, dy, te)
        acc += dy[13]
    return acc


@numba.njit(cache=True, nogil=True, _nrt=False)
def rhs_cost_loop(n_calls, y, P, kinds, mp1, mp2, system, yy, dy, te):  # pragma: no cover
    """Call the right-hand side of ``system`` (SYSTEM_MACHINE, or SYSTEM_FAST with P =
    pack_fast's vector) n_calls times as the stepper calls it: directly, without
    reference counting (yy, dy (n,) and te (2,) scratch).  Benchmark of its cost."""
    acc = 0.0
    for j in range(y.shape[0]):
        yy[j] = y[j]
    for k in range(n_calls):
        yy[IDX_PHI] = y[IDX_PHI] + 1e-9 * k  # defeat hoisting of the call out of the loop
        _eval(system, 0.0, yy, P, kinds, mp1, mp2, dy, te)
        acc += dy[13]
    return acc


@numba.njit(cache=True, nogil=True, _nrt=False)
def _norm(v, scale):  # pragma: no cover - compiled
    s = 0.0
    for j in range(v.shape[0]):
        u = v[j] / scale[j]
        s += u * u
    return math.sqrt(s / v.shape[0])


@numba.njit(cache=True, nogil=True, _nrt=False)
def _initial_step(system, t0, y0, f0, t_bound, max_step, rtol, atol, P, kinds, mp1, mp2,
                  work, work2, scale, te):  # pragma: no cover - compiled
    """Hairer-Norsett-Wanner Sec. II.4 initial step (as scipy's select_initial_step)."""
    n = y0.shape[0]
    for j in range(n):
        scale[j] = atol + abs(y0[j]) * rtol
    d0 = _norm(y0, scale)
    d1 = _norm(f0, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, abs(t_bound - t0))
    for j in range(n):
        work[j] = y0[j] + h0 * f0[j]
    _eval(system, t0 + h0, work, P, kinds, mp1, mp2, work2, te)
    for j in range(n):
        work[j] = work2[j] - f0[j]
    d2 = _norm(work, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** ERR_EXP
    return min(100 * h0, h1, abs(t_bound - t0), max_step)


@numba.njit(cache=True, nogil=True, inline="always")
def _stage(system, s, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te):  # pragma: no cover
    """K[s] = f(t + C[s] h, y + h sum_{m < s} A[s, m] K[m]) (fs, ytmp: scratch rows)."""
    stage_state(s, h, y, K, A, ytmp)
    _eval(system, t + C[s] * h, ytmp, P, kinds, mp1, mp2, fs, te)
    for j in range(y.shape[0]):
        K[s, j] = fs[j]


@numba.njit(cache=True, nogil=True, inline="always")
def _dense_row(r, h, K, F, acc):  # pragma: no cover - compiled
    """F[3 + r] = h sum_m D[r, m] K[m] (a dense-output coefficient row)."""
    weighted_sum(D, r, 16, K, acc)
    for j in range(acc.shape[0]):
        F[3 + r, j] = h * acc[j]


@numba.njit(cache=True, nogil=True, inline="always")
def _done(status, t, h_abs, err_old, ctrl, k_out):  # pragma: no cover - compiled
    ctrl[0] = h_abs
    ctrl[1] = err_old
    return status, t, k_out


@numba.njit(cache=True, nogil=True, _nrt=False)
def integrate(system, y, t0, t1, t_pause, P, kinds, mp1, mp2, rtol, atol, ctrl, max_step,
              fixed_step, t_out, out, k_out, limits, stall_window, max_steps, stats,
              work):  # pragma: no cover - compiled
    """Integrate y' = f(t, y) from t0 to t1 in place (y holds the final state).

    Parameters: system (SYSTEM_MACHINE, SYSTEM_FAST: the machine with the reference or
    the fast right-hand side; SYSTEM_TEST: the test problem); y (n,) initial state,
    overwritten;
    t_pause: return early after the first accepted step reaching t_pause (steps are not
    cut there; call again to continue: the run is then the same as without the pause);
    P, kinds, mp1, mp2 (see dynamics.machine_rhs; for SYSTEM_FAST, P is pack_fast's
    vector and kinds, mp1, mp2 still give the torques at the samples); rtol, atol; ctrl (2,) in/out
    [step size (<= 0 on entry: automatic), previous error norm of the PI controller];
    max_step; fixed_step (> 0: take constant steps of that size, no error control);
    t_out (m,) sample times (sorted), out (m, n + 2) rows [state, te1, te2] written for
    t0 < t_out[k] <= t1 starting at index k_out (t_out[k_out] == t0 is written too);
    limits = [max |x|, |y| (m), max |psi| (rad), window1 (s), threshold1 (rad/s),
    window2, threshold2]: a rotor whose mean speed over a window of at least window_i
    (its phase advance divided by the elapsed time) is below threshold_i is stalled
    (window_i <= 0: no check); stall_window (4,) in/out [t_start1, phi_start1, t_start2,
    phi_start2], the start of each rotor's current window (left at the stalled window's
    start on STATUS_STALLED); max_steps; stats (5,) int64 accumulated [n_steps,
    n_rejected, n_rhs, n_rhs_output, fail_index]; work (WORK_ROWS, n) scratch (its
    contents on entry do not matter).  Allocates nothing (compiled without Numba's
    reference counting: no atomic operation in the loop).

    Returns (status, t_reached, k_out_next).
    """
    n = y.shape[0]
    K = work[0:16]  # stages; K[12] = f(t + h, y_new) (first same as last)
    F = work[16:23]  # dense-output coefficients of the last step
    ynew = work[23]
    ytmp = work[24]
    scale = work[25]
    a5 = work[26]
    a3 = work[27]
    acc = work[28]
    fs = work[29]
    te = work[30, 0:2]
    for m in range(16):
        for j in range(n):
            K[m, j] = 0.0
    te[0] = 0.0
    te[1] = 0.0
    m_out = t_out.shape[0]

    t = t0
    h_abs = ctrl[0]
    err_old = ctrl[1] if ctrl[1] > 0.0 else 1e-4
    _eval(system, t, y, P, kinds, mp1, mp2, fs, te)
    for j in range(n):
        K[0, j] = fs[j]
    stats[2] += 1
    for j in range(n):
        if not math.isfinite(K[0, j]) or not math.isfinite(y[j]):
            stats[4] = j
            return _done(STATUS_NONFINITE, t, h_abs, err_old, ctrl, k_out)
    if k_out < m_out and t_out[k_out] <= t0:
        for j in range(n):
            out[k_out, j] = y[j]
        out[k_out, n] = te[0]
        out[k_out, n + 1] = te[1]
        k_out += 1

    if t1 <= t0:
        return _done(STATUS_OK, t, h_abs, err_old, ctrl, k_out)
    if fixed_step > 0.0:
        h_abs = fixed_step
    elif ctrl[0] > 0.0:
        h_abs = min(ctrl[0], max_step)
    else:
        h_abs = _initial_step(system, t, y, K[0], t1, max_step, rtol, atol, P, kinds, mp1,
                              mp2, ytmp, acc, scale, te)
        stats[2] += 1
    n_steps = 0

    while t < t1:
        if n_steps >= max_steps:
            return _done(STATUS_MAX_STEPS, t, h_abs, err_old, ctrl, k_out)
        min_step = 10.0 * (np.nextafter(t, np.inf) - t)
        rejected = False
        while True:
            if h_abs < min_step:
                return _done(STATUS_STEP_UNDERFLOW, t, h_abs, err_old, ctrl, k_out)
            t_new = t + h_abs
            if t_new > t1 - 1e-9 * h_abs:  # no sliver of a last step
                t_new = t1
            h = t_new - t
            # --- the twelve stages (K[0] is f(t, y), first same as last), then
            # y_new = y + h sum B K (row 12 of A is B) and K[12] = f(t_new, y_new).
            # Spelled out with constant stage numbers: see vibrosync.integrate.kernel.
            _stage(system, 1, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 2, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 3, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 4, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 5, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 6, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 7, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 8, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 9, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 10, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 11, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            stage_state(N_STAGES, h, y, K, A, ynew)
            _eval(system, t_new, ynew, P, kinds, mp1, mp2, fs, te)
            for j in range(n):
                K[N_STAGES, j] = fs[j]
            stats[2] += N_STAGES
            if fixed_step > 0.0:
                err = 0.0
                break
            # --- error norm of scipy's DOP853 (combined 5th and 3rd order estimates)
            weighted_sum(E53, 0, N_STAGES + 1, K, a5)
            weighted_sum(E53, 1, N_STAGES + 1, K, a3)
            e5 = 0.0
            e3 = 0.0
            for j in range(n):
                scale[j] = atol + max(abs(y[j]), abs(ynew[j])) * rtol
                r5 = a5[j] / scale[j]
                r3 = a3[j] / scale[j]
                e5 += r5 * r5
                e3 += r3 * r3
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if not math.isfinite(err):
                # a stage blew up: shrink hard and retry (a genuine blow-up ends in
                # STEP_UNDERFLOW or in the non-finite check of an accepted step)
                h_abs *= MIN_FACTOR
                rejected = True
                stats[1] += 1
                continue
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = SAFETY * err ** (-PI_ALPHA) * err_old ** PI_BETA
                    factor = min(MAX_FACTOR, max(MIN_FACTOR, factor))
                if rejected:
                    factor = min(1.0, factor)
                err_old = max(err, 1e-4)
                h_next = h_abs * factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * err ** (-ERR_EXP))
            rejected = True
            stats[1] += 1

        if fixed_step > 0.0:
            h_next = fixed_step
        n_steps += 1
        stats[0] += 1

        # --- dense output for the samples in (t, t_new]
        if k_out < m_out and t_out[k_out] <= t_new:
            _stage(system, 13, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 14, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            _stage(system, 15, t, h, y, K, ytmp, fs, P, kinds, mp1, mp2, te)
            stats[2] += 3
            for j in range(n):
                dyj = ynew[j] - y[j]
                F[0, j] = dyj
                F[1, j] = h * K[0, j] - dyj
                F[2, j] = 2.0 * dyj - h * (K[N_STAGES, j] + K[0, j])
            _dense_row(0, h, K, F, acc)
            _dense_row(1, h, K, F, acc)
            _dense_row(2, h, K, F, acc)
            _dense_row(3, h, K, F, acc)
            while k_out < m_out and t_out[k_out] <= t_new:
                x = (t_out[k_out] - t) / h
                for j in range(n):
                    v = 0.0
                    for i in range(7):
                        v += F[6 - i, j]
                        if i % 2 == 0:
                            v *= x
                        else:
                            v *= 1.0 - x
                    ytmp[j] = v + y[j]
                # the torques at the sample: from the motor models when no rotor is an
                # ideal drive (its torque is a constraint force: the whole RHS then)
                if system == SYSTEM_TEST or not motor_torques(ytmp, kinds, mp1, mp2, te):
                    _eval(system, t_out[k_out], ytmp, P, kinds, mp1, mp2, a5, te)
                    stats[3] += 1
                for j in range(n):
                    out[k_out, j] = ytmp[j]
                out[k_out, n] = te[0]
                out[k_out, n + 1] = te[1]
                k_out += 1

        # --- accept
        t = t_new
        for j in range(n):
            y[j] = ynew[j]
            K[0, j] = K[N_STAGES, j]
        h_abs = min(h_next, max_step)

        # --- health checks of the accepted state
        for j in range(n):
            if not math.isfinite(y[j]) or not math.isfinite(K[0, j]):
                stats[4] = j
                return _done(STATUS_NONFINITE, t, h_abs, err_old, ctrl, k_out)
        if system != SYSTEM_TEST:
            for j in IDX_DISPLACEMENTS:
                if abs(y[j]) > limits[0]:
                    stats[4] = j
                    return _done(STATUS_DIVERGED, t, h_abs, err_old, ctrl, k_out)
            for j in IDX_SWINGS:
                if abs(y[j]) > limits[1]:
                    stats[4] = j
                    return _done(STATUS_DIVERGED, t, h_abs, err_old, ctrl, k_out)
            for i in range(2):
                window = limits[2 + 2 * i]
                if window > 0.0:
                    elapsed = t - stall_window[2 * i]
                    if elapsed >= window:
                        mean = (y[IDX_PHI + i] - stall_window[2 * i + 1]) / elapsed
                        if mean < limits[3 + 2 * i]:
                            stats[4] = IDX_DPHI + i
                            return _done(STATUS_STALLED, t, h_abs, err_old, ctrl, k_out)
                        stall_window[2 * i] = t
                        stall_window[2 * i + 1] = y[IDX_PHI + i]
        if t >= t_pause and t < t1:
            return _done(STATUS_OK, t, h_abs, err_old, ctrl, k_out)
    return _done(STATUS_OK, t, h_abs, err_old, ctrl, k_out)
