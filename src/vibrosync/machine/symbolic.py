"""The equations of motion derived with SymPy from the paper's energies (Eq. 5-6), and their
NumPy evaluation (the slow path of the SciPy backend and of the cross-checks).  The
conventions are those of :mod:`vibrosync.machine.dynamics`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from vibrosync.machine.layout import (
    COORDINATES,
    Mount,
    _mount_sign,
    check_mechanics,
)
from vibrosync.theory.params import Params

__all__ = ["SymbolicModel", "symbol_values", "derive_equations", "NumpyModel", "numpy_model",
           "mass_matrix", "energy"]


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
