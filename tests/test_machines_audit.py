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
        line = line.strip()
        if not (line.startswith("│") and line.endswith("│")):
            continue
        cells = [c.strip() for c in line[1:-1].split("│")]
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


def _wide(*args):
    from typer.testing import CliRunner

    from vibrosync.cli import app

    res = CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output + res.stderr
    return _table(res.stdout)


def test_modes_table_gives_one_row_per_mode_with_its_shape(cli):
    import math

    rows = _wide("modes", "--machine", EXAMPLES / "linear-screen.toml")
    data = json.loads(cli("modes", "--machine", EXAMPLES / "linear-screen.toml",
                          "--json").stdout)
    assert rows["coordinates"][0] == "screen.x, screen.y, screen.psi"
    for k, w in enumerate(data["frequencies"]):
        assert float(rows[f"mode {k + 1}: frequency"][0]) == pytest.approx(w / (2 * math.pi),
                                                                           rel=1e-5)  # Hz
        shape = [float(v) for v in rows[f"mode {k + 1}: shape"][0].split(",")]
        assert shape == pytest.approx(data["shapes"][k], rel=1e-5, abs=1e-12)
        assert rows[f"mode {k + 1}: shape"][1] == "m, m, rad"


def test_simulate_table_names_a_lock_across_harmonics_by_its_theta():
    # two-to-one: theta = 2 phi_slow - phi_fast (PhaseLock weights (-1, 2)), not the
    # difference fast - slow
    rows = _wide("simulate", "--machine", EXAMPLES / "two-to-one.toml", "--t-end", "2")
    assert rows["2 phi(slow) - phi(fast): phase difference"][1] == "rad"
    assert "fast - slow: phase difference" not in rows


def test_response_says_when_the_phase_between_harmonics_is_a_choice(cli):
    # Exciters at 1x and 2x: first-order synchronization sets no phase between them, and
    # the path at phases 0 is one of many (the stroke changes with the phase of the fast
    # exciter: checked here by moving it); the warning says so.  One harmonic: no warning.
    from vibrosync.machines import load_machine

    m = load_machine(EXAMPLES / "two-to-one.toml")
    strokes = {response(m, (0.0, a)).point("box").stroke for a in (0.0, 1.0, 2.0)}
    assert max(strokes) > 1.05 * min(strokes)
    d = json.loads(cli("response", "--machine", EXAMPLES / "two-to-one.toml",
                       "--json").stdout)
    assert any("harmonics 1, 2" in w and "taken 0" in w for w in d["warnings"])
    d = json.loads(cli("response", "--machine", EXAMPLES / "linear-screen.toml",
                       "--json").stdout)
    assert d["warnings"] == []


def test_static_support_forces_are_the_lever_rule_with_no_round_off_residue():
    # two-to-one: 75 kg (box and eccentrics) on springs at x = -+0.8 m, the centre of mass
    # at x_c = (10 (-0.5) + 5 (0.5)) / 75 = -1/30 m: the lever rule gives W/2 (1 -+ x_c/0.8)
    # down into the ground; nothing horizontal, shown as exactly 0 (it was 6.4e-16 N).
    from vibrosync.machines import load_machine

    m = load_machine(EXAMPLES / "two-to-one.toml")
    W, xc = 75.0 * m.g, -1.0 / 30.0
    left, right = response(m).support_forces()
    assert left.static[1] == pytest.approx(-W / 2 * (1 - xc / 0.8), rel=1e-12)
    assert right.static[1] == pytest.approx(-W / 2 * (1 + xc / 0.8), rel=1e-12)
    for f in (left, right):
        assert f.static[0] == 0.0 and f.static[2] == 0.0
        assert str(f.static[0]) == "0.0"  # not -0.0


@pytest.mark.slow
def test_capture_torque_bounds_the_simulated_lock_of_the_linear_screen():
    # The capture range of Blekhman's first-order theory (machines.sync: the largest net
    # motor-torque difference T2 - T1 the state survives) against simulation.  Detune
    # motor 2's supply frequency until its motors' steady difference, at the common speed
    # where both carry the base speed's load (from their own Kloss curves, no
    # simulation), is a fraction of the capture range's edge: at 0.9 of either edge the
    # run locks, at 1.2 it slips.  The first-order theory drops the rotors' speed ripple
    # and higher orders of the body motion: the simulated edges lie 5-10 % beyond it
    # (measured: -24.4 and +26.3 N*m against -22.3 and +24.0 at the run's speed).
    import numpy as np
    from scipy.optimize import brentq

    from vibrosync.machines import load_machine, simulate_machine, synchronization
    from vibrosync.machines.motors import sized_motors

    m = load_machine(EXAMPLES / "linear-screen.toml")
    path = "exciter.motor-2.motor.f_supply"
    e1, e2 = m.exciters
    mot1, mot2 = sized_motors(m)

    def net(mt, e, w):
        return mt.torque(w) - e.friction * w

    w0, f0 = m.speed, float(mot2.f_supply)
    load = net(mot1, e1, w0) + net(mot2, e2, w0)
    (sa,) = synchronization(m)
    lo, hi = sa.capture_range
    assert lo < 0 < hi

    def excess(f2):  # T2 - T1 at the common speed carrying the load
        mt = sized_motors(m.replace(**{path: f2}))[1]
        w = brentq(lambda w: net(mot1, e1, w) + net(mt, e2, w) - load, 0.8 * w0, 1.2 * w0)
        return net(mt, e2, w) - net(mot1, e1, w)

    for frac, locks in ((0.9, True), (1.2, False)):
        for edge, side in ((lo, (f0 - 1.5, f0)), (hi, (f0, f0 + 1.5))):
            f2 = brentq(lambda f, t=frac * edge: excess(f) - t, *side)
            run = simulate_machine(m.replace(**{path: f2}), t_end=10.0)
            (lock,) = run.phase_locks(6.0, 10.0)
            assert lock.locked == locks, (frac, edge, f2, lock)
            if locks:
                w = run.mean_speeds(6.0, 10.0)
                assert np.ptp(w) < 1e-3 * w0


def test_a_duplicate_name_is_one_line_naming_what_holds_it():
    from vibrosync.errors import ParameterError
    from vibrosync.machines import Exciter

    ex = Exciter("e", "box", at=(0.0, 0.0), mass=1.0, radius=0.05)
    with pytest.raises(ParameterError, match="already used by an exciter") as err:
        Machine((Body("box", 1.0, 1.0),), (), (ex, ex))
    assert "\n" not in str(err.value)


def test_response_point_of_the_rocking_co_rotating_pair(cli):
    # co-rotating-pair: anti-phase, the forces cancel and leave the couple C = 2 l m r W^2
    # (l = 0.5 m).  The box rocks by Psi = C / (J_O W^2 (1 - (w_psi/W)^2)) (one degree of
    # freedom, its rocking mode w_psi from modes --machine), so a point at distance rho
    # from the centre of mass moves 2 Psi rho peak to peak while the centre stays (almost)
    # still.  Tolerance 1 %: the springs below the centre of mass couple a little sway in
    # (the centre's own stroke is 0.5 % of the corner's).
    import math

    path = EXAMPLES / "co-rotating-pair.toml"
    res = cli("response", "--machine", path, "--point", "corner=box:1.2,-0.5", "--point",
              "feed=box:-1.2,0.3", "--json")
    assert res.exit_code == 0, res.output + res.stderr
    pts = json.loads(res.stdout)["points"]
    modes = json.loads(cli("modes", "--machine", path, "--json").stdout)
    from vibrosync.machines import load_machine

    m = load_machine(path)
    (tot,) = m.totals()
    W, mr = m.speed, m.exciters[0].static_moment
    w_psi = max(modes["frequencies"])  # the rocking mode (shape: psi component 1)
    psi = 2 * 0.5 * mr / (tot.inertia * (1 - (w_psi / W) ** 2))
    for label, (x, y) in (("corner", (1.2, -0.5)), ("feed", (-1.2, 0.3))):
        assert pts[label]["point"] == [x, y]
        assert pts[label]["stroke"] == pytest.approx(2 * psi * math.hypot(x, y), rel=0.01)
    assert pts["box"]["stroke"] < 0.01 * pts["corner"]["stroke"]
    bad = cli("response", "--machine", path, "--point", "p=deck:0,0")
    assert bad.exit_code == 2 and "no such body" in bad.stderr
    bad = cli("sync", "--machine", path, "--point", "p=box:0,0")
    assert bad.exit_code == 2 and "--point" in bad.stderr


@pytest.mark.slow
def test_simulate_warns_when_the_kick_has_not_died_out_in_the_window(cli):
    # three-exciters: the default pi/2 kick at 20 s excites a slow phase swing of the
    # balanced state; over 35-40 s (the digest's window) the box still moves 1.2 mm
    # against 0.01 mm once settled (measured), so the digest's stroke is the transient's.
    # The run says so; 20 s later the transient is gone and the warning with it.
    path = EXAMPLES / "three-exciters.toml"
    d = json.loads(cli("simulate", "--machine", path, "--json").stdout)
    assert any("box's path has not settled" in w for w in d["warnings"])
    d = json.loads(cli("simulate", "--machine", path, "--t-end", "60", "--json").stdout)
    assert not any("not settled" in w for w in d["warnings"])
    assert d["paths"]["box"]["stroke"] < 1e-4
