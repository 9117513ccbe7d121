"""The one Runge-Kutta stage kernel of the package (Numba, inlined into its callers).

An explicit Runge-Kutta step evaluates, for each stage s, the state
y + h sum_{m < s} A[s, m] K[m] (:func:`stage_state`), calls the right-hand side there, and
finally combines y + h sum_m w[m] K[m] (:func:`combine`).  The adaptive stepper of
:mod:`vibrosync.integrate.dop853` (stages, dense-output stages) and the fixed-step period
map of :mod:`vibrosync.averaging` use these two functions, so the arithmetic (and its
order, hence every bit of the result) is written once.
"""

from __future__ import annotations

import numba

__all__ = ["stage_state", "combine"]


@numba.njit(cache=True, nogil=True, inline="always")
def stage_state(s, h, y, K, A, out):  # pragma: no cover - compiled
    """out = y + h sum_{m < s} A[s, m] K[m] (the argument of stage s)."""
    for j in range(y.shape[0]):
        acc = 0.0
        for m in range(s):
            acc += A[s, m] * K[m, j]
        out[j] = y[j] + h * acc


@numba.njit(cache=True, nogil=True, inline="always")
def combine(h, y, K, w, n_stages, out):  # pragma: no cover - compiled
    """out = y + h sum_{m < n_stages} w[m] K[m] (out may be y itself)."""
    for j in range(y.shape[0]):
        acc = 0.0
        for m in range(n_stages):
            acc += w[m] * K[m, j]
        out[j] = y[j] + h * acc
