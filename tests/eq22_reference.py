"""A minimal second implementation of the paper's Eq. 10 and Eq. 22, written from
docs/MODEL.md for the tests (not the package's code): the psi and x amplification factors
mu_21 = (n1^2 - 1)/D and the coefficients A, B of A sin(theta) + B cos(theta)."""

from __future__ import annotations

import math


def eq22_coefficients(p, eta_psi: float) -> tuple[float, float, float]:
    """(mu_psi, A, B) of the parameter set ``p`` with the coupling ratio ``eta_psi`` of the
    psi factors (M1/M2 as the paper prints, J1/J2 as the equations of motion give)."""

    def mu21(k1, k2, m1, m2, eta):
        n1, n2 = k1 / (m1 * p.wm**2), k2 / (m2 * p.wm**2)
        return (n1 - 1) / ((1 - n1) * (1 - n2) - eta * n1)

    mx = mu21(p.kx1, p.kx2, p.M1, p.M2, p.M1 / p.M2)
    mp = mu21(p.kpsi1, p.kpsi2, p.J1, p.J2, eta_psi)
    a1, a2 = 3 * p.beta1 - p.beta2, 2 * p.beta1
    A = mp * p.rl**2 / 4 * math.cos(a1) + mx / 2 * math.cos(a2)
    B = -(mp * p.rl**2 / 4 * math.sin(a1) + mx / 2 * math.sin(a2))
    return mp, A, B
