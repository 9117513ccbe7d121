"""Self-synchronization of exciters at the same frequency: Blekhman's first-order method.

Blekhman, *Vibrational Mechanics* (World Scientific, 2000), Ch. 5-6 (vibrational moments,
the integral criterion); the same averaging as Zhao, Zhu, Wang, Wen, *Shock and Vibration*
16 (2009) 505-515 (two exciters, "torque of frequency capture").

The rotors turn at phi_i = Omega t + alpha_i (Omega = n x speed, alpha_i slow); the bodies
follow the linear steady state of :mod:`vibrosync.machines.linear`.  The torque the
bodies' motion exerts on rotor i, averaged over a period, is (d'Alembert: the eccentric's
inertial force -m_i a_i at its shaft, times d(offset)/d phi_i, and the torque of its weight
on the rotated host, d_i m_i g r_i psi cos(phi_i); the terms in psi'' average to zero,
higher orders in the body motion dropped)

    V_i = -m_i < e_phi,i . a_shaft,i > + d_i m_i g r_i < psi_host cos phi_i >
        = sum_j Re[T_ij e^{i (alpha_j - alpha_i)}],
    T_ij = 1/2 Omega^2 m_i r_i m_j r_j (Omega^2 c_i^H B(s_i) + d_i g u_psi) H(Omega) b_j,

with e_phi,i = d e_i / d phi_i = Re[r_i c_i e^{i phi_i}], c_i = (-d_i, i), B(s) the point
matrix of the shaft, H the receptance and b_j the force pattern of exciter j
(:func:`vibrosync.machines.linear.excitation`), u_psi picks the host's psi.  This is
the first-order theory of :func:`vibrosync.theory.synchronization.vibrational_torques`
for any machine.  V_ii = Re T_ii < 0 is exciter i's own
vibration load (the power its force feeds the dampers, over Omega); exciters at other
frequencies add nothing at this order.

Synchronous states (motors with equal torque-speed slopes k, the classical assumption):
the phase dynamics k alpha_i' = Delta T_i + V_i(alpha) - (common) have fixed points where
Delta T_i + V_i is the same for every exciter; with balanced motors (Delta T = 0) the
V_i are equal.  A state is stable when the Jacobian G_kl = dV_k/d alpha_l, restricted to
phase differences (its rows sum to zero), has eigenvalues with negative real parts.  For
two exciters, g(delta) = V_1 - V_2 = g0 + Re[G e^{i delta}] (delta = alpha_2 - alpha_1),
the states solve g(delta) = Delta T (Delta T = T_2 - T_1, the excess torque of motor 2),
they are stable where g'(delta) > 0, and they exist while g0 - |G| <= Delta T <= g0 + |G|:
the capture range (Zhao et al. 2009: "the synchronous torque must exceed the difference
of the residual torques").  The capture torque of a state is the largest |Delta T| it
survives in both directions, min(g0 + |G|, |G| - g0).  For three or more exciters the
capture torque of a state is found by continuation in an excess torque on each exciter.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync._json import ResultMixin, quantity
from vibrosync._numeric import wrap_pi
from vibrosync.errors import ParameterError
from vibrosync.machines.description import Machine
from vibrosync.machines.linear import _speed, excitation, linear_model, point_matrix

__all__ = [
    "torque_coefficients",
    "vibrational_torques",
    "vibration_loads",
    "SyncState",
    "SyncAnalysis",
    "synchronization",
    "operating_phases",
]

#: Two phase states closer than this are the same state, rad.
_SAME = 1e-6
#: Newton iterations and tolerance (on the torque differences relative to the coupling).
_NEWTON_ITER = 60
_NEWTON_TOL = 1e-12


def _group(machine: Machine, harmonic: int) -> list[int]:
    return [i for i, e in enumerate(machine.exciters) if e.harmonic == harmonic]


def torque_coefficients(machine: Machine, harmonic: int = 1, *, speed: float | None = None,
                        gravity: bool = True) -> tuple[np.ndarray, list[int]]:
    """(T, indices): the complex T_ij (N*m) of the exciters of one harmonic (module
    docstring) and their positions in ``machine.exciters`` (``gravity=False``: without
    the eccentrics' weight)."""
    w = _speed(machine, speed)
    idx = _group(machine, harmonic)
    lm = linear_model(machine)
    Om = harmonic * w
    H = np.linalg.inv(lm.K - Om**2 * lm.M + 1j * Om * lm.C)
    T = np.zeros((len(idx), len(idx)), dtype=complex)
    for a, i in enumerate(idx):
        ei = machine.exciters[i]
        h = machine.body_index(ei.body)
        Bi = np.zeros((2, lm.M.shape[0]))
        Bi[:, 3 * h:3 * h + 3] = point_matrix(ei.at)
        ci = np.array([-float(ei.direction), 1j])
        row = Om**2 * (ci.conj() @ Bi)
        if gravity:  # the weight's torque d m g r psi cos(phi)
            row[3 * h + 2] += ei.direction * machine.g
        row = row @ H
        for b, j in enumerate(idx):
            ej = machine.exciters[j]
            T[a, b] = 0.5 * Om**2 * ei.static_moment * ej.static_moment * (
                row @ excitation(machine, j, Om, gravity=gravity))
    return T, idx


def _torques(T: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    e = np.exp(1j * alpha)
    return np.real((T * e[None, :]) * e.conj()[:, None]).sum(axis=1)


def _jacobian(T: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """G_kl = dV_k / d alpha_l."""
    e = np.exp(1j * alpha)
    P = np.real(1j * (T * e[None, :]) * e.conj()[:, None])
    G = P.copy()
    np.fill_diagonal(G, 0.0)
    G[np.diag_indices_from(G)] = -G.sum(axis=1)
    return G


def vibrational_torques(machine: Machine, phases: Any = None, *,
                        speed: float | None = None) -> np.ndarray:
    """V_i (N*m) on every exciter at phases alpha_i (linear steady state; positive: drives
    the rotor).  Each harmonic's group counts on its own (module docstring)."""
    from vibrosync.machines.linear import _phases

    alpha = _phases(machine, phases)
    out = np.zeros(len(machine.exciters))
    for n in sorted({e.harmonic for e in machine.exciters}):
        T, idx = torque_coefficients(machine, n, speed=speed)
        out[idx] = _torques(T, alpha[idx])
    return out


def vibration_loads(machine: Machine, *, speed: float | None = None,
                    gravity: bool = True) -> np.ndarray:
    """Mean load (N*m) on each exciter turning alone at n_i x speed: its shaft friction
    f_i n_i speed plus its own vibration load -Re T_ii (the coupling with the others
    depends on the phases and is left out, as for the paper's motor sizing,
    :func:`vibrosync.machine.sizing.load_torques`, which also leaves out the weight:
    ``gravity=False``)."""
    w = _speed(machine, speed)
    out = np.zeros(len(machine.exciters))
    for n in sorted({e.harmonic for e in machine.exciters}):
        T, idx = torque_coefficients(machine, n, speed=w, gravity=gravity)
        for a, i in enumerate(idx):
            out[i] = machine.exciters[i].friction * n * w - float(T[a, a].real)
    return out


@dataclass(frozen=True)
class SyncState(ResultMixin):
    """One synchronous phase state of a group of exciters."""

    phases: np.ndarray = quantity("rad", "alpha_i - alpha_first of the group, in [-pi, pi)")
    stable: bool = quantity("", "all difference eigenvalues with negative real part")
    eigenvalues: np.ndarray = quantity("N*m/rad", "eigenvalues of dV/d alpha on phase "
                                       "differences (stable: real parts < 0)")
    torques: np.ndarray = quantity("N*m", "V_i at the state (the same for every exciter "
                                   "with balanced motors)")
    capture_torque: float = quantity("N*m", "largest excess motor torque on one exciter "
                                     "that the state survives in both directions")
    capture_range: tuple[float, float] = quantity(
        "N*m", "two exciters: the range of T_2 - T_1 over which the state exists")


@dataclass(frozen=True)
class SyncAnalysis(ResultMixin):
    """Synchronous states of the exciters of one harmonic (module docstring)."""

    harmonic: int = quantity("1", "n")
    frequency: float = quantity("rad/s", "n x speed")
    exciters: tuple[str, ...] = quantity("", "the group, in machine order")
    coefficients: np.ndarray = quantity("N*m", "T_ij (complex)")
    self_loads: np.ndarray = quantity("N*m", "-Re T_ii: each exciter's own vibration load")
    coupling: float = quantity("N*m", "two exciters: |G|, the amplitude of V_1 - V_2")
    offset: float = quantity("N*m", "two exciters: g0 = Re T_11 - Re T_22")
    capture_range: tuple[float, float] = quantity(
        "N*m", "two exciters: the excess torque T_2 - T_1 of motor 2 over motor 1 for which "
        "synchronous states exist, g0 -+ |G|")
    states: tuple[SyncState, ...] = quantity("", "the synchronous states with balanced "
                                             "motors, stable first (none when |g0| > |G|)")

    @property
    def stable_states(self) -> tuple[SyncState, ...]:
        return tuple(s for s in self.states if s.stable)

    def torques(self, phases: Any) -> np.ndarray:
        """V_i (N*m) of the group at phases (one per exciter of the group, rad)."""
        return _torques(self.coefficients, np.asarray(phases, dtype=float))

    def states_at(self, excess: float) -> tuple[SyncState, ...]:
        """Two exciters: the states when motor 2 delivers ``excess`` N*m more than motor 1
        at the common speed (unbalanced motors: g(delta) = excess), stable first; none
        outside :attr:`capture_range`."""
        if len(self.exciters) != 2:
            raise ParameterError(f"states_at: {len(self.exciters)} exciters; for two only",
                                 field_name="excess")
        states, _, _ = _two(self.coefficients, float(excess))
        return tuple(sorted(states, key=lambda st: not st.stable))


def _state(T: np.ndarray, alpha: np.ndarray, capture: tuple[float, float] | None,
           cap_torque: float | None) -> SyncState:
    alpha = np.asarray(wrap_pi(alpha - alpha[0]), dtype=float)
    G = _jacobian(T, alpha)
    ev = np.linalg.eigvals(G)
    # drop the neutral eigenvalue of a common phase shift (G 1 = 0)
    k = int(np.argmin(np.abs(ev)))
    ev = np.delete(ev, k)
    scale = max(float(np.max(np.abs(T))), 1e-300)
    stable = bool(np.all(ev.real < -1e-12 * scale))
    ev_out = ev.real if np.allclose(ev.imag, 0.0, atol=1e-12 * scale) else ev
    if cap_torque is None:
        cap_torque = _capture_by_continuation(T, alpha) if stable else 0.0
    return SyncState(alpha, stable, np.asarray(ev_out), _torques(T, alpha), float(cap_torque),
                     capture if capture is not None else (math.nan, math.nan))


def _residual(T: np.ndarray, delta: np.ndarray, excess: np.ndarray) -> np.ndarray:
    alpha = np.concatenate([[0.0], delta])
    V = _torques(T, alpha) + excess
    return V[1:] - V[0]


def _newton(T: np.ndarray, delta: np.ndarray, excess: np.ndarray) -> np.ndarray | None:
    scale = max(float(np.max(np.abs(T))), 1e-300)
    d = delta.copy()
    for _ in range(_NEWTON_ITER):
        r = _residual(T, d, excess)
        if np.max(np.abs(r)) < _NEWTON_TOL * scale:
            return d
        alpha = np.concatenate([[0.0], d])
        G = _jacobian(T, alpha)
        Jr = G[1:, 1:] - G[0:1, 1:]
        try:
            step = np.linalg.solve(Jr, -r)
        except np.linalg.LinAlgError:
            return None
        lim = np.max(np.abs(step))
        if lim > 0.5:
            step *= 0.5 / lim
        d = d + step
    r = _residual(T, d, excess)
    return d if np.max(np.abs(r)) < 1e-9 * scale else None


def _stable_at(T: np.ndarray, delta: np.ndarray) -> bool:
    alpha = np.concatenate([[0.0], delta])
    ev = np.linalg.eigvals(_jacobian(T, alpha))
    ev = np.delete(ev, int(np.argmin(np.abs(ev))))
    return bool(np.all(ev.real < 0.0))


def _capture_by_continuation(T: np.ndarray, alpha: np.ndarray) -> float:
    """Smallest (over exciters and signs) excess torque at which the stable state, followed
    by continuation from the balanced one, disappears or loses stability (N*m)."""
    n = T.shape[0]
    scale = float(np.sum(np.abs(T)))
    best = math.inf
    for k in range(n):
        for sign in (1.0, -1.0):
            lo, hi = 0.0, None
            d = alpha[1:].copy()
            step = 0.02 * scale
            x = 0.0
            while hi is None and x < 10 * scale:
                x_new = x + step
                e = np.zeros(n)
                e[k] = sign * x_new
                d_new = _newton(T, d, e)
                if d_new is None or not _stable_at(T, d_new):
                    hi = x_new
                    break
                lo, x, d = x_new, x_new, d_new
            if hi is None:
                continue
            d_lo = d
            for _ in range(40):  # bisection of the fold
                mid = 0.5 * (lo + hi)
                e = np.zeros(n)
                e[k] = sign * mid
                d_mid = _newton(T, d_lo, e)
                if d_mid is None or not _stable_at(T, d_mid):
                    hi = mid
                else:
                    lo, d_lo = mid, d_mid
                if hi - lo < 1e-9 * scale:
                    break
            best = min(best, lo)
    return best if math.isfinite(best) else 10 * scale


def _two(T: np.ndarray, excess: float = 0.0) -> tuple[list[SyncState], float, float]:
    """States of two exciters with motor 2's excess torque ``excess`` (closed form)."""
    g0 = float(T[0, 0].real - T[1, 1].real)
    G = complex(T[0, 1] - np.conj(T[1, 0]))
    amp = abs(G)
    states = []
    if amp > 0 and abs(g0 - excess) <= amp:
        base = math.acos(max(-1.0, min(1.0, (excess - g0) / amp)))
        rng = (g0 - amp, g0 + amp)
        cap = max(min(g0 + amp - excess, excess - g0 + amp), 0.0)  # margin both ways
        for sgn in (1.0, -1.0):
            delta = sgn * base - math.atan2(G.imag, G.real)
            stable = math.sin(delta + math.atan2(G.imag, G.real)) < 0.0
            st = _state(T, np.array([0.0, delta]), rng, cap if stable else 0.0)
            if not any(abs(wrap_pi(st.phases[1] - s.phases[1])) < _SAME for s in states):
                states.append(st)
    return states, amp, g0


def _many(T: np.ndarray) -> list[SyncState]:
    n = T.shape[0]
    grid = np.arange(8) * (math.pi / 4)
    found: list[np.ndarray] = []
    for start in itertools.product(grid, repeat=n - 1):
        d = _newton(T, np.array(start), np.zeros(n))
        if d is None:
            continue
        d = np.asarray(wrap_pi(d), dtype=float)
        if not any(np.max(np.abs(wrap_pi(d - f))) < 1e-6 for f in found):
            found.append(d)
    return [_state(T, np.concatenate([[0.0], d]), None, None) for d in found]


def synchronization(machine: Machine, *, harmonic: int | None = None,
                    speed: float | None = None) -> tuple[SyncAnalysis, ...]:
    """Synchronous states of every group of two or more exciters of equal harmonic (or of
    ``harmonic`` only), with stability and capture torque (module docstring)."""
    groups = sorted({e.harmonic for e in machine.exciters})
    if harmonic is not None:
        if harmonic not in groups:
            raise ParameterError(f"harmonic = {harmonic!r}: no exciter has it (have "
                                 f"{', '.join(map(str, groups)) or 'none'})",
                                 field_name="harmonic")
        groups = [harmonic]
    w = _speed(machine, speed)
    out = []
    for n in groups:
        T, idx = torque_coefficients(machine, n, speed=w)
        if len(idx) < 2:
            continue
        if len(idx) > 5:
            raise ParameterError(f"harmonic {n}: {len(idx)} exciters; the search of all "
                                 "states handles at most 5", field_name="exciters")
        if len(idx) == 2:
            states, amp, g0 = _two(T)
        else:
            states, amp, g0 = _many(T), math.nan, math.nan
        states = sorted(states, key=lambda s: (not s.stable, float(np.sum(np.abs(s.phases)))))
        rng = (g0 - amp, g0 + amp) if len(idx) == 2 else (math.nan, math.nan)
        out.append(SyncAnalysis(n, n * w, tuple(machine.exciters[i].name for i in idx), T,
                                -np.real(np.diag(T)), amp, g0, rng, tuple(states)))
    return tuple(out)


def operating_phases(machine: Machine, analyses: tuple[SyncAnalysis, ...] | None = None,
                     ) -> tuple[np.ndarray, tuple[str, ...]]:
    """The phases alpha_i of the machine's operating state: each group's first stable
    synchronous state (:func:`synchronization`, or ``analyses`` of it), 0 for an exciter
    alone at its harmonic and for a group without a stable state (with a note saying so).
    Between harmonics first-order synchronization sets no phase: each harmonic's first
    exciter is at 0, and a note says that the path (its stroke, shape and peak
    acceleration) depends on that choice.  The phases ``response --machine`` shows the
    response at."""
    phases = np.zeros(len(machine.exciters))
    notes = []
    harmonics = sorted({e.harmonic for e in machine.exciters})
    if len(harmonics) > 1:
        notes.append(f"exciters at harmonics {', '.join(map(str, harmonics))}: their relative "
                     "phase is not set at first order and is taken 0 here (the path's stroke "
                     "and shape depend on it; sync --machine gives the locked theta)")
    for sa in synchronization(machine) if analyses is None else analyses:
        idx = [machine.exciter_index(n) for n in sa.exciters]
        if sa.stable_states:
            phases[idx] = sa.stable_states[0].phases
        else:
            notes.append(f"harmonic {sa.harmonic}: no stable synchronous state with balanced "
                         "motors; phases 0 used")
    return phases, tuple(notes)
