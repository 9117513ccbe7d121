"""Locking range of a described machine (vibrosync.analysis.machine_locking, lock-range
--machine)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from vibrosync.analysis.machine_locking import (
    machine_lock_range,
    machine_parameter,
    machine_parameter_unit,
)
from vibrosync.errors import ParameterError
from vibrosync.machines import load_machine, synchronization
from vibrosync.machines.motors import sized_motors

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "machines"


def _json(result):
    assert result.exit_code == 0, result.output + result.stderr
    return json.loads(result.stdout)


@pytest.mark.slow
def test_lock_range_of_the_paper_machine_file_is_the_presets(cli):
    # Reference: the paper machine's own search (hand-written right-hand side, the same
    # bracket search and Adler fit).  The runs differ in round-off only, so every probe
    # lands on the same side of the edges: the same probes, edges and centre; the fitted
    # phase agrees to round-off (2.7e-10 rad measured).
    a = _json(cli("lock-range", "--machine", EXAMPLES / "paper-fig8.toml", "--json"))
    b = _json(cli("lock-range", "--preset", "fig8", "--json"))
    assert [(p["delta"], p["locked"]) for p in a["points"]] == \
        [(p["delta"], p["locked"]) for p in b["points"]]
    for k in ("locked_min", "locked_max", "unlocked_below", "unlocked_above", "center",
              "half_width"):
        assert a[k] == b[k], k
    assert a["theta_center"] == pytest.approx(b["theta_center"], abs=1e-7)


@pytest.mark.slow
def test_linear_screen_locks_around_blekhmans_state_along_the_adler_law():
    # Two identical counter-rotating exciters: the file's supply frequency lies inside the
    # range, the locked phase follows the Adler law across it (theta = theta_c -
    # arcsin((f2 - c)/h), fitted rms < 0.1 rad of the pi the law sweeps), and theta_c,
    # the phase with the excess torque at the middle of the capture range, is the stable
    # synchronous state of Blekhman's first-order theory (machines.sync; 0.087 rad apart,
    # measured, the theory dropping higher orders of the body motion).
    m = load_machine(EXAMPLES / "linear-screen.toml")
    res = machine_lock_range(m, "f2", t_end=10.0, window=4.0)
    assert machine_parameter_unit(m, "f2") == "Hz"
    f2 = float(sized_motors(m)[1].f_supply)  # the file's motor, sized
    assert res.locked_min < f2 < res.locked_max
    assert res.unlocked_below < res.locked_min and res.locked_max < res.unlocked_above
    assert res.fit is not None and res.fit.rms < 0.1
    locked = [p for p in res.points if p.locked]
    thetas = np.unwrap([p.theta for p in sorted(locked, key=lambda p: p.delta)])
    assert thetas[0] - thetas[-1] == pytest.approx(math.pi, abs=0.3)  # the law's sweep
    state = synchronization(m)[0].stable_states[0]
    theory = float((-state.phases[1]) % (2 * math.pi))  # phi_1 - phi_2
    assert abs(math.remainder(res.fit.theta_center - theory, 2 * math.pi)) < 0.2


def test_parameters_name_an_exciter_by_number_or_name():
    m = load_machine(EXAMPLES / "linear-screen.toml")
    names = [e.name for e in m.exciters]
    assert machine_parameter(m, "f2") == (1, "f_supply")
    assert machine_parameter(m, "motor1.rated_torque") == (0, "rated_torque")
    assert machine_parameter(m, f"{names[1]}.breakdown_ratio") == (1, "breakdown_ratio")
    for bad in ("f3", "motor0.f_supply", "nobody.f_supply", "motor1"):
        with pytest.raises(ParameterError, match="expected fI"):
            machine_parameter(m, bad)


def test_circular_screen_has_no_partner_to_lock_to(cli):
    r = cli("lock-range", "--machine", EXAMPLES / "circular-screen.toml", "--param", "f1")
    assert r.exit_code == 2
    assert "no other exciter" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = cli("lock-range", "--machine", EXAMPLES / "linear-screen.toml", "--set", "m1=1")
    assert r.exit_code == 2 and "--machine" in r.stderr


def test_a_locking_range_whose_probes_defy_the_adler_law_warns(cli):
    # three-exciters.toml, f2: the near-edge probes still drift (up to 0.00999 rad/s, just
    # under the 0.01 threshold) and theta is not monotonic in f2; the Adler fit's misfit
    # is 0.83 rad (measured), so the centre and half-width are printed with a warning,
    # in the JSON and on stderr; the linear screen's (0.075 rad) has none
    d = _json(cli("lock-range", "--machine", EXAMPLES / "three-exciters.toml", "--json"))
    assert d["fit_rms"] > 0.3
    (note,) = d["warnings"]
    assert "fits the locked probes poorly" in note
    r = cli("lock-range", "--machine", EXAMPLES / "three-exciters.toml")
    assert r.exit_code == 0 and "warning: the Adler law fits" in r.stderr
    assert _json(cli("lock-range", "--machine", EXAMPLES / "linear-screen.toml",
                     "--json"))["warnings"] == []


def test_errors_name_the_machine_file_and_a_parameter_that_exists(cli, tmp_path):
    r = cli("modes", "--machine", tmp_path / "none.toml")
    assert r.exit_code == 2
    assert r.stderr.startswith("error: cannot read machine file ") and "No such file" in r.stderr
    r = cli("lock-range", "--machine", EXAMPLES / "circular-screen.toml", "--param", "f3")
    assert r.exit_code == 2 and "(e.g. f1," in r.stderr  # one exciter: no f2 to suggest
