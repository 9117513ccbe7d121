"""Outcome codes of the compiled integrator, with the status and message each stands for.

The compiled stepper (:mod:`vibrosync.integrate.stepper`) returns an integer code (Numba
code returns no Python objects); :class:`Status` names every code once, with the run
status the simulator reports ("ok", "nonfinite", "diverged", "stalled") and the message
template that explains it.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = [
    "Status",
    "STATUS_OK",
    "STATUS_NONFINITE",
    "STATUS_DIVERGED",
    "STATUS_STEP_UNDERFLOW",
    "STATUS_STALLED",
    "STATUS_MAX_STEPS",
]


class Status(IntEnum):
    """Integrator outcome (the ``status`` code of :func:`vibrosync.integrate.stepper.integrate`)."""

    OK = 0
    NONFINITE = 1
    DIVERGED = 2
    STEP_UNDERFLOW = 3
    STALLED = 4
    MAX_STEPS = 5

    @property
    def label(self) -> str:
        """The run status reported for this outcome."""
        return _LABELS[self]

    @property
    def template(self) -> str:
        """Message template (``str.format`` fields: j, name, lim0, lim1, rotor, pct,
        periods, max_steps)."""
        return _TEMPLATES[self]


_LABELS = {
    Status.OK: "ok",
    Status.NONFINITE: "nonfinite",
    Status.DIVERGED: "diverged",
    Status.STEP_UNDERFLOW: "diverged",  # a collapsed step: the solution blows up
    Status.STALLED: "stalled",
    Status.MAX_STEPS: "diverged",
}

_TEMPLATES = {
    Status.OK: "",
    Status.NONFINITE: "non-finite state or derivative (component {j})",
    Status.DIVERGED: "body coordinate {name} beyond the limit (|x|, |y| > {lim0} m or "
                     "|psi| > {lim1} rad)",
    Status.STEP_UNDERFLOW: "step size collapsed below round-off (the solution blows up or "
                           "the system is stiff)",
    Status.STALLED: "motor {rotor} stalled: mean rotor speed over {periods:g} synchronous "
                    "periods below {pct} % of synchronous",
    Status.MAX_STEPS: "step budget of {max_steps} steps exhausted",
}

# the codes as plain ints: compile-time constants of the compiled stepper
STATUS_OK = int(Status.OK)
STATUS_NONFINITE = int(Status.NONFINITE)
STATUS_DIVERGED = int(Status.DIVERGED)
STATUS_STEP_UNDERFLOW = int(Status.STEP_UNDERFLOW)
STATUS_STALLED = int(Status.STALLED)
STATUS_MAX_STEPS = int(Status.MAX_STEPS)
