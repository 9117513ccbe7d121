"""Descriptions of planar vibrating machines: rigid bodies, elastic supports, exciters.

A :class:`Machine` is a frozen, validated description (the same as its TOML file, see
:mod:`vibrosync.machines.files`): rigid :class:`Body` objects, :class:`Support` springs and
dampers between two bodies or a body and the ground, and :class:`Exciter` eccentric rotors
carried by the bodies.  Every value is SI; a bad value raises
:class:`~vibrosync.errors.ParameterError` with a one-line message naming the entry, the
field, the value and the unit (``exciter 'left': mass = -3.0: must be > 0 (unit: kg)``).

Frames and conventions
----------------------
* Global frame: x right, y up, angles counter-clockwise.  Every body has a frame whose
  origin sits at ``position`` (global, at rest) with axes parallel to the global ones at
  rest; the body's coordinates ``(x, y, psi)`` are the displacement of that origin from
  rest and the rotation of the frame (counter-clockwise).  The bare body's centre of mass
  is at ``com`` in its frame (default: the frame origin), its moment of inertia
  ``inertia`` is about that centre of mass.
* Exciter i sits with its shaft at ``at`` in its host body's frame.  Its phase phi_i is the
  rotor's angle relative to the host, measured in the rotor's direction of rotation
  (``direction`` +1: counter-clockwise, -1: clockwise), zero when the eccentric points
  along the host's +y axis: the eccentric mass m_i is at ``at + e_i`` with
  ``e_i = r_i (-d_i sin phi_i, cos phi_i)`` (d_i = direction).  For d = -1 this is the
  paper's offset r (sin phi, cos phi) (docs/MODEL.md, "EB offset").  The motor turns the
  rotor relative to its host: its torque Te_i is the generalized force on phi_i and acts
  back on the host (the stator), so the bodies' coordinates receive none of it.
* ``harmonic`` n_i: exciter i runs at n_i times the machine's base speed ``speed``
  (rad/s) in its operating state; exciters of equal harmonic can synchronize at first
  order (:mod:`vibrosync.machines.sync`).
* Own inertia j_i of a rotor about its axis: ``exciter_inertia="absolute"`` (default) gives
  it the kinetic energy 1/2 j_i (psi' + d_i phi_i')^2 of its absolute rotation;
  ``"relative"`` gives 1/2 j_i phi_i'^2 as Eq. 5 of Hou et al. (Machines 2025, 13, 534)
  writes it (:func:`vibrosync.machines.paper`).  The eccentric mass is a point mass either
  way.
* A support acts on the relative displacement d = u_A - u_B of its two attachment points
  (u = displacement of the point from rest; the ground does not move), in the support's
  axes rotated by ``angle`` from the global x axis: force -(kx d_u, ky d_v) along them
  (a spring "along an axis" is ``kx`` with ``ky = 0`` and that angle), and a rotational
  spring kpsi on psi_A - psi_B; dampers cx, cy, cpsi likewise on the velocities.
* Gravity (g down) acts on every mass.  The supports' preload carries the static weight of
  each body with its exciters' masses at their shafts, and the static moment of that
  weight about the body's frame origin, at rest: coordinates are measured from the static
  equilibrium, and what remains is the eccentrics' rotating weight (the torque m g r on
  each rotor) and the change of the static moment's torque with the body's rotation.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError

__all__ = [
    "GROUND",
    "EXCITER_INERTIA",
    "MOTOR_NAMES",
    "Body",
    "Support",
    "Exciter",
    "Machine",
    "Totals",
]

#: Name of the ground in :attr:`Support.other`.
GROUND = "ground"
#: Conventions for the rotors' own inertia (module docstring).
EXCITER_INERTIA = ("absolute", "relative")
#: Motors given by name: sized to the machine's load at its base speed when it runs
#: (:func:`vibrosync.machines.motors.sized_motors`).
MOTOR_NAMES = ("kloss", "dq", "ideal", "free")

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]{0,39}$")


def _meta(unit: str, doc: str, rule: str = "any") -> dict[str, str]:
    return {"unit": unit, "doc": doc, "rule": rule}


def _fld(default: Any, unit: str, doc: str, rule: str = "any") -> Any:
    return field(default=default, metadata=_meta(unit, doc, rule))


def _req(unit: str, doc: str, rule: str = "any") -> Any:
    return field(metadata=_meta(unit, doc, rule))


def _fail(where: str, name: str, value: Any, rule: str, unit: str) -> None:
    raise ParameterError(f"{where}: {name} = {value!r}: {rule} (unit: {unit})",
                         field_name=name)


def _number(where: str, name: str, value: Any, unit: str, rule: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        _fail(where, name, value, "expected a number", unit)
    v = float(value)
    if not math.isfinite(v):
        _fail(where, name, value, "must be finite", unit)
    if rule == "positive" and not v > 0:
        _fail(where, name, value, "must be > 0", unit)
    if rule == "nonnegative" and not v >= 0:
        _fail(where, name, value, "must be >= 0", unit)
    return v


def _point(where: str, name: str, value: Any) -> tuple[float, float]:
    try:
        items = tuple(value)
    except TypeError:
        items = ()
    if len(items) != 2 or isinstance(value, str):
        _fail(where, name, value, "expected two numbers [x, y]", "m")
    return (_number(where, f"{name}[0]", items[0], "m", "any"),
            _number(where, f"{name}[1]", items[1], "m", "any"))


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def _check_name(kind: str, value: Any) -> None:
    if not isinstance(value, str) or not _NAME.match(value) or value == GROUND:
        raise ParameterError(
            f"{kind} name = {value!r}: expected a letter then up to 39 letters, digits, '_' or "
            f"'-' (and not {GROUND!r})", field_name="name")


def _validate(obj: Any, where: str) -> None:
    """Coerce and check every numeric field of a description by its metadata rule."""
    for f in fields(obj):
        rule = f.metadata.get("rule")
        if rule in ("any", "positive", "nonnegative"):
            value = getattr(obj, f.name)
            object.__setattr__(obj, f.name, _number(where, f.name, value, f.metadata["unit"],
                                                    rule))
        elif rule == "point":
            object.__setattr__(obj, f.name, _point(where, f.name, getattr(obj, f.name)))


@dataclass(frozen=True)
class Body:
    """A rigid body (module docstring: frame, coordinates)."""

    name: str = field(metadata={"unit": "", "doc": "Name (a letter, then letters, digits, _ -)."})
    mass: float = _req("kg", "Mass of the bare body (its exciters are counted apart).",
                       "positive")
    inertia: float = _req("kg*m^2", "Moment of inertia of the bare body about its centre of "
                          "mass.", "positive")
    com: tuple[float, float] = _fld((0.0, 0.0), "m", "Centre of mass in the body frame.",
                                    "point")
    position: tuple[float, float] = _fld(
        (0.0, 0.0), "m", "Global position of the body frame's origin at rest (drawing and "
        "global points only: the dynamics do not depend on it).", "point")

    def __post_init__(self) -> None:
        _check_name("body", self.name)
        _validate(self, f"body {self.name!r}")


@dataclass(frozen=True)
class Support:
    """Spring and damper between body ``body`` and ``other`` (a body or the ground)."""

    name: str = field(metadata={"unit": "", "doc": "Name."})
    body: str = field(metadata={"unit": "", "doc": "Body A."})
    other: str = field(default=GROUND, metadata={"unit": "", "doc": "Body B or 'ground'."})
    at: tuple[float, float] = _fld((0.0, 0.0), "m", "Attachment point in body A's frame.",
                                   "point")
    other_at: tuple[float, float] = _fld(
        (0.0, 0.0), "m", "Attachment point in body B's frame (ground: not used; a "
        "displacement of the ground is zero).", "point")
    kx: float = _fld(0.0, "N/m", "Stiffness along the support's first axis.", "nonnegative")
    ky: float = _fld(0.0, "N/m", "Stiffness along the support's second axis.", "nonnegative")
    kpsi: float = _fld(0.0, "N*m/rad", "Rotational stiffness on psi_A - psi_B.", "nonnegative")
    cx: float = _fld(0.0, "N*s/m", "Damping along the first axis.", "nonnegative")
    cy: float = _fld(0.0, "N*s/m", "Damping along the second axis.", "nonnegative")
    cpsi: float = _fld(0.0, "N*m*s/rad", "Rotational damping.", "nonnegative")
    angle: float = _fld(0.0, "rad", "Angle of the support's first axis from the global x "
                        "axis (counter-clockwise).")

    def __post_init__(self) -> None:
        _check_name("support", self.name)
        where = f"support {self.name!r}"
        for key in ("body", "other"):
            value = getattr(self, key)
            if not isinstance(value, str) or not value:
                _fail(where, key, value, "expected a body name", "-")
        if self.body == GROUND:
            _fail(where, "body", self.body, f"body A cannot be {GROUND!r} (put it in 'other')",
                  "-")
        if self.body == self.other:
            _fail(where, "other", self.other, "must differ from body", "-")
        _validate(self, where)
        if not any(getattr(self, k) > 0 for k in ("kx", "ky", "kpsi", "cx", "cy", "cpsi")):
            _fail(where, "kx", self.kx, "a support needs a stiffness or a damping > 0", "N/m")

    @property
    def to_ground(self) -> bool:
        """True when body B is the ground."""
        return self.other == GROUND

    def stiffness_matrix(self) -> np.ndarray:
        """2 x 2 translational stiffness in global axes, R diag(kx, ky) R^T (N/m)."""
        return _axes(self.angle, self.kx, self.ky)

    def damping_matrix(self) -> np.ndarray:
        """2 x 2 translational damping in global axes (N*s/m)."""
        return _axes(self.angle, self.cx, self.cy)


def _axes(angle: float, a: float, b: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([a, b]) @ R.T


def _motor_kind(where: str, motor: Any) -> None:
    if motor is None or (isinstance(motor, str) and motor in MOTOR_NAMES):
        return
    if isinstance(motor, str):
        _fail(where, "motor", motor, f"expected one of {', '.join(MOTOR_NAMES)} or a motor "
              "table", "-")
    if not all(hasattr(motor, a) for a in ("kind", "n_states", "pack", "initial_states")):
        _fail(where, "motor", motor, "is not a motor model", "-")


@dataclass(frozen=True)
class Exciter:
    """An eccentric rotor with its motor (module docstring: phase, direction, harmonic)."""

    name: str = field(metadata={"unit": "", "doc": "Name."})
    body: str = field(metadata={"unit": "", "doc": "Host body."})
    at: tuple[float, float] = _req("m", "Shaft position in the host's frame.", "point")
    mass: float = _req("kg", "Eccentric mass m.", "positive")
    radius: float = _req("m", "Eccentric radius r (the static moment is m r).", "positive")
    inertia: float = _fld(0.0, "kg*m^2", "Own moment of inertia j of the rotor about its "
                          "axis, without m r^2 and without the motor's rotor.", "nonnegative")
    direction: int = field(default=1, metadata={"unit": "1", "doc": "+1 counter-clockwise, "
                                                "-1 clockwise (in the host's frame)."})
    harmonic: int = field(default=1, metadata={"unit": "1", "doc": "Speed ratio n to the "
                                               "machine's base speed."})
    friction: float = _fld(0.0, "N*m*s/rad", "Viscous shaft friction.", "nonnegative")
    motor: Any = field(default="kloss", metadata={
        "unit": "", "doc": "A motor model (vibrosync.machine.motors) or a name: "
        "'kloss', 'dq', 'ideal' (sized to the load at n x speed), 'free'."})

    def __post_init__(self) -> None:
        _check_name("exciter", self.name)
        where = f"exciter {self.name!r}"
        if not isinstance(self.body, str) or not self.body or self.body == GROUND:
            _fail(where, "body", self.body, "expected a body name", "-")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            _fail(where, "direction", self.direction, "must be +1 (counter-clockwise) or -1 "
                  "(clockwise)", "1")
        object.__setattr__(self, "direction", int(self.direction))
        if (isinstance(self.harmonic, bool) or not isinstance(self.harmonic, (int, np.integer))
                or not 1 <= int(self.harmonic) <= 100):
            _fail(where, "harmonic", self.harmonic, "must be an integer from 1 to 100", "1")
        object.__setattr__(self, "harmonic", int(self.harmonic))
        _validate(self, where)
        _motor_kind(where, self.motor)

    @property
    def static_moment(self) -> float:
        """m r, kg*m."""
        return self.mass * self.radius


@dataclass(frozen=True)
class Totals:
    """A body with its exciters' masses lumped at their shafts, about its frame origin.

    mass = m_b + sum m_i; static moment S = m_b c_b + sum m_i s_i (kg*m, body frame);
    inertia J_O = J_b + m_b |c_b|^2 + sum m_i (|s_i|^2 + r_i^2) (+ sum j_i with
    ``exciter_inertia="absolute"``): the rest inertia of the body with its rotors averaged
    over a turn (the paper's M2, J2 of Section 2).  These are what the equations of motion
    and the linear analysis use.
    """

    mass: float
    static_moment: tuple[float, float]
    inertia: float


@dataclass(frozen=True)
class Machine:
    """A planar machine: bodies, supports, exciters (module docstring)."""

    bodies: tuple[Body, ...]
    supports: tuple[Support, ...] = ()
    exciters: tuple[Exciter, ...] = ()
    speed: float = _fld(100.0, "rad/s", "Base speed: exciter i runs at harmonic_i x speed in "
                        "the operating state.", "positive")
    g: float = _fld(9.81, "m/s^2", "Gravitational acceleration (down, -y).", "nonnegative")
    exciter_inertia: str = field(default="absolute", metadata={
        "unit": "", "doc": "'absolute' or 'relative' (module docstring)."})
    name: str = field(default="machine", metadata={"unit": "", "doc": "Name."})
    description: str = field(default="", metadata={"unit": "", "doc": "What it shows."})

    def __post_init__(self) -> None:
        for key, cls in (("bodies", Body), ("supports", Support), ("exciters", Exciter)):
            items = getattr(self, key)
            if isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
                _fail("machine", key, items, f"expected a list of {cls.__name__}", "-")
            items = tuple(items)
            for it in items:
                if not isinstance(it, cls):
                    _fail("machine", key, it, f"expected a {cls.__name__}", "-")
            object.__setattr__(self, key, items)
        if not self.bodies:
            _fail("machine", "bodies", [], "a machine needs at least one body", "-")
        _validate(self, "machine")
        if self.exciter_inertia not in EXCITER_INERTIA:
            _fail("machine", "exciter_inertia", self.exciter_inertia,
                  f"expected one of {', '.join(EXCITER_INERTIA)}", "-")
        names: dict[str, str] = {}
        for kind, items in (("body", self.bodies), ("support", self.supports),
                            ("exciter", self.exciters)):
            for it in items:
                if it.name in names:
                    _fail(f"{kind} {it.name!r}", "name", it.name,
                          f"already used by {_article(names[it.name])} {names[it.name]}", "-")
                names[it.name] = kind
        bodies = {b.name for b in self.bodies}
        for s in self.supports:
            for key in ("body", "other"):
                v = getattr(s, key)
                if v != GROUND and v not in bodies:
                    _fail(f"support {s.name!r}", key, v, "no such body", "-")
        for e in self.exciters:
            if e.body not in bodies:
                _fail(f"exciter {e.name!r}", "body", e.body, "no such body", "-")

    # ---------------------------------------------------------------- lookup
    def body_index(self, name: str) -> int:
        """Position of body ``name`` in :attr:`bodies`."""
        for i, b in enumerate(self.bodies):
            if b.name == name:
                return i
        raise ParameterError(f"body = {name!r}: no such body (have "
                             f"{', '.join(b.name for b in self.bodies)})", field_name="body")

    def exciter_index(self, name: str) -> int:
        """Position of exciter ``name`` in :attr:`exciters`."""
        for i, e in enumerate(self.exciters):
            if e.name == name:
                return i
        raise ParameterError(f"exciter = {name!r}: no such exciter (have "
                             f"{', '.join(e.name for e in self.exciters) or 'none'})",
                             field_name="exciter")

    @property
    def coordinates(self) -> tuple[str, ...]:
        """Generalized coordinates in state order: x, y, psi of each body (``body.x``, ...),
        then each exciter's phase (``exciter.phi``)."""
        out = [f"{b.name}.{c}" for b in self.bodies for c in ("x", "y", "psi")]
        return tuple(out + [f"{e.name}.phi" for e in self.exciters])

    @property
    def n_coordinates(self) -> int:
        return 3 * len(self.bodies) + len(self.exciters)

    def totals(self) -> tuple[Totals, ...]:
        """Each body with its exciters lumped at their shafts (:class:`Totals`)."""
        out = []
        absolute = self.exciter_inertia == "absolute"
        for b in self.bodies:
            m = b.mass
            sx, sy = b.mass * b.com[0], b.mass * b.com[1]
            J = b.inertia + b.mass * (b.com[0] ** 2 + b.com[1] ** 2)
            for e in self.exciters:
                if e.body == b.name:
                    m += e.mass
                    sx += e.mass * e.at[0]
                    sy += e.mass * e.at[1]
                    J += e.mass * (e.at[0] ** 2 + e.at[1] ** 2 + e.radius ** 2)
                    if absolute:
                        J += e.inertia
            out.append(Totals(m, (sx, sy), J))
        return tuple(out)

    def replace(self, **changes: Any) -> Machine:
        """A copy with some fields changed (validated again).  A name with a dot is a
        field path (``body.screen.mass``, ``exciter.e2.motor.f_supply``, ...:
        :func:`vibrosync.machines.paths.with_values`), given as ``**{path: value}``."""
        import dataclasses

        paths = {k: v for k, v in changes.items() if "." in k}
        if paths:
            from vibrosync.machines.paths import with_values

            plain = {k: v for k, v in changes.items() if "." not in k}
            return with_values(dataclasses.replace(self, **plain) if plain else self, paths)
        return dataclasses.replace(self, **changes)

    def with_exciter(self, name: str, **changes: Any) -> Machine:
        """A copy with fields of exciter ``name`` changed."""
        import dataclasses

        i = self.exciter_index(name)
        ex = list(self.exciters)
        ex[i] = dataclasses.replace(ex[i], **changes)
        return self.replace(exciters=tuple(ex))

    def to_dict(self) -> dict[str, Any]:
        """The description as plain data (the layout of its TOML file)."""
        from vibrosync.machines.files import machine_to_mapping

        return machine_to_mapping(self)
