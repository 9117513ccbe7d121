"""Parameter files: TOML in, TOML out (the ``--config`` of every command).

A file holds :class:`~vibrosync.theory.paramset.Params` field names at top level (or in a
``[params]`` table), numbers as TOML numbers or expression strings (``"pi/3"``, the
syntax of :mod:`vibrosync.syntax`), an optional ``preset = "fig8"`` naming the base set
(:mod:`~vibrosync.theory.presets`) and optional ``[motor1]`` / ``[motor2]`` tables of
motor data (:func:`load_config`).  Every error names the file.  Imports: layer 0 and the
theory's paramset and presets modules.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.syntax import MOTOR_TABLES, parse_value
from vibrosync.theory.paramset import Params, _unknown_message, field_names, field_unit
from vibrosync.theory.presets import preset

__all__ = [
    "ParameterFile",
    "load_config",
    "read_toml",
    "from_mapping",
    "load_toml",
    "save_toml",
]


def _motor_tables(data: dict[str, Any], source: str) -> dict[str, float]:
    """Pop the ``[motor1]`` / ``[motor2]`` tables of a parameter file: {"motorN.FIELD": v}.

    Values are numbers or expression strings such as ``"pi/2"``; anything else is refused
    here, the field names and values by the motor model when it is built.
    """
    out: dict[str, float] = {}
    for table in MOTOR_TABLES:
        if table not in data:
            continue
        entries = data.pop(table)
        if not isinstance(entries, dict):
            raise ParameterError(
                f"{source}: {table} = {entries!r}: expected a table [{table}] of motor fields",
                field_name=table,
            )
        for key, raw in entries.items():
            name = f"{table}.{key}"
            if isinstance(raw, str):
                try:
                    raw = parse_value(raw)
                except ValueError:
                    raise ParameterError(
                        f"{source}: {name} = {raw!r}: expected a number", field_name=name
                    ) from None
            elif isinstance(raw, bool) or not isinstance(raw, (int, float)):
                raise ParameterError(
                    f"{source}: {name} = {raw!r}: expected a number", field_name=name
                )
            out[name] = float(raw)
    return out


@dataclass(frozen=True)
class ParameterFile:
    """A parameter file: the parameter set and the motor data of its [motor1]/[motor2]."""

    params: Params
    motors: Mapping[str, float]  #: {"motor1.FIELD": value, ...} (SI units of the field)


def load_config(path: str | Path, *, base: str = "table1") -> ParameterFile:
    """Read a parameter file (:func:`load_toml`) with its ``[motor1]`` / ``[motor2]`` tables.

    Example::

        preset = "fig9"
        kpsi1 = 4.5e4
        [motor2]
        f_supply = 47.17      # Hz, detuned at constant V/f
        rotor_inertia = 0.004 # kg*m^2
    """
    path = Path(path)
    data = read_toml(path)
    motors = _motor_tables(data, str(path))
    return ParameterFile(_from_mapping(data, str(path), base), motors)


def _from_mapping(data: Mapping[str, Any], source: str, base: str = "table1") -> Params:
    data = dict(data)
    base = data.pop("preset", base)
    if not isinstance(base, str):
        raise ParameterError(f"{source}: preset = {base!r}: expected a preset name string")
    if "params" in data and isinstance(data["params"], dict):
        nested = data.pop("params")
        data.update(nested)
    values: dict[str, Any] = {}
    for key, raw in data.items():
        if key not in field_names():
            raise ParameterError(f"{source}: {_unknown_message(key)}", field_name=key)
        unit = field_unit(key)
        if isinstance(raw, str):
            try:
                raw = parse_value(raw)
            except ValueError:
                raise ParameterError(
                    f"{source}: {key} = {raw!r}: expected a number (unit: {unit})",
                    field_name=key,
                ) from None
        elif isinstance(raw, list):
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in raw):
                raise ParameterError(
                    f"{source}: {key} = {raw!r}: expected a number or a list of numbers "
                    f"(unit: {unit})",
                    field_name=key,
                )
            raw = np.asarray(raw, dtype=float)
        elif isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise ParameterError(
                f"{source}: {key} = {raw!r}: expected a number (unit: {unit})", field_name=key
            )
        values[key] = raw
    try:
        return preset(base, **values)
    except ParameterError as exc:
        raise ParameterError(f"{source}: {exc}", field_name=exc.field_name) from None


def read_toml(path: str | Path, what: str = "parameter file") -> dict[str, Any]:
    """The raw table of a TOML file, a parameter file unless ``what`` says otherwise (e.g.
    "machine file"; errors name it and the file: missing, a folder, not UTF-8, not
    TOML)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(
            f"cannot read {what} {str(path)!r}: not UTF-8 text (byte {exc.start}); "
            "save it as UTF-8"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {' '.join(str(exc).split())}") from None


def from_mapping(
    data: Mapping[str, Any], source: str = "mapping", *, base: str = "table1"
) -> Params:
    """A parameter set from a table as :func:`load_toml` reads it (``source`` names it in
    error messages); its ``preset`` key, if any, replaces ``base``."""
    return _from_mapping(data, source, base)


def load_toml(path: str | Path, *, base: str = "table1") -> Params:
    """Read a parameter set from TOML.

    The file holds field names at top level (or in a ``[params]`` table); numbers may be
    written as TOML numbers or as strings such as ``"pi/3"``.  An optional
    ``preset = "fig8"`` names the base set (default ``base``, itself ``table1``).
    Unknown keys and wrong types raise :class:`ParameterError`.  ``[motor1]`` /
    ``[motor2]`` tables (motor data, :func:`load_config`) are checked and left out.
    """
    return load_config(path, base=base).params



def save_toml(params: Params, path: str | Path) -> None:
    """Write every field of ``params`` to a TOML file that :func:`load_toml` reads back."""
    import tomli_w

    from vibrosync._io import atomic_write_text

    atomic_write_text(path, tomli_w.dumps(params.to_dict()), what="parameter file")
