"""Searches on the closed-form results: crests of the absorption map, the kpsi1 beyond which
H1 < 0, the spread of a set of phases, and the size indicators of the asymptotic theory.

Hou et al., *Machines* 2025, 13, 534.  Each function reads results of
:mod:`vibrosync.theory.response` (Eq. 10, 15) or :mod:`vibrosync.theory.synchronization`
(Eq. 20-27); none re-derives an equation.

* :func:`absorption_crests` -- the two bright stripes of Fig. 2 (Section 6.1: "low- and
  high-frequency absorption zones") as the two most prominent maxima of log zeta (Eq. 15)
  along wm on one ky1 row.
* :func:`h1_negative_threshold` -- the smallest kpsi1 of a grid beyond which the stability
  coefficient H1 (Eq. 26) is negative for every kpsi2 (Section 6.3 prints it rounded).  The sign
  of H1 is that of mu_psi21, which changes at n_psi1 = 1, i.e. kpsi1 = J1 wm^2.
* :func:`circular_span` -- the smallest arc that holds a set of angles (Section 6.4: the
  SPD is "nearly constant" for rl > 2).
* :func:`epsilon_indicators` -- the IB swing max|psi2| and the shaft displacement relative
  to the eccentric radius, |(X2, Y2)| + l max|psi2| over r (Eq. 10): the asymptotic theory
  of Section 5 needs both small.
* :func:`locked_peaks` -- the peaks of Eq. 10 at a given speed and locked phase difference
  theta = n D1 - D2 with D1 = 0 (Eq. 8), to set beside a simulated locked window.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from vibrosync._json import ResultMixin, quantity
from vibrosync.theory.conventions import ConventionLike
from vibrosync.theory.params import Params
from vibrosync.theory.response import amplitudes, steady_state
from vibrosync.theory.synchronization import stability_coefficient

__all__ = [
    "absorption_crests",
    "H1Threshold",
    "h1_negative_threshold",
    "circular_span",
    "EpsilonIndicators",
    "epsilon_indicators",
    "locked_peaks",
    "CREST_NAMES",
]

#: Names of the two crests of the absorption map, in order of wm (Section 6.1).
CREST_NAMES = ("low-frequency", "high-frequency")


def absorption_crests(
    wm: np.ndarray,
    ky1: np.ndarray,
    zeta: np.ndarray,
    *,
    row_fraction: float = 0.8,
    reference: Mapping[str, tuple[float, float]] | None = None,
    prominence: float = 0.1,
) -> dict[str, tuple[float, float]]:
    """A point (wm, ky1) on each of the two brightest crests of a zeta map.

    Parameters
    ----------
    wm, ky1 : 1-D arrays
        The map's axes, rad/s and N/m; ``zeta[i, j]`` belongs to ``(ky1[i], wm[j])``.
    row_fraction : float
        The row searched: the ky1 index nearest ``row_fraction`` of the range.
    reference : mapping, optional
        The crests of another map; a single crest found here takes the name of the nearest
        one of ``reference`` (in wm), so that a fading crest keeps its name.
    prominence : float
        Smallest prominence of a maximum of log zeta.

    Returns
    -------
    dict
        ``{"low-frequency": (wm, ky1), "high-frequency": (wm, ky1)}`` (one entry or none
        where fewer crests stand out), named in order of wm.
    """
    from scipy.signal import find_peaks

    i = int(round(row_fraction * (len(ky1) - 1)))
    row = np.log(np.where(np.isfinite(zeta[i]) & (zeta[i] > 0), zeta[i], np.nan))
    row = np.nan_to_num(row, nan=float(np.nanmin(row)) if np.any(np.isfinite(row)) else 0.0)
    pk, props = find_peaks(row, prominence=prominence)
    if pk.size == 0:
        return {}
    best = np.sort(pk[np.argsort(props["prominences"])[-2:]])
    if reference is None or best.size == 2:
        names: tuple[str, ...] = CREST_NAMES[: best.size]
    else:  # a single crest takes the name of the nearest crest of the reference map
        names = (min(reference, key=lambda nm: abs(reference[nm][0] - wm[best[0]])),)
    return {nm: (float(wm[b]), float(ky1[i])) for nm, b in zip(names, best, strict=True)}


@dataclass(frozen=True)
class H1Threshold(ResultMixin):
    """Where H1 turns negative for every kpsi2 (:func:`h1_negative_threshold`)."""

    threshold: float | None = quantity(
        "N*m/rad", "first kpsi1 of the grid after the last one with H1 > 0 for some kpsi2 "
        "(the grid's first value when H1 > 0 nowhere; None when H1 > 0 at its last)")
    last_positive: float | None = quantity(
        "N*m/rad", "largest kpsi1 of the grid with H1 > 0 for some kpsi2 (None: nowhere)")


def h1_negative_threshold(params: Params, kpsi1: np.ndarray, kpsi2: np.ndarray, *,
                          convention: ConventionLike = "consistent") -> H1Threshold:
    """The kpsi1 beyond which H1 (Eq. 26) < 0 for every ``kpsi2``, on the ascending grid
    ``kpsi1`` (N*m/rad); the other parameters from the scalar set ``params``."""
    k1 = np.asarray(kpsi1, dtype=float)
    q = params.grid(kpsi2=np.asarray(kpsi2, dtype=float), kpsi1=k1)
    h = np.asarray(stability_coefficient(q, convention=convention), dtype=float)
    pos = np.nonzero(np.any(h > 0, axis=0))[0]
    if not pos.size:
        return H1Threshold(threshold=float(k1[0]), last_positive=None)
    last = int(pos[-1])
    return H1Threshold(threshold=float(k1[last + 1]) if last + 1 < k1.size else None,
                       last_positive=float(k1[last]))


def circular_span(angles: np.ndarray) -> float | None:
    """Length of the smallest arc holding every finite angle of ``angles`` (rad, in
    [0, 2 pi)); None when there is none."""
    a = np.asarray(angles, dtype=float).reshape(-1)
    a = np.mod(a[np.isfinite(a)], 2.0 * math.pi)
    if not a.size:
        return None
    s = np.sort(a)
    gaps = np.diff(np.concatenate([s, s[:1] + 2.0 * math.pi]))
    return 2.0 * math.pi - float(np.max(gaps))


@dataclass(frozen=True)
class EpsilonIndicators(ResultMixin):
    """Size of the vibration against the rotors (:func:`epsilon_indicators`)."""

    psi2_max: float = quantity("rad", "IB swing amplitude max |psi2| (Eq. 10)")
    shaft_displacement: float = quantity(
        "m", "bound of the shaft displacement: |(X2, Y2)| + l max|psi2| (Eq. 10)")
    shaft_over_r: float = quantity("1", "shaft_displacement / r")


def epsilon_indicators(params: Params, *,
                       convention: ConventionLike = "consistent") -> EpsilonIndicators:
    """The IB swing and the shaft displacement relative to r of the steady state with both
    phases zero (Eq. 10), for a scalar parameter set."""
    amp = amplitudes(params, convention=convention)
    ss = steady_state(params, convention=convention)
    psi2 = float(np.max(np.abs(ss["psi2"].values)))
    shaft = math.hypot(float(amp.X2), float(amp.Y2)) + float(params.l) * psi2
    return EpsilonIndicators(psi2_max=psi2, shaft_displacement=shaft,
                             shaft_over_r=shaft / params.r)


def locked_peaks(params: Params, speed: float, theta: float, *,
                 convention: ConventionLike = "consistent") -> dict[str, float]:
    """max |q| over a period of each coordinate q of Eq. 10 (x1 y1 psi1 x2 y2 psi2; m, m,
    rad) at the fundamental speed ``speed`` (rad/s) and the locked phase difference
    ``theta`` = n D1 - D2 with D1 = 0 (Eq. 8), rad."""
    ss = steady_state(params.replace(wm=float(speed)), convention=convention,
                      phases=(0.0, -float(theta)))
    return {var: float(np.max(np.abs(np.asarray(ss[var].values))))
            for var in ("x1", "y1", "psi1", "x2", "y2", "psi2")}
