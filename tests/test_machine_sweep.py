"""Sweeps of a described machine (issue 14): field paths as axes, the machine's closed
forms and simulations per point, through the one sweep runner."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vibrosync import preset
from vibrosync.errors import ParameterError, StoreMismatchError
from vibrosync.machines import load_machine, simulate_machine
from vibrosync.sweep import Grid, MonteCarlo, closed_form, open_sweep, sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "machines"
OMEGAS = ["omega_x1", "omega_x2", "omega_y1", "omega_y2", "omega_psi1", "omega_psi2"]


@pytest.fixture(scope="module")
def paper_machine():
    return load_machine(EXAMPLES / "paper-fig8.toml")


@pytest.fixture(scope="module")
def screen():
    return load_machine(EXAMPLES / "linear-screen.toml")


def _sorted_params_omegas(ds):
    return np.sort(np.stack([ds[n].values for n in OMEGAS], -1), -1)


def _machine_omegas(ds):
    return np.stack([ds[f"omega_{k}"].values for k in range(1, 7)], -1)


@pytest.mark.parametrize(("param", "path", "values"), [
    ("M1", "body.VB.mass", [40.0, 60.0, 90.0]),
    ("ky1", "support.VB-IB.ky", [1.0e6, 1.235e6, 2.0e6]),
    ("kpsi2", "support.IB-ground.kpsi", [2.0e3, 5.0e3, 1.2e4]),
])
def test_paper_file_natural_frequencies_equal_the_params_sweep(paper_machine, param, path,
                                                               values):
    """The file of the paper's machine, swept over a field the Params sweep also has,
    gives the natural frequencies of the paper's closed form (Eq. 12-14, one 2 x 2 chain
    per direction) at every point: the machine's M and K at rest are block diagonal in
    x, y, psi (static moment 0 at the frames, supports at the frame origins), so its six
    eigenvalues are the chains' six.  Tolerance 1e-12 relative: the two are different
    algorithms (a quadratic's roots, a 6 x 6 symmetric eigenproblem) agreeing to
    round-off (measured 3e-14)."""
    a = sweep(preset("fig8"), {param: values}, quantity=OMEGAS)
    b = sweep(paper_machine, {path: values}, quantity="modes")
    assert list(b.dims) == [path]
    np.testing.assert_array_equal(b[path].values, values)
    assert (b["status"].values == "ok").all()
    np.testing.assert_allclose(_machine_omegas(b), _sorted_params_omegas(a), rtol=1e-12)
    assert b["omega_1"].attrs["units"] == "rad/s"


def test_linear_screen_stroke_follows_the_classical_rule(screen):
    """Two identical counter-rotating exciters, far above the spring resonance (16 Hz
    against 2.6 Hz): the straight stroke at +45 degrees of the centre of mass is the
    vendors' amplitude rule, peak-to-peak 2 sum(m r) / M (Blekhman, *Vibrational
    Mechanics*, 2000, ch. 5: the body follows the exciting force's centre of mass), M the
    whole vibrating mass.  The rule is the limit of the one-degree-of-freedom response
    along the throw, 2 sum(m r) W^2 / |k - M W^2 + i W c| with k, c the springs' along
    45 degrees: the stroke is within the rule's (w_n / W)^2 = 2.7 % of the rule and
    within 0.05 % of that response (the springs below the centre of mass couple a little
    rocking in; measured 2.4e-4)."""
    masses = np.array([10.0, 25.0, 40.0])
    ds = sweep(screen, Grid({"exciter.motor-1.mass": masses,
                             "exciter.motor-2.mass": masses}), quantity="response")
    stroke = np.diag(ds["screen.stroke"].values)
    M = 600.0 + 2 * masses
    mr = 2 * masses * 0.05
    rule = 2 * mr / M
    np.testing.assert_allclose(stroke, rule, rtol=0.035)
    W = screen.speed
    k = 4 * (0.5 * 3.0e4 + 0.5 * 6.0e4)  # four springs, kx and ky seen along 45 degrees
    c = 4 * 150.0
    one_dof = 2 * mr * W**2 / abs(k - M * W**2 + 1j * W * c)
    np.testing.assert_allclose(stroke, one_dof, rtol=5e-4)
    # a straight line along +45 degrees (within the rocking's 5 mrad)
    assert np.all(np.diag(ds["screen.axis_ratio"].values) < 1e-3)
    np.testing.assert_allclose(np.diag(ds["screen.angle"].values), math.pi / 4, atol=0.01)
    assert ds["screen.stroke"].attrs["units"] == "m"
    assert ds["screen.peak_acceleration_g"].attrs["units"] == "g"


def test_sync_outputs_are_those_of_the_machines_sync_analysis(screen):
    """``phase``, ``stable``, ``coupling``, ``capture_torque`` are the numbers of
    :func:`vibrosync.machines.synchronization` at the point's machine."""
    from vibrosync.machines import synchronization

    ds = sweep(screen, {"support.spring-front-left.kx": [2.0e4, 4.0e4]}, quantity="sync")
    for i, kx in enumerate([2.0e4, 4.0e4]):
        (sa,) = synchronization(screen.replace(**{"support.spring-front-left.kx": kx}))
        st = sa.stable_states[0]
        assert ds["h1.stable"].values[i] == 1.0
        assert ds["h1.coupling"].values[i] == sa.coupling
        assert ds["h1.capture_torque"].values[i] == st.capture_torque
        assert ds["motor-2.phase"].values[i] == st.phases[1]
        assert ds["motor-1.phase"].values[i] == 0.0


def test_named_point(screen):
    """A named point's path besides the centres of mass (``points={label: (body, at)}``):
    at the static centre of mass (the body's with its exciters at their shafts) it is the
    centre of mass's."""
    from vibrosync.sweep.machine_quantities import machine_closed_form

    (tot,) = screen.totals()
    com = (tot.static_moment[0] / tot.mass, tot.static_moment[1] / tot.mass)
    q = machine_closed_form(screen, "stroke,angle",
                            points={"centre": ("screen", com),
                                    "corner": ("screen", (1.2, -0.5))})
    ds = sweep(screen, {"support.spring-front-left.kx": [2.0e4, 3.0e4]}, quantity=q)
    np.testing.assert_array_equal(ds["centre.stroke"].values, ds["screen.stroke"].values)
    assert np.all(ds["corner.stroke"].values != ds["screen.stroke"].values)
    with pytest.raises(ParameterError, match="no such body"):
        machine_closed_form(screen, "stroke", points={"p": ("deck", (0.0, 0.0))})


def test_bad_path_is_one_error_naming_the_field_before_anything_runs(screen, tmp_path):
    store = tmp_path / "bad.zarr"
    with pytest.raises(ParameterError) as err:
        sweep(screen, {"exciter.motor-1.mas": [1.0, 2.0]}, quantity="modes", store=store)
    text = str(err.value)
    assert "\n" not in text
    assert "'exciter.motor-1.mas'" in text and "did you mean 'exciter.motor-1.mass'" in text
    assert err.value.field_name == "exciter.motor-1.mas"
    assert not store.exists()
    with pytest.raises(ParameterError, match="the machine's bodies: screen"):
        sweep(screen, {"body.deck.mass": [1.0]}, quantity="modes")
    with pytest.raises(ParameterError, match="unknown machine quantity 'strok'"):
        sweep(screen, {"body.screen.mass": [1.0]}, quantity="strok")
    with pytest.raises(ParameterError, match="vectorized"):
        sweep(screen, {"body.screen.mass": [1.0]}, quantity=closed_form("H1"))


def test_invalid_point_is_recorded_not_raised(screen):
    """A value a description refuses is that point's error (status, message), the other
    points are computed."""
    ds = sweep(screen, {"body.screen.mass": [-5.0, 600.0],
                        "exciter.motor-2.motor.rated_torque": [0.0, 10.0]},
               quantity="modes")
    status = ds["status"].values
    message = ds["message"].values
    assert status.tolist() == [["error", "error"], ["error", "ok"]]
    assert "body 'screen': mass = -5.0: must be > 0 (unit: kg)" in message[0, 0]
    assert "rated_torque" in message[1, 0]
    assert np.isnan(ds["omega_1"].values[0]).all() and np.isfinite(ds["omega_1"].values[1, 1])


def test_store_resume_and_mismatch(screen, tmp_path):
    store = tmp_path / "s.zarr"
    grid = {"support.spring-rear-right.ky": [5.0e4, 6.0e4, 7.0e4]}
    first = sweep(screen, grid, quantity="modes,stable", store=store, chunk_size=1)
    calls = []
    again = sweep(screen, grid, quantity="modes,stable", store=store,
                  progress=lambda done, total: calls.append((done, total)))
    assert calls == [(3, 3)]  # all chunks were done: nothing recomputed
    np.testing.assert_array_equal(again["omega_2"].values, first["omega_2"].values)
    np.testing.assert_array_equal(open_sweep(store)["h1.stable"].values, [1.0, 1.0, 1.0])
    other = screen.replace(**{"body.screen.inertia": 250.0})
    with pytest.raises(StoreMismatchError):
        sweep(other, grid, quantity="modes,stable", store=store)


def test_monte_carlo_design(screen):
    mc = MonteCarlo({"exciter.motor-1.radius": ("uniform", 0.04, 0.06)}, n=4, seed=3)
    ds = sweep(screen, mc, quantity="omega")
    for i, r in enumerate(ds["exciter.motor-1.radius"].values):
        from vibrosync.machines import modes

        w = modes(screen.replace(**{"exciter.motor-1.radius": float(r)})).frequencies
        assert ds["omega_3"].values[i] == w[2]


def test_simulation_sweep_equals_simulate_machine(screen):
    """A short --simulate sweep of a motor field: each point is the run of
    ``simulate_machine`` of that point's machine (same numbers, bit for bit)."""
    from vibrosync.machines.motors import sized_motors

    f0 = sized_motors(screen)[1].f_supply
    values = [f0, f0 * 1.002, -1.0]
    ds = sweep(screen, {"exciter.motor-2.motor.f_supply": values},
               simulate_options={"t_end": 2.0}, executor="serial")
    assert ds["status"].values.tolist() == ["ok", "ok", "error"]
    assert "f_supply = -1.0" in ds["message"].values[2]
    assert np.isnan(ds["screen.stroke"].values[2])
    run = simulate_machine(screen.replace(**{"exciter.motor-2.motor.f_supply": values[1]}),
                           t_end=2.0)
    summary = run.summary()
    assert ds["motor-1.mean_speed"].values[1] == summary["mean_speeds"]["motor-1"]
    lock = summary["phase_differences"][0]
    assert ds["motor-2.phase"].values[1] == lock["mean"]
    assert ds["motor-2.drift"].values[1] == lock["drift"]
    assert ds["motor-2.locked"].values[1] == float(lock["locked"])
    for q in ("stroke", "axis_ratio", "angle", "peak_acceleration_g"):
        assert ds[f"screen.{q}"].values[1] == summary["paths"]["screen"][q]
    assert ds["motor-2.drift"].attrs["units"] == "rad/s"
    # the base point (the file's own motor, sized) is the file's run
    base = simulate_machine(screen, t_end=2.0).summary()
    assert ds["screen.stroke"].values[0] == base["paths"]["screen"]["stroke"]


def test_paper_file_simulation_sweep_gives_the_paper_machines_record(paper_machine):
    """The file of the paper's machine, simulated per point, stores besides its summary the
    record a simulation sweep of the paper's parameters stores (``simulate --machine``
    prints the same for this layout): at the file's own point the two sweeps' runs agree
    to the generated equations' round-off (rel 1e-6 / abs 1e-7, as
    tests/test_cli_machines.py states for a whole run)."""
    from vibrosync.sweep import SimulationPoint

    a = sweep(preset("fig8"), {"M1": [60.0]}, simulate_options={"t_end": 3.0},
              executor="serial")
    b = sweep(paper_machine, {"body.VB.mass": [60.0]}, simulate_options={"t_end": 3.0},
              executor="serial")
    assert (b["status"].values == "ok").all()
    for name in ("speeds_after_1", "speeds_after_2", "drift_after", "X1_after", "Y2_after",
                 "Psi2_after", "locked_after"):
        np.testing.assert_allclose(b[name].values, a[name].values, rtol=1e-6, atol=1e-7,
                                   err_msg=name)
        assert b[name].attrs == a[name].attrs
    assert set(SimulationPoint().units) <= set(b.data_vars)
    # the exciters are at 1:3: their lock is theta = 3 phi(EB1) - phi(EB2) (PhaseLock
    # across harmonics), not locked after 3 s, as the paper record says too
    assert "EB2.phase" in b and "EB1.phase" not in b
    assert (b["EB2.phase"].attrs["units"], b["EB2.drift"].attrs["units"]) == ("rad", "rad/s")
    assert bool(b["EB2.locked"].values[0]) == bool(b["locked_after"].values[0]) is False
    assert "EB1.mean_speed" in b and "IB.stroke" in b
