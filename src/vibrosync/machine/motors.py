"""Motor models of the exciters, usable from Python and from Numba-compiled code.

Hou et al., *Machines* 2025, 13, 534, Section 7 and Table 2, drive the two eccentric
blocks with asynchronous (induction) motors but give only their supply frequencies
(15.8323 and 47.5006 Hz), pole pairs (2), rated speeds (470 and 1410 r/min), a "nominal
power" of 3.7e4 VA and the block masses (3 kg).  No torque or electrical data are given,
so this module offers three models behind one interface, with documented defaults:

==========  ====  ========  =======================================================
class       kind  n_states  model
==========  ====  ========  =======================================================
IdealDrive  0     0         prescribed constant speed (a speed constraint)
KlossMotor  1     0         steady-state induction motor, Kloss torque-slip curve
DQMotor     2     4         dynamic d-q induction motor (flux linkages, Krause)
==========  ====  ========  =======================================================

Python side: every model is a frozen, validated dataclass with ``kind``, ``n_states``,
``pack()`` (flat float64 parameter vector for the compiled code), ``initial_states``,
``torque`` and ``synchronous_speed`` (2 pi f / p, rad/s).

Numba side: :func:`motor_torque` and :func:`motor_derivs` (and the fused
:func:`motor_eval`) take ``(kind, p, omega, x[, dx])`` with ``p = model.pack()`` and ``x``
the model's electrical states (length ``n_states``, possibly 0).  They allocate nothing.
``p[0]`` is always the mechanical synchronous (or prescribed) speed in rad/s.

pack() layouts
--------------
kind 0, IdealDrive: ``[speed]``
kind 1, KlossMotor: ``[ws, Tb, sb, Tr, sr]``
    ws synchronous speed (rad/s), Tb breakdown torque (N*m), sb breakdown slip,
    Tr rated torque (N*m), sr rated slip.  Only ws, Tb, sb enter the torque.
kind 2, DQMotor: ``[ws, p, we, Rs, Rr, Ls, Lr, Lm, vsd, vsq, Lr/D, Lm/D, Ls/D]``
    ws = we/p (rad/s), p pole pairs, we = 2 pi f (electrical rad/s), resistances (ohm),
    inductances (H), stator voltage space vector in the synchronous frame (V, peak phase
    value: vsd = sqrt(2/3) V_line_rms, vsq = 0), D = Ls Lr - Lm^2.

Sign conventions: omega is the mechanical rotor speed (rad/s, positive in the motoring
direction), the torque is positive when it drives the rotor in that direction, slip
s = (ws - omega)/ws (s < 0: generator, s > 1: braking).

Table 2's 3.7e4 VA "nominal power" is not used: at 470 r/min (49.2 rad/s) and a power
factor near 0.8 it would be a rated torque of about 600 N*m, some 250 times the shaft
friction of a 3 kg, 0.05 m eccentric block (about 2.5 N*m with the default friction of
:mod:`vibrosync.params`).  Such a motor would hold its speed within about 0.005 % and is,
for practical purposes, an :class:`IdealDrive`.  The rated torque is instead sized to
the load (:func:`size_rated_torque`); the value is kept as TABLE2_NOMINAL_POWER_VA.

Dynamics of the d-q model (what a simulator must know)
-------------------------------------------------------
* Electrical eigenvalues at fixed rated speed (default Table 2 parameters, any rated
  torque: the shape does not depend on it): vibrator 1 -5.15 +- 99.2j and -5.15 +- 1.29j
  1/s, vibrator 2 -15.6 +- 297.7j and -15.6 +- 3.9j 1/s (:meth:`DQMotor.
  electrical_eigenvalues`).  Lightly damped, |lambda| <= 300 1/s: not stiff next to the
  mechanics (natural frequencies up to 186 rad/s); an explicit DOP853 is appropriate.
  The Kloss model instead adds a real rotor eigenvalue -(dT/d omega)/Jo, about -1.3e3
  1/s for Tr = 5 N*m on a bare 3 kg x 0.05 m block (Jo = 0.0075 kg*m^2).
* A speed ripple at 16-31 Hz sees a d-q torque response of only 3-4 % (vibrator 1) and
  9-17 % (vibrator 2) of the static slope, 92-103 degrees out of phase, i.e. mostly a
  torsional spring on the rotor angle rather than a damper
  (:meth:`DQMotor.speed_to_torque_gain`; the ratios do not depend on the rated torque):
  the quasi-static Kloss model overstates the motor's response to the ripple.
* A d-q motor driving a light rotor can be dynamically unstable on the stable branch of
  its static curve (self-excited "hunting", a known weakness of open-loop V/f drives):
  vibrator 1 with Jo = 0.0075 kg*m^2 and 0.05 N*m*s/rad friction is unstable for rated
  torques of about 5.7-13 N*m (vibrator 2: 43-121 N*m); at Tr = 7 N*m the rotor speed of
  an isolated motor swings between about 24 and 74 rad/s.  Check a sizing with
  :meth:`DQMotor.electromechanical_eigenvalues`; the motor's own rotor inertia (not in
  the paper; add it to Params.jo1/jo2) moves the band.

This module knows nothing about the machine: loads are passed in N*m.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numba
import numpy as np
from scipy import optimize

from vibrosync.params import ParameterError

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

KIND_FREE = -1  #: FreeRotor (no torque at all; for energy checks)
KIND_IDEAL = 0  #: IdealDrive
KIND_KLOSS = 1  #: KlossMotor
KIND_DQ = 2  #: DQMotor

# --- Table 2 of the paper -------------------------------------------------------------
TABLE2_F_SUPPLY = (15.8323, 47.5006)  #: supply frequencies, Hz (Table 2)
TABLE2_POLE_PAIRS = (2, 2)  #: pole pairs (Table 2)
TABLE2_RATED_SPEED_RPM = (470.0, 1410.0)  #: rated speeds, r/min (Table 2)
TABLE2_NOMINAL_POWER_VA = 3.7e4  #: Table 2 "nominal power"; not used (see module docstring)

# --- engineering assumptions (not in the paper) ----------------------------------------
#: Breakdown torque ratio Tb/Tr.  Engineering assumption (not in the paper): the middle
#: of the range 2-3 usual for small general-purpose cage induction motors.
DEFAULT_BREAKDOWN_RATIO = 2.5
#: Default shaft friction coefficient used for the default rated torques, N*m*s/rad
#: (the default of Params.f1, Params.f2; not in the paper).
_DEFAULT_FRICTION = 0.05
#: Default rated torques (N*m): the shaft friction load f * omega_rated with f = 0.05
#: N*m*s/rad at 470 and 1410 r/min, i.e. 2.4609 and 7.3827 N*m.  This ignores the
#: vibration load: size real runs with :func:`size_rated_torque`.
DEFAULT_RATED_TORQUE = (
    _DEFAULT_FRICTION * TABLE2_RATED_SPEED_RPM[0] * math.pi / 30.0,
    _DEFAULT_FRICTION * TABLE2_RATED_SPEED_RPM[1] * math.pi / 30.0,
)
#: V/f base of the d-q defaults: a 400 V (line, RMS) / 50 Hz motor (IEC 60038 voltage),
#: so V = 400 f / 50 (126.7 V at 15.8323 Hz, 380.0 V at 47.5006 Hz).
_VF_BASE_VOLTAGE = 400.0
_VF_BASE_FREQUENCY = 50.0
#: d-q shape assumptions (engineering assumptions, typical ratios of small cage motors):
#: Rs/Rr' = 1; equal stator and rotor leakage Lls = Llr' (the usual split when only the
#: total leakage is known); magnetizing / leakage reactance Lm/Lls = 20.  With Table 2's
#: rated points these give, at rated load, power factor 0.81, magnetizing current 0.43 of
#: rated current and an efficiency of 97.6 % (copper losses only: no iron, friction or
#: stray losses are modelled; the high value follows from Table 2's 1.05 % rated slip).
_DQ_RS_OVER_RR = 1.0
_DQ_LM_OVER_LL = 20.0

_RPM = math.pi / 30.0  # (rad/s) per (r/min)

#: Catalogue scaling of the motor's own rotor inertia (not in the paper).  Manufacturers'
#: catalogues of 4-pole (2 pole-pair) IEC totally enclosed cage motors list rotor
#: inertias of roughly 0.003 kg*m^2 at 1 kW to 0.03 kg*m^2 at 7.5 kW (docs/MODEL.md, from
#: such catalogues; makers differ by about +-30 %).  :func:`catalogue_rotor_inertia`
#: interpolates log-linearly between these two points, J = J_REF (P50 / P_REF)^ALPHA,
#: ALPHA = ln(10) / ln(7.5) = 1.14, with P50 the 50 Hz rating of a motor whose rated torque
#: is Tr (a V/f-fed motor keeps its torque rating across supply frequency, so the frame
#: is set by the torque): P50 = Tr * 2 pi 50 / p.  Other pole counts scale with the same
#: torque rule (a frame of the same torque).  Outside about 0.5-10 kW it is an
#: extrapolation: give the datasheet value instead.
CATALOGUE_INERTIA_REF = 0.003  #: kg*m^2 at CATALOGUE_POWER_REF (4-pole)
CATALOGUE_POWER_REF = 1000.0  #: W
CATALOGUE_INERTIA_EXPONENT = math.log(10.0) / math.log(7.5)


class MotorParameterError(ParameterError):
    """A motor parameter is invalid; the message names field, value and unit."""


def _fail(cls: str, name: str, value: Any, rule: str, unit: str) -> None:
    raise MotorParameterError(
        f"{cls}.{name} = {value!r}: {rule} (unit: {unit})", field_name=name
    )


def _fld(default: Any, unit: str, doc: str) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc})


def _check_fields(obj: Any, positive: tuple[str, ...], nonneg: tuple[str, ...] = ()) -> None:
    cls = type(obj).__name__
    for f in fields(obj):
        if not f.init:  # kind, n_states: class constants (ints), not user input
            continue
        v = getattr(obj, f.name)
        unit = f.metadata.get("unit", "")
        if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
            _fail(cls, f.name, v, "must be a real number", unit)
        if f.name == "rotor_inertia" and cls == "KlossMotor" and math.isnan(float(v)):
            object.__setattr__(obj, f.name, math.nan)  # nan: the catalogue value
            continue
        if not math.isfinite(float(v)):
            _fail(cls, f.name, v, "must be finite", unit)
        if f.name in positive and not v > 0:
            _fail(cls, f.name, v, "must be > 0", unit)
        if f.name in nonneg and not v >= 0:
            _fail(cls, f.name, v, "must be >= 0", unit)
        if f.name == "pole_pairs":
            if float(v) != int(v) or int(v) < 1:
                _fail(cls, f.name, v, "must be a positive integer", unit)
            object.__setattr__(obj, f.name, int(v))
        else:
            object.__setattr__(obj, f.name, float(v))


# ======================================================================================
# Kloss curve
# ======================================================================================
def kloss_torque(slip: Any, breakdown_torque: Any, breakdown_slip: Any) -> Any:
    """Kloss torque-slip curve T = 2 Tb / (s/sb + sb/s) (Kloss formula).

    Written as 2 Tb s sb / (s^2 + sb^2), which is regular at s = 0 (T = 0).  Valid for
    s < 0 (generator, T < 0) and s > 1 (braking).  It is the equivalent-circuit torque
    with the stator resistance neglected (Kloss formula; e.g. Fitzgerald & Kingsley,
    *Electric Machinery*, chapter "Polyphase induction machines", Thevenin torque
    expression with R1 = 0).  Vectorized.
    """
    s = np.asarray(slip, dtype=float)
    out = 2.0 * breakdown_torque * s * breakdown_slip / (s * s + breakdown_slip**2)
    return out if out.ndim else float(out)


def _breakdown_slip(rated_slip: float, ratio: float) -> float:
    """sb = s_r (lambda + sqrt(lambda^2 - 1)): solves T(s_r) = Tb/lambda on the stable
    branch (s_r < sb) of the Kloss curve."""
    return rated_slip * (ratio + math.sqrt(ratio * ratio - 1.0))


# ======================================================================================
# Models
# ======================================================================================
@dataclass(frozen=True)
class IdealDrive:
    """Ideal constant-speed drive (kind 0): the rotor speed is prescribed.

    The simulator treats it as a speed constraint phi_dot = speed and computes the torque
    that enforces it; :meth:`torque` and :func:`motor_torque` return 0 for this kind.
    """

    speed: float = _fld(TABLE2_RATED_SPEED_RPM[0] * _RPM, "rad/s", "Prescribed speed.")

    kind: int = field(default=KIND_IDEAL, init=False, repr=False)
    n_states: int = field(default=0, init=False, repr=False)

    def __post_init__(self) -> None:
        _check_fields(self, positive=("speed",))

    @property
    def synchronous_speed(self) -> float:
        """The prescribed speed, rad/s."""
        return self.speed

    def pack(self) -> np.ndarray:
        """``[speed]`` (float64)."""
        return np.array([self.speed], dtype=np.float64)

    def initial_states(self, omega0: float | None = None) -> np.ndarray:
        """No electrical states: an empty float64 array."""
        return np.zeros(0, dtype=np.float64)

    def torque(self, omega: Any, states: Any = None) -> Any:
        """0: the constraint torque is computed by the simulator, not by the motor."""
        return np.zeros_like(np.asarray(omega, dtype=float)) if np.ndim(omega) else 0.0


@dataclass(frozen=True)
class KlossMotor:
    """Steady-state induction motor with the Kloss torque-slip curve (kind 1).

    T(omega) = 2 Tb / (s/sb + sb/s), s = (ws - omega)/ws, ws = 2 pi f / p,
    Tb = lambda Tr, sb = s_r (lambda + sqrt(lambda^2 - 1)), s_r = 1 - n_r/n_s
    (so that T(rated speed) = Tr exactly).  Defaults: vibrator 1 of Table 2 with the
    documented default rated torque and breakdown ratio.
    """

    f_supply: float = _fld(TABLE2_F_SUPPLY[0], "Hz", "Supply frequency (Table 2).")
    pole_pairs: int = _fld(TABLE2_POLE_PAIRS[0], "1", "Pole pairs (Table 2).")
    rated_speed_rpm: float = _fld(TABLE2_RATED_SPEED_RPM[0], "r/min", "Rated speed (Table 2).")
    rated_torque: float = _fld(DEFAULT_RATED_TORQUE[0], "N*m", "Rated torque (assumption).")
    breakdown_ratio: float = _fld(DEFAULT_BREAKDOWN_RATIO, "1", "Tb/Tr (assumption).")
    rotor_inertia: float = _fld(
        math.nan, "kg*m^2",
        "Moment of inertia of the motor's own rotor, added to the EB's on the same shaft "
        "(nan: the catalogue value for the rated torque, catalogue_rotor_inertia).",
    )

    kind: int = field(default=KIND_KLOSS, init=False, repr=False)
    n_states: int = field(default=0, init=False, repr=False)

    def __post_init__(self) -> None:
        _check_fields(
            self,
            positive=("f_supply", "pole_pairs", "rated_speed_rpm", "rated_torque"),
            nonneg=("rotor_inertia",),
        )
        ns = self.synchronous_speed_rpm
        if not self.rated_speed_rpm < ns:
            _fail(
                "KlossMotor", "rated_speed_rpm", self.rated_speed_rpm,
                f"must be below the synchronous speed 60 f/p = {ns:.6g}", "r/min",
            )
        if not self.breakdown_ratio > 1.0:
            _fail("KlossMotor", "breakdown_ratio", self.breakdown_ratio, "must be > 1", "1")

    # derived -----------------------------------------------------------------------
    @property
    def synchronous_speed(self) -> float:
        """ws = 2 pi f / p, rad/s."""
        return 2.0 * math.pi * self.f_supply / self.pole_pairs

    @property
    def synchronous_speed_rpm(self) -> float:
        """n_s = 60 f / p, r/min (the formula f = p n0 / 60 quoted in Section 7)."""
        return 60.0 * self.f_supply / self.pole_pairs

    @property
    def rated_speed(self) -> float:
        """Rated speed, rad/s."""
        return self.rated_speed_rpm * _RPM

    @property
    def rated_slip(self) -> float:
        """s_r = 1 - n_r / n_s."""
        return 1.0 - self.rated_speed_rpm / self.synchronous_speed_rpm

    @property
    def breakdown_torque(self) -> float:
        """Tb = lambda Tr, N*m."""
        return self.breakdown_ratio * self.rated_torque

    @property
    def inertia(self) -> float:
        """The motor rotor's moment of inertia, kg*m^2 (``rotor_inertia``, or the catalogue
        value for the rated torque when that is nan)."""
        if math.isnan(self.rotor_inertia):
            return float(catalogue_rotor_inertia(self.rated_torque, self.pole_pairs))
        return self.rotor_inertia

    @property
    def breakdown_slip(self) -> float:
        """sb = s_r (lambda + sqrt(lambda^2 - 1))."""
        return _breakdown_slip(self.rated_slip, self.breakdown_ratio)

    @property
    def breakdown_speed(self) -> float:
        """Motoring breakdown speed ws (1 - sb), rad/s: the stable branch is above it."""
        return self.synchronous_speed * (1.0 - self.breakdown_slip)

    # interface ---------------------------------------------------------------------
    def pack(self) -> np.ndarray:
        """``[ws, Tb, sb, Tr, sr]`` (float64)."""
        return np.array(
            [
                self.synchronous_speed,
                self.breakdown_torque,
                self.breakdown_slip,
                self.rated_torque,
                self.rated_slip,
            ],
            dtype=np.float64,
        )

    def initial_states(self, omega0: float | None = None) -> np.ndarray:
        """No electrical states: an empty float64 array."""
        return np.zeros(0, dtype=np.float64)

    def torque(self, omega: Any, states: Any = None) -> Any:
        """Kloss torque at mechanical speed omega (rad/s), N*m; vectorized."""
        ws = self.synchronous_speed
        s = (ws - np.asarray(omega, dtype=float)) / ws
        return kloss_torque(s, self.breakdown_torque, self.breakdown_slip)

    def torque_slope(self, omega: Any) -> Any:
        """Static slope dT/d omega of the Kloss curve, N*m*s/rad (< 0 on the stable branch).

        dT/ds = 2 Tb sb (sb^2 - s^2) / (s^2 + sb^2)^2 and ds/d omega = -1/ws.
        """
        ws, sb = self.synchronous_speed, self.breakdown_slip
        s = (ws - np.asarray(omega, dtype=float)) / ws
        out = -2.0 * self.breakdown_torque * sb * (sb * sb - s * s) / (s * s + sb * sb) ** 2 / ws
        return out if np.ndim(out) else float(out)

    def with_rated_torque(self, rated_torque: float) -> KlossMotor:
        """A copy with another rated torque (a catalogue inertia follows the new torque)."""
        return dataclasses.replace(self, rated_torque=rated_torque)


@dataclass(frozen=True)
class DQSteadyState:
    """Steady state of a :class:`DQMotor` at a fixed mechanical speed."""

    omega: float  #: mechanical speed, rad/s
    slip: float  #: (ws - omega)/ws
    torque: float  #: electromagnetic torque, N*m
    states: np.ndarray  #: [psi_sd, psi_sq, psi_rd, psi_rq], Wb (synchronous frame)
    stator_current_rms: float  #: per-phase RMS stator current, A
    power_factor: float  #: cos(phi) of the stator (sign: > 0 when absorbing power)
    input_power: float  #: electrical input power, W
    efficiency: float  #: mechanical output / electrical input (motoring, else nan)


@dataclass(frozen=True)
class DQMotor:
    """Dynamic d-q induction motor (kind 2), synchronously rotating reference frame.

    States x = [psi_sd, psi_sq, psi_rd, psi_rq] (stator and rotor flux linkages, Wb,
    rotor quantities referred to the stator); in steady state they are constant.
    Krause, Wasynczuk, Sudhoff, *Analysis of Electric Machinery and Drive Systems*,
    chapter "Symmetrical induction machines" (voltage equations in the arbitrary reference
    frame with omega = we, flux-linkage form, and the torque equation), written with
    psi = psi_d + j psi_q and the amplitude-invariant transformation (space vectors have
    the peak phase value):

        d psi_s/dt = v_s - Rs i_s - j we psi_s
        d psi_r/dt =     - Rr i_r - j (we - p omega) psi_r
        [psi_s, psi_r] = [[Ls, Lm], [Lm, Lr]] [i_s, i_r]
        Te = 1.5 p (psi_sd i_sq - psi_sq i_sd) = 1.5 p (Lm/D) (psi_sq psi_rd - psi_sd psi_rq)

    with D = Ls Lr - Lm^2, we = 2 pi f, v_s = sqrt(2/3) V_line (on the d axis).  The
    torque is positive (motoring) for omega < ws = we/p.  Its steady state equals the
    per-phase equivalent-circuit torque (:meth:`steady_torque`).

    All fields are required; :meth:`from_rated` picks parameters matching a rated point
    and its defaults are vibrator 1 of Table 2 (``table2_motors(kind="dq")`` gives both).
    """

    f_supply: float = field(metadata={"unit": "Hz", "doc": "Supply frequency."})
    pole_pairs: int = field(metadata={"unit": "1", "doc": "Pole pairs."})
    Rs: float = field(metadata={"unit": "ohm", "doc": "Stator resistance."})
    Rr: float = field(metadata={"unit": "ohm", "doc": "Rotor resistance, stator-referred."})
    Ls: float = field(metadata={"unit": "H", "doc": "Stator self inductance Lls + Lm."})
    Lr: float = field(metadata={"unit": "H", "doc": "Rotor self inductance Llr + Lm."})
    Lm: float = field(metadata={"unit": "H", "doc": "Magnetizing inductance."})
    voltage: float = field(metadata={"unit": "V", "doc": "Supply line voltage, RMS."})
    rotor_inertia: float = field(
        default=0.0,
        metadata={"unit": "kg*m^2", "doc": "Moment of inertia of the motor's own rotor, added "
                  "to the EB's (from_rated: the catalogue value for the rated torque)."},
    )

    kind: int = field(default=KIND_DQ, init=False, repr=False)
    n_states: int = field(default=4, init=False, repr=False)

    def __post_init__(self) -> None:
        _check_fields(
            self,
            positive=("f_supply", "pole_pairs", "Rr", "Ls", "Lr", "Lm", "voltage"),
            nonneg=("Rs", "rotor_inertia"),
        )
        if not self.Ls > self.Lm:
            _fail("DQMotor", "Ls", self.Ls, f"must exceed Lm = {self.Lm!r} (leakage > 0)", "H")
        if not self.Lr > self.Lm:
            _fail("DQMotor", "Lr", self.Lr, f"must exceed Lm = {self.Lm!r} (leakage > 0)", "H")

    # derived -----------------------------------------------------------------------
    @property
    def synchronous_speed(self) -> float:
        """ws = 2 pi f / p, rad/s."""
        return 2.0 * math.pi * self.f_supply / self.pole_pairs

    @property
    def electrical_frequency(self) -> float:
        """we = 2 pi f, rad/s."""
        return 2.0 * math.pi * self.f_supply

    @property
    def inertia(self) -> float:
        """The motor rotor's moment of inertia, kg*m^2."""
        return self.rotor_inertia

    @property
    def phase_voltage_peak(self) -> float:
        """Stator voltage space-vector amplitude sqrt(2/3) V_line, V."""
        return math.sqrt(2.0 / 3.0) * self.voltage

    def pack(self) -> np.ndarray:
        """``[ws, p, we, Rs, Rr, Ls, Lr, Lm, vsd, vsq, Lr/D, Lm/D, Ls/D]`` (float64)."""
        D = self.Ls * self.Lr - self.Lm**2
        return np.array(
            [
                self.synchronous_speed,
                float(self.pole_pairs),
                self.electrical_frequency,
                self.Rs,
                self.Rr,
                self.Ls,
                self.Lr,
                self.Lm,
                self.phase_voltage_peak,
                0.0,
                self.Lr / D,
                self.Lm / D,
                self.Ls / D,
            ],
            dtype=np.float64,
        )

    # linear electrical system dx/dt = A(omega) x + u ---------------------------------
    def state_matrix(self, omega: float) -> np.ndarray:
        """A(omega) of dx/dt = A x + u at fixed mechanical speed omega (4x4)."""
        D = self.Ls * self.Lr - self.Lm**2
        a, b, c = self.Lr / D, self.Lm / D, self.Ls / D
        we = self.electrical_frequency
        sw = we - self.pole_pairs * omega
        Rs, Rr = self.Rs, self.Rr
        return np.array(
            [
                [-Rs * a, we, Rs * b, 0.0],
                [-we, -Rs * a, 0.0, Rs * b],
                [Rr * b, 0.0, -Rr * c, sw],
                [0.0, Rr * b, -sw, -Rr * c],
            ]
        )

    def electrical_eigenvalues(self, omega: float) -> np.ndarray:
        """Eigenvalues (1/s) of the electrical subsystem at fixed speed omega."""
        return np.linalg.eigvals(self.state_matrix(omega))

    def steady_states(self, omega: float) -> np.ndarray:
        """Constant fluxes [psi_sd, psi_sq, psi_rd, psi_rq] at fixed speed omega (Wb)."""
        u = np.array([self.phase_voltage_peak, 0.0, 0.0, 0.0])
        return np.linalg.solve(self.state_matrix(float(omega)), -u)

    def initial_states(self, omega0: float = 0.0, *, energized: bool = True) -> np.ndarray:
        """Steady-state fluxes at omega0 (energized), or zeros (switch-on from rest)."""
        if not energized:
            return np.zeros(4, dtype=np.float64)
        return self.steady_states(omega0).astype(np.float64)

    def torque(self, omega: Any, states: Any = None) -> Any:
        """Electromagnetic torque, N*m.

        With ``states`` (length-4 flux vector): Te = 1.5 p (Lm/D)(psi_sq psi_rd - psi_sd
        psi_rq).  Without: the steady-state torque at omega (:meth:`steady_torque`).
        """
        if states is None:
            return self.steady_torque(omega)
        x = np.asarray(states, dtype=float)
        D = self.Ls * self.Lr - self.Lm**2
        return float(1.5 * self.pole_pairs * self.Lm / D * (x[1] * x[2] - x[0] * x[3]))

    def _thevenin(self) -> tuple[complex, complex, float]:
        we = self.electrical_frequency
        Zs = self.Rs + 1j * we * (self.Ls - self.Lm)
        Zm = 1j * we * self.Lm
        Vph = self.voltage / math.sqrt(3.0)
        Vth = Vph * Zm / (Zs + Zm)
        Zth = Zs * Zm / (Zs + Zm)
        return Vth, Zth, we * (self.Lr - self.Lm)

    def steady_torque(self, omega: Any) -> Any:
        """Steady-state torque from the per-phase equivalent circuit (vectorized), N*m.

        Thevenin form (Fitzgerald & Kingsley, *Electric Machinery*, chapter "Polyphase
        induction machines", torque from the Thevenin-equivalent circuit):
        T = 3 p/we |Vth|^2 s Rr / ((s Rth + Rr)^2 + s^2 (Xth + Xlr)^2), regular at s = 0.
        """
        Vth, Zth, Xlr = self._thevenin()
        ws = self.synchronous_speed
        s = (ws - np.asarray(omega, dtype=float)) / ws
        num = 3.0 * self.pole_pairs / self.electrical_frequency * abs(Vth) ** 2 * s * self.Rr
        den = (s * Zth.real + self.Rr) ** 2 + (s * (Zth.imag + Xlr)) ** 2
        out = num / den
        return out if np.ndim(out) else float(out)

    def breakdown(self, *, generator: bool = False) -> tuple[float, float]:
        """(slip, torque) of the motoring (or generating) torque extremum (closed form).

        Rr/sb = +-sqrt(Rth^2 + (Xth + Xlr)^2); Tb = 3p/we |Vth|^2 /
        (2 (Rth +- sqrt(...))) (maximum-power transfer to Rr/s; Fitzgerald & Kingsley,
        same chapter).
        """
        Vth, Zth, Xlr = self._thevenin()
        root = math.hypot(Zth.real, Zth.imag + Xlr)
        sign = -1.0 if generator else 1.0
        sb = sign * self.Rr / root
        k = 3.0 * self.pole_pairs / self.electrical_frequency * abs(Vth) ** 2
        return sb, sign * k / (2.0 * (Zth.real + sign * root))

    def torque_slope(self, omega: Any) -> Any:
        """Static slope dT/d omega of the steady-state curve, N*m*s/rad (central
        difference of :meth:`steady_torque`, step 1e-6 ws)."""
        h = 1e-6 * self.synchronous_speed
        w = np.asarray(omega, dtype=float)
        out = (self.steady_torque(w + h) - self.steady_torque(w - h)) / (2.0 * h)
        return out if np.ndim(out) else float(out)

    def speed_to_torque_gain(self, omega0: float, frequency: Any) -> Any:
        """Small-signal dynamic torque-speed gain G(j Omega) = dTe/d omega, N*m*s/rad.

        Linearization of the d-q equations about the steady state at omega0 (Krause,
        small-displacement stability, linearized machine equations):
        G(s) = C (s I - A)^-1 B with B = d(dx/dt)/d omega = p [0, 0, -psi_rq, psi_rd]
        and C = dTe/dx.  ``frequency`` in Hz (scalar or array); G(0) equals
        :meth:`torque_slope`.  This is what a speed ripple at that frequency sees, where
        the Kloss model would give its static slope at every frequency.
        """
        x = self.steady_states(omega0)
        A = self.state_matrix(omega0)
        pp = float(self.pole_pairs)
        D = self.Ls * self.Lr - self.Lm**2
        k = 1.5 * pp * self.Lm / D
        B = np.array([0.0, 0.0, -pp * x[3], pp * x[2]])
        C = k * np.array([-x[3], x[2], x[1], -x[0]])
        f = np.atleast_1d(np.asarray(frequency, dtype=float))
        out = np.array(
            [C @ np.linalg.solve(2j * np.pi * fi * np.eye(4) - A, B) for fi in f.ravel()]
        ).reshape(f.shape)
        return out if np.ndim(frequency) else complex(out[0])

    def electromechanical_matrix(
        self, omega0: float, inertia: float, *, load_slope: float = 0.0
    ) -> np.ndarray:
        """5x5 Jacobian of [fluxes, omega] for this motor driving a rigid rotor.

        d x/dt = A(omega) x + u and J d omega/dt = Te(x) - T_load(omega), linearized about
        the steady state at omega0 (the load equals Te there); load_slope = dT_load/d omega
        (N*m*s/rad, e.g. a viscous friction coefficient), inertia J in kg*m^2.
        """
        if not inertia > 0:
            _fail("DQMotor", "inertia", inertia, "must be > 0", "kg*m^2")
        x = self.steady_states(omega0)
        pp = float(self.pole_pairs)
        k = 1.5 * pp * self.Lm / (self.Ls * self.Lr - self.Lm**2)
        out = np.zeros((5, 5))
        out[:4, :4] = self.state_matrix(omega0)
        out[:4, 4] = [0.0, 0.0, -pp * x[3], pp * x[2]]
        out[4, :4] = k * np.array([-x[3], x[2], x[1], -x[0]]) / inertia
        out[4, 4] = -load_slope / inertia
        return out

    def electromechanical_eigenvalues(
        self, omega0: float, inertia: float, *, load_slope: float = 0.0
    ) -> np.ndarray:
        """Eigenvalues (1/s) of :meth:`electromechanical_matrix`, descending real part.

        A positive real part means the steady operating point is dynamically unstable
        (self-excited speed/flux oscillation, 'hunting') although it lies on the stable
        branch of the static curve: with the default parameters this happens for a bare
        eccentric block (J = 3 kg x 0.05^2 m^2) on vibrator 1 at rated torques of about
        5-10 N*m.  The Kloss model cannot show it (it is first order and always stable on
        its stable branch).
        """
        ev = np.linalg.eigvals(self.electromechanical_matrix(omega0, inertia,
                                                             load_slope=load_slope))
        return ev[np.argsort(-ev.real)]

    def steady_state(self, omega: float) -> DQSteadyState:
        """Steady state at fixed speed omega: fluxes, torque, current, power factor."""
        x = self.steady_states(omega)
        D = self.Ls * self.Lr - self.Lm**2
        isd = (self.Lr * x[0] - self.Lm * x[2]) / D
        isq = (self.Lr * x[1] - self.Lm * x[3]) / D
        v = self.phase_voltage_peak
        p_in = 1.5 * v * isd
        i_rms = math.hypot(isd, isq) / math.sqrt(2.0)
        s_app = 3.0 * self.voltage / math.sqrt(3.0) * i_rms
        te = self.torque(omega, x)
        p_out = te * omega
        eff = p_out / p_in if (p_out > 0 and p_in > 0) else float("nan")
        return DQSteadyState(
            omega=float(omega),
            slip=(self.synchronous_speed - omega) / self.synchronous_speed,
            torque=te,
            states=x,
            stator_current_rms=i_rms,
            power_factor=p_in / s_app if s_app > 0 else float("nan"),
            input_power=p_in,
            efficiency=eff,
        )

    # construction from a rated point ---------------------------------------------------
    @classmethod
    def from_rated(
        cls,
        f_supply: float = TABLE2_F_SUPPLY[0],
        pole_pairs: int = TABLE2_POLE_PAIRS[0],
        rated_speed_rpm: float = TABLE2_RATED_SPEED_RPM[0],
        rated_torque: float = DEFAULT_RATED_TORQUE[0],
        breakdown_ratio: float = DEFAULT_BREAKDOWN_RATIO,
        *,
        voltage: float | None = None,
        rs_over_rr: float = _DQ_RS_OVER_RR,
        lm_over_ll: float = _DQ_LM_OVER_LL,
        rotor_inertia: float | None = None,
    ) -> DQMotor:
        """Parameters whose steady-state curve has the given rated point and Tb/Tr.

        Rule (documented assumptions): voltage by V/f scaling of a 400 V / 50 Hz motor
        unless given; Rs = rs_over_rr * Rr; Lls = Llr; Lm = lm_over_ll * Lls.  This fixes
        the curve up to two numbers, Rr/Xls (shape) and an impedance scale c (all
        impedances times c divide the torque by c).  The shape is solved so that the
        motoring breakdown torque is breakdown_ratio times the torque at the rated slip
        (closed-form Thevenin breakdown), then c so that T(rated speed) = rated_torque.
        The rated point is met to solver precision (about 1e-12 relative).
        rotor_inertia (kg*m^2): None gives :func:`catalogue_rotor_inertia` of the rated
        torque.

        Per-unit check (:meth:`per_unit`, base: the 50 Hz rating P50 = Tr 2 pi 50 / p at
        400 V): the defaults give Xm = 1.77 p.u. and Xls = Xlr = 0.089 p.u. for both Table
        2 motors, in the range of small cage motors (Krause, Wasynczuk, Sudhoff, *Analysis
        of Electric Machinery and Drive Systems*, example machines of the chapter
        "Symmetrical induction machines": Xm about 1.2-2.3, Xls about 0.035-0.07 p.u.).
        Rs = Rr come out at 0.0028 p.u. (motor 1) and 0.0086 p.u. (motor 2), an order of
        magnitude below the 0.02-0.05 p.u. of motors of that size: Table 2's rated speeds
        are 1.05 % below synchronous at 15.83 and 47.50 Hz, a slip speed of 5 and 15
        r/min, i.e. 0.33 % and 1.0 % slip at 50 Hz, where 1 kW cage motors slip 4-6 %.
        The low resistance follows from Table 2's rated points, not from an assumption.
        """
        try:
            ref = KlossMotor(f_supply, pole_pairs, rated_speed_rpm, rated_torque,
                             breakdown_ratio)
        except MotorParameterError as exc:  # same checks, named after this constructor
            raise MotorParameterError(
                str(exc).replace("KlossMotor.", "DQMotor.from_rated."),
                field_name=exc.field_name,
            ) from None
        if not rs_over_rr >= 0:
            _fail("DQMotor.from_rated", "rs_over_rr", rs_over_rr, "must be >= 0", "1")
        if not lm_over_ll > 0:
            _fail("DQMotor.from_rated", "lm_over_ll", lm_over_ll, "must be > 0", "1")
        if voltage is None:
            voltage = _VF_BASE_VOLTAGE * f_supply / _VF_BASE_FREQUENCY
        if not voltage > 0:
            _fail("DQMotor.from_rated", "voltage", voltage, "must be > 0", "V")
        we = 2.0 * math.pi * f_supply
        omega_r = ref.rated_speed

        def build(rho: float, scale: float) -> DQMotor:
            Ll = scale / we  # Xls = scale ohm
            Lm = lm_over_ll * Ll
            Rr = rho * scale
            return cls(
                f_supply=f_supply, pole_pairs=pole_pairs, Rs=rs_over_rr * Rr, Rr=Rr,
                Ls=Ll + Lm, Lr=Ll + Lm, Lm=Lm, voltage=voltage,
            )

        def excess(log_rho: float) -> float:
            m = build(math.exp(log_rho), 1.0)
            return math.log(m.breakdown()[1] / m.steady_torque(omega_r) / breakdown_ratio)

        # The ratio Tb/T(s_r) is 1 where the breakdown slip equals s_r and grows on both
        # sides; the physical root has s_r < sb (rated point on the stable branch).
        s_r = ref.rated_slip
        lo = optimize.brentq(
            lambda lr: build(math.exp(lr), 1.0).breakdown()[0] - s_r,
            math.log(1e-10), math.log(1e4), xtol=1e-14, rtol=1e-14, maxiter=200,
        )
        hi = math.log(1e4)
        f_lo, f_hi = min(excess(lo), -1e-300), excess(hi)
        if not (f_lo < 0 < f_hi):
            _fail(
                "DQMotor.from_rated", "breakdown_ratio", breakdown_ratio,
                "cannot be reached with these rs_over_rr, lm_over_ll", "1",
            )
        log_rho = optimize.brentq(excess, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=200)
        rho = math.exp(log_rho)
        unit = build(rho, 1.0)
        scale = unit.steady_torque(omega_r) / rated_torque
        if rotor_inertia is None:
            rotor_inertia = float(catalogue_rotor_inertia(rated_torque, pole_pairs))
        return dataclasses.replace(build(rho, scale), rotor_inertia=rotor_inertia)

    def per_unit(self, rated_torque: float) -> dict[str, float]:
        """Impedances in per unit of the 50 Hz base of a motor of this rated torque.

        Base power P50 = rated_torque * 2 pi 50 / p, base voltage the V/f-scaled line
        voltage at 50 Hz, base impedance V^2 / P50; reactances at 50 Hz.  For comparing
        with published per-unit data (see :meth:`from_rated`).
        """
        if not rated_torque > 0:
            _fail("DQMotor.per_unit", "rated_torque", rated_torque, "must be > 0", "N*m")
        v50 = self.voltage * 50.0 / self.f_supply
        p50 = rated_torque * 2.0 * math.pi * 50.0 / self.pole_pairs
        zb = v50 * v50 / p50
        w50 = 2.0 * math.pi * 50.0
        return {
            "Rs": self.Rs / zb, "Rr": self.Rr / zb, "Xls": w50 * (self.Ls - self.Lm) / zb,
            "Xlr": w50 * (self.Lr - self.Lm) / zb, "Xm": w50 * self.Lm / zb,
        }


@dataclass(frozen=True)
class FreeRotor:
    """A rotor driven by no torque (motor switched off); for checks such as energy balance."""

    kind: int = field(default=KIND_FREE, init=False, repr=False)
    n_states: int = field(default=0, init=False, repr=False)

    @property
    def synchronous_speed(self) -> float:
        """None: a free rotor has no synchronous speed (nan)."""
        return math.nan

    def pack(self) -> np.ndarray:
        return np.zeros(1, dtype=np.float64)

    def initial_states(self, omega0: float | None = None) -> np.ndarray:
        return np.zeros(0, dtype=np.float64)

    def torque(self, omega: Any, states: Any = None) -> Any:
        return 0.0


Motor = IdealDrive | KlossMotor | DQMotor


def catalogue_rotor_inertia(rated_torque: Any, pole_pairs: Any = 2) -> Any:
    """Catalogue estimate of a cage motor's rotor inertia (kg*m^2) from its rated torque.

    J = CATALOGUE_INERTIA_REF (P50 / CATALOGUE_POWER_REF)^CATALOGUE_INERTIA_EXPONENT with
    P50 = rated_torque 2 pi 50 / pole_pairs (the module constants say where the numbers
    come from).  Table 2's motors sized to the fig8 load (6.4 and 7.5 N*m) get 0.0031 and
    0.0036 kg*m^2, against 0.0075 kg*m^2 of a 3 kg block at 0.05 m.  Vectorized.
    """
    tr = np.asarray(rated_torque, dtype=float)
    pp = np.asarray(pole_pairs, dtype=float)
    if np.any(~(tr > 0)) or np.any(~np.isfinite(tr)):
        _fail("catalogue_rotor_inertia", "rated_torque", rated_torque, "must be finite and > 0",
              "N*m")
    p50 = tr * 2.0 * math.pi * 50.0 / pp
    out = CATALOGUE_INERTIA_REF * (p50 / CATALOGUE_POWER_REF) ** CATALOGUE_INERTIA_EXPONENT
    return out if np.ndim(out) else float(out)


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
# Numba side
# ======================================================================================
# inline="always": Numba inlines these at the IR level into the caller (the simulator's
# compiled right-hand side).  Measured here: a call of motor_torque from a compiled loop
# costs about 30 ns when it is a real call and 1-3 ns inlined; motor_eval (d-q) ~10 ns.
@numba.njit(cache=True, nogil=True, inline="always")
def motor_torque(kind: int, p: np.ndarray, omega: float, x: np.ndarray) -> float:
    """Motor torque (N*m) at mechanical speed omega (rad/s) and electrical states x.

    kind 0 (ideal drive): 0.0 -- the simulator computes the constraint torque itself.
    kind 1 (Kloss): 2 Tb s sb / (s^2 + sb^2), s = (ws - omega)/ws, p = [ws, Tb, sb, ...].
    kind 2 (d-q): 1.5 pp (Lm/D)(psi_sq psi_rd - psi_sd psi_rq) (Krause, torque equation).
    Unknown kind: nan (no exceptions in compiled code).
    """
    if kind == 1:
        ws = p[0]
        sb = p[2]
        s = (ws - omega) / ws
        return 2.0 * p[1] * s * sb / (s * s + sb * sb)
    if kind == 2:
        return 1.5 * p[1] * p[11] * (x[1] * x[2] - x[0] * x[3])
    if kind == 0:
        return 0.0
    return np.nan


@numba.njit(cache=True, nogil=True, inline="always")
def motor_derivs(kind: int, p: np.ndarray, omega: float, x: np.ndarray, dx: np.ndarray) -> None:
    """Write d/dt of the electrical states into dx (kind 2 only; kinds 0, 1: nothing).

    d-q flux equations in the synchronous frame (Krause), p as in DQMotor.pack:
        d psi_sd = vsd - Rs i_sd + we psi_sq      d psi_rd = -Rr i_rd + (we - pp omega) psi_rq
        d psi_sq = vsq - Rs i_sq - we psi_sd      d psi_rq = -Rr i_rq - (we - pp omega) psi_rd
    with i_s = (Lr psi_s - Lm psi_r)/D, i_r = (Ls psi_r - Lm psi_s)/D.
    """
    if kind == 2:
        we = p[2]
        Rs = p[3]
        Rr = p[4]
        a = p[10]
        b = p[11]
        c = p[12]
        sw = we - p[1] * omega
        psd = x[0]
        psq = x[1]
        prd = x[2]
        prq = x[3]
        isd = a * psd - b * prd
        isq = a * psq - b * prq
        ird = c * prd - b * psd
        irq = c * prq - b * psq
        dx[0] = p[8] - Rs * isd + we * psq
        dx[1] = p[9] - Rs * isq - we * psd
        dx[2] = -Rr * ird + sw * prq
        dx[3] = -Rr * irq - sw * prd


@numba.njit(cache=True, nogil=True, inline="always")
def motor_eval(kind: int, p: np.ndarray, omega: float, x: np.ndarray, dx: np.ndarray) -> float:
    """motor_derivs and motor_torque in one call: writes dx, returns the torque (N*m)."""
    motor_derivs(kind, p, omega, x, dx)
    return motor_torque(kind, p, omega, x)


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
    branch (brentq); if the load exceeds the breakdown torque there is no such point and
    a MotorParameterError is raised (the motor stalls).  IdealDrive: its speed.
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
    w = optimize.brentq(f, w_lo, w_hi, xtol=1e-13, rtol=4 * np.finfo(float).eps)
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
