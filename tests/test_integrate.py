"""The integrator layer: the vendored DOP853 tableau and the outcome codes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import DOP853 as ScipyDOP853

from vibrosync.integrate import DOP853, Status
from vibrosync.integrate.tableau import N_STAGES, check


def test_tableau_equals_scipys_to_the_last_bit():
    # Second copy: SciPy's public solver class carries the same coefficients (Hairer-
    # Norsett-Wanner's DOP853); ours are printed to full precision, so equal means equal.
    n = N_STAGES
    np.testing.assert_array_equal(DOP853.A[:n, :n], ScipyDOP853.A)
    np.testing.assert_array_equal(DOP853.A[n + 1:, :], ScipyDOP853.A_EXTRA)
    np.testing.assert_array_equal(DOP853.B, ScipyDOP853.B)
    np.testing.assert_array_equal(DOP853.C[:n], ScipyDOP853.C)
    np.testing.assert_array_equal(DOP853.C[n + 1:], ScipyDOP853.C_EXTRA)
    np.testing.assert_array_equal(DOP853.E3, ScipyDOP853.E3)
    np.testing.assert_array_equal(DOP853.E5, ScipyDOP853.E5)
    np.testing.assert_array_equal(DOP853.D, ScipyDOP853.D)


def test_check_catches_a_typo_in_the_tableau():
    check(DOP853)
    B = DOP853.B.copy()
    B[3] += 1e-9  # one weight off in its ninth digit breaks the quadrature conditions
    with pytest.raises(AssertionError):
        check(dataclasses.replace(DOP853, B=B))
    assert not DOP853.A.flags.writeable


def test_status_codes_name_the_run_status():
    assert [s.label for s in Status] == ["ok", "nonfinite", "diverged", "diverged", "stalled",
                                         "diverged"]
    assert "stalled" in Status.STALLED.template
    from vibrosync.integrate import dop853

    assert dop853.STATUS_STALLED == Status.STALLED == 4
