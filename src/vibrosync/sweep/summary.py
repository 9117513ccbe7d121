"""What a finished (or resumed) sweep holds: the result object behind ``vibrosync sweep``.

:func:`summarize` reads a sweep's Dataset (:func:`vibrosync.sweep.sweep`): its store, its
dimensions and variables, how many points ended in each status ("ok", a failure status of
the simulator or of a closed form, or "" for a point not computed yet), and the distinct
failures, commonest first, each with its message, so that a failed point shows why and not
only a count (issue 10's rule: a failing point is recorded with its error).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from vibrosync._json import ResultMixin, quantity

__all__ = ["FailureGroup", "SweepSummary", "summarize", "MAX_FAILURES_SHOWN"]

#: Distinct failures listed in a summary (the rest are counted in ``status``).
MAX_FAILURES_SHOWN = 5
#: Length at which a failure's message is cut (white space folded first).
_MESSAGE_CHARS = 300


@dataclass(frozen=True)
class FailureGroup(ResultMixin):
    """Points that ended with the same status and message."""

    status: str = quantity("", "the points' status")
    message: str = quantity("", "their error message (white space folded, cut at 300 chars)")
    count: int = quantity("", "number of points")


@dataclass(frozen=True)
class SweepSummary(ResultMixin):
    """A sweep's store and what its points hold."""

    store: str = quantity("", "path of the Zarr store ('' when kept in memory)")
    dims: dict[str, int] = quantity("", "size of each dimension")
    variables: tuple[str, ...] = quantity("", "the data variables")
    status: dict[str, int] = quantity("", "points per status ('' = not computed yet)")
    failures: tuple[FailureGroup, ...] = quantity("", "distinct failures, commonest first")
    warnings: tuple[str, ...] = quantity("", "notes on the inputs")

    @property
    def points(self) -> int:
        """Number of points of the grid."""
        return sum(self.status.values())

    @property
    def n_ok(self) -> int:
        """Points computed without error."""
        return self.status.get("ok", 0)


def summarize(ds: Any, store: object = "", warnings: tuple[str, ...] | list[str] = (),
              ) -> SweepSummary:
    """The :class:`SweepSummary` of a sweep's Dataset (``status`` and ``message`` variables
    as :func:`vibrosync.sweep.sweep` writes them)."""
    status = np.asarray(ds["status"].values).ravel().astype(str)
    message = np.asarray(ds["message"].values).ravel().astype(str)
    counts = {str(k): int(v) for k, v in zip(*np.unique(status, return_counts=True),
                                             strict=True)}
    bad = (status != "ok") & (status != "")
    groups = Counter((str(st), " ".join(str(msg).split())[:_MESSAGE_CHARS])
                     for st, msg in zip(status[bad], message[bad], strict=True))
    ranked = sorted(groups.items(), key=lambda kv: -kv[1])[:MAX_FAILURES_SHOWN]
    return SweepSummary(
        store=str(store),
        dims={str(k): int(v) for k, v in ds.sizes.items()},
        variables=tuple(str(v) for v in ds.data_vars),
        status=counts,
        failures=tuple(FailureGroup(s, m, c) for (s, m), c in ranked),
        warnings=tuple(warnings),
    )
