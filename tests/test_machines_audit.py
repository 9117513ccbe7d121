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
