"""Parameter sweeps: grids, Monte-Carlo samples, process pools, Dask, resumable Zarr stores.

``sweep(base_params, grid, quantity=...)`` evaluates a quantity over the points of a
:class:`Grid` (orthogonal named axes) or a :class:`MonteCarlo` sample and returns an
:class:`xarray.Dataset` whose coordinates are the grid.

* a *vectorized* quantity (e.g. the closed-form quantities of Eq. 10-27 of Hou et al.,
  *Machines* 2025, 13, 534) is called **once** with a
  :class:`~vibrosync.theory.params.Params` whose swept fields are arrays;
* a *per-point* quantity (e.g. one simulation of Section 7 per point) is called once per
  point, in chunks of points per task, on a local process pool (``spawn`` context), a
  Dask ``distributed`` cluster or any :class:`concurrent.futures.Executor`.

A point that raises is recorded (``status = "error"``, ``message``) and never stops the
sweep.  With ``store=`` the results are written chunk by chunk into a Zarr store; running
the same sweep on the same store resumes it (see :func:`sweep` for the layout and the
argument why a ``kill -9`` at any moment loses nothing and duplicates nothing).

One concern per module (layer 6; each imports only the ones above it in this list and
lower layers):

======================  ==================================================================
``designs``             :class:`Grid`, :class:`MonteCarlo`, the block partition of a design
``tasks``               the worker side: one block of points evaluated, errors recorded
``closed_forms``        the named closed-form quantities (Eq. 10-27), vectorized or per point
``simulation_point``    one simulation per point (Section 7), motor axes
``quantities``          the :class:`SweepQuantity` protocol, the adapter of plain callables
``executors``           local process pool, Dask, any Executor, serial; worker start-up, Ctrl-C
``store``               memory and Zarr sinks, the store specification and resume
``machine_quantities``  a described machine's closed forms and simulation per point
``runner``              :func:`sweep`: quantity, chunking, pending chunks, vectorized or tasks
``summary``             :class:`SweepSummary`: status counts and distinct failures of a sweep
======================  ==================================================================

A sweep of a described machine (``sweep(machine, grid, quantity=...)`` with a
:class:`vibrosync.machines.Machine`) names its axes by field path (``body.screen.mass``,
``support.s1.kx``, ``exciter.e2.motor.f_supply``: :mod:`vibrosync.machines.paths`) and
evaluates the machine's quantities (:mod:`vibrosync.sweep.machine_quantities`) with the
same runner, Dataset layout, stores, executors and failure records.

The function :func:`sweep` shares its name with this package: ``from vibrosync.sweep import
sweep`` and ``vibrosync.sweep.sweep(...)`` are the function (no submodule is called
``sweep``).  The text syntax of ``--axis`` and ``--sample`` lives in :mod:`vibrosync.syntax`
(``parse_axis`` and ``parse_distribution`` are re-exported here).
"""

from __future__ import annotations

# names the flat module ``vibrosync/sweep.py`` had in its namespace keep resolving here
from vibrosync._io import output_error as output_error
from vibrosync.errors import OutputError as OutputError
from vibrosync.errors import ParameterError as ParameterError
from vibrosync.errors import SchedulerError as SchedulerError
from vibrosync.errors import StoreMismatchError as StoreMismatchError
from vibrosync.errors import SweepError as SweepError
from vibrosync.sweep.designs import Design as Design
from vibrosync.sweep.designs import Grid as Grid
from vibrosync.sweep.designs import MonteCarlo as MonteCarlo
from vibrosync.sweep.executors import PARENT_POLL_S as PARENT_POLL_S
from vibrosync.sweep.executors import SCHEDULER_TIMEOUT as SCHEDULER_TIMEOUT
from vibrosync.sweep.executors import shutdown_pools as shutdown_pools
from vibrosync.sweep.machine_quantities import MACHINE_QUANTITIES as MACHINE_QUANTITIES
from vibrosync.sweep.machine_quantities import MachineClosedForm as MachineClosedForm
from vibrosync.sweep.machine_quantities import MachineSimulationPoint as MachineSimulationPoint
from vibrosync.sweep.machine_quantities import machine_closed_form as machine_closed_form
from vibrosync.sweep.quantities import QUANTITIES as QUANTITIES
from vibrosync.sweep.quantities import ClosedForm as ClosedForm
from vibrosync.sweep.quantities import ClosedFormPoint as ClosedFormPoint
from vibrosync.sweep.quantities import FunctionQuantity as FunctionQuantity
from vibrosync.sweep.quantities import SimulationPoint as SimulationPoint
from vibrosync.sweep.quantities import SweepQuantity as SweepQuantity
from vibrosync.sweep.quantities import as_quantity as as_quantity
from vibrosync.sweep.quantities import closed_form as closed_form
from vibrosync.sweep.quantities import quantity_names as quantity_names
from vibrosync.sweep.quantities import vectorized as vectorized
from vibrosync.sweep.runner import MAX_AUTO_CHUNK as MAX_AUTO_CHUNK
from vibrosync.sweep.runner import TASKS_PER_WORKER as TASKS_PER_WORKER
from vibrosync.sweep.runner import VECTORIZED_CHUNK as VECTORIZED_CHUNK
from vibrosync.sweep.runner import ProgressCallback as ProgressCallback
from vibrosync.sweep.runner import sweep as sweep
from vibrosync.sweep.store import DONE_ARRAY as DONE_ARRAY
from vibrosync.sweep.store import INIT_ATTR as INIT_ATTR
from vibrosync.sweep.store import LOCK_FILE as LOCK_FILE
from vibrosync.sweep.store import SPEC_ATTR as SPEC_ATTR
from vibrosync.sweep.store import STORE_FORMAT as STORE_FORMAT
from vibrosync.sweep.store import open_sweep as open_sweep
from vibrosync.sweep.summary import MAX_FAILURES_SHOWN as MAX_FAILURES_SHOWN
from vibrosync.sweep.summary import FailureGroup as FailureGroup
from vibrosync.sweep.summary import SweepSummary as SweepSummary
from vibrosync.sweep.summary import summarize as summarize
from vibrosync.sweep.tasks import MAX_MESSAGE as MAX_MESSAGE
from vibrosync.syntax import DISTRIBUTIONS as DISTRIBUTIONS
from vibrosync.syntax import parse_axis as parse_axis
from vibrosync.syntax import parse_distribution as parse_distribution
from vibrosync.theory.params import Params as Params
from vibrosync.theory.params import field_names as field_names

__all__ = [
    "FailureGroup",
    "SweepSummary",
    "summarize",
    "MAX_FAILURES_SHOWN",
    "MACHINE_QUANTITIES",
    "MachineClosedForm",
    "MachineSimulationPoint",
    "machine_closed_form",
    "QUANTITIES",
    "ClosedForm",
    "ClosedFormPoint",
    "FunctionQuantity",
    "Grid",
    "MonteCarlo",
    "ProgressCallback",
    "SimulationPoint",
    "StoreMismatchError",
    "SweepError",
    "SweepQuantity",
    "as_quantity",
    "closed_form",
    "open_sweep",
    "parse_axis",
    "parse_distribution",
    "quantity_names",
    "shutdown_pools",
    "sweep",
    "vectorized",
]
