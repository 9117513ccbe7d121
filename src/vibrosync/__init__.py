"""vibrosync: vibrating machines driven by self-synchronizing eccentric-rotor exciters.

The public API is re-exported here by name.  Parameters and conventions load at once;
the other names load their module on first use (``vibrosync.simulate`` imports Numba and
the simulator only when touched), so ``import vibrosync`` and the CLI stay fast.

See the module docstrings for the equations of Hou et al., *Machines* 2025, 13, 534 that
each function implements.
"""

from __future__ import annotations

import importlib
from typing import Any

from vibrosync.conventions import CONSISTENT as CONSISTENT
from vibrosync.conventions import PAPER as PAPER
from vibrosync.conventions import Convention as Convention
from vibrosync.params import PRESETS as PRESETS
from vibrosync.params import ParameterError as ParameterError
from vibrosync.params import Params as Params
from vibrosync.params import load_toml as load_toml
from vibrosync.params import preset as preset
from vibrosync.params import save_toml as save_toml

__version__ = "0.1.0"

#: name -> module of the lazily loaded public API
_LAZY = {
    # modal analysis (Eq. 11-14)
    "natural_frequencies": "modal",
    "modes": "modal",
    # steady-state response (Eq. 10, 15)
    "amplification": "response",
    "frf": "response",
    "steady_state": "response",
    "amplitudes": "response",
    "amplitude_curve": "response",
    "poles": "response",
    "trajectory": "response",
    "trajectory_size_ratio": "response",
    # synchronization theory (Eq. 20-27) and first-order vibrational torques
    "sync_coefficients": "synchronization",
    "synchronous_phase": "synchronization",
    "vibrational_torques": "synchronization",
    # motors
    "IdealDrive": "machine.motors",
    "KlossMotor": "machine.motors",
    "DQMotor": "machine.motors",
    "table2_motors": "machine.motors",
    "with_supply_frequency": "machine.motors",
    # simulation (Section 7)
    "simulate": "simulation",
    "Kick": "simulation",
    "paper_kick": "simulation",
    "default_motors": "simulation",
    "SimulationResult": "simulation",
    # locking range, numerical averaging
    "bracket_lock_range": "analysis.locking",
    "simulated_lock_range": "analysis.locking",
    "averaged_phase_dynamics": "analysis.averaging",
    "mechanical_coupling": "analysis.averaging",
    # sweeps (the function itself is vibrosync.sweep.sweep: the submodule owns the name)
    "Grid": "sweep",
    "MonteCarlo": "sweep",
    "open_sweep": "sweep",
    # the main job
    "reproduce": "report",
}

__all__ = [
    "CONSISTENT",
    "PAPER",
    "Convention",
    "PRESETS",
    "ParameterError",
    "Params",
    "load_toml",
    "preset",
    "save_toml",
    "__version__",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vibrosync' has no attribute {name!r}")
    # not cached in this namespace: the module's current object is always returned
    return getattr(importlib.import_module(f"vibrosync.{module}"), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))

