"""Tests of vibrosync.machine.dynamics: the SymPy derivation (Eq. 5-6) and the compiled RHS.

The compiled right-hand side is hand-written; it must equal the equations derived with
SymPy from T, V, D of Eq. 5 (Hou et al., Machines 2025, 13, 534) to round-off.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import sympy as sp

from vibrosync.machine import dynamics as dyn
from vibrosync.machine.fast_rhs import fast_rhs, pack_fast
from vibrosync.machine.motors import KlossMotor, table2_motors
from vibrosync.theory.params import ParameterError, preset

OPTIONS = list(itertools.product((True, False), ("paper", "eq1")))


def _reference_rhs(y, P, kinds, mp, dy, te):
    dyn.machine_rhs(0.0, y, P, kinds, mp, mp, dy, te)


def _fast_rhs(y, P, kinds, mp, dy, te):
    fast_rhs(0.0, y, pack_fast(P, kinds, mp, mp), dy, te)


#: the compiled right-hand sides and the rotor-angle scales of their states (the fast one's
#: unbounded angles reach its sincos argument reduction)
RHS = {"reference": (_reference_rhs, (3.0, 3.0)), "fast": (_fast_rhs, (3000.0, 9000.0))}


@pytest.mark.parametrize("rhs", list(RHS))
@pytest.mark.parametrize("exact,mount", OPTIONS)
@pytest.mark.parametrize("name", ["fig8", "fig9"])
def test_compiled_rhs_equals_symbolic(exact, mount, name, rhs, random_states):
    evaluate, angles = RHS[rhs]
    p = preset(name, jo1=1e-3, jo2=2e-3, a21=0.6)  # jo > 0 and unequal EBs: all terms live
    nm = dyn.numpy_model(p, exact_rotation=exact, mount=mount)
    P = dyn.pack_params(p, exact_rotation=exact, mount=mount)
    rng = np.random.default_rng(7)
    mp = np.zeros(1)
    for y in random_states(rng, 15, angles):
        for k1, k2 in ((-1, -1), (0, 0), (0, -1), (-1, 0)):
            dy = np.zeros(16)
            te = np.zeros(2)
            evaluate(y, P, np.array([k1, k2, 0, 0]), mp, dy, te)
            qdd, te_ref = nm.accelerations(y[:8], y[8:], (0.0, 0.0), (k1 == 0, k2 == 0))
            np.testing.assert_array_equal(dy[:8], y[8:])
            # round-off: accelerations up to ~1e4 (rotors at 150 rad/s, r = 0.05 m)
            np.testing.assert_allclose(dy[8:], qdd, rtol=1e-11, atol=1e-10)
            np.testing.assert_allclose(te, te_ref, rtol=1e-11, atol=1e-10)


def test_compiled_rhs_with_kloss_motors(random_states):
    p = preset("fig9")
    motors = table2_motors(p, kind="kloss", rated_torque=(8.0, 20.0))
    P = dyn.pack_params(p)
    nm = dyn.numpy_model(p)
    rng = np.random.default_rng(3)
    kinds = np.array([1, 1, 0, 0])
    for y in random_states(rng, 10):
        dy = np.zeros(16)
        te = np.zeros(2)
        dyn.machine_rhs(0.0, y, P, kinds, motors[0].pack(), motors[1].pack(), dy, te)
        expect = (motors[0].torque(y[14]), motors[1].torque(y[15]))
        np.testing.assert_allclose(te, expect, rtol=1e-13)
        qdd, _ = nm.accelerations(y[:8], y[8:], expect)
        np.testing.assert_allclose(dy[8:], qdd, rtol=1e-11, atol=1e-10)


@pytest.mark.parametrize("exact,mount", OPTIONS)
def test_mass_matrix_symmetric_positive_definite(exact, mount, random_states):
    sym = dyn.derive_equations(exact, mount)
    assert sym.mass_matrix == sym.mass_matrix.T  # symbolically symmetric (Hessian of T)
    rng = np.random.default_rng(11)
    for name in ("fig8", "fig9", "table1"):
        nm = dyn.numpy_model(preset(name), exact_rotation=exact, mount=mount)
        for y in random_states(rng, 20):
            M = nm.mass_matrix(y[:8])
            np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-14)
            assert np.linalg.eigvalsh(M).min() > 0


def _coeff(expr, term):
    return sp.simplify(sp.expand(expr).coeff(term))


def test_linearized_paper_mount_has_printed_phi_minus_beta_terms():
    # Eq. 7, psi2 line: J2 psi2'' + ... = mo1 r l [phi1'^2 cos(phi1 - beta1) + ...] and the
    # phi1 line contains mo1 l r psi2'^2 cos(phi1 - beta1): with mount="paper" these appear
    # with (phi - beta); with mount="eq1" with (phi + beta) (MODEL.md, shaft mount).
    for mount, sgn in (("paper", -1), ("eq1", +1)):
        m = dyn.derive_equations(False, mount)
        S = m.symbols
        phi1 = m.q[6]
        dphi1, dpsi2 = m.qd[6], m.qd[5]
        c = _coeff(m.forcing[5], dphi1**2)  # psi2 equation, right-hand side
        expect = S["mo1"] * S["r"] * S["l"] * sp.cos(phi1 + sgn * S["beta1"])
        assert sp.simplify(c - expect) == 0
        c = _coeff(m.forcing[6], dpsi2**2)  # phi1 equation, right-hand side
        assert sp.simplify(c - expect) == 0
        # y2 line of Eq. 7: M2 y2'' = sum mo r (phi'^2 cos phi + phi'' sin phi)
        assert sp.simplify(_coeff(m.forcing[4], dphi1**2) - S["mo1"] * S["r"] * sp.cos(phi1)) == 0
        assert sp.simplify(_coeff(m.forcing[3], dphi1**2) - S["mo1"] * S["r"] * sp.sin(phi1)) == 0
        # gravity on EB1 (Eq. 6): + mo1 r g sin(phi1)
        assert sp.simplify(_coeff(m.forcing[6], S["g"]) - S["mo1"] * S["r"] * sp.sin(phi1)) == 0
        # M2 includes the EBs: no static x2-psi2 inertial coupling (Eq. 7 prints none)
        Mm = m.mass_matrix.subs({m.q[6]: 0, m.q[7]: 0})
        assert sp.simplify(Mm[3, 3] - S["M2"]) == 0


def test_exact_gravity_depends_on_phi_minus_psi():
    m = dyn.derive_equations(True, "paper")
    S = m.symbols
    phi1, psi2 = m.q[6], m.q[5]
    c = _coeff(m.forcing[6], S["g"])
    assert sp.simplify(c - S["mo1"] * S["r"] * sp.sin(phi1 - psi2)) == 0


def test_energy_function_matches_kinetic_energy_of_a_pure_spin():
    # One rotor spinning, everything else at rest: T = 1/2 Jo1 phi1'^2 exactly.
    p = preset("fig8", jo1=2e-3)
    y = np.zeros(16)
    y[6] = y[7] = math.pi / 2  # EBs horizontal: gravity potential mo g r cos(pi/2) = 0
    y[14] = 50.0
    assert dyn.energy(p, y) == pytest.approx(0.5 * p.Jo1 * 50.0**2, rel=1e-13)


def test_impossible_body_raises():
    # rl = 6 (Table 1 upper end) puts the 3 kg EBs 4.9 m from C2: their moment
    # 2 * 3 * 4.9^2 = 144 kg m^2 exceeds J2 = 60 kg m^2 (no physical bare IB).
    with pytest.raises(ParameterError, match="J2"):
        dyn.pack_params(preset("fig8", rl=6.0))
    with pytest.raises(ParameterError, match="mount"):
        dyn.pack_params(preset("fig8"), mount="sideways")
    with pytest.raises(ParameterError, match="one parameter set"):
        dyn.pack_params(preset("fig8").grid(kpsi1=[1e4, 2e4]))


def test_kloss_kind_is_motor_kind():
    # the compiled RHS dispatches on the motors' kinds; KIND_FREE must not collide
    assert KlossMotor().kind == 1
    assert dyn.KIND_FREE not in (0, 1, 2)
