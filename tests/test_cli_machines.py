"""``--machine FILE.toml`` of modes, response, sync and simulate (vibrosync.cli.machine_cmd)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "machines"


def _json(result):
    assert result.exit_code == 0, result.output + result.stderr
    return json.loads(result.stdout)


def _close(a, b, path=""):
    """Same structure; numbers within 1e-6 relative or 1e-7 absolute (the generated
    equations' round-off amplified by the adaptive run, tests/test_machines_simulation.py:
    theta moves by ~3e-9 rad, the fitted drift after the kick by ~4e-9 rad/s)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-6, abs=1e-7), path
    else:
        assert a == b, path


@pytest.mark.slow
def test_simulate_paper_machine_file_gives_what_the_preset_gives(cli):
    a = _json(cli("simulate", "--machine", EXAMPLES / "paper-fig8.toml", "--json"))
    b = _json(cli("simulate", "--preset", "fig8", "--json"))
    for d in (a, b):  # solver statistics of two different right-hand sides
        for k in ("wall_s", "n_rhs", "n_steps", "method"):  # method: built-in machine only
            d.pop(k, None)
    _close(a, b)


@pytest.mark.slow
def test_simulate_linear_screen_reports_a_straight_stroke_and_the_phase(cli):
    d = _json(cli("simulate", "--machine", EXAMPLES / "linear-screen.toml", "--t-end", "10",
                  "--json"))
    assert d["status"] == "ok" and d["warnings"] == []
    path = d["paths"]["screen"]
    assert path["axis_ratio"] < 0.05  # straight within 5 %
    assert math.degrees(path["angle"]) == pytest.approx(45.0, abs=2.0)
    assert path["stroke"] == pytest.approx(7.9e-3, rel=0.02)
    (lock,) = d["phase_differences"]
    assert lock["locked"] and lock["exciter"] == "motor-2"
    assert len(d["motors"]) == 2


def test_closed_form_commands_of_a_machine_file(cli):
    import vibrosync.machines as vm

    m = vm.load_machine(EXAMPLES / "linear-screen.toml")
    d = _json(cli("modes", "--machine", EXAMPLES / "linear-screen.toml", "--json"))
    assert d["frequencies"] == pytest.approx(vm.modes(m).frequencies.tolist())
    s = _json(cli("sync", "--machine", EXAMPLES / "linear-screen.toml", "--json"))
    (g,) = s["groups"]
    (st,) = [x for x in g["states"] if x["stable"]]
    (sa,) = vm.synchronization(m)
    assert st["phases"] == pytest.approx(sa.stable_states[0].phases.tolist())
    assert g["capture_range"] == pytest.approx(list(sa.capture_range))
    r = _json(cli("response", "--machine", EXAMPLES / "linear-screen.toml", "--json"))
    assert r["phases"]["motor-2"] == pytest.approx(st["phases"][1])
    ref = vm.response(m, sa.stable_states[0].phases).point("screen")
    assert r["points"]["screen"]["stroke"] == pytest.approx(ref.stroke)
    assert set(r["supports"]) == {s.name for s in m.supports}
    total = np.sum([f["static"] for f in r["supports"].values()], axis=0)
    assert total[1] == pytest.approx(-m.totals()[0].mass * m.g)
    t = cli("sync", "--machine", EXAMPLES / "three-exciters.toml")
    assert t.exit_code == 0 and "(stable)" in t.stdout


@pytest.mark.parametrize("args, words", [
    (("modes", "--machine", "nowhere.toml"), ["nowhere.toml"]),
    (("sync", "--machine", EXAMPLES / "linear-screen.toml", "--set", "M1=3"), ["--machine",
                                                                              "--set"]),
    (("simulate", "--machine", EXAMPLES / "circular-screen.toml", "--kick", "1:pi/2",
      "--t-end", "2"), ["one exciter"]),
    (("simulate", "--machine", EXAMPLES / "linear-screen.toml", "--kick", "5:1",
      "--t-end", "2"), ["--kick 5:1", "outside the run"]),
])
def test_machine_option_errors_are_one_line_with_exit_2(cli, args, words):
    r = cli(*args)
    assert r.exit_code == 2
    err = r.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    for w in words:
        assert w in err


def test_a_bad_machine_file_names_its_field(cli, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[[bodies]]\nname = "b"\nmass = -1\ninertia = 1\n')
    r = cli("modes", "--machine", f)
    assert r.exit_code == 2
    assert "mass = -1" in r.stderr and "unit: kg" in r.stderr


@pytest.mark.parametrize("argv, dropped", [
    (("lock-range", "--motor", "dq"), "--motor"),
    (("simulate", "--preset", "fig9", "--t-end", "1"), "--preset"),
    (("sync", "--preset", "fig8"), "--preset"),
])
def test_machine_refuses_the_built_in_machines_options(cli, argv, dropped) -> None:
    """A machine file names its own bodies and motors: --preset and --motor given with
    --machine are refused in one line, not silently ignored."""
    r = cli(*argv, "--machine", EXAMPLES / "linear-screen.toml", "--json")
    assert r.exit_code == 2, r.output + r.stderr
    assert f"drop {dropped}" in r.stderr and r.stdout == ""


def test_sweep_refuses_method_without_simulate(cli, tmp_path) -> None:
    r = cli("sweep", "--axis", "kpsi1=3e4:5e4:3", "--quantity", "H1", "--method", "dop853",
            "--store", tmp_path / "s.zarr")
    assert r.exit_code == 2 and "--method chooses the integrator of --simulate" in r.stderr
    assert not (tmp_path / "s.zarr").exists()
