"""The dynamic d-q induction motor (kind 2): flux-linkage model, steady state, linearization.

Krause, Wasynczuk, Sudhoff, *Analysis of Electric Machinery and Drive Systems*, chapter
"Symmetrical induction machines"; the per-phase equivalent circuit of Fitzgerald and
Kingsley, *Electric Machinery*, for the steady state.  See :class:`DQMotor`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vibrosync._roots import brentq
from vibrosync.machine.motor_models import (
    _DQ_LM_OVER_LL,
    _DQ_RS_OVER_RR,
    _VF_BASE_FREQUENCY,
    _VF_BASE_VOLTAGE,
    DEFAULT_BREAKDOWN_RATIO,
    DEFAULT_RATED_TORQUE,
    KIND_DQ,
    TABLE2_F_SUPPLY,
    TABLE2_POLE_PAIRS,
    TABLE2_RATED_SPEED_RPM,
    KlossMotor,
    MotorParameterError,
    MotorRecord,
    _check_fields,
    _fail,
    catalogue_rotor_inertia,
)

__all__ = ["DQMotor", "DQSteadyState"]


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
class DQMotor(MotorRecord):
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
        lo = brentq(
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
        log_rho = brentq(excess, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=200)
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
