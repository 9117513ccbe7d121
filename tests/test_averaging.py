"""Numerical averaging of the full model (vibrosync.averaging) against its own invariants,
the time simulation, and the closed form of Hou et al. 2025, Section 5 (Eq. 20-27).

Machines used here
------------------
* ``_small_eps``: the closed form's own limit.  EB masses scaled by s (mo1 -> s mo1, a21
  fixed, so eps = mo1/M2 -> 0), no body damping (Eq. 10 is undamped), no gravity (the
  eccentric weight is absent from the coupling of Eq. 20), shaft friction f_i = 0.01 Jo_i
  and soft Kloss motors (synchronous speed 3 times the running speed), so that the rotors'
  speed ripple is damped at a rate (about 0.01 1/s) negligible next to its frequency 2 wm,
  as the expansion of Eq. 16-19 assumes (constant motor torque over a period).
* ``_realistic``: the fig8 / fig9 presets with the Table 2 Kloss motors sized to the load
  (vibrosync.simulation.default_motors) and a motor rotor inertia jo1 = jo2 = 0.02 kg*m^2
  (not given by the paper).  With the bare blocks (jo = 0) the fig8 rotor-1 speed ripple is
  about 12 % and the fig9 motor 1 stalls in the simulator; with 0.02 kg*m^2 both run at
  their rated speeds and the phase dynamics settle within the simulated time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrosync.analysis import averaging as av
from vibrosync.machine.motors import IdealDrive, KlossMotor
from vibrosync.theory.params import preset
from vibrosync.theory.synchronization import sync_coefficients

TWO_PI = 2.0 * math.pi


def _wrap(a: float) -> float:
    """Angle difference wrapped to (-pi, pi]."""
    return float(np.angle(np.exp(1j * a)))


def _small_eps(name: str, s: float):
    p0 = preset(name)
    mo = float(p0.mo1) * s
    jo = mo * float(p0.r) ** 2
    p = p0.replace(mo1=mo, f1=0.01 * jo, f2=0.01 * jo * float(p0.a21), fx1=0.0, fy1=0.0,
                   fpsi1=0.0, fx2=0.0, fy2=0.0, fpsi2=0.0, g=0.0)
    w = float(p.wm)
    load = av.mechanical_coupling(p, [0.0, math.pi], w).torque.mean(axis=0)
    motors = tuple(
        KlossMotor(f_supply=3.0 * wi * 2 / TWO_PI, pole_pairs=2,
                   rated_speed_rpm=wi * 60.0 / TWO_PI, rated_torque=float(load[i]),
                   breakdown_ratio=2.5)
        for i, wi in enumerate((w, 3.0 * w))
    )
    return p, motors


def _no_motor_rotor(motors):
    """The motors with rotor_inertia = 0: the rotor inertia is the params' jo alone (the
    model these comparisons were measured on; the default motors add a catalogue rotor)."""
    import dataclasses

    return tuple(dataclasses.replace(m, rotor_inertia=0.0) for m in motors)


def _realistic(name: str):
    from vibrosync.simulation import default_motors

    p = preset(name, jo1=0.02, jo2=0.02)
    return p, _no_motor_rotor(default_motors(p, "kloss"))


THETAS = np.linspace(0.0, TWO_PI, 12, endpoint=False)


@pytest.fixture(scope="module")
def small_eps_results():
    out = {}
    for name in ("fig8", "fig9"):
        for s in (1e-3, 1e-4):
            p, m = _small_eps(name, s)
            out[name, s] = (p, av.averaged_phase_dynamics(p, motors=m, thetas=THETAS))
    return out


@pytest.fixture(scope="module")
def realistic_results():
    out = {}
    for name in ("fig8", "fig9"):
        p, m = _realistic(name)
        out[name] = (p, m, av.averaged_phase_dynamics(p, motors=m, thetas=np.linspace(
            0.0, TWO_PI, 18, endpoint=False)))
    return out


# ---------------------------------------------------------------------- the orbits
def test_periodic_orbit_returns_to_itself_with_an_independent_integrator(realistic_results):
    # The orbit found by Newton on the fixed-step (256 steps of the 8th-order DOP853
    # tableau) period map, integrated once more by an adaptive solve_ivp DOP853 at rtol
    # 1e-12, must come back to itself: 1e-8 relative is the target of the brief; what
    # remains is the fixed-step truncation error (measured about 1e-11 here).
    for name in ("fig8", "fig9"):
        p, m, res = realistic_results[name]
        assert res.converged.all()
        orbit = res.orbits[3]
        err = av.orbit_return_error(p, orbit, motors=m)
        assert err < 1e-8, (name, err)
        assert orbit.residual < av.NEWTON_TOL


def test_orbit_phases_and_period_are_as_imposed(realistic_results):
    p, m, res = realistic_results["fig8"]
    o = res.orbits[5]
    assert o.state[6] == 0.0 and o.state[7] == pytest.approx(-o.theta, abs=0)
    # the mean speeds: rotor 1 below motor 1's synchronous speed 2 pi 15.8323 / 2 = 49.74
    # rad/s (Table 2) and within 3 % of it (its load depends on theta near fig8's psi
    # resonance); rotor 2 exactly 3 times faster on average
    assert 0.97 * 49.74 < o.omega1 < 49.74
    assert res.omega[1] == pytest.approx(3.0 * res.omega[0], rel=1e-12)


def test_continuation_from_a_neighbour_equals_a_fresh_start(realistic_results):
    # Two independent routes to the orbit at the same theta (continuation in theta from
    # the neighbour, or the inertia homotopy from constant speeds) give the same orbit.
    p, m, res = realistic_results["fig9"]
    fresh = av.periodic_orbit(p, motors=m, theta=float(res.thetas[7]))
    assert fresh.converged
    assert fresh.f_supply2 == pytest.approx(res.f_supply2[7], abs=1e-9)  # Hz
    assert fresh.period == pytest.approx(res.period[7], rel=1e-10)


# ---------------------------------------------------------------------- mechanical only
def test_mechanical_coupling_nearly_vanishes_at_3_to_1(realistic_results):
    # MODEL.md: with the rotors at exactly constant speed the 3:1 coupling is third order,
    # 1e-4 - 1e-3 N*m at the paper's point; with the motors in the loop the speed ripple
    # gives a coupling orders of magnitude larger.
    p0 = preset("fig8")
    mc = av.mechanical_coupling(p0, THETAS)
    assert mc.converged.all()
    assert 1e-5 < mc.amplitude[1] < 3e-3  # N*m
    assert 1e-5 < mc.amplitude[0] < 3e-3
    # the mean load on rotor 1 (friction f1 wm = 2.46 N*m plus the vibration load near
    # the psi resonance); theta-independent to 1e-3 relative
    assert np.ptp(mc.torque[:, 0]) < 1e-3 * mc.torque[:, 0].mean()
    p, m, res = realistic_results["fig8"]
    mc_r = av.mechanical_coupling(p, THETAS, res.omega)
    assert res.torque_amplitude > 50.0 * mc_r.amplitude[1]


def test_mechanical_coupling_is_third_order_in_the_eb_mass():
    # Third order in eps = mo1/M2 for a torque that itself carries mo r^2: amplitude
    # proportional to mo1^4.  Scaling mo1 by 0.1 must divide it by about 1e4 (factor 2
    # allowed for the O(eps) corrections at the full mass).
    p0 = preset("fig9", fx1=0.0, fy1=0.0, fpsi1=0.0, fx2=0.0, fy2=0.0, fpsi2=0.0)
    a_full = av.mechanical_coupling(p0, THETAS).amplitude[1]
    a_small = av.mechanical_coupling(p0.replace(mo1=0.3), THETAS).amplitude[1]
    assert 0.5e-4 < a_small / a_full < 2e-4


def test_linearized_rotation_changes_the_mechanical_coupling_only_slightly():
    p0 = preset("fig9")
    a_exact = av.mechanical_coupling(p0, THETAS).amplitude[1]
    a_lin = av.mechanical_coupling(p0, THETAS, exact_rotation=False).amplitude[1]
    assert a_lin == pytest.approx(a_exact, rel=0.5)


# ---------------------------------------------------------------------- small-eps limit
def _limit(res_pair):
    """Richardson extrapolation to eps = 0 of theta_c from s = 1e-3 and 1e-4 (the
    correction is O(eps): measured distances to the limit 2.3e-2, 2.8e-3, 7.6e-4 at
    s = 1e-3, 1e-4, 1e-5 for fig8)."""
    a, b = res_pair
    return b + _wrap(b - a) / 9.0


@pytest.mark.parametrize("name", ["fig8", "fig9"])
def test_small_eps_limit_exists(small_eps_results, name):
    # The balanced-motor SPD of the averaged full model converges as eps -> 0 (s = 1e-3
    # and 1e-4, eps = 3.3e-5 and 3.3e-6): the two differ by O(eps) only (measured 2e-2
    # rad for fig8, whose EB1 runs 2 % from a psi natural frequency, 1e-4 for fig9).
    th = [small_eps_results[name, s][1].theta_center for s in (1e-3, 1e-4)]
    assert abs(_wrap(th[0] - th[1])) < 5e-2
    # the coupling scales as eps^2 Jo2 wm^2 (a torque amplitude proportional to s^3),
    # one order lower than the eps^3 of Eq. 20-21
    amp = [small_eps_results[name, s][1].torque_amplitude for s in (1e-3, 1e-4)]
    assert amp[1] / amp[0] == pytest.approx(1e-3, rel=0.1)


def test_small_eps_fig8_zero_is_a_zero_of_the_consistent_closed_form(small_eps_results):
    # fig8 (H1 > 0), 'paper' mount: the eps -> 0 limit of the averaged model's balanced
    # state is 4.1494 rad; the consistent convention of Eq. 20-22 (J1/J2 in mu_psi21,
    # atan2) has its zeros at 1.0083 and 4.1499 (Eq. 20 at the orbit's speed) -- the
    # second one agrees to 5e-4 rad (the paper convention's 4.0361 does not).  Eq. 27
    # calls that zero the unstable one; the averaged model has it on the falling
    # branch (stable), see the xfail below.
    p, res = small_eps_results["fig8", 1e-4]
    lim = _limit([small_eps_results["fig8", s][1].theta_center for s in (1e-3, 1e-4)])
    sc = sync_coefficients(p.replace(wm=res.omega[0]), convention="consistent")
    assert abs(_wrap(lim - float(sc.theta_unstable))) < 1e-3
    sp = sync_coefficients(p.replace(wm=res.omega[0]), convention="paper")
    assert min(abs(_wrap(lim - float(z))) for z in sp.theta_zeros) > 0.1


# Measured limits (Richardson from s = 1e-3, 1e-4; 'paper' mount): fig8 theta_c = 4.1494
# rad, fig9 6.0963 rad.  Eq. 20-22 with Eq. 27 (stable zero): fig8 0.8945 (paper
# convention) / 1.0083 (consistent), fig9 3.3345 / 0.4314; the other zeros 4.0361 / 4.1499
# and 0.1929 / 3.5730.  fig9's phase is insensitive to J1 (J1 = 30 -> 40: 6.0963 ->
# 6.0962 at s = 1e-3) where mu_psi21 of Eq. 22 moves the closed form by 0.14 rad, and
# sensitive to M1 (45: 0.5142); with the 'eq1' mount fig9 gives +0.1870 (paper-convention
# zero 0.1929).  So in this limit the closed form locates fig8's zero (consistent
# convention) but labels it unstable, and misses fig9's.
@pytest.mark.xfail(strict=True, reason=(
    "Eq. 20-27 vs the averaged full model in the closed form's own limit: fig8 stable "
    "4.1494 rad (Eq. 27: 0.8945 paper / 1.0083 consistent), fig9 6.0963 (3.3345 / "
    "0.4314); see the comment above"))
@pytest.mark.parametrize("convention", ["paper", "consistent"])
@pytest.mark.parametrize("name", ["fig8", "fig9"])
def test_small_eps_spd_agrees_with_closed_form(small_eps_results, name, convention):
    p, res = small_eps_results[name, 1e-4]
    lim = _limit([small_eps_results[name, s][1].theta_center for s in (1e-3, 1e-4)])
    sc = sync_coefficients(p.replace(wm=res.omega[0]), convention=convention)
    assert abs(_wrap(lim - float(sc.theta_stable))) < 1e-3


def test_small_eps_curve_is_nearly_sinusoidal(small_eps_results):
    # Adler form f = c + h sin(theta_c - theta): in the small-eps limit the first harmonic
    # carries the curve (higher harmonics below 1 % of it at s = 1e-4; measured 1e-4 fig8,
    # 6e-4 fig9, growing again at s = 1e-5 where round-off sets in)
    for name in ("fig8", "fig9"):
        c = small_eps_results[name, 1e-4][1].fourier
        assert math.hypot(c[3], c[4]) < 1e-2 * math.hypot(c[1], c[2])


# ---------------------------------------------------------------------- Adler picture
def test_stable_states_lie_on_the_falling_branch(realistic_results):
    for name in ("fig8", "fig9"):
        _, _, res = realistic_results[name]
        lo, hi = res.locked_range
        for f in np.linspace(lo, hi, 7)[1:-1]:
            th = res.locked_theta(f)
            assert float(res.slope(th)) < 0
            assert float(res.curve(th)) == pytest.approx(f, abs=1e-9)
        assert math.isnan(res.locked_theta(hi + 1e-3))
        # the centre of the range is held at theta_c
        assert res.locked_theta(res.center) == pytest.approx(res.theta_center, abs=1e-9)


def _probe(p, motors, res, t_end=150.0):
    from vibrosync.analysis.locking import LockProbe
    from vibrosync.simulation import simulate

    k = int(np.argmin(np.abs(np.angle(np.exp(1j * (res.thetas - res.theta_center))))))
    y0 = res.orbits[k].state

    def probe(f: float) -> LockProbe:
        r = simulate(p, motors=(motors[0], av.detune(motors[1], f)), t_end=t_end,
                     initial_state=y0, sample_dt=5e-3)
        if r.status != "ok":
            return LockProbe(f, False, None, error=r.message)
        # strict drift criterion: near the edges the phase creeps at 1e-3 - 1e-2 rad/s
        # for a long time (critical slowing down), which the default 1e-2 rad/s would
        # call locked
        lk = r.lock(0.75 * t_end, t_end, drift_tol=1e-3)
        return LockProbe(f, lk.locked, lk.theta, lk.drift)

    return probe


@pytest.mark.parametrize("name", ["fig8", "fig9"])
@pytest.mark.slow
def test_predicted_locking_range_matches_simulation(realistic_results, name):
    from vibrosync.analysis.locking import bracket_lock_range

    p, m, res = realistic_results[name]
    probe = _probe(p, m, res)
    lr = bracket_lock_range(probe, res.center, 0.25 * res.half_width,
                            tolerance=0.02 * res.half_width, n_interior=2)
    hw = res.half_width
    # edges within 10 % of the half-width (the bisection tolerance is 2 %; the rest is the
    # finite simulated time near the edges)
    assert abs(lr.locked_min - res.locked_range[0]) < 0.1 * hw, (lr, res.locked_range)
    assert abs(lr.locked_max - res.locked_range[1]) < 0.1 * hw, (lr, res.locked_range)
    # inside the range the simulated locked theta is the falling-branch crossing (the
    # stable sign of the Adler picture): compare where the simulation has settled (measured
    # differences 2e-5 - 3e-3 rad; 1e-2 allowed for the phase still creeping after 150 s)
    inner = [q for q in lr.points if q.locked and abs(q.delta - res.center) < 0.6 * hw]
    assert len(inner) >= 2
    for q in inner:
        assert abs(_wrap(q.theta - res.locked_theta(q.delta))) < 0.01, q


@pytest.mark.slow
def test_table2_motors_fig8_locked_state_is_stable_and_held_by_the_simulator():
    # The bare eccentric blocks (jo = 0) with the Table 2 Kloss motors sized to the load
    # (vibrosync.simulation.default_motors): motor 2's own supply 47.5006 Hz lies inside
    # the predicted range, the falling crossing is a periodic orbit of the full model
    # whose nontrivial Floquet multipliers lie inside the unit circle (measured 0.992),
    # and the simulator started on it stays locked there (measured theta 5.1432 rad both).
    # (Started from rest with spinning rotors the same machine reaches a different,
    # drifting state: two attractors coexist.)
    from vibrosync.simulation import default_motors, simulate

    p = preset("fig8")
    m = _no_motor_rotor(default_motors(p, "kloss"))
    res = av.averaged_phase_dynamics(p, motors=m, thetas=np.linspace(0.0, TWO_PI, 24,
                                                                     endpoint=False))
    # every frozen mean phase converges (with theta(0) as the parameter the family folds
    # near theta_c here: rotor 1's ripple is about 12 % of its speed)
    assert res.converged.all()
    assert res.fit_rms < 0.05 * res.half_width
    assert res.locked_range[0] < res.f_nominal < res.locked_range[1]
    assert len(res.locked_orbits) == 1 and res.locked_orbits[0].converged
    lo = res.locked_orbits[0]
    assert lo.f_supply2 == res.f_nominal
    assert res.locked_multiplier[0] < 1.0
    ev = av.floquet_multipliers(p, lo, motors=m)
    assert np.min(np.abs(ev - 1.0)) < 1e-5  # the trivial multiplier of an autonomous system
    # a stiff rotor pole (Kloss slope / bare block inertia, about -1.5e3 1/s) doubles the
    # steps per period (auto_steps); the orbit still returns to itself within 1e-8
    assert av.auto_steps(p, m) == 512
    assert av.orbit_return_error(p, lo, motors=m) < 1e-8
    sim = simulate(p, motors=m, t_end=30.0, initial_state=lo.state, sample_dt=2e-3)
    lk = sim.lock(15.0, 30.0, drift_tol=1e-4)
    assert lk.locked
    # the simulated mean phase vs the orbit's period mean: same state, two integrators
    assert abs(_wrap(lk.theta - lo.theta_mean)) < 1e-3
    # the Fourier fit's crossing lies close to it (curve with strong harmonics here)
    assert abs(_wrap(float(res.theta_stable[0]) - lo.theta_mean)) < 2e-2
    # deep in the lower part of the range (motor 2 at 44.3 Hz, rotor 1 at 45.8 rad/s): the
    # orbit is held by the simulator as well.  (A locking-range bracket with 150 s probes
    # started at theta_c stops near 45.3 Hz: the curve is almost flat at 45.0-45.3 Hz and
    # the phase creeps across that stretch for about 50 s.)
    k = int(np.argmin(np.abs(np.angle(np.exp(1j * (res.theta_mean - 1.047))))))
    o = res.orbits[k]
    assert o.converged and float(res.slope(o.theta_mean)) < 0 and o.f_supply2 < 44.5
    sim = simulate(p, motors=(m[0], av.detune(m[1], o.f_supply2)), t_end=30.0,
                   initial_state=o.state, sample_dt=2e-3)
    lk = sim.lock(15.0, 30.0, drift_tol=1e-4)
    assert lk.locked and abs(_wrap(lk.theta - o.theta_mean)) < 1e-3


# ---------------------------------------------------------------------- inputs
def test_detune_shifts_the_kloss_curve_with_the_synchronous_speed():
    m = KlossMotor(f_supply=47.5006, pole_pairs=2, rated_speed_rpm=1410.0, rated_torque=7.4)
    d = av.detune(m, 48.0)
    dw = d.synchronous_speed - m.synchronous_speed
    for w in (140.0, 147.0, 148.5):
        assert float(d.torque(w + dw)) == pytest.approx(float(m.torque(w)), rel=1e-12)
    assert av.torque_per_hz(m, 147.65) > 0


def test_invalid_inputs_raise_one_line_errors():
    p = preset("fig9")
    with pytest.raises(av.AveragingError, match="motors"):
        av.averaged_phase_dynamics(p, motors=(IdealDrive(49.0), IdealDrive(147.0)))
    with pytest.raises(av.AveragingError, match="speeds"):
        av.mechanical_coupling(p, THETAS, (49.0, 100.0))
    with pytest.raises(av.AveragingError, match="harmonics"):
        av.averaged_phase_dynamics(p, motors=_realistic("fig9")[1], thetas=[0.0, 1.0])
    with pytest.raises(ValueError, match="params"):
        av.mechanical_coupling(preset("fig9", kpsi1=np.array([4e4, 5e4])), THETAS)
