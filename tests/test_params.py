"""Parameter sets: validation, presets, TOML round trip, value parsing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrosync.theory.params import (
    ParameterError,
    Params,
    field_doc,
    field_names,
    field_unit,
    load_toml,
    parse_assignment,
    parse_value,
    preset,
    save_toml,
)


def test_table1_defaults_match_paper():
    # Table 1 and Section 6.1 of the paper: M1 = 60, M2 = 90, J1 = 30, J2 = 60, kx2 = ky2 =
    # 47 300, mo1 = 3, r = 0.05; operating point ky1 = kx1 = 1.235e6, wm = 49.23, a21 = 1.
    p = preset("table1")
    assert (p.M1, p.M2, p.J1, p.J2) == (60.0, 90.0, 30.0, 60.0)
    assert (p.kx1, p.ky1, p.kx2, p.ky2) == (1.235e6, 1.235e6, 47300.0, 47300.0)
    assert (p.mo1, p.r, p.wm, p.a21, p.n) == (3.0, 0.05, 49.23, 1.0, 3)


def test_presets_fig8_fig9():
    # Section 7.1 (Fig. 8) and 7.2 (Fig. 9).
    p8, p9 = preset("fig8"), preset("fig9")
    assert (p8.kpsi1, p8.kpsi2, p8.rl, p8.beta1) == (5e4, 5e3, 2.0, math.pi / 3)
    assert (p9.kpsi1, p9.kpsi2, p9.rl, p9.beta1) == (4e4, 5e3, 1.0, math.pi / 4)


def test_derived_quantities():
    p = preset("fig8")
    assert p.beta2 == pytest.approx(math.pi - math.pi / 3)  # Table 1: beta2 = pi - beta1
    assert p.le2 == pytest.approx(math.sqrt(60 / 90))
    assert p.l == pytest.approx(2 * math.sqrt(60 / 90))
    assert p.A22 * p.l**2 == pytest.approx(p.rl**2)  # MODEL.md: A22 l^2 = rl^2
    assert p.eta1 == pytest.approx(3 / 90)
    assert p.mo2 == pytest.approx(3.0)
    assert p.Jo1 == pytest.approx(3 * 0.05**2)


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("M1", -3.0, "M1 = -3.0: must be > 0 (unit: kg)"),
        ("M2", float("nan"), "M2 = nan: must be finite (unit: kg)"),
        ("ky1", -1.0, "ky1 = -1.0: must be >= 0 (unit: N/m)"),
        ("wm", 0.0, "wm = 0.0: must be > 0 (unit: rad/s)"),
        ("n", 2.5, "n = 2.5: must be a positive integer"),
        ("r", "big", "r = 'big': expected a number (unit: m)"),
        ("mo1", True, "mo1 = True: expected a number (unit: kg)"),
    ],
)
def test_bad_values_name_field_value_unit(name, value, fragment):
    with pytest.raises(ParameterError) as info:
        Params(**{name: value})
    assert fragment in str(info.value)
    assert info.value.field_name == name
    assert "\n" not in str(info.value)


def test_array_fields_validated_elementwise():
    with pytest.raises(ParameterError, match=r"M2 = -1.0: must be > 0"):
        Params(M2=np.array([60.0, -1.0]))
    p = Params(M2=np.array([60.0, 90.0, 120.0]))
    assert p.shape == (3,)
    assert not p.M2.flags.writeable  # frozen really means frozen


def test_non_broadcasting_arrays_rejected():
    with pytest.raises(ParameterError, match="do not broadcast"):
        Params(M2=np.ones(3) * 90, ky1=np.ones(4) * 1e6)


def test_frozen():
    p = preset()
    with pytest.raises(AttributeError):
        p.M1 = 3.0  # type: ignore[misc]


def test_grid_and_replace():
    p = preset().grid(ky1=np.linspace(0, 3e6, 5), wm=np.linspace(10, 80, 3))
    assert p.shape == (5, 3)
    assert p.ky1.shape == (5, 1) and p.wm.shape == (1, 3)
    with pytest.raises(ParameterError, match="did you mean 'kpsi[12]'"):
        preset().replace(kpsi=1.0)


def test_unknown_preset():
    with pytest.raises(ParameterError, match="unknown preset 'fig10'"):
        preset("fig10")


def test_every_field_documented():
    for name in field_names():
        assert field_unit(name)
        assert len(field_doc(name)) > 10
        assert f"{name} :" in Params.__doc__


@pytest.mark.parametrize(
    ("text", "value"),
    [("5e4", 5e4), ("pi/3", math.pi / 3), ("2*pi", 2 * math.pi), ("-1.5", -1.5), ("2**3", 8.0)],
)
def test_parse_value(text, value):
    assert parse_value(text) == pytest.approx(value)


@pytest.mark.parametrize("text", ["abc", "__import__('os')", "1/0", "", "pi/"])
def test_parse_value_rejects(text):
    with pytest.raises(ValueError, match="cannot read"):
        parse_value(text)


def test_parse_assignment():
    assert parse_assignment("beta1=pi/4") == ("beta1", pytest.approx(math.pi / 4))
    with pytest.raises(ParameterError, match="unknown parameter 'bta1'"):
        parse_assignment("bta1=1")
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_assignment("beta1")
    with pytest.raises(ParameterError, match=r"beta1 = 'x': .*unit: rad"):
        parse_assignment("beta1=x")


def test_toml_round_trip(tmp_path):
    p = preset("fig9", M2=120.0)
    path = tmp_path / "p.toml"
    save_toml(p, path)
    assert load_toml(path) == p


def test_toml_preset_and_expressions(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('preset = "fig8"\nbeta1 = "pi/6"\nM2 = 60\n')
    p = load_toml(path)
    assert p.beta1 == pytest.approx(math.pi / 6)
    assert p.M2 == 60.0 and p.kpsi1 == 5e4


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("kpsi = 5e4\n", "unknown parameter 'kpsi'"),
        ('M1 = "heavy"\n', "M1 = 'heavy': expected a number (unit: kg)"),
        ("M1 = true\n", "M1 = True: expected a number (unit: kg)"),
        ("M1 = -60\n", "M1 = -60.0: must be > 0 (unit: kg)"),
        ("M1 = [60, 'a']\n", "expected a number or a list of numbers"),
        ("M1 = \n", "not valid TOML"),
        ('preset = "nope"\n', "unknown preset 'nope'"),
    ],
)
def test_toml_errors(tmp_path, content, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    with pytest.raises(ParameterError) as info:
        load_toml(path)
    assert fragment in str(info.value)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="cannot read parameter file"):
        load_toml(tmp_path / "none.toml")
