"""Equations of motion of the two-body machine with two eccentric-block exciters.

Hou et al., *Machines* 2025, 13, 534, Section 2: the kinetic, potential and dissipation
energies T, V, D of Eq. 5 and the Lagrange equations of Eq. 6.  The printed Eq. 7 is not
transcribed (its phi equations are not the Euler-Lagrange equations of its own T, and
Q_phi2 has a typo); the equations are derived here with SymPy from the geometry below,
and a hand-written Numba right-hand side is tested against the derivation.

Geometry and conventions
------------------------
* Generalized coordinates ``q = [x1, y1, psi1, x2, y2, psi2, phi1, phi2]``; the state of
  the mechanical part is ``[q, qdot]`` (16 numbers).  x right, y up, psi counter-clockwise.
* The IB frame is rotated by R(psi2) = [[cos, -sin], [sin, cos]] (Appendix A).  Shaft i sits
  at ``s_i`` in the IB frame, the EB centroid at ``r (sin phi_i, cos phi_i)`` relative to
  its shaft (phi measured from the IB's y axis, clockwise: the offset that gives the EB
  forces and the gravity torque printed in Eq. 7, although Eq. 1 prints r(cos, sin)).
* Mount (``mount=``): ``"paper"`` (default) puts shaft i at ``l (cos beta_i, -sin beta_i)``,
  which gives the (phi - beta) terms printed in Eq. 7 and the (3 beta1 - beta2), 2 beta1
  terms of the synchronization theory (Eq. 20-22); ``"eq1"`` puts it at
  ``l (cos beta_i, sin beta_i)`` as Eq. 2 prints, which gives (phi + beta) terms instead.
  These are two different machines.
* C2 is the centroid of the whole IB *with its EBs at their shafts*: M2 = m2 + mo1 + mo2
  (Section 2) and J2 is the moment of inertia about C2 with the EB point masses averaged
  over a turn, J2 = J2_body + sum mo_i (l^2 + r^2).  The bare IB body therefore has its
  centroid at c = -(mo1 s1 + mo2 s2)/m2, which cancels the EBs' static moment: no static
  inertial coupling between x2, y2 and psi2 and no static gravity torque on the IB, as in
  Eq. 7.  The bare body must be physically possible: J2 > sum mo_i (l^2 + r^2) + m2 |c|^2
  (checked; large rl violates it).
* Gravity: the weights of both bodies (EBs included) are carried by the spring preload at
  static equilibrium, and all coordinates are measured from that equilibrium; what
  remains is the EBs' eccentric weight, V_g = g r sum mo_i cos(phi_i - psi2), giving the
  torque + mo_i g r sin(phi_i - psi2) on EB i (Eq. 6: + mo_i r g sin phi_i at psi2 = 0)
  and its reaction on the IB.
* EB inertia: T contains 1/2 jo_i phi_i'^2 as in Eq. 5; the point mass adds mo_i r^2, so
  the rotor inertia is Jo_i = jo_i + mo_i r^2 (Section 2).
* The motor torque Te_i acts between the IB (stator) and the rotor; phi_i is the angle
  relative to the IB, so Q_phi_i = Te_i and Q_psi2 receives nothing from it (Eq. 6).
* ``exact_rotation=True`` keeps R(psi2) exactly.  ``exact_rotation=False`` is the
  linearized form of Eq. 7: T and V evaluated with R(psi2) = identity (psi2 small) while
  psi2' is kept, i.e. the EB-relative kinematics at psi2 = 0.  It is still a Lagrangian
  system (symmetric mass matrix, energy conserved without damping).

The frequency ratio n is not part of the equations: phi2 is an independent coordinate.

Files: :mod:`~vibrosync.machine.layout` (state and parameter layouts, geometry, the
possibility check), :mod:`~vibrosync.machine.symbolic` (the SymPy derivation and its NumPy
evaluation), :mod:`~vibrosync.machine.rhs` (the compiled right-hand side); this module
re-exports them.
"""

from __future__ import annotations

from vibrosync.machine.layout import (
    COORDINATES,
    IDX_DISPLACEMENTS,
    IDX_DPHI,
    IDX_PHI,
    IDX_SWINGS,
    MOUNTS,
    N_MECH,
    N_PACKED,
    STATE_NAMES,
    Mount,
    check_mechanics,
    pack_params,
    shaft_positions,
)
from vibrosync.machine.motor_models import KIND_FREE
from vibrosync.machine.rhs import machine_rhs, motor_torques
from vibrosync.machine.symbolic import (
    NumpyModel,
    SymbolicModel,
    derive_equations,
    energy,
    mass_matrix,
    numpy_model,
    symbol_values,
)

__all__ = [
    "COORDINATES",
    "STATE_NAMES",
    "IDX_DISPLACEMENTS",
    "IDX_SWINGS",
    "IDX_PHI",
    "IDX_DPHI",
    "N_MECH",
    "KIND_FREE",
    "MOUNTS",
    "SymbolicModel",
    "derive_equations",
    "shaft_positions",
    "pack_params",
    "check_mechanics",
    "machine_rhs",
    "motor_torques",
    "mass_matrix",
    "energy",
    "numpy_model",
    "NumpyModel",
    "symbol_values",
]
__all__ += ["Mount", "N_PACKED"]
