"""A run's Dataset is built when first asked for (issue 12, start-up): the digest, lock
test, speeds and amplitudes read the samples, and give what they give on the Dataset; the
Dataset, when built, has the documented variables, units and values."""

from __future__ import annotations

import json
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

from vibrosync import preset
from vibrosync import simulation as S
from vibrosync.machine.dynamics import STATE_NAMES

UNITS = {"x1": "m", "y1": "m", "psi1": "rad", "x2": "m", "y2": "m", "psi2": "rad",
         "phi1": "rad", "phi2": "rad"}


def _run(**kw):
    kw.setdefault("t_end", 12.0)
    kw.setdefault("events", (S.Kick(t=6.0, rotor=2, dphi=math.pi / 2),))
    return S.simulate(preset("fig8"), sample_dt=2e-3, **kw)


def _from_dataset(r):
    """The same run with its Dataset given to the constructor (the NetCDF path)."""
    return S.SimulationResult(r.data, r.stats, r.status, r.message, r.t_fail, r.params,
                              r.motors, r.events, r.options)


def _record(r):
    """The run's record without its wall time (which differs from run to run)."""
    return {k: v for k, v in r.to_dict().items() if k != "wall_s"}


def _analyses(r):
    return {
        "dict": r.to_dict(),
        "t_end": r.t_end,
        "speeds": r.mean_speeds(1.0, 5.0).tolist(),
        "lock": r.lock(1.0, 5.0).to_dict(),
        "amplitudes": r.amplitudes(7.0, 12.0).to_dict(),
        "speed": r.speed_indicators(0.0, 12.0),
    }


@pytest.mark.parametrize("motors", ["kloss", "dq"])
def test_analyses_on_the_samples_equal_those_on_the_dataset(motors):
    lazy = _run(motors=motors)
    got = _analyses(lazy)  # before anything builds the Dataset
    eager = _from_dataset(lazy)
    assert _analyses(eager) == got  # exact equality, float for float
    assert _analyses(lazy) == got  # and on the same result once its Dataset exists


def test_the_dataset_has_the_documented_variables_and_values():
    r = _run(motors="dq", t_end=4.0, events=())
    ds = r.data
    assert ds is r.data  # built once
    t = ds["t"].values
    assert ds["t"].attrs["units"] == "s" and t[0] == 0.0 and t[-1] == pytest.approx(4.0)
    assert np.allclose(np.diff(t), 2e-3)
    for j, name in enumerate(STATE_NAMES):
        base = name[1:] if j >= 8 else name
        assert ds[name].attrs["units"] == UNITS[base] + ("/s" if j >= 8 else "")
        assert ds[name].dims == ("t",)
    n = float(r.params.n)
    assert np.array_equal(ds["theta"].values, n * ds["phi1"].values - ds["phi2"].values)
    assert ds["theta"].attrs["units"] == "rad"
    assert ds["Te1"].attrs["units"] == ds["Te2"].attrs["units"] == "N*m"
    # d-q motors carry 4 flux linkages each
    assert ds["motor1_states"].shape == (t.size, 4) and ds["motor2_states"].shape[1] == 4
    # the initial state is the documented steady start: phases 0, operating speeds
    assert ds["phi1"].values[0] == ds["phi2"].values[0] == 0.0
    speeds = S.operating_speeds(r.params, r.motors, overloaded="nominal")
    assert [ds["dphi1"].values[0], ds["dphi2"].values[0]] == pytest.approx(list(speeds))
    assert set(ds.data_vars) == {*STATE_NAMES, "Te1", "Te2", "theta", "motor1_states",
                                 "motor2_states"}


def test_two_runs_give_identical_datasets_whichever_is_summarised_first():
    a, b = _run(), _run()
    b.summary()
    assert a.data.identical(b.data)
    assert _record(a) == _record(b)


def test_a_result_pickles_before_and_after_its_dataset_is_built(tmp_path):
    r = _run(t_end=3.0, events=())
    before = pickle.loads(pickle.dumps(r))
    assert before.to_dict() == r.to_dict()
    assert before.data.identical(r.data)
    after = pickle.loads(pickle.dumps(r))
    assert after.data.identical(r.data)
    # NetCDF round trip of a result whose Dataset was never asked for
    path = tmp_path / "run.nc"
    _run(t_end=3.0, events=()).to_netcdf(path)
    back = S.SimulationResult.from_netcdf(path)
    assert back.data.identical(r.data) and _record(back) == _record(r)


def test_data_is_read_only():
    r = _run(t_end=2.0, events=())
    with pytest.raises(AttributeError):
        r.data = None


def test_summarising_a_run_does_not_import_xarray():
    code = """
import json, sys
import vibrosync
from vibrosync.simulation import simulate
r = simulate(vibrosync.preset("fig8"), t_end=2.0)
r.to_dict(); r.lock(0.5, 2.0); r.amplitudes(0.5, 2.0)
before = sorted(m for m in ("xarray", "pandas") if m in sys.modules)
r.data
print(json.dumps([before, sorted(m for m in ("xarray", "pandas") if m in sys.modules)]))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    before, after = json.loads(out.strip().splitlines()[-1])
    assert before == [] and after == ["pandas", "xarray"]
