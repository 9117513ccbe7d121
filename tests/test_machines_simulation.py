"""Simulation of any machine (vibrosync.machines.simulate) against today's simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibrosync as vs
from vibrosync.errors import ParameterError
from vibrosync.machines import paper
from vibrosync.machines.simulate import MachineKick, simulate_machine
from vibrosync.simulation import Kick, paper_kick, simulate


def _theta(run, n=3):
    return n * run.coordinate("EB1.phi") - run.coordinate("EB2.phi")


@pytest.mark.slow
def test_paper_machine_reproduces_the_fig8_run():
    # The paper machine's run by vibrosync.simulation.simulate (hand-written right-hand
    # side) and by the generated equations: same motors, start, stepper and options.
    # Tolerance: both runs take the one stepper of vibrosync.integrate.stepper; they differ
    # in round-off only, and the adaptive run amplifies round-off.  Measured: the start
    # states differ by up to 4.7e-15 (relative; 12 of 16 components not bit-equal: the
    # generated path sums each exciter's linear response), the accelerations at 400
    # states of the reference run by a median 4.6e-15 (relative; 1221 of 3200 bit-equal),
    # the runs take 25 829 and 25 832 steps, and theta(40 s) differs by 2.9e-9 rad.  The
    # reference run started from its own start state perturbed by 1e-15 (relative, 10
    # draws) moves by up to 3.5e-9 rad (std 1.2e-9; 4.4e-9 in 20 draws earlier), and its
    # integration error at these tolerances is 3.3e-8 rad.  1e-8 rad bounds the round-off
    # spread; 1e-9 would need the two codes to agree to the bit.  The tight run below
    # shows the equations themselves agree (1.8e-12 rad measured at rtol 1e-10 and 1e-11).
    p = vs.preset("fig8")
    ref = simulate(p, method="dop853", t_end=40.0, events=(paper_kick(),))
    run = simulate_machine(paper(p), t_end=40.0, events=(paper_kick(),))
    assert run.status == "ok"
    th_ref = float(ref.data.theta.values[-1])
    assert th_ref == pytest.approx(-7.403628121103793, abs=1e-12)  # today's value
    assert _theta(run)[-1] == pytest.approx(th_ref, abs=1e-8)
    assert abs(run.stats.n_steps - ref.stats.n_steps) < 0.01 * ref.stats.n_steps
    for name, col in (("IB.psi", "psi2"), ("VB.y", "y1"), ("EB1.dphi", "dphi1")):
        a, b = run.coordinate(name), ref.data[col].values
        assert a[-1] == pytest.approx(b[-1], abs=1e-6 * np.max(np.abs(b)))


@pytest.mark.slow
def test_paper_machine_tight_tolerance_run_agrees_to_round_off():
    p = vs.preset("fig8")
    kw = dict(t_end=40.0, events=(paper_kick(),), rtol=1e-11, atol=1e-13)
    ref = simulate(p, method="dop853", **kw)
    run = simulate_machine(paper(p), **kw)
    assert _theta(run)[-1] == pytest.approx(float(ref.data.theta.values[-1]), abs=1e-10)


def test_paper_machine_with_dq_motors_reproduces_the_fig9_run():
    # the second line of today's bit check: fig9, d-q motors, kick at 5 s
    p = vs.preset("fig9")
    ref = simulate(p, method="dop853", motors="dq", t_end=10.0, events=(Kick(t=5.0),))
    run = simulate_machine(paper(p, motors="dq"), t_end=10.0, events=(Kick(t=5.0),))
    assert float(ref.data.theta.values[-1]) == pytest.approx(-7.241657318676289, abs=1e-12)
    assert _theta(run)[-1] == pytest.approx(float(ref.data.theta.values[-1]), abs=1e-9)
    assert run.torque("EB2") == pytest.approx(ref.data.Te2.values, rel=1e-6, abs=1e-6)


def test_paper_machine_with_ideal_drives_gives_the_drive_torques():
    p = vs.preset("fig8")
    ref = simulate(p, method="dop853", motors="ideal", t_end=2.0)
    run = simulate_machine(paper(p, motors="ideal"), t_end=2.0)
    scale = float(np.max(np.abs(ref.data.Te1.values)))
    assert run.torque("EB1") == pytest.approx(ref.data.Te1.values, abs=1e-9 * scale)
    assert run.coordinate("IB.psi") == pytest.approx(ref.data.psi2.values, abs=1e-12)
    ds = run.to_dataset()
    assert ds["EB1.Te"].attrs["units"] == "N*m" and "IB.dpsi" in ds


def test_kicks_by_name_and_bad_options():
    p = vs.preset("fig8")
    m = paper(p, motors="ideal")
    run = simulate_machine(m, t_end=0.3, events=(MachineKick(0.1, "EB2", 0.5),))
    k = int(np.searchsorted(run.t, 0.1 + 1e-9))
    jump = run.coordinate("EB2.phi")[k] - run.coordinate("EB2.phi")[k - 1]
    assert jump == pytest.approx(0.5 + run.coordinate("EB2.dphi")[k] * 1e-3, rel=1e-3)
    with pytest.raises(ParameterError, match="t_end"):
        simulate_machine(m, t_end=0.3, events=(MachineKick(0.5, "EB2"),))
    with pytest.raises(ParameterError, match="no such exciter"):
        simulate_machine(m, t_end=0.3, events=(MachineKick(0.1, "EB9"),))
    with pytest.raises(ParameterError, match="rtol"):
        simulate_machine(m, t_end=0.3, rtol=1.0)
    with pytest.raises(ParameterError, match="expected 2 motors"):
        simulate_machine(m, motors=(vs.IdealDrive(50.0),))
    with pytest.raises(ParameterError, match="MachineKick.dphi"):
        MachineKick(1.0, "EB1", math.inf)
