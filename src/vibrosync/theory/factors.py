"""The amplification factors of Eq. 10 and the poles of the undamped response
(Hou et al. 2025, Section 4, Eq. 10, 14).

The linear steady state under the two exciters (Eq. 10) with phi1 = tau + D1,
phi2 = n tau + D2, tau = wm t (Eq. 8) is, with the "+" superposition of the linear
solution (the "-" of the extracted y and psi lines is an extraction artefact, see
``docs/MODEL.md``)::

    x_j   = eta1 r       [mu_xj1 sin(phi1)      + mu_xj2 a21 n^2 sin(phi2)]
    y_j   = eta1 r       [mu_yj1 cos(phi1)      + mu_yj2 a21 n^2 cos(phi2)]
    psi_j = eta1 A22 r l [mu_psij1 cos(phi1-b1) + mu_psij2 a21 n^2 cos(phi2-b2)]

j = 1 (VB), 2 (IB); mu_p11, mu_p21 at w = wm and mu_p12, mu_p22 as printed in Eq. 10
(the n*wm factors divided by n^2).  The psi lines use the printed (phi - beta), i.e. the
shaft mount l(cos beta, -sin beta) (see ``docs/MODEL.md``).

This module holds the factors (:func:`amplification`), the coefficients of the time
histories built from them (used by :mod:`~vibrosync.theory.amplitudes` and
:mod:`~vibrosync.theory.trajectories`) and the poles, where a denominator D = 0 makes the
undamped factors +-inf (never NaN, never a RuntimeWarning).  Every function broadcasts
over array-valued Params fields.  Imports: layer 0 and the theory's params, conventions
and modal modules.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vibrosync._json import ResultMixin, quantity
from vibrosync.theory.conventions import ConventionLike, get_convention
from vibrosync.theory.modal import Chain, Direction, chain, chain_frequencies, natural_frequencies
from vibrosync.theory.params import Params

__all__ = ["Amplification", "amplification", "poles"]


# --------------------------------------------------------------------------- mu factors


def _eta(params: Params, direction: str, convention: ConventionLike) -> np.ndarray:
    if direction == "psi" and get_convention(convention).psi_ratio == "J":
        return np.asarray(params.etaJ, dtype=float)
    return np.asarray(params.etaM, dtype=float)


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """num/den with den = 0 -> +-inf (sign of num), 0/0 -> 0, without warnings."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.divide(num, den)
    zero = den == 0
    if np.any(zero):
        num_b, zero_b = np.broadcast_arrays(num, zero)
        out = np.where(zero_b, np.where(num_b == 0, 0.0, np.copysign(np.inf, num_b)), out)
    return out


def _factors(ch: Chain, eta: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """(N1, N2, D) with mu_1 = N1/D, mu_2 = N2/D at excitation frequency w (Eq. 10)."""
    w2 = np.asarray(w, dtype=float) ** 2
    n1sq = ch.k1 / (ch.m1 * w2)
    n2sq = ch.k2 / (ch.m2 * w2)
    D = (1.0 - n1sq) * (1.0 - n2sq) - eta * n1sq
    return n1sq, n1sq - 1.0, D


@dataclass(frozen=True)
class Amplification(ResultMixin):
    """Amplitude amplification factors of one direction (Eq. 10) [1].

    Attributes
    ----------
    mu11, mu21 : ndarray
        VB and IB factors of the fundamental (w = wm): ``mu_11 = n1^2/D1``,
        ``mu_21 = (n1^2 - 1)/D1`` with ``n1^2 = k1/(m1 wm^2)``, ``n2^2 = k2/(m2 wm^2)``.
    mu12, mu22 : ndarray
        Factors of the n-th harmonic *as printed in Eq. 10*: the same expressions at
        w = n wm divided by n^2, so the response is ``mu12 * a21 * eta1 * r * n^2 * trig``.
    D1, Dn : ndarray
        Dimensionless denominators ``D(w) = (1 - n1^2)(1 - n2^2) - eta n1^2`` at wm and n wm.
    eta : ndarray
        Coupling ratio used: M1/M2 for x, y; for psi M1/M2 ("paper") or J1/J2 ("consistent").

    At D = 0 (undamped resonance) the factors are +-inf with the sign of their numerator,
    or 0 when the numerator is 0 too (a body decoupled from the force does not move).
    """

    mu11: np.ndarray = quantity("1", "VB factor of the fundamental (Eq. 10)")
    mu21: np.ndarray = quantity("1", "IB factor of the fundamental (Eq. 10)")
    mu12: np.ndarray = quantity("1", "VB factor of the n-th harmonic, as printed (Eq. 10)")
    mu22: np.ndarray = quantity("1", "IB factor of the n-th harmonic, as printed (Eq. 10)")
    D1: np.ndarray = quantity("1", "denominator D(wm)")
    Dn: np.ndarray = quantity("1", "denominator D(n wm)")
    eta: np.ndarray = quantity("1", "coupling ratio used (M1/M2 or J1/J2)")


def amplification(
    params: Params, direction: Direction = "y", *, convention: ConventionLike = "consistent"
) -> Amplification:
    """Amplification factors mu_p11, mu_p21, mu_p12, mu_p22 of Eq. 10 [1].

    Derived from the undamped chain (Eq. 11) driven on the IB: for the fundamental,
    ``D1 X2 = eta1 r (n1^2 - 1)`` and ``X1 = n1^2/(n1^2 - 1) X2``.  The printed Eq. 10
    has n_x1^2 n_x2^2 in the mu_p11 denominator and n_x1^2 in the mu_p21 and mu_p22
    numerators for every p; these are typos (the p-direction values are used here, as the
    printed mu_p12 and the frequency equation Eq. 12-13 imply).
    """
    get_convention(convention)  # refuse an unknown name even where it would not matter
    ch = chain(params, direction)
    eta = _eta(params, direction, convention)
    n = params.n
    wm = np.asarray(params.wm, dtype=float)
    N11, N21, D1 = _factors(ch, eta, wm)
    N1n, N2n, Dn = _factors(ch, eta, n * wm)
    shape = np.broadcast_shapes(D1.shape, Dn.shape, np.shape(eta))
    b = lambda a: _full(a, shape)  # noqa: E731
    return Amplification(
        mu11=b(_ratio(N11, D1)),
        mu21=b(_ratio(N21, D1)),
        mu12=b(_ratio(N1n, Dn) / n**2),
        mu22=b(_ratio(N2n, Dn) / n**2),
        D1=b(D1),
        Dn=b(Dn),
        eta=np.broadcast_to(eta, shape).copy(),  # may be the parameter set's own array
    )


def _full(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``a`` as an array of its own of ``shape``: ``a`` itself when it is one already (an
    array computed by the caller, full size), else a copy of its broadcast.

    Only for arrays the caller has just computed; an array that may belong to someone
    else (a parameter field) must be copied."""
    if isinstance(a, np.ndarray) and a.shape == shape and a.flags.owndata:
        return a
    return np.broadcast_to(a, shape).copy()


# --------------------------------------------------------------------------- coefficients


def _coefficients(
    params: Params, direction: str, convention: ConventionLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(a1, b1, a2, b2): q_j = a_j trig(phi1 [- b1]) + b_j trig(phi2 [- b2]) (Eq. 10)."""
    amp = amplification(params, direction, convention=convention)  # type: ignore[arg-type]
    base = np.asarray(params.eta1 * params.r, dtype=float)
    if direction == "psi":
        base = base * np.asarray(params.A22 * params.l, dtype=float)
    a21 = np.asarray(params.a21, dtype=float)
    n2 = params.n**2

    def second(mu: np.ndarray) -> np.ndarray:
        # a21 = 0 removes the harmonic even at its resonance (avoid 0 * inf).
        with np.errstate(invalid="ignore"):
            return np.where(a21 == 0, 0.0, mu * a21 * n2 * base)

    return amp.mu11 * base, second(amp.mu12), amp.mu21 * base, second(amp.mu22)


# --------------------------------------------------------------------------- poles


def poles(
    params: Params, direction: Direction = "y", *, convention: ConventionLike = "consistent"
) -> np.ndarray:
    """Excitation frequencies where the undamped response is infinite (Section 6.1) [rad/s].

    D(wm) = 0 at wm = omega_n1, omega_n2 and D(n wm) = 0 at wm = omega_n1/n, omega_n2/n
    (Eq. 10, 14).  Returns shape ``params.shape + (4,)``, ascending: for the paper's y
    chain (M2 = 90 kg, n = 3) 5.9, 17.7, 61.9, 185.8 rad/s.

    For psi under a convention with ``psi_ratio="M"`` (the paper's eta_M = M1/M2 in the
    psi factors) the zeros of D are those of a chain whose VB inertia is eta_M J2 (with
    kpsi1 scaled to keep n_psi1), not the physical psi natural frequencies of
    :func:`vibrosync.theory.modal.natural_frequencies`; that chain is used here.
    """
    if get_convention(convention).psi_ratio == "M" and direction == "psi":
        ch = chain(params, "psi")
        m1 = np.asarray(params.etaM, dtype=float) * ch.m2
        wn = chain_frequencies(m1, ch.m2, ch.k1 * m1 / ch.m1, ch.k2)
    else:
        wn = natural_frequencies(params, direction)
    n = params.n
    return np.sort(np.concatenate([wn / n, wn], axis=-1), axis=-1)
