"""The machine's compiled right-hand side (Numba), hand-written and tested against the SymPy
derivation of :mod:`vibrosync.machine.symbolic` to round-off.  The conventions are those of
:mod:`vibrosync.machine.dynamics`; the packed parameters are read by name
(:mod:`vibrosync.machine.layout`).  It is the reference: the one behind
``simulate(method="dop853")``, whose results stay the same to the last bit;
:mod:`vibrosync.machine.fast_rhs` evaluates the same equations with fewer instructions.
"""

from __future__ import annotations

import math

import numba

from vibrosync.machine import layout as L
from vibrosync.machine.motor_kernels import motor_derivs, motor_torque

__all__ = ["machine_rhs", "motor_torques"]


# ======================================================================================
# Fast numerical right-hand side (Numba)
# ======================================================================================
@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def _rotor(P, i, sph, cph, dph, spsi, cpsi, vx2, vy2, w2):  # pragma: no cover - compiled
    """Contributions of EB i to the IB block and its own row (Eq. 6 with Eq. 5's T, V).

    With alpha = phi_i - psi2 (exact) or phi_i (linearized), w = R(psi2) J e_hat =
    (-cos alpha, sin alpha), n = dw/dalpha = (sin alpha, cos alpha), sigma = s_i . e_hat,
    a = mo_i r, p = psi2' - phi_i':

    * mass matrix: M[x2,psi2] += a w_x, M[y2,psi2] += a w_y, M[psi2,psi2] += 2 a sigma,
      coupling column b = M[(x2, y2, psi2), phi_i] = -a (w_x, w_y, sigma + r);
    * velocity terms c (moved to the right): c_x2 = a n_x alpha' p, c_y2 = a n_y alpha' p,
      c_psi2 = a sigma' phi'(2 psi2' - phi') [+ a (v2 . n) phi' linearized],
      c_phi = -a sigma' psi2'^2 [- a (v2 . n) psi2' linearized];
    * gravity: + mo g r sin(alpha) on phi_i, - mo g r sin(alpha) on psi2 (exact only).

    Returns (dFx, dFy, dFpsi, dA13, dA23, dA33, b0, b1, b2, Fphi) with Fphi the rotor's
    generalized force without the motor torque.
    """
    exact = P[L.P_EXACT] != 0.0
    if exact:  # sin, cos and rate of the angle phi - psi2 of the eccentric in the IB frame
        sa, ca, dal = sph * cpsi - cph * spsi, cph * cpsi + sph * spsi, dph - w2
    else:
        sa, ca, dal = sph, cph, dph
    a = P[L.P_A1 + i]
    r = P[L.P_R]
    sx = P[L.P_S1X + 2 * i]
    sy = P[L.P_S1Y + 2 * i]
    wgt = P[L.P_MO1 + i] * P[L.P_G] * r  # mo_i g r
    wx = -ca
    wy = sa
    nx = sa
    ny = ca
    sig = sx * sph + sy * cph
    dsig = sx * cph - sy * sph
    pp = w2 - dph
    vn = vx2 * nx + vy2 * ny
    dFx = -a * nx * dal * pp
    dFy = -a * ny * dal * pp
    dFp = -a * dsig * dph * (2.0 * w2 - dph)
    if exact:
        dFp -= wgt * sa
        cphi = -a * dsig * w2 * w2
    else:
        dFp -= a * vn * dph
        cphi = -a * vn * w2 - a * dsig * w2 * w2
    Fphi = -P[L.P_F1 + i] * dph + wgt * sa - cphi
    return dFx, dFy, dFp, a * wx, a * wy, 2.0 * a * sig, -a * wx, -a * wy, -a * (sig + r), Fphi


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def _eliminate_rotor(S11, S22, S33, S12, S13, S23, Fx, Fy, Fp, b0, b1, b2, Fphi, Jo):
    """One rotor's Schur-complement update of the IB block: S -= b b^T / Jo,
    F -= b Fphi / Jo (b = the rotor's coupling row, Fphi its generalized force)."""
    inv = 1.0 / Jo
    f = Fphi * inv
    return (S11 - b0 * b0 * inv, S22 - b1 * b1 * inv, S33 - b2 * b2 * inv,
            S12 - b0 * b1 * inv, S13 - b0 * b2 * inv, S23 - b1 * b2 * inv,
            Fx - b0 * f, Fy - b1 * f, Fp - b2 * f)


# _nrt=False: compiled without Numba's reference counting (it allocates nothing): the
# counts on its seven array arguments were atomic operations at every call, 55 of the
# 125 ns a call took (measured in a compiled loop); the arithmetic is unchanged.
@numba.njit(cache=True, nogil=True, inline="always")
def state(y):  # pragma: no cover - compiled
    """The 16 mechanical coordinates and velocities by name (layout of the module docstring):
    x1, y1, psi1, x2, y2, psi2, phi1, phi2, then their derivatives in the same order."""
    return (y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7],
            y[8], y[9], y[10], y[11], y[12], y[13], y[14], y[15])


@numba.njit(cache=True, nogil=True, inline="always")
def ib_block(P, c1, c2, Fx, Fy, Fp):  # pragma: no cover - compiled
    """The IB's generalized forces and its 3 x 3 mass block with both rotors' terms added
    (c1, c2 from the rotor terms; P any vector that starts with the packed layout):
    (Fx, Fy, Fp, S11, S22, S33, S12, S13, S23)."""
    return (Fx + (c1[0] + c2[0]), Fy + (c1[1] + c2[1]), Fp + (c1[2] + c2[2]),
            P[L.P_M2], P[L.P_M2], P[L.P_J2] + c1[5] + c2[5], 0.0, c1[3] + c2[3],
            c1[4] + c2[4])


@numba.njit(cache=True, fastmath=False, nogil=True, _nrt=False)
def machine_rhs(t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """d(state)/dt of the machine (Eq. 6 with T, V, D of Eq. 5; see module docstring).

    y = [q (8), qdot (8), motor-1 states, motor-2 states]; P = :func:`pack_params`;
    kinds = [kind1, kind2, n_states1, n_states2] with kind -1 free rotor (no torque),
    0 ideal drive (phi_i'' = 0; te[i] receives the torque the drive must supply),
    1 Kloss, 2 d-q (:mod:`vibrosync.machine.motors`); mp1, mp2 = motor.pack().  Writes dy and the
    motor torques te[0], te[1] (N*m).  Allocates nothing.

    The 8 x 8 mass matrix is solved by hand: the VB rows are diagonal; the rotor rows are
    eliminated by a Schur complement onto the 3 x 3 IB block (x2, y2, psi2), which is
    solved by cofactors.
    """
    x1, yy1, p1, x2, yy2, p2, ph1, ph2, vx1, vy1, w1, vx2, vy2, w2, dph1, dph2 = state(y)
    for k in range(8):
        dy[k] = y[8 + k]

    # VB (decoupled inertially): M1 x1'' = -fx1 (x1' - x2') - kx1 (x1 - x2), etc.
    tq1 = -P[L.P_FPSI1] * (w1 - w2) - P[L.P_KPSI1] * (p1 - p2)
    dy[8] = (-P[L.P_FX1] * (vx1 - vx2) - P[L.P_KX1] * (x1 - x2)) / P[L.P_M1]
    dy[9] = (-P[L.P_FY1] * (vy1 - vy2) - P[L.P_KY1] * (yy1 - yy2)) / P[L.P_M1]
    dy[10] = tq1 / P[L.P_J1]

    # IB springs and dampers
    Fx = -P[L.P_FX2] * vx2 + P[L.P_FX1] * (vx1 - vx2) - P[L.P_KX2] * x2 + P[L.P_KX1] * (x1 - x2)
    Fy = -P[L.P_FY2] * vy2 + P[L.P_FY1] * (vy1 - vy2) - P[L.P_KY2] * yy2 + P[L.P_KY1] * (yy1 - yy2)
    Fp = -P[L.P_FPSI2] * w2 - tq1 - P[L.P_KPSI2] * p2

    if P[L.P_EXACT] != 0.0:
        spsi = math.sin(p2)
        cpsi = math.cos(p2)
    else:
        spsi = 0.0
        cpsi = 1.0
    c1 = _rotor(P, 0, math.sin(y[6]), math.cos(y[6]), dph1, spsi, cpsi, vx2, vy2, w2)
    c2 = _rotor(P, 1, math.sin(y[7]), math.cos(y[7]), dph2, spsi, cpsi, vx2, vy2, w2)
    Fx, Fy, Fp, S11, S22, S33, S12, S13, S23 = ib_block(P, c1, c2, Fx, Fy, Fp)

    # motor torques and electrical state derivatives
    k1, k2, n1, n2 = kinds[0], kinds[1], kinds[2], kinds[3]  # kinds and numbers of states
    F1, F2 = c1[9], c2[9]
    te[0] = 0.0
    te[1] = 0.0
    # (motors without electrical states, e.g. Kloss, ignore x: skip the slices)
    if k1 > 0:
        if n1 > 0:
            xs = y[16:16 + n1]
            te[0] = motor_torque(k1, mp1, dph1, xs)
            motor_derivs(k1, mp1, dph1, xs, dy[16:16 + n1])
        else:
            te[0] = motor_torque(k1, mp1, dph1, y)
        F1 += te[0]
    if k2 > 0:
        if n2 > 0:
            xs = y[16 + n1:16 + n1 + n2]
            te[1] = motor_torque(k2, mp2, dph2, xs)
            motor_derivs(k2, mp2, dph2, xs, dy[16 + n1:16 + n1 + n2])
        else:
            te[1] = motor_torque(k2, mp2, dph2, y)
        F2 += te[1]

    # Schur complement onto the IB block: S = A - sum b b^T / Jo, rhs = F - sum b Fphi / Jo
    if k1 != 0:
        S11, S22, S33, S12, S13, S23, Fx, Fy, Fp = _eliminate_rotor(
            S11, S22, S33, S12, S13, S23, Fx, Fy, Fp, c1[6], c1[7], c1[8], F1, P[L.P_JO1])
    if k2 != 0:
        S11, S22, S33, S12, S13, S23, Fx, Fy, Fp = _eliminate_rotor(
            S11, S22, S33, S12, S13, S23, Fx, Fy, Fp, c2[6], c2[7], c2[8], F2, P[L.P_JO2])
    # Solve the symmetric positive definite 3 x 3 Schur complement by cofactors (one
    # division, no serial chain of square roots); det <= 0 (not positive definite)
    # yields NaN, which the integrator reports as a non-finite state.
    C11 = S22 * S33 - S23 * S23
    C12 = S13 * S23 - S12 * S33
    C13 = S12 * S23 - S13 * S22
    C22 = S11 * S33 - S13 * S13
    C23 = S12 * S13 - S11 * S23
    C33 = S11 * S22 - S12 * S12
    det = S11 * C11 + S12 * C12 + S13 * C13
    inv_det = 1.0 / det if det > 0.0 else math.nan
    a1 = (C11 * Fx + C12 * Fy + C13 * Fp) * inv_det
    a2 = (C12 * Fx + C22 * Fy + C23 * Fp) * inv_det
    a3 = (C13 * Fx + C23 * Fy + C33 * Fp) * inv_det
    dy[11] = a1
    dy[12] = a2
    dy[13] = a3
    g1 = c1[6] * a1 + c1[7] * a2 + c1[8] * a3
    g2 = c2[6] * a1 + c2[7] * a2 + c2[8] * a3
    if k1 != 0:
        dy[14] = (F1 - g1) / P[L.P_JO1]
    else:  # prescribed speed: phi'' = 0, the drive supplies b . z'' - F_phi
        dy[14] = 0.0
        te[0] = g1 - F1
    if k2 != 0:
        dy[15] = (F2 - g2) / P[L.P_JO2]
    else:
        dy[15] = 0.0
        te[1] = g2 - F2


@numba.njit(cache=True, nogil=True, inline="always")
def motor_torques(y, kinds, mp1, mp2, te):  # pragma: no cover - compiled
    """te = the motors' torques at state y (N*m) without the rest of the right-hand side.

    The same values :func:`machine_rhs` writes to ``te`` for motors (Kloss, d-q) and free
    rotors (0); an ideal drive's torque is a constraint force that needs the whole
    right-hand side: returns False then (te untouched), else True.
    """
    k1 = kinds[0]
    k2 = kinds[1]
    if k1 == 0 or k2 == 0:
        return False
    n1 = kinds[2]
    n2 = kinds[3]
    te[0] = 0.0
    te[1] = 0.0
    if k1 > 0:
        te[0] = motor_torque(k1, mp1, y[14], y[16:16 + n1] if n1 > 0 else y)
    if k2 > 0:
        te[1] = motor_torque(k2, mp2, y[15], y[16 + n1:16 + n1 + n2] if n2 > 0 else y)
    return True
