"""The samples of one run as the integrator wrote them, and the one builder of their Dataset.

:class:`RunSamples` holds the sample times and the sample array of a run of the paper's
machine (the 16 mechanical states of :data:`vibrosync.machine.dynamics.STATE_NAMES`, the
motors' own states, then the torques Te1, Te2; Section 7) as NumPy arrays, gives each
variable of the run by name (:meth:`RunSamples.column`, theta = n phi1 - phi2 included)
and builds the xarray Dataset of :attr:`vibrosync.simulation.SimulationResult.data` from
them (:meth:`RunSamples.to_dataset`).  The digest, lock test, speeds and amplitudes of a
run read the columns, so a run that is only summarised (``vibrosync simulate --json``)
never imports xarray or pandas (about 0.25 s of start-up); the Dataset is built on the
first access to ``data``, from the same arrays, variable for variable what it was when it
was built at the end of the run.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from vibrosync.machine.dynamics import N_MECH, STATE_NAMES

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["RunSamples", "time_coordinate"]

#: Units of the coordinates; their rates take "/s".
_UNITS = {"x1": "m", "y1": "m", "psi1": "rad", "x2": "m", "y2": "m", "psi2": "rad",
          "phi1": "rad", "phi2": "rad"}


@dataclass(frozen=True, eq=False)
class RunSamples:
    """The samples of a run: ``t`` (k,) in s and ``values`` (k, n + 2), row i the state at
    t[i] (the 16 mechanical states, the motors' states, Te1, Te2).

    ``ratio`` is the frequency ratio n of theta = n phi1 - phi2, ``n_states`` the number
    of states of each motor model.  Views of the arrays are kept, not copies.
    """

    t: np.ndarray
    values: np.ndarray
    ratio: Any
    n_states: tuple[int, ...]
    _theta: list[np.ndarray] = field(default_factory=list, init=False, repr=False)

    @classmethod
    def of_run(cls, params: Any, n_states: Sequence[int], t: np.ndarray,
               values: np.ndarray) -> RunSamples:
        """The samples of a run of ``params`` (its frequency ratio ``params.n``)."""
        return cls(t, values, params.n, tuple(int(k) for k in n_states))

    @property
    def n_columns(self) -> int:
        """Number of states (mechanical and motor) per sample."""
        return N_MECH + sum(self.n_states)

    def theta(self) -> np.ndarray:
        """theta = n phi1 - phi2 (rad, continuous), computed once."""
        if not self._theta:
            self._theta.append(self.ratio * self.values[:, 6] - self.values[:, 7])
        return self._theta[0]

    def column(self, name: str) -> np.ndarray:
        """One variable of the run by its Dataset name: "t", a state (x1 ... dphi2), "Te1",
        "Te2" or "theta" (a view of the samples where it is one)."""
        if name == "t":
            return np.asarray(self.t, dtype=float)
        if name == "theta":
            return self.theta()
        n = self.n_columns
        if name == "Te1":
            j = n
        elif name == "Te2":
            j = n + 1
        elif name in STATE_NAMES:
            j = STATE_NAMES.index(name)
        else:
            raise KeyError(name)
        return np.asarray(self.values[:, j], dtype=float)

    def to_dataset(self) -> xr.Dataset:
        """The samples as a Dataset (variables: :class:`~vibrosync.simulation.
        SimulationResult`).  The variables wrap the NumPy arrays directly (``fastpath``)
        and the time index is built by :func:`time_coordinate`: xarray's checks of other
        array types import dask when it is installed, a third of a second at the first
        run of a process."""
        import xarray as xr

        def var(dims: Any, values: np.ndarray, attrs: dict[str, str]) -> xr.Variable:
            return xr.Variable(dims, np.asarray(values, dtype=float), attrs, fastpath=True)

        arr, n = self.values, self.n_columns
        data: dict[str, Any] = {}
        for j, name in enumerate(STATE_NAMES):
            base = name[1:] if j >= 8 else name
            u = _UNITS[base] + ("/s" if j >= 8 else "")
            data[name] = var("t", arr[:, j], {"units": u})
        data["Te1"] = var("t", arr[:, n], {"units": "N*m", "long_name": "torque on EB1"})
        data["Te2"] = var("t", arr[:, n + 1], {"units": "N*m", "long_name": "torque on EB2"})
        data["theta"] = var("t", self.theta(),
                            {"units": "rad", "long_name": "n phi1 - phi2 (continuous)"})
        k = N_MECH
        for i, m in enumerate(self.n_states):
            if m:
                dims = ("t", f"motor{i + 1}_state")
                data[f"motor{i + 1}_states"] = var(dims, arr[:, k:k + m], {})
                k += m
        return xr.Dataset(data, coords=time_coordinate(var("t", self.t, {"units": "s"})))


def time_coordinate(t: xr.Variable) -> xr.Coordinates:
    """The time coordinate of a run's samples with its index built here (xarray would
    otherwise check the values for a dask array, importing dask at a process's first run)."""
    import pandas as pd
    import xarray as xr

    index = xr.indexes.PandasIndex(pd.Index(t.values, name="t"), "t")
    return xr.Coordinates({"t": t}, indexes={"t": index})
