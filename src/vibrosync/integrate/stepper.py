"""The adaptive DOP853 stepper: the one written-out stepper loop of the package.

The explicit Runge-Kutta pair of order 8(5,3) of Dormand and Prince with its 7th-order
dense output (Hairer, Norsett, Wanner, *Solving Ordinary Differential Equations I*, 2nd
ed., Sec. II.5 and II.10, code DOP853): the tableau of :mod:`vibrosync.integrate.tableau`,
the stage arithmetic of :mod:`vibrosync.integrate.kernel`, the error norm of
``scipy.integrate.DOP853`` and a PI step-size controller (Gustafsson; Hairer-Wanner
Sec. IV.2) instead of SciPy's I controller; dense output only on steps that have samples;
the health checks of every accepted state.  Outcome codes:
:class:`~vibrosync.integrate.status.Status`.

**One loop, two kinds of machine.**  The loop calls the machine through the four names of
its *system block* (N_TE, evaluate, sample_torques, check_state; their contract is in
:mod:`vibrosync.integrate.systems`).  As a module, this file is the paper machine's
stepper: its system block imports :mod:`vibrosync.integrate.systems` (the reference and
the fast right-hand side of the paper's machine, and a test problem).  For a machine
described in a file, :mod:`vibrosync.machines.compiled` writes a module per machine
structure made of this file's text with the system block replaced by the generated
right-hand side and the hooks of :mod:`vibrosync.machines.stepper`
(:func:`instantiate`): the generated machines run this loop, operation for operation.

Why a template and not the right-hand side as an argument: Numba (0.68) caches a
compiled function on disk only when what it calls are globals it can name.  Measured
with a loop of 10^7 calls of a small right-hand side, ``@njit(cache=True)`` on both, in
two processes one after the other: with the right-hand side a global, the second
process loads the loop from the cache (1 hit, 0 misses; first call 0.01 s against
0.27 s); with the right-hand side passed as a dispatcher argument, every process
compiles the loop again (0 hits, 1 miss per right-hand side; first call 1.5-1.7 s),
whether that right-hand side lives in a package module or in a module loaded from a file
as the generated ones are.  A module per right-hand side keeps what the paper machine's
stepper had: the right-hand side inlined into the stage loop, one cache entry per module
found by a second process, and the generated modules' cache files beside them in the
machines' cache folder as before.

Everything here is private; :mod:`vibrosync.simulation` and
:func:`vibrosync.machines.simulate_machine` are the public entry points.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vibrosync.integrate.kernel import stage_state, weighted_sum
from vibrosync.integrate.status import (
    STATUS_MAX_STEPS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
)
from vibrosync.integrate.tableau import DOP853 as _TAB
from vibrosync.integrate.tableau import N_STAGES

# isort: split
# --- system: begin (a generated machine's module has its own system block here)
from vibrosync.integrate.systems import N_TE, check_state, evaluate, sample_torques

# --- system: end

__all__ = ["integrate", "WORK_ROWS", "SYSTEM_MARKS"]

#: The lines that open and close the system block (:mod:`vibrosync.machines.compiled`).
SYSTEM_MARKS = ("# --- system: begin", "# --- system: end")

# ---------------------------------------------------------------------- coefficients
# module globals: Numba freezes them into the compiled code as constants
A = np.array(_TAB.A)  # (16, 16), rows 13-15: dense output
C = np.array(_TAB.C)
E53 = np.array([_TAB.E5, _TAB.E3])  # (2, 13): the 5th- and 3rd-order estimators
D = np.array(_TAB.D)  # (4, 16)

SAFETY = 0.9  # fraction of the optimal step taken
MIN_FACTOR = 0.2  # largest decrease of the step in one go
MAX_FACTOR = 10.0  # largest increase of the step in one go
ERR_EXP = 1.0 / 8.0  # the error estimate behaves like h^8 (error_estimator_order 7)
PI_ALPHA = 0.9 * ERR_EXP  # PI controller: h_new = h SAFETY err^-alpha err_old^beta
PI_BETA = 0.4 * ERR_EXP  # tuned on the fig8/fig9 runs: 7 % fewer RHS than (0.7, 0.4)

#: Rows of the scratch array of :func:`integrate` (stages, dense output, work vectors).
WORK_ROWS = 31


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
    evaluate(system, t0 + h0, work, P, kinds, mp1, mp2, work2, te)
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
    evaluate(system, t + C[s] * h, ytmp, P, kinds, mp1, mp2, fs, te)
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

    Parameters: system (the system block's selector: for the paper machine
    SYSTEM_MACHINE, SYSTEM_FAST: the reference or the fast right-hand side; SYSTEM_TEST:
    the test problem; ignored by generated machines); y (n,) initial state, overwritten;
    t_pause: return early after the first accepted step reaching t_pause (steps are not
    cut there; call again to continue: the run is then the same as without the pause);
    P, kinds, mp1, mp2: the right-hand side's data (the paper machine: see
    dynamics.machine_rhs; for SYSTEM_FAST, P is pack_fast's vector and kinds, mp1, mp2
    still give the torques at the samples; a generated machine: its packed parameters,
    motor kinds and counts, and the motors' rows as mp1); rtol, atol; ctrl (2,) in/out
    [step size (<= 0 on entry: automatic), previous error norm of the PI controller];
    max_step; fixed_step (> 0: take constant steps of that size, no error control);
    t_out (m,) sample times (sorted), out (m, n + N_TE) rows [state, te...] written for
    t0 < t_out[k] <= t1 starting at index k_out (t_out[k_out] == t0 is written too);
    limits and stall_window (in/out): the system block's health limits (for the paper
    machine [max |x|, |y| (m), max |psi| (rad), window1 (s), threshold1 (rad/s), window2,
    threshold2] and [t_start1, phi_start1, t_start2, phi_start2], see
    :func:`vibrosync.integrate.health.stalled`; left at the stalled window's start on
    STATUS_STALLED); max_steps; stats (5,) int64 accumulated [n_steps, n_rejected,
    n_rhs, n_rhs_output, fail_index]; work (WORK_ROWS, n) scratch (its contents on entry
    do not matter).  Allocates nothing (compiled without Numba's reference counting: no
    atomic operation in the loop).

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
    te = work[30, 0:N_TE]
    for m in range(16):
        for j in range(n):
            K[m, j] = 0.0
    for i in range(N_TE):
        te[i] = 0.0
    m_out = t_out.shape[0]
    n_te = out.shape[1] - n

    t = t0
    h_abs = ctrl[0]
    err_old = ctrl[1] if ctrl[1] > 0.0 else 1e-4
    evaluate(system, t, y, P, kinds, mp1, mp2, fs, te)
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
        for i in range(n_te):
            out[k_out, n + i] = te[i]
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
            evaluate(system, t_new, ynew, P, kinds, mp1, mp2, fs, te)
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
                # the torques at the sample: from the motor models when possible (an
                # ideal drive's torque is a constraint force: the whole RHS then)
                if not sample_torques(system, t_out[k_out], ytmp, kinds, mp1, mp2, te):
                    evaluate(system, t_out[k_out], ytmp, P, kinds, mp1, mp2, a5, te)
                    stats[3] += 1
                for j in range(n):
                    out[k_out, j] = ytmp[j]
                for i in range(n_te):
                    out[k_out, n + i] = te[i]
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
        status = check_state(system, t, y, limits, stall_window, stats)
        if status != STATUS_OK:
            return _done(status, t, h_abs, err_old, ctrl, k_out)
        if t >= t_pause and t < t1:
            return _done(STATUS_OK, t, h_abs, err_old, ctrl, k_out)
    return _done(STATUS_OK, t, h_abs, err_old, ctrl, k_out)
