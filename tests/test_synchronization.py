"""Tests of vibrosync.theory.synchronization: Eq. 20-27 of Hou et al., Machines 2025, 13, 534."""

from __future__ import annotations

import numpy as np
import pytest

from vibrosync.errors import SingularWarning
from vibrosync.theory.conventions import Convention
from vibrosync.theory.params import ParameterError, preset
from vibrosync.theory.response import amplification
from vibrosync.theory.synchronization import sync_coefficients, synchronous_phase, wrap_angle


def test_table3_theory_values_paper_convention() -> None:
    # Table 3, "Theory Analysis": 0.8946 rad (H1 > 0, Fig. 8 parameters) and 3.334 rad
    # (H1 < 0, Fig. 9 parameters), paper convention (eta_M in psi, chi = arctan(B/A)).
    # The paper prints 4 significant digits and its own evaluation may round inputs such
    # as wm = 49.23; 1e-3 rad covers that (we get 0.89449 and 3.33453).
    r8 = sync_coefficients(preset("fig8"), convention="paper")
    r9 = sync_coefficients(preset("fig9"), convention="paper")
    assert r8.theta_stable == pytest.approx(0.8946, abs=1e-3)
    assert r9.theta_stable == pytest.approx(3.334, abs=1e-3)
    # Section 7: the Fig. 8 set has H1 > 0, the Fig. 9 set H1 < 0
    assert r8.H1 > 0 > r9.H1


def test_consistent_convention_values() -> None:
    # Regression values of the consistent convention (J1/J2, atan2): fig8 1.00828, fig9
    # 0.43137 rad (quoted to 1e-5 rad), recomputed here by a separate minimal
    # implementation of Eq. 10 (mu_21 = (n1^2 - 1)/D) and Eq. 22 written from MODEL.md
    # (tests/eq22_reference.py), and Eq. 27 here.
    import math

    from eq22_reference import eq22_coefficients

    def reference(p, eta_psi):
        mp, A, B = eq22_coefficients(p, eta_psi)
        chi, h1 = math.atan2(B, A), mp * p.rl**2 * math.hypot(A, B)
        for th in (-chi % (2 * math.pi), (math.pi - chi) % (2 * math.pi)):
            if h1 * math.cos(th + chi) > 0:
                return th
        raise AssertionError("no stable zero")

    for name, value in (("fig8", 1.00828), ("fig9", 0.43137)):
        p = preset(name)
        got = sync_coefficients(p).theta_stable
        assert got == pytest.approx(value, abs=1e-5)
        assert got == pytest.approx(reference(p, p.J1 / p.J2), abs=1e-12)


def test_coefficients_eq22_and_eq26() -> None:
    # Eq. 22 and Eq. 26 written out independently, A22 l^2 computed from its parts.
    p = preset("fig8")
    r = sync_coefficients(p, convention="paper")
    mpsi = amplification(p, "psi", convention="paper").mu21
    mx = amplification(p, "x", convention="paper").mu21
    al2 = p.A22 * p.l**2
    A = mpsi * al2 / 4 * np.cos(3 * p.beta1 - p.beta2) + mx / 2 * np.cos(2 * p.beta1)
    B = -(mpsi * al2 / 4 * np.sin(3 * p.beta1 - p.beta2) + mx / 2 * np.sin(2 * p.beta1))
    assert r.A == pytest.approx(A, rel=1e-12) and r.B == pytest.approx(B, rel=1e-12)
    assert r.H1 == pytest.approx(p.eta1**2 * mpsi * al2 * np.hypot(A, B), rel=1e-12)
    assert r.chi == pytest.approx(np.arctan(B / A), rel=1e-12)


@pytest.mark.parametrize("name", ["fig8", "fig9", "table1"])
@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_two_zeros_differ_by_pi_and_are_zeros(name: str, convention: str) -> None:
    # Abstract: "the two solutions of the SPD are different by pi, one of which is stable
    # and the other is unstable".
    r = sync_coefficients(preset(name), convention=convention)
    z = r.theta_zeros
    assert z[1] - z[0] == pytest.approx(np.pi, abs=1e-12)
    resid = r.A * np.sin(z) + r.B * np.cos(z)
    np.testing.assert_allclose(resid, 0.0, atol=1e-12 * np.hypot(r.A, r.B))
    assert {float(r.theta_stable), float(r.theta_unstable)} == set(map(float, z))


@pytest.mark.parametrize("name", ["fig8", "fig9", "table1"])
def test_consistent_stable_zero_restores(name: str) -> None:
    # Independent of chi: the coupling of Eq. 20, G(theta) = mu_psi21 rl^2 [mu_psi21 rl^2/4
    # sin(theta - (3b1 - b2)) + mu_x21/2 sin(theta - 2b1)], perturbed as in Eq. 23-24
    # (delta2 with theta = 3D1 - D2) is stable where eps^2 dG/dtheta > 0.  Central
    # difference with h = 1e-6: error ~1e-12, far below |dG/dtheta| ~ 1e-1.
    p = preset(name)
    r = sync_coefficients(p, convention="consistent")
    mpsi = amplification(p, "psi", convention="consistent").mu21
    mx = amplification(p, "x").mu21
    rl2 = p.rl**2

    def G(t: float) -> float:
        return mpsi * rl2 * (mpsi * rl2 / 4 * np.sin(t - (3 * p.beta1 - p.beta2))
                             + mx / 2 * np.sin(t - 2 * p.beta1))

    h = 1e-6
    for t, stable in ((r.theta_stable, True), (r.theta_unstable, False)):
        assert abs(G(t)) < 1e-9 * abs(mpsi * rl2) * np.hypot(r.A, r.B) + 1e-15
        dG = (G(t + h) - G(t - h)) / (2 * h)
        assert (dG > 0) == stable


def test_paper_rule_picks_unstable_zero_when_A_negative() -> None:
    # docs/MODEL.md: chi = arctan(B/A) is right only for A > 0.  Fig. 9 set, paper psi
    # ratio: A < 0, so the arctan rule returns the other zero (differs by pi).
    p = preset("fig9")
    arctan = sync_coefficients(p, convention=Convention("a", psi_ratio="M", chi_rule="arctan"))
    atan2 = sync_coefficients(p, convention=Convention("b", psi_ratio="M", chi_rule="atan2"))
    assert arctan.A < 0
    assert abs(wrap_angle(arctan.theta_stable - atan2.theta_stable) - np.pi) < 1e-12
    np.testing.assert_array_equal(arctan.theta_zeros, atan2.theta_zeros)


def test_conventions_agree_where_they_should() -> None:
    # With J1/J2 = M1/M2 (J1 = 40 kg m^2: 40/60 = 60/90; kpsi1 scaled by 40/30 to keep
    # n_psi1, so this is the paper's fig8 psi chain) and A > 0 both conventions give the
    # same A, B, H1 and the same stable zero (to rounding).
    p = preset("fig8", J1=40.0, kpsi1=5e4 * 40.0 / 30.0)
    rp = sync_coefficients(p, convention="paper")
    rc = sync_coefficients(p, convention="consistent")
    assert rp.A > 0
    for f in ("A", "B", "H1", "chi", "theta_stable", "theta_unstable", "capture_torque"):
        assert getattr(rp, f) == pytest.approx(getattr(rc, f), rel=1e-12, abs=1e-15)
    assert rp.theta_stable == pytest.approx(
        sync_coefficients(preset("fig8"), convention="paper").theta_stable, abs=1e-12
    )
    # the same chain with A < 0 (J1 = 40 without rescaling kpsi1): the rules now differ by pi
    q = preset("fig8", J1=40.0)
    rq = [sync_coefficients(q, convention=c) for c in ("paper", "consistent")]
    assert rq[0].A < 0
    assert abs(wrap_angle(rq[0].theta_stable - rq[1].theta_stable) - np.pi) < 1e-12


def test_h1_negative_beyond_kpsi1_threshold_fig6() -> None:
    # Section 6.3, Fig. 6b (M2 = 90, wm = 49.23, paper convention): "when kpsi1 > 7.2 [x1e4]
    # the value of H1 is consistently negative" for kpsi2 in [0, 1e5].  The exact boundary
    # is kpsi1 = J1 wm^2 = 72 708 N*m/rad (mu_psi21 changes sign with n_psi1^2 - 1 while
    # D < 0); the paper's 7.2 is that value read from the figure, rounded down.
    p = preset("table1", M2=90.0, wm=49.23)
    k_edge = p.J1 * p.wm**2
    g = p.grid(kpsi1=np.linspace(k_edge * (1 + 1e-9), 1.1e5, 301),
               kpsi2=np.linspace(0.0, 1e5, 201))
    assert np.all(sync_coefficients(g, convention="paper").H1 < 0)
    # the statement "kpsi1 > 7.2e4" itself, on a grid from 7.3e4 (above the exact edge):
    g2 = p.grid(kpsi1=np.linspace(7.3e4, 1.1e5, 101), kpsi2=np.linspace(0.0, 1e5, 101))
    assert np.all(sync_coefficients(g2, convention="paper").H1 < 0)
    # ... while just above 7.2e4 but below the edge H1 is still positive for every kpsi2
    g3 = p.grid(kpsi1=[7.21e4, 7.25e4], kpsi2=np.linspace(0.0, 1e5, 101))
    assert np.all(sync_coefficients(g3, convention="paper").H1 > 0)
    # "when kpsi1 is small, the sign is determined by both kpsi1 and kpsi2": both signs occur
    g4 = p.grid(kpsi1=np.linspace(0.0, 7.2e4, 145), kpsi2=np.linspace(0.0, 1e5, 201))
    h = sync_coefficients(g4, convention="paper").H1
    assert np.any(h > 0) and np.any(h < 0)


def test_blue_area_shrinks_with_m2_only_under_paper_convention() -> None:
    # Section 6.3: "with the increase of M2, the size of the blue area [H1 > 0] is reduced
    # steadily" (Fig. 6a-c).  docs/MODEL.md: this M2 dependence exists only with eta_M.
    fractions = {}
    for conv in ("paper", "consistent"):
        fr = []
        for M2 in (60.0, 90.0, 120.0):
            g = preset("table1", M2=M2).grid(kpsi1=np.linspace(0, 1.1e5, 111),
                                             kpsi2=np.linspace(0, 1e5, 101))
            fr.append(float(np.mean(sync_coefficients(g, convention=conv).H1 > 0)))
        fractions[conv] = fr
    assert fractions["paper"][0] > fractions["paper"][1] > fractions["paper"][2]
    assert fractions["consistent"][0] == fractions["consistent"][1] == fractions["consistent"][2]


def test_capture_torque_and_synchronous_phase() -> None:
    # capture_torque = Jo2 wm^2 eps |H1| (derived from Eq. 16 and Eq. 21); the phase with a
    # residual torque satisfies the torque balance dT2 = -Jo2 wm^2 eps H1 sin(theta + chi)
    # on the stable branch and does not exist beyond the capture torque.
    for name in ("fig8", "fig9"):
        p = preset(name)
        r = sync_coefficients(p)
        tc = p.Jo2 * p.wm**2 * p.eta1 * abs(r.H1)
        assert r.capture_torque == pytest.approx(tc, rel=1e-12)
        assert synchronous_phase(p, 0.0) == pytest.approx(r.theta_stable, abs=1e-12)
        dT = np.array([-0.99, -0.5, 0.3, 0.99]) * tc
        th = synchronous_phase(p, dT)
        assert np.all((th >= 0) & (th < 2 * np.pi))
        bal = dT + p.Jo2 * p.wm**2 * p.eta1 * r.H1 * np.sin(th + r.chi)
        np.testing.assert_allclose(bal, 0.0, atol=1e-12 * tc)
        assert np.all(r.H1 * np.cos(th + r.chi) > 0)
        assert np.all(np.isnan(synchronous_phase(p, np.array([-1.01, 1.01]) * tc)))
    # proportional to mo2 (Jo2 = mo2 r^2 with jo2 = 0) for a fixed H1: doubling a21 at
    # fixed mo1 leaves A, B, H1 unchanged (they contain no a21) and doubles T_c.
    p = preset("fig8", a21=0.5)
    r1, r2 = sync_coefficients(p), sync_coefficients(p.replace(a21=1.0))
    assert r2.H1 == pytest.approx(r1.H1, rel=1e-14)
    assert r2.capture_torque == pytest.approx(2 * r1.capture_torque, rel=1e-12)


def test_degenerate_inputs() -> None:
    # rl = 0: no psi coupling, H1 = 0 -> stability undecided: NaN, not an arbitrary zero,
    # and a warning that says why
    with pytest.warns(SingularWarning, match="rl = 0: the shafts sit at the IB centroid"):
        r = sync_coefficients(preset("table1", rl=0.0))
    assert r.H1 == 0.0 and np.isnan(r.theta_stable) and np.isnan(r.theta_unstable)
    assert np.all((r.theta_zeros >= 0) & (r.theta_zeros < 2 * np.pi))
    assert r.capture_torque == 0.0
    # n != 3: the averaging of Eq. 20-22 is for n = 3 only
    with pytest.raises(ParameterError, match="n = 2"):
        sync_coefficients(preset("table1", n=2))
    # wrap_angle never returns 2 pi (np.mod(-1e-17, 2 pi) == 2 pi in floating point)
    assert np.mod(-1e-17, 2 * np.pi) == 2 * np.pi
    assert wrap_angle(-1e-17) == 0.0


def test_broadcast_over_rl_and_beta() -> None:
    # Fig. 7: SPD versus rl for three beta1; one vectorized call equals scalar calls.
    p = preset("table1", kpsi1=4e4, kpsi2=5e3).grid(
        rl=np.linspace(0.1, 6.0, 60), beta1=[np.pi / 3, np.pi / 4, np.pi / 6]
    )
    r = sync_coefficients(p, convention="paper")
    assert r.theta_stable.shape == (60, 3) and r.theta_zeros.shape == (60, 3, 2)
    q = preset("table1", kpsi1=4e4, kpsi2=5e3, rl=float(p.rl[10, 0]), beta1=np.pi / 4)
    assert sync_coefficients(q, convention="paper").theta_stable == pytest.approx(
        r.theta_stable[10, 1], abs=1e-14
    )
