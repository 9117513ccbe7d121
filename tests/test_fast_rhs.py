"""The fast right-hand side (vibrosync.machine.fast_rhs) and its sin/cos (machine.trig).

The fast right-hand side rearranges the reference one (vibrosync.machine.rhs) for speed;
it is checked against the SymPy derivation of Eq. 5-6 (Hou et al., Machines 2025,
13, 534) beside the reference in tests/test_dynamics.py, and here against the reference
with the motor models, to round-off.  sincos is checked against the C library's sin and cos.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from vibrosync.machine import dynamics as dyn
from vibrosync.machine.fast_rhs import fast_rhs, pack_fast
from vibrosync.machine.motors import table2_motors
from vibrosync.machine.trig import REDUCTION_LIMIT, sincos
from vibrosync.theory.params import preset


@numba.njit
def _sincos_many(x, s, c):
    for k in range(x.shape[0]):
        s[k], c[k] = sincos(x[k])


def _sincos(x):
    s = np.empty_like(x)
    c = np.empty_like(x)
    _sincos_many(np.ascontiguousarray(x, dtype=np.float64), s, c)
    return s, c


def test_sincos_matches_the_c_library():
    rng = np.random.default_rng(5)
    x = np.concatenate([
        rng.uniform(-1.0, 1.0, 200_000),  # body swings
        rng.uniform(-1e4, 1e4, 400_000),  # rotor angles of a 40 s run
        rng.uniform(-REDUCTION_LIMIT, REDUCTION_LIMIT, 200_000),
        rng.uniform(-1e-6, 1e-6, 50_000),
        np.arange(-2000, 2000) * (math.pi / 4),  # octant boundaries, both reductions
        np.arange(-2000, 2000) * (math.pi / 2),  # near the zeros of sin and cos
    ])
    s, c = _sincos(x)
    # within 2 units in the last place of 1 (the functions' scale): the reduction's
    # error is 1e-20 rad, the polynomials' a unit in the last place
    tol = 2.0 * np.finfo(float).eps
    assert np.max(np.abs(s - np.sin(x))) <= tol
    assert np.max(np.abs(c - np.cos(x))) <= tol
    # and relatively, away from the zeros
    big = np.abs(np.sin(x)) > 1e-3
    assert np.max(np.abs(s[big] / np.sin(x[big]) - 1.0)) <= 4 * np.finfo(float).eps


def test_sincos_outside_the_reduction_uses_the_c_library():
    x = np.array([2.0 * REDUCTION_LIMIT, -1e12, np.inf, -np.inf, np.nan])
    s, c = _sincos(x)
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(s, np.sin(x))
        np.testing.assert_array_equal(c, np.cos(x))


@pytest.mark.parametrize("kind", ["kloss", "dq"])
def test_fast_rhs_equals_reference_with_motors(kind, random_states):
    p = preset("fig9")
    motors = table2_motors(p, kind=kind, rated_torque=(8.0, 20.0))
    P = dyn.pack_params(p)
    ns = [int(m.n_states) for m in motors]
    kinds = np.array([int(motors[0].kind), int(motors[1].kind), ns[0], ns[1]])
    mp1, mp2 = motors[0].pack(), motors[1].pack()
    Q = pack_fast(P, kinds, mp1, mp2)
    rng = np.random.default_rng(3)
    n = 16 + sum(ns)
    for y16 in random_states(rng, 20, (3000.0, 9000.0)):
        y = np.concatenate([y16, rng.normal(size=n - 16)])
        y[14:16] = motors[0].synchronous_speed * 0.97, motors[1].synchronous_speed * 0.98
        dy, te = np.zeros(n), np.zeros(2)
        dy_ref, te_ref = np.zeros(n), np.zeros(2)
        fast_rhs(0.0, y, Q, dy, te)
        dyn.machine_rhs(0.0, y, P, kinds, mp1, mp2, dy_ref, te_ref)
        np.testing.assert_allclose(dy, dy_ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(dy_ref)))
        np.testing.assert_allclose(te, te_ref, rtol=1e-12, atol=1e-12)
