"""The integration methods of the compiled backend (``simulate(method=...)``) and their
accuracy against a tight-tolerance reference.

Scenario of Hou et al., Machines 2025, 13, 534, Section 7 (Fig. 8): default Kloss motors,
pi/2 added to EB2's phase at t = 20 s, 40 s.  The reference is the same run at rtol 1e-12
(global errors about 1e-10 rad); the errors of a run at the default tolerance are a few
1e-6 rad in theta and up to 1e-3 rad/s in the sampled speeds (isolated samples near the
rotors' speed ripple; typical errors are 1e-7 rad/s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrosync import simulation as S
from vibrosync.errors import ParameterError
from vibrosync.theory.params import preset

VERDICTS = ("locked_before", "state_before", "locked_after", "state_after", "returned")


def _max_error(run, ref, name):
    return float(np.max(np.abs(run.data[name].values - ref.data[name].values)))


@pytest.fixture(scope="module")
def fig8_runs():
    p = preset("fig8")
    motors = S.default_motors(p)
    kw = dict(motors=motors, t_end=40.0, events=(S.paper_kick(),))
    ref = S.simulate(p, rtol=1e-12, atol=1e-14, method="dop853", **kw)
    return ref, {m: S.simulate(p, method=m, **kw) for m in ("dop853", "dop853-fast", "auto")}


@pytest.mark.slow
@pytest.mark.parametrize("method", ["dop853-fast", "auto"])
def test_fast_method_keeps_the_accuracy_of_the_reference_method(fig8_runs, method):
    ref, runs = fig8_runs
    old, new = runs["dop853"], runs[method]
    assert ref.status == old.status == new.status == "ok"
    for name in ("theta", "dphi1", "dphi2", "x2", "psi2"):
        e_old = _max_error(old, ref, name)
        e_new = _max_error(new, ref, name)
        # the same method to round-off: the same error to within a few per cent
        assert e_new <= 1.2 * e_old, (name, e_new, e_old)
    assert _max_error(new, ref, "theta") < 1e-5  # rad
    assert _max_error(new, ref, "dphi2") < 1e-3  # rad/s
    sr, sn = ref.summary(), new.summary()
    for key in VERDICTS:
        assert sn[key] == sr[key], key
    for key in ("theta_before", "theta_after"):
        assert abs(sn[key] - sr[key]) < 1e-5
    # mean speeds over the 5 s windows: the phase error at the windows' ends over 5 s,
    # a few 1e-8 rad/s (relative 1e-9) for either method
    for key in ("speeds_before", "speeds_after"):
        np.testing.assert_allclose(sn[key], sr[key], rtol=1e-8)


@pytest.mark.slow
def test_auto_is_the_fast_method(fig8_runs):
    _, runs = fig8_runs
    assert runs["auto"].options["method"] == "dop853-fast"
    assert runs["dop853"].options["method"] == "dop853"
    np.testing.assert_array_equal(runs["auto"].data.theta.values,
                                  runs["dop853-fast"].data.theta.values)
    # different arithmetic in the right-hand side: not the same bits as the reference
    assert not np.array_equal(runs["auto"].data.theta.values, runs["dop853"].data.theta.values)


@pytest.mark.slow
def test_reference_method_keeps_the_earlier_results_to_the_last_bit(fig8_runs):
    # the first line of the bit-identity check kept since before the fast method existed
    _, runs = fig8_runs
    r = runs["dop853"]
    assert float(r.data.theta.values[-1]) == -7.403628121103793
    assert (r.stats.n_steps, r.stats.n_rhs) == (25832, 426609)


@pytest.mark.parametrize("motors", ["dq", "ideal"])
def test_methods_agree_for_every_motor_model(motors):
    p = preset("fig9")
    kw = dict(motors=motors, t_end=1.0, events=(S.Kick(0.5, 2, math.pi / 2),), rtol=1e-10,
              atol=1e-12)
    a = S.simulate(p, method="dop853", **kw)
    b = S.simulate(p, method="dop853-fast", **kw)
    assert a.status == b.status == "ok"
    assert np.max(np.abs(a.data.theta.values - b.data.theta.values)) < 1e-7
    assert np.max(np.abs(a.data.Te1.values - b.data.Te1.values)) < 1e-6


def test_unknown_method_and_scipy_method_are_refused():
    p = preset("fig8")
    with pytest.raises(ParameterError, match="method"):
        S.simulate(p, t_end=0.01, method="rk4")
    with pytest.raises(ParameterError, match="scipy"):
        S.simulate(p, t_end=0.01, backend="scipy", method="dop853")


# ---------------------------------------------------------------------- the CLI's --method


def _cli(*args):
    from typer.testing import CliRunner

    from vibrosync.cli import app

    return CliRunner().invoke(app, list(args))


@pytest.mark.parametrize("command", ["simulate", "sweep", "lock-range"])
def test_method_option_is_documented(command):
    result = _cli(command, "--help")
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    assert "--method" in text
    for choice in ("auto", "dop853", "dop853-fast"):
        assert choice in text


@pytest.mark.parametrize("method", ["dop853", "dop853-fast"])
def test_simulate_command_runs_and_records_the_method(method):
    import json

    result = _cli("simulate", "--preset", "fig8", "--t-end", "0.3", "--method", method,
                  "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["method"] == method
    run = S.simulate(preset("fig8"), t_end=0.3, method=method)
    assert (data["n_steps"], data["n_rhs"]) == (run.stats.n_steps, run.stats.n_rhs)


def test_simulate_command_default_method_is_auto_and_bad_ones_are_refused():
    import json

    result = _cli("simulate", "--preset", "fig8", "--t-end", "0.1", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["method"] == S.simulate(
        preset("fig8"), t_end=0.1).options["method"]
    assert _cli("simulate", "--t-end", "0.1", "--method", "rk4").exit_code == 2
    result = _cli("simulate", "--t-end", "0.1", "--backend", "scipy", "--method", "dop853")
    assert result.exit_code == 2
    assert "scipy" in result.output


def test_sweep_command_passes_the_method_to_every_point(tmp_path):
    import json

    from vibrosync.sweep import open_sweep

    store = tmp_path / "s.zarr"
    result = _cli("sweep", "--preset", "fig8", "--axis", "kpsi1=4e4,5e4", "--simulate",
                  "--t-end", "0.3", "--method", "dop853", "--workers", "1", "--store",
                  str(store), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["method"] == "dop853"
    ds = open_sweep(store)
    for k in (4e4, 5e4):
        run = S.simulate(preset("fig8", kpsi1=k), t_end=0.3, method="dop853")
        assert float(ds["n_steps"].sel(kpsi1=k)) == run.stats.n_steps
