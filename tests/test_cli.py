"""Command line: option parsing, JSON output, one-line errors with exit code 2."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from vibrosync.cli import app

runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def run_json(*args: str) -> dict:
    result = run(*args, "--json")
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_help_lists_every_command():
    result = run("--help")
    assert result.exit_code == 0
    for command in ("params", "modes", "response", "sync", "simulate", "sweep", "reproduce"):
        assert command in result.output


def test_params_preset_set_and_config(tmp_path):
    data = run_json("params", "--preset", "fig9", "--set", "M2=120", "--set", "beta1=pi/6")
    assert data["M2"] == 120.0
    assert data["beta1"] == pytest.approx(math.pi / 6)
    assert data["kpsi1"] == 4e4  # fig9, Section 7.2
    cfg = tmp_path / "p.toml"
    cfg.write_text('kpsi2 = 2e3\nrl = "3/2"\n')
    data = run_json("params", "--preset", "fig8", "--config", str(cfg), "--set", "rl=3")
    assert data["kpsi1"] == 5e4 and data["kpsi2"] == 2e3 and data["rl"] == 3.0


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("--set", "bta1=1"), "unknown parameter 'bta1'; did you mean 'beta1'"),
        (("--set", "M1=-3"), "M1 = -3.0: must be > 0 (unit: kg)"),
        (("--set", "M1=nan"), "cannot read 'nan'"),
        (("--preset", "fig10"), "unknown preset 'fig10'"),
    ],
)
def test_bad_input_one_line_exit_2(args, fragment):
    result = run("params", *args)
    assert result.exit_code == 2
    assert fragment in result.stderr
    assert "Traceback" not in result.output
    assert len(result.stderr.strip().splitlines()) == 1


def test_bad_config_file(tmp_path):
    cfg = tmp_path / "typo.toml"
    cfg.write_text("kpsi = 5e4\n")
    result = run("sync", "--config", str(cfg))
    assert result.exit_code == 2
    assert "unknown parameter 'kpsi'" in result.stderr
    cfg.write_text('M2 = "ninety"\n')
    result = run("modes", "--config", str(cfg))
    assert result.exit_code == 2
    assert "M2 = 'ninety': expected a number (unit: kg)" in result.stderr


def test_console_script_exit_code():
    # the installed entry point behaves like the runner (no traceback, exit 2)
    proc = subprocess.run(
        [sys.executable, "-m", "vibrosync.cli", "params", "--set", "M1=-1"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: M1 = -1.0: must be > 0 (unit: kg)"


def test_lock_range_json_keys():
    # Short probes and a coarse tolerance keep this a smoke test of the command; the
    # search itself is tested on exact Adler models in test_locking.py.
    data = run_json(
        "lock-range", "--preset", "fig9", "--t-end", "8", "--window", "3",
        "--step", "0.05", "--tolerance", "0.02",
    )
    for key in ("locked_min", "locked_max", "theta_center", "half_width", "points"):
        assert key in data
    assert data["locked_min"] < data["locked_max"]
    assert 0.0 <= data["theta_center"] < 2 * math.pi
    assert any(p["locked"] for p in data["points"]) and not all(p["locked"] for p in data["points"])


def test_modes_json_paper_values():
    # Section 6.1 / Eq. 14: omega_n1 = 17.7030, omega_n2 = 185.7894 rad/s (y, M2 = 90)
    data = run_json("modes", "--preset", "table1", "--convention", "paper")
    assert set(data) == {"x", "y", "psi"}
    assert data["y"] == pytest.approx([17.7030, 185.7894], abs=1e-4)
    assert data["x"] == data["y"]  # kx = ky in Table 1


def test_response_json_keys_and_poles():
    data = run_json("response", "--convention", "paper")
    undamped = {"Y1", "Y2", "X1", "X2", "zeta"}
    assert set(data) == undamped | {f"{k}_damped" for k in undamped} | {
        "tsr", "poles", "warnings"}
    assert data["warnings"] == []  # wm = 49.23 rad/s is 20 % from the nearest pole
    # Section 6.1: poles 5.9, 17.7, 61.9, 185.8 rad/s (read from the paper's plot: 0.1)
    assert data["poles"] == pytest.approx([5.9, 17.7, 61.9, 185.8], abs=0.05)
    assert data["zeta"] > 3  # Section 6.1: VB amplitude more than three times IB's


@pytest.mark.parametrize(
    ("preset_name", "convention", "theta"),
    [("fig8", "paper", 0.8946), ("fig9", "paper", 3.334),  # Table 3, theory column
     ("fig8", "consistent", 1.00828), ("fig9", "consistent", 0.43137)],
)
def test_sync_json(preset_name, convention, theta):
    data = run_json("sync", "--preset", preset_name, "--convention", convention)
    assert set(data) >= {"A", "B", "H1", "theta_stable", "theta_unstable"}
    assert data["theta_stable"] == pytest.approx(theta, abs=1e-3)
    for key in ("theta_stable", "theta_unstable"):
        assert 0.0 <= data[key] < 2 * math.pi
    # Eq. 27: the two zeros differ by pi
    assert abs(data["theta_stable"] - data["theta_unstable"]) == pytest.approx(math.pi)


def test_simulate_json_summary(tmp_path):
    out = tmp_path / "run.nc"
    data = run_json(
        "simulate", "--preset", "fig8", "--t-end", "4", "--kick", "2:0.1", "--out", str(out)
    )
    for key in ("speeds_before", "speeds_after", "locked_before", "locked_after",
                "theta_before", "theta_after", "drift_before", "drift_after",
                "wall_s", "n_rhs", "n_steps"):
        assert key in data
    assert len(data["speeds_before"]) == 2 and out.exists()
    assert data["n_rhs"] > data["n_steps"] > 0


def test_simulate_transient_dip_is_not_a_stall():
    # Regression (issue: false stalls): fig8 with the pi/2 kick already at 2 s.  Rotor 1's
    # speed dips after the kick and recovers; the old one-step stall test ended the run
    # "stalled" at 2.13 s, the window-mean rule runs it to the end.
    result = run("simulate", "--preset", "fig8", "--t-end", "4", "--kick", "2:pi/2", "--json")
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["status"] == "ok" and data["speeds_after"] is not None
    assert data["speed_min_after"][0] < data["speeds_after"][0]


def test_simulate_real_stall_is_flagged_with_its_time():
    # An undersized motor 1 (rated 0.5 N*m, breakdown 1.25 N*m, against a 6.4 N*m load and
    # the 1.47 N*m gravity torque of its block) cannot keep its rotor turning: reported as
    # stalled with the time the stall began, exit code 1.
    result = run("simulate", "--preset", "fig8", "--t-end", "4", "--set",
                 "motor1.rated_torque=0.5", "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["status"] == "stalled" and "motor 1 stalled" in data["message"]
    assert 0.0 <= data["t_fail"] < 4.0 and f"from t = {data['t_fail']:.6g} s" in data["message"]
    assert data["speeds_after"] is None and data["theta_after"] is None
    assert "warning: simulation stalled" in result.stderr


def test_simulate_bad_kick():
    result = run("simulate", "--kick", "twenty")
    assert result.exit_code == 2 and "--kick expects TIME:DPHI" in result.stderr


def test_sweep_closed_form_resume_and_plot(tmp_path):
    store = tmp_path / "map.zarr"
    args = ("sweep", "--preset", "fig8", "--axis", "kpsi1=2e4:8e4:7", "--axis", "rl=1,2",
            "--quantity", "theta_stable,H1", "--convention", "paper", "--store", str(store))
    data = run_json(*args)
    assert data["dims"] == {"kpsi1": 7, "rl": 2} and data["status"] == {"ok": 14}
    assert run_json(*args)["status"] == {"ok": 14}  # the same command resumes: nothing lost
    from vibrosync.sweep import open_sweep

    ds = open_sweep(store)
    # fig8 point (kpsi1 = 5e4, rl = 2): Table 3 theory 0.8946 rad, paper convention
    assert float(ds.theta_stable.sel(kpsi1=5e4, rl=2.0)) == pytest.approx(0.8946, abs=1e-3)
    png = tmp_path / "t.png"
    result = run("sweep-plot", str(store), "theta_stable", "--out", str(png))
    assert result.exit_code == 0 and png.stat().st_size > 1000
    result = run("sweep-plot", str(store), "nothing")
    assert result.exit_code == 2 and "'nothing' is not in the store" in result.stderr


def test_sweep_needs_one_kind_of_quantity(tmp_path):
    result = run("sweep", "--axis", "kpsi1=1,2", "--store", str(tmp_path / "s.zarr"))
    assert result.exit_code == 2 and "exactly one of --quantity" in result.stderr


def _all_nan(params):
    return {"v": float("nan")}


def test_sweep_plot_warns_when_the_variable_is_all_nan(tmp_path):
    from vibrosync import preset
    from vibrosync.sweep import sweep

    store = tmp_path / "nan.zarr"
    sweep(preset("fig8"), {"kpsi1": [4e4, 5e4]}, quantity=_all_nan, executor="serial",
          store=store)
    png = tmp_path / "v.png"
    result = run("sweep-plot", str(store), "v", "--out", str(png))
    assert result.exit_code == 0 and png.exists()
    warning = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(warning) == 1 and "v is NaN at all 2 points" in warning[0]
    # a variable with numbers draws without a word
    sweep(preset("fig8"), {"kpsi1": [4e4, 5e4]}, quantity="theta_stable",
          store=tmp_path / "ok.zarr")
    result = run("sweep-plot", str(tmp_path / "ok.zarr"), "theta_stable", "--out",
                 str(tmp_path / "t.png"))
    assert result.exit_code == 0 and not result.stderr.strip()


def test_public_names_and_the_order_of_the_commands():
    # the entry point and the names other code imports from the package
    from vibrosync.cli import CliError, build_params, main, parse_kick
    from vibrosync.errors import CliError as Base

    assert CliError is Base and callable(main)
    assert parse_kick("20:pi/2") == pytest.approx((20.0, math.pi / 2))
    assert build_params("fig9", None, ["M2=120"]).M2 == 120.0
    listed = [line.split()[0] for line in run("--help").output.split("Commands:")[1].splitlines()
              if line.strip()]
    assert listed == ["params", "modes", "response", "sync", "simulate", "sweep", "sweep-plot",
                      "lock-range", "reproduce", "explore"]


def test_ctrl_c_inside_a_lazy_import_is_an_interrupt(monkeypatch):
    # Ctrl-C while a command imports an extension module surfaces as an ImportError raised
    # from the KeyboardInterrupt (seen under load: scipy.optimize during a sweep's warm-up);
    # it is reported as the interrupt it is, exit code 130, not as a traceback
    from vibrosync.theory import synchronization

    def interrupted_import(*args, **kwargs):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise ImportError("initialization failed") from exc

    monkeypatch.setattr(synchronization, "sync_coefficients", interrupted_import)
    result = run("sync")
    assert result.exit_code == 130
    assert result.stderr.strip() == "interrupted: nothing was written"

    def broken_import(*args, **kwargs):
        raise ImportError("no module named 'nothing'")

    monkeypatch.setattr(synchronization, "sync_coefficients", broken_import)
    result = run("sync")  # a real import error is a bug: it keeps its traceback
    assert isinstance(result.exception, ImportError) and result.exit_code == 1


def test_ctrl_c_while_the_options_are_parsed_says_so(monkeypatch, capsys):
    # Ctrl-C before the command's body runs (Typer parsing the options or setting up the
    # context: seen under load with `simulate`, 0.6-0.8 s after start) reaches Typer,
    # which turns it into a silent exit code 130; the entry point adds the one line
    import typer.core

    from vibrosync.cli import main

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(typer.core.TyperGroup, "make_context", interrupted)
    monkeypatch.setattr(sys, "argv", ["vibrosync", "sync", "--json"])
    with pytest.raises(SystemExit) as stop:
        main()
    assert stop.value.code == 130
    assert capsys.readouterr().err == "interrupted: nothing was written\n"
