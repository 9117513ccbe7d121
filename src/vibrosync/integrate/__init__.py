"""Layer 3: the integrators.

* :mod:`~vibrosync.integrate.tableau`: the DOP853 tableau (one copy, vendored, checked).
* :mod:`~vibrosync.integrate.kernel`: the Runge-Kutta stage arithmetic (Numba, inlined).
* :mod:`~vibrosync.integrate.stepper`: the one adaptive stepper loop (PI controller, dense
  output, health checks), written once; as a module it is the paper machine's stepper, and
  :mod:`vibrosync.machines.compiled` instantiates its text for each generated machine.
* :mod:`~vibrosync.integrate.systems`: the paper machine's system block (its reference and
  fast right-hand sides, a test problem, sample torques and health checks).
* :mod:`~vibrosync.integrate.health`: the stall rule of the health checks.
* :mod:`~vibrosync.integrate.dop853`: the paper machine's entry points (the stepper, its
  right-hand side, cost benchmarks) and the hygiene of Numba's disk cache.
* :mod:`~vibrosync.integrate.batch`: many runs of the stepper in one threaded call.
* :mod:`~vibrosync.integrate.status`: the outcome codes and what each means.

The fixed-step period map of :mod:`vibrosync.averaging` uses the same tableau and kernel.
Imports: layers 0-2 (numeric helpers, the machine's compiled right-hand side) only.
"""

from vibrosync.integrate.status import Status
from vibrosync.integrate.tableau import DOP853, ButcherTableau

__all__ = ["Status", "DOP853", "ButcherTableau"]
