"""The motors' root finder (vibrosync._roots.brentq) against scipy.optimize.brentq, the
routine it stands in for: the same root to the last bit, the same points evaluated, the
same iteration and call counts, the same errors; and the motors' operating points and
d-q motor fit against the same equations solved with SciPy."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

optimize = pytest.importorskip("scipy.optimize")

from vibrosync import _roots  # noqa: E402
from vibrosync.errors import ParameterError, RunFailed  # noqa: E402
from vibrosync.machine.motors import (  # noqa: E402
    DQMotor,
    KlossMotor,
    operating_point,
    table2_motors,
)


def _bits(x: float) -> int:
    return struct.unpack("<q", struct.pack("<d", x))[0]


def _both(f, a, b, **kw):
    """(root, RootResult, points) of vibrosync's and SciPy's brentq, each with the list
    of the points it evaluated."""
    out = []
    for solver in (_roots.brentq, optimize.brentq):
        seen: list[float] = []

        def g(x, *args, seen=seen):
            seen.append(x)
            return f(x, *args)

        root, info = solver(g, a, b, full_output=True, disp=False, **kw)
        out.append((root, info, seen))
    return out


def _assert_same(f, a, b, **kw):
    (r1, i1, s1), (r2, i2, s2) = _both(f, a, b, **kw)
    assert type(r1) is float
    assert _bits(r1) == _bits(r2), (r1, r2)
    assert [_bits(x) for x in s1] == [_bits(x) for x in s2]
    assert i1.function_calls == i2.function_calls == len(s1)
    assert i1.converged == i2.converged
    if not (f(a, *kw.get("args", ())) == 0 or f(b, *kw.get("args", ())) == 0):
        # at a root on an end of the bracket SciPy's C routine leaves its count unset
        assert i1.iterations == i2.iterations
    return i1


def _random_function(rng: np.random.Generator):
    """A smooth function from a random family, and a bracket with a sign change."""
    kind = rng.integers(5)
    c = rng.normal(size=5)
    if kind == 0:  # cubic polynomial
        def h(x):
            return c[0] + c[1] * x + c[2] * x * x + c[3] * x ** 3
    elif kind == 1:  # oscillating
        k = rng.uniform(0.5, 8.0)

        def h(x):
            return math.sin(k * x + c[0]) + 0.3 * c[1] * x
    elif kind == 2:  # steep exponential
        k = rng.uniform(0.1, 6.0)

        def h(x):
            return math.exp(k * x) - math.exp(k * c[0])
    elif kind == 3:  # Kloss-like torque curve minus a load
        sb = rng.uniform(0.02, 0.4)

        def h(x):
            s = 1.0 - x
            return 2.0 / (s / sb + sb / s) - abs(c[0]) * 0.5 if s != 0 else -1.0
    else:  # rational with a flat part
        def h(x):
            return math.atan(c[0] * 10 * (x - c[1])) + 1e-3 * c[2]
    scale = 10.0 ** rng.uniform(-8, 8)
    for _ in range(50):
        a, b = np.sort(rng.uniform(-3, 3, size=2))
        if kind == 3:
            a, b = np.sort(rng.uniform(0.0, 0.999, size=2))
        a, b = float(a), float(b)
        fa, fb = h(a), h(b)
        if fa * fb < 0:
            if rng.random() < 0.5:
                a, b = b, a
            return (lambda x: scale * h(x)), a, b
    return None


def test_same_roots_as_scipy_on_random_smooth_functions():
    rng = np.random.default_rng(20261215)
    done = 0
    while done < 400:
        got = _random_function(rng)
        if got is None:
            continue
        f, a, b = got
        kw = {}
        pick = rng.integers(4)
        if pick == 1:
            kw = {"xtol": 10.0 ** rng.uniform(-15, -2), "rtol": 10.0 ** rng.uniform(-15, -6)}
        elif pick == 2:
            kw = {"xtol": 1e-13, "rtol": 4 * np.finfo(float).eps}
        elif pick == 3:
            kw = {"maxiter": int(rng.integers(0, 8))}  # stops before converging, too
        _assert_same(f, a, b, **kw)
        done += 1


def test_same_roots_on_special_cases():
    # roots on an end of the bracket, a linear function (one secant step), extra args,
    # a huge bracket, subnormal tolerance, functions returning NumPy scalars
    _assert_same(lambda x: x - 1.0, 1.0, 3.0)
    _assert_same(lambda x: x - 3.0, 1.0, 3.0)
    _assert_same(lambda x: 2.0 * x - 1.0, 0.0, 1.0)
    _assert_same(lambda x, p, q: x * x - p * q, 0.0, 10.0, args=(2.0, 3.0))
    _assert_same(lambda x, p: x - p, -1e300, 1e300, args=(7.0,))
    _assert_same(lambda x: x ** 3 - 1e-200, 0.0, 1.0, xtol=5e-324)
    _assert_same(lambda x: np.float64(np.cos(x)), 0.0, 3.0)
    _assert_same(lambda x: np.tanh(50 * (x - 0.3)), -1, 2)  # integer ends
    info = _assert_same(lambda x: x * x - 2.0, 0.0, 3.0, maxiter=3)
    assert not info.converged and info.flag == "convergence error"
    root = _roots.brentq(lambda x: x * x - 2.0, 0.0, 2.0)
    assert root == optimize.brentq(lambda x: x * x - 2.0, 0.0, 2.0)
    assert isinstance(root, float)


@pytest.mark.parametrize("kw, error", [
    ({"xtol": 0.0}, ParameterError),
    ({"xtol": -1e-3}, ParameterError),
    ({"rtol": 1e-17}, ParameterError),
    ({"maxiter": -1}, ParameterError),
    ({"maxiter": 2}, RunFailed),
])
def test_bad_settings_raise_as_scipy(kw, error):
    def f(x):
        return x * x - 2.0

    with pytest.raises(Exception) as ref:
        optimize.brentq(f, 0.0, 3.0, **kw)
    with pytest.raises(error) as got:
        _roots.brentq(f, 0.0, 3.0, **kw)
    assert isinstance(got.value, type(ref.value))  # ValueError / RuntimeError
    assert str(got.value) == str(ref.value)


@pytest.mark.parametrize("f, a, b", [
    (lambda x: x * x + 1.0, -1.0, 2.0),  # no sign change
    (lambda x: x * x - 2.0, 2.0, 3.0),
    (lambda x: math.nan, 0.0, 1.0),  # NaN at the first end
    (lambda x: x - 2.0 if x < 1.5 else math.nan, 0.0, 3.0),  # NaN at the second
    (lambda x: x - 2.0 if x < 2.5 else math.nan, 0.0, 3.0),
    (lambda x: x - 1.0, 0.0, math.nan),
])
def test_bad_brackets_raise_as_scipy(f, a, b):
    with pytest.raises(ValueError) as ref:
        optimize.brentq(f, a, b)
    with pytest.raises(ParameterError) as got:
        _roots.brentq(f, a, b)
    assert str(got.value) == str(ref.value)


def test_errors_of_the_function_pass_through():
    def f(x):
        raise ZeroDivisionError("inside f")

    with pytest.raises(ZeroDivisionError):
        _roots.brentq(f, 0.0, 1.0)


# --- the motors' own equations -----------------------------------------------------------
def _motors():
    kloss = list(table2_motors(kind="kloss"))
    dq = list(table2_motors(kind="dq"))
    kloss.append(KlossMotor(50.0, 2, 1440.0, 10.0, 2.2))
    return kloss + dq


@pytest.mark.parametrize("share", [0.0, 0.1, 0.5, 0.9, 1.0])
def test_operating_points_as_with_scipy(share):
    for m in _motors():
        ws = m.synchronous_speed
        if isinstance(m, KlossMotor):
            sb_m, sb_g, tm = m.breakdown_slip, -m.breakdown_slip, m.torque
            t_b = m.breakdown_torque
        else:
            sb_m, sb_g, tm = m.breakdown()[0], m.breakdown(generator=True)[0], m.steady_torque
            t_b = m.breakdown()[1]
        friction = 0.2 * share * t_b / ws

        def load(w, friction=friction, share=share, t_b=t_b):
            return friction * w + 0.5 * share * t_b

        def f(w, tm=tm, load=load):
            return float(tm(w)) - float(load(w))

        lo, hi = ws * (1.0 - sb_m), ws * (1.0 - sb_g)
        _assert_same(f, lo, hi, xtol=1e-13, rtol=4 * np.finfo(float).eps)
        want = optimize.brentq(f, lo, hi, xtol=1e-13, rtol=4 * np.finfo(float).eps)
        assert _bits(operating_point(m, load).omega) == _bits(want)


@pytest.mark.parametrize("f_supply, pole_pairs, rpm, torque, ratio, c, k", [
    (15.8323, 2, 470.0, 6.4, 2.5, 1.0, 20.0),
    (47.5006, 2, 1410.0, 7.5, 2.5, 1.0, 20.0),
    (50.0, 2, 1440.0, 10.0, 2.2, 0.8, 15.0),
    (50.0, 3, 960.0, 25.0, 3.0, 1.2, 30.0),
])
def test_dq_motor_fit_as_with_scipy(f_supply, pole_pairs, rpm, torque, ratio, c, k):
    """DQMotor.from_rated solves two equations by brentq (the breakdown slip at the rated
    slip, then the breakdown ratio); solved here with SciPy from the documented rule."""
    m = DQMotor.from_rated(f_supply, pole_pairs, rpm, torque, ratio, rs_over_rr=c,
                           lm_over_ll=k)
    ref = KlossMotor(f_supply, pole_pairs, rpm, torque, ratio)
    we = 2.0 * math.pi * f_supply

    def build(rho, scale):
        ll = scale / we
        lm = k * ll
        rr = rho * scale
        return DQMotor(f_supply=f_supply, pole_pairs=pole_pairs, Rs=c * rr, Rr=rr,
                       Ls=ll + lm, Lr=ll + lm, Lm=lm, voltage=m.voltage)

    def slip_gap(lr):
        return build(math.exp(lr), 1.0).breakdown()[0] - ref.rated_slip

    def excess(lr):
        u = build(math.exp(lr), 1.0)
        return math.log(u.breakdown()[1] / u.steady_torque(ref.rated_speed) / ratio)

    kw = {"xtol": 1e-14, "rtol": 1e-14, "maxiter": 200}
    _assert_same(slip_gap, math.log(1e-10), math.log(1e4), **kw)
    lo = optimize.brentq(slip_gap, math.log(1e-10), math.log(1e4), **kw)
    _assert_same(excess, lo, math.log(1e4), **kw)
    rho = math.exp(optimize.brentq(excess, lo, math.log(1e4), **kw))
    unit = build(rho, 1.0)
    want = build(rho, unit.steady_torque(ref.rated_speed) / torque)
    for name in ("Rs", "Rr", "Ls", "Lr", "Lm"):
        assert _bits(getattr(m, name)) == _bits(getattr(want, name)), name
