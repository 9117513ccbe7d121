"""Property-based tests of the closed-form theory over the Table 1 ranges (Hou et al. 2025).

Table 1: M2 60-120 kg, kx1 = ky1 0-3e6 N/m, kx2 = ky2 = 47 300 N/m, kpsi1 0-1.1e5,
kpsi2 0-1e5 N*m/rad, a21 0.4-1, beta1 pi/6-pi/3, rl 0-6.  The operating speed range is
not tabulated; wm 5-100 rad/s covers Fig. 2 and Fig. 3 around the operating point.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from vibrosync.theory.modal import modes, natural_frequencies
from vibrosync.theory.params import ParameterError, Params, preset
from vibrosync.theory.response import (
    amplification,
    amplitudes,
    frf,
    poles,
    steady_state,
    trajectory_size_ratio,
)
from vibrosync.theory.synchronization import sync_coefficients, synchronous_phase

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

table1 = st.fixed_dictionaries(
    {
        "M2": st.floats(60.0, 120.0),
        "k1": st.floats(0.0, 3e6),
        "kpsi1": st.floats(0.0, 1.1e5),
        "kpsi2": st.floats(0.0, 1e5),
        "a21": st.floats(0.4, 1.0),
        "beta1": st.floats(math.pi / 6, math.pi / 3),
        "rl": st.floats(0.0, 6.0),
        "wm": st.floats(5.0, 100.0),
    }
)


def _params(d: dict) -> Params:
    return preset(
        "table1", M2=d["M2"], kx1=d["k1"], ky1=d["k1"], kpsi1=d["kpsi1"], kpsi2=d["kpsi2"],
        a21=d["a21"], beta1=d["beta1"], rl=d["rl"], wm=d["wm"],
    )


def _away_from_poles(p: Params, rel: float = 1e-6) -> bool:
    pl = poles(p, "y")
    return bool(np.all(np.abs(p.wm - pl) > rel * p.wm))


def _around(hi: float) -> st.SearchStrategy[float]:
    """Table 1 range [0, hi] widened tenfold, plus invalid and boundary values.

    Positive values start at 1e-6 hi: subnormal masses such as 5e-324 kg pass validation
    (> 0) but overflow every formula (1/M2); they are outside the scope of these tests.
    """
    return st.one_of(
        st.floats(1e-6 * hi, 10.0 * hi),
        st.floats(-hi, 0.0),
        st.sampled_from([0.0, -0.0, hi, float("nan"), float("inf"), -float("inf")]),
    )


@SETTINGS
@given(
    M2=_around(120.0), ky1=_around(3e6), kpsi1=_around(1.1e5), wm=_around(100.0),
    rl=_around(6.0), a21=_around(1.0), n=st.one_of(st.integers(-1, 5), st.floats(-1, 5)),
    convention=st.sampled_from(["paper", "consistent"]),
)
def test_no_exception_but_parameter_error(M2, ky1, kpsi1, wm, rl, a21, n, convention) -> None:
    # Any input (Table 1 ranges widened tenfold, negative, zero, NaN, inf) either fails
    # validation with ParameterError or every closed-form function
    # runs (NaN/inf allowed) without another exception and without RuntimeWarning
    # (pytest turns RuntimeWarnings from vibrosync into errors).
    try:
        p = preset("table1", M2=M2, ky1=ky1, kpsi1=kpsi1, wm=wm, rl=rl, a21=a21, n=n)
    except ParameterError:
        return
    for d in ("x", "y", "psi"):
        natural_frequencies(p, d)
        modes(p, d)
        modes(p, d, damped=True)
        amplification(p, d, convention=convention)
        frf(p, d, p.wm)
        poles(p, d)
    amplitudes(p, convention=convention)
    amplitudes(p, convention=convention, phases=(0.3, 0.1))
    steady_state(p, convention=convention, num=16)
    trajectory_size_ratio(p, 1, convention=convention, num=90)
    try:
        sync_coefficients(p, convention=convention)
        synchronous_phase(p, 1e-3, convention=convention)
    except ParameterError:
        assert p.n != 3


@SETTINGS
@given(d=table1)
@pytest.mark.filterwarnings("ignore::vibrosync.errors.ResonanceWarning")  # 2 % is "near"
def test_amplitudes_finite_away_from_poles(d: dict) -> None:
    p = _params(d)
    assume(_away_from_poles(p))
    amp = amplitudes(p)
    for f in ("Y1", "Y2", "X1", "X2", "zeta"):
        v = getattr(amp, f)
        assert np.isfinite(v) and v >= 0, (f, v)
    assert amp.Y2 > 0


@SETTINGS
@given(d=table1, convention=st.sampled_from(["paper", "consistent"]))
@pytest.mark.filterwarnings("ignore::vibrosync.errors.SingularWarning")  # H1 = 0 sets
def test_theta_in_range(d: dict, convention: str) -> None:
    p = _params(d)
    r = sync_coefficients(p, convention=convention)
    z = r.theta_zeros
    if np.hypot(r.A, r.B) > 0 and np.isfinite(r.A) and np.isfinite(r.B):
        assert np.all((z >= 0) & (z < 2 * np.pi))
        assert np.isclose(z[1] - z[0], np.pi, rtol=0, atol=1e-9)
    if r.H1 != 0 and np.isfinite(r.H1):
        for t in (r.theta_stable, r.theta_unstable):
            assert 0 <= t < 2 * np.pi
        assert r.H1 * np.cos(r.theta_stable + r.chi) > 0
        assert r.capture_torque > 0
    else:
        assert np.isnan(r.theta_stable)


@SETTINGS
@given(d=table1)
def test_x_and_y_identical_when_springs_are(d: dict) -> None:
    # Table 1 / Section 4.2: identical x and y parameters -> identical x and y factors,
    # natural frequencies and FRF; the time histories are related by
    # x(tau; 0, 0) = -y(tau + pi/2; 0, pi) (see test_response.py).
    p = _params(d)
    ax, ay = amplification(p, "x"), amplification(p, "y")
    for f in ("mu11", "mu21", "mu12", "mu22"):
        np.testing.assert_array_equal(getattr(ax, f), getattr(ay, f))
    np.testing.assert_array_equal(natural_frequencies(p, "x"), natural_frequencies(p, "y"))
    np.testing.assert_array_equal(frf(p, "x", p.wm).H2, frf(p, "y", p.wm).H2)
    assume(_away_from_poles(p))
    ss0 = steady_state(p, num=4 * 90 + 1)
    ssp = steady_state(p, phases=(0.0, np.pi), num=4 * 90 + 1)
    x1 = ss0.x1.values[:-91]
    y1 = -ssp.y1.values[90:-1]
    # rounding of sin vs cos of shifted arguments; the floor covers subnormal amplitudes
    atol = 1e-12 * np.max(np.abs(x1)) + 1e-300
    np.testing.assert_allclose(x1, y1, rtol=1e-9, atol=atol)


@SETTINGS
@given(d=table1)
def test_closed_form_modes_agree_with_eigensolver(d: dict) -> None:
    p = _params(d)
    for direction in ("y", "psi"):
        closed = natural_frequencies(p, direction)
        eig = modes(p, direction).omega
        # compared as w^2, eigensolver rounding ~1e-15 of the largest eigenvalue (floor for
        # subnormal stiffnesses, which hypothesis likes to try)
        assert np.all(np.abs(closed**2 - eig**2) <= 1e-12 * closed[-1] ** 2 + 1e-300)
