"""Any frequency ratio n = 1, 2, 3, 4: first-order theory, presets, motors, simulation.

References: Blekhman, *Synchronization in Science and Technology* (ASME 1988) and
*Vibrational Mechanics* (2000) -- direct separation of motions, integral criterion;
Wen et al., *Vibratory Synchronization and Controlled Synchronization in Engineering*
(Springer 2012) -- two identical co-rotating exciters on a body in plane motion;
Hou et al., *Machines* 2025, 13, 534 (the n = 3 machine, Eq. 20-27).
"""

from __future__ import annotations

import numpy as np
import pytest

from vibrosync.analysis.averaging import mechanical_coupling
from vibrosync.machine import motors as vm
from vibrosync.machine.dynamics import check_mechanics
from vibrosync.simulation import (
    default_motors,
    linear_steady_state,
    load_torques,
    operating_speeds,
    simulate,
)
from vibrosync.theory.modal import chain
from vibrosync.theory.params import ParameterError, preset, preset_names
from vibrosync.theory.response import frf
from vibrosync.theory.synchronization import sync_coefficients, vibrational_torques, wrap_angle

#: A carrier with no springs, no dampers and no gravity: the free rigid body of the
#: classical far-above-resonance theory (the VB is disconnected, k1 = f1 = 0).
FREE = dict(kx1=0.0, ky1=0.0, kpsi1=0.0, kx2=0.0, ky2=0.0, kpsi2=0.0, fx1=0.0, fy1=0.0,
            fpsi1=0.0, fx2=0.0, fy2=0.0, fpsi2=0.0, g=0.0)
#: Small parameter eps = mo1/M2 of the fig8 machine (3/90): the first-order theory
#: neglects terms of relative order eps, so theory-vs-full-model tolerances are eps
#: (relative for torques, rad for phases).
EPS = 3.0 / 90.0


def _circ(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    """Circular distance between angles [rad], in [0, pi]."""
    d = wrap_angle(np.asarray(a) - np.asarray(b))
    return np.minimum(d, 2 * np.pi - d)


def _harmonic(theta: np.ndarray, values: np.ndarray) -> tuple[float, complex]:
    """(mean, C) of a degree-1 trigonometric polynomial sampled on a uniform grid."""
    return float(np.mean(values)), complex(2 * np.mean(values * np.exp(-1j * theta)))


# ----------------------------------------------------------------------------- n = 1


def test_n1_free_body_hand_formula() -> None:
    # Hand derivation (vibrational_torques docstring): two identical co-rotating exciters
    # on a free rigid body (mass M2, inertia J2, shafts at l(cos b, -sin b), b2 = pi - b1)
    # give dT = T1 - T2 = (F^2/M2) Im[W e^{i theta}], F = mo r w, W = 2 - rl^2 e^{-2i b1};
    # stable theta = pi - arg W.  Classical cases (Blekhman 1988; Wen et al. 2012):
    # translation only (rl = 0) -> anti-phase; shafts on a line through the centroid
    # (b1 = 0) -> anti-phase for rl^2 < 2, in-phase for rl^2 > 2.  Round-off only: 1e-12.
    rl = np.array([0.0, 0.5, 1.0, 1.3, 1.5, 2.0, 3.0])
    b1 = np.array([0.0, np.pi / 6, np.pi / 4, np.pi / 3])
    p = preset("n1", **FREE).grid(rl=rl, beta1=b1)
    res = vibrational_torques(p, np.linspace(0, 2 * np.pi, 7)[:, None, None])
    F2 = (p.mo1 * p.r * p.wm) ** 2
    W = 2.0 - p.rl**2 * np.exp(-2j * p.beta1)
    np.testing.assert_allclose(res.coupling, -1j * F2 * W / p.M2, rtol=1e-12,
                               atol=1e-12 * F2 / p.M2)
    assert np.all(_circ(res.theta_stable, np.pi - np.angle(W)) < 1e-12)
    assert np.all(_circ(res.theta_unstable, -np.angle(W)) < 1e-12)
    # free and undamped: no vibration load, T2 = -T1 at every theta
    np.testing.assert_allclose(res.T1, -res.T2, atol=1e-12 * F2 / p.M2)
    np.testing.assert_allclose(res.T1_mean, 0.0, atol=1e-12 * F2 / p.M2)
    # the classical statements themselves
    line = res.theta_stable[:, 0]  # beta1 = 0
    assert np.all(_circ(line[rl**2 < 2], np.pi) < 1e-12)
    assert np.all(_circ(line[rl**2 > 2], 0.0) < 1e-12)
    assert np.all(_circ(res.theta_stable[0, :], np.pi) < 1e-12)  # rl = 0, any beta1


def test_n1_integral_criterion() -> None:
    # Blekhman's integral criterion: for a conservative carrier the vibrational torques
    # derive from Lambda(alpha1, alpha2), the period mean of the carrier's Lagrangian
    # T - Pi in its forced steady state, and the stable synchronous states are the minima
    # of Lambda.  Lambda is computed here from both bodies of all three chains, without
    # the shaft-acceleration projection used by vibrational_torques: T_i = -dLambda/d
    # alpha_i, theta = alpha1 - alpha2 (central difference, h = 1e-5: error ~1e-10).
    p = preset("n1", fx1=0.0, fy1=0.0, fpsi1=0.0, fx2=0.0, fy2=0.0, fpsi2=0.0, g=0.0)
    w = p.wm
    a = p.mo1 * p.r
    z = [p.l * np.exp(-1j * p.beta1), p.l * np.exp(-1j * p.beta2)]  # paper mount

    def lagrangian(theta: np.ndarray) -> np.ndarray:
        out = np.zeros_like(theta)
        for d, forces in (("x", [-1j * a * w**2] * 2), ("y", [a * w**2] * 2),
                          ("psi", [a * w**2 * z[0], a * w**2 * z[1]])):
            h, ch = frf(p, d, w), chain(p, d)
            F = forces[0] + forces[1] * np.exp(-1j * theta)  # phi2 = tau - theta
            q = np.stack([h.H1 * F, h.H2 * F])
            M = np.diag([ch.m1, ch.m2])
            K = np.array([[ch.k1, -ch.k1], [-ch.k1, ch.k1 + ch.k2]])
            A = w**2 * M - K
            out += 0.25 * np.real(np.einsum("it,ij,jt->t", q.conj(), A, q))
        return out

    th = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    hh = 1e-5
    dL = (lagrangian(th + hh) - lagrangian(th - hh)) / (2 * hh)
    res = vibrational_torques(p, th)
    scale = float(np.max(np.abs(res.T1)))
    np.testing.assert_allclose(res.T1, -dL, atol=1e-8 * scale)
    np.testing.assert_allclose(res.T2, dL, atol=1e-8 * scale)
    fine = np.linspace(0, 2 * np.pi, 200001)
    assert _circ(fine[np.argmin(lagrangian(fine))], res.theta_stable) < 1e-4  # grid step 3e-5
    assert _circ(fine[np.argmax(lagrangian(fine))], res.theta_unstable) < 1e-4


@pytest.mark.parametrize(("changes", "mount"), [({}, "paper"), ({"rl": 0.0}, "paper"),
                                               ({"rl": 1.5, "beta1": 0.0}, "paper"),
                                               ({}, "eq1")])
def test_n1_theory_matches_full_model_at_constant_speed(changes: dict, mount: str) -> None:
    # Full nonlinear model (exact rotation, gravity, EB inertia modulation), both rotors
    # at exactly wm (ideal drives), periodic orbits by shooting (averaging.mechanical_
    # coupling); the drives supply f w - T_i, so T1 - T2 = -(drive1 - drive2).  Tolerance
    # eps (first-order theory); measured: |C| within 5e-4 relative, phase within 1e-4 rad
    # (n1: |C| 13.3277 full model vs 13.3337 theory, arg C to 4e-5 rad; eq1 mount 13.4422
    # vs 13.4483).
    p = preset("n1", **changes)
    th = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    mc = mechanical_coupling(p, th, mount=mount)
    assert mc.converged.all()
    mean, C = _harmonic(th, -(mc.torque[:, 0] - mc.torque[:, 1]))
    vt = vibrational_torques(p, th, mount=mount)
    assert abs(C) == pytest.approx(float(vt.coupling_amplitude), rel=EPS)
    assert _circ(np.angle(C), np.angle(vt.coupling)) < EPS
    assert abs(mean) < EPS * abs(C)  # identical exciters: no phase-independent difference
    # the phase-independent load on rotor 1 (vibration load + gravity term)
    assert float(np.mean(mc.torque[:, 0])) - p.f1 * p.wm == pytest.approx(
        -float(vt.T1_mean), rel=EPS)
    # the theta-dependent torque itself at the sampled thetas
    np.testing.assert_allclose(-(mc.torque[:, 0] - mc.torque[:, 1]), vt.dT,
                               atol=EPS * float(vt.coupling_amplitude))


@pytest.mark.parametrize(("kind", "breakdown", "starts"),
                         [("kloss", 4.0, (-1.0, 1.0, 2.0)), ("dq", 6.0, (-1.0, 1.0))])
def test_n1_motors_lock_at_theory_phase(kind: str, breakdown: float,
                                        starts: tuple[float, ...]) -> None:
    # Two identical Table-2-class motors (15.8323 Hz, 470 r/min, rated torque sized to the
    # load; Kloss with breakdown ratio 4 or d-q with 6: with less margin the small EB
    # rotors stall at the start, see the n1 preset comment) free to lock, started on the
    # linear steady state at theta0 = theory + starts (rad).  The locked theta (lock
    # window 10-20 s: with the motors' own rotors the start settles in about 10 s)
    # is compared with the theory evaluated at the simulated mean speed
    # (the motors settle near 48.9-49.0 rad/s, not wm): tolerance eps rad (first-order
    # theory; the speed ripple, about +-1.4 rad/s, is a further O(eps) effect).
    # Measured (catalogue motor rotors): Kloss 5.1709 rad from every start, d-q 5.1721 vs
    # theory 5.163-5.168 at the simulated speeds (|diff| <= 0.01).
    p = preset("n1")
    m = default_motors(p, kind, speed_ratio=1, breakdown_ratio=breakdown)
    assert m[0] == m[1]
    th0 = float(vibrational_torques(p).theta_stable)
    speeds = operating_speeds(p, m)
    locked = []
    for d0 in starts:
        y0 = linear_steady_state(p, speeds, phases=(0.0, -(th0 + d0)))
        res = simulate(p, motors=m, t_end=20.0, initial_state=y0)
        assert res.status == "ok", res.message
        lk = res.lock(10.0, 20.0)
        assert lk.locked, lk
        w = res.mean_speeds(10.0, 20.0)
        # frequency-locked 1:1 (|drift| < LOCK_DRIFT_TOL is the exact statement; the window
        # means of the d-q pair, whose speeds swing by about 100 rad/s peak to peak with the
        # catalogue rotors, differ by up to 1e-4 of the speed)
        assert w[0] == pytest.approx(w[1], rel=2e-4)
        theory = float(vibrational_torques(p.replace(wm=float(w[0]))).theta_stable)
        assert _circ(lk.theta, theory) < EPS
        locked.append(lk.theta)
    assert np.ptp(locked) < EPS  # the same state from every start


# ----------------------------------------------------------------------------- n >= 2


@pytest.mark.parametrize("n", [2, 3, 4])
def test_first_order_coupling_vanishes_for_n_ge_2(n: int) -> None:
    # Different frequencies: the first-order theta-dependent torque is zero identically
    # (to round-off: 1e-12 of the phase-independent torques), over a grid of machines and
    # thetas; no first-order synchronous state (NaN).  The same grid at n = 1 is coupled.
    p = preset("fig8", n=n).grid(rl=[0.0, 1.0, 2.0, 3.0], beta1=[np.pi / 6, np.pi / 3],
                                 kpsi1=[2e4, 5e4, 9e4])
    th = np.linspace(0, 2 * np.pi, 9)[:, None, None, None]
    res = vibrational_torques(p, th)
    scale = np.maximum(np.abs(res.T1_mean), np.abs(res.T2_mean))
    assert np.all(scale > 0)
    assert np.all(res.coupling_amplitude <= 1e-12 * scale)
    for T, mean in ((res.T1, res.T1_mean), (res.T2, res.T2_mean)):
        assert np.all(np.abs(T - mean) <= 1e-12 * scale)
    for f in ("theta_stable", "theta_unstable", "theta_locked"):
        assert np.all(np.isnan(getattr(res, f)))
    one = vibrational_torques(p.replace(n=1))
    assert np.all(one.coupling_amplitude > 1e-3 * np.abs(one.T1_mean))


def test_full_model_coupling_is_order_eps_n() -> None:
    # In the full model at constant speeds (averaging.mechanical_coupling) the coupling
    # torque amplitude scales as mo^(n+1) (a21 fixed, M2, J2 fixed), i.e. eps^n relative
    # to the rotor torque scale mo r^2 w^2: first order for n = 1 and order n in general,
    # the first-order cancellation shown above.  Halving mo1 divides it by 2^(n+1);
    # measured log2 ratios 2.00, 3.00, 4.00, 5.00; tolerance 0.1 (higher-order terms
    # at mo1 = 1.5 kg, eps = 0.017).
    th = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    for name, n in (("n1", 1), ("n2", 2), ("fig8", 3), ("n4", 4)):
        amp = [float(mechanical_coupling(preset(name, mo1=mo), th).amplitude[0])
               for mo in (1.5, 0.75)]
        assert np.log2(amp[0] / amp[1]) == pytest.approx(n + 1, abs=0.1), (name, amp)


def test_sync_coefficients_still_n3_only() -> None:
    # Eq. 20-27 are the paper's n = 3 closed form; other n get a clear error that points
    # to the order eps^n coupling and the numerical tools.
    for n in (1, 2, 4):
        with pytest.raises(ParameterError, match=f"n = {n}") as info:
            sync_coefficients(preset("fig8", n=n))
        msg = str(info.value)
        assert "eps^n" in msg and "averaging" in msg and "speed fluctuations" in msg
    # n = 3 unchanged: Table 3 theory value (paper convention) 0.8946 rad
    assert sync_coefficients(preset("fig8"), convention="paper").theta_stable == (
        pytest.approx(0.8946, abs=1e-3))


# ----------------------------------------------------------------------------- shared


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_phase_independent_part_is_the_vibration_load(n: int) -> None:
    # Without gravity the mean torque on each rotor is minus the power the dampers
    # dissipate per unit speed, the closed-form vibration load of simulation.load_torques
    # (computed there from the dampers' power, here from the shaft accelerations):
    # round-off agreement, 1e-10.
    p = preset("fig8", n=n, g=0.0)
    res = vibrational_torques(p, np.array([0.3, 2.0]))
    load = load_torques(p) - np.array([p.f1 * p.wm, p.f2 * n * p.wm])
    assert -float(res.T1_mean) == pytest.approx(load[0], rel=1e-10)
    assert -float(res.T2_mean) == pytest.approx(load[1], rel=1e-10)


def test_vectorized_and_conventions() -> None:
    # One vectorized call equals scalar calls; theta broadcasts against params.shape.
    p = preset("n1").grid(kpsi1=[3e4, 5e4, 8e4], rl=[1.0, 2.0])
    th = np.array([0.1, 1.0, 4.0])[:, None, None]
    res = vibrational_torques(p, th)
    assert res.T1.shape == (3, 3, 2) and res.theta_stable.shape == (3, 2)
    q = preset("n1", kpsi1=8e4, rl=1.0)
    one = vibrational_torques(q, 1.0)
    assert float(one.T1) == pytest.approx(res.T1[1, 2, 0], rel=1e-13)
    assert float(one.theta_stable) == pytest.approx(res.theta_stable[2, 0], abs=1e-13)
    # paper convention (eta_M in psi, undamped mu_psi21) equals the exact chain when
    # J1/J2 = M1/M2 and the psi chain is undamped (1e-12: round-off)
    r = preset("n1", J1=40.0, fpsi1=0.0, fpsi2=0.0)
    a, b = (vibrational_torques(r, th[:, 0, 0], convention=c) for c in ("paper", "consistent"))
    np.testing.assert_allclose(a.T1, b.T1, rtol=1e-12)
    with pytest.raises(ParameterError, match="mount"):
        vibrational_torques(r, mount="upside-down")
    # no EB2 (a21 = 0): nothing to synchronize -> no state, no division by Jo2 = 0
    none = vibrational_torques(preset("n1", a21=0.0), th[:, 0, 0])
    assert np.isnan(none.theta_stable) and np.isnan(none.theta_locked)
    np.testing.assert_array_equal(none.T2, 0.0)
    assert np.all(np.isfinite(none.dT)) and float(none.kappa) == 0.0


def test_presets_validate() -> None:
    # n1, n2, n4: the fig8 machine with n = 1, 2, 4 (n4 with a21 = 0.25, see PRESETS);
    # each is a possible body (check_mechanics) and keeps fig8's other fields.
    fig8 = preset("fig8")
    for name, n in (("n1", 1), ("n2", 2), ("n4", 4)):
        assert name in preset_names()
        p = preset(name)
        assert p.n == n
        check_mechanics(p)
        extra = {"a21": 0.25} if n == 4 else {}
        assert p == fig8.replace(n=n, **extra)


def test_speed_ratio_motors() -> None:
    # Motor 2 of speed class n x 470 r/min: Table 2's motor 1 at n x 15.8323 Hz.
    m1, m2 = vm.table2_motors(kind="kloss", speed_ratio=3)
    assert m2.f_supply == pytest.approx(3 * 15.8323, rel=1e-15)
    assert m2.rated_speed_rpm == 1410.0 and m2.pole_pairs == 2
    assert m2.rated_slip == pytest.approx(m1.rated_slip, rel=1e-12)
    assert vm.table2_motors(speed_ratio=1)[0] == vm.table2_motors(speed_ratio=1)[1]
    # table2_motors' default: Table 2 as printed, whatever n is (motor 2 at 47.5006 Hz)
    assert vm.table2_motors()[1].f_supply == 47.5006
    # n = 3 keeps Table 2's motor 2 as printed; any other n gets motor 1's design at n
    # times its supply frequency unless speed_ratio says otherwise
    assert default_motors(preset("fig8"))[1].f_supply == 47.5006
    assert default_motors(preset("n2"))[1].f_supply == pytest.approx(2 * 15.8323, rel=1e-15)
    assert default_motors(preset("n2"), speed_ratio=3)[1].f_supply == pytest.approx(
        3 * 15.8323, rel=1e-15)
    ideal = default_motors(preset("n4"), "ideal", speed_ratio=4)
    assert ideal[1].speed == pytest.approx(4 * ideal[0].speed, rel=1e-15)
    for bad in (0, 2.5, True):
        with pytest.raises(ParameterError, match="speed_ratio"):
            vm.table2_motors(speed_ratio=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["n1", "n2", "n4"])
def test_simulator_runs_n_presets(name: str) -> None:
    # Short runs (2 s) with motor 2 in the n x 470 r/min class; the reported theta is
    # n phi1 - phi2 (exactly: the same arithmetic), the speeds are near (wm, n wm)
    # (within 2 %: the motors run at their loaded speeds).
    p = preset(name)
    m = default_motors(p, "kloss", speed_ratio=p.n, breakdown_ratio=4.0)
    res = simulate(p, motors=m, t_end=2.0)
    assert res.status == "ok", res.message
    d = res.data
    np.testing.assert_allclose(d["theta"], p.n * d["phi1"] - d["phi2"], rtol=0, atol=1e-9)
    w = res.mean_speeds(1.0, 2.0)
    assert w[0] == pytest.approx(p.wm, rel=0.02)
    assert w[1] == pytest.approx(p.n * p.wm, rel=0.02)
