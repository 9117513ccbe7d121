"""Shared fixtures of the test suite."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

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
