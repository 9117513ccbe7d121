"""Any planar machine: descriptions, linear analysis, synchronization, generated equations.

* :mod:`~vibrosync.machines.description`: :class:`Body`, :class:`Support`, :class:`Exciter`,
  :class:`Machine` (frozen, validated; frames and conventions);
* :mod:`~vibrosync.machines.files`: TOML files (:func:`load_machine`, :func:`save_machine`);
* :mod:`~vibrosync.machines.builtin`: :func:`paper`, the paper's machine from any Params;
* :mod:`~vibrosync.machines.linear`: M, K, C, :func:`modes`, :func:`response` (points,
  strokes, g-levels, support forces);
* :mod:`~vibrosync.machines.sync`: Blekhman's first-order :func:`synchronization`;
* :mod:`~vibrosync.machines.paths`: field paths (``body.screen.mass``, ...) and
  :func:`with_values`, the machine of one sweep point;
* :mod:`~vibrosync.machines.equations`, :mod:`~vibrosync.machines.compiled`,
  :mod:`~vibrosync.machines.stepper`: Lagrange's equations with SymPy, the generated
  compiled right-hand side and stepper, cached per machine structure;
* :mod:`~vibrosync.machines.simulate`: :func:`simulate_machine` (loaded on first use);
* :mod:`~vibrosync.machines.averaging`: :func:`machine_averaging`, the numerical averaging
  (locking curve) of two exciters at any integer harmonics (loaded on first use).

Layers: descriptions, linear analysis and synchronization belong to the machine layer
(2), the generated stepper to the integrators (3), the simulation to layer 4, the averaging
to layer 5.
"""

from __future__ import annotations

import importlib
from typing import Any

from vibrosync.machines.builtin import paper, paper_params
from vibrosync.machines.description import (
    EXCITER_INERTIA,
    GROUND,
    MOTOR_NAMES,
    Body,
    Exciter,
    Machine,
    Support,
    Totals,
)
from vibrosync.machines.files import (
    load_machine,
    machine_from_mapping,
    machine_to_mapping,
    save_machine,
)
from vibrosync.machines.linear import linear_model, modes, response
from vibrosync.machines.paths import check_paths, field_paths, with_values
from vibrosync.machines.sync import (
    operating_phases,
    synchronization,
    vibration_loads,
    vibrational_torques,
)

_LAZY = {
    "simulate_machine": "simulate",
    "MachineKick": "simulate",
    "MachineSimulation": "results",
    "machine_averaging": "averaging",
    "MachineAveraging": "averaging",
}

__all__ = [
    "Body",
    "Support",
    "Exciter",
    "Machine",
    "Totals",
    "GROUND",
    "EXCITER_INERTIA",
    "MOTOR_NAMES",
    "paper",
    "paper_params",
    "load_machine",
    "save_machine",
    "machine_from_mapping",
    "machine_to_mapping",
    "linear_model",
    "modes",
    "response",
    "synchronization",
    "operating_phases",
    "field_paths",
    "check_paths",
    "with_values",
    "vibrational_torques",
    "vibration_loads",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vibrosync.machines' has no attribute {name!r}")
    return getattr(importlib.import_module(f"vibrosync.machines.{module}"), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
