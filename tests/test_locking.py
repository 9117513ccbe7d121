"""Locking-range search and Adler fit on synthetic Adler-type models with known edges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vibrosync.analysis.locking import LockProbe, adler_theta, bracket_lock_range, fit_adler

THETA_C, C, H = 0.9, 47.5, 0.03  # a range 47.47..47.53 (Hz-like), SPD 0.9 rad


def analytic_probe(delta: float) -> LockProbe:
    """Exact Adler model d(theta)/dt = -(delta - c) - h sin(theta - theta_c)."""
    u = (delta - C) / H
    if abs(u) <= 1.0:
        return LockProbe(delta, True, (THETA_C - math.asin(u)) % (2 * math.pi))
    return LockProbe(delta, False, None, drift=-math.copysign(math.sqrt(u * u - 1) * H, u))


def ode_probe(delta: float) -> LockProbe:
    """The same model integrated in time; lock judged from the drift over the last window."""
    k = 20.0  # rate scale, 1/s

    def rhs(t, y):
        return [k * (-(delta - C) - H * math.sin(y[0] - THETA_C))]

    sol = solve_ivp(rhs, (0.0, 400.0), [0.0], rtol=1e-9, atol=1e-12, dense_output=True)
    t = np.linspace(300.0, 400.0, 201)
    th = sol.sol(t)[0]
    drift = float(np.polyfit(t, th, 1)[0])
    locked = abs(drift) < 1e-4 and float(np.ptp(th)) < 1e-2
    return LockProbe(delta, locked, float(th[-1] % (2 * math.pi)) if locked else None, drift)


def test_edges_found_exactly_on_analytic_model():
    tol = 1e-6
    res = bracket_lock_range(analytic_probe, start=47.5, step=0.01, tolerance=tol)
    # exact edges c - h and c + h, to the bisection tolerance
    # (the edge values c -+ h are themselves rounded: allow one ulp-scale slack)
    assert abs(res.locked_min - (C - H)) <= tol
    assert abs(res.locked_max - (C + H)) <= tol
    assert res.unlocked_below is not None and res.unlocked_below <= C - H
    assert res.unlocked_above is not None and res.unlocked_above >= C + H
    # the fit recovers the law; tolerances: bisection tolerance relative to h for c and h,
    # round-off for theta_c (the sampled points lie exactly on the law)
    assert res.fit is not None
    assert res.fit.center == pytest.approx(C, abs=2 * tol)
    assert res.fit.half_width == pytest.approx(H, abs=2 * tol)
    assert res.fit.theta_center == pytest.approx(THETA_C, abs=1e-4)
    # no blind scan: bisection needs about log2(step/tol) probes per edge
    assert len(res.points) < 60


def test_start_outside_range_is_recovered():
    res = bracket_lock_range(analytic_probe, start=47.56, step=0.02, tolerance=1e-5)
    assert res.locked_min == pytest.approx(C - H, abs=1e-5)
    assert res.locked_max == pytest.approx(C + H, abs=1e-5)


def test_no_lock_raises():
    with pytest.raises(ValueError, match="no locked point"):
        bracket_lock_range(lambda d: LockProbe(d, False), 0.0, 1.0, tolerance=0.1, max_expand=3)


def test_failed_probe_is_recorded_not_fatal():
    def flaky(delta: float) -> LockProbe:
        if delta >= C + 1.5 * H:
            raise RuntimeError("solver diverged")
        return analytic_probe(delta)

    res = bracket_lock_range(flaky, start=47.5, step=0.05, tolerance=1e-5)
    errors = [p for p in res.points if p.error]
    assert errors and "solver diverged" in errors[0].error
    assert res.locked_max == pytest.approx(C + H, abs=1e-5)


def test_bounds_respected():
    res = bracket_lock_range(
        analytic_probe, start=47.5, step=0.01, tolerance=1e-6, bounds=(47.49, 47.6)
    )
    assert res.locked_min == 47.49 and res.unlocked_below is None
    assert all(47.49 <= p.delta <= 47.6 for p in res.points)


def test_time_integrated_model():
    # The edge is fuzzy in time integration (slow passage near the saddle-node): the
    # criterion drift < 1e-4 rad/s shifts the edges by ~ (1e-4/k)^2/(2h) ~ 1e-12, far below
    # the 1e-4 tolerance used here.
    res = bracket_lock_range(ode_probe, start=47.5, step=0.02, tolerance=1e-4, n_interior=3)
    assert res.locked_min == pytest.approx(C - H, abs=2e-4)
    assert res.locked_max == pytest.approx(C + H, abs=2e-4)
    assert res.fit.theta_center == pytest.approx(THETA_C, abs=1e-3)


def test_fit_adler_noisy_points():
    rng = np.random.default_rng(1)
    d = np.linspace(C - 0.95 * H, C + 0.95 * H, 15)
    th = adler_theta(d, THETA_C, C, H) + rng.normal(0, 1e-3, d.size)
    fit = fit_adler(d, th % (2 * np.pi), edges=(C - H, C + H))
    assert fit.theta_center == pytest.approx(THETA_C, abs=5e-3)
    assert fit.center == pytest.approx(C, abs=0.05 * H)
    assert fit.rms < 3e-3


def test_a_poor_adler_fit_is_flagged_not_printed_as_if_exact():
    # the fit's centre and half-width are trusted only while the locked probes follow the
    # Adler law: above FIT_RMS_WARN (0.3 rad; fig9 measures 0.11) LockRange.warnings says
    # so, and without a fit it says there is none
    from vibrosync.analysis.locking import FIT_RMS_WARN, AdlerFit, LockProbe, LockRange

    probes = tuple(LockProbe(d, True, 1.0) for d in (1.0, 2.0, 3.0))

    def rng(fit):
        return LockRange(1.0, 3.0, 0.5, 3.5, 0.01, probes, fit)

    assert rng(AdlerFit(1.0, 2.0, 1.5, 0.11)).warnings() == []
    (note,) = rng(AdlerFit(1.0, 2.0, 1.5, FIT_RMS_WARN * 2)).warnings()
    assert "fits the locked probes poorly" in note and "0.6 rad" in note
    (note,) = rng(None).warnings()
    assert "no Adler fit" in note
