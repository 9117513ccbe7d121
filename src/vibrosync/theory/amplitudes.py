"""Peak amplitudes and the vibration absorption coefficient of the undamped steady state
(Hou et al. 2025, Section 4.2, Eq. 10, 15; the amplitude-frequency curve of Fig. 3).

Y1, Y2 (X1, X2) are the maxima of |y_j| (|x_j|) over one period of the superposed Eq. 10
response, zeta = Y1/Y2 (Eq. 15); closed form for n = 1, 3 at phase difference 0 or pi,
sampled and Newton-refined otherwise.  Exact resonance (a denominator D = 0) makes the
amplitudes +inf (never NaN, never a RuntimeWarning), zeta its finite limit; a scalar set
near a pole is warned about (:data:`RESONANCE_RTOL`).  Every function broadcasts over
array-valued Params fields.  Imports: layer 0 and the theory's params, conventions, modal
and factors modules.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from vibrosync._json import ResultMixin, quantity
from vibrosync.errors import ResonanceWarning
from vibrosync.theory.conventions import ConventionLike, get_convention
from vibrosync.theory.factors import _coefficients, _eta, _factors, _full, poles
from vibrosync.theory.modal import chain
from vibrosync.theory.params import Params

__all__ = [
    "peak_amplitude",
    "Amplitudes",
    "amplitudes",
    "absorption_coefficient",
    "amplitude_curve",
    "resonance_distance",
    "resonance_warnings",
    "RESONANCE_RTOL",
]


#: Samples per period used by the general-n peak search (per unit of n) before refinement.
_PEAK_SAMPLES_PER_N = 32
#: Chunk size (parameter points) of the general-n peak search, bounds its memory use.
_PEAK_CHUNK = 1 << 15
#: :func:`amplitudes` warns (:class:`~vibrosync.errors.ResonanceWarning`) when wm lies
#: within this relative distance of a pole of the undamped response (|wm/pole - 1|).  At
#: 2 % from a pole the undamped factor 1/D is already about 25 times its value far from
#: resonance, and the Section 3 damping (about 20 N*s/m) changes Y by tens of percent.
RESONANCE_RTOL = 0.02


# --------------------------------------------------------------------------- amplitudes


def _peak3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """max over t of |a cos t + b cos 3t|, closed form (finite a, b).

    With c = cos t, a cos t + b cos 3t = 4 b c^3 + (a - 3b) c, odd in c: the maximum of |.|
    over c in [0, 1] is at c = 1 (|a + b|) or at the interior critical point
    c^2 = (3b - a)/(12 b), where |.| = (2/3)|a - 3b| c.
    """
    cand1 = np.abs(a + b)
    with np.errstate(divide="ignore", invalid="ignore"):
        c2 = (3.0 * b - a) / (12.0 * b)  # b = 0 gives +-inf or NaN: not in (0, 1)
    valid = (c2 > 0) & (c2 < 1)
    cand2 = (2.0 / 3.0) * np.abs(a - 3.0 * b) * np.sqrt(np.where(valid, c2, 0.0))
    return np.maximum(cand1, cand2)


def _peak_general(
    a: np.ndarray, b: np.ndarray, n: int, kind: str, theta: float = 0.0
) -> np.ndarray:
    """max |a f(t) + b f(n t - theta)| for f = cos or sin: sampled, then Newton-refined."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    shape = np.broadcast_shapes(a.shape, b.shape)
    af = np.broadcast_to(a, shape).ravel()
    bf = np.broadcast_to(b, shape).ravel()
    out = np.empty(af.size)
    K = _PEAK_SAMPLES_PER_N * max(n, 1)
    t = np.arange(K) * (2.0 * np.pi / K)
    dt = 2.0 * np.pi / K
    th = float(theta)
    # f(u) and its first two derivatives for f = cos or sin
    if kind == "cos":
        f0, f1, f2 = np.cos, (lambda u: -np.sin(u)), (lambda u: -np.cos(u))
    else:
        f0, f1, f2 = np.sin, np.cos, (lambda u: -np.sin(u))
    for s in range(0, af.size, _PEAK_CHUNK):
        A = af[s : s + _PEAK_CHUNK, None]
        B = bf[s : s + _PEAK_CHUNK, None]
        vals = A * f0(t) + B * f0(n * t - th)
        k = np.argmax(np.abs(vals), axis=1)
        t0 = t[k][:, None]
        best = np.abs(np.take_along_axis(vals, k[:, None], axis=1))
        tt = t0.copy()
        for _ in range(6):
            d1 = A * f1(tt) + B * n * f1(n * tt - th)
            d2 = A * f2(tt) + B * n * n * f2(n * tt - th)
            step = np.where(d2 != 0, -d1 / np.where(d2 == 0, 1.0, d2), 0.0)
            tt = np.clip(tt + step, t0 - dt, t0 + dt)
        refined = np.abs(A * f0(tt) + B * f0(n * tt - th))
        out[s : s + _PEAK_CHUNK] = np.maximum(best, refined)[:, 0]
    return out.reshape(shape)


def peak_amplitude(
    a: np.ndarray,
    b: np.ndarray,
    n: int,
    kind: Literal["cos", "sin"] = "cos",
    theta: float = 0.0,
) -> np.ndarray:
    """max over one period of |a f(tau) + b f(n tau - theta)|, f = cos or sin (Section 4.2).

    With phases (D1, D2) in Eq. 8 the peak depends only on theta = n D1 - D2.
    theta = 0 (mod 2 pi) or pi and n = 1 or 3 (the paper's case) are closed form
    (``_peak3``; theta = pi and sin 3t = 3s - 4s^3 map to the cos form with b -> -b);
    other cases use 32 n samples per period refined by Newton steps on the derivative
    (relative accuracy ~1e-12).  +-inf in a or b gives inf.  Units those of a, b.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    bad = ~(np.isfinite(a) & np.isfinite(b))
    af = np.where(bad, 0.0, a)
    bf = np.where(bad, 0.0, b)
    th = float(np.mod(theta, 2.0 * np.pi))
    flip = th == np.pi
    if th == 0.0 or flip:
        if flip:
            bf = -bf
        if n == 1:
            out = np.abs(af + bf)
        elif n == 3:
            out = _peak3(af, -bf if kind == "sin" else bf)
        else:
            out = _peak_general(af, bf, n, kind)
    else:
        out = _peak_general(af, bf, n, kind, th)
    return np.where(bad, np.inf, out)


@dataclass(frozen=True)
class Amplitudes(ResultMixin):
    """Peak displacements over one period with both phases zero (Section 4.2, Eq. 15).

    Attributes
    ----------
    Y1, Y2, X1, X2 : ndarray
        max |y1|, |y2|, |x1|, |x2| over one period [m]; +inf at an exact resonance.
    zeta : ndarray
        Vibration absorption coefficient ``Y1/Y2`` (Eq. 15) [1].  Evaluated from the
        coefficients multiplied by D(wm) D(n wm), so at an exact resonance it is the finite
        limit w -> pole (the resonant harmonic's VB/IB amplitude ratio); NaN only where both
        harmonics resonate at once (the limit depends on the path); +inf where Y2 = 0 < Y1.
    omega : ndarray
        Fundamental excitation frequency wm used [rad/s].
    """

    Y1: np.ndarray = quantity("m", "VB peak displacement, y")
    Y2: np.ndarray = quantity("m", "IB peak displacement, y")
    X1: np.ndarray = quantity("m", "VB peak displacement, x")
    X2: np.ndarray = quantity("m", "IB peak displacement, x")
    zeta: np.ndarray = quantity("1", "vibration absorption coefficient Y1/Y2 (Eq. 15)")
    omega: np.ndarray = quantity("rad/s", "fundamental excitation frequency wm")


def _zeta_limit(params: Params, convention: ConventionLike, theta: float) -> np.ndarray:
    """zeta from the coefficients multiplied by D(wm) D(n wm) / (eta1 r): finite at poles."""
    ch = chain(params, "y")
    eta = _eta(params, "y", convention)
    n = params.n
    wm = np.asarray(params.wm, dtype=float)
    N11, N21, D1 = _factors(ch, eta, wm)
    N1n, N2n, Dn = _factors(ch, eta, n * wm)
    a21 = np.asarray(params.a21, dtype=float)
    # y_j D1 Dn / (eta1 r) = N_j1 Dn cos(phi1) + a21 N_jn D1 cos(phi2)
    Y1s = peak_amplitude(N11 * Dn, a21 * N1n * D1, n, "cos", theta)
    Y2s = peak_amplitude(N21 * Dn, a21 * N2n * D1, n, "cos", theta)
    return _safe_ratio(Y1s, Y2s)


def _safe_ratio(Y1: np.ndarray, Y2: np.ndarray) -> np.ndarray:
    """Y1/Y2 for Y >= 0: +inf where Y2 = 0 < Y1, NaN for 0/0 and inf/inf, no warnings."""
    Y1, Y2 = np.broadcast_arrays(Y1, Y2)
    ok = (Y2 > 0) & np.isfinite(Y2) & np.isfinite(Y1)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = Y1 / np.where(ok, Y2, 1.0)
    return np.where(ok, z, np.where((Y2 == 0) & (Y1 > 0), np.inf, np.nan))


def amplitudes(
    params: Params,
    *,
    convention: ConventionLike = "consistent",
    phases: tuple[float, float] = (0.0, 0.0),
    warn: bool = True,
) -> Amplitudes:
    """Y1, Y2, X1, X2 and zeta = Y1/Y2 (Section 4.2, Eq. 15), closed form, vectorized.

    Y is the maximum of |y(tau)| over one period of the superposed response of Eq. 10,
    by default with both phases zero ("without considering the phase", Section 6.2).
    For n = 3,
    ``y = a cos t + b cos 3t = 4 b c^3 + (a - 3b) c`` with c = cos t in [-1, 1]: the
    maximum is taken over the endpoint and the interior critical point (no sampling);
    x (sin) likewise.  Other n use a sampled and Newton-refined search.

    Note: with identical x and y chains the factors are identical (mu_x = mu_y) but the
    peaks are not: x(tau) with phases (D1, D2) equals -y(tau + pi/2) with phases
    (D1, D2 + pi), so X at zero phases is Y at phase difference pi, and X1 != Y1 in
    general (the paper's "X1 = Y1", Section 4.2, holds for the factors, not the peaks).

    ``phases`` (D1, D2) of Eq. 8 (default zero, as in the paper) enter only through
    theta = n D1 - D2; e.g. ``phases=(0, -theta_stable)`` gives the amplitudes at a
    synchronous state.  theta = 0 or pi is closed form, other values use the sampled and
    refined search (about 10x slower).

    The convention only matters for psi, which is not used here; it is accepted for a
    uniform signature (and checked).  Units: m (Y, X), 1 (zeta).

    For a scalar set whose wm lies within :data:`RESONANCE_RTOL` of a pole
    (:func:`resonance_distance`) a :class:`~vibrosync.errors.ResonanceWarning` is issued
    (``warn=False`` silences it); arrays are not warned about, since maps and curves cross
    the poles by design (their values there are +inf).  :func:`damped_amplitudes` gives
    the finite damped values.
    """
    theta, (ay1, by1, ay2, by2), Y1, Y2, zeta = _y_peaks(params, convention, phases, warn)
    n = params.n
    same = all(
        np.array_equal(getattr(params, f"kx{j}"), getattr(params, f"ky{j}")) for j in (1, 2)
    )
    if same:  # identical chains (Table 1): the x factors are the y factors
        ax1, bx1, ax2, bx2 = ay1, by1, ay2, by2
    else:
        ax1, bx1, ax2, bx2 = _coefficients(params, "x", convention)
    shape = params.shape
    b = lambda a: _full(a, shape)  # noqa: E731  (arrays computed here: no second copy)
    return Amplitudes(
        Y1=b(Y1),
        Y2=b(Y2),
        X1=b(peak_amplitude(ax1, bx1, n, "sin", theta)),
        X2=b(peak_amplitude(ax2, bx2, n, "sin", theta)),
        zeta=b(zeta),
        omega=np.broadcast_to(np.asarray(params.wm, dtype=float), shape).copy(),
    )


def _y_peaks(
    params: Params, convention: ConventionLike, phases: tuple[float, float], warn: bool
) -> tuple[float, tuple[np.ndarray, ...], np.ndarray, np.ndarray, np.ndarray]:
    """(theta, y coefficients, Y1, Y2, zeta) of :func:`amplitudes` (Eq. 10, 15)."""
    get_convention(convention)
    if warn:
        for message in resonance_warnings(params):
            warnings.warn(message, ResonanceWarning, stacklevel=3)
    n = params.n
    coeffs = ay1, by1, ay2, by2 = _coefficients(params, "y", convention)
    theta = n * float(phases[0]) - float(phases[1])
    Y1 = peak_amplitude(ay1, by1, n, "cos", theta)
    Y2 = peak_amplitude(ay2, by2, n, "cos", theta)
    zeta = _safe_ratio(Y1, Y2)
    fix = ~np.isfinite(zeta)
    if np.any(fix):  # at a pole: the finite limit (computed only where needed)
        limit = _zeta_limit(params, convention, theta)
        zeta = np.where(fix, np.broadcast_to(limit, zeta.shape), zeta)
    return theta, coeffs, Y1, Y2, zeta


def absorption_coefficient(
    params: Params,
    *,
    convention: ConventionLike = "consistent",
    phases: tuple[float, float] = (0.0, 0.0),
    warn: bool = True,
) -> np.ndarray:
    """The vibration absorption coefficient zeta = Y1/Y2 (Eq. 15) alone [1].

    The same array as ``amplitudes(params, ...).zeta`` (values and shape
    ``params.shape``), without the x peaks X1, X2 that a zeta map does not need (Fig. 2:
    1e6 points per panel).  Arguments and warnings as :func:`amplitudes`.
    """
    zeta = _y_peaks(params, convention, phases, warn)[4]
    return _full(zeta, params.shape)


def resonance_distance(params: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Relative distance |wm/pole - 1| of wm to the nearest pole of the x and y response.

    Returns ``(distance, pole, direction)`` broadcast to ``params.shape``: the distance
    [1], the nearest pole [rad/s] (:func:`poles`: omega_n and omega_n/n, Eq. 10, 14) and
    its chain ("x" or "y").  psi does not enter Y, X or zeta.
    """
    best = None
    for d in ("y", "x"):
        # the poles vary with the chain's fields only, wm with its own: broadcast both
        wm = np.asarray(params.wm, dtype=float)[..., None]
        pl, wm = np.broadcast_arrays(poles(params, d), wm)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(pl > 0, np.abs(wm / np.where(pl > 0, pl, 1.0) - 1.0), np.inf)
        k = np.argmin(rel, axis=-1)
        dist = np.take_along_axis(rel, k[..., None], axis=-1)[..., 0]
        pole = np.take_along_axis(pl, k[..., None], axis=-1)[..., 0]
        if best is None:
            best = (dist, pole, np.full(dist.shape, d, dtype=object))
        else:
            closer = dist < best[0]
            best = (np.where(closer, dist, best[0]), np.where(closer, pole, best[1]),
                    np.where(closer, d, best[2]))
    assert best is not None
    shape = params.shape
    return tuple(np.broadcast_to(v, shape).copy() for v in best)  # type: ignore[return-value]


def resonance_warnings(params: Params, *, rtol: float = RESONANCE_RTOL) -> list[str]:
    """Messages for a scalar set whose wm lies within ``rtol`` of a pole (else ``[]``)."""
    if not params.is_scalar:
        return []
    dist, pole, direction = (np.asarray(v).item() for v in resonance_distance(params))
    if not dist <= rtol:
        return []
    if dist < 1e-12:  # rounding of wm: on the pole
        where = "at"
    elif dist < 1e-4:
        where = f"within {dist:.1e} (relative) of"
    else:
        where = f"within {dist:.2%} of"
    return [
        f"wm = {float(params.wm):.6g} rad/s is {where} the pole {pole:.6g} rad/s of the "
        f"undamped {direction} response (Eq. 10; warning distance {rtol:.0%}): the undamped "
        "amplitudes are huge or infinite there; the damped values (exact FRF with the "
        "damping fields) are the physical ones"
    ]


def amplitude_curve(
    params: Params,
    omega: np.ndarray | float,
    *,
    convention: ConventionLike = "consistent",
    phases: tuple[float, float] = (0.0, 0.0),
) -> Amplitudes:
    """Amplitude-frequency curve: Y1, Y2 (and X1, X2, zeta) versus wm (Fig. 3) [m].

    ``omega`` replaces ``params.wm`` (it must be > 0 and broadcast with the other
    fields).  At the poles (:func:`poles`) Y1, Y2 are +inf; a curve crosses them by
    design, so no :class:`~vibrosync.errors.ResonanceWarning` is issued here.
    """
    return amplitudes(
        params.replace(wm=np.asarray(omega, dtype=float)), convention=convention,
        phases=phases, warn=False,
    )
