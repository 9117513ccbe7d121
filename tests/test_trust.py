"""Simulator verdicts that mean what they say (stall, lock, motor data).

Regression cases: each was reported wrong by the simulator before these rules (a one-step
stall test, a lock test that accepted a creeping phase, motors without rotors of their own).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import vibrosync.simulation as S
from vibrosync import preset
from vibrosync.machine import motors as M
from vibrosync.machine.dynamics import STATE_NAMES
from vibrosync.machine.sizing import rotor_load

#: centre of fig9's simulated locking range of motor 2's supply with the default Kloss
#: motors (`vibrosync lock-range --preset fig9 --json`: 47.072-47.406 Hz, centre 47.239 Hz)
FIG9_CENTRE_F2 = 47.239


# ---------------------------------------------------------------------- stalls
@pytest.mark.slow
def test_kick_dip_is_not_a_stall_and_both_backends_agree():
    # fig8 with the pi/2 kick at 0.5 s: rotor 1's speed dips after the kick (with the bare
    # blocks it went below zero and the old one-step test ended the run "stalled").  Both
    # backends run it to the end and agree on the solution (SciPy: solve_ivp DOP853 on the
    # SymPy equations; rtol 1e-10 makes both accurate to far below the 1e-6 rad asserted).
    p = preset("fig8")
    kick = (S.Kick(t=0.5),)
    a = S.simulate(p, t_end=1.2, events=kick, rtol=1e-10, atol=1e-12)
    b = S.simulate(p, t_end=1.2, events=kick, rtol=1e-10, atol=1e-12, backend="scipy")
    assert a.status == b.status == "ok"
    assert abs(float(a.data.theta[-1]) - float(b.data.theta[-1])) < 1e-6


@pytest.mark.slow
def test_real_stall_is_reported_by_both_backends_with_its_start():
    # Rated torques of 0.5 N*m (breakdown 1.25 N*m) cannot carry the 6.4 / 7.5 N*m load: a
    # sustained stall.  Both backends report it, starting at the same window within one
    # window length (5 synchronous periods: 0.63 s for motor 1, 0.21 s for motor 2).
    p = preset("fig8")
    motors = M.table2_motors(p, kind="kloss", rated_torque=(0.5, 0.5))
    y0 = S.linear_steady_state(p, (49.2, 147.6))
    a = S.simulate(p, motors=motors, t_end=2.0, initial_state=y0)
    b = S.simulate(p, motors=motors, t_end=2.0, initial_state=y0, backend="scipy")
    assert a.status == b.status == "stalled"
    assert a.message.split(":")[0] == b.message.split(":")[0]  # the same motor
    window = S.STALL_PERIODS * 2 * math.pi / motors[1].synchronous_speed
    assert abs(a.t_fail - b.t_fail) <= window + 1e-9
    # the data run up to the detection, which follows the start by at least one window
    assert a.t_end >= a.t_fail + window - 2e-3


@pytest.mark.parametrize("name", ["n1", "n2"])
def test_frequency_ratio_presets_start_with_breakdown_ratio_2_5(name):
    # n1 and n2 with the default breakdown ratio 2.5 ended "stalled" at 0.06-0.22 s under
    # the old rule while their rotors only dipped during the start.
    p = preset(name)
    res = S.simulate(p, motors=S.default_motors(p, breakdown_ratio=2.5), t_end=4.0)
    assert res.status == "ok", res.message
    s = res.summary()
    w = s["speeds_after"]
    assert w[0] == pytest.approx(p.wm, rel=0.03) and w[1] == pytest.approx(p.n * p.wm, rel=0.03)


@pytest.mark.parametrize("name", ["fig8", "fig9"])
@pytest.mark.slow
def test_dq_motors_run_the_paper_machines_for_40_s(name):
    # With the catalogue rotor inertia the d-q defaults start both machines and run 40 s;
    # their isolated electromechanical eigenvalues lie in the left half-plane.  Whatever
    # hunting remains in the coupled machine is reported, consistently with its swing.
    p = preset(name)
    motors = S.default_motors(p, "dq")
    assert all(m.rotor_inertia > 0 for m in motors)
    assert not any(st.hunting for st in S.motor_stability(p, motors))
    res = S.simulate(p, motors=motors, t_end=40.0, events=(S.paper_kick(),))
    assert res.status == "ok", res.message
    s = res.summary()
    for w in ("before", "after"):
        for i in range(2):
            flag = s[f"speed_swing_{w}"][i] > S.HUNTING_SWING * s[f"speeds_{w}"][i]
            assert s[f"hunting_{w}"][i] == flag


# ---------------------------------------------------------------------- lock states
def _synthetic(theta: np.ndarray, t: np.ndarray) -> S.SimulationResult:
    import xarray as xr

    data = xr.Dataset({"theta": ("t", theta), "dphi1": ("t", np.full_like(t, 49.0))},
                      coords={"t": t})
    stats = S.SolverStats(0, 0, 0, 0, 0.0, "compiled", 1)
    return S.SimulationResult(data, stats, "ok", "", None, preset("fig8"), (), (), {})


def test_exponential_approach_is_settling_with_its_relaxation_time():
    # theta = 1 + 0.5 exp(-t / 20): bounded, still moving at 2e-3 .. 6e-3 rad/s over
    # [20, 30] s -> "settling"; the halves' drifts give tau = 20 s exactly (an exponential),
    # and the run length needed for the drift to fall below LOCK_DRIFT_TOL follows.
    t = np.linspace(0.0, 30.0, 30001)
    r = _synthetic(1.0 + 0.5 * np.exp(-t / 20.0), t)
    lk = r.lock(20.0, 30.0)
    assert lk.state == "settling" and not lk.locked and lk.theta is None
    assert lk.relaxation_time == pytest.approx(20.0, rel=1e-3)
    need = 20.0 * math.log(0.5 / 20.0 / S.LOCK_DRIFT_TOL)  # |drift(t)| = tol
    assert lk.t_needed == pytest.approx(need, rel=2e-3)
    late = r.lock(25.0, 30.0, drift_tol=1e-2)  # a looser bound calls the same data locked
    assert late.locked
    # a steady slip is drifting, a settled phase locked
    assert _synthetic(0.05 * t, t).lock(20.0, 30.0).state == "drifting"
    assert _synthetic(np.full_like(t, 2.0), t).lock(20.0, 30.0).state == "locked"


def test_weak_restoring_torque_is_not_called_locked_after_the_kick(wrap):
    # fig9, d-q motors, jo1 = jo2 = 0.02: before the kick theta creeps (6.25 -> 5.63 rad over
    # 150 s without a kick, relaxation time about 100 s); after the kick it sits near 4.59
    # rad, far from where it was.  Neither window may be called locked at 40 s.
    p = preset("fig9", jo1=0.02, jo2=0.02)
    res = S.simulate(p, motors="dq", t_end=40.0, events=(S.paper_kick(),))
    s = res.summary()
    assert s["state_before"] == "settling" and s["t_needed_before"] > 40.0
    if s["locked_after"]:
        assert abs(wrap(s["theta_after"] - res.lock(*res.windows()[0]).theta_mean)) <= 0.05
    assert s["state_after"] in ("settling", "moved")


@pytest.mark.slow
def test_paper_phenomenon_at_the_centre_of_the_locking_range(wrap):
    # fig9 with motor 2 at the centre of its locking range: locked before the kick, knocked
    # off by it, and back at the same phase difference (within RETURN_TOL = 0.05 rad) once
    # it has relaxed; at 40 s the summary says it is still settling and how long to run.
    p = preset("fig9")
    motors = M.apply_motor_overrides(S.default_motors(p), {"motor2.f_supply": FIG9_CENTRE_F2})
    long = S.simulate(p, motors=motors, t_end=60.0, events=(S.paper_kick(),)).summary()
    assert long["locked_before"] and long["locked_after"] and long["returned"]
    assert abs(wrap(long["theta_after"] - long["theta_before"])) < 0.05
    # the closed form in the consistent convention (Eq. 27 with atan2, J1/J2) is 0.4314 rad
    assert long["theta_before"] == pytest.approx(0.431, abs=0.05)
    short = S.simulate(p, motors=motors, t_end=40.0, events=(S.paper_kick(),)).summary()
    assert short["state_after"] == "settling"
    assert 40.0 < short["t_needed_after"] < 60.0


# ---------------------------------------------------------------------- motor data
def test_catalogue_rotor_inertia_scaling():
    # the two catalogue points of the scaling (docs/MODEL.md): 1 kW -> 0.003, 7.5 kW ->
    # 0.03 kg*m^2 for 4-pole motors; P50 = Tr 2 pi 50 / p
    torque = lambda kw: kw * 1e3 / (2 * math.pi * 50 / 2)  # noqa: E731
    assert M.catalogue_rotor_inertia(torque(1.0)) == pytest.approx(0.003, rel=1e-12)
    assert M.catalogue_rotor_inertia(torque(7.5)) == pytest.approx(0.03, rel=1e-12)
    kl = M.KlossMotor(rated_torque=6.42)
    assert math.isnan(kl.rotor_inertia) and kl.inertia == M.catalogue_rotor_inertia(6.42)
    assert M.KlossMotor(rated_torque=6.42, rotor_inertia=0.0).inertia == 0.0
    dq = M.DQMotor.from_rated(rated_torque=6.42)
    assert dq.rotor_inertia == pytest.approx(M.catalogue_rotor_inertia(6.42), rel=1e-12)
    with pytest.raises(M.MotorParameterError, match=r"rotor_inertia = -1.*kg\*m\^2"):
        M.KlossMotor(rotor_inertia=-1.0)


def test_motor_inertia_enters_the_rotor_equation_as_jo():
    # the simulator adds the motor rotor to jo_i: the same run as a bare-rotor motor on
    # params with jo_i raised by the motor inertia, bit for bit
    p = preset("fig8")
    m = S.default_motors(p)
    bare = tuple(M.replace_motor_field(x, "rotor_inertia", 0.0) for x in m)
    a = S.simulate(p, motors=m, t_end=1.0)
    b = S.simulate(p.replace(jo1=m[0].inertia, jo2=m[1].inertia), motors=bare, t_end=1.0,
                   initial_state=a.data.isel(t=0)[list(STATE_NAMES)].to_array().values)
    np.testing.assert_array_equal(a.data.theta.values, b.data.theta.values)


def test_kloss_stability_eigenvalue_and_dq_hunting_of_a_bare_rotor():
    p = preset("fig8")
    m = S.default_motors(p)
    st = S.motor_stability(p, m)
    w = st[0].omega
    h = 1e-4 * w
    load = (rotor_load(p, 0, w + h) - rotor_load(p, 0, w - h)) / (2 * h)
    J = p.Jo1 + m[0].inertia
    assert st[0].eigenvalues[0].real == pytest.approx((m[0].torque_slope(w) - load) / J,
                                                       rel=1e-9)
    # d-q: the five eigenvalues of the motor-rotor linearization at the same point
    dq = S.default_motors(p, "dq")
    st = S.motor_stability(p, dq)[0]
    ev = dq[0].electromechanical_eigenvalues(st.omega, p.Jo1 + dq[0].inertia,
                                             load_slope=_load_slope(p, st.omega))
    np.testing.assert_allclose(np.sort_complex(np.array(st.eigenvalues)), np.sort_complex(ev),
                               rtol=1e-6)
    # vibrator 1 as a d-q motor of 7 N*m on the bare block (Jo = 0.0075 kg*m^2, no motor
    # rotor) under friction alone (0.05 N*m*s/rad) hunts: the motors module documents the
    # band 5.7-13 N*m (measured real part +1.93 1/s); with the catalogue rotor of that
    # torque (0.0033 kg*m^2) added it is damped (-0.93 1/s)
    bare = M.DQMotor.from_rated(rated_torque=7.0, rotor_inertia=0.0)
    w = M.operating_point(bare, 7.0).omega
    assert bare.electromechanical_eigenvalues(w, 0.0075, load_slope=0.05)[0].real > 0
    heavy = M.DQMotor.from_rated(rated_torque=7.0)
    assert heavy.electromechanical_eigenvalues(
        w, 0.0075 + heavy.rotor_inertia, load_slope=0.05)[0].real < 0


def _load_slope(p, w):
    h = 1e-4 * w
    return (rotor_load(p, 0, w + h) - rotor_load(p, 0, w - h)) / (2 * h)


def test_wm_is_the_operating_speed(cli):
    # wm = 45 rad/s: both supplies scaled by 45/49.23 at constant V/f; the rotors run within
    # 2 % of 45 and 135 rad/s (measured 44.88, 134.54)
    result = cli("simulate", "--preset", "fig8", "--set", "wm=45", "--json")
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["speeds_before"][0] == pytest.approx(45.0, rel=0.02)
    assert data["speeds_before"][1] == pytest.approx(135.0, rel=0.02)
    assert data["motors"][0]["f_supply"] == pytest.approx(15.8323 * 45 / 49.23, rel=1e-12)
    # the presets keep Table 2's supplies exactly; an explicit f_supply wins over the rule
    assert S.default_motors(preset("fig8"))[1].f_supply == 47.5006
    result = cli("simulate", "--preset", "fig8", "--set", "wm=45", "--set",
                 "motor2.f_supply=47.5006", "--t-end", "1", "--json")
    assert json.loads(result.stdout)["motors"][1]["f_supply"] == 47.5006


def test_motor_table_in_a_parameter_file_equals_set(tmp_path, cli):
    cfg = tmp_path / "fig9c.toml"
    cfg.write_text(f'preset = "fig9"\n[motor2]\nf_supply = {FIG9_CENTRE_F2}\n')
    a = cli("simulate", "--config", str(cfg), "--t-end", "6", "--kick", "3:pi/2", "--json")
    b = cli("simulate", "--preset", "fig9", "--set", f"motor2.f_supply={FIG9_CENTRE_F2}",
            "--t-end", "6", "--kick", "3:pi/2", "--json")
    assert a.exit_code == b.exit_code == 0
    da, db = json.loads(a.stdout), json.loads(b.stdout)
    assert da["motors"] == db["motors"] and da["motors"][1]["f_supply"] == FIG9_CENTRE_F2
    assert da["drift_after"] == db["drift_after"]
    # --set wins over the file
    c = cli("simulate", "--config", str(cfg), "--set", "motor2.f_supply=47.3", "--t-end", "1",
            "--json")
    assert json.loads(c.stdout)["motors"][1]["f_supply"] == 47.3


@pytest.mark.parametrize(
    "args, message",
    [
        (("--set", "motor1.nosuch=1"), "motor1.nosuch: not a field of KlossMotor"),
        (("--set", "motor1.rated_torque=-1"), "KlossMotor.rated_torque = -1.0: must be > 0 "
                                              "(unit: N*m)"),
        (("--set", "motor2.f_supply=abc"), "motor2.f_supply = 'abc'"),
        (("--set", "motor3.f_supply=47"), "unknown parameter"),
        (("--motor", "dq", "--set", "motor1.rated_torque=5"),
         "motor1.rated_torque: not a field of DQMotor"),
        (("--motor", "ideal", "--set", "motor1.f_supply=15"), "ideal drives take no motor"),
    ],
)
def test_bad_motor_input_is_one_line_exit_2(args, message, cli):
    result = cli("simulate", "--t-end", "0.5", *args)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


@pytest.mark.parametrize(
    "table, message",
    [
        ('[motor2]\nf_supply = "fast"\n', "motor2.f_supply = 'fast': expected a number"),
        ("[motor2]\nf_supply = true\n", "motor2.f_supply = True: expected a number"),
        ("motor2 = 3\n", "expected a table [motor2]"),
        ("[motor1]\nbreakdown_ratio = 0.5\n", "breakdown_ratio = 0.5: must be > 1"),
    ],
)
def test_bad_motor_table_is_one_line_exit_2(tmp_path, table, message, cli):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(table)
    result = cli("simulate", "--config", str(cfg), "--t-end", "0.5")
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


def test_closed_form_commands_refuse_motor_sets(cli):
    result = cli("sync", "--set", "motor2.f_supply=47.2")
    assert result.exit_code == 2 and "motor data apply to simulate" in result.stderr
