"""Tests of vibrosync.machine.motors: Kloss curve, d-q induction motor, Numba interface, sizing.

Reference values: Table 2 of Hou et al., Machines 2025, 13, 534 (supply 15.8323 and
47.5006 Hz, 2 pole pairs, rated 470 and 1410 r/min); synchronous speeds 2 pi f / p =
49.739 and 149.228 rad/s (MODEL.md, Simulation).  Motor formulas: Kloss formula and the
induction-motor equivalent circuit / d-q model (Krause, Analysis of Electric Machinery).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vibrosync.machine import motors as M
from vibrosync.theory.params import ParameterError

TABLE2 = [(15.8323, 2, 470.0), (47.5006, 2, 1410.0)]  # Table 2: f (Hz), p, n_r (r/min)


@pytest.fixture(scope="module")
def kloss_pair():
    return M.table2_motors(kind="kloss", rated_torque=(3.0, 6.0))


@pytest.fixture(scope="module")
def dq_pair():
    return M.table2_motors(kind="dq", rated_torque=(3.0, 6.0))


# ------------------------------------------------------------------------- Table 2
def test_table2_synchronous_speeds(kloss_pair, dq_pair):
    # MODEL.md / Table 2: 2 pi f / p = 49.739 and 149.228 rad/s (printed to 3 decimals).
    for motors in (kloss_pair, dq_pair):
        assert motors[0].synchronous_speed == pytest.approx(49.739, abs=5e-4)
        assert motors[1].synchronous_speed == pytest.approx(149.228, abs=5e-4)
    ideal = M.table2_motors(kind="ideal")
    # Table 2 rated speeds 470 and 1410 r/min in rad/s.
    assert ideal[0].speed == pytest.approx(470 * math.pi / 30, rel=1e-15)
    assert ideal[1].speed == pytest.approx(1410 * math.pi / 30, rel=1e-15)
    assert [m.kind for m in ideal] == [M.KIND_IDEAL] * 2
    assert [m.kind for m in kloss_pair] == [M.KIND_KLOSS] * 2
    assert [m.kind for m in dq_pair] == [M.KIND_DQ] * 2
    assert [m.n_states for m in (*ideal, *kloss_pair, *dq_pair)] == [0, 0, 0, 0, 4, 4]
    for m in (*ideal, *kloss_pair, *dq_pair):  # ints: used as array sizes and int64 codes
        assert type(m.kind) is int and type(m.n_states) is int
        assert m.initial_states(40.0).shape == (m.n_states,)
        assert type(m.pole_pairs if hasattr(m, "pole_pairs") else 1) is int


def test_table2_defaults_and_params():
    from vibrosync.theory.params import Params

    m1, m2 = M.table2_motors()
    # Default rated torque = friction 0.05 N*m*s/rad times the Table 2 rated speed.
    assert m1.rated_torque == pytest.approx(0.05 * 470 * math.pi / 30, rel=1e-14)
    assert m2.rated_torque == pytest.approx(0.05 * 1410 * math.pi / 30, rel=1e-14)
    assert (m1.f_supply, m1.pole_pairs, m1.rated_speed_rpm) == TABLE2[0]
    assert (m2.f_supply, m2.pole_pairs, m2.rated_speed_rpm) == TABLE2[1]
    p = Params(f1=0.1, f2=0.2)
    a, b = M.table2_motors(p)
    assert a.rated_torque == pytest.approx(0.1 * 470 * math.pi / 30, rel=1e-14)
    assert b.rated_torque == pytest.approx(0.2 * 1410 * math.pi / 30, rel=1e-14)
    with pytest.raises(ParameterError, match="kind"):
        M.table2_motors(kind="magic")


def test_pack_layouts(kloss_pair, dq_pair):
    ideal = M.IdealDrive(50.0)
    np.testing.assert_array_equal(ideal.pack(), [50.0])
    k = kloss_pair[0]
    np.testing.assert_array_equal(
        k.pack(),
        [k.synchronous_speed, k.breakdown_torque, k.breakdown_slip, k.rated_torque,
         k.rated_slip],
    )
    d = dq_pair[0]
    p = d.pack()
    assert p.dtype == np.float64 and p.shape == (13,)
    D = d.Ls * d.Lr - d.Lm**2
    np.testing.assert_allclose(
        p,
        [d.synchronous_speed, 2.0, 2 * math.pi * d.f_supply, d.Rs, d.Rr, d.Ls, d.Lr, d.Lm,
         math.sqrt(2 / 3) * d.voltage, 0.0, d.Lr / D, d.Lm / D, d.Ls / D],
        rtol=1e-15,
    )
    for m in (ideal, k, d):  # p[0] is the synchronous / prescribed speed for every kind
        assert m.pack()[0] == m.synchronous_speed


# ------------------------------------------------------------------------- Kloss
def test_kloss_limits(kloss_pair):
    for k in kloss_pair:
        ws = k.synchronous_speed
        assert k.torque(ws) == 0.0  # T(ws) = 0 exactly (s = 0)
        # Breakdown point: T = Tb = lambda Tr at s = sb (Kloss formula maximum).
        wb = ws * (1 - k.breakdown_slip)
        assert k.torque(wb) == pytest.approx(k.breakdown_ratio * k.rated_torque, rel=1e-13)
        # Rated point: T(rated speed) = Tr (sb was chosen for this).
        assert k.torque(k.rated_speed) == pytest.approx(k.rated_torque, rel=1e-12)
        # It is the maximum: neighbours are lower.
        assert k.torque(wb * 1.001) < k.breakdown_torque > k.torque(wb * 0.999)
        # Generator branch is odd in s; braking (s > 1, omega < 0) still motoring torque.
        s = np.array([0.003, 0.02, 0.3, 1.0, 1.7])
        # (slip is recomputed from omega = ws (1 +- s): cancellation costs ~1e-13 at s=0.003)
        np.testing.assert_allclose(k.torque(ws * (1 + s)), -k.torque(ws * (1 - s)), rtol=1e-11)
        assert k.torque(-10.0) > 0
        # s = 1 (standstill): 2 Tb / (1/sb + sb) (Kloss formula at s = 1).
        sb = k.breakdown_slip
        assert k.torque(0.0) == pytest.approx(2 * k.breakdown_torque / (1 / sb + sb), rel=1e-14)


def test_kloss_breakdown_slip_formula():
    # sb = s_r (lambda + sqrt(lambda^2 - 1)); Table 2 motor 1: s_r = 1 - 470/474.969.
    k = M.KlossMotor(15.8323, 2, 470.0, 3.0, 2.0)
    sr = 1 - 470.0 / (60 * 15.8323 / 2)
    assert k.rated_slip == pytest.approx(sr, rel=1e-14)
    assert k.breakdown_slip == pytest.approx(sr * (2 + math.sqrt(3)), rel=1e-14)


# ------------------------------------------------------------------------- Numba side
def test_numba_torque_matches_python(kloss_pair, dq_pair):
    empty = np.zeros(0)
    ideal = M.IdealDrive(49.0)
    assert M.motor_torque(ideal.kind, ideal.pack(), 49.0, empty) == 0.0
    for k in kloss_pair:
        p = k.pack()
        for w in np.linspace(-20.0, 2.2 * k.synchronous_speed, 37):
            # Same formula, same operations: agreement to a few ulp.
            assert M.motor_torque(k.kind, p, w, empty) == pytest.approx(k.torque(w), rel=1e-14,
                                                                       abs=1e-14)
    rng = np.random.default_rng(1)
    for d in dq_pair:
        p = d.pack()
        for _ in range(10):
            x = rng.normal(size=4)
            w = rng.uniform(0, 1.1 * d.synchronous_speed)
            assert M.motor_torque(d.kind, p, w, x) == pytest.approx(d.torque(w, x), rel=1e-13)
            # Direct definition Te = 1.5 p (psi_sd i_sq - psi_sq i_sd) (Krause, Sec. 6.6).
            Dt = d.Ls * d.Lr - d.Lm**2
            isd = (d.Lr * x[0] - d.Lm * x[2]) / Dt
            isq = (d.Lr * x[1] - d.Lm * x[3]) / Dt
            te = 1.5 * d.pole_pairs * (x[0] * isq - x[1] * isd)
            assert M.motor_torque(d.kind, p, w, x) == pytest.approx(te, rel=1e-10)
    # Unknown kind: nan, not an exception (compiled code).
    assert math.isnan(M.motor_torque(7, ideal.pack(), 1.0, empty))


def test_numba_derivs_kinds_without_states(kloss_pair):
    dx = np.zeros(0)
    k = kloss_pair[0]
    M.motor_derivs(k.kind, k.pack(), 40.0, np.zeros(0), dx)
    M.motor_derivs(0, np.array([40.0]), 40.0, np.zeros(0), dx)
    assert dx.shape == (0,)
    assert M.motor_eval(k.kind, k.pack(), 40.0, np.zeros(0), dx) == k.torque(40.0)


def test_numba_callable_from_compiled_code(dq_pair):
    """The simulator calls these from an njit right-hand side on slices of the state vector."""

    @numba.njit
    def rhs(kinds, p1, p2, y, dy):
        t1 = M.motor_eval(kinds[0], p1, y[0], y[2:2], dy[2:2])
        t2 = M.motor_eval(kinds[1], p2, y[1], y[2:6], dy[2:6])
        return t1 + t2

    k = M.KlossMotor(rated_torque=3.0)
    d = dq_pair[1]
    w1, w2 = 49.0, 147.0
    y = np.concatenate([[w1, w2], d.steady_states(w2)])
    dy = np.full(6, 99.0)
    tot = rhs(np.array([k.kind, d.kind]), k.pack(), d.pack(), y, dy)
    assert tot == pytest.approx(k.torque(w1) + d.steady_torque(w2), rel=1e-10)
    # Steady-state fluxes: derivatives vanish (relative to the voltage, 380 V * 0.816).
    np.testing.assert_allclose(dy[2:], 0.0, atol=1e-9 * d.phase_voltage_peak)
    np.testing.assert_array_equal(dy[:2], 99.0)  # untouched


def test_numba_derivs_match_state_matrix(dq_pair):
    d = dq_pair[0]
    rng = np.random.default_rng(2)
    x = rng.normal(size=4)
    dx = np.empty(4)
    w = 30.0
    M.motor_derivs(d.kind, d.pack(), w, x, dx)
    u = np.array([d.phase_voltage_peak, 0, 0, 0])
    np.testing.assert_allclose(dx, d.state_matrix(w) @ x + u, rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------------- d-q model
def _circuit_torque(d: M.DQMotor, omega: float) -> float:
    """Independent per-phase equivalent circuit (T-circuit, no Thevenin): air-gap power
    3 |I_r|^2 Rr/s divided by the synchronous speed (Fitzgerald & Kingsley, Sec. 6.5)."""
    we = 2 * math.pi * d.f_supply
    ws = we / d.pole_pairs
    s = (ws - omega) / ws
    V = d.voltage / math.sqrt(3)
    Zs = d.Rs + 1j * we * (d.Ls - d.Lm)
    Zm = 1j * we * d.Lm
    Zr = d.Rr / s + 1j * we * (d.Lr - d.Lm)
    Is = V / (Zs + Zm * Zr / (Zm + Zr))
    Ir = Is * Zm / (Zm + Zr)
    return 3 * abs(Ir) ** 2 * d.Rr / s / ws


def test_dq_steady_state_equals_equivalent_circuit(dq_pair):
    for d in dq_pair:
        ws = d.synchronous_speed
        for s in (-0.5, -0.05, -1e-3, 1e-3, 0.0105, 0.05, 0.3, 1.0, 1.8):
            w = ws * (1 - s)
            x = d.steady_states(w)
            t_dq = M.motor_torque(d.kind, d.pack(), w, x)
            t_ec = _circuit_torque(d, w)
            # Two exact routes to the same number: agreement to rounding (1e-9 relative).
            assert t_dq == pytest.approx(t_ec, rel=1e-9)
            assert d.torque(w) == pytest.approx(t_ec, rel=1e-9)
        assert d.torque(ws) == 0.0


def test_dq_from_rated_meets_rated_point_and_compares_with_kloss(kloss_pair, dq_pair):
    for k, d in zip(kloss_pair, dq_pair, strict=True):
        # Brief: steady state at rated speed gives rated torque within 1 %.  The fit is
        # exact up to the root finder, so check far tighter.
        assert d.steady_state(k.rated_speed).torque == pytest.approx(k.rated_torque, rel=1e-9)
        sb, tb = d.breakdown()
        assert tb == pytest.approx(k.breakdown_torque, rel=1e-9)  # Tb/Tr = lambda
        # Breakdown slip: Kloss neglects Rs; with Rs = Rr the d-q sb is a few % larger.
        assert sb == pytest.approx(k.breakdown_slip, rel=0.05)
        assert sb > k.breakdown_slip
        # Curves agree on the stable branch within 3 % of Tb (Rs effect, measured ~1 %).
        w = np.linspace(k.synchronous_speed * (1 - sb), k.synchronous_speed, 50)
        np.testing.assert_allclose(d.torque(w), k.torque(w), atol=0.03 * k.breakdown_torque)
        # Generator breakdown torque exceeds the motoring one when Rs > 0 (Thevenin form).
        assert abs(d.breakdown(generator=True)[1]) > tb
        ss = d.steady_state(k.rated_speed)
        # Plausibility of the chosen parameters at the rated point (documented values).
        assert 0.7 < ss.power_factor < 0.9
        assert 0.9 < ss.efficiency < 1.0


def test_dq_from_rated_vf_voltage(dq_pair):
    # V/f scaling of 400 V / 50 Hz (engineering assumption documented in motors.py).
    assert dq_pair[0].voltage == pytest.approx(400 * 15.8323 / 50, rel=1e-14)
    assert dq_pair[1].voltage == pytest.approx(400 * 47.5006 / 50, rel=1e-14)
    d = M.DQMotor.from_rated(50.0, 2, 1440.0, 5.0, 2.2, voltage=230.0)
    k = M.KlossMotor(50.0, 2, 1440.0, 5.0, 2.2)
    assert d.torque(k.rated_speed) == pytest.approx(5.0, rel=1e-9)
    assert d.breakdown()[1] == pytest.approx(11.0, rel=1e-9)


def test_dq_transient_from_standstill_converges(dq_pair):
    """De-energized machine switched on at fixed (rated) speed: the fluxes settle."""
    d = dq_pair[0]
    p = d.pack()
    w = M.KlossMotor(rated_torque=3.0).rated_speed

    def f(t, x):
        dx = np.empty(4)
        M.motor_derivs(d.kind, p, w, x, dx)
        return dx

    x0 = d.initial_states(w, energized=False)
    np.testing.assert_array_equal(x0, 0.0)
    # Slowest electrical eigenvalue at rated speed: real part about -5.1 1/s, so 4 s is
    # about 20 time constants: the remaining transient is ~e^-20 of the start.
    lam = d.electrical_eigenvalues(w)
    assert lam.real.max() < -4.0
    sol = solve_ivp(f, (0, 4.0), x0, method="DOP853", rtol=1e-10, atol=1e-12)
    assert sol.success
    xs = d.steady_states(w)
    np.testing.assert_allclose(sol.y[:, -1], xs, rtol=0, atol=1e-6 * np.abs(xs).max())
    assert d.torque(w, sol.y[:, -1]) == pytest.approx(d.torque(w), rel=1e-5)
    # initial_states(energized) is that steady state.
    np.testing.assert_allclose(d.initial_states(w), xs, rtol=1e-14)


# ------------------------------------------------------------------------- sizing
def test_size_rated_torque_rule():
    k = M.KlossMotor(rated_torque=1.0)
    sr = k.rated_slip
    assert M.size_rated_torque(4.0, rated_slip=sr) == 4.0  # default: run at rated slip
    tr = M.size_rated_torque(4.0, rated_slip=sr, operating_slip=0.5 * sr)
    m = k.with_rated_torque(tr)
    # The sized motor carries 4 N*m exactly at the requested slip.
    assert m.torque(k.synchronous_speed * (1 - 0.5 * sr)) == pytest.approx(4.0, rel=1e-12)
    op = M.operating_point(m, 4.0)
    assert op.slip == pytest.approx(0.5 * sr, rel=1e-9)
    arr = M.size_rated_torque(np.array([1.0, 2.0]), rated_slip=sr)
    np.testing.assert_array_equal(arr, [1.0, 2.0])
    with pytest.raises(ParameterError, match=r"load_torque = -1.0.*N\*m"):
        M.size_rated_torque(-1.0, rated_slip=sr)
    with pytest.raises(ParameterError, match="operating_slip"):
        M.size_rated_torque(1.0, rated_slip=sr, operating_slip=0.5)


def test_operating_point_kloss_analytic(kloss_pair):
    for k in kloss_pair:
        for load in (0.2 * k.rated_torque, k.rated_torque, 2.0 * k.rated_torque):
            # Inverse Kloss formula on the stable branch: s = sb (L - sqrt(L^2 - 1)),
            # L = Tb / T_load.
            L = k.breakdown_torque / load
            s = k.breakdown_slip * (L - math.sqrt(L * L - 1))
            op = M.operating_point(k, load)
            assert op.slip == pytest.approx(s, rel=1e-9)
            assert op.torque == pytest.approx(load, rel=1e-12)
            assert op.stiffness < 0
        assert M.steady_speed(k, k.rated_torque) == pytest.approx(k.rated_speed, rel=1e-12)
        with pytest.raises(ParameterError, match="no stable operating point"):
            M.operating_point(k, 1.01 * k.breakdown_torque)
        # Generator side: a driving (negative) load.
        assert M.operating_point(k, -0.5 * k.rated_torque).omega > k.synchronous_speed


def test_operating_point_speed_dependent_load(dq_pair):
    for d in dq_pair:
        op = M.operating_point(d, lambda w: 0.05 * w + 1.0)  # friction + constant load
        assert d.torque(op.omega) == pytest.approx(0.05 * op.omega + 1.0, rel=1e-10)
        assert op.omega > d.synchronous_speed * (1 - d.breakdown()[0])
    ideal = M.IdealDrive(40.0)
    assert M.steady_speed(ideal, 123.0) == 40.0


# ------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("factory", "pattern"),
    [
        (lambda: M.KlossMotor(f_supply=-1.0), r"KlossMotor\.f_supply = -1\.0: .*Hz"),
        (lambda: M.KlossMotor(pole_pairs=1.5), r"pole_pairs = 1\.5: .*integer"),
        (lambda: M.KlossMotor(rated_speed_rpm=480.0), r"rated_speed_rpm = 480\.0: .*r/min"),
        (lambda: M.KlossMotor(rated_torque=0.0), r"rated_torque = 0\.0: .*N\*m"),
        (lambda: M.KlossMotor(breakdown_ratio=0.9), r"breakdown_ratio = 0\.9: must be > 1"),
        (lambda: M.KlossMotor(f_supply=float("nan")), r"f_supply = nan: must be finite"),
        (lambda: M.KlossMotor(f_supply="50"), r"f_supply = '50': must be a real number"),
        (lambda: M.IdealDrive(-3.0), r"IdealDrive\.speed = -3\.0: .*rad/s"),
        (lambda: M.DQMotor(50, 2, 1, 1, 0.1, 0.2, 0.15, 400), r"DQMotor\.Ls = 0\.1: .*H"),
        (lambda: M.DQMotor(50, 2, -1, 1, 0.2, 0.2, 0.15, 400), r"DQMotor\.Rs = -1: .*ohm"),
        (lambda: M.DQMotor(50, 2, 1, 1, 0.2, 0.2, 0.15, 0), r"voltage = 0: .*V\)"),
    ],
)
def test_validation_errors(factory, pattern):
    with pytest.raises(ParameterError, match=pattern):
        factory()


def test_frozen():
    k = M.KlossMotor()
    with pytest.raises(AttributeError):
        k.rated_torque = 5.0  # type: ignore[misc]


# ------------------------------------------------------------------------- slopes, gains
def test_static_slopes(kloss_pair, dq_pair):
    for k, d in zip(kloss_pair, dq_pair, strict=True):
        w = k.rated_speed
        h = 1e-5 * k.synchronous_speed
        fd = (k.torque(w + h) - k.torque(w - h)) / (2 * h)
        # Analytic Kloss derivative vs central difference: O(h^2) error, ~1e-8 relative.
        assert k.torque_slope(w) == pytest.approx(fd, rel=1e-6)
        assert k.torque_slope(k.synchronous_speed * (1 - k.breakdown_slip)) == pytest.approx(
            0.0, abs=1e-12
        )
        # d-q small-signal gain at zero frequency is the static slope (central difference
        # with step 1e-6 ws inside torque_slope: ~1e-9 relative).
        g0 = d.speed_to_torque_gain(w, 0.0)
        assert g0.real == pytest.approx(d.torque_slope(w), rel=1e-6)
        assert abs(g0.imag) < 1e-12 * abs(g0.real)


def test_dynamic_gain_matches_time_domain(dq_pair):
    """Sinusoidal speed ripple at 16 Hz (the order of EB1's speed-fluctuation frequency,
    MODEL.md): the torque ripple from the nonlinear d-q equations equals G(j Omega)."""
    d = dq_pair[0]
    w0 = M.KlossMotor(rated_torque=3.0).rated_speed
    f_hz, dw = 16.0, 1e-3  # ripple amplitude small: nonlinearity O(dw / (ws - w0)) ~ 2e-3
    om = 2 * np.pi * f_hz
    p = d.pack()

    def f(t, x):
        dx = np.empty(4)
        M.motor_derivs(d.kind, p, w0 + dw * math.sin(om * t), x, dx)
        return dx

    t_end = 3.0  # slowest decay 5.1 1/s: start-up transient below e^-10 after 2 s
    t = np.linspace(2.0, t_end, 2001)
    sol = solve_ivp(f, (0, t_end), d.steady_states(w0), method="DOP853", rtol=1e-11,
                    atol=1e-13, t_eval=t)
    assert sol.success
    te = np.array([d.torque(w0, sol.y[:, i]) for i in range(t.size)])
    basis = np.column_stack([np.ones_like(t), np.sin(om * t), np.cos(om * t)])
    c, *_ = np.linalg.lstsq(basis, te, rcond=None)
    measured = complex(c[1], c[2]) / dw  # T = dw (Re G sin + Im G cos)
    g = d.speed_to_torque_gain(w0, f_hz)
    assert abs(measured - g) < 0.01 * abs(g)  # 1 %: second-order terms of the ripple
    # and it is far below the static (Kloss-like) slope: the quasi-static model
    # overstates the motor's response to a 16 Hz ripple (measured ratio ~0.03).
    assert abs(g) < 0.2 * abs(d.torque_slope(w0))


@pytest.mark.parametrize(("rated_torque", "unstable"), [(3.0, False), (7.0, True)])
def test_electromechanical_stability_matches_time_domain(rated_torque, unstable):
    """Vibrator-1 d-q motor driving a bare 3 kg, 0.05 m eccentric block (J = mo r^2,
    Table 1 / Table 2; jo = 0): the linearized growth rate predicts the nonlinear one."""
    d = M.DQMotor.from_rated(rated_torque=rated_torque)
    J = 3.0 * 0.05**2
    fric = 0.05  # N*m*s/rad, Params default shaft friction
    w0 = 470 * math.pi / 30  # rated speed (Table 2): the load equals the rated torque
    load0 = d.torque(w0) - fric * w0  # constant part of the load holding w0

    ev = d.electromechanical_eigenvalues(w0, J, load_slope=fric)
    assert bool(ev[0].real > 0) is unstable
    p = d.pack()

    def f(t, y):
        dy = np.empty(5)
        M.motor_derivs(d.kind, p, y[4], y[:4], dy[:4])
        dy[4] = (M.motor_torque(d.kind, p, y[4], y[:4]) - load0 - fric * y[4]) / J
        return dy

    y0 = np.concatenate([d.steady_states(w0), [w0 + 1e-4]])  # small speed kick
    t = np.linspace(0.0, 3.0, 601)
    sol = solve_ivp(f, (0, 3.0), y0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t)
    assert sol.success
    dev = np.abs(sol.y[4] - w0)
    early = dev[(t > 0.5) & (t < 1.0)].max()
    late = dev[t > 2.5].max()
    # Envelope growth over 1.75 s vs the leading eigenvalue: e^(Re(lambda) * 1.75);
    # compared on a log scale within 0.5 (the faster modes and the beat between the
    # two oscillatory pairs blur the envelope).
    rate = math.log(late / early) / 1.75
    assert bool(rate > 0) is unstable
    # measured here: 2.23 vs 1.93 (unstable), -4.61 vs -4.43 (stable)
    assert rate == pytest.approx(ev[0].real, abs=0.5)


def test_from_rated_errors_and_ideal_drive():
    with pytest.raises(ParameterError, match=r"DQMotor\.from_rated\.rated_speed_rpm = 500"):
        M.DQMotor.from_rated(rated_speed_rpm=500.0)
    with pytest.raises(ParameterError, match=r"DQMotor\.from_rated\.lm_over_ll = 0"):
        M.DQMotor.from_rated(lm_over_ll=0)
    ideal = M.IdealDrive(30.0)
    assert ideal.torque(29.0) == 0.0  # constraint torque is the simulator's job
    np.testing.assert_array_equal(ideal.torque(np.array([1.0, 2.0])), [0.0, 0.0])
    assert ideal.synchronous_speed == 30.0 and ideal.initial_states(30.0).size == 0


def test_with_supply_frequency_keeps_the_curve_shape():
    # Constant-V/f detuning: the torque is the same function of the slip speed ws - omega;
    # the curve shifts with the synchronous speed.
    from vibrosync.machine.motors import with_supply_frequency

    _, m2 = M.table2_motors(kind="kloss")
    d2 = with_supply_frequency(m2, 47.0)
    assert d2.synchronous_speed == pytest.approx(2 * np.pi * 47.0 / 2)
    assert d2.breakdown_torque == pytest.approx(m2.breakdown_torque, rel=1e-12)
    for slip_speed in (0.5, 1.5, 4.0):  # rad/s below synchronous
        assert d2.torque(d2.synchronous_speed - slip_speed) == pytest.approx(
            m2.torque(m2.synchronous_speed - slip_speed), rel=1e-9
        )
    q1, _ = M.table2_motors(kind="dq")
    dq = with_supply_frequency(q1, 2 * q1.f_supply)
    assert dq.voltage == pytest.approx(2 * q1.voltage)
    with pytest.raises(ParameterError, match="no supply frequency"):
        with_supply_frequency(M.IdealDrive(), 50.0)
