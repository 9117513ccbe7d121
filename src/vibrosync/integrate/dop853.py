"""The paper machine's compiled stepper and its right-hand sides, and the cache hygiene.

The entry point the simulator (:mod:`vibrosync.simulation.backends`), the ensemble runner
(:mod:`vibrosync.integrate.batch`) and the tests call: :func:`integrate` is the one
stepper loop of :mod:`vibrosync.integrate.stepper` compiled with the paper machine's
system block (:mod:`vibrosync.integrate.systems`: SYSTEM_MACHINE, SYSTEM_FAST,
SYSTEM_TEST), :func:`rhs` that block's right-hand side callable from Python, and
:func:`rhs_loop`/:func:`rhs_cost_loop` benchmarks of its cost.

The right-hand side is a module-level global of the stepper, not a function argument,
so that Numba can cache the compiled integrator on disk.  Numba checks only a cached
function's own file; :func:`refresh_cache` (called by the simulator and the averaging
before their first compiled call) drops cached code when a file it inlines has changed.

Everything here is private; :mod:`vibrosync.simulation` is the public entry point.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
import numpy as np

from vibrosync.integrate.status import (  # noqa: F401  (the codes' former home)
    STATUS_DIVERGED,
    STATUS_MAX_STEPS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STALLED,
    STATUS_STEP_UNDERFLOW,
)
from vibrosync.integrate.stepper import (
    ERR_EXP,
    MAX_FACTOR,
    MIN_FACTOR,
    PI_ALPHA,
    PI_BETA,
    SAFETY,
    WORK_ROWS,
    integrate,
)
from vibrosync.integrate.systems import SYSTEM_FAST, SYSTEM_MACHINE, SYSTEM_TEST, evaluate
from vibrosync.machine.dynamics import IDX_PHI, machine_rhs

__all__ = [
    "SYSTEM_MACHINE",
    "SYSTEM_TEST",
    "SYSTEM_FAST",
    "SAFETY",
    "MIN_FACTOR",
    "MAX_FACTOR",
    "ERR_EXP",
    "PI_ALPHA",
    "PI_BETA",
    "integrate",
    "WORK_ROWS",
    "rhs",
    "rhs_loop",
    "rhs_cost_loop",
    "refresh_cache",
]


# ---------------------------------------------------------------------- cache hygiene
#: Modules whose compiled functions inline code of other files (the stepper, the
#: averaging's period map, the right-hand side): their cached code goes when any of the
#: files in _CACHE_DEPS changes.
_CACHE_DEPENDENTS = ("dop853.", "stepper.", "systems.", "health.", "batch.", "rhs.",
                     "fast_rhs.", "period_map.", "kernel.")
_CACHE_DEPS = ("machine/rhs.py", "machine/layout.py", "machine/motor_kernels.py",
               "machine/fast_rhs.py", "machine/trig.py", "integrate/batch.py",
               "analysis/period_map.py", "integrate/dop853.py", "integrate/stepper.py",
               "integrate/systems.py", "integrate/health.py", "integrate/status.py",
               "integrate/kernel.py", "integrate/tableau.py")
_cache_checked = False


def refresh_cache() -> None:
    """Drop Numba's cached machine code when a module it inlines has changed (once per
    process).

    Numba checks only the source file of the cached function itself; the stepper inlines
    ``dynamics.machine_rhs``, ``motors.motor_torque``/``motor_derivs`` and the stage
    kernel, so an edit of those files would otherwise leave a stale binary.  A stamp of
    their contents is kept beside the cache; on mismatch the index files of the dependent
    modules are removed (best effort: a read-only install simply recompiles in memory).
    """
    global _cache_checked
    if _cache_checked:
        return
    _cache_checked = True
    _drop_stale_cache()


def _drop_stale_cache() -> None:
    pkg = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for name in _CACHE_DEPS:
        try:
            h.update((pkg / name).read_bytes())
        except OSError:
            return
    digest = h.hexdigest()
    dirs = [pkg / d / "__pycache__" for d in (".", "integrate", "machine", "analysis")]
    if os.environ.get("NUMBA_CACHE_DIR"):
        dirs.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    for d in dirs:
        stamp = d / "vibrosync-simulator.stamp"
        try:
            if stamp.exists() and stamp.read_text() == digest:
                continue
            if d.exists():
                for f in d.rglob("*.nb[ic]"):
                    if f.name.startswith(_CACHE_DEPENDENTS):
                        f.unlink(missing_ok=True)
            d.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            pass


# ---------------------------------------------------------------------- right-hand sides
@numba.njit(cache=True, nogil=True)
def rhs(system, t, y, P, kinds, mp1, mp2, dy, te):  # pragma: no cover - compiled
    """The system block's right-hand side (:func:`vibrosync.integrate.systems.evaluate`)
    as a function of its own (callable from Python)."""
    evaluate(system, t, y, P, kinds, mp1, mp2, dy, te)


@numba.njit(cache=True, nogil=True)
def rhs_loop(n_calls, y, P, kinds, mp1, mp2):  # pragma: no cover - compiled
    """Call the machine RHS n_calls times inside compiled code (benchmark of its cost)."""
    dy = np.empty_like(y)
    te = np.empty(2)
    acc = 0.0
    yy = y.copy()
    for k in range(n_calls):
        yy[IDX_PHI] = y[IDX_PHI] + 1e-9 * k  # defeat hoisting of the call out of the loop
        machine_rhs(0.0, yy, P, kinds, mp1, mp2, dy, te)
        acc += dy[13]
    return acc


@numba.njit(cache=True, nogil=True, _nrt=False)
def rhs_cost_loop(n_calls, y, P, kinds, mp1, mp2, system, yy, dy, te):  # pragma: no cover
    """Call the right-hand side of ``system`` (SYSTEM_MACHINE, or SYSTEM_FAST with P =
    pack_fast's vector) n_calls times as the stepper calls it: directly, without
    reference counting (yy, dy (n,) and te (2,) scratch).  Benchmark of its cost."""
    acc = 0.0
    for j in range(y.shape[0]):
        yy[j] = y[j]
    for k in range(n_calls):
        yy[IDX_PHI] = y[IDX_PHI] + 1e-9 * k  # defeat hoisting of the call out of the loop
        evaluate(system, 0.0, yy, P, kinds, mp1, mp2, dy, te)
        acc += dy[13]
    return acc
