"""The locking-range search by simulation probes its two edges side by side through
simulate_batch and finds what probing one value at a time finds (Section 7.2 scenario of
Hou et al., Machines 2025, 13, 534: fig9, motor 2's supply frequency detuned).

The reference is :func:`bracket_lock_range` driven one value at a time by a probe written
here from ``simulate`` and ``SimulationResult.lock``.
"""

from __future__ import annotations

import pytest

from vibrosync import simulation as S
from vibrosync.analysis.locking import LockProbe, bracket_lock_range, simulated_lock_range
from vibrosync.machine.motors import with_supply_frequency
from vibrosync.theory.params import preset

T_END, WINDOW = 12.0, 5.0


@pytest.fixture(scope="module")
def fig9():
    p = preset("fig9")
    return p, S.default_motors(p)


def _one_at_a_time(p, motors):
    m1, m2 = motors

    def probe(f):
        res = S.simulate(p, motors=(m1, with_supply_frequency(m2, f)), t_end=T_END)
        if res.status != "ok":
            return LockProbe(f, False, error=f"{res.status}: {res.message}")
        lk = res.lock(T_END - WINDOW, T_END, drift_tol=S.DRIFT_TOL)
        return LockProbe(f, bool(lk.locked), lk.theta, float(lk.drift))

    step = m2.f_supply * 2e-4
    return bracket_lock_range(probe, m2.f_supply, step, tolerance=step / 32)


def test_parallel_probes_give_the_verdicts_of_one_at_a_time(fig9, monkeypatch):
    from vibrosync.simulation import batch

    sizes = []
    real = batch.simulate_each

    def counting(points, **kw):
        sizes.append(len(points))
        return real(points, **kw)

    monkeypatch.setattr(batch, "simulate_each", counting)
    p, motors = fig9
    got = simulated_lock_range(p, motors=motors, t_end=T_END, window=WINDOW)
    ref = _one_at_a_time(p, motors)
    key = lambda q: q.delta  # noqa: E731
    assert sorted(got.points, key=key) == sorted(ref.points, key=key)
    assert got.to_dict() == ref.to_dict()
    assert got.fit == ref.fit
    # the edges were probed side by side (two values per call), the interior in one call
    assert sizes.count(2) >= 3
    assert 5 in sizes
    assert sum(sizes) < len(got.points)  # the drift-guided start probes one at a time


def test_a_probe_that_fails_is_recorded_not_fatal():
    calls = []

    def probe(x):
        calls.append(x)
        return LockProbe(x, abs(x) < 1.0, 0.5 if abs(x) < 1.0 else None)

    def probe_many(xs):
        if any(x > 0.9 for x in xs):
            raise RuntimeError("batch failed")
        return [probe(x) for x in xs]

    a = bracket_lock_range(probe, 0.0, 0.25, tolerance=0.05, probe_many=probe_many)
    b = bracket_lock_range(probe, 0.0, 0.25, tolerance=0.05)
    assert a.to_dict() == b.to_dict()
    assert (a.locked_min, a.locked_max) == (b.locked_min, b.locked_max)
