"""The system block of generated machines: what the one stepper loop calls.

:mod:`vibrosync.machines.compiled` writes one module per machine structure: the text of
:mod:`vibrosync.integrate.stepper` (the package's one DOP853 stepper loop) with its
system block replaced by the text of this file between the ``hooks`` marks, in which
the ``machine`` block (here a small test problem with a known solution, so that this
file is a working module that the tests integrate) is replaced by the generated
right-hand side ``rhs(t, y, P, kinds, MP, dy, te)`` and ``torques(t, y, kinds, MP, te)``.
The hooks give the stepper the four names of a system block (the contract is in
:mod:`vibrosync.integrate.systems`) for a machine of N_BODIES bodies and N_EXCITERS
rotors; the stepper's ``mp1`` is the motors' table MP (one row each), ``system`` and
``mp2`` are not used.  :func:`rhs_loop` measures the right-hand side's cost.

State layout: x, y, psi of each body, then the phases, then all velocities, then the
motors' states.  ``kinds`` = [kind_i..., n_states_i..., offset_i...] (kind -1 free rotor,
0 ideal drive, 1 Kloss, 2 d-q).  Health limits = [max |x|, |y| (m), max |psi| (rad),
window_i (s), threshold_i (rad/s) ...] and stall windows [t_start_i, phi_start_i ...]
(the rule of :func:`vibrosync.integrate.health.stalled`); the failing component of a
stall is the rotor's speed.
"""

from __future__ import annotations

import numba
import numpy as np

# isort: split
# --- hooks: begin
from vibrosync.integrate.health import stalled
from vibrosync.integrate.status import STATUS_DIVERGED, STATUS_OK, STATUS_STALLED

# --- machine: begin (replaced by the generated machine)
N_BODIES = 0
N_EXCITERS = 1


@numba.njit(cache=True, nogil=True)
def rhs(t, y, P, kinds, MP, dy, te):  # pragma: no cover - compiled
    """Test problem: y0'' = -P[0]^2 y0 (y = [y0, y0']), te[0] = P[0] t (a known torque)."""
    dy[0] = y[1]
    dy[1] = -P[0] * P[0] * y[0]
    te[0] = P[0] * t


@numba.njit(cache=True, nogil=True)
def torques(t, y, kinds, MP, te):  # pragma: no cover - compiled
    """The torques at a sample without the whole right-hand side (False: not possible)."""
    return False
# --- machine: end


#: torques written by the right-hand side (one per rotor; te has at least one entry)
N_TE = max(N_EXCITERS, 1)


@numba.njit(cache=True, nogil=True, inline="always")
def evaluate(system, t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """The generated right-hand side (mp1: the motors' table MP)."""
    rhs(t, y, P, kinds, mp1, dy, te)


@numba.njit(cache=True, nogil=True, inline="always")
def sample_torques(system, t, y, kinds, mp1, mp2, te):  # pragma: no cover - compiled
    """The motors' torques at a sample (False when a rotor is an ideal drive)."""
    return torques(t, y, kinds, mp1, te)


@numba.njit(cache=True, nogil=True, inline="always")
def check_state(system, t, y, limits, stall_window, stats):  # pragma: no cover - compiled
    """Each body's limits, then each rotor's stall rule (module docstring)."""
    for b in range(N_BODIES):
        for j in (3 * b, 3 * b + 1):
            if abs(y[j]) > limits[0]:
                stats[4] = j
                return STATUS_DIVERGED
        if abs(y[3 * b + 2]) > limits[1]:
            stats[4] = 3 * b + 2
            return STATUS_DIVERGED
    i_phi = 3 * N_BODIES
    for i in range(N_EXCITERS):
        if stalled(i, t, y[i_phi + i], limits, stall_window):
            stats[4] = i_phi + 3 * N_BODIES + N_EXCITERS + i
            return STATUS_STALLED
    return STATUS_OK


@numba.njit(cache=True, nogil=True)
def rhs_loop(n_calls, y, P, kinds, MP):  # pragma: no cover - compiled
    """Call the right-hand side n_calls times inside compiled code (its cost)."""
    dy = np.empty_like(y)
    te = np.empty(N_TE)
    acc = 0.0
    yy = y.copy()
    j = 3 * N_BODIES
    for k in range(n_calls):
        yy[j] = y[j] + 1e-9 * k  # defeat hoisting of the call out of the loop
        rhs(0.0, yy, P, kinds, MP, dy, te)
        acc += dy[y.shape[0] - 1] + dy[0]
    return acc
# --- hooks: end
