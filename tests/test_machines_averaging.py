"""Numerical averaging of any described machine (vibrosync.machines.averaging).

References
----------
* Second implementation: vibrosync.analysis.averaging (hand-written right-hand side of the
  paper's machine, its own fixed-step DOP853 loop and quadrature of the period means) on
  the paper's machine built by vibrosync.machines.paper from the same Params and motors.
* Simulation arbitrates: simulate_machine (adaptive DOP853, rtol 1e-8) on a machine that
  is not the paper's, examples/machines/two-to-one.toml (one box, exciters at 1:2): the
  locked phase difference it settles in, and whether a supply frequency just outside /
  just inside the predicted locking range locks.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from vibrosync.analysis.averaging import averaged_phase_dynamics, detune
from vibrosync.errors import AveragingError
from vibrosync.machines import load_machine, paper, simulate_machine
from vibrosync.machines.averaging import MachineAveraging, machine_averaging
from vibrosync.machines.motors import sized_motors
from vibrosync.simulation import default_motors
from vibrosync.simulation.result import LOCK_DRIFT_TOL
from vibrosync.theory.params import preset

TWO_PI = 2.0 * math.pi
TWO_TO_ONE = Path(__file__).resolve().parent.parent / "examples" / "machines" / "two-to-one.toml"
THREE_TO_ONE = TWO_TO_ONE.parent / "three-to-one.toml"


def _wrap(a: float) -> float:
    return float(np.angle(np.exp(1j * a)))


# ------------------------------------------------------------------ second implementation
@pytest.mark.parametrize("kind", ["kloss", "dq"])
def test_paper_machine_curve_equals_the_existing_averaging(kind):
    # fig9 with jo = 0.02 kg*m^2 and the Table 2 motors (Kloss: without their own rotor,
    # the machine of tests/test_averaging.py's realistic cases; d-q: with their electrical
    # states).  The two implementations solve
    # the same equations (the generated right-hand side reproduces the hand-written one to
    # round-off) with the same 256 fixed steps per period and Newton to 1e-10 in scaled
    # units; they differ in the code that integrates (the generated module's stepper vs
    # the averaging's own stage loop) and in the quadrature of the period mean of theta
    # (trapezoidal rule on the step points vs the Runge-Kutta weights).  Measured at these
    # 5 thetas: f agrees to 1.8e-12 Hz (Kloss) / 4.3e-12 Hz (d-q), the period to 4e-15 /
    # 1.1e-14 s, theta_c to 3e-13 / 5.6e-10 rad; on a 6-point grid (Kloss) the worst point
    # differs by 1.7e-10 Hz, Newton stopping at 1e-10 scaled on either side.  The
    # tolerance 1e-8 Hz (2e-10 relative) leaves a factor 50 over that.
    p = preset("fig9", jo1=0.02, jo2=0.02)
    motors = default_motors(p, kind)
    if kind == "kloss":
        motors = tuple(dataclasses.replace(m, rotor_inertia=0.0) for m in motors)
    thetas = np.linspace(0.0, TWO_PI, 5, endpoint=False)
    ref = averaged_phase_dynamics(p, motors=motors, thetas=thetas, check_stability=False)
    new = machine_averaging(paper(p, motors=motors), motors=motors, thetas=thetas)
    assert new.exciters == ("EB1", "EB2") and new.harmonics == (1, 3)
    assert new.converged.all() and ref.converged.all()
    assert max(abs(_wrap(a - b)) for a, b in zip(ref.theta_mean, new.thetas, strict=True)) < 1e-9
    assert np.max(np.abs(new.f_supply - ref.f_supply2)) < 1e-8
    assert np.max(np.abs(new.period - ref.period)) < 1e-12
    assert new.f_nominal == ref.f_nominal
    assert abs(_wrap(new.theta_center - ref.theta_center)) < 1e-7
    assert np.allclose(new.locked_range, ref.locked_range, atol=1e-8, rtol=0)


# ------------------------------------------------------------------ simulation arbitrates
@pytest.fixture(scope="module")
def two_to_one():
    machine = load_machine(TWO_TO_ONE)
    res = machine_averaging(machine, thetas=np.linspace(0.0, TWO_PI, 24, endpoint=False))
    return machine, res


@pytest.fixture(scope="module")
def three_to_one():
    machine = load_machine(THREE_TO_ONE)
    res = machine_averaging(machine, thetas=np.linspace(0.0, TWO_PI, 24, endpoint=False))
    return machine, res


def _locked_phase(machine, f_fast: float, t_end: float = 30.0):
    """(period mean of theta = n phi_slow - phi_fast over the last 5 s, n the fast
    exciter's harmonic, its drift from a line through the means of 1 s windows, net change
    of theta over the last 10 s)."""
    slow, fast = sized_motors(machine)
    sim = simulate_machine(machine, motors=(slow, detune(fast, f_fast)), t_end=t_end,
                           sample_dt=1e-3).check()
    n = machine.exciters[1].harmonic
    th = n * sim.coordinate("slow.phi") - sim.coordinate("fast.phi")
    w = float(np.mean(sim.coordinate("slow.dphi")[sim.t >= t_end - 5.0]))
    period = TWO_PI / w
    k = int(5.0 / period)  # whole base periods: the mean carries no ripple
    sel = sim.t > t_end - k * period
    mean = float(np.mod(np.mean(th[sel]), TWO_PI))
    starts = np.arange(t_end - 5.0, t_end - 0.5, 1.0)
    means = [np.mean(th[(sim.t >= a) & (sim.t < a + 1.0)]) for a in starts]
    drift = float(np.polyfit(starts, means, 1)[0])
    last = sim.t >= t_end - 10.0
    return mean, drift, float(th[last][-1] - th[last][0])


def test_two_to_one_has_a_locking_range_holding_its_own_motor(two_to_one):
    machine, res = two_to_one
    assert isinstance(res, MachineAveraging)
    assert res.exciters == ("slow", "fast") and res.harmonics == (1, 2)
    assert res.converged.all()
    # the fit is trustworthy: its misfit is far below the range (measured 1.1e-5 Hz
    # against a half-width of 0.567 Hz)
    assert res.fit_rms < 1e-3 * res.half_width
    lo, hi = res.locked_range
    assert lo < res.f_nominal < hi
    stable = [s for s in res.locked if s.stable]
    assert len(stable) == 1 and len(res.locked) == 2
    d = res.to_dict()
    assert d["locked_range"] == [lo, hi] and d["locked"][0]["theta"] == res.locked[0].theta
    assert res.units()["f_supply"] == "Hz"


@pytest.mark.parametrize("where", ["center", "nominal"])
def test_two_to_one_locks_where_the_averaging_says(two_to_one, where):
    # Motor 'fast' at the centre of the predicted range (theta_c, the steepest branch)
    # and at its own supply (the stable crossing).  Measured |theta_sim - theta_avg|:
    # 1.7e-5 rad (centre), 5.7e-5 rad (nominal).  Tolerance 1e-3 rad: the fit's error (misfit
    # 1.1e-5 Hz over |f'| >= 0.15 Hz/rad: 7e-5 rad), the state still relaxing at the end of
    # the 30 s run (drift < 1e-4 rad/s), and the Adler picture's assumption of speeds
    # relaxing faster than theta, each well below it.
    machine, res = two_to_one
    f = res.center if where == "center" else res.f_nominal
    predicted = res.locked_theta(f)
    if where == "center":
        assert abs(_wrap(predicted - res.theta_center)) < 1e-9
    else:
        assert abs(_wrap(predicted - next(s.theta for s in res.locked if s.stable))) < 1e-9
    mean, drift, _ = _locked_phase(machine, f)
    assert abs(drift) < LOCK_DRIFT_TOL
    assert abs(_wrap(mean - predicted)) < 1e-3


@pytest.mark.parametrize("edge", ["low", "high"])
@pytest.mark.parametrize("side", ["inside", "outside"])
def test_two_to_one_locks_inside_the_range_and_slips_outside(two_to_one, edge, side):
    # 10 % of the half-width inside / outside each edge of the predicted range.  Outside,
    # theta slips (measured net change over the last 10 s: -6.1 rad above the range,
    # +8.6 rad below); inside it locks at the predicted phase (measured within 3.2e-5 rad).
    machine, res = two_to_one
    lo, hi = res.locked_range
    sign = 1.0 if side == "outside" else -1.0
    f = hi + sign * 0.1 * res.half_width if edge == "high" else lo - sign * 0.1 * res.half_width
    mean, drift, change = _locked_phase(machine, f)
    if side == "outside":
        assert math.isnan(res.locked_theta(f))
        assert abs(change) > math.pi
    else:
        assert abs(drift) < LOCK_DRIFT_TOL and abs(change) < 0.5
        assert abs(_wrap(mean - res.locked_theta(f))) < 1e-3


def test_three_to_one_off_the_paper_locks_only_inside_the_averaged_range(three_to_one):
    # The paper's 1:3 ratio on one box (examples/machines/three-to-one.toml).  The
    # averaging's range (measured 94.3599 - 95.9041 Hz, fit misfit 4e-7 Hz) does not hold
    # the sized fast motor (97.01 Hz): as given the pair slips.  Detuned to the centre of
    # the range and 10 % of the half-width inside each edge, the simulation locks at the
    # predicted theta (measured within 1.7e-5, 2.7e-5, 1.9e-6 rad; tolerance 1e-3 rad as
    # for two-to-one); 10 % outside each edge, theta slips (measured +-12 rad over the
    # last 10 s).
    machine, res = three_to_one
    assert res.harmonics == (1, 3) and res.converged.all()
    assert res.fit_rms < 1e-3 * res.half_width
    lo, hi = res.locked_range
    assert not lo < res.f_nominal < hi and res.locked == ()
    hw = res.half_width
    for f in (res.center, lo + 0.1 * hw, hi - 0.1 * hw):
        mean, drift, change = _locked_phase(machine, f)
        assert abs(drift) < LOCK_DRIFT_TOL and abs(change) < 0.5
        assert abs(_wrap(mean - res.locked_theta(f))) < 1e-3
    for f in (lo - 0.1 * hw, hi + 0.1 * hw):
        assert math.isnan(res.locked_theta(f))
        assert abs(_locked_phase(machine, f)[2]) > math.pi


def test_three_to_one_as_given_reports_the_slipping_phase(cli):
    # simulate --machine on the file as it is: the 1:3 pair is reported with its theta
    # = 3 phi(slow) - phi(fast) (the averaging's), not locked, and the command warns.
    import json

    r = cli("simulate", "--machine", THREE_TO_ONE, "--t-end", "10", "--json")
    assert r.exit_code == 0, r.output + r.stderr
    d = json.loads(r.stdout)
    (lock,) = d["phase_differences"]
    assert lock["definition"] == "3 phi(slow) - phi(fast)" and lock["weights"] == [-1, 3]
    assert not lock["locked"] and abs(lock["drift"]) > 1.0  # measured -5.7 rad/s
    assert any("fast is not locked to slow" in w for w in d["warnings"])


@pytest.mark.parametrize("example", ["two_to_one", "three_to_one"])
def test_simulated_locking_range_at_two_harmonics_matches_the_averaging(example, request):
    # lock-range by simulation (analysis.machine_locking: probes of 30 s judged on theta =
    # n phi_slow - phi_fast over the last 10 s) against the averaging's range, an
    # independent computation (periodic orbits, no transient).  Measured edge gaps:
    # two-to-one 1.6e-3 / 2.8e-3 Hz, three-to-one 1.6e-3 / 1.5e-3 Hz, against half-widths
    # of 0.567 / 0.772 Hz; the search's own resolution is 4e-4 / 6e-4 Hz, the rest a
    # probe's finite length near an edge (there the phase relaxes slowly and the last 10 s
    # still drift by up to DRIFT_TOL; with the CLI's 20 s probes the gaps grow to 1e-2 Hz).
    # Tolerance 3 % of the half-width.
    from vibrosync.analysis.machine_locking import machine_lock_range

    machine, res = request.getfixturevalue(example)
    rng = machine_lock_range(machine, "f2")
    assert rng.locked_min == pytest.approx(res.locked_range[0], abs=0.03 * res.half_width)
    assert rng.locked_max == pytest.approx(res.locked_range[1], abs=0.03 * res.half_width)
    assert rng.unlocked_below < rng.locked_min and rng.locked_max < rng.unlocked_above


def test_one_to_one_linear_screen_locks_where_the_averaging_says():
    # 1:1 (theta = phi_i - phi_j), examples/machines/linear-screen.toml with its sized
    # motors: the stable crossing at motor-2's own supply against the simulated lock
    # (simulate_machine's phase_locks: phi_2 - phi_1 = -theta, mean over whole periods).
    # Measured: averaging 4.646655 rad, simulation 4.646763 rad (1.1e-4 rad, the fit's
    # error: misfit 1.0e-4 Hz over |f'| = 0.88 Hz/rad); tolerance 1e-3 rad.  Blekhman's
    # first-order state (balanced motors, linear body response) is 4.684 rad: the same
    # state, 0.04 rad off (tolerance 0.1 rad).
    from vibrosync.machines import synchronization

    machine = load_machine(TWO_TO_ONE.parent / "linear-screen.toml")
    res = machine_averaging(machine, thetas=np.linspace(0.0, TWO_PI, 24, endpoint=False))
    assert res.converged.all() and res.harmonics == (1, 1)
    predicted = res.locked_theta(res.f_nominal)
    sim = simulate_machine(machine, t_end=20.0).check()
    (lock,) = sim.phase_locks(15.0, 20.0)
    assert lock.locked
    assert abs(_wrap(-lock.mean - predicted)) < 1e-3
    (group,) = synchronization(machine)
    (state,) = [st for st in group.states if st.stable]
    assert abs(_wrap(state.phases[0] - state.phases[1] - predicted)) < 0.1


def test_invalid_inputs_raise_one_line_errors():
    machine = load_machine(TWO_TO_ONE)
    with pytest.raises(AveragingError, match="Kloss or d-q"):
        machine_averaging(machine, motors=sized_motors(machine.replace(exciters=tuple(
            dataclasses.replace(e, motor="ideal") for e in machine.exciters))))
    with pytest.raises(AveragingError, match="exactly two exciters"):
        machine_averaging(machine.replace(exciters=machine.exciters[:1]))
    with pytest.raises(AveragingError, match="harmonics"):
        machine_averaging(machine, thetas=[0.0, 1.0])


def test_sync_of_a_machine_file_at_two_harmonics_prints_the_averaging(cli, two_to_one):
    import json

    _, res = two_to_one
    r = cli("sync", "--machine", TWO_TO_ONE, "--json")
    assert r.exit_code == 0, r.output + r.stderr
    d = json.loads(r.stdout)
    assert d["groups"] == []  # no two exciters share a harmonic: no first-order coupling
    a = d["averaging"]
    assert a["exciters"] == ["slow", "fast"] and a["harmonics"] == [1, 2]
    assert a["locked_range"] == pytest.approx(list(res.locked_range), abs=1e-9)
    assert [s["stable"] for s in a["locked"]] == [s.stable for s in res.locked]
    t = cli("sync", "--machine", TWO_TO_ONE)
    assert t.exit_code == 0 and "2 phi(slow) - phi(fast)" in t.stdout
    assert "lock 2 (stable)" in t.stdout
