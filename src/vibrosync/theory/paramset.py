"""The validated parameter set of the dual-body anti-resonance machine.

Symbols follow Hou et al., *Machines* 2025, 13, 534 (Table 1 and the nomenclature);
all values are SI.  A :class:`Params` is a frozen dataclass validated on construction:
a bad value raises :class:`~vibrosync.errors.ParameterError` naming the field, the value
and its unit.  Each field carries its unit, meaning and constraint in its metadata
(:func:`field_unit`, :func:`field_doc`).

Every numeric field may be a NumPy array.  Closed-form analysis broadcasts over the
fields, so a map over ``(ky1, wm)`` is one call with ``ky1`` and ``wm`` given as
arrays of compatible shapes (see :meth:`Params.grid`).

The embedded sets are in :mod:`~vibrosync.theory.presets`, parameter files in
:mod:`~vibrosync.theory.param_files`; :mod:`vibrosync.theory.params` names all three.
This module imports only the layer-0 modules (errors, syntax) of the package.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.syntax import parse_value

__all__ = [
    "ParameterError",
    "Params",
    "field_names",
    "field_unit",
    "field_doc",
    "parse_assignment",
]


# Kinds of constraint applied in validation.
_POS = "positive"  # > 0
_NONNEG = "nonnegative"  # >= 0
_ANY = "any"  # finite
_INT = "positive integer"


def _f(default: Any, unit: str, doc: str, kind: str = _POS) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc, "kind": kind})


def _derived(formula: Callable[[Any], Any], doc: str) -> Any:
    """A read-only derived quantity of a parameter set (a property with its formula)."""
    return property(formula, doc=doc)


@dataclass(frozen=True, eq=False)
class Params:
    """Parameters of the two-body machine with two eccentric-block exciters.

    Defaults are the ``table1`` operating point of the paper (Table 1 and Section 6.1):
    fields that Table 1 gives as a range take the values of the ``fig8`` scenario.
    Fields the paper leaves unspecified (damping, exciter inertia about its own centroid,
    shaft friction) have documented defaults.
    """

    # --- bodies (Table 1) ---
    M1: Any = _f(60.0, "kg", "Mass of the vibration body VB, with its components (Table 1).")
    M2: Any = _f(90.0, "kg",
                 "Mass of the isolation body IB, including both eccentric blocks (M2 = m2 + mo1 + "
                 "mo2, Section 2); Table 1 range 60-120 kg.")
    J1: Any = _f(30.0, "kg*m^2", "Moment of inertia of the VB about its centroid (Table 1).")
    J2: Any = _f(60.0, "kg*m^2",
                 "Moment of inertia of the IB about its centroid, EBs included (Table 1).")
    # --- VB-IB springs (Table 1) ---
    kx1: Any = _f(1.235e6, "N/m", "VB-IB spring stiffness, x direction (Table 1: 0-3e6).", _NONNEG)
    ky1: Any = _f(1.235e6, "N/m",
                  "VB-IB spring stiffness, y direction (Table 1: 0-3e6; 1.235e6 at the operating "
                  "point).", _NONNEG)
    kpsi1: Any = _f(5.0e4, "N*m/rad", "VB-IB rotational stiffness (Table 1: 0-1.1e5).", _NONNEG)
    # --- IB-ground springs (Table 1) ---
    kx2: Any = _f(47300.0, "N/m", "IB-ground spring stiffness, x direction (Table 1).", _NONNEG)
    ky2: Any = _f(47300.0, "N/m", "IB-ground spring stiffness, y direction (Table 1).", _NONNEG)
    kpsi2: Any = _f(5.0e3, "N*m/rad", "IB-ground rotational stiffness (Table 1: 0-1e5).", _NONNEG)
    # --- damping (Section 3: 'approximately 20'; not tabulated) ---
    fx1: Any = _f(20.0, "N*s/m", "VB-IB damping, x (Section 3: about 20).", _NONNEG)
    fy1: Any = _f(20.0, "N*s/m", "VB-IB damping, y (Section 3: about 20).", _NONNEG)
    fpsi1: Any = _f(20.0, "N*m*s/rad", "VB-IB rotational damping (Section 3: about 20).", _NONNEG)
    fx2: Any = _f(20.0, "N*s/m", "IB-ground damping, x (Section 3: about 20).", _NONNEG)
    fy2: Any = _f(20.0, "N*s/m", "IB-ground damping, y (Section 3: about 20).", _NONNEG)
    fpsi2: Any = _f(20.0, "N*m*s/rad",
                    "IB-ground rotational damping (Section 3: about 20).", _NONNEG)
    # --- exciters (Table 1, Table 2) ---
    mo1: Any = _f(3.0, "kg", "Mass of eccentric block EB1 (Table 1).")
    a21: Any = _f(1.0, "1",
                  "Mass ratio mo2/mo1 of the eccentric blocks (Table 1: 0.4, 0.6, 1).", _NONNEG)
    r: Any = _f(0.05, "m", "Eccentric radius of both EBs (Table 1).")
    beta1: Any = _f(math.pi / 3, "rad",
                    "Mounting angle of shaft 1 on the IB; beta2 = pi - beta1 (Table 1: pi/6, pi/4,"
                    " pi/3).", _ANY)
    rl: Any = _f(2.0, "1",
                 "Dimensionless shaft distance rl = l/le2 with le2 = sqrt(J2/M2) (Section 6.4; "
                 "0-6).", _NONNEG)
    wm: Any = _f(49.23, "rad/s",
                 "Fundamental angular speed of EB1, omega_m (Section 6.1: 49.23 rad/s, about 470 "
                 "r/min).")
    n: Any = _f(3, "1", "Frequency ratio of EB2 to EB1 (n = 3: triple frequency).", _INT)
    jo1: Any = _f(0.0, "kg*m^2",
                  "Moment of inertia of EB1 about its own centroid; Jo1 = jo1 + mo1 r^2 (Section "
                  "2: 'can be ignored'; default 0).", _NONNEG)
    jo2: Any = _f(0.0, "kg*m^2",
                  "Moment of inertia of EB2 about its own centroid (default 0, as jo1).", _NONNEG)
    f1: Any = _f(0.05, "N*m*s/rad",
                 "Viscous friction coefficient of shaft 1 (Eq. 5, D_M; not given in the paper, "
                 "default 0.05, i.e. 2.5 N*m at 49 rad/s).", _NONNEG)
    f2: Any = _f(0.05, "N*m*s/rad",
                 "Viscous friction coefficient of shaft 2 (not given in the paper; default 0.05).",
                 _NONNEG)
    g: Any = _f(9.81, "m/s^2", "Gravitational acceleration (Eq. 6).", _NONNEG)

    # ------------------------------------------------------------------ validation
    def __post_init__(self) -> None:
        any_array = False
        for f in fields(self):
            value = _coerce(f.name, getattr(self, f.name), f.metadata)
            object.__setattr__(self, f.name, value)
            any_array = any_array or isinstance(value, np.ndarray)
        if not any_array:
            return
        try:
            np.broadcast_shapes(*(np.shape(getattr(self, f.name)) for f in fields(self)))
        except ValueError as exc:
            shapes = {f.name: np.shape(getattr(self, f.name)) for f in fields(self)}
            shapes = {k: v for k, v in shapes.items() if v}
            raise ParameterError(f"array fields do not broadcast together: {shapes}") from exc

    # ------------------------------------------------------------------ derived
    # the derived quantities of the paper's symbols: read-only, arrays where their inputs are
    beta2 = _derived(lambda p: np.pi - p.beta1,
                     "Mounting angle of shaft 2, beta2 = pi - beta1 (Table 1) [rad].")
    mo2 = _derived(lambda p: p.a21 * p.mo1, "Mass of EB2, mo2 = a21 * mo1 [kg].")
    le2 = _derived(lambda p: np.sqrt(p.J2 / p.M2),
                   "Equivalent radius of the IB, le2 = sqrt(J2/M2) (Section 2) [m].")
    le1 = _derived(lambda p: np.sqrt(p.J1 / p.M1),
                   "Equivalent radius of the VB, le1 = sqrt(J1/M1) (Section 2) [m].")
    l = _derived(lambda p: p.rl * p.le2,  # noqa: E741 - the paper's symbol
                 "Distance of both shafts from the IB centroid, l = rl * le2 [m].")
    eta1 = _derived(lambda p: p.mo1 / p.M2,
                    "Small parameter eps = eta1 = mo1/M2 (Eq. 10, Section 5) [1].")
    etaM = _derived(lambda p: p.M1 / p.M2, "Mass ratio eta_M = M1/M2 (Eq. 10) [1].")
    etaJ = _derived(lambda p: p.J1 / p.J2,
                    "Inertia ratio J1/J2, the consistent coupling ratio of the psi chain [1].")
    A22 = _derived(lambda p: p.M2 / p.J2, "A22 = M2/J2 (Eq. 10) [1/m^2].")
    Jo1 = _derived(lambda p: p.jo1 + p.mo1 * p.r**2,
                   "Moment of inertia of EB1 about its shaft, Jo1 = jo1 + mo1 r^2 [kg*m^2].")
    Jo2 = _derived(lambda p: p.jo2 + p.mo2 * p.r**2,
                   "Moment of inertia of EB2 about its shaft, Jo2 = jo2 + mo2 r^2 [kg*m^2].")

    @property
    def shape(self) -> tuple[int, ...]:
        """Broadcast shape of all array-valued fields (``()`` for a scalar set)."""
        return np.broadcast_shapes(*(np.shape(getattr(self, f.name)) for f in fields(self)))

    @property
    def is_scalar(self) -> bool:
        """True when no field is an array."""
        return self.shape == ()

    # ------------------------------------------------------------------ helpers
    def replace(self, **changes: Any) -> Params:
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - set(field_names())
        if unknown:
            raise ParameterError(_unknown_message(sorted(unknown)[0]))
        return dataclasses.replace(self, **changes)

    def grid(self, **axes: Any) -> Params:
        """A copy whose named fields are orthogonal axes of an N-d grid.

        ``p.grid(ky1=np.linspace(0, 3e6, 1000), wm=np.linspace(10, 80, 1000))`` gives
        ``ky1`` shape (1000, 1) and ``wm`` shape (1, 1000), in the order given.
        """
        k = len(axes)
        changes = {}
        for i, (name, values) in enumerate(axes.items()):
            arr = np.asarray(values, dtype=float)
            if arr.ndim != 1:
                raise ParameterError(f"grid axis {name} must be one-dimensional, got {arr.shape}")
            shape = [1] * k
            shape[i] = arr.size
            changes[name] = arr.reshape(shape)
        return self.replace(**changes)

    def to_dict(self) -> dict[str, Any]:
        """Field values as plain Python numbers (or nested lists for arrays)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.tolist() if isinstance(v, np.ndarray) else v
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Params):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        parts = []
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray) or v != f.default:
                parts.append(f"{f.name}={v!r}")
        return f"Params({', '.join(parts)})"


# ---------------------------------------------------------------------- coercion


def _fmt(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"array(shape={value.shape})"
    return repr(value)


def _coerce(name: str, raw: Any, meta: Mapping[str, Any]) -> Any:
    unit = meta["unit"]
    kind = meta["kind"]
    if isinstance(raw, bool) or raw is None or isinstance(raw, (str, bytes, dict)):
        raise ParameterError(
            f"{name} = {raw!r}: expected a number (unit: {unit})", field_name=name
        )
    if kind == _INT:
        if isinstance(raw, (int, np.integer)) or (
            isinstance(raw, float) and math.isfinite(raw) and raw == int(raw)
        ):
            value = int(raw)
            if value < 1:
                raise ParameterError(
                    f"{name} = {raw!r}: must be a {kind} (unit: {unit})", field_name=name
                )
            return value
        raise ParameterError(
            f"{name} = {raw!r}: must be a {kind} (unit: {unit})", field_name=name
        )
    if type(raw) is float or type(raw) is int:
        # fast path for plain scalars (most fields of most sets): same rules as below
        value = float(raw)
        if not math.isfinite(value):
            raise ParameterError(
                f"{name} = {value!r}: must be finite (unit: {unit})", field_name=name
            )
        if kind == _POS and value <= 0:
            raise ParameterError(f"{name} = {value!r}: must be > 0 (unit: {unit})", field_name=name)
        if kind == _NONNEG and value < 0:
            raise ParameterError(
                f"{name} = {value!r}: must be >= 0 (unit: {unit})", field_name=name
            )
        return value
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} = {raw!r}: expected a number (unit: {unit})", field_name=name
        ) from None
    if not np.all(np.isfinite(arr)):
        bad = float(arr[~np.isfinite(arr)].flat[0]) if arr.ndim else float(arr)
        raise ParameterError(
            f"{name} = {bad!r}: must be finite (unit: {unit})", field_name=name
        )
    if kind == _POS and np.any(arr <= 0):
        bad = float(arr[arr <= 0].flat[0]) if arr.ndim else float(arr)
        raise ParameterError(f"{name} = {bad!r}: must be > 0 (unit: {unit})", field_name=name)
    if kind == _NONNEG and np.any(arr < 0):
        bad = float(arr[arr < 0].flat[0]) if arr.ndim else float(arr)
        raise ParameterError(f"{name} = {bad!r}: must be >= 0 (unit: {unit})", field_name=name)
    if arr.ndim == 0:
        return float(arr)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


# ---------------------------------------------------------------------- metadata


def field_names() -> tuple[str, ...]:
    """Names of all fields of :class:`Params`, in declaration order."""
    return tuple(f.name for f in fields(Params))


def _field(name: str) -> dataclasses.Field[Any]:
    for f in fields(Params):
        if f.name == name:
            return f
    raise ParameterError(_unknown_message(name))


def field_unit(name: str) -> str:
    """SI unit of a field, e.g. ``field_unit("kpsi1") == "N*m/rad"``."""
    return _field(name).metadata["unit"]


def field_doc(name: str) -> str:
    """One-line meaning of a field, with its source in the paper."""
    return _field(name).metadata["doc"]


def _unknown_message(name: str) -> str:
    import difflib

    close = difflib.get_close_matches(name, field_names(), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown parameter {name!r}{hint} (known: {', '.join(field_names())})"


# Docstrings per field, so that help(Params) and IDEs show unit and meaning.
Params.__doc__ = (Params.__doc__ or "") + "\n    Attributes\n    ----------\n" + "".join(
    f"    {f.name} : float or ndarray [{f.metadata['unit']}]\n        {f.metadata['doc']}\n"
    for f in fields(Params)
)


# ---------------------------------------------------------------------- --set


def parse_assignment(text: str) -> tuple[str, float]:
    """Parse ``NAME=VALUE`` as given to ``--set``; the name must be a field."""
    if "=" not in text:
        raise ParameterError(f"--set expects NAME=VALUE, got {text!r}")
    name, _, raw = text.partition("=")
    name = name.strip()
    if name not in field_names():
        raise ParameterError(_unknown_message(name), field_name=name)
    try:
        value = parse_value(raw)
    except ValueError as exc:
        shown = raw.strip() if len(raw.strip()) <= 40 else raw.strip()[:40] + "..."
        raise ParameterError(
            f"{name} = {shown!r}: {exc} (unit: {field_unit(name)})", field_name=name
        ) from None
    return name, value
