"""Tests of vibrosync.theory.modal: natural frequencies and modes (Hou et al. 2025, Section 4.1)."""

from __future__ import annotations

import numpy as np
import pytest

from vibrosync.theory.modal import chain, modes, natural_frequencies
from vibrosync.theory.params import ParameterError, preset


def test_natural_frequencies_y_paper_values() -> None:
    # Section 6.1: "Calculated by Equation (14), the first-order natural frequency ... is
    # 17.7030 rad/s, and the second-order natural frequency is 185.7894 rad/s" (M2 = 90 kg,
    # ky1 = 1.235e6, ky2 = 47300).  The paper prints 4 decimals: tolerance half a unit of
    # the last printed digit.
    wn = natural_frequencies(preset("table1"), "y")
    assert wn.shape == (2,)
    assert wn[0] == pytest.approx(17.7030, abs=5e-5)
    assert wn[1] == pytest.approx(185.7894, abs=5e-5)


def test_closed_form_matches_eigensolver_over_a_grid() -> None:
    # Independent check: Eq. 14 closed form vs the generalized eigenproblem K v = w^2 M v.
    # Compared as w^2: the eigensolver's rounding is about 1e-15 of the largest eigenvalue
    # (which sqrt would magnify near a rigid-body mode, ky2 = 0); 1e-12 of w_n2^2 leaves a
    # margin of 1000 ulps.
    p = preset("table1").grid(
        ky1=np.linspace(0.0, 3e6, 31), ky2=np.linspace(0.0, 1e5, 11), M2=[60.0, 90.0, 120.0]
    )
    closed = natural_frequencies(p, "y")
    eig = modes(p, "y").omega
    assert closed.shape == eig.shape == (31, 11, 3, 2)
    scale = closed[..., 1:2] ** 2
    assert np.all(np.abs(closed**2 - eig**2) <= 1e-12 * scale)


@pytest.mark.parametrize("direction", ["x", "y", "psi"])
def test_mode_shapes_satisfy_eigen_equation(direction: str) -> None:
    p = preset("fig8")
    m = modes(p, direction)
    ch = chain(p, direction)
    K = np.array([[ch.k1, -ch.k1], [-ch.k1, ch.k1 + ch.k2]], dtype=float)
    M = np.diag([float(ch.m1), float(ch.m2)])
    for j in range(2):
        v = m.shapes[:, j]
        assert v[0] == pytest.approx(1.0)  # normalised to the VB component
        residual = K @ v - m.omega[j] ** 2 * (M @ v)
        # residual relative to |K v|: rounding only
        assert np.linalg.norm(residual) <= 1e-10 * np.linalg.norm(K @ v)


def test_mode_shapes_in_phase_and_anti_phase() -> None:
    # Textbook property of a 2-DOF chain: the first mode moves both bodies in phase, the
    # second in anti-phase.
    m = modes(preset("table1"), "y")
    assert m.shapes[1, 0] > 0
    assert m.shapes[1, 1] < 0


def test_rigid_body_mode_when_lower_spring_missing() -> None:
    # ky2 = 0: the chain floats; one mode at 0 rad/s with both bodies moving together,
    # the other at sqrt(k1 (1/m1 + 1/m2)) (two masses on one spring).
    p = preset("table1", ky2=0.0)
    wn = natural_frequencies(p, "y")
    m = modes(p, "y")
    expected = np.sqrt(p.ky1 * (1 / p.M1 + 1 / p.M2))
    assert wn[0] == 0.0
    assert wn[1] == pytest.approx(expected, rel=1e-12)
    assert m.omega[0] == pytest.approx(0.0, abs=1e-6)
    assert m.omega[1] == pytest.approx(expected, rel=1e-10)
    np.testing.assert_allclose(m.shapes[:, 0], [1.0, 1.0], atol=1e-10)


def test_decoupled_bodies_and_repeated_zero_frequencies() -> None:
    # ky1 = 0: the VB is free (0 rad/s, VB-only shape), the IB oscillates on ky2 alone.
    p = preset("table1", ky1=0.0)
    m = modes(p, "y")
    np.testing.assert_allclose(m.omega, [0.0, np.sqrt(p.ky2 / p.M2)], rtol=1e-12)
    np.testing.assert_allclose(m.shapes[:, 0], [1.0, 0.0], atol=1e-12)
    # VB component is zero in the IB mode, so that mode is normalised to the IB component.
    np.testing.assert_allclose(m.shapes[:, 1], [0.0, 1.0], atol=1e-12)
    # ky1 = ky2 = 0: two equal (zero) frequencies; must not fail or produce NaN.
    q = preset("table1", ky1=0.0, ky2=0.0, fy1=0.0, fy2=0.0)
    for damped in (False, True):
        mq = modes(q, "y", damped=damped)
        np.testing.assert_array_equal(mq.omega, [0.0, 0.0])
        assert np.all(np.isfinite(mq.shapes))


def test_damped_modes_light_damping_limit() -> None:
    # Light damping (20 N*s/m, Section 3): damped frequencies within zeta^2/2 of the
    # undamped ones and the damping ratios match the modal estimate phi^T C phi /
    # (2 w phi^T M phi) to O(zeta^2), with zeta ~ 4e-3 here.
    p = preset("table1")
    und = modes(p, "y")
    dmp = modes(p, "y", damped=True)
    np.testing.assert_allclose(dmp.omega, und.omega, rtol=1e-4)
    ch = chain(p, "y")
    C = np.array([[ch.c1, -ch.c1], [-ch.c1, ch.c1 + ch.c2]], dtype=float)
    M = np.diag([float(ch.m1), float(ch.m2)])
    for j in range(2):
        v = und.shapes[:, j]
        zeta = (v @ C @ v) / (2 * und.omega[j] * (v @ M @ v))
        assert dmp.damping_ratio[j] == pytest.approx(zeta, rel=1e-2)
    # complex shapes close to the real ones
    np.testing.assert_allclose(dmp.shapes.real, und.shapes, atol=1e-2)
    assert np.all(dmp.eigenvalues.real < 0)


def test_damped_eigenvalues_solve_quadratic_problem() -> None:
    # (lambda^2 M + lambda C + K) v = 0 for each reported eigenvalue and shape, also for
    # heavy damping where a mode is overdamped.
    for fy in (20.0, 3e3, 1e5):
        p = preset("table1", fy1=fy, fy2=fy)
        m = modes(p, "y", damped=True)
        ch = chain(p, "y")
        K = np.array([[ch.k1, -ch.k1], [-ch.k1, ch.k1 + ch.k2]], dtype=float)
        C = np.array([[ch.c1, -ch.c1], [-ch.c1, ch.c1 + ch.c2]], dtype=float)
        M = np.diag([float(ch.m1), float(ch.m2)])
        for j in range(2):
            lam = m.eigenvalues[j]
            v = m.shapes[:, j]
            r = (lam**2 * M + lam * C + K) @ v
            assert np.linalg.norm(r) <= 1e-8 * np.linalg.norm(K) * np.linalg.norm(v)
        assert np.all(m.damping_ratio > 0)


def test_x_and_y_identical_when_springs_are() -> None:
    p = preset("table1")  # kx = ky, fx = fy in Table 1
    np.testing.assert_array_equal(natural_frequencies(p, "x"), natural_frequencies(p, "y"))


def test_broadcast_shapes_and_unknown_direction() -> None:
    p = preset("table1").grid(ky1=np.linspace(1e5, 3e6, 4), wm=[30.0, 40.0, 50.0])
    assert natural_frequencies(p, "y").shape == (4, 1, 2)
    assert modes(p, "y", damped=True).shapes.shape == (4, 1, 2, 2)
    with pytest.raises(ParameterError, match="direction"):
        natural_frequencies(p, "z")  # type: ignore[arg-type]
