"""Field paths of a described machine: the names a sweep axis gives its numbers.

A path names one number of a :class:`~vibrosync.machines.description.Machine` with the
names its TOML file uses (:mod:`vibrosync.machines.files`):

====================================  ===============================================
``speed``, ``g``                      the machine's base speed (rad/s), gravity (m/s^2)
``body.NAME.FIELD``                   ``mass``, ``inertia``; ``com.x``, ``com.y``,
                                      ``position.x``, ``position.y``
``support.NAME.FIELD``                ``kx``, ``ky``, ``kpsi``, ``cx``, ``cy``, ``cpsi``,
                                      ``angle``; ``at.x`` ... ``other_at.y``
``exciter.NAME.FIELD``                ``mass``, ``radius``, ``inertia``, ``friction``;
                                      ``at.x``, ``at.y``
``exciter.NAME.motor.FIELD``          a field of the exciter's motor
                                      (:func:`vibrosync.machine.motors.motor_fields`)
====================================  ===============================================

:func:`check_paths` refuses a path that names nothing (one line naming it, with the
nearest valid path) before anything runs; :func:`with_values` builds the machine of one
point through ``dataclasses.replace`` of the frozen, validated descriptions, so a value a
description refuses (a negative mass) raises its own :class:`~vibrosync.errors.
ParameterError` naming the entry, field, value and unit.

Motors.  An exciter whose motor is a name ("kloss", "dq", "ideal") gets the motor sized
to the point's machine (:func:`vibrosync.machines.motors.sized_motors`, after the point's
other changes) before a motor field is replaced, as the run of that machine would size
it; ``f_supply`` changes as a constant-V/f inverter changes it
(:func:`vibrosync.machine.motors.replace_motor_field`), as ``lock-range --machine`` does.
The integer fields (``direction``, ``harmonic``) and the names are not swept.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Mapping
from typing import Any

from vibrosync.errors import ParameterError
from vibrosync.machines.description import Body, Exciter, Machine, Support

__all__ = ["KINDS", "check_paths", "field_paths", "path_unit", "with_values"]

#: Path prefix -> (Machine attribute, description class).
KINDS: dict[str, tuple[str, type]] = {"body": ("bodies", Body), "support": ("supports", Support),
                                      "exciter": ("exciters", Exciter)}
_TOP = ("speed", "g")
_TOP_UNITS = {"speed": "rad/s", "g": "m/s^2"}
_AXES = ("x", "y")


def _numeric_fields(cls: type) -> list[tuple[str, str]]:
    """(path tail, unit) of the swept fields of a description class."""
    out = []
    for f in dataclasses.fields(cls):
        rule = f.metadata.get("rule")
        if rule in ("any", "positive", "nonnegative"):
            out.append((f.name, f.metadata["unit"]))
        elif rule == "point":
            out += [(f"{f.name}.{a}", f.metadata["unit"]) for a in _AXES]
    return out


def _motor_of(machine: Machine, index: int) -> Any:
    e = machine.exciters[index]
    if not isinstance(e.motor, str):
        return e.motor
    from vibrosync.machines.motors import sized_motors

    return sized_motors(machine)[index]


def _catalogue(machine: Machine) -> dict[str, str]:
    """Every path of ``machine`` -> its unit."""
    from vibrosync.machine.motors import motor_fields

    out = {k: _TOP_UNITS[k] for k in _TOP}
    for kind, (attr, cls) in KINDS.items():
        tails = _numeric_fields(cls)
        for item in getattr(machine, attr):
            out.update({f"{kind}.{item.name}.{t}": u for t, u in tails})
    for e in machine.exciters:
        # a named motor's fields are those of the model it is sized as (no sizing here)
        motor = _named_motor_class(e.motor) if isinstance(e.motor, str) else e.motor
        units = {f.name: str(f.metadata.get("unit", "")) for f in dataclasses.fields(motor)}
        out.update({f"exciter.{e.name}.motor.{a}": units.get(a, "")
                    for a in motor_fields(motor)})
    return out


def _named_motor_class(name: str) -> type:
    """The model class a motor name is sized as (:func:`vibrosync.machines.motors.
    sized_motors`; :data:`vibrosync.machines.description.MOTOR_NAMES`)."""
    from vibrosync.machines.files import _MOTOR_CLASSES  # the file reader's table

    return _MOTOR_CLASSES[name]


def field_paths(machine: Machine) -> tuple[str, ...]:
    """Every path that names a number of ``machine`` (module docstring)."""
    return tuple(_catalogue(machine))


def path_unit(machine: Machine, path: str) -> str:
    """The unit of ``path`` (checked)."""
    check_paths(machine, [path])
    return _catalogue(machine)[path]


def check_paths(machine: Machine, paths: Any) -> None:
    """Raise one :class:`ParameterError` naming the first path of ``paths`` that names no
    number of ``machine``: the entry it names when there is no such entry, else the
    nearest valid path."""
    known = _catalogue(machine)
    for path in paths:
        path = str(path)
        if path in known:
            continue
        parts = path.split(".")
        where = f"machine {machine.name!r}: sweep axis {path!r}"
        if parts[0] in KINDS and len(parts) >= 3:
            attr = KINDS[parts[0]][0]
            names = [it.name for it in getattr(machine, attr)]
            if parts[1] not in names:
                raise ParameterError(f"{where}: no {parts[0]} {parts[1]!r} (the machine's "
                                     f"{attr}: {', '.join(names) or 'none'})",
                                     field_name=path)
            prefix = f"{parts[0]}.{parts[1]}."
            own = [k[len(prefix):] for k in known if k.startswith(prefix)]
            tail = path[len(prefix):]
            cls = KINDS[parts[0]][1]
            rules = {f.name: f.metadata.get("rule") for f in dataclasses.fields(cls)}
            if rules.get(tail) == "point":
                raise ParameterError(f"{where}: {tail!r} is a point: sweep {path}.x or "
                                     f"{path}.y", field_name=path)
            if tail in rules:
                raise ParameterError(f"{where}: {tail!r} of {parts[0]} {parts[1]!r} is not a "
                                     "swept number (names, direction, harmonic and motor "
                                     "kinds are the machine's structure)", field_name=path)
            hint = difflib.get_close_matches(tail, own, n=1, cutoff=0.5)
            tip = (f"; did you mean {prefix + hint[0]!r}?" if hint
                   else f" (its fields: {', '.join(own)})")
            raise ParameterError(f"{where}: {tail!r} is no field of {parts[0]} "
                                 f"{parts[1]!r}{tip}", field_name=path)
        hint = difflib.get_close_matches(path, list(known), n=1, cutoff=0.6)
        tip = (f"; did you mean {hint[0]!r}?" if hint else
               " (expected speed, g, body.NAME.FIELD, support.NAME.FIELD, "
               "exciter.NAME.FIELD or exciter.NAME.motor.FIELD)")
        raise ParameterError(f"{where} names no field of the machine{tip}", field_name=path)


def _set_point(value: tuple[float, float], axis: str, number: float) -> tuple[float, float]:
    return (number, value[1]) if axis == "x" else (value[0], number)


def with_values(machine: Machine, changes: Mapping[str, Any]) -> Machine:
    """``machine`` with the numbers named by the paths of ``changes`` replaced (module
    docstring: validated by the descriptions; motor fields after the other changes)."""
    check_paths(machine, changes)
    top: dict[str, Any] = {}
    items: dict[str, dict[str, dict[str, Any]]] = {k: {} for k in KINDS}
    motors: dict[str, dict[str, Any]] = {}
    for path, value in changes.items():
        parts = path.split(".")
        if len(parts) == 1:
            top[path] = value
            continue
        kind, name, rest = parts[0], parts[1], parts[2:]
        if kind == "exciter" and rest[0] == "motor":
            motors.setdefault(name, {})[rest[1]] = value
        else:
            items[kind].setdefault(name, {})[".".join(rest)] = value
    kw: dict[str, Any] = dict(top)
    for kind, per_item in items.items():
        if not per_item:
            continue
        attr = KINDS[kind][0]
        new = []
        for item in getattr(machine, attr):
            fields_ = per_item.get(item.name)
            if fields_:
                repl: dict[str, Any] = {}
                for tail, value in fields_.items():
                    head, _, axis = tail.partition(".")
                    if axis:
                        value = _set_point(repl.get(head, getattr(item, head)), axis,
                                           value)
                    repl[head] = value
                item = dataclasses.replace(item, **repl)
            new.append(item)
        kw[attr] = tuple(new)
    out = dataclasses.replace(machine, **kw) if kw else machine
    if motors:
        from vibrosync.machine.motors import replace_motor_field

        for name, fields_ in motors.items():
            i = out.exciter_index(name)
            motor = _motor_of(out, i)
            for attr, value in fields_.items():
                motor = replace_motor_field(motor, attr, value, label=f"exciter {name!r}")
            out = out.with_exciter(name, motor=motor)
    return out
