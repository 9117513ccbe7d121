"""Shared fixtures of the test suite."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner, Result


@pytest.fixture(scope="session")
def cli() -> Callable[..., Result]:
    """``cli("simulate", "--json", ...)``: the vibrosync command line in this process
    (Typer's runner; stdout and stderr apart)."""
    from vibrosync.cli import app

    runner = CliRunner()

    def invoke(*args: Any) -> Result:
        return runner.invoke(app, [str(a) for a in args])

    return invoke


@pytest.fixture(scope="session")
def wrap() -> Callable[[float], float]:
    """Angle wrapped to [-pi, pi), rad."""
    return lambda a: (a + math.pi) % (2 * math.pi) - math.pi


def _random_states(rng: np.random.Generator, n: int,
                   angles: tuple[float, float] = (3.0, 3.0)) -> np.ndarray:
    """n random states of the paper machine (16 mechanical coordinates and velocities):
    displacements ~1e-2, velocities ~0.5, rotor speeds ~50 and ~150 rad/s, rotor angles of
    the given scales (rad; thousands reach the fast RHS's sincos argument reduction)."""
    scale = np.array([1e-2] * 6 + list(angles) + [0.5] * 6 + [50.0, 150.0])
    return rng.normal(size=(n, 16)) * scale


@pytest.fixture(scope="session")
def random_states() -> Callable[..., np.ndarray]:
    """``random_states(rng, n, angles=(3.0, 3.0))``: random machine states (above)."""
    return _random_states
