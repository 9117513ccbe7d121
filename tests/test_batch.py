"""simulate_batch: many runs in one compiled multi-threaded call equal simulate, point by
point, to the last bit (Section 7 scenario of Hou et al., Machines 2025, 13, 534,
shortened)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrosync import simulation as S
from vibrosync.errors import ParameterError
from vibrosync.theory.params import preset

KW = dict(t_end=2.0, events=(S.Kick(t=1.0),))


def _same(a, b):
    assert a.status == b.status
    assert a.message == b.message
    assert a.t_fail == b.t_fail
    np.testing.assert_array_equal(a.data.t.values, b.data.t.values)
    for name in a.data.data_vars:
        np.testing.assert_array_equal(a.data[name].values, b.data[name].values, err_msg=name)
    for f in ("n_steps", "n_rejected", "n_rhs", "n_rhs_output", "n_segments"):
        assert getattr(a.stats, f) == getattr(b.stats, f), f
    assert a.options == b.options


@pytest.mark.parametrize("method", ["dop853", "dop853-fast"])
def test_batch_equals_simulate_point_by_point(method):
    base = preset("fig8")
    points = [base.replace(kpsi1=k) for k in (3e4, 5e4, 7e4)]
    runs = S.simulate_batch(points, method=method, threads=2, **KW)
    assert len(runs) == 3
    for p, r in zip(points, runs, strict=True):
        _same(r, S.simulate(p, method=method, **KW))


def test_batch_of_a_grid_and_of_mixed_motor_models():
    grid = preset("fig9").grid(kpsi1=[4e4, 5e4])
    runs = S.simulate_batch(grid, motors="dq", t_end=0.5)
    for k, r in zip((4e4, 5e4), runs, strict=True):
        assert r.params.kpsi1 == k
        _same(r, S.simulate(preset("fig9", kpsi1=k), motors="dq", t_end=0.5))
    # points of different state sizes (d-q motors carry electrical states)
    p = preset("fig8")
    pair = (S.default_motors(p, "dq")[0], S.default_motors(p)[1])
    a, b = S.simulate_batch([p, p], motors=pair, t_end=0.3), S.simulate(p, t_end=0.3)
    assert a[0].data.sizes["motor1_state"] == 4
    _same(a[1], S.simulate(p, motors=pair, t_end=0.3))
    assert b.status == "ok"


def test_batch_reports_a_failed_point_like_simulate():
    # the same motors on a point whose EB1 shaft friction (f1 = 2 N*m*s, about 100 N*m at
    # 49 rad/s) exceeds motor 1: it stalls; the point beside it is unaffected
    p = preset("fig8")
    motors = S.default_motors(p)
    points = [p.replace(f1=2.0), p]
    runs = S.simulate_batch(points, motors=motors, t_end=4.0)
    assert [r.status for r in runs] == ["stalled", "ok"]
    for q, r in zip(points, runs, strict=True):
        _same(r, S.simulate(q, motors=motors, t_end=4.0))


def test_batch_with_motors_per_point_equals_simulate():
    # probes of a locking-range search: motor 2 of fig9 at three supply frequencies
    from vibrosync.machine.motors import with_supply_frequency

    p = preset("fig9")
    m1, m2 = S.default_motors(p)
    pairs = [(m1, with_supply_frequency(m2, f)) for f in (47.1, 47.239, 47.4)]
    runs = S.simulate_batch([p] * 3, point_motors=pairs, t_end=1.0)
    for pair, r in zip(pairs, runs, strict=True):
        assert r.motors == pair
        _same(r, S.simulate(p, motors=pair, t_end=1.0))
    with pytest.raises(ParameterError, match="point_motors"):
        S.simulate_batch([p] * 2, point_motors=pairs)


def test_batch_with_momentum_kicks_equals_simulate():
    p = preset("fig8")
    kw = dict(t_end=1.0, events=(S.Kick(t=0.5, conserve="momenta"),))
    (r,) = S.simulate_batch([p], **kw)
    _same(r, S.simulate(p, **kw))


def test_batch_arguments_are_checked():
    with pytest.raises(ParameterError, match="points"):
        S.simulate_batch(3)
    with pytest.raises(ParameterError, match="threads"):
        S.simulate_batch([preset("fig8")], threads=0)
    assert S.simulate_batch([]) == []
    with pytest.raises(ParameterError, match="rtol"):
        S.simulate_batch([preset("fig8")], rtol=1.0)
    assert math.isclose(S.simulate_batch([preset("fig8")], t_end=0.01)[0].t_end, 0.01)


def test_batch_takes_the_options_of_simulate_and_no_others():
    p = preset("fig8")
    with pytest.raises(ParameterError, match="t_ned"):
        S.simulate_batch([p], t_ned=1.0)
    for name in ("backend", "progress"):  # simulate's own, not available in a batch
        with pytest.raises(ParameterError, match=name):
            S.simulate_batch([p], **{name: None})
    (r,) = S.simulate_batch([p], t_end=0.2, sample_dt=0.01, rtol=1e-9, method="dop853")
    _same(r, S.simulate(p, t_end=0.2, sample_dt=0.01, rtol=1e-9, method="dop853"))
