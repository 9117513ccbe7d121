"""Findings of an end-to-end audit of ``--machine`` (issue 14): edge cases of the
descriptions, the commands' text output and the machine sweeps' outputs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vibrosync.machines import Body, Machine, Support, response, save_machine

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "machines"


def _still_box():
    """One 100 kg box on two identical springs at +-1 m, nothing on it."""
    return Machine((Body("box", 100.0, 10.0),),
                   (Support("left", "box", at=(-1.0, 0.0), kx=1e4, ky=1e4),
                    Support("right", "box", at=(1.0, 0.0), kx=1e4, ky=1e4)),
                   (), name="still", g=9.81)


def test_a_machine_without_exciters_stands_still():
    # Nothing drives it: no dynamic motion or force; the springs carry its weight, half
    # each by symmetry (statics: 100 kg * 9.81 m/s^2 / 2).
    r = response(_still_box())
    pm = r.point("box")
    assert (pm.stroke, pm.axis_ratio, pm.peak_acceleration_g) == (0.0, 0.0, 0.0)
    for f in r.support_forces():
        assert f.dynamic_peak == 0.0
        assert f.static[1] == pytest.approx(-100.0 * 9.81 / 2, rel=1e-12)


def test_response_command_of_a_machine_without_exciters(cli, tmp_path):
    path = tmp_path / "still.toml"
    save_machine(_still_box(), path)
    res = cli("response", "--machine", path, "--json")
    assert res.exit_code == 0, res.output + res.stderr
    data = json.loads(res.stdout)
    assert data["points"]["box"]["stroke"] == 0.0
    assert data["points"]["box"]["angle"] is None  # no direction: NaN -> null


def _unbalanced_box(g):
    """A 200 kg box on two identical isotropic springs level with its centre of mass at
    +-1 m, one exciter (m r = 0.1 kg*m) at the centre of mass: the rocking is not coupled
    in, so the box translates on a circle."""
    from vibrosync.machines import Exciter

    sup = tuple(Support(n, "box", at=(x, 0.0), kx=2.0e4, ky=2.0e4, cx=150.0, cy=150.0)
                for n, x in (("left", -1.0), ("right", 1.0)))
    ex = (Exciter("e", "box", at=(0.0, 0.0), mass=2.0, radius=0.05),)
    return Machine((Body("box", 200.0, 20.0),), sup, ex, speed=60.0, g=g, name="unbalanced")


def test_machine_sweep_support_forces_are_the_one_degree_of_freedom_transmitted_force():
    # A rotating unbalance m r on a mass M (with the eccentric) on springs 2k, dampers 2c
    # translates on a circle of radius U = m r W^2 / |2k - M W^2 + 2i W c| (Den Hartog,
    # Mechanical Vibrations, 1956, sec. 2.6), and each isotropic spring passes the constant
    # |force| |k + i W c| U into the ground.  Gravity off: the eccentric's rotating weight
    # (a correction of relative size g / (W^2 r)) would rock the box.  Statics (gravity on):
    # the springs carry the weight, half each.  Tolerances: round-off.
    from vibrosync.sweep import sweep

    masses = [1.0, 2.0, 4.0]
    ds = sweep(_unbalanced_box(0.0), {"exciter.e.mass": masses}, quantity="support_forces")
    W, k, c = 60.0, 2.0e4, 150.0
    for i, m in enumerate(masses):
        M = 200.0 + m
        U = m * 0.05 * W**2 / abs(2 * k - M * W**2 + 2j * W * c)
        for s in ("left", "right"):
            assert ds[f"{s}.dynamic_peak"].values[i] == pytest.approx(abs(k + 1j * W * c) * U,
                                                                       rel=1e-9)
            assert ds[f"{s}.static_fy"].values[i] == 0.0
    assert ds["left.dynamic_peak"].attrs["units"] == "N"
    assert ds["left.static_moment"].attrs["units"] == "N*m"
    ds = sweep(_unbalanced_box(9.81), {"exciter.e.mass": masses}, quantity="response")
    for i, m in enumerate(masses):
        for s in ("left", "right"):
            assert ds[f"{s}.static_fy"].values[i] == pytest.approx(-(200.0 + m) * 9.81 / 2,
                                                                   rel=1e-12)
            assert ds[f"{s}.static_fx"].values[i] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.slow
def test_machine_simulation_sweep_on_the_local_process_pool():
    # Two worker processes, one point per task: each point is the run simulate_machine
    # gives for that point's machine in this process, to the last bit (the same
    # generated code, loaded from the disk cache by the workers).
    import numpy as np

    from vibrosync.machines import load_machine, simulate_machine
    from vibrosync.sweep import sweep

    m = load_machine(EXAMPLES / "linear-screen.toml")
    values = [32.0, 32.5, 33.0, 33.5]
    ds = sweep(m, {"exciter.motor-2.motor.f_supply": values}, quantity=None,
               simulate_options={"t_end": 1.0}, executor=2, chunk_size=1)
    assert list(ds["status"].values) == ["ok"] * 4
    for i, v in enumerate(values):
        run = simulate_machine(m.replace(**{"exciter.motor-2.motor.f_supply": v}), t_end=1.0)
        s = run.summary()
        assert ds["motor-2.mean_speed"].values[i] == s["mean_speeds"]["motor-2"]
        assert ds["screen.stroke"].values[i] == s["paths"]["screen"]["stroke"]
        (lock,) = s["phase_differences"]
        assert ds["motor-2.phase"].values[i] == lock["mean"]
    assert np.all(np.diff(ds["motor-2.mean_speed"].values) > 0)  # a faster supply, faster


def _table(text):
    """{quantity: (value, unit)} of a printed (quantity, value, unit) table."""
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("│ ").split("│")]
        if len(cells) == 3 and cells[0]:
            out[cells[0]] = (cells[1], cells[2])
    return out


def test_simulate_machine_table_gives_every_number_its_unit(cli):
    from typer.testing import CliRunner

    from vibrosync.cli import app

    args = ["simulate", "--machine", str(EXAMPLES / "linear-screen.toml"), "--t-end", "2"]
    res = CliRunner().invoke(app, args, env={"COLUMNS": "200"})  # no wrapped cells
    assert res.exit_code == 0, res.output + res.stderr
    rows = _table(res.stdout)
    assert rows["screen: stroke"][1] == "m"
    assert rows["screen: angle"][1] == "rad"
    assert rows["screen: peak acceleration"][1] == "g"
    assert rows["motor-1: mean speed"][1] == "rad/s"
    assert rows["motor-2 - motor-1: phase difference"][1] == "rad"
    assert rows["motor-2 - motor-1: drift"][1] == "rad/s"
    assert rows["window"] == ("1, 2", "s")
    data = json.loads(cli(*args, "--json").stdout)
    assert float(rows["screen: stroke"][0]) == pytest.approx(
        data["paths"]["screen"]["stroke"], rel=1e-5)  # the table's 6 digits
