"""The motor models on the compiled side: torque and electrical derivatives (Numba).

:func:`motor_torque` and :func:`motor_derivs` (and the fused :func:`motor_eval`) take
``(kind, p, omega, x[, dx])`` with ``p = model.pack()`` and ``x`` the model's electrical
states (length ``n_states``, possibly 0); they allocate nothing and are inlined into the
compiled right-hand side (:mod:`vibrosync.machine.dynamics`).  The pack() layouts are
documented in :mod:`vibrosync.machine.motor_models`.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["motor_torque", "motor_derivs", "motor_eval"]


# compiled right-hand side).  Measured here: a call of motor_torque from a compiled loop
# costs about 30 ns when it is a real call and 1-3 ns inlined; motor_eval (d-q) ~10 ns.
@numba.njit(cache=True, nogil=True, inline="always")
def motor_torque(kind: int, p: np.ndarray, omega: float, x: np.ndarray) -> float:
    """Motor torque (N*m) at mechanical speed omega (rad/s) and electrical states x.

    kind 0 (ideal drive): 0.0 -- the simulator computes the constraint torque itself.
    kind 1 (Kloss): 2 Tb s sb / (s^2 + sb^2), s = (ws - omega)/ws, p = [ws, Tb, sb, ...].
    kind 2 (d-q): 1.5 pp (Lm/D)(psi_sq psi_rd - psi_sd psi_rq) (Krause, torque equation).
    Unknown kind: nan (no exceptions in compiled code).
    """
    if kind == 1:
        ws = p[0]
        sb = p[2]
        s = (ws - omega) / ws
        return 2.0 * p[1] * s * sb / (s * s + sb * sb)
    if kind == 2:
        return 1.5 * p[1] * p[11] * (x[1] * x[2] - x[0] * x[3])
    if kind == 0:
        return 0.0
    return np.nan


@numba.njit(cache=True, nogil=True, inline="always")
def motor_derivs(kind: int, p: np.ndarray, omega: float, x: np.ndarray, dx: np.ndarray) -> None:
    """Write d/dt of the electrical states into dx (kind 2 only; kinds 0, 1: nothing).

    d-q flux equations in the synchronous frame (Krause), p as in DQMotor.pack:
        d psi_sd = vsd - Rs i_sd + we psi_sq      d psi_rd = -Rr i_rd + (we - pp omega) psi_rq
        d psi_sq = vsq - Rs i_sq - we psi_sd      d psi_rq = -Rr i_rq - (we - pp omega) psi_rd
    with i_s = (Lr psi_s - Lm psi_r)/D, i_r = (Ls psi_r - Lm psi_s)/D.
    """
    if kind == 2:
        we, Rs, Rr = p[2], p[3], p[4]  # supply frequency, resistances
        a, b, c = p[10], p[11], p[12]  # Lr/D, Lm/D, Ls/D
        sw = we - p[1] * omega  # slip frequency
        psd, psq, prd, prq = x[0], x[1], x[2], x[3]
        isd = a * psd - b * prd
        isq = a * psq - b * prq
        ird = c * prd - b * psd
        irq = c * prq - b * psq
        dx[0] = p[8] - Rs * isd + we * psq
        dx[1] = p[9] - Rs * isq - we * psd
        dx[2] = -Rr * ird + sw * prq
        dx[3] = -Rr * irq - sw * prd


@numba.njit(cache=True, nogil=True, inline="always")
def motor_eval(kind: int, p: np.ndarray, omega: float, x: np.ndarray, dx: np.ndarray) -> float:
    """motor_derivs and motor_torque in one call: writes dx, returns the torque (N*m)."""
    motor_derivs(kind, p, omega, x, dx)
    return motor_torque(kind, p, omega, x)
