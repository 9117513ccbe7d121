"""Simulation sweeps and the locking-range search run their points through
simulate_batch and give the numbers of the point-by-point path (Section 7 scenario of Hou
et al., Machines 2025, 13, 534, shortened).

The reference of a sweep point is ``SimulationPoint(options)(params, extra)``: one
``simulate`` call and its summary, the path a sweep took before it ran blocks.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrosync import simulation as S
from vibrosync.sweep import Grid, SimulationPoint, shutdown_pools, sweep
from vibrosync.theory.params import preset

#: fig8 points with the fig8 motors: EB1 shaft friction f1 = 2 N*m*s (about 100 N*m at
#: 49 rad/s) exceeds motor 1 (the run stalls) and motor 2 at -1 Hz is no motor (the point
#: cannot be set up): both are recorded, the other points are unaffected
OPTS = {"t_end": 4.0, "events": (S.Kick(t=2.0),), "motors": S.default_motors(preset("fig8"))}
GRID = Grid({"f1": [0.0, 2.0], "motor2.f_supply": [47.5006, 47.8, -1.0]})


def _per_point(fn, base, grid):
    """{(f1, f_supply): outputs} of the point-by-point path."""
    out = {}
    for f1 in grid.axes["f1"]:
        for fs in grid.axes["motor2.f_supply"]:
            try:
                out[(f1, fs)] = fn(base.replace(f1=float(f1)),
                                   extra={"motor2.f_supply": float(fs)})
            except Exception as exc:  # noqa: BLE001 - as the sweep records it
                out[(f1, fs)] = {"status": "error", "message": f"{type(exc).__name__}: {exc}"}
    return out


def _check(ds, ref):
    n_ok = n_failed = 0
    for (f1, fs), expected in ref.items():
        at = ds.sel({"f1": f1, "motor2.f_supply": fs})
        assert str(at.status.values) == expected["status"]
        assert str(at.message.values) == expected["message"]
        if expected["status"] == "ok":
            n_ok += 1
        else:
            n_failed += 1
        for key, value in expected.items():
            if key in ("status", "message", "wall_s") or isinstance(value, str):
                continue
            got = float(at[key].values)
            assert got == value or (math.isnan(got) and math.isnan(value)), key
    assert (n_ok, n_failed) == (2, 4)


@pytest.mark.parametrize("method", ["dop853", "auto"])
def test_serial_simulation_sweep_equals_the_point_by_point_path(method):
    opts = {**OPTS, "method": method}
    fn = SimulationPoint(opts)
    ds = sweep(preset("fig8"), GRID, simulate_options=opts, executor="serial", chunk_size=4)
    ref = _per_point(fn, preset("fig8"), GRID)
    assert {v["status"] for v in ref.values()} == {"ok", "stalled", "error"}
    _check(ds, ref)
    bad = ds.sel({"motor2.f_supply": -1.0})
    assert all("f_supply = -1.0" in str(m) for m in bad.message.values)
    assert np.all(np.isfinite(ds.wall_time.values))


def test_pool_simulation_sweep_equals_the_point_by_point_path():
    fn = SimulationPoint(OPTS)
    try:
        ds = sweep(preset("fig8"), GRID, simulate_options=OPTS, executor=2, chunk_size=3)
    finally:
        shutdown_pools()
    _check(ds, _per_point(fn, preset("fig8"), GRID))


def test_a_block_runs_in_one_batch_call(monkeypatch):
    from vibrosync.simulation import batch

    calls = []
    real = batch.simulate_each

    def counting(points, **kw):
        calls.append((len(points), kw["threads"]))
        return real(points, **kw)

    monkeypatch.setattr(batch, "simulate_each", counting)
    grid = Grid({"kpsi1": [4e4, 4.5e4, 5e4, 5.5e4, 6e4]})
    ds = sweep(preset("fig8"), grid, simulate_options={"t_end": 0.3}, executor="serial",
               chunk_size=5)
    assert (ds.status.values == "ok").all()
    import os

    assert calls == [(5, os.cpu_count() or 1)]
