"""Generated equations of any machine (vibrosync.machines.equations, .compiled, .stepper)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibrosync as vs
from vibrosync.machines import Body, Exciter, Machine, Support, paper
from vibrosync.machines.equations import derive, pack, structure

RNG = np.random.default_rng(20250714)


def _random_state(n_bodies, n_exciters):
    q = np.concatenate([np.tile([1e-3, 1e-3, 0.3], n_bodies), RNG.uniform(-4, 4, n_exciters)])
    q[:3 * n_bodies] *= RNG.normal(size=3 * n_bodies)
    qd = np.concatenate([RNG.normal(size=3 * n_bodies) * 0.2, RNG.uniform(30, 160, n_exciters)])
    return q, qd


# ---------------------------------------------------------------------- the derivation
@pytest.mark.parametrize("exact", [True, False])
@pytest.mark.parametrize("mount", ["paper", "eq1"])
def test_derivation_is_the_paper_machines_derivation(exact, mount):
    # vibrosync.machine.symbolic derives the paper's machine from Eq. 5-6 with its own
    # geometry (bare IB centroid, EB point masses); the general derivation writes the same
    # kinetic energy with the IB's totals.  Same M(q), F(q, q', Te), T, V to round-off.
    from vibrosync.machine.symbolic import numpy_model

    p = vs.preset("fig9")
    m = paper(p, mount=mount)
    st = structure(m, exact_rotation=exact)
    f = derive(st).lambdified()
    ref = numpy_model(p, exact_rotation=exact, mount=mount)
    P = pack(m, st)
    for _ in range(5):
        q, qd = _random_state(2, 2)
        te = RNG.normal(size=2)
        M1, F1, T1, V1 = f(q, qd, P, te)
        M2, F2, T2, V2 = ref.evaluate(q, qd, tuple(te))
        assert M1 == pytest.approx(M2, abs=1e-13 * np.max(np.abs(M2)))
        assert F1 == pytest.approx(F2, abs=1e-13 * np.max(np.abs(F2)))
        assert T1 == pytest.approx(T2, rel=1e-12)
        assert V1 == pytest.approx(V2, abs=1e-12 * max(abs(V2), 1.0))


def _free_machine(convention="absolute", **kw):
    """Two bodies joined by an isotropic spring whose ends coincide at rest (its force lies
    on the line of its ends: internal), no ground, no gravity, free rotors with own inertia."""
    G = np.array([0.3, -0.2])
    A = Body("A", 80.0, 9.0, com=(0.05, -0.1), position=(0.0, 0.0))
    B = Body("B", 30.0, 2.0, com=(-0.1, 0.02), position=(0.4, 0.6))
    s = Support("AB", "A", "B", at=tuple(G - A.position), other_at=tuple(G - B.position),
                kx=4e4, ky=4e4, kpsi=800.0, angle=0.7)
    ex = (Exciter("e1", "A", at=(0.4, 0.1), mass=2.0, radius=0.06, inertia=0.01, direction=1,
                  motor="free"),
          Exciter("e2", "B", at=(-0.2, 0.3), mass=1.0, radius=0.04, inertia=0.004,
                  direction=-1, motor="free"))
    return Machine((A, B), (s,), ex, speed=60.0, g=0.0, exciter_inertia=convention, **kw)


def _momenta(m, y):
    """Linear and angular momentum (about the global origin) of all parts, from the
    positions and velocities of the parts themselves (not from the equations)."""
    n = m.n_coordinates
    q, qd = y[:n], y[n:2 * n]
    lin = np.zeros(2)
    ang = 0.0

    def part(mass, own, pos, vel, omega):
        nonlocal lin, ang
        lin += mass * vel
        ang += mass * (pos[0] * vel[1] - pos[1] * vel[0]) + own * omega

    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    frames = []
    for b, body in enumerate(m.bodies):
        X = np.array(body.position) + q[3 * b:3 * b + 2]
        V = qd[3 * b:3 * b + 2]
        psi, w = q[3 * b + 2], qd[3 * b + 2]
        R = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
        frames.append((X, V, R, w))
        c = np.array(body.com)
        part(body.mass, body.inertia, X + R @ c, V + w * J @ R @ c, w)
    for i, e in enumerate(m.exciters):
        X, V, R, w = frames[m.body_index(e.body)]
        ph, dph = q[3 * len(m.bodies) + i], qd[3 * len(m.bodies) + i]
        d = e.direction
        off = e.radius * np.array([-d * math.sin(ph), math.cos(ph)])
        doff = e.radius * np.array([-d * math.cos(ph), -math.sin(ph)]) * dph
        s = np.array(e.at)
        pos = X + R @ (s + off)
        vel = V + w * J @ R @ (s + off) + R @ doff
        part(e.mass, e.inertia, pos, vel, w + d * dph)  # the rotor turns at psi' + d phi'
    return lin, ang


def test_free_machine_conserves_momentum_energy_and_angular_momentum():
    # Newton's laws for the whole machine without external forces: linear and angular
    # momentum are constant, and without dampers the energy T + V too.  The momenta are
    # computed from the parts' own kinematics, independently of the derived equations.
    from vibrosync.machines.simulate import simulate_machine

    m = _free_machine()
    y0 = np.zeros(2 * m.n_coordinates)
    y0[:6] = [1e-3, -2e-3, 0.02, -1e-3, 1e-3, -0.05]
    y0[8:14] = [0.1, -0.05, 0.3, -0.2, 0.1, -0.4]
    y0[14:] = [80.0, 120.0]
    r = simulate_machine(m, t_end=1.0, initial_state_=y0, rtol=1e-11, atol=1e-13)
    assert r.status == "ok"
    st = structure(m)
    f = derive(st).lambdified()
    P = pack(m, st)
    n = m.n_coordinates
    lin0, ang0 = _momenta(m, y0)
    E0 = sum(f(y0[:n], y0[n:], P)[2:])
    scale_p = 2.0 * 0.06 * 120.0  # m r w of the rotors, N*s
    for k in (len(r.t) // 2, len(r.t) - 1):
        y = r.states[k, :2 * n]
        lin, ang = _momenta(m, y)
        assert lin == pytest.approx(lin0, abs=1e-9 * scale_p)
        assert ang == pytest.approx(ang0, abs=1e-9 * scale_p)
        E = sum(f(y[:n], y[n:], P)[2:])
        assert E == pytest.approx(E0, rel=1e-9)


def test_relative_rotor_inertia_does_not_conserve_angular_momentum():
    # Eq. 5's 1/2 jo phi'^2 leaves out the rotors' share of the hosts' rotation: with own
    # inertia and a swinging host the angular momentum then drifts (why "absolute" is the
    # default; the paper's machine keeps "relative" to be the paper's).
    from vibrosync.machines.simulate import simulate_machine

    m = _free_machine("relative")
    y0 = np.zeros(2 * m.n_coordinates)
    y0[2], y0[10], y0[14:] = 0.02, 0.3, [80.0, 120.0]
    r = simulate_machine(m, t_end=0.5, initial_state_=y0, rtol=1e-11, atol=1e-13)
    drift = max(abs(_momenta(m, r.states[k, :16])[1] - _momenta(m, y0)[1])
                for k in range(0, len(r.t), 50))
    assert drift > 1e-6


# ---------------------------------------------------------------------- the compiled RHS
@pytest.mark.parametrize("motors", ["kloss", "dq", "ideal", "free"])
def test_generated_rhs_is_the_hand_written_rhs(motors):
    # vibrosync.machine.rhs.machine_rhs, written by hand for the paper's machine.
    from vibrosync.machine.layout import pack_params
    from vibrosync.machine.motors import FreeRotor
    from vibrosync.machine.rhs import machine_rhs
    from vibrosync.machine.sizing import with_motor_inertia
    from vibrosync.machines import compiled
    from vibrosync.simulation import default_motors

    p = vs.preset("fig8")
    pair = (FreeRotor(), FreeRotor()) if motors == "free" else default_motors(p, motors)
    m = paper(p, motors=pair)
    st = structure(m)
    mod = compiled.load(st)
    inert = tuple(float(getattr(x, "inertia", 0.0)) for x in pair)
    P = pack(m, st, extra_inertia=inert)
    ns = [int(x.n_states) for x in pair]
    kinds = np.array([int(x.kind) for x in pair] + ns + [16, 16 + ns[0]], dtype=np.int64)
    width = max(x.pack().size for x in pair)
    MP = np.zeros((2, width))
    for i, x in enumerate(pair):
        MP[i, :x.pack().size] = x.pack()
    Pref = pack_params(with_motor_inertia(p, pair))
    kref = np.array([int(x.kind) for x in pair] + ns, dtype=np.int64)
    n = 16 + sum(ns)
    for _ in range(5):
        q, qd = _random_state(2, 2)
        y = np.concatenate([q, qd, RNG.normal(size=n - 16)])
        if motors == "ideal":
            y[14:16] = [x.speed for x in pair]
        dy, te = np.empty(n), np.zeros(2)
        mod.rhs(0.0, y, P, kinds, MP, dy, te)
        dy2, te2 = np.empty(n), np.zeros(2)
        machine_rhs(0.0, y, Pref, kref, pair[0].pack(), pair[1].pack(), dy2, te2)
        assert dy == pytest.approx(dy2, rel=1e-11, abs=1e-13 * np.max(np.abs(dy2)))
        assert te == pytest.approx(te2, rel=1e-11, abs=1e-12)


def test_structure_decides_the_code_values_do_not():
    p = vs.preset("fig8")
    a = structure(paper(p))
    assert structure(paper(vs.preset("fig9"))) == a  # other numbers, same code
    assert structure(paper(p), exact_rotation=False) != a
    m = _free_machine()
    assert structure(m).key != a.key


def test_stepper_template_integrates_its_test_problem():
    # The one stepper with the generated machines' system block around its own test
    # problem (y'' = -w^2 y): 8th-order accurate, dense output at the samples, te written
    # at every sample.
    from vibrosync.machines import compiled

    w = 3.0
    P = np.array([w])
    kinds = np.zeros(3, dtype=np.int64)
    MP = np.zeros((1, 1))
    t_out = np.linspace(0.0, 2.0, 41)
    out = np.full((41, 3), np.nan)
    y = np.array([1.0, 0.0])
    stats = np.zeros(5, dtype=np.int64)
    mod = compiled.load_template()
    status, t, k = mod.integrate(y, 0.0, 2.0, 2.0, P, kinds, MP, 1e-12, 1e-14, np.zeros(2),
                                 math.inf, 0.0, t_out, out, 0, np.array([1e9, 1e9, 0, 0]),
                                 np.zeros(2), 10**6, stats)
    assert (status, t, k) == (0, 2.0, 41)
    assert out[:, 0] == pytest.approx(np.cos(w * t_out), abs=1e-10)
    assert out[:, 2] == pytest.approx(w * t_out, abs=1e-12)
