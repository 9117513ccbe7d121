"""Brent's root finder on a bracket, as ``scipy.optimize.brentq`` computes it (layer 0:
imports only :mod:`vibrosync.errors` and :mod:`vibrosync._json`).

Contract: :func:`brentq` returns, for the same ``f``, bracket and tolerances, the same
root to the last bit as ``scipy.optimize.brentq`` (SciPy's C routine
``scipy/optimize/Zeros/brentq.c`` and its Python wrapper ``_zeros_py.brentq``), after the
same number of iterations and function calls: the same defaults (``xtol=2e-12``,
``rtol=4*eps``, ``maxiter=100``), the same double arithmetic in the same order, the same
convergence tests and the same checks.  It exists so that the motors' operating points
(a couple of roots per run) do not pull in ``scipy.optimize`` (about 0.3 s of start-up,
most of it ``scipy.linalg``), while every simulation stays bit-identical to the runs made
with SciPy's routine.  tests/test_roots.py compares the two on random brackets and on
the motors' own equations.

Method (Brent 1973, *Algorithms for Minimization Without Derivatives*, ch. 4; Press et
al., *Numerical Recipes*, 2nd ed., section 9.3): keep a bracket [xcur, xblk] with
|f(xcur)| <= |f(xblk)|; step by inverse quadratic extrapolation (or the secant when the
bracket was just reversed) while the step is shorter than half the previous one and
inside the bracket, else bisect; stop when half the bracket is below
``delta = (xtol + rtol |xcur|) / 2`` or f(xcur) == 0.

Errors (the built-in bases SciPy raises, so ``except ValueError`` keeps working): a
bracket without a sign change, a NaN function value, ``xtol <= 0``, ``rtol < 4 eps`` or
``maxiter < 0`` raise :class:`~vibrosync.errors.ParameterError` (a ``ValueError``); no
convergence within ``maxiter`` iterations raises :class:`~vibrosync.errors.RunFailed` (a
``RuntimeError``), unless ``disp=False``.
"""

from __future__ import annotations

import math
import operator
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from vibrosync._json import ResultMixin, quantity
from vibrosync.errors import ParameterError, RunFailed

__all__ = ["BRENTQ_MAXITER", "BRENTQ_RTOL", "BRENTQ_XTOL", "RootResult", "brentq"]

#: Default absolute tolerance of the root (scipy.optimize's ``_xtol``).
BRENTQ_XTOL = 2e-12
#: Default and smallest relative tolerance, 4 machine epsilons (scipy.optimize's ``_rtol``).
BRENTQ_RTOL = 4 * sys.float_info.epsilon
#: Default iteration limit (scipy.optimize's ``_iter``).
BRENTQ_MAXITER = 100


@dataclass(frozen=True)
class RootResult(ResultMixin):
    """How :func:`brentq` ended (``full_output=True``), as SciPy's ``RootResults``.

    A root found at an end of the bracket reports 0 iterations (SciPy's C routine leaves
    its count unset there).
    """

    root: float = quantity("", "the root found (the last iterate if not converged)")
    iterations: int = quantity("", "iterations of the main loop")
    function_calls: int = quantity("", "evaluations of f")
    converged: bool = quantity("", "True when the tolerance was met")

    @property
    def flag(self) -> str:
        """SciPy's wording: "converged" or "convergence error"."""
        return "converged" if self.converged else "convergence error"


def brentq(
    f: Callable[..., Any],
    a: float,
    b: float,
    args: tuple[Any, ...] = (),
    xtol: float = BRENTQ_XTOL,
    rtol: float = BRENTQ_RTOL,
    maxiter: int = BRENTQ_MAXITER,
    full_output: bool = False,
    disp: bool = True,
) -> float | tuple[float, RootResult]:
    """A root of ``f`` in [a, b], bit for bit as ``scipy.optimize.brentq(f, a, b, ...)``.

    ``f(x, *args)`` must have opposite signs at ``a`` and ``b``.  The root ``x0`` found
    satisfies ``|x - x0| <= xtol + rtol |x0|`` for a true root ``x`` (up to the
    function's own rounding).  Returns the root (a float), or ``(root, RootResult)`` with
    ``full_output``.  Errors: see the module docstring.
    """
    if not isinstance(args, tuple):
        args = (args,)
    maxiter = operator.index(maxiter)
    if xtol <= 0:
        raise ParameterError(f"xtol too small ({xtol:g} <= 0)", field_name="xtol")
    if rtol < BRENTQ_RTOL:
        raise ParameterError(f"rtol too small ({rtol:g} < {BRENTQ_RTOL:g})",
                             field_name="rtol")
    if maxiter < 0:
        raise ParameterError("maxiter must be >= 0", field_name="maxiter")
    xtol, rtol = float(xtol), float(rtol)
    calls = 0

    def func(x: float) -> float:
        nonlocal calls
        fx = f(x, *args)
        calls += 1
        fx = float(fx)
        if math.isnan(fx):
            raise ParameterError(f"The function value at x={x} is NaN; solver cannot continue.")
        return fx

    # scipy/optimize/Zeros/brentq.c, statement by statement
    xpre, xcur = float(a), float(b)
    xblk = 0.0
    fblk = spre = scur = 0.0
    fpre = func(xpre)
    fcur = func(xcur)
    if fpre * fcur > 0:
        raise ParameterError("f(a) and f(b) must have different signs")
    if fpre == 0:
        return _done(xpre, 0, calls, True, full_output, disp)
    if fcur == 0:
        return _done(xcur, 0, calls, True, full_output, disp)
    iterations = 0
    for _ in range(maxiter):
        iterations += 1
        if fpre != 0 and fcur != 0 and (fpre < 0) != (fcur < 0):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre

            fpre = fcur
            fcur = fblk
            fblk = fpre

        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return _done(xcur, iterations, calls, True, full_output, disp)

        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            a_, b_ = abs(spre), 3 * abs(sbis) - delta
            if 2 * abs(stry) < (a_ if a_ < b_ else b_):  # the C macro MIN(a, b)
                # good short step
                spre = scur
                scur = stry
            else:
                # bisect
                spre = sbis
                scur = sbis
        else:
            # bisect
            spre = sbis
            scur = sbis

        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta

        fcur = func(xcur)
    return _done(xcur, iterations, calls, False, full_output, disp)


def _done(x: float, iterations: int, calls: int, converged: bool, full_output: bool,
          disp: bool) -> float | tuple[float, RootResult]:
    if not converged and disp:
        raise RunFailed(f"Failed to converge after {iterations} iterations.")
    if full_output:
        return x, RootResult(x, iterations, calls, converged)
    return x
