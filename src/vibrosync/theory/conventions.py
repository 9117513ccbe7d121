"""Named conventions for the places where the paper's formulas are ambiguous or wrong.

Hou et al. (2025) use eta_M = M1/M2 as the coupling ratio of the rotational (psi) chain in
Eq. 10, where the equations of motion give J1/J2, and select the phase offset with
chi = arctan(B/A) in Eq. 21-27, which is correct only for A > 0 (atan2 is right in
general).  Every closed-form function takes a ``convention`` so both versions can be
computed and compared:

* ``"paper"``: as printed (eta_M in the psi factors, arctan).
* ``"consistent"``: J1/J2 in the psi factors, atan2.

Both superpose the omega and n*omega terms of Eq. 10 with "+" (the linear solution; the
"-" of the extracted text is an artefact).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from vibrosync.errors import ParameterError

__all__ = ["Convention", "PAPER", "CONSISTENT", "get_convention", "ConventionLike"]


@dataclass(frozen=True)
class Convention:
    """How to read the ambiguous parts of the paper.

    Attributes
    ----------
    name : str
        Label used in reports.
    psi_ratio : {"M", "J"}
        Coupling ratio in the psi amplification factors (Eq. 10): ``"M"`` uses
        eta_M = M1/M2 as printed, ``"J"`` the consistent J1/J2.
    chi_rule : {"arctan", "atan2"}
        Phase offset of A sin(theta) + B cos(theta) = sqrt(A^2+B^2) sin(theta + chi)
        (Eq. 21): ``"arctan"`` is the printed chi = arctan(B/A), ``"atan2"`` the
        quadrant-correct chi = atan2(B, A).
    """

    name: str
    psi_ratio: Literal["M", "J"]
    chi_rule: Literal["arctan", "atan2"]

    def __post_init__(self) -> None:
        if self.psi_ratio not in ("M", "J"):
            raise ParameterError(f"psi_ratio = {self.psi_ratio!r}: expected 'M' or 'J'")
        if self.chi_rule not in ("arctan", "atan2"):
            raise ParameterError(f"chi_rule = {self.chi_rule!r}: expected 'arctan' or 'atan2'")


PAPER = Convention("paper", psi_ratio="M", chi_rule="arctan")
CONSISTENT = Convention("consistent", psi_ratio="J", chi_rule="atan2")

ConventionLike = Convention | Literal["paper", "consistent"]

_BY_NAME = {"paper": PAPER, "consistent": CONSISTENT}


def get_convention(convention: ConventionLike) -> Convention:
    """Resolve ``"paper"``, ``"consistent"`` or a :class:`Convention` instance."""
    if isinstance(convention, Convention):
        return convention
    try:
        return _BY_NAME[convention]
    except (KeyError, TypeError):
        raise ParameterError(
            f"convention = {convention!r}: expected 'paper' or 'consistent'"
        ) from None
