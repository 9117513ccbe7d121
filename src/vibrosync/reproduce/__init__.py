"""``vibrosync reproduce``: every figure and table of Hou et al. (2025) beside ours.

Hou, Liang, Zhang, Wang, *Studies on Vibration and Synchronization Characteristics of an
Anti-Resonance System Driven by Triple-Frequency Excitation*, Machines 2025, 13(7), 534.

The package (layer 8) holds no physics: the stages compute through the library
(:mod:`vibrosync.theory`, :mod:`vibrosync.simulation`, :mod:`vibrosync.analysis`,
:mod:`vibrosync.verdicts`) and draw with :mod:`vibrosync.plotting`.

=====================  ===================================================================
module                 concern
=====================  ===================================================================
``paper``              every value the paper prints, once, with where it is printed
``comparison``         a number of ours beside the paper's: tolerance, Eq. 28 errors, verdict
``settings``           grid sizes and run lengths (full and quick)
``stages/``            one module per figure or group of numbers; typed outputs
``outcome``            the stage records and outputs of a run
``rows``, ``findings`` the tables and the sentences of the report
``build``              the document model of a run, and the summary record
``document``           the document model (sections, paragraphs, tables, figures)
``render_markdown``,   its three renderers: ``report.md``, ``report.html``,
``render_html``,       ``summary.json``
``render_json``
``plan``               the stages, what each needs, how each is called
``execution``          one stage run: timing, record, its figures and runs saved
``parallel``           the stages side by side in worker processes
``runner``             :func:`reproduce`: the stages (one by one or side by side), atomic
                       writes, progress
=====================  ===================================================================

``vibrosync.reproduce(out_dir, quick=..., progress=..., workers=...)`` (the package is
callable) and
``vibrosync.reproduce.reproduce`` are the same function; the old path
``vibrosync.report`` keeps working for one release with a DeprecationWarning.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

from vibrosync.reproduce import paper
from vibrosync.reproduce.comparison import Quantity, make_quantity
from vibrosync.reproduce.outcome import StageRecord
from vibrosync.reproduce.paper import CONVENTION_TEXT, INCONSISTENCIES
from vibrosync.reproduce.runner import (
    FIGURE_STEMS,
    ProgressCallback,
    ReproduceResult,
    remove_stale,
    reproduce,
    stage_titles,
)

__all__ = [
    "Quantity",
    "StageRecord",
    "ReproduceResult",
    "ProgressCallback",
    "INCONSISTENCIES",
    "CONVENTION_TEXT",
    "FIGURE_STEMS",
    "make_quantity",
    "remove_stale",
    "reproduce",
    "stage_titles",
    "paper",
]


class _CallablePackage(types.ModuleType):
    """``vibrosync.reproduce(...)`` runs :func:`reproduce`: the public name
    ``vibrosync.reproduce`` was the function before it became this package."""

    def __call__(self, out_dir: str | Path, *, quick: bool = False,
                 progress: ProgressCallback | None = None,
                 workers: int | None = None) -> ReproduceResult:
        return reproduce(out_dir, quick=quick, progress=progress, workers=workers)


sys.modules[__name__].__class__ = _CallablePackage
