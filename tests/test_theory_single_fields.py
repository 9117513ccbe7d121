"""One field of a closed-form result without the others: ``stability_coefficient`` (H1,
Eq. 26) and ``absorption_coefficient`` (zeta, Eq. 15), the maps of Fig. 6 and Fig. 2 (six
1000 x 1000 planes each), which need nothing else."""

from __future__ import annotations

import math

import numpy as np
import pytest
from eq22_reference import eq22_coefficients

from vibrosync.theory.params import preset
from vibrosync.theory.response import absorption_coefficient, amplitudes, poles
from vibrosync.theory.synchronization import stability_coefficient, sync_coefficients


def _h1_reference(p, eta_psi: float) -> float:
    # Eq. 26 from the second implementation of Eq. 10 and Eq. 22 (tests/eq22_reference.py)
    mp, A, B = eq22_coefficients(p, eta_psi)
    return p.eta1**2 * mp * p.rl**2 * math.hypot(A, B)


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_stability_coefficient_is_h1_of_sync_coefficients(convention: str) -> None:
    # a plane over kpsi1 that crosses the psi resonance (H1 changes sign there) and rl = 0
    k1 = np.linspace(0.0, 1.1e5, 57)
    k2 = np.linspace(0.0, 1e5, 31)
    q = preset("fig8").grid(kpsi2=k2, kpsi1=k1)
    h = stability_coefficient(q, convention=convention)
    ref = sync_coefficients(q, convention=convention).H1
    assert h.shape == ref.shape == (31, 57)
    assert np.array_equal(h, ref, equal_nan=True)
    assert (h > 0).any() and (h < 0).any()
    # an array of its own: writing into it changes neither the parameters nor a new call
    h[...] = 0.0
    assert np.array_equal(stability_coefficient(q, convention=convention), ref,
                          equal_nan=True)
    h0 = stability_coefficient(preset("fig8").replace(rl=0.0))
    assert h0 == 0.0


@pytest.mark.parametrize("name", ["fig8", "fig9"])
def test_stability_coefficient_of_the_simulated_points(name: str) -> None:
    # Section 7: H1 > 0 at the Fig. 8 parameters, H1 < 0 at the Fig. 9 parameters;
    # against Eq. 26 written out (paper convention: M1/M2 in the psi factors)
    p = preset(name)
    h = stability_coefficient(p, convention="paper")
    assert isinstance(h, np.ndarray) and h.shape == ()
    assert float(h) == pytest.approx(_h1_reference(p, p.M1 / p.M2), rel=1e-12)
    assert (float(h) > 0) == (name == "fig8")
    assert float(stability_coefficient(p)) == pytest.approx(_h1_reference(p, p.J1 / p.J2),
                                                            rel=1e-12)


def test_absorption_coefficient_is_zeta_of_amplitudes() -> None:
    # a plane over (ky1, wm) that holds exact poles of the y chain: zeta is its finite
    # limit there (amplitudes' rule), the same array
    base = preset("table1")
    pl = np.asarray(poles(base, "y"), dtype=float)
    wm = np.sort(np.concatenate([np.linspace(2.0, 250.0, 40), pl]))
    ky1 = np.linspace(0.0, 3e6, 23)
    q = base.grid(ky1=ky1, wm=wm)
    z = absorption_coefficient(q, convention="paper")
    ref = amplitudes(q, convention="paper").zeta
    assert z.shape == ref.shape == q.shape
    assert np.array_equal(z, ref, equal_nan=True)
    # at the operating point: Y1/Y2 of the peaks (the Abstract's 'more than three times')
    a = amplitudes(base)
    assert float(absorption_coefficient(base)) == pytest.approx(float(a.Y1 / a.Y2),
                                                                 rel=1e-14)
    assert float(absorption_coefficient(base)) > 3.0


def test_result_fields_are_arrays_of_their_own() -> None:
    # the results hand out their computed arrays without a second copy; the fields taken
    # from the parameter set (the coupling ratio, the frequency) are still copies
    wm = np.linspace(10.0, 100.0, 7)
    p = preset("table1").replace(wm=wm)
    z = absorption_coefficient(p)
    a = amplitudes(p)
    a.omega[...] = 0.0
    z[...] = 0.0
    assert np.array_equal(p.wm, wm)
    assert np.array_equal(absorption_coefficient(p), amplitudes(p).zeta)
    s = sync_coefficients(p)
    fields = [s.A, s.B, s.chi, s.H1, s.theta_stable, s.theta_unstable, s.capture_torque,
              s.mu_x21, s.mu_psi21, s.theta_zeros]
    for i, f in enumerate(fields):
        for g in fields[i + 1:]:
            assert not np.shares_memory(f, g)
