"""``vibrosync sweep --machine FILE.toml``: field paths as --axis, the machine's closed
forms (--quantity) into a Zarr store, one-line errors before anything runs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vibrosync.machines import load_machine
from vibrosync.sweep import open_sweep, sweep

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "machines"
SCREEN = EXAMPLES / "linear-screen.toml"


def test_sweep_machine_store_equals_the_api(cli, tmp_path):
    store = tmp_path / "screen.zarr"
    res = cli("sweep", "--machine", SCREEN, "--axis", "exciter.motor-1.mass=10:30:3",
              "--axis", "support.spring-front-left.ky=4e4,6e4", "--quantity", "modes,stroke",
              "--store", store, "--json")
    assert res.exit_code == 0, res.output + res.stderr
    summary = json.loads(res.stdout)
    assert summary["dims"] == {"exciter.motor-1.mass": 3, "support.spring-front-left.ky": 2}
    assert summary["status"] == {"ok": 6}
    assert "screen.stroke" in summary["variables"]
    ds = open_sweep(store)
    api = sweep(load_machine(SCREEN), {"exciter.motor-1.mass": np.linspace(10, 30, 3),
                                       "support.spring-front-left.ky": [4e4, 6e4]},
                quantity="modes,stroke")
    for name in ("omega_1", "omega_3", "screen.stroke"):
        np.testing.assert_array_equal(ds[name].values, api[name].values)
    assert ds["screen.stroke"].attrs["units"] == "m"


def test_sweep_machine_bad_path_is_one_line(cli, tmp_path):
    store = tmp_path / "bad.zarr"
    res = cli("sweep", "--machine", SCREEN, "--axis", "exciter.motor-1.mas=1,2",
              "--quantity", "modes", "--store", store)
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "did you mean 'exciter.motor-1.mass'" in lines[0]
    assert not store.exists()


def test_sweep_machine_refuses_the_built_in_machines_options(cli, tmp_path):
    store = tmp_path / "s.zarr"
    for extra in (["--preset", "fig8"], ["--set", "M1=50"], ["--convention", "paper"]):
        res = cli("sweep", "--machine", SCREEN, "--axis", "body.screen.mass=500,600",
                  "--quantity", "modes", "--store", store, *extra)
        assert res.exit_code != 0 and "--machine" in res.stderr, extra
    assert not store.exists()


def test_sweep_machine_invalid_point_is_reported(cli, tmp_path):
    res = cli("sweep", "--machine", SCREEN, "--axis", "body.screen.mass=-1,600",
              "--quantity", "omega", "--store", tmp_path / "s.zarr", "--json")
    assert res.exit_code == 0, res.output + res.stderr
    summary = json.loads(res.stdout)
    assert summary["status"] == {"error": 1, "ok": 1}
    assert "mass = -1.0: must be > 0 (unit: kg)" in summary["failures"][0]["message"]


def test_sweep_machine_named_point(cli, tmp_path):
    store = tmp_path / "p.zarr"
    res = cli("sweep", "--machine", SCREEN, "--axis", "body.screen.inertia=250,300",
              "--quantity", "stroke", "--point", "corner=screen:1.2,-0.5", "--store", store,
              "--json")
    assert res.exit_code == 0, res.output + res.stderr
    ds = open_sweep(store)
    for i, J in enumerate([250.0, 300.0]):
        from vibrosync.machines import operating_phases, response

        m = load_machine(SCREEN).replace(**{"body.screen.inertia": J})
        expect = response(m, operating_phases(m)[0]).point("screen", (1.2, -0.5)).stroke
        assert ds["corner.stroke"].values[i] == expect
    bad = cli("sweep", "--machine", SCREEN, "--axis", "body.screen.inertia=250",
              "--quantity", "stroke", "--point", "corner=deck:1,0", "--store", store)
    assert bad.exit_code == 2 and "no such body" in bad.stderr
    bad = cli("sweep", "--machine", SCREEN, "--axis", "body.screen.inertia=250",
              "--quantity", "stroke", "--point", "corner=screen:1", "--store", store)
    assert bad.exit_code == 2 and "LABEL=BODY:X,Y" in bad.stderr
