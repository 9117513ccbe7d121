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


@pytest.mark.slow
def test_a_second_process_loads_both_steppers_from_numbas_disk_cache():
    # The one stepper loop is compiled once for the paper machine (in the package) and once
    # per generated machine (in the machines' cache folder); a fresh process must load both
    # from Numba's disk cache instead of compiling again (NUMBA_DEBUG_CACHE reports each
    # load and save).
    import os
    import subprocess
    import sys

    code = ("import vibrosync as vs\n"
            "from vibrosync.machines import paper, simulate_machine\n"
            "from vibrosync.simulation import simulate\n"
            "simulate(vs.preset('fig8'), t_end=0.01)\n"
            "simulate_machine(paper(vs.preset('fig8')), t_end=0.01)\n")
    env = dict(os.environ, NUMBA_DEBUG_CACHE="1")
    for _ in range(2):  # the first run compiles what is not cached yet
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True, timeout=1200).stdout
    lines = out.splitlines()
    saved = [s for s in lines if s.startswith("[cache] data saved")]
    loaded = [s for s in lines if s.startswith("[cache] data loaded")]
    assert saved == []
    assert any("stepper.integrate-" in s for s in loaded)
    assert any("machine_" in s and ".integrate-" in s for s in loaded)
