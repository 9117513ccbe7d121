"""What the options build: the parameter set and motor data of a command, checked.

A command's inputs are the embedded preset (``--preset``, or the ``preset`` key of the
``--config`` file when ``--preset`` is not given; both given and different is an error),
the file's parameters and ``[motor1]`` / ``[motor2]`` tables over it, and ``--set``
assignments over both (``NAME=VALUE`` or ``motorN.FIELD=VALUE``; syntax:
:mod:`vibrosync.syntax`).  Every command then applies the simulator's physical limits
(:func:`check_physical`).  Bad input raises :class:`~vibrosync.errors.CliError` or the
library's own error, one line each (:mod:`vibrosync.cli.app`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vibrosync.errors import CliError, ParameterError
from vibrosync.syntax import parse_motor_assignment
from vibrosync.theory.params import Params, load_config, parse_assignment, preset, read_toml

__all__ = [
    "effective_preset",
    "build_inputs",
    "build_params",
    "build_motors",
    "require_scalar",
    "scalar_params",
    "check_physical",
    "check_t_end",
    "given_option",
]


def given_option(option: str) -> bool:
    """True if the user gave the option of parameter ``option`` on the command line (False
    outside a command)."""
    try:
        from typer.main import get_current_context
    except ImportError:  # pragma: no cover - another typer layout
        return False
    return get_current_context(silent=True) is not None and _given(option)


def _given(option: str) -> bool:
    """True if the user gave the option ``option`` (a parameter name) on the command line."""
    try:
        from typer._click.core import ParameterSource
        from typer.main import get_current_context

        ctx = get_current_context(silent=True)
    except ImportError:  # pragma: no cover - another typer layout: assume given
        return True
    if ctx is None:
        return True
    return ctx.get_parameter_source(option) not in (ParameterSource.DEFAULT, None)


def effective_preset(preset_name: str, config: Path | None) -> str:
    """The preset the set is built on: ``--preset``, or the config file's ``preset`` key
    when ``--preset`` was not given; both given and different is an error."""
    if config is None:
        return preset_name
    data = read_toml(config)
    in_file = data.get("preset")
    if not isinstance(in_file, str):  # absent, or a wrong type that from_mapping reports
        return preset_name
    if _given("preset_name") and in_file != preset_name:
        raise CliError(
            f"--preset {preset_name} conflicts with preset = {in_file!r} in {str(config)!r}; "
            "give only one of them"
        )
    return str(in_file)


def build_inputs(
    preset_name: str, config: Path | None, sets: Sequence[str] | None
) -> tuple[Params, dict[str, float]]:
    """Parameters and motor data from ``--preset`` (or the file's ``preset`` key),
    ``--config`` (with its ``[motor1]`` / ``[motor2]`` tables) and ``--set`` (``NAME=VALUE``
    or ``motorN.FIELD=VALUE``, which win over the file).

    An explicit ``--preset`` that differs from the file's ``preset`` key is an error.
    """
    motors: dict[str, float] = {}
    if config is not None:
        # the file's `preset = ...` key applies when --preset is not given (both: an error)
        loaded = load_config(config, base=effective_preset(preset_name, config))
        params = loaded.params
        motors.update(loaded.motors)
    else:
        params = preset(preset_name)
    changes: dict[str, float] = {}
    for item in sets or ():
        motor = parse_motor_assignment(item)
        if motor is not None:
            motors[motor[0]] = motor[1]
            continue
        name, value = parse_assignment(item)
        changes[name] = value
    return (params.replace(**changes) if changes else params), motors


def build_params(preset_name: str, config: Path | None, sets: Sequence[str] | None) -> Params:
    """Parameters from ``--preset`` (or the file's ``preset`` key), ``--config``, ``--set``.

    For the commands without motors: a ``--set motorN.FIELD`` is refused; a file's motor
    tables are read (and checked for form) but have nothing to act on.
    """
    for item in sets or ():
        motor = parse_motor_assignment(item)
        if motor is not None:
            raise CliError(
                f"--set {item}: motor data apply to simulate, lock-range and sweep --simulate"
            )
    return build_inputs(preset_name, config, sets)[0]


def build_motors(params: Params, kind: str, overrides: dict[str, float]) -> tuple[Any, Any]:
    """The Table 2 motors of ``kind`` sized to ``params`` with ``overrides`` applied."""
    from vibrosync.machine.motors import apply_motor_overrides
    from vibrosync.simulation import default_motors

    pair = default_motors(params, kind=kind)
    if overrides and kind == "ideal":
        raise CliError("--motor ideal: ideal drives take no motor data (give --motor kloss|dq)")
    return apply_motor_overrides(pair, overrides) if overrides else pair


def require_scalar(params: Params) -> None:
    """Refuse an array-valued parameter set (only ``sweep`` takes those)."""
    if not params.is_scalar:
        raise CliError("this command needs scalar parameters (use `vibrosync sweep` for arrays)")


def scalar_params(preset_name: str, config: Path | None, sets: Sequence[str] | None) -> Params:
    """:func:`build_params`, checked to be a single (scalar) parameter set."""
    params = build_params(preset_name, config, sets)
    require_scalar(params)
    return params


def check_physical(params: Params) -> list[str]:
    """The simulator's limits on the machine (:func:`~vibrosync.machine.dynamics.
    check_mechanics`), applied in every command.

    A bare IB of no mass (M2 <= mo1 + mo2; M2 includes the EBs, Section 2) is refused.  A
    J2 below the EBs' share is flagged, not refused: the closed forms treat rl and J2 as
    independent, as the paper's Fig. 6-7 do (rl up to 6), while the simulator refuses
    such a set.  Returns the warnings.
    """
    from vibrosync.machine.layout import check_mechanics

    try:
        check_mechanics(params)
    except ParameterError as exc:
        if exc.field_name != "J2":
            raise
        return [f"{exc}: no body has this inertia, the simulator refuses the set; the closed "
                "forms are evaluated as in the paper"]
    return []


def check_t_end(t_end: float, option: str = "--t-end") -> None:
    """Refuse a run length that is not finite and positive."""
    if not (math.isfinite(t_end) and t_end > 0):
        raise CliError(f"{option} = {t_end!r}: must be finite and > 0 (unit: s)")
