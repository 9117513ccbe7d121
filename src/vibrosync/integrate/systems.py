"""The system block of the paper machine's stepper: right-hand sides, sample torques and
health checks that :func:`vibrosync.integrate.stepper.integrate` inlines.

A system block gives the one stepper loop of :mod:`vibrosync.integrate.stepper` four
names (a generated machine's module has its own, :mod:`vibrosync.machines.stepper`):

* ``N_TE``: how many torques the right-hand side writes (te has N_TE entries);
* ``evaluate(system, t, y, P, kinds, mp1, mp2, dy, te)``: dy = f(t, y), te the torques;
* ``sample_torques(system, t, y, kinds, mp1, mp2, te)``: the torques at a dense-output
  sample without the whole right-hand side (False: not possible, the stepper then calls
  evaluate);
* ``check_state(system, t, y, limits, stall_window, stats)``: the health checks of an
  accepted state (a status code; stats[4] = the failing component).

Here ``system`` selects one of three right-hand sides at run time: SYSTEM_MACHINE, the
paper machine's reference right-hand side (:func:`vibrosync.machine.rhs.machine_rhs`,
Eqs. 1-4 of the paper with the motors' equations); SYSTEM_FAST, its fast twin
(:func:`vibrosync.machine.fast_rhs.fast_rhs`, P its packed vector); SYSTEM_TEST, a
problem with a known solution that the tests use to measure the order.  They are
module globals, not function arguments, so that Numba caches the compiled stepper.
"""

from __future__ import annotations

import math

import numba

from vibrosync.integrate.health import stalled
from vibrosync.integrate.status import STATUS_DIVERGED, STATUS_OK, STATUS_STALLED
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
    "N_TE",
    "evaluate",
    "sample_torques",
    "check_state",
]

SYSTEM_MACHINE = 0  # the machine, reference right-hand side (vibrosync.machine.rhs)
SYSTEM_TEST = 1  # a test problem with a known solution
SYSTEM_FAST = 2  # the machine, fast right-hand side (vibrosync.machine.fast_rhs)

#: torques written by the right-hand side (te1, te2 of the paper's two rotors)
N_TE = 2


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
def evaluate(system, t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """Right-hand side of the chosen system (SYSTEM_MACHINE, SYSTEM_TEST, SYSTEM_FAST; for
    SYSTEM_FAST, P is :func:`vibrosync.machine.fast_rhs.pack_fast`'s vector), inlined
    into its callers: the stepper calls the right-hand side directly (one call level)."""
    if system == SYSTEM_FAST:
        fast_rhs(t, y, P, dy, te)
    elif system == SYSTEM_MACHINE:
        machine_rhs(t, y, P, kinds, mp1, mp2, dy, te)
    else:
        _test_problem(t, y, dy, te)


@numba.njit(cache=True, nogil=True, inline="always")
def sample_torques(system, t, y, kinds, mp1, mp2, te):  # pragma: no cover - compiled
    """The torques at a sample from the motor models (False when a rotor is an ideal
    drive, whose torque is a constraint force, or for the test problem)."""
    if system == SYSTEM_TEST:
        return False
    return motor_torques(y, kinds, mp1, mp2, te)


@numba.njit(cache=True, nogil=True, inline="always")
def check_state(system, t, y, limits, stall_window, stats):  # pragma: no cover - compiled
    """The machine's limits (limits = [max |x|, |y| (m), max |psi| (rad), window1 (s),
    threshold1 (rad/s), window2, threshold2]) and the stall rule of
    :func:`vibrosync.integrate.health.stalled` for both rotors."""
    if system == SYSTEM_TEST:
        return STATUS_OK
    for j in IDX_DISPLACEMENTS:
        if abs(y[j]) > limits[0]:
            stats[4] = j
            return STATUS_DIVERGED
    for j in IDX_SWINGS:
        if abs(y[j]) > limits[1]:
            stats[4] = j
            return STATUS_DIVERGED
    for i in range(2):
        if stalled(i, t, y[IDX_PHI + i], limits, stall_window):
            stats[4] = IDX_DPHI + i
            return STATUS_STALLED
    return STATUS_OK
