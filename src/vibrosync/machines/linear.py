"""Linear analysis of any described machine (closed form, NumPy).

The bodies' small motions about the static equilibrium with the exciters turning at
constant speeds (the first approximation of Blekhman, *Vibrational Mechanics*, 2000,
Ch. 5; Eq. 10-11 of Hou et al. 2025 for the paper's machine):

    M z'' + C z' + K z = sum_i m_i r_i Omega_i^2 Re[b_i e^{i (Omega_i t + alpha_i)}]

* z: x, y, psi of each body's frame origin (:mod:`vibrosync.machines.description`).
* M: each body with its exciters' masses lumped at their shafts (:class:`~vibrosync.machines.
  description.Totals`): [[m, 0, -S_y], [0, m, S_x], [-S_y, S_x, J_O]] per body, the rest
  value of the exact mass matrix averaged over the rotors' phases.
* K, C: supports, u = X + psi (-a_y, a_x) for an attachment point a (the first-order
  rotation), K += B_A^T K_s B_A ... with d = B_A z_A - B_B z_B, plus kpsi on psi_A - psi_B;
  gravity adds the pendulum stiffness -g S_y on psi of a body whose static centre of mass
  is off its frame origin (the second derivative of g [(R(psi) S)_y - S_x psi]).
* Excitation of exciter i (phase phi_i = Omega_i t + alpha_i, Omega_i = n_i speed): the
  centrifugal force m r Omega^2 (-d sin phi, cos phi) at its shaft s (host frame) and the
  moment d m g r sin(phi) of the eccentric's weight (V = m g (R(psi) e)_y, first order):
  b_i = (i d, 1, s_x - i d s_y - i d g / Omega^2) on the host's (x, y, psi).

Steady state, per harmonic Omega: Z = (K - Omega^2 M + i Omega C)^-1 F, z(t) = Re[Z e^{i
Omega t}].  Points: u = X + psi (-p_y, p_x).  Stroke: the largest chord of a point's path
over one base period (2 x semi-major axis of an ellipse); axis ratio: sqrt of the ratio of
the eigenvalues of the path's covariance (b/a for an ellipse); angle: direction of the
major axis.  Support forces: those the support exerts on body B (the ground) = K_s d +
C_s d' and kpsi (psi_A - psi_B) + cpsi (...)'; static ones from K z_s = G (gravity, the
weights at their static centres of mass), i.e. the preloads of the supports.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync._json import ResultMixin, quantity
from vibrosync.errors import ParameterError
from vibrosync.machines.description import GROUND, Machine

__all__ = [
    "LinearModel",
    "linear_model",
    "Modes",
    "modes",
    "excitation",
    "HarmonicResponse",
    "PathMetrics",
    "Response",
    "response",
    "PointMotion",
    "SupportForce",
    "point_matrix",
    "single_response",
    "STANDARD_GRAVITY",
]

#: g in the "g-level" of an acceleration, m/s^2 (standard gravity, ISO 80000-3).
STANDARD_GRAVITY = 9.80665
#: Samples per base period and harmonic for paths made of several harmonics.
_SAMPLES = 256


# ======================================================================================
# Matrices
# ======================================================================================
@dataclass(frozen=True)
class LinearModel(ResultMixin):
    """M, K, C of the bodies' coordinates at rest (module docstring)."""

    coordinates: tuple[str, ...] = quantity("", "x, y, psi of each body")
    M: np.ndarray = quantity("kg, kg*m, kg*m^2", "mass matrix")
    K: np.ndarray = quantity("N/m, N/rad, N*m/rad", "stiffness matrix")
    C: np.ndarray = quantity("N*s/m, N*s/rad, N*m*s/rad", "damping matrix")


def point_matrix(p: tuple[float, float] | np.ndarray) -> np.ndarray:
    """B(p) = [[1, 0, -p_y], [0, 1, p_x]]: displacement of point p of a body from its (x, y,
    psi), to first order in psi."""
    return np.array([[1.0, 0.0, -float(p[1])], [0.0, 1.0, float(p[0])]])


def _support_operator(machine: Machine, s: Any) -> tuple[np.ndarray, np.ndarray]:
    """(D, R): d = D z (translational deflection, 2 x n), rotation difference R z (1 x n)."""
    n = 3 * len(machine.bodies)
    D = np.zeros((2, n))
    R = np.zeros((1, n))
    a = machine.body_index(s.body)
    D[:, 3 * a:3 * a + 3] += point_matrix(s.at)
    R[0, 3 * a + 2] += 1.0
    if s.other != GROUND:
        b = machine.body_index(s.other)
        D[:, 3 * b:3 * b + 3] -= point_matrix(s.other_at)
        R[0, 3 * b + 2] -= 1.0
    return D, R


def linear_model(machine: Machine) -> LinearModel:
    """M, K, C at rest (module docstring)."""
    nb = len(machine.bodies)
    M = np.zeros((3 * nb, 3 * nb))
    K = np.zeros_like(M)
    C = np.zeros_like(M)
    for i, t in enumerate(machine.totals()):
        sx, sy = t.static_moment
        M[3 * i:3 * i + 3, 3 * i:3 * i + 3] = [[t.mass, 0.0, -sy], [0.0, t.mass, sx],
                                               [-sy, sx, t.inertia]]
        K[3 * i + 2, 3 * i + 2] += -machine.g * sy
    for s in machine.supports:
        D, R = _support_operator(machine, s)
        K += D.T @ s.stiffness_matrix() @ D + s.kpsi * (R.T @ R)
        C += D.T @ s.damping_matrix() @ D + s.cpsi * (R.T @ R)
    names = tuple(c for c in machine.coordinates if not c.endswith(".phi"))
    return LinearModel(names, M, K, C)


# ======================================================================================
# Modes
# ======================================================================================
@dataclass(frozen=True)
class Modes(ResultMixin):
    """Undamped natural frequencies and mode shapes (K phi = omega^2 M phi).

    ``shapes[:, k]`` is mode k scaled to its largest component +1 (m or rad); rigid-body
    modes (a machine not held in every direction) have frequency 0.
    """

    coordinates: tuple[str, ...] = quantity("", "x, y, psi of each body")
    frequencies: np.ndarray = quantity("rad/s", "natural frequencies, ascending")
    shapes: np.ndarray = quantity("m or rad", "mode shapes (columns)")

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.frequencies / (2.0 * math.pi)


def modes(machine: Machine) -> Modes:
    """Natural frequencies (rad/s) and mode shapes of the linear model (Cholesky of M)."""
    lm = linear_model(machine)
    L = np.linalg.cholesky(lm.M)
    Li = np.linalg.inv(L)
    A = Li @ lm.K @ Li.T
    lam, V = np.linalg.eigh((A + A.T) / 2.0)
    shapes = Li.T @ V
    for k in range(shapes.shape[1]):
        j = int(np.argmax(np.abs(shapes[:, k])))
        shapes[:, k] /= shapes[j, k]
    scale = max(float(np.max(np.abs(lam))), 1e-300)
    lam = np.where(lam < 1e-12 * scale, 0.0, lam)  # rigid-body modes: round-off to zero
    return Modes(lm.coordinates, np.sqrt(lam), shapes)


# ======================================================================================
# Steady-state response
# ======================================================================================
def excitation(machine: Machine, index: int, omega: float, *,
               gravity: bool = True) -> np.ndarray:
    """b_i (complex, 3 x bodies): the force pattern of exciter ``index`` turning at
    ``omega`` per unit of m r omega^2 e^{i phi} (module docstring; ``gravity=False``
    leaves the eccentric weight's moment out)."""
    e = machine.exciters[index]
    h = machine.body_index(e.body)
    b = np.zeros(3 * len(machine.bodies), dtype=complex)
    d = float(e.direction)
    # centrifugal force at the shaft and its moment; the eccentric's weight adds the
    # moment d m g r sin(phi) (-dV/dpsi of V = m g (R e)_y)
    b[3 * h:3 * h + 3] = (1j * d, 1.0,
                          e.at[0] - 1j * d * e.at[1]
                          - (1j * d * machine.g / omega**2 if gravity else 0.0))
    return b


def _phases(machine: Machine, phases: Any) -> np.ndarray:
    n = len(machine.exciters)
    if phases is None:
        return np.zeros(n)
    if isinstance(phases, Mapping):
        out = np.zeros(n)
        for name, v in phases.items():
            out[machine.exciter_index(name)] = float(v)
        return out
    arr = np.asarray(phases, dtype=float).ravel()
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise ParameterError(f"phases = {phases!r}: expected {n} finite values, one per "
                             "exciter (unit: rad)", field_name="phases")
    return arr


def _speed(machine: Machine, speed: Any) -> float:
    w = machine.speed if speed is None else speed
    if isinstance(w, bool) or not isinstance(w, (int, float, np.floating)) or not (
            math.isfinite(float(w)) and float(w) > 0):
        raise ParameterError(f"speed = {speed!r}: must be finite and > 0 (unit: rad/s)",
                             field_name="speed")
    return float(w)


def receptance(machine: Machine, omega: float, lm: LinearModel | None = None) -> np.ndarray:
    """H(omega) = (K - omega^2 M + i omega C)^-1 (complex, m/N)."""
    lm = lm or linear_model(machine)
    Z = lm.K - omega**2 * lm.M + 1j * omega * lm.C
    return np.linalg.inv(Z)


@dataclass(frozen=True)
class HarmonicResponse(ResultMixin):
    """The response at one harmonic n: z(t) = Re[amplitudes e^{i n speed t}]."""

    harmonic: int = quantity("1", "n")
    frequency: float = quantity("rad/s", "n x speed")
    amplitudes: np.ndarray = quantity("m or rad", "complex amplitudes of the coordinates")


@dataclass(frozen=True)
class PathMetrics(ResultMixin):
    """The path of one point of a body: stroke, shape, direction and peak acceleration
    (module docstring).  The linear analysis gives it per period
    (:class:`PointMotion`), a simulation over a window."""

    body: str = quantity("", "body")
    point: tuple[float, float] = quantity("m", "point in the body frame")
    stroke: float = quantity("m", "largest chord of the path (peak-to-peak)")
    axis_ratio: float = quantity("1", "minor/major axis of the path (0: a straight line)")
    angle: float = quantity("rad", "direction of the major axis from x, in [0, pi)")
    peak_acceleration_g: float = quantity("g", "largest acceleration / standard gravity")


@dataclass(frozen=True)
class PointMotion(PathMetrics):
    """Steady motion of one point of a body by the linear analysis: the path metrics over
    a period, and the harmonics they come from."""

    peak_acceleration: float = quantity("m/s^2", "largest acceleration over a period")
    amplitudes: tuple[np.ndarray, ...] = quantity("m", "complex (x, y) amplitude per harmonic",
                                                  in_dict=False)
    harmonics: tuple[int, ...] = quantity("1", "harmonic of each amplitude", in_dict=False)
    speed: float = quantity("rad/s", "base speed", in_dict=False)

    def path(self, samples: int = 361) -> np.ndarray:
        """(samples, 2) displacement over one base period (m)."""
        tau = np.linspace(0.0, 2.0 * math.pi, samples)
        out = np.zeros((samples, 2))
        for n, U in zip(self.harmonics, self.amplitudes, strict=True):
            out += np.real(np.outer(np.exp(1j * n * tau), U))
        return out


def diameter(p: np.ndarray) -> float:
    """Largest distance between two of the points p (k, 2): between two vertices of their
    convex hull, taken a block of vertices at a time (a closed orbit sampled finely puts
    nearly every sample on its hull, and the array of all pairs of 10^4 vertices would
    take 1.6 GB)."""
    hull = _hull(p)
    best = 0.0
    for i in range(0, len(hull), 256):
        d = hull[i:i + 256, None, :] - hull[None, :, :]
        best = max(best, float(np.max(np.sum(d * d, axis=-1))))
    return math.sqrt(best)


def _hull(p: np.ndarray) -> np.ndarray:
    """Convex hull vertices of 2-d points (Andrew's monotone chain): the largest chord of a
    set is between two of them."""
    pts = np.unique(p, axis=0)
    if len(pts) < 3:
        return pts

    def cross(o: Any, a: Any, b: Any) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[Any] = []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    upper: list[Any] = []
    for q in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    return np.array(lower[:-1] + upper[:-1])


def path_metrics(amplitudes: tuple[np.ndarray, ...], harmonics: tuple[int, ...],
                 speed: float) -> tuple[float, float, float, float]:
    """(stroke, axis_ratio, angle, peak acceleration) of u = sum Re[U_n e^{i n tau}]; a
    point nothing drives (no harmonics: a machine without exciters) stands still: stroke,
    axis ratio and acceleration 0, angle NaN (it has no direction)."""
    if not amplitudes:
        return 0.0, 0.0, math.nan, 0.0
    cov = sum(0.5 * np.real(np.outer(U, U.conj())) for U in amplitudes)
    lam, vec = np.linalg.eigh(np.asarray(cov) + np.zeros((2, 2)))
    major = vec[:, 1]
    angle = math.atan2(major[1], major[0]) % math.pi
    ratio = math.sqrt(max(lam[0], 0.0) / lam[1]) if lam[1] > 0 else 0.0
    if len(amplitudes) == 1:  # an ellipse: exact axes
        U = amplitudes[0]
        A = np.column_stack([U.real, -U.imag])
        sv = np.linalg.svd(A, compute_uv=False)
        w = harmonics[0] * speed
        return 2.0 * float(sv[0]), ratio, angle, w * w * float(sv[0])
    m = _SAMPLES * max(harmonics)
    tau = np.linspace(0.0, 2.0 * math.pi, m, endpoint=False)
    pos = np.zeros((m, 2))
    acc = np.zeros((m, 2))
    for n, U in zip(harmonics, amplitudes, strict=True):
        ph = np.outer(np.exp(1j * n * tau), U)
        pos += np.real(ph)
        acc -= (n * speed) ** 2 * np.real(ph)
    return diameter(pos), ratio, angle, float(np.max(np.hypot(acc[:, 0], acc[:, 1])))


@dataclass(frozen=True)
class SupportForce(ResultMixin):
    """Forces a support passes into its body B (the ground for a ground support)."""

    support: str = quantity("", "support")
    other: str = quantity("", "body B or ground")
    static: tuple[float, float, float] = quantity("N, N, N*m", "static force (x, y) and moment "
                                                  "(the preload under gravity)")
    dynamic_peak: float = quantity("N", "largest |force| of the dynamic part over a period")
    dynamic_moment_peak: float = quantity("N*m", "largest |moment| of the dynamic part")
    amplitudes: tuple[np.ndarray, ...] = quantity("N, N, N*m", "complex (Fx, Fy, M) per "
                                                  "harmonic", in_dict=False)


@dataclass(frozen=True)
class Response(ResultMixin):
    """Steady-state response of the linear model to the exciters at given phases."""

    speed: float = quantity("rad/s", "base speed")
    phases: np.ndarray = quantity("rad", "alpha_i: phi_i(t) = n_i speed t + alpha_i")
    harmonics: tuple[HarmonicResponse, ...] = quantity("", "response per harmonic")
    machine: Machine = quantity("", "the machine", in_dict=False)

    def displacements(self, t: Any) -> np.ndarray:
        """z(t), shape t.shape + (3 x bodies,)."""
        t = np.asarray(t, dtype=float)
        out = np.zeros(t.shape + (3 * len(self.machine.bodies),))
        for h in self.harmonics:
            out += np.real(np.exp(1j * h.frequency * t)[..., None] * h.amplitudes)
        return out

    def point(self, body: str, at: tuple[float, float] | None = None) -> PointMotion:
        """Motion of point ``at`` (body frame; default: the body's static centre of mass
        with its exciters at their shafts)."""
        i = self.machine.body_index(body)
        if at is None:
            tot = self.machine.totals()[i]
            at = (tot.static_moment[0] / tot.mass, tot.static_moment[1] / tot.mass)
        at = (float(at[0]), float(at[1]))
        B = point_matrix(at)
        amps = tuple(B @ h.amplitudes[3 * i:3 * i + 3] for h in self.harmonics)
        ns = tuple(h.harmonic for h in self.harmonics)
        stroke, ratio, angle, acc = path_metrics(amps, ns, self.speed)
        return PointMotion(body=body, point=at, stroke=stroke, axis_ratio=ratio, angle=angle,
                           peak_acceleration_g=acc / STANDARD_GRAVITY, peak_acceleration=acc,
                           amplitudes=amps, harmonics=ns, speed=self.speed)

    def support_forces(self) -> tuple[SupportForce, ...]:
        """Static and dynamic forces of every support on its body B (module docstring)."""
        m = self.machine
        lm = linear_model(m)
        static = _static_displacement(m, lm)
        weight = m.g * sum(t.mass for t in m.totals())
        out = []
        for s in m.supports:
            D, R = _support_operator(m, s)
            Ks, Cs = s.stiffness_matrix(), s.damping_matrix()
            f0 = Ks @ (D @ static)
            st = _clean((float(f0[0]), float(f0[1]), float(s.kpsi * (R @ static)[0])),
                        weight)
            amps = []
            for h in self.harmonics:
                d = D @ h.amplitudes
                r = (R @ h.amplitudes)[0]
                w = h.frequency
                f = (Ks + 1j * w * Cs) @ d
                amps.append(np.array([f[0], f[1], (s.kpsi + 1j * w * s.cpsi) * r]))
            peak, mpeak = _peaks(amps, [h.harmonic for h in self.harmonics])
            out.append(SupportForce(s.name, s.other, st, peak, mpeak, tuple(amps)))
        return tuple(out)


def _clean(values: tuple[float, ...], scale: float) -> tuple[float, ...]:
    """Round-off of the static solve (below 1e-12 of the machine's weight, N or N*m) as
    0, and no -0.0: a support carrying no horizontal load shows 0."""
    return tuple(0.0 if abs(v) <= 1e-12 * scale else v for v in values)


def _peaks(amps: list[np.ndarray], ns: list[int]) -> tuple[float, float]:
    if not amps:
        return 0.0, 0.0
    m = _SAMPLES * max(ns)
    tau = np.linspace(0.0, 2.0 * math.pi, m, endpoint=False)
    f = np.zeros((m, 3))
    for n, a in zip(ns, amps, strict=True):
        f += np.real(np.outer(np.exp(1j * n * tau), a))
    return float(np.max(np.hypot(f[:, 0], f[:, 1]))), float(np.max(np.abs(f[:, 2])))


def _static_displacement(machine: Machine, lm: LinearModel) -> np.ndarray:
    """z_s with K z_s = G: gravity on each body's static mass (weights at the static
    centres of mass; the supports' preload).  A machine not held statically (K singular)
    gives NaN."""
    G = np.zeros(lm.K.shape[0])
    for i, t in enumerate(machine.totals()):
        G[3 * i + 1] = -machine.g * t.mass
        G[3 * i + 2] = -machine.g * t.static_moment[0]
    try:
        return np.linalg.solve(lm.K, G)
    except np.linalg.LinAlgError:
        return np.full_like(G, np.nan)


def single_response(machine: Machine, index: int, omega: float, phase: float = 0.0, *,
                    gravity: bool = True) -> np.ndarray:
    """Z (complex, 3 x bodies): the steady response to exciter ``index`` alone turning at
    ``omega`` (rad/s) with phase ``phase``, the others' masses still lumped on their hosts."""
    e = machine.exciters[index]
    lm = linear_model(machine)
    F = (e.static_moment * omega**2 * np.exp(1j * phase)
         * excitation(machine, index, omega, gravity=gravity))
    return np.linalg.solve(lm.K - omega**2 * lm.M + 1j * omega * lm.C, F)


def response(machine: Machine, phases: Any = None, *, speed: float | None = None,
             gravity: bool = True) -> Response:
    """Steady-state response to the exciters at phases alpha_i (module docstring).

    ``phases``: None (all 0), a sequence (one per exciter) or a mapping name -> rad.
    ``speed``: base speed (default ``machine.speed``), rad/s.  ``gravity=False``: the
    centrifugal forces only (the eccentrics' weight, a correction of relative size
    g / (Omega^2 l), left out: the simulators' starting state and motor sizing).
    """
    w = _speed(machine, speed)
    alpha = _phases(machine, phases)
    lm = linear_model(machine)
    out = []
    for n in sorted({e.harmonic for e in machine.exciters}):
        Om = n * w
        F = np.zeros(lm.M.shape[0], dtype=complex)
        for i, e in enumerate(machine.exciters):
            if e.harmonic == n:
                F += (e.static_moment * Om**2 * np.exp(1j * alpha[i])
                      * excitation(machine, i, Om, gravity=gravity))
        Z = np.linalg.solve(lm.K - Om**2 * lm.M + 1j * Om * lm.C, F)
        out.append(HarmonicResponse(n, Om, Z))
    return Response(w, alpha, tuple(out), machine)
