"""The summary of a sweep (vibrosync.sweep.summarize), behind ``vibrosync sweep --json``.

References are counted by hand from the Dataset built here: statuses per point, the
distinct failures commonest first with their messages (white space folded, cut), the
points not computed yet under "".
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from vibrosync.sweep import MAX_FAILURES_SHOWN, FailureGroup, SweepSummary, summarize


def _dataset(status: list[str], message: list[str]) -> xr.Dataset:
    n = len(status)
    return xr.Dataset(
        {"value": ("kpsi1", np.arange(n, dtype=float)),
         "status": ("kpsi1", np.array(status, dtype=object)),
         "message": ("kpsi1", np.array(message, dtype=object))},
        coords={"kpsi1": np.linspace(3e4, 7e4, n)},
    )


def test_counts_and_failures_commonest_first() -> None:
    ds = _dataset(["ok", "stalled", "error", "stalled", "", "ok", "stalled"],
                  ["", "exciter 1 stalled", "boom\n  at  x", "exciter 1 stalled", "", "",
                   "exciter 0 stalled"])
    s = summarize(ds, "/tmp/s.zarr", ["a note"])
    assert isinstance(s, SweepSummary)
    assert s.status == {"": 1, "error": 1, "ok": 2, "stalled": 3}
    assert s.points == 7 and s.n_ok == 2
    assert s.failures == (FailureGroup("stalled", "exciter 1 stalled", 2),
                          FailureGroup("error", "boom at x", 1),
                          FailureGroup("stalled", "exciter 0 stalled", 1))
    d = s.to_dict()
    assert list(d) == ["store", "dims", "variables", "status", "failures", "warnings"]
    assert d["dims"] == {"kpsi1": 7}
    assert d["variables"] == ["value", "status", "message"]
    assert d["failures"][0] == {"status": "stalled", "message": "exciter 1 stalled", "count": 2}
    assert d["warnings"] == ["a note"] and d["store"] == "/tmp/s.zarr"


def test_failures_listed_at_most_and_messages_cut() -> None:
    n = MAX_FAILURES_SHOWN + 3
    ds = _dataset(["error"] * n, [f"failure {i} " + "x" * 400 for i in range(n)])
    s = summarize(ds)
    assert len(s.failures) == MAX_FAILURES_SHOWN
    assert s.status == {"error": n}
    assert all(len(f.message) == 300 for f in s.failures)


def test_no_failures() -> None:
    s = summarize(_dataset(["ok", "ok"], ["", ""]))
    assert s.failures == () and s.status == {"ok": 2} and s.store == ""
