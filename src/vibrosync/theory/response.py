"""Steady-state vibration response of the two-body machine (Hou et al. 2025, Sections 3-4, 6).

The names of the response, one import path for all of them:

* :mod:`~vibrosync.theory.factors`: the Eq. 10 amplification factors and the poles
  (:func:`amplification`, :func:`poles`);
* :mod:`~vibrosync.theory.amplitudes`: peak amplitudes and the absorption coefficient
  zeta (Eq. 15), the amplitude-frequency curve (Fig. 3), resonance warnings;
* :mod:`~vibrosync.theory.damped`: the exact damped receptances (:func:`frf`) and the
  damped amplitudes;
* :mod:`~vibrosync.theory.trajectories`: time histories (:func:`steady_state`), centroid
  paths and the trajectory size ratio (Fig. 5);

and here :func:`response_summary`, the response of one machine as ``vibrosync response``
prints it.  Every function broadcasts over array-valued Params fields; exact resonance
gives +-inf, never NaN or a RuntimeWarning, in the undamped quantities.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vibrosync._json import ResultMixin, quantity
from vibrosync.theory.amplitudes import (
    RESONANCE_RTOL,
    Amplitudes,
    absorption_coefficient,
    amplitude_curve,
    amplitudes,
    peak_amplitude,
    resonance_distance,
    resonance_warnings,
)
from vibrosync.theory.conventions import ConventionLike
from vibrosync.theory.damped import FRF, damped_amplitudes, frf
from vibrosync.theory.factors import Amplification, amplification, poles
from vibrosync.theory.params import Params
from vibrosync.theory.trajectories import steady_state, trajectory, trajectory_size_ratio

__all__ = [
    "Amplification",
    "amplification",
    "FRF",
    "frf",
    "steady_state",
    "Amplitudes",
    "amplitudes",
    "absorption_coefficient",
    "damped_amplitudes",
    "resonance_distance",
    "resonance_warnings",
    "RESONANCE_RTOL",
    "peak_amplitude",
    "poles",
    "amplitude_curve",
    "trajectory",
    "trajectory_size_ratio",
    "ResponseSummary",
    "response_summary",
]


# --------------------------------------------------------------------------- summary


@dataclass(frozen=True)
class ResponseSummary(ResultMixin):
    """The steady-state response of one machine at its operating point (Eq. 10, 15).

    The undamped Eq. 10 values the paper uses (:func:`amplitudes`), beside them the damped
    steady state of the exact FRF with the damping fields (:func:`damped_amplitudes`:
    finite at a pole, changed by the damping), the VB path's trajectory size ratio
    (:func:`trajectory_size_ratio`) and the poles of the y response (:func:`poles`).
    Phases zero (Section 6.2).

    Attributes
    ----------
    Y1, Y2, X1, X2, zeta : ndarray
        Undamped peak displacements [m] and absorption coefficient Y1/Y2 [1].
    Y1_damped, Y2_damped, X1_damped, X2_damped, zeta_damped : ndarray
        The same of the damped steady state [m, 1].
    tsr : float or ndarray
        Trajectory size ratio of the VB path [1] (Section 6.2).
    poles : ndarray (..., 4)
        Poles of the undamped y response, ascending [rad/s].
    """

    Y1: np.ndarray = quantity("m", "VB peak y displacement, undamped (Eq. 10)")
    Y2: np.ndarray = quantity("m", "IB peak y displacement, undamped (Eq. 10)")
    X1: np.ndarray = quantity("m", "VB peak x displacement, undamped (Eq. 10)")
    X2: np.ndarray = quantity("m", "IB peak x displacement, undamped (Eq. 10)")
    zeta: np.ndarray = quantity("1", "absorption coefficient Y1/Y2, undamped (Eq. 15)")
    Y1_damped: np.ndarray = quantity("m", "VB peak y displacement, exact damped FRF")
    Y2_damped: np.ndarray = quantity("m", "IB peak y displacement, exact damped FRF")
    X1_damped: np.ndarray = quantity("m", "VB peak x displacement, exact damped FRF")
    X2_damped: np.ndarray = quantity("m", "IB peak x displacement, exact damped FRF")
    zeta_damped: np.ndarray = quantity("1", "absorption coefficient Y1/Y2, damped")
    tsr: float | np.ndarray = quantity("1", "trajectory size ratio of the VB path")
    poles: np.ndarray = quantity("rad/s", "poles of the undamped y response")


def response_summary(
    params: Params, *, convention: ConventionLike = "consistent"
) -> ResponseSummary:
    """Undamped and damped amplitudes, TSR and poles of one machine (:class:`ResponseSummary`).

    Issues the :class:`~vibrosync.errors.ResonanceWarning` of :func:`amplitudes` for a
    scalar set near a pole.
    """
    amp = amplitudes(params, convention=convention)
    damped = damped_amplitudes(params)
    tsr = trajectory_size_ratio(params, body=1, convention=convention)
    names = ("Y1", "Y2", "X1", "X2", "zeta")
    return ResponseSummary(
        **{k: getattr(amp, k) for k in names},
        **{f"{k}_damped": getattr(damped, k) for k in names},
        tsr=tsr,
        poles=poles(params, "y"),
    )
