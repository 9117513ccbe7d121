"""Machine descriptions in TOML files: reading, writing, one-line errors.

Layout (every value SI; a number may also be a string such as ``"pi/3"``,
:func:`vibrosync.syntax.parse_value`)::

    name = "linear-screen"
    description = "what it shows"
    speed = 104.72            # base speed, rad/s (or speed_rpm = 1000)
    g = 9.81
    exciter_inertia = "absolute"

    [[bodies]]
    name = "screen"
    mass = 480.0              # kg, bare body
    inertia = 60.0            # kg*m^2 about its centre of mass
    com = [0.0, 0.0]          # centre of mass in the body frame, m

    [[supports]]
    name = "spring-1"
    body = "screen"           # body A
    other = "ground"          # body B or "ground"
    at = [-0.8, -0.3]         # attachment in body A's frame, m
    kx = 5.0e4                # N/m along the support's axes (angle, rad)
    ky = 5.0e4
    cx = 200.0                # N*s/m

    [[exciters]]
    name = "left"
    body = "screen"
    at = [-0.25, 0.0]         # shaft in the host's frame, m
    mass = 6.0                # kg
    radius = 0.05             # m
    direction = 1             # +1 counter-clockwise, -1 clockwise
    harmonic = 1
    motor = "kloss"           # or { model = "kloss", f_supply = 50, ... }

The fields are those of :mod:`vibrosync.machines.description`; a motor table holds
``model`` ("kloss", "dq", "ideal", "free") and the fields of that model
(:mod:`vibrosync.machine.motors`).  Every error is one line naming the file, the entry,
the field, the value and the unit.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from vibrosync.errors import ParameterError
from vibrosync.machine import motors as _motors
from vibrosync.machines.description import (
    MOTOR_NAMES,
    Body,
    Exciter,
    Machine,
    Support,
)
from vibrosync.syntax import parse_value

__all__ = ["load_machine", "machine_from_mapping", "machine_to_mapping", "machine_to_toml",
           "save_machine",
           "motor_from_mapping", "motor_to_mapping"]

_RPM = math.pi / 30.0
_MOTOR_CLASSES = {"kloss": _motors.KlossMotor, "dq": _motors.DQMotor,
                  "ideal": _motors.IdealDrive, "free": _motors.FreeRotor}
_TOP = ("name", "description", "speed", "speed_rpm", "g", "exciter_inertia", "bodies",
        "supports", "exciters")


def _init_fields(cls: type) -> list[dataclasses.Field[Any]]:
    return [f for f in dataclasses.fields(cls) if f.init]


def _unknown(where: str, key: str, allowed: list[str]) -> ParameterError:
    near = difflib.get_close_matches(key, allowed, n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else f" (expected one of {', '.join(allowed)})"
    return ParameterError(f"{where}: unknown key {key!r}{hint}", field_name=key)


def _value(where: str, key: str, raw: Any, unit: str) -> Any:
    """A TOML value: numbers as given, numeric strings parsed, lists element-wise."""
    if isinstance(raw, str) and unit not in ("",):
        try:
            return parse_value(raw)
        except ParameterError:
            raise ParameterError(f"{where}: {key} = {raw!r}: expected a number (unit: {unit})",
                                 field_name=key) from None
    if isinstance(raw, list):
        return [_value(where, f"{key}[{i}]", v, unit) for i, v in enumerate(raw)]
    return raw


def _build(cls: type, table: Any, where: str, extra: Mapping[str, Any] | None = None) -> Any:
    if not isinstance(table, Mapping):
        raise ParameterError(f"{where}: expected a table, got {table!r}")
    allowed = {f.name: f for f in _init_fields(cls)}
    kwargs: dict[str, Any] = dict(extra or {})
    for key, raw in table.items():
        if key not in allowed:
            raise _unknown(where, key, list(allowed))
        unit = allowed[key].metadata.get("unit", "")
        kwargs[key] = raw if key in ("name", "body", "other", "motor") else _value(
            where, key, raw, unit)
    missing = [n for n, f in allowed.items() if n not in kwargs
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if missing:
        unit = allowed[missing[0]].metadata.get("unit", "")
        raise ParameterError(f"{where}: missing {missing[0]!r}"
                             + (f" (unit: {unit})" if unit else ""), field_name=missing[0])
    try:
        return cls(**kwargs)
    except TypeError as exc:  # a wrong type the dataclass could not take
        raise ParameterError(f"{where}: {exc}") from None


def motor_from_mapping(table: Any, where: str = "motor") -> Any:
    """A motor from its name (a sized default, kept as the name) or its table."""
    if isinstance(table, str):
        if table not in MOTOR_NAMES:
            raise ParameterError(f"{where}: motor = {table!r}: expected one of "
                                 f"{', '.join(MOTOR_NAMES)} or a table", field_name="motor")
        return table
    if not isinstance(table, Mapping) or "model" not in table:
        raise ParameterError(f"{where}: motor = {table!r}: expected a name or a table with "
                             f"'model' ({', '.join(_MOTOR_CLASSES)})", field_name="motor")
    model = table["model"]
    if model not in _MOTOR_CLASSES:
        raise ParameterError(f"{where}: model = {model!r}: expected one of "
                             f"{', '.join(_MOTOR_CLASSES)}", field_name="model")
    rest = {k: v for k, v in table.items() if k != "model"}
    try:
        return _build(_MOTOR_CLASSES[model], rest, f"{where} ({model})")
    except ParameterError as exc:
        msg = str(exc)
        if not msg.startswith(where):
            msg = f"{where} ({model}): {msg}"
        raise ParameterError(msg, field_name=exc.field_name) from None


def motor_to_mapping(motor: Any) -> Any:
    """The inverse of :func:`motor_from_mapping`."""
    if isinstance(motor, str):
        return motor
    for name, cls in _MOTOR_CLASSES.items():
        if type(motor) is cls:
            out: dict[str, Any] = {"model": name}
            for f in _init_fields(cls):
                v = getattr(motor, f.name)
                if isinstance(v, float) and math.isnan(v):
                    continue  # nan = the documented default (e.g. catalogue inertia)
                out[f.name] = v
            return out
    raise ParameterError(f"motor = {motor!r}: cannot be written to a file", field_name="motor")


def machine_from_mapping(data: Mapping[str, Any], source: str = "machine") -> Machine:
    """A :class:`Machine` from a table laid out as the module docstring shows."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"{source}: expected a table")
    for key in data:
        if key not in _TOP:
            raise _unknown(source, key, list(_TOP))
    kw: dict[str, Any] = {}
    for key in ("name", "description", "exciter_inertia"):
        if key in data:
            kw[key] = data[key]
    if "speed" in data and "speed_rpm" in data:
        raise ParameterError(f"{source}: give speed (rad/s) or speed_rpm (r/min), not both",
                             field_name="speed")
    if "speed" in data:
        kw["speed"] = _value(source, "speed", data["speed"], "rad/s")
    if "speed_rpm" in data:
        rpm = _value(source, "speed_rpm", data["speed_rpm"], "r/min")
        if isinstance(rpm, bool) or not isinstance(rpm, (int, float)):
            raise ParameterError(f"{source}: speed_rpm = {rpm!r}: expected a number "
                                 "(unit: r/min)", field_name="speed_rpm")
        kw["speed"] = float(rpm) * _RPM
    if "g" in data:
        kw["g"] = _value(source, "g", data["g"], "m/s^2")
    for key, cls in (("bodies", Body), ("supports", Support), ("exciters", Exciter)):
        items = data.get(key, [])
        if not isinstance(items, list):
            raise ParameterError(f"{source}: {key} must be an array of tables ([[{key}]])",
                                 field_name=key)
        built = []
        for i, table in enumerate(items):
            label = table.get("name", i) if isinstance(table, Mapping) else i
            where = f"{source}: {key[:-1] if key != 'bodies' else 'body'} {label!r}"
            if cls is Exciter and isinstance(table, Mapping) and "motor" in table:
                table = dict(table)
                table["motor"] = motor_from_mapping(table["motor"], where)
            try:
                built.append(_build(cls, table, where))
            except ParameterError as exc:
                msg = str(exc)
                raise ParameterError(msg if msg.startswith(source) else f"{source}: {msg}",
                                     field_name=exc.field_name) from None
        kw[key] = tuple(built)
    try:
        return Machine(**kw)
    except ParameterError as exc:
        raise ParameterError(f"{source}: {exc}", field_name=exc.field_name) from None


def load_machine(path: str | Path) -> Machine:
    """Read a machine description from a TOML file (errors name the file)."""
    from vibrosync.theory.params import read_toml

    return machine_from_mapping(read_toml(path, "machine file"), str(path))


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def machine_to_mapping(machine: Machine) -> dict[str, Any]:
    """The description as the table :func:`machine_from_mapping` reads back."""
    out: dict[str, Any] = {"name": machine.name}
    if machine.description:
        out["description"] = machine.description
    out.update(speed=machine.speed, g=machine.g, exciter_inertia=machine.exciter_inertia)
    for key in ("bodies", "supports", "exciters"):
        rows = []
        for item in getattr(machine, key):
            row = {}
            for f in _init_fields(type(item)):
                v = getattr(item, f.name)
                row[f.name] = motor_to_mapping(v) if f.name == "motor" else _plain(v)
            rows.append(row)
        out[key] = rows
    return out


def machine_to_toml(machine: Machine, header: str = "") -> str:
    """The TOML text of ``machine`` (points on one line), after an optional comment
    ``header`` (each line prefixed with "# ")."""
    import re

    import tomli_w

    text = tomli_w.dumps(machine_to_mapping(machine))
    text = re.sub(r"\[\n\s+([-+0-9.eE]+),\n\s+([-+0-9.eE]+),\n\]", r"[\1, \2]", text)
    lines = [f"# {ln}".rstrip() for ln in header.splitlines()] if header else []
    return "\n".join(lines) + ("\n" if lines else "") + text


def save_machine(machine: Machine, path: str | Path, *, header: str = "") -> None:
    """Write ``machine`` to a TOML file that :func:`load_machine` reads back."""
    from vibrosync._io import atomic_write_text

    atomic_write_text(path, machine_to_toml(machine, header), what="machine file")
