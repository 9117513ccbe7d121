"""The machine's right-hand side arranged for speed (Numba), for the default integrator.

The same equations as the reference :func:`vibrosync.machine.rhs.machine_rhs` (Eq. 6 with
T, V, D of Eq. 5; conventions of :mod:`vibrosync.machine.dynamics`), evaluated with fewer
and cheaper instructions:

* one packed vector :func:`pack_fast` holds the machine's parameters, the reciprocals
  the reference divides by (1/M1, 1/J1, 1/Jo_i), the EBs' weights mo_i g r, and the motor
  data (kind, number of states, where they sit in the state, the Kloss constants
  ws, 1/ws, 2 Tb sb, sb^2 or the d-q pack): no division by a parameter, one division per
  Kloss torque and one for the 3 x 3 solve;
* sin and cos of an angle in one go from :func:`vibrosync.machine.trig.sincos` (a third
  of the C library's instructions for the unbounded rotor angles);
* fused multiply-adds written out (:func:`vibrosync.machine.trig.fma`: the same rounding
  in every caller it is compiled into, unlike the compiler's own fusing; no fast-math
  flag at all, so the integrator's non-finite checks still work);
* no array views and no reference counting (compiled without Numba's NRT: it allocates
  nothing).

Results equal the reference to round-off (about 1e-15 relative; tests/test_fast_rhs.py),
not to the last bit: a run with this right-hand side follows the reference run to the
integrator's tolerance.  The reference stays the one checked against the SymPy
derivation term by term and the one of the bit-stable path (``method="dop853"`` of
:func:`vibrosync.simulation.simulate`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vibrosync.machine import layout as L
from vibrosync.machine.rhs import ib_block, state
from vibrosync.machine.trig import fma, sincos

__all__ = ["fast_rhs", "pack_fast", "N_FAST"]

# The packed vector: the reference layout (vibrosync.machine.layout) first, then:
Q_INV_M1 = L.N_PACKED
Q_INV_J1 = L.N_PACKED + 1
Q_INV_JO1 = L.N_PACKED + 2  # and + 3 for rotor 2
Q_WGT1 = L.N_PACKED + 4  # mo_i g r, and + 5 for rotor 2
Q_MOTOR1 = L.N_PACKED + 6  # motor blocks of MOTOR_BLOCK numbers: kind, n_states, offset, data
MOTOR_BLOCK = 16
Q_MOTOR2 = Q_MOTOR1 + MOTOR_BLOCK
#: Length of :func:`pack_fast`'s vector.
N_FAST = Q_MOTOR2 + MOTOR_BLOCK
_DATA = 3  # first data entry of a motor block


def pack_fast(P: np.ndarray, kinds: np.ndarray, mp1: np.ndarray, mp2: np.ndarray) -> np.ndarray:
    """The packed vector of :func:`fast_rhs` from the reference's arguments (layout above).

    Motor data: Kloss (kind 1) ``[ws, 1/ws, 2 Tb sb, sb^2]``; d-q (kind 2) its 13-number
    pack; ideal drive (0) its speed; free rotor (-1) nothing.
    """
    P = np.asarray(P, dtype=np.float64)
    Q = np.zeros(N_FAST)
    Q[:L.N_PACKED] = P
    Q[Q_INV_M1] = 1.0 / P[L.P_M1]
    Q[Q_INV_J1] = 1.0 / P[L.P_J1]
    Q[Q_INV_JO1] = 1.0 / P[L.P_JO1]
    Q[Q_INV_JO1 + 1] = 1.0 / P[L.P_JO1 + 1]
    for i in range(2):
        Q[Q_WGT1 + i] = P[L.P_MO1 + i] * P[L.P_G] * P[L.P_R]
    offset = 16
    for i, mp in enumerate((mp1, mp2)):
        kind, n_states = int(kinds[i]), int(kinds[2 + i])
        mp = np.asarray(mp, dtype=np.float64)
        base = Q_MOTOR1 + i * MOTOR_BLOCK
        Q[base], Q[base + 1], Q[base + 2] = kind, n_states, offset
        d = base + _DATA
        if kind == 1:
            ws, tb, sb = mp[0], mp[1], mp[2]
            Q[d:d + 4] = (ws, 1.0 / ws, 2.0 * tb * sb, sb * sb)
        elif kind == 2:
            Q[d:d + 13] = mp[:13]
        elif kind == 0:
            Q[d] = mp[0]
        offset += n_states
    return Q


@numba.njit(cache=True, nogil=True, inline="always")
def _rotor(Q, i, sph, cph, dph, spsi, cpsi, vx2, vy2, w2, exact):  # pragma: no cover
    """EB i's terms (those of the reference's _rotor, same return order)."""
    if exact:
        sa = fma(sph, cpsi, -cph * spsi)  # sin(phi - psi2)
        ca = fma(cph, cpsi, sph * spsi)
        dal = dph - w2
    else:
        sa = sph
        ca = cph
        dal = dph
    a = Q[L.P_A1 + i]
    wgt = Q[Q_WGT1 + i]
    sx = Q[L.P_S1X + 2 * i]
    sy = Q[L.P_S1Y + 2 * i]
    sig = fma(sx, sph, sy * cph)
    dsig = fma(sx, cph, -sy * sph)
    adp = a * dal * (w2 - dph)
    ad = a * dsig
    dFp = -ad * dph * fma(2.0, w2, -dph)
    if exact:
        dFp = fma(-wgt, sa, dFp)
        cphi = -ad * w2 * w2
    else:
        avn = a * fma(vx2, sa, vy2 * ca)
        dFp = fma(-avn, dph, dFp)
        cphi = fma(-avn, w2, -ad * w2 * w2)
    Fphi = fma(-Q[L.P_F1 + i], dph, fma(wgt, sa, -cphi))
    return (-adp * sa, -adp * ca, dFp, -a * ca, a * sa, 2.0 * a * sig, a * ca, -a * sa,
            -a * (sig + Q[L.P_R]), Fphi)


@numba.njit(cache=True, nogil=True, inline="always")
def _motor(Q, base, omega, y, dy):  # pragma: no cover - compiled
    """Torque of the motor whose block starts at Q[base] (writes its state derivatives).

    Kloss: 2 Tb sb s / (s^2 + sb^2), s = (ws - omega)/ws; d-q: the flux equations and the
    torque of :mod:`vibrosync.machine.motor_kernels`; ideal drive and free rotor: 0.
    """
    kind = Q[base]
    d = base + _DATA
    if kind == 1.0:
        s = (Q[d] - omega) * Q[d + 1]
        return Q[d + 2] * s / fma(s, s, Q[d + 3])
    if kind == 2.0:
        o = int(Q[base + 2])
        we = Q[d + 2]
        Rs = Q[d + 3]
        Rr = Q[d + 4]
        a = Q[d + 10]
        b = Q[d + 11]
        c = Q[d + 12]
        sw = we - Q[d + 1] * omega
        psd = y[o]
        psq = y[o + 1]
        prd = y[o + 2]
        prq = y[o + 3]
        dy[o] = fma(we, psq, fma(-Rs, fma(a, psd, -b * prd), Q[d + 8]))
        dy[o + 1] = fma(-we, psd, fma(-Rs, fma(a, psq, -b * prq), Q[d + 9]))
        dy[o + 2] = fma(sw, prq, -Rr * fma(c, prd, -b * psd))
        dy[o + 3] = fma(-sw, prd, -Rr * fma(c, prq, -b * psq))
        return 1.5 * Q[d + 1] * b * fma(psq, prd, -psd * prq)
    return 0.0


@numba.njit(cache=True, nogil=True, inline="always")
def _schur(c, F, inv, S11, S22, S33, S12, S13, S23, Fx, Fy, Fp):  # pragma: no cover - compiled
    """Eliminate one rotor (c from :func:`_rotor`, its generalized force F, 1/Jo) from the
    4 x 4 block of the IB and that rotor: the updated IB matrix and forces."""
    b0 = c[6]
    b1 = c[7]
    b2 = c[8]
    f = F * inv
    u0 = -b0 * inv
    u1 = -b1 * inv
    return (fma(u0, b0, S11), fma(u1, b1, S22), fma(-b2 * inv, b2, S33), fma(u0, b1, S12),
            fma(u0, b2, S13), fma(u1, b2, S23), fma(-b0, f, Fx), fma(-b1, f, Fy),
            fma(-b2, f, Fp))


@numba.njit(cache=True, nogil=True, _nrt=False)
def fast_rhs(t, y, Q, dy, te):  # pragma: no cover - compiled
    """d(state)/dt of the machine (the reference's equations); Q = :func:`pack_fast`.

    Writes dy and the rotor torques te[0], te[1] (N*m): the motors' torques, or for an
    ideal drive (kind 0, phi_i'' = 0) the torque it must supply.  Allocates nothing.
    """
    x1, yy1, p1, x2, yy2, p2, ph1, ph2, vx1, vy1, w1, vx2, vy2, w2, dph1, dph2 = state(y)
    # (every result is stored at the end: a store into dy or te could alias Q or y, and
    # the compiler would load the parameters again after each one)

    # VB (decoupled inertially)
    dvx = vx1 - vx2
    dvy = vy1 - vy2
    dx = x1 - x2
    dyy = yy1 - yy2
    tq1 = fma(-Q[L.P_FPSI1], w1 - w2, -Q[L.P_KPSI1] * (p1 - p2))
    ax1 = fma(-Q[L.P_FX1], dvx, -Q[L.P_KX1] * dx) * Q[Q_INV_M1]
    ay1 = fma(-Q[L.P_FY1], dvy, -Q[L.P_KY1] * dyy) * Q[Q_INV_M1]
    ap1 = tq1 * Q[Q_INV_J1]

    # IB springs and dampers
    Fx = fma(Q[L.P_KX1], dx, fma(-Q[L.P_KX2], x2, fma(Q[L.P_FX1], dvx, -Q[L.P_FX2] * vx2)))
    Fy = fma(Q[L.P_KY1], dyy, fma(-Q[L.P_KY2], yy2, fma(Q[L.P_FY1], dvy, -Q[L.P_FY2] * vy2)))
    Fp = fma(-Q[L.P_KPSI2], p2, fma(-Q[L.P_FPSI2], w2, -tq1))

    exact = Q[L.P_EXACT] != 0.0
    if exact:
        spsi, cpsi = sincos(p2)
    else:
        spsi = 0.0
        cpsi = 1.0
    s1, c1_ = sincos(ph1)
    s2, c2_ = sincos(ph2)
    c1 = _rotor(Q, 0, s1, c1_, dph1, spsi, cpsi, vx2, vy2, w2, exact)
    c2 = _rotor(Q, 1, s2, c2_, dph2, spsi, cpsi, vx2, vy2, w2, exact)
    Fx, Fy, Fp, S11, S22, S33, S12, S13, S23 = ib_block(Q, c1, c2, Fx, Fy, Fp)

    T1 = _motor(Q, Q_MOTOR1, dph1, y, dy)
    T2 = _motor(Q, Q_MOTOR2, dph2, y, dy)
    F1 = c1[9] + T1
    F2 = c2[9] + T2
    ideal1 = Q[Q_MOTOR1] == 0.0
    ideal2 = Q[Q_MOTOR2] == 0.0

    # Schur complement onto the IB block (rotors that are not ideal drives)
    if not ideal1:
        S11, S22, S33, S12, S13, S23, Fx, Fy, Fp = _schur(
            c1, F1, Q[Q_INV_JO1], S11, S22, S33, S12, S13, S23, Fx, Fy, Fp)
    if not ideal2:
        S11, S22, S33, S12, S13, S23, Fx, Fy, Fp = _schur(
            c2, F2, Q[Q_INV_JO1 + 1], S11, S22, S33, S12, S13, S23, Fx, Fy, Fp)
    # the symmetric positive definite 3 x 3 system by cofactors (det <= 0 yields NaN)
    C11 = fma(S22, S33, -S23 * S23)
    C12 = fma(S13, S23, -S12 * S33)
    C13 = fma(S12, S23, -S13 * S22)
    C22 = fma(S11, S33, -S13 * S13)
    C23 = fma(S12, S13, -S11 * S23)
    C33 = fma(S11, S22, -S12 * S12)
    det = fma(S11, C11, fma(S12, C12, S13 * C13))
    inv_det = 1.0 / det if det > 0.0 else math.nan
    a1 = fma(C11, Fx, fma(C12, Fy, C13 * Fp)) * inv_det
    a2 = fma(C12, Fx, fma(C22, Fy, C23 * Fp)) * inv_det
    a3 = fma(C13, Fx, fma(C23, Fy, C33 * Fp)) * inv_det
    g1 = fma(c1[6], a1, fma(c1[7], a2, c1[8] * a3))
    g2 = fma(c2[6], a1, fma(c2[7], a2, c2[8] * a3))
    if ideal1:  # prescribed speed: phi'' = 0, the drive supplies b . z'' - F_phi
        b1dd = 0.0
        T1 = g1 - F1
    else:
        b1dd = (F1 - g1) * Q[Q_INV_JO1]
    if ideal2:
        b2dd = 0.0
        T2 = g2 - F2
    else:
        b2dd = (F2 - g2) * Q[Q_INV_JO1 + 1]
    dy[0] = vx1
    dy[1] = vy1
    dy[2] = w1
    dy[3] = vx2
    dy[4] = vy2
    dy[5] = w2
    dy[6] = dph1
    dy[7] = dph2
    dy[8] = ax1
    dy[9] = ay1
    dy[10] = ap1
    dy[11] = a1
    dy[12] = a2
    dy[13] = a3
    dy[14] = b1dd
    dy[15] = b2dd
    te[0] = T1
    te[1] = T2
