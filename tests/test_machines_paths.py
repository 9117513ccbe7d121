"""Field paths of a described machine (vibrosync.machines.paths): the names sweep axes use."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from vibrosync.errors import ParameterError
from vibrosync.machines import field_paths, load_machine, with_values
from vibrosync.machines.paths import path_unit

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "machines"


@pytest.fixture(scope="module")
def screen():
    return load_machine(EXAMPLES / "linear-screen.toml")


def test_paths_use_the_files_names_and_units(screen):
    paths = field_paths(screen)
    for p in ("speed", "g", "body.screen.mass", "body.screen.com.y",
              "support.spring-rear-left.kx", "exciter.motor-2.at.x",
              "exciter.motor-1.motor.f_supply"):
        assert p in paths
    assert path_unit(screen, "support.spring-rear-left.kx") == "N/m"
    assert path_unit(screen, "exciter.motor-1.mass") == "kg"
    assert path_unit(screen, "exciter.motor-1.motor.f_supply") == "Hz"
    assert not any(p.endswith((".direction", ".harmonic", ".name")) for p in paths)


def test_with_values_changes_only_the_named_numbers(screen):
    m = with_values(screen, {"exciter.motor-1.at.y": 0.7, "body.screen.inertia": 250.0,
                             "speed": 90.0})
    assert m.exciters[0].at == (screen.exciters[0].at[0], 0.7)
    assert m.bodies[0].inertia == 250.0 and m.speed == 90.0
    assert m.exciters[1] == screen.exciters[1] and m.supports == screen.supports
    assert screen.replace(**{"exciter.motor-1.at.y": 0.7, "body.screen.inertia": 250.0,
                             "speed": 90.0}) == m


def test_a_named_motors_supply_frequency_moves_its_synchronous_speed(screen):
    """The named motor is sized, then its supply changed as a constant-V/f inverter does:
    synchronous speed 2 pi f / p at the new frequency."""
    m = screen.replace(**{"exciter.motor-2.motor.f_supply": 30.0})
    motor = m.exciters[1].motor
    assert motor.f_supply == 30.0
    assert motor.synchronous_speed == pytest.approx(2 * math.pi * 30.0 / motor.pole_pairs,
                                                    rel=1e-12)
    assert m.exciters[0].motor == "kloss"  # the other one keeps its name


@pytest.mark.parametrize(("path", "text"), [
    ("body.screen.mas", "did you mean 'body.screen.mass'"),
    ("body.deck.mass", "no body 'deck' (the machine's bodies: screen)"),
    ("exciter.motor-1.direction", "not a swept number"),
    ("exciter.motor-1.at", "sweep exciter.motor-1.at.x or exciter.motor-1.at.y"),
    ("spead", "did you mean 'speed'"),
])
def test_bad_paths_are_one_line_naming_them(screen, path, text):
    with pytest.raises(ParameterError) as err:
        with_values(screen, {path: 1.0})
    assert text in str(err.value) and "\n" not in str(err.value)
    assert err.value.field_name == path
