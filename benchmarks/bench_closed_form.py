"""Benchmarks of the closed-form theory (not part of the default test suite).

Run: ``python -m pytest benchmarks/bench_closed_form.py --benchmark-only``.

The Fig. 2 map of the absorption coefficient zeta over (ky1, wm) at 1000 x 1000 points
is the reference workload (Hou et al. 2025, Section 6.1); the requirement is "well under
one second".  No wall-clock asserts here: read the medians from the report.
"""

from __future__ import annotations

import numpy as np
import pytest

from vibrosync.theory.params import Params, preset
from vibrosync.theory.response import amplitudes, trajectory_size_ratio
from vibrosync.theory.synchronization import sync_coefficients


@pytest.fixture(scope="module")
def zeta_grid() -> Params:
    # Fig. 2: ky1 0-3e6 N/m (Table 1), wm over the low- and high-frequency absorption zones.
    return preset("table1").grid(
        ky1=np.linspace(0.0, 3e6, 1000), wm=np.linspace(1.0, 100.0, 1000)
    )


def test_bench_zeta_map_1000x1000(benchmark, zeta_grid: Params) -> None:
    amp = benchmark(amplitudes, zeta_grid)
    assert amp.zeta.shape == (1000, 1000)
    assert np.all(np.isfinite(amp.zeta))


def test_bench_sync_map_kpsi_1000x1000(benchmark) -> None:
    # Fig. 6: sign of H1 over (kpsi1, kpsi2) at 1000 x 1000 points.
    g = preset("table1").grid(kpsi1=np.linspace(0.0, 1.1e5, 1000),
                              kpsi2=np.linspace(0.0, 1e5, 1000))
    res = benchmark(sync_coefficients, g, convention="paper")
    assert res.H1.shape == (1000, 1000)


def test_bench_tsr_single_point(benchmark) -> None:
    tsr = benchmark(trajectory_size_ratio, preset("table1"), 1)
    assert 0 < tsr < 1
