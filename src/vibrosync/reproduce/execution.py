"""Running one stage of ``vibrosync reproduce``: timing, the record, and its files.

Contract
--------
:func:`execute` calls a stage, saves the figures (``figures/<stem>.png`` and ``.svg``,
then clears them) and the simulation runs (``runs/<name>.nc``) it returned, and returns
a :class:`Finished`: the output (None when the stage produced nothing), its
:class:`~vibrosync.reproduce.outcome.StageRecord` (wall time from the call to the last
file written) and what it :class:`Kept` for the report.  A stage that raises
:class:`~vibrosync.reproduce.stages.base.NotAvailable` is recorded "not available" with
its reason; anything else but :class:`~vibrosync.errors.OutputError` (nothing more can be
written: it propagates and stops the run) and ``KeyboardInterrupt`` is recorded "failed"
with its message and traceback; what was kept before the failure stays kept.  The serial
and the parallel runner both run every stage through this function.
"""

from __future__ import annotations

import dataclasses
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vibrosync import plotting
from vibrosync.errors import OutputError
from vibrosync.reproduce.comparison import Quantity
from vibrosync.reproduce.document import Figure
from vibrosync.reproduce.outcome import FAILED, NOT_AVAILABLE, OK, StageRecord
from vibrosync.reproduce.stages.base import NotAvailable, StageOutput

__all__ = ["Kept", "Finished", "execute"]


@dataclass
class Kept:
    """What a stage left for the report, in the order it came."""

    figures: list[Figure] = field(default_factory=list)
    figure_files: list[Path] = field(default_factory=list)
    runs: list[Path] = field(default_factory=list)
    quantities: list[Quantity] = field(default_factory=list)
    summary: list[tuple[tuple[str, ...], Any]] = field(default_factory=list)


@dataclass(frozen=True)
class Finished:
    """One stage run: its output (None: nothing produced), record and kept files."""

    output: StageOutput | None
    record: StageRecord
    kept: Kept

    def portable(self) -> Finished:
        """The same without the drawn figures and simulation results (saved already): what
        another process needs, small enough to send back."""
        out = self.output
        if out is not None and (out.figures or out.runs):
            out = dataclasses.replace(out, figures=(), runs=())
        return Finished(out, self.record, self.kept)


def execute(name: str, title: str, fn: Callable[[], StageOutput], out_dir: Path) -> Finished:
    """Run stage ``name`` and keep its files (see the module docstring)."""
    t0 = time.perf_counter()
    kept = Kept()

    def record(status: str, message: str, detail: str = "", run_status: str = "") -> StageRecord:
        return StageRecord(name, title, status, message, time.perf_counter() - t0, detail,
                           run_status)

    try:
        out = fn()
        _keep(out, out_dir, kept)
    except NotAvailable as exc:
        return Finished(None, record(NOT_AVAILABLE, str(exc)), kept)
    except OutputError:
        raise  # nothing more can be written: stop the run, not just this stage
    except Exception as exc:  # noqa: BLE001 - recorded in the report, never hidden
        message = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
        return Finished(None, record(FAILED, message, traceback.format_exc()), kept)
    return Finished(out, record(OK, "", run_status=out.run_status), kept)


def _keep(out: StageOutput, out_dir: Path, kept: Kept) -> None:
    """Save the stage's figures and runs, collect its quantities and summary entries."""
    for f in out.figures:
        try:
            paths = plotting.save(f.figure, out_dir / "figures" / f.stem)
        finally:
            f.figure.clear()  # plain Figure objects (no pyplot): free their artists
        kept.figure_files.extend(paths)
        kept.figures.append(Figure(f.stem, f.title, f.caption, tuple(f.notes),
                                   png=out_dir / "figures" / f"{f.stem}.png"))
    for r in out.runs:
        path = out_dir / "runs" / f"{r.name}.nc"
        r.result.to_netcdf(path)
        kept.runs.append(path)
    kept.quantities.extend(out.quantities)
    kept.summary.extend(out.summary)
