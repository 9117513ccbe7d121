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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Literal

import numba
import numpy as np

from vibrosync.machine.motors import KIND_FREE, motor_derivs, motor_torque
from vibrosync.params import ParameterError, Params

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
    "mass_matrix",
    "energy",
    "numpy_model",
    "NumpyModel",
    "symbol_values",
]

Mount = Literal["paper", "eq1"]
MOUNTS = ("paper", "eq1")

#: Generalized coordinates, in state order (contract: q = [x1, y1, psi1, x2, y2, psi2,
#: phi1, phi2]).
COORDINATES = ("x1", "y1", "psi1", "x2", "y2", "psi2", "phi1", "phi2")
#: Names of the 16 mechanical state components [q, qdot].
STATE_NAMES = COORDINATES + tuple("d" + c for c in COORDINATES)
N_MECH = 16
#: Named positions in the state vector [q, qdot, motor states] (compile-time constants of
#: the compiled code): body displacements (m), body swings (rad), the rotor phases
#: phi1, phi2 (rad) and speeds (rad/s) start at these indices.
IDX_DISPLACEMENTS = tuple(STATE_NAMES.index(c) for c in ("x1", "y1", "x2", "y2"))
IDX_SWINGS = tuple(STATE_NAMES.index(c) for c in ("psi1", "psi2"))
IDX_PHI = STATE_NAMES.index("phi1")
IDX_DPHI = STATE_NAMES.index("dphi1")

#: Rotor driven by no torque at all (free rotor; used for energy checks): KIND_FREE of
#: :mod:`vibrosync.machine.motors`, like the motor kinds 0 (ideal drive), 1 (Kloss), 2 (d-q).

# Indices into the packed parameter vector used by the compiled right-hand side.
_P_NAMES = (
    "M1", "J1", "M2", "J2",
    "kx1", "ky1", "kpsi1", "kx2", "ky2", "kpsi2",
    "fx1", "fy1", "fpsi1", "fx2", "fy2", "fpsi2",
    "a1", "a2", "r", "s1x", "s1y", "s2x", "s2y", "Jo1", "Jo2", "f1", "f2", "g",
    "exact", "mo1", "mo2",
)
_P = {name: i for i, name in enumerate(_P_NAMES)}
#: Named positions in the packed vector (compile-time constants of the compiled code).
P_M1 = _P["M1"]
P_J1 = _P["J1"]
P_M2 = _P["M2"]
P_J2 = _P["J2"]
P_KX1 = _P["kx1"]
P_KY1 = _P["ky1"]
P_KPSI1 = _P["kpsi1"]
P_KX2 = _P["kx2"]
P_KY2 = _P["ky2"]
P_KPSI2 = _P["kpsi2"]
P_FX1 = _P["fx1"]
P_FY1 = _P["fy1"]
P_FPSI1 = _P["fpsi1"]
P_FX2 = _P["fx2"]
P_FY2 = _P["fy2"]
P_FPSI2 = _P["fpsi2"]
P_A1 = _P["a1"]
P_A2 = _P["a2"]
P_R = _P["r"]
P_S1X = _P["s1x"]
P_S1Y = _P["s1y"]
P_S2X = _P["s2x"]
P_S2Y = _P["s2y"]
P_JO1 = _P["Jo1"]
P_JO2 = _P["Jo2"]
P_F1 = _P["f1"]
P_F2 = _P["f2"]
P_G = _P["g"]
P_EXACT = _P["exact"]
P_MO1 = _P["mo1"]
P_MO2 = _P["mo2"]
N_PACKED = len(_P_NAMES)


# ======================================================================================
# Geometry
# ======================================================================================
def shaft_positions(params: Params, mount: Mount = "paper") -> tuple[np.ndarray, np.ndarray]:
    """Shaft positions s1, s2 in the IB frame (m), Section 2 / Eq. 2 (see module doc).

    ``mount="paper"``: s_i = l (cos beta_i, -sin beta_i) (reproduces Eq. 7's (phi - beta));
    ``mount="eq1"``: s_i = l (cos beta_i, sin beta_i) as Eq. 2 prints.
    """
    sign = _mount_sign(mount)
    l = float(params.l)
    b = (float(params.beta1), float(params.beta2))
    return tuple(np.array([l * math.cos(bi), sign * l * math.sin(bi)]) for bi in b)  # type: ignore[return-value]


def _mount_sign(mount: str) -> float:
    if mount == "paper":
        return -1.0
    if mount == "eq1":
        return 1.0
    raise ParameterError(f"mount = {mount!r}: expected 'paper' or 'eq1'", field_name="mount")


def check_mechanics(params: Params, mount: Mount = "paper") -> None:
    """Raise ParameterError unless ``params`` is a scalar set describing a possible body.

    The bare IB (without EBs) needs positive mass m2 = M2 - mo1 - mo2 and positive moment
    of inertia about its own centroid, J2 - sum mo_i (l^2 + r^2) - m2 |c|^2 (module doc).
    """
    if not params.is_scalar:
        raise ParameterError(
            f"the simulator takes one parameter set, got array fields of shape {params.shape}"
        )
    m2 = params.M2 - params.mo1 - params.mo2
    if m2 <= 0:
        raise ParameterError(
            f"M2 = {params.M2!r}: must exceed mo1 + mo2 = {params.mo1 + params.mo2!r} "
            "(M2 includes the EBs, Section 2) (unit: kg)",
            field_name="M2",
        )
    s1, s2 = shaft_positions(params, mount)
    c = -(params.mo1 * s1 + params.mo2 * s2) / m2
    need = (params.mo1 + params.mo2) * (params.l**2 + params.r**2) + m2 * float(c @ c)
    if params.J2 <= need:
        raise ParameterError(
            f"J2 = {params.J2!r}: must exceed the EBs' share sum mo_i (l^2 + r^2) + m2 |c|^2 "
            f"= {need:.6g} at l = {params.l:.6g} m (rl = {params.rl!r}) (unit: kg*m^2)",
            field_name="J2",
        )


def pack_params(
    params: Params, *, exact_rotation: bool = True, mount: Mount = "paper"
) -> np.ndarray:
    """Flat float64 parameter vector of the compiled right-hand side (layout: _P_NAMES)."""
    check_mechanics(params, mount)
    s1, s2 = shaft_positions(params, mount)
    v = {
        "M1": params.M1, "J1": params.J1, "M2": params.M2, "J2": params.J2,
        "kx1": params.kx1, "ky1": params.ky1, "kpsi1": params.kpsi1,
        "kx2": params.kx2, "ky2": params.ky2, "kpsi2": params.kpsi2,
        "fx1": params.fx1, "fy1": params.fy1, "fpsi1": params.fpsi1,
        "fx2": params.fx2, "fy2": params.fy2, "fpsi2": params.fpsi2,
        "a1": params.mo1 * params.r, "a2": params.mo2 * params.r, "r": params.r,
        "s1x": s1[0], "s1y": s1[1], "s2x": s2[0], "s2y": s2[1],
        "Jo1": params.Jo1, "Jo2": params.Jo2, "f1": params.f1, "f2": params.f2,
        "g": params.g, "exact": 1.0 if exact_rotation else 0.0,
        "mo1": params.mo1, "mo2": params.mo2,
    }
    return np.array([float(v[k]) for k in _P_NAMES], dtype=np.float64)


# ======================================================================================
# Symbolic derivation (Eq. 5-6)
# ======================================================================================
@dataclass(frozen=True)
class SymbolicModel:
    """Euler-Lagrange equations ``mass_matrix * qddot = forcing`` derived from Eq. 5-6.

    Attributes
    ----------
    q, qd : tuple of sympy.Symbol
        Generalized coordinates (order :data:`COORDINATES`) and their velocities.
    symbols : dict
        Parameter symbols by name (M1, J1, M2, J2, k*, f*, mo1, mo2, r, l, beta1, beta2,
        jo1, jo2, f1, f2, g) and the motor torques Te1, Te2.
    T, V, D : sympy.Expr
        Kinetic energy, potential energy (measured from static equilibrium) and Rayleigh
        dissipation function (Eq. 5).
    Q : sympy.Matrix
        Generalized forces (Eq. 6: Te_i on phi_i; gravity is in V).
    mass_matrix : sympy.Matrix
        8 x 8, the Hessian of T in qd (symmetric by construction).
    forcing : sympy.Matrix
        8 x 1, Q - dV/dq - dD/dqd + dT/dq - (d^2 T / dqd dq) qd.
    exact_rotation, mount
        The options used.
    """

    q: tuple[Any, ...]
    qd: tuple[Any, ...]
    symbols: dict[str, Any]
    T: Any
    V: Any
    D: Any
    Q: Any
    mass_matrix: Any
    forcing: Any
    exact_rotation: bool
    mount: str
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def equations(self) -> list[Any]:
        """The eight equations as ``sympy.Eq(mass_matrix * qdd, forcing)``."""
        import sympy as sp

        qdd = sp.Matrix(sp.symbols("dd" + " dd".join(COORDINATES)))
        lhs = self.mass_matrix * qdd
        return [sp.Eq(lhs[i], self.forcing[i]) for i in range(8)]

    def lambdified(self) -> Any:
        """NumPy function ``f(q, qd, values) -> (M, F, T, V)`` of the derived expressions.

        ``values`` maps symbol names to floats (see :func:`symbol_values`).
        """
        if "f" not in self._cache:
            import sympy as sp

            names = sorted(self.symbols)
            args = list(self.q) + list(self.qd) + [self.symbols[k] for k in names]
            fn = sp.lambdify(
                args, [self.mass_matrix, self.forcing, self.T, self.V], modules="numpy",
                cse=True,
            )

            def f(q: Any, qd: Any, values: dict[str, float]) -> tuple[Any, ...]:
                out = fn(*q, *qd, *[values[k] for k in names])
                return (
                    np.asarray(out[0], dtype=float),
                    np.asarray(out[1], dtype=float).reshape(8),
                    float(out[2]),
                    float(out[3]),
                )

            self._cache["f"] = f
        return self._cache["f"]


def symbol_values(params: Params, te: tuple[float, float] = (0.0, 0.0)) -> dict[str, float]:
    """Numerical values of the symbols of :func:`derive_equations` for ``params``."""
    names = (
        "M1", "J1", "M2", "J2", "kx1", "ky1", "kpsi1", "kx2", "ky2", "kpsi2",
        "fx1", "fy1", "fpsi1", "fx2", "fy2", "fpsi2", "mo1", "mo2", "r", "l",
        "beta1", "beta2", "jo1", "jo2", "f1", "f2", "g",
    )
    out = {k: float(getattr(params, k)) for k in names}
    out["Te1"], out["Te2"] = float(te[0]), float(te[1])
    return out


@lru_cache(maxsize=8)
def derive_equations(exact_rotation: bool = True, mount: Mount = "paper") -> SymbolicModel:
    """Derive the equations of motion from T, V, D of Eq. 5 with Lagrange's equations (Eq. 6).

    See the module docstring for the geometry.  ``mount="paper"`` (default) or ``"eq1"``;
    ``exact_rotation=False`` gives the linearized (small psi2) form of Eq. 7.  Takes a few
    seconds; cached per option pair.
    """
    import sympy as sp

    sign = _mount_sign(mount)
    q = sp.symbols("x1 y1 psi1 x2 y2 psi2 phi1 phi2", real=True)
    qd = sp.symbols("dx1 dy1 dpsi1 dx2 dy2 dpsi2 dphi1 dphi2", real=True)
    x1, y1, psi1, x2, y2, psi2, phi1, phi2 = q
    names = (
        "M1 J1 M2 J2 kx1 ky1 kpsi1 kx2 ky2 kpsi2 fx1 fy1 fpsi1 fx2 fy2 fpsi2 "
        "mo1 mo2 r l beta1 beta2 jo1 jo2 f1 f2 g Te1 Te2"
    ).split()
    S = {k: sp.Symbol(k, real=True) for k in names}
    for k in ("M1", "J1", "M2", "J2", "mo1", "mo2", "r", "l"):
        S[k] = sp.Symbol(k, positive=True)
    mo = (S["mo1"], S["mo2"])
    r, l, g = S["r"], S["l"], S["g"]
    phis = (phi1, phi2)

    R = sp.Matrix([[sp.cos(psi2), -sp.sin(psi2)], [sp.sin(psi2), sp.cos(psi2)]])
    C2 = sp.Matrix([x2, y2])
    s = [
        sp.Matrix([l * sp.cos(S["beta1"]), sign * l * sp.sin(S["beta1"])]),
        sp.Matrix([l * sp.cos(S["beta2"]), sign * l * sp.sin(S["beta2"])]),
    ]
    e = [sp.Matrix([r * sp.sin(p), r * sp.cos(p)]) for p in phis]
    m2b = S["M2"] - mo[0] - mo[1]  # bare IB mass (M2 = m2 + mo1 + mo2, Section 2)
    c = -(mo[0] * s[0] + mo[1] * s[1]) / m2b  # bare IB centroid in the IB frame
    J2own = S["J2"] - sum(m * (l**2 + r**2) for m in mo) - m2b * (c.T * c)[0]

    qv = sp.Matrix(q)
    qdv = sp.Matrix(qd)

    def vel(pos: Any) -> Any:
        return pos.jacobian(qv) * qdv

    p_body2 = C2 + R * c
    p_eb = [C2 + R * (s[i] + e[i]) for i in range(2)]
    T = (
        S["M1"] * (qd[0] ** 2 + qd[1] ** 2) / 2
        + S["J1"] * qd[2] ** 2 / 2
        + m2b * (vel(p_body2).T * vel(p_body2))[0] / 2
        + J2own * qd[5] ** 2 / 2
        + sum(mo[i] * (vel(p_eb[i]).T * vel(p_eb[i]))[0] / 2 for i in range(2))
        + S["jo1"] * qd[6] ** 2 / 2
        + S["jo2"] * qd[7] ** 2 / 2
    )
    # Gravity of everything, minus the weights carried by the springs at static
    # equilibrium (M1 g y1 + M2 g y2): what remains is the EBs' eccentric weight.
    Vg = g * (
        S["M1"] * y1 + m2b * p_body2[1] + sum(mo[i] * p_eb[i][1] for i in range(2))
    ) - g * (S["M1"] * y1 + S["M2"] * y2)
    Vs = (
        S["kx2"] * x2**2 + S["ky2"] * y2**2 + S["kpsi2"] * psi2**2
        + S["kx1"] * (x1 - x2) ** 2 + S["ky1"] * (y1 - y2) ** 2 + S["kpsi1"] * (psi1 - psi2) ** 2
    ) / 2
    D = (
        S["fx2"] * qd[3] ** 2 + S["fy2"] * qd[4] ** 2 + S["fpsi2"] * qd[5] ** 2
        + S["fx1"] * (qd[0] - qd[3]) ** 2 + S["fy1"] * (qd[1] - qd[4]) ** 2
        + S["fpsi1"] * (qd[2] - qd[5]) ** 2
        + S["f1"] * qd[6] ** 2 + S["f2"] * qd[7] ** 2
    ) / 2
    if not exact_rotation:
        # Linearized form of Eq. 7: EB-relative kinematics at psi2 = 0, psi2' kept.
        T = T.subs(psi2, 0)
        Vg = Vg.subs(psi2, 0)
    T = sp.expand(T)
    V = sp.expand(Vg) + Vs
    Q = sp.Matrix([0, 0, 0, 0, 0, 0, S["Te1"], S["Te2"]])

    dTdqd = sp.Matrix([sp.diff(T, v) for v in qd])
    Mm = dTdqd.jacobian(qdv)
    forcing = sp.zeros(8, 1)
    for i in range(8):
        gyro = sum(sp.diff(dTdqd[i], q[j]) * qd[j] for j in range(8))
        forcing[i] = Q[i] - sp.diff(V, q[i]) - sp.diff(D, qd[i]) + sp.diff(T, q[i]) - gyro
    return SymbolicModel(
        q=tuple(q), qd=tuple(qd), symbols=S, T=T, V=V, D=D, Q=Q,
        mass_matrix=Mm, forcing=forcing, exact_rotation=bool(exact_rotation), mount=mount,
    )


# ======================================================================================
# Fast numerical right-hand side (Numba)
# ======================================================================================
@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def _rotor(P, i, sph, cph, dph, spsi, cpsi, vx2, vy2, w2):  # pragma: no cover - compiled
    """Contributions of EB i to the IB block and its own row (Eq. 6 with Eq. 5's T, V).

    With alpha = phi_i - psi2 (exact) or phi_i (linearized), w = R(psi2) J e_hat =
    (-cos alpha, sin alpha), n = dw/dalpha = (sin alpha, cos alpha), sigma = s_i . e_hat,
    a = mo_i r, p = psi2' - phi_i':

    * mass matrix: M[x2,psi2] += a w_x, M[y2,psi2] += a w_y, M[psi2,psi2] += 2 a sigma,
      coupling column b = M[(x2, y2, psi2), phi_i] = -a (w_x, w_y, sigma + r);
    * velocity terms c (moved to the right): c_x2 = a n_x alpha' p, c_y2 = a n_y alpha' p,
      c_psi2 = a sigma' phi'(2 psi2' - phi') [+ a (v2 . n) phi' linearized],
      c_phi = -a sigma' psi2'^2 [- a (v2 . n) psi2' linearized];
    * gravity: + mo g r sin(alpha) on phi_i, - mo g r sin(alpha) on psi2 (exact only).

    Returns (dFx, dFy, dFpsi, dA13, dA23, dA33, b0, b1, b2, Fphi) with Fphi the rotor's
    generalized force without the motor torque.
    """
    exact = P[P_EXACT] != 0.0
    if exact:
        sa = sph * cpsi - cph * spsi
        ca = cph * cpsi + sph * spsi
        dal = dph - w2
    else:
        sa = sph
        ca = cph
        dal = dph
    a = P[P_A1 + i]
    r = P[P_R]
    sx = P[P_S1X + 2 * i]
    sy = P[P_S1Y + 2 * i]
    wgt = P[P_MO1 + i] * P[P_G] * r  # mo_i g r
    wx = -ca
    wy = sa
    nx = sa
    ny = ca
    sig = sx * sph + sy * cph
    dsig = sx * cph - sy * sph
    pp = w2 - dph
    vn = vx2 * nx + vy2 * ny
    dFx = -a * nx * dal * pp
    dFy = -a * ny * dal * pp
    dFp = -a * dsig * dph * (2.0 * w2 - dph)
    if exact:
        dFp -= wgt * sa
        cphi = -a * dsig * w2 * w2
    else:
        dFp -= a * vn * dph
        cphi = -a * vn * w2 - a * dsig * w2 * w2
    Fphi = -P[P_F1 + i] * dph + wgt * sa - cphi
    return dFx, dFy, dFp, a * wx, a * wy, 2.0 * a * sig, -a * wx, -a * wy, -a * (sig + r), Fphi


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def _eliminate_rotor(S11, S22, S33, S12, S13, S23, Fx, Fy, Fp, b0, b1, b2, Fphi, Jo):
    """One rotor's Schur-complement update of the IB block: S -= b b^T / Jo,
    F -= b Fphi / Jo (b = the rotor's coupling row, Fphi its generalized force)."""
    inv = 1.0 / Jo
    f = Fphi * inv
    return (S11 - b0 * b0 * inv, S22 - b1 * b1 * inv, S33 - b2 * b2 * inv,
            S12 - b0 * b1 * inv, S13 - b0 * b2 * inv, S23 - b1 * b2 * inv,
            Fx - b0 * f, Fy - b1 * f, Fp - b2 * f)


@numba.njit(cache=True, fastmath=False, nogil=True)
def machine_rhs(t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """d(state)/dt of the machine (Eq. 6 with T, V, D of Eq. 5; see module docstring).

    y = [q (8), qdot (8), motor-1 states, motor-2 states]; P = :func:`pack_params`;
    kinds = [kind1, kind2, n_states1, n_states2] with kind -1 free rotor (no torque),
    0 ideal drive (phi_i'' = 0; te[i] receives the torque the drive must supply),
    1 Kloss, 2 d-q (:mod:`vibrosync.machine.motors`); mp1, mp2 = motor.pack().  Writes dy and the
    motor torques te[0], te[1] (N*m).  Allocates nothing.

    The 8 x 8 mass matrix is solved by hand: the VB rows are diagonal; the rotor rows are
    eliminated by a Schur complement onto the 3 x 3 IB block (x2, y2, psi2), which is
    solved by cofactors.
    """
    x1 = y[0]
    yy1 = y[1]
    p1 = y[2]
    x2 = y[3]
    yy2 = y[4]
    p2 = y[5]
    vx1 = y[8]
    vy1 = y[9]
    w1 = y[10]
    vx2 = y[11]
    vy2 = y[12]
    w2 = y[13]
    dph1 = y[14]
    dph2 = y[15]
    for k in range(8):
        dy[k] = y[8 + k]

    # VB (decoupled inertially): M1 x1'' = -fx1 (x1' - x2') - kx1 (x1 - x2), etc.
    tq1 = -P[P_FPSI1] * (w1 - w2) - P[P_KPSI1] * (p1 - p2)
    dy[8] = (-P[P_FX1] * (vx1 - vx2) - P[P_KX1] * (x1 - x2)) / P[P_M1]
    dy[9] = (-P[P_FY1] * (vy1 - vy2) - P[P_KY1] * (yy1 - yy2)) / P[P_M1]
    dy[10] = tq1 / P[P_J1]

    # IB springs and dampers
    Fx = -P[P_FX2] * vx2 + P[P_FX1] * (vx1 - vx2) - P[P_KX2] * x2 + P[P_KX1] * (x1 - x2)
    Fy = -P[P_FY2] * vy2 + P[P_FY1] * (vy1 - vy2) - P[P_KY2] * yy2 + P[P_KY1] * (yy1 - yy2)
    Fp = -P[P_FPSI2] * w2 - tq1 - P[P_KPSI2] * p2

    if P[P_EXACT] != 0.0:
        spsi = math.sin(p2)
        cpsi = math.cos(p2)
    else:
        spsi = 0.0
        cpsi = 1.0
    c1 = _rotor(P, 0, math.sin(y[6]), math.cos(y[6]), dph1, spsi, cpsi, vx2, vy2, w2)
    c2 = _rotor(P, 1, math.sin(y[7]), math.cos(y[7]), dph2, spsi, cpsi, vx2, vy2, w2)
    Fx += c1[0] + c2[0]
    Fy += c1[1] + c2[1]
    Fp += c1[2] + c2[2]
    S11 = P[P_M2]
    S22 = P[P_M2]
    S12 = 0.0
    S13 = c1[3] + c2[3]
    S23 = c1[4] + c2[4]
    S33 = P[P_J2] + c1[5] + c2[5]

    # motor torques and electrical state derivatives
    n1 = kinds[2]
    n2 = kinds[3]
    k1 = kinds[0]
    k2 = kinds[1]
    F1 = c1[9]
    F2 = c2[9]
    te[0] = 0.0
    te[1] = 0.0
    # (motors without electrical states, e.g. Kloss, ignore x: skip the slices)
    if k1 > 0:
        if n1 > 0:
            xs = y[16:16 + n1]
            te[0] = motor_torque(k1, mp1, dph1, xs)
            motor_derivs(k1, mp1, dph1, xs, dy[16:16 + n1])
        else:
            te[0] = motor_torque(k1, mp1, dph1, y)
        F1 += te[0]
    if k2 > 0:
        if n2 > 0:
            xs = y[16 + n1:16 + n1 + n2]
            te[1] = motor_torque(k2, mp2, dph2, xs)
            motor_derivs(k2, mp2, dph2, xs, dy[16 + n1:16 + n1 + n2])
        else:
            te[1] = motor_torque(k2, mp2, dph2, y)
        F2 += te[1]

    # Schur complement onto the IB block: S = A - sum b b^T / Jo, rhs = F - sum b Fphi / Jo
    if k1 != 0:
        S11, S22, S33, S12, S13, S23, Fx, Fy, Fp = _eliminate_rotor(
            S11, S22, S33, S12, S13, S23, Fx, Fy, Fp, c1[6], c1[7], c1[8], F1, P[P_JO1])
    if k2 != 0:
        S11, S22, S33, S12, S13, S23, Fx, Fy, Fp = _eliminate_rotor(
            S11, S22, S33, S12, S13, S23, Fx, Fy, Fp, c2[6], c2[7], c2[8], F2, P[P_JO2])
    # Solve the symmetric positive definite 3 x 3 Schur complement by cofactors (one
    # division, no serial chain of square roots); det <= 0 (not positive definite)
    # yields NaN, which the integrator reports as a non-finite state.
    C11 = S22 * S33 - S23 * S23
    C12 = S13 * S23 - S12 * S33
    C13 = S12 * S23 - S13 * S22
    C22 = S11 * S33 - S13 * S13
    C23 = S12 * S13 - S11 * S23
    C33 = S11 * S22 - S12 * S12
    det = S11 * C11 + S12 * C12 + S13 * C13
    inv_det = 1.0 / det if det > 0.0 else math.nan
    a1 = (C11 * Fx + C12 * Fy + C13 * Fp) * inv_det
    a2 = (C12 * Fx + C22 * Fy + C23 * Fp) * inv_det
    a3 = (C13 * Fx + C23 * Fy + C33 * Fp) * inv_det
    dy[11] = a1
    dy[12] = a2
    dy[13] = a3
    g1 = c1[6] * a1 + c1[7] * a2 + c1[8] * a3
    g2 = c2[6] * a1 + c2[7] * a2 + c2[8] * a3
    if k1 != 0:
        dy[14] = (F1 - g1) / P[P_JO1]
    else:  # prescribed speed: phi'' = 0, the drive supplies b . z'' - F_phi
        dy[14] = 0.0
        te[0] = g1 - F1
    if k2 != 0:
        dy[15] = (F2 - g2) / P[P_JO2]
    else:
        dy[15] = 0.0
        te[1] = g2 - F2


# ======================================================================================
# NumPy evaluation of the derived equations (slow path, cross-checks)
# ======================================================================================
@dataclass(frozen=True)
class NumpyModel:
    """The SymPy-derived equations evaluated with NumPy (lambdified), for cross-checks.

    ``accelerations(q, qd, te)`` solves ``M qdd = F`` with ``np.linalg.solve`` (slow: the
    independent path of the ``scipy`` backend); ``mass_matrix``, ``forcing``, ``energy``.
    """

    params: Params
    exact_rotation: bool
    mount: str
    _f: Any = field(repr=False)
    _values: dict[str, float] = field(repr=False)

    def evaluate(self, q: Any, qd: Any, te: tuple[float, float] = (0.0, 0.0)) -> tuple:
        """(M, F, T, V) at (q, qd) with motor torques te (N*m)."""
        vals = dict(self._values)
        vals["Te1"], vals["Te2"] = float(te[0]), float(te[1])
        return self._f(q, qd, vals)

    def mass_matrix(self, q: Any) -> np.ndarray:
        """8 x 8 mass matrix at q (kg, kg*m, kg*m^2)."""
        return self.evaluate(q, np.zeros(8))[0]

    def energy(self, y: Any) -> float:
        """T + V (J) of the mechanical state y = [q, qd] (V from static equilibrium)."""
        y = np.asarray(y, dtype=float)
        _, _, T, V = self.evaluate(y[:8], y[8:16])
        return T + V

    def accelerations(
        self, q: Any, qd: Any, te: tuple[float, float], ideal: tuple[bool, bool] = (False, False)
    ) -> tuple[np.ndarray, np.ndarray]:
        """(qdd, te) with prescribed phi'' = 0 for ideal rotors (their te is returned)."""
        M, F, _, _ = self.evaluate(q, qd, te)
        te = np.array(te, dtype=float)
        if not any(ideal):
            return np.linalg.solve(M, F), te
        keep = [k for k in range(8) if not (k >= 6 and ideal[k - 6])]
        qdd = np.zeros(8)
        qdd[keep] = np.linalg.solve(M[np.ix_(keep, keep)], F[keep])
        for i in range(2):
            if ideal[i]:
                row = 6 + i
                te[i] = M[row] @ qdd - (F[row] - te[i])
        return qdd, te


def numpy_model(
    params: Params, *, exact_rotation: bool = True, mount: Mount = "paper"
) -> NumpyModel:
    """Lambdified :func:`derive_equations` for ``params`` (a :class:`NumpyModel`)."""
    check_mechanics(params, mount)
    sym = derive_equations(bool(exact_rotation), mount)
    return NumpyModel(params, bool(exact_rotation), mount, sym.lambdified(), symbol_values(params))


def mass_matrix(params: Params, q: Any, *, exact_rotation: bool = True,
                mount: Mount = "paper") -> np.ndarray:
    """8 x 8 mass matrix of the derived equations at configuration q (Eq. 6)."""
    return numpy_model(params, exact_rotation=exact_rotation, mount=mount).mass_matrix(q)


def energy(params: Params, y: Any, *, exact_rotation: bool = True,
           mount: Mount = "paper") -> float:
    """Total mechanical energy T + V (J) of state y = [q, qd] (Eq. 5, V from equilibrium)."""
    return numpy_model(params, exact_rotation=exact_rotation, mount=mount).energy(y)
