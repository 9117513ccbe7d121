"""Numeric constants and helpers shared by every layer (layer 0: imports nothing from the
package)."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["TWO_PI", "wrap_pi"]

TWO_PI = 2.0 * math.pi


def wrap_pi(a: Any) -> Any:
    """Angle(s) wrapped to [-pi, pi), rad: (a + pi) mod 2 pi - pi (floats or arrays)."""
    return (a + math.pi) % TWO_PI - math.pi
