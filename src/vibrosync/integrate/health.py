"""The stall rule of the health checks of an accepted step (Numba, inlined).

A rotor driven by a motor has stalled when its mean speed over a window of at least
``limits[2 + 2 i]`` seconds (its phase advance divided by the time elapsed) is below
``limits[3 + 2 i]`` rad/s; ``stall_window[2 i]``, ``stall_window[2 i + 1]`` hold the time
and the phase at which rotor i's current window began.  The paper machine's system block
(:mod:`vibrosync.integrate.systems`) and that of generated machines
(:mod:`vibrosync.machines.stepper`) both apply this rule after every accepted step of
:func:`vibrosync.integrate.stepper.integrate`.
"""

from __future__ import annotations

import numba

__all__ = ["stalled"]


@numba.njit(cache=True, nogil=True, inline="always")
def stalled(i, t, phi, limits, stall_window):  # pragma: no cover - compiled
    """True when rotor i (phase phi at time t) has stalled; a window that has run its
    length without a stall restarts at (t, phi).  ``limits[2 + 2 i] <= 0``: no check."""
    window = limits[2 + 2 * i]
    if window > 0.0:
        elapsed = t - stall_window[2 * i]
        if elapsed >= window:
            mean = (phi - stall_window[2 * i + 1]) / elapsed
            if mean < limits[3 + 2 * i]:
                return True
            stall_window[2 * i] = t
            stall_window[2 * i + 1] = phi
    return False
