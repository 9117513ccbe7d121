"""Events of a run: instantaneous phase perturbations (the paper's kick, Section 7)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync.machine.dynamics import numpy_model
from vibrosync.theory.params import ParameterError, Params

__all__ = ["Kick", "paper_kick", "run_segments"]


@dataclass(frozen=True)
class Kick:
    """Instantaneous phase perturbation: add ``dphi`` (rad) to EB ``rotor``'s phase at ``t`` (s).

    The paper's perturbation (Section 7.1, 7.2) is ``Kick(t=20.0, rotor=2, dphi=pi/2)``.
    ``conserve="velocities"`` (default, the literal operation on the state of Eq. 7):
    all generalized velocities are kept.  Because the EB's absolute velocity turns with
    its phase, this injects linear momentum mo r phi' |2 sin(dphi/2)| into the bodies
    (about 31 N*s for pi/2 at 147 rad/s) and excites their free vibration.
    ``conserve="momenta"``: the generalized momenta M(q) qdot of all coordinates that are
    not speed-constrained are kept instead (an impulsive repositioning of the block that
    leaves the machine's momentum unchanged).  The integration restarts from the kicked
    state.
    """

    t: float = 20.0
    rotor: int = 2
    dphi: float = math.pi / 2
    conserve: str = "velocities"

    def __post_init__(self) -> None:
        if not (isinstance(self.t, (int, float)) and math.isfinite(self.t) and self.t > 0):
            raise ParameterError(f"Kick.t = {self.t!r}: must be finite and > 0 (unit: s)")
        if self.rotor not in (1, 2):
            raise ParameterError(f"Kick.rotor = {self.rotor!r}: must be 1 or 2 (unit: -)")
        if not (isinstance(self.dphi, (int, float)) and math.isfinite(self.dphi)):
            raise ParameterError(f"Kick.dphi = {self.dphi!r}: must be finite (unit: rad)")
        if self.conserve not in ("velocities", "momenta"):
            raise ParameterError(
                f"Kick.conserve = {self.conserve!r}: expected 'velocities' or 'momenta'"
            )


def _apply_kick(kick: Kick, y: np.ndarray, params: Params, pair: tuple[Any, Any],
                exact_rotation: bool, mount: str) -> np.ndarray:
    """The state just after ``kick`` (see :class:`Kick`)."""
    y = y.copy()
    q_old = y[:8].copy()
    y[6 + kick.rotor - 1] += kick.dphi
    if kick.conserve == "momenta":
        nm = numpy_model(params, exact_rotation=exact_rotation, mount=mount)  # type: ignore[arg-type]
        p = nm.mass_matrix(q_old) @ y[8:16]
        M = nm.mass_matrix(y[:8])
        free = [j for j in range(8) if not (j >= 6 and int(pair[j - 6].kind) == 0)]
        fixed = [j for j in range(8) if j not in free]
        rhs = p[free] - M[np.ix_(free, fixed)] @ y[8:16][fixed]
        y[8:16][free] = np.linalg.solve(M[np.ix_(free, free)], rhs)
    return y


def paper_kick() -> Kick:
    """The perturbation of Section 7: pi/2 added to EB2's phase at t = 20 s."""
    return Kick(t=20.0, rotor=2, dphi=math.pi / 2)


def run_segments(
    advance: Callable[[float, float, float], tuple[int, float]],
    bounds: Sequence[float],
    progress: Callable[[float], None] | None,
    between: Callable[[int, float], None],
) -> tuple[int, float, float, int]:
    """Drive a compiled integration from t = 0 through the segments that end at ``bounds``
    (the kick times, then the end time), pausing at every whole second for ``progress``.

    ``advance(t, t1, t_pause)`` integrates from t towards the segment end t1, returning at
    t_pause at the latest, and gives (status, t); ``between(k, t)`` applies the k-th kick
    once segment k has ended.  Stops at the first non-zero status.  Returns (status, t,
    wall-clock seconds spent inside ``advance``, segments begun).
    """
    t, status, wall, n_seg = 0.0, 0, 0.0, 0
    for seg, t1 in enumerate(bounds):
        n_seg += 1
        while True:
            t_pause = min(t1, math.floor(t) + 1.0) if progress is not None else t1
            tic = time.perf_counter()
            status, t = advance(t, t1, t_pause)
            wall += time.perf_counter() - tic
            if progress is not None:
                progress(float(t))
            if status != 0 or t >= t1:
                break
        if status != 0:
            break
        if seg < len(bounds) - 1:
            between(seg, t)
    return status, t, wall, n_seg
