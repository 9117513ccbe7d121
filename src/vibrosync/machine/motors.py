"""The exciters' motors: one import for the models, their compiled side, and what is done
with them (sizing, operating points, detuning at constant V/f, the Table 2 motors, motor
data as parameters).

Hou et al., *Machines* 2025, 13, 534, Section 7 and Table 2 give the motors' supply
frequencies, pole pairs and rated speeds only; the models and their documented defaults
are in :mod:`vibrosync.machine.motor_models` (ideal drive, Kloss motor, free rotor) and
:mod:`vibrosync.machine.dq_motor` (dynamic d-q motor), the Numba functions in
:mod:`vibrosync.machine.motor_kernels`.  This module knows nothing about the machine:
loads are passed in N*m.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync._roots import brentq
from vibrosync.machine.dq_motor import DQMotor, DQSteadyState
from vibrosync.machine.motor_kernels import motor_derivs, motor_eval, motor_torque
from vibrosync.machine.motor_models import (
    _DEFAULT_FRICTION,
    _RPM,
    CATALOGUE_INERTIA_EXPONENT,
    CATALOGUE_INERTIA_REF,
    CATALOGUE_POWER_REF,
    DEFAULT_BREAKDOWN_RATIO,
    DEFAULT_RATED_TORQUE,
    KIND_DQ,
    KIND_FREE,
    KIND_IDEAL,
    KIND_KLOSS,
    TABLE2_F_SUPPLY,
    TABLE2_NOMINAL_POWER_VA,
    TABLE2_POLE_PAIRS,
    TABLE2_RATED_SPEED_RPM,
    FreeRotor,
    IdealDrive,
    KlossMotor,
    MotorParameterError,
    _fail,
    catalogue_rotor_inertia,
    kloss_torque,
)

__all__ = [
    "KIND_FREE",
    "FreeRotor",
    "KIND_IDEAL",
    "KIND_KLOSS",
    "KIND_DQ",
    "MotorParameterError",
    "IdealDrive",
    "KlossMotor",
    "DQMotor",
    "DQSteadyState",
    "OperatingPoint",
    "Motor",
    "motor_torque",
    "motor_derivs",
    "motor_eval",
    "table2_motors",
    "with_supply_frequency",
    "size_rated_torque",
    "operating_point",
    "steady_speed",
    "kloss_torque",
    "catalogue_rotor_inertia",
    "motor_fields",
    "replace_motor_field",
    "apply_motor_overrides",
    "split_motor_key",
    "TABLE2_F_SUPPLY",
    "TABLE2_POLE_PAIRS",
    "TABLE2_RATED_SPEED_RPM",
    "TABLE2_NOMINAL_POWER_VA",
    "DEFAULT_BREAKDOWN_RATIO",
    "DEFAULT_RATED_TORQUE",
]

__all__ += ["CATALOGUE_INERTIA_REF", "CATALOGUE_POWER_REF", "CATALOGUE_INERTIA_EXPONENT"]

Motor = IdealDrive | KlossMotor | DQMotor


def motor_fields(motor: Any) -> tuple[str, ...]:
    """Names of the user-settable fields of a motor model (its dataclass init fields)."""
    if not dataclasses.is_dataclass(motor):
        return ()
    return tuple(f.name for f in dataclasses.fields(motor) if f.init)


def split_motor_key(name: str) -> tuple[int, str] | None:
    """``"motor1.FIELD"`` -> (0, "FIELD"), ``"motor2.FIELD"`` -> (1, "FIELD"); else None."""
    head, dot, attr = name.partition(".")
    if dot and attr and head in ("motor1", "motor2"):
        return (0 if head == "motor1" else 1), attr
    return None


def replace_motor_field(motor: Any, name: str, value: Any, *, label: str = "") -> Any:
    """``motor`` with field ``name`` set to ``value``.

    ``f_supply`` is changed as a constant-V/f inverter would (:func:`with_supply_frequency`:
    the torque-speed curve shifts with the synchronous speed); an integer field takes an
    integral value.  ``label`` (e.g. "motor2") prefixes the messages.  An unknown field
    or a bad value raises :class:`MotorParameterError` naming the field, value and unit.
    """
    prefix = f"{label}." if label else f"{type(motor).__name__}."
    fields_ = motor_fields(motor)
    if name not in fields_:
        raise MotorParameterError(
            f"{prefix}{name}: not a field of {type(motor).__name__} "
            f"(fields: {', '.join(fields_) or 'none'})",
            field_name=name,
        )
    unit = next(f.metadata.get("unit", "") for f in dataclasses.fields(motor) if f.name == name)
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise MotorParameterError(
            f"{prefix}{name} = {value!r}: expected a number (unit: {unit})", field_name=name
        )
    try:
        if name == "f_supply":
            return with_supply_frequency(motor, float(value))
        if isinstance(getattr(motor, name), int) and float(value).is_integer():
            value = int(value)
        return dataclasses.replace(motor, **{name: value})
    except MotorParameterError as exc:
        text = str(exc)
        if label and not text.startswith(label):
            text = f"{label}: {text}"
        raise MotorParameterError(text, field_name=name) from None


def apply_motor_overrides(pair: Any, overrides: Any) -> tuple[Any, Any]:
    """The motor pair with ``{"motor1.FIELD": value, "motor2.FIELD": value}`` applied.

    Applied in the given order with :func:`replace_motor_field`.  Any other key raises
    :class:`MotorParameterError`.
    """
    motors = list(pair)
    for key, value in dict(overrides).items():
        parsed = split_motor_key(key)
        if parsed is None:
            raise MotorParameterError(
                f"{key!r}: expected motor1.FIELD or motor2.FIELD", field_name=key
            )
        i, attr = parsed
        motors[i] = replace_motor_field(motors[i], attr, value, label=f"motor{i + 1}")
    return motors[0], motors[1]



# ======================================================================================
# Sizing and operating points
# ======================================================================================
def size_rated_torque(
    load_torque: Any,
    *,
    rated_slip: Any,
    breakdown_ratio: float = DEFAULT_BREAKDOWN_RATIO,
    operating_slip: Any = None,
) -> Any:
    """Rated torque Tr (N*m) with which a Kloss motor carries ``load_torque`` at a slip.

    Rule: the motor carries the load exactly at ``operating_slip`` (default: the rated
    slip, so Tr = load_torque and the motor runs at its rated speed -- for Table 2 that is
    470 and 1410 r/min = 49.22 and 147.65 rad/s, the paper's observed speeds 49.23 and
    147.69 rad/s).  Otherwise Tr = T_load K(s_r)/K(s_op) with K(s) = 2 lambda / (s/sb +
    sb/s), sb = s_r (lambda + sqrt(lambda^2 - 1)), which keeps the curve's shape (s_r,
    lambda) and scales its height.  operating_slip must lie on the stable branch
    (0 < s_op < sb).  ``load_torque`` is friction + vibration load at the operating speed,
    computed by the caller.  Vectorized.
    """
    load = np.asarray(load_torque, dtype=float)
    sr = np.asarray(rated_slip, dtype=float)
    if np.any(~np.isfinite(load)) or np.any(load <= 0):
        _fail("size_rated_torque", "load_torque", load_torque, "must be finite and > 0", "N*m")
    if np.any(~(sr > 0)) or np.any(~(sr < 1)):
        _fail("size_rated_torque", "rated_slip", rated_slip, "must be in (0, 1)", "1")
    if not breakdown_ratio > 1:
        _fail("size_rated_torque", "breakdown_ratio", breakdown_ratio, "must be > 1", "1")
    if operating_slip is None:
        out = load * np.ones_like(sr)
    else:
        sop = np.asarray(operating_slip, dtype=float)
        sb = sr * (breakdown_ratio + math.sqrt(breakdown_ratio**2 - 1.0))
        if np.any(~(sop > 0)) or np.any(~(sop < sb)):
            _fail(
                "size_rated_torque", "operating_slip", operating_slip,
                "must lie on the stable branch 0 < s < sb", "1",
            )
        out = load * kloss_torque(sr, 1.0, sb) / kloss_torque(sop, 1.0, sb)
    out = np.asarray(out, dtype=float)
    return out if out.ndim else float(out)


@dataclass(frozen=True)
class OperatingPoint:
    """Steady operating point of a motor driving a load T_load(omega)."""

    omega: float  #: speed, rad/s
    slip: float  #: (ws - omega)/ws
    torque: float  #: motor torque = load torque there, N*m
    stiffness: float  #: d(T_motor - T_load)/d omega, N*m*s/rad (< 0: stable)


def _as_load(load: float | Callable[[float], float]) -> Callable[[float], float]:
    if callable(load):
        return load
    value = float(load)
    if not math.isfinite(value):
        _fail("operating_point", "load_torque", load, "must be finite", "N*m")
    return lambda w: value


def operating_point(
    motor: Motor, load_torque: float | Callable[[float], float]
) -> OperatingPoint:
    """Steady speed where T_motor(omega) = T_load(omega) on the stable branch.

    The stable branch of an induction motor is the part of its steady-state curve between
    the motoring and the generating breakdown speeds, ws (1 - sb) .. ws (1 - sb_gen),
    where dT/d omega < 0.  ``load_torque`` is a number (N*m) or a callable of the speed
    (rad/s), e.g. friction f omega plus a vibration load.  The root is bracketed on that
    branch (brentq of :mod:`vibrosync._roots`, bit for bit SciPy's); if the load exceeds
    the breakdown torque there is no such point and a MotorParameterError is raised (the
    motor stalls).  IdealDrive: its speed.
    """
    load = _as_load(load_torque)
    if isinstance(motor, IdealDrive):
        w = motor.speed
        return OperatingPoint(w, 0.0, float(load(w)), -math.inf)
    ws = motor.synchronous_speed
    if isinstance(motor, KlossMotor):
        sb_m, sb_g = motor.breakdown_slip, -motor.breakdown_slip
        tm = motor.torque
    elif isinstance(motor, DQMotor):
        sb_m = motor.breakdown()[0]
        sb_g = motor.breakdown(generator=True)[0]
        tm = motor.steady_torque
    else:
        raise TypeError(f"not a motor model: {motor!r}")
    w_lo, w_hi = ws * (1.0 - sb_m), ws * (1.0 - sb_g)

    def f(w: float) -> float:
        return float(tm(w)) - float(load(w))

    f_lo, f_hi = f(w_lo), f(w_hi)
    if not (f_lo >= 0.0 >= f_hi):
        t_lo = float(tm(w_lo))
        _fail(
            "operating_point", "load_torque", float(load(w_lo)),
            f"has no stable operating point (motor breakdown torque {t_lo:.6g})", "N*m",
        )
    w = brentq(f, w_lo, w_hi, xtol=1e-13, rtol=4 * np.finfo(float).eps)
    h = 1e-6 * ws
    stiff = (f(w + h) - f(w - h)) / (2 * h)
    return OperatingPoint(float(w), (ws - w) / ws, float(tm(w)), stiff)


def steady_speed(motor: Motor, load_torque: float | Callable[[float], float]) -> float:
    """Steady speed (rad/s) of ``motor`` under ``load_torque``: operating_point(...).omega."""
    return operating_point(motor, load_torque).omega


# ======================================================================================
# Table 2 defaults
# ======================================================================================
def with_supply_frequency(motor: Motor, f_supply: float) -> Motor:
    """The same motor fed by a constant-V/f inverter at another supply frequency (Hz).

    This is how a motor is detuned in practice.  At constant V/f the air-gap flux is kept
    and the torque is (neglecting the stator resistance) a function of the rotor (slip)
    frequency, i.e. of the slip *speed* ws - omega, not of the slip fraction: the whole
    torque-speed curve shifts with the synchronous speed 2 pi f / p.  KlossMotor: the
    rated slip speed (synchronous minus rated, r/min) is kept, so the rated speed moves
    with the synchronous speed.  DQMotor: the line voltage scales with f, all impedance
    data kept.  An IdealDrive has no supply frequency: MotorParameterError.
    Replacing only ``f_supply`` of a KlossMotor would instead pivot its curve about the
    rated point.
    """
    f_supply = float(f_supply)
    if not (math.isfinite(f_supply) and f_supply > 0):
        raise MotorParameterError(
            f"f_supply = {f_supply!r}: must be finite and > 0 (unit: Hz)", field_name="f_supply"
        )
    if isinstance(motor, KlossMotor):
        slip_rpm = 60.0 * motor.f_supply / motor.pole_pairs - motor.rated_speed_rpm
        return dataclasses.replace(
            motor, f_supply=f_supply, rated_speed_rpm=60.0 * f_supply / motor.pole_pairs - slip_rpm
        )
    if isinstance(motor, DQMotor):
        ratio = f_supply / motor.f_supply
        return dataclasses.replace(motor, f_supply=f_supply, voltage=motor.voltage * ratio)
    raise MotorParameterError(
        f"{type(motor).__name__} has no supply frequency (detune an ideal drive by its speed)",
        field_name="f_supply",
    )


def table2_motors(
    params: Any = None,
    *,
    kind: str = "kloss",
    rated_torque: tuple[float, float] | None = None,
    breakdown_ratio: float = DEFAULT_BREAKDOWN_RATIO,
    speed_ratio: int | None = None,
) -> tuple[Motor, Motor]:
    """(motor1, motor2) of Table 2: 15.8323 / 47.5006 Hz, 2 pole pairs, 470 / 1410 r/min.

    speed_ratio (default None: Table 2 as printed, motor 2 at 47.5006 Hz, 1410 r/min):
    an integer n >= 1 makes motor 2 Table 2's motor 1 design fed at n times its supply
    frequency, n * 15.8323 Hz, rated n * 470 r/min (same pole pairs and rated slip), the
    motor pair of a machine with frequency ratio n (n = 1: two identical motors; n = 3:
    47.4969 Hz, 1410 r/min, within 0.01 % of Table 2's motor 2).

    kind: "kloss" (KlossMotor), "dq" (DQMotor.from_rated) or "ideal" (IdealDrive at the
    rated speeds 49.218 / 147.655 rad/s).  rated_torque (N*m): if None, the shaft
    friction load at the rated speed, f_i omega_rated_i, with f_i = params.f1, params.f2
    when a Params is given, else 0.05 N*m*s/rad (DEFAULT_RATED_TORQUE = 2.4609, 7.3827
    N*m).  This ignores the vibration load; pass rated_torque from size_rated_torque()
    with the full load for real runs.  breakdown_ratio: Tb/Tr (assumption 2.5).
    """
    f_supply, rated_rpm = TABLE2_F_SUPPLY, TABLE2_RATED_SPEED_RPM
    if speed_ratio is not None:
        if isinstance(speed_ratio, bool) or not (
            isinstance(speed_ratio, (int, np.integer)) and int(speed_ratio) >= 1
        ):
            _fail("table2_motors", "speed_ratio", speed_ratio, "must be an integer >= 1", "1")
        k = int(speed_ratio)
        f_supply = (TABLE2_F_SUPPLY[0], k * TABLE2_F_SUPPLY[0])
        rated_rpm = (TABLE2_RATED_SPEED_RPM[0], k * TABLE2_RATED_SPEED_RPM[0])
    speeds = tuple(n * _RPM for n in rated_rpm)
    if rated_torque is None:
        if params is not None:
            fr = (float(np.asarray(params.f1)), float(np.asarray(params.f2)))
        else:
            fr = (_DEFAULT_FRICTION, _DEFAULT_FRICTION)
        rated_torque = (fr[0] * speeds[0], fr[1] * speeds[1])
    if len(rated_torque) != 2:
        _fail("table2_motors", "rated_torque", rated_torque, "must be a pair (T1, T2)", "N*m")
    out: list[Motor] = []
    for i in range(2):
        f, pp, n = f_supply[i], TABLE2_POLE_PAIRS[i], rated_rpm[i]
        if kind == "kloss":
            out.append(KlossMotor(f, pp, n, rated_torque[i], breakdown_ratio))
        elif kind == "dq":
            out.append(DQMotor.from_rated(f, pp, n, rated_torque[i], breakdown_ratio))
        elif kind == "ideal":
            out.append(IdealDrive(speeds[i]))
        else:
            _fail("table2_motors", "kind", kind, "must be 'kloss', 'dq' or 'ideal'", "-")
    return out[0], out[1]
