"""Layer 3: the integrators.

* :mod:`~vibrosync.integrate.tableau`: the DOP853 tableau (one copy, vendored, checked).
* :mod:`~vibrosync.integrate.kernel`: the Runge-Kutta stage arithmetic (Numba, inlined).
* :mod:`~vibrosync.integrate.dop853`: the adaptive stepper with PI controller, dense output
  and the machine's health checks (Numba, the right-hand side inlined).
* :mod:`~vibrosync.integrate.status`: the outcome codes and what each means.

The fixed-step period map of :mod:`vibrosync.averaging` uses the same tableau and kernel.
Imports: layers 0-2 (numeric helpers, the machine's compiled right-hand side) only.
"""

from vibrosync.integrate.status import Status
from vibrosync.integrate.tableau import DOP853, ButcherTableau

__all__ = ["Status", "DOP853", "ButcherTableau"]
