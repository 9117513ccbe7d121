"""``vibrosync reproduce``: run the stages, each with what it needs, and write.

Contract
--------
:func:`reproduce` runs a fixed list of stages (:data:`stage_titles`, the plan of
:mod:`vibrosync.reproduce.plan`), passing each the typed outputs of the stages it needs
(None where one produced nothing), saves each stage's figures and simulation runs as soon
as it returns (:mod:`vibrosync.reproduce.execution`), then builds one
:class:`~vibrosync.reproduce.document.Document` and renders it three times:
``report.md``, ``report.html`` (self-contained) and ``summary.json``.  Every file is
written atomically (a temporary name, then a rename), so an interrupted run leaves the
previous file or none, never a truncated one; outputs of an earlier run that this run
would write are deleted first (:func:`remove_stale`), so a stage that does not run leaves
no old file behind.

A stage that cannot run here raises :class:`~vibrosync.reproduce.stages.base.NotAvailable`
and is recorded "not available" with its reason; a stage that raises anything else is
recorded "failed" with the message and the traceback, and the report is still written; an
:class:`~vibrosync.errors.OutputError` (nothing more can be written) and
``KeyboardInterrupt`` stop the run.  No number is ever invented: a stage that produced
nothing leaves its numbers "not available" with the reason.

The stages run one by one in this process (``workers=1``), or side by side in worker
processes (:mod:`vibrosync.reproduce.parallel`; the default of the full run): each starts
when the stages it needs are done, and their records, quantities and files are merged in
the order of the stage list, so both write the same report (the wall times apart).

Progress protocol
-----------------
``progress`` is an optional callable.  For every stage it is called twice::

    progress(stage, "start", index=i, total=n, title=title)
    progress(stage, status, wall_s=seconds, message=text)   # status: "ok",
                                                             # "not available", "failed"

``stage`` is a short identifier (``"modal"``, ``"fig2"``, ..., ``"write"``); ``index`` is
its 0-based position in :func:`stage_titles`; ``message`` is empty when the stage went
well.  One by one, the calls come in the order of the stage list; side by side, a stage's
"start" comes when it is handed to a worker and its status when it is back, so several
stages may be between the two ("write" is always last).  Exceptions raised by the callable
propagate (a progress display that breaks should be seen).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import os
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any, TypeVar

from vibrosync import plotting
from vibrosync._io import atomic_write_text, check_output_dir
from vibrosync.errors import ParameterError
from vibrosync.reproduce.build import build_document
from vibrosync.reproduce.comparison import Quantity
from vibrosync.reproduce.document import Figure
from vibrosync.reproduce.execution import Finished, execute
from vibrosync.reproduce.outcome import FAILED, OK, Outcome, StageRecord
from vibrosync.reproduce.parallel import process_pool, run_parallel
from vibrosync.reproduce.plan import Done, stage_titles, steps
from vibrosync.reproduce.render_html import render_html
from vibrosync.reproduce.render_json import render_json
from vibrosync.reproduce.render_markdown import render_markdown
from vibrosync.reproduce.settings import FIGURES_SIMULATED, MOTOR_MODELS, Settings, settings_for
from vibrosync.reproduce.stages.base import StageOutput
from vibrosync.sweep.executors import terminate_pool

__all__ = ["reproduce", "ReproduceResult", "ProgressCallback", "stage_titles",
           "remove_stale", "FIGURE_STEMS"]

#: ``progress(stage, status, **info)``; see the module docstring.
ProgressCallback = Callable[..., None]

#: Stems of the figures reproduce() writes (PNG and SVG each).
FIGURE_STEMS = ("fig2_absorption_map", "fig3_amplitude_frequency", "fig4_time_response",
                "fig5_trajectory", "fig6_h1_sign", "fig7_stable_phase",
                *(f"{fig}{suffix}_simulation" for fig in FIGURES_SIMULATED
                  for suffix, _m in MOTOR_MODELS),
                "beyond_fig7_theory_vs_averaging",
                *(f"{fig}_centre_kick_return" for fig in FIGURES_SIMULATED),
                "motor_map_verdicts")

_T = TypeVar("_T", bound=StageOutput)


@dataclass(frozen=True)
class ReproduceResult:
    """Outcome of :func:`reproduce`: the files written and every number compared.

    Attributes
    ----------
    out_dir, report_html, report_md, summary_json : Path
    figures : tuple of Path
        PNG and SVG files under ``out_dir/figures``.
    runs : tuple of Path
        NetCDF files of the simulations (empty when no simulation ran).
    stages : tuple of StageRecord
    quantities : mapping key -> Quantity
    wall_s : float
        Wall time of the whole run [s].
    quick : bool
    """

    out_dir: Path
    report_html: Path
    report_md: Path
    summary_json: Path
    figures: tuple[Path, ...]
    runs: tuple[Path, ...]
    stages: tuple[StageRecord, ...]
    quantities: Mapping[str, Quantity]
    wall_s: float
    quick: bool

    @property
    def ok(self) -> bool:
        """True when no stage failed (stages that are not available do not count)."""
        return all(s.status != FAILED for s in self.stages)

    def stage(self, name: str) -> StageRecord:
        """The record of stage ``name``."""
        for s in self.stages:
            if s.name == name:
                return s
        raise KeyError(name)


def remove_stale(out: str | Path) -> None:
    """Delete outputs of an earlier run that this run would write, and only those, so that
    a stage that is not available now leaves no old file behind."""
    out = Path(out)
    names = [out / n for n in ("report.html", "report.md", "summary.json")]
    names += [out / "figures" / f"{stem}.{ext}" for stem in FIGURE_STEMS
              for ext in ("png", "svg")]
    names += [out / "runs" / f"{fig}{suffix}.nc" for fig in FIGURES_SIMULATED
              for suffix in (*(s for s, _m in MOTOR_MODELS), "_centre")]
    for path in names:
        path.unlink(missing_ok=True)


class _Stages:
    """Collects the stages' records, quantities and files, and reports progress."""

    def __init__(self, out: Path, progress: ProgressCallback | None) -> None:
        self.out = out
        self.progress = progress
        self.titles = dict(stage_titles())
        self.order = list(self.titles)
        self.index = {name: i for i, name in enumerate(self.order)}
        self.total = len(self.order)
        self.records: list[StageRecord] = []
        self.quantities: dict[str, Quantity] = {}
        self.figures: list[Figure] = []
        self.figure_files: list[Path] = []
        self.runs: list[Path] = []
        self.simulations: dict[str, Any] = {}

    def start(self, name: str) -> float:
        index = len(self.records)
        if self.order[index] != name:  # the list of stage_titles() is the contract
            raise AssertionError(f"stage {name!r} runs where {self.order[index]!r} belongs")
        self.announce(name)
        return time.perf_counter()

    def announce(self, name: str) -> None:
        """Progress: stage ``name`` starts (its index in the stage list, the total)."""
        if self.progress is not None:
            self.progress(name, "start", index=self.index[name], total=self.total,
                          title=self.titles[name])

    def record(self, name: str, t0: float, status: str, message: str, detail: str = "",
               run_status: str = "") -> StageRecord:
        rec = StageRecord(name, self.titles[name], status, message, time.perf_counter() - t0,
                          detail, run_status)
        self.records.append(rec)
        return rec

    def notify(self, rec: StageRecord) -> None:
        if self.progress is not None:
            self.progress(rec.name, rec.status, wall_s=round(rec.wall_s, 3),
                          message=rec.message)

    def run(self, name: str, fn: Callable[[], _T]) -> Finished:
        """Run stage ``name`` here and now (serial run)."""
        self.start(name)
        fin = execute(name, self.titles[name], fn, self.out)
        self.merge(fin)
        self.notify(fin.record)
        return fin

    def merge(self, fin: Finished) -> None:
        """Add a finished stage's record, figures, runs, quantities and summary entries."""
        self.records.append(fin.record)
        kept = fin.kept
        self.figure_files.extend(kept.figure_files)
        self.figures.extend(kept.figures)
        self.runs.extend(kept.runs)
        for q in kept.quantities:
            self.quantities[q.key] = q
        for keys, value in kept.summary:
            node = self.simulations
            for k in keys[:-1]:
                node = node.setdefault(k, {})
            node[keys[-1]] = value


def reproduce(
    out_dir: str | Path,
    *,
    quick: bool = False,
    progress: ProgressCallback | None = None,
    workers: int | None = None,
    executor: Executor | None = None,
) -> ReproduceResult:
    """Regenerate every figure and table of Hou et al. (2025) with our numbers beside theirs.

    Parameters
    ----------
    out_dir : path
        Folder to write (created if missing; existing files of the same names replaced).
    quick : bool
        Coarse grids and short simulations (20 s, kick at 10 s) for tests and smoke runs;
        the full run uses 1000 x 1000 maps and the paper's 40 s runs with the pi/2 kick
        at 20 s (Section 7).
    progress : callable, optional
        ``progress(stage, "start", index=, total=, title=)`` before and
        ``progress(stage, status, wall_s=, message=)`` after every stage (module docstring).
    workers : int, optional
        Stages run side by side in this many worker processes
        (:mod:`vibrosync.reproduce.parallel`); 1 runs them one by one in this process, in
        the order of :func:`stage_titles`.  Default: 2 for the full run on a machine with
        two cores or more, else 1 (the quick run's stages take too little to pay for
        starting the workers).  The files written are the same either way (the wall
        times apart).
    executor : concurrent.futures.Executor, optional
        Run the stages on this executor instead of a process pool of ``workers``
        (``workers`` then says how many it runs at a time; default 2).

    Returns
    -------
    ReproduceResult
        Paths of everything written, the stage log and every compared quantity.
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    # fail in a second, not after the stages, when nothing can be written there
    check_output_dir(out, what="report folder")
    check_output_dir(out / "figures", what="figure folder")
    check_output_dir(out / "runs", what="simulation-run folder")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ParameterError(f"workers = {workers!r}: a whole number of processes >= 1",
                             field_name="workers")
    if workers is None:
        workers = 2 if executor is not None or (not quick and (os.cpu_count() or 1) >= 2) \
            else 1
    remove_stale(out)
    cfg = settings_for(quick)
    st = _Stages(out, progress)
    if executor is None and workers == 1:
        with plotting.style():
            outcome = _run_serial(st, out, quick, cfg)
    elif executor is not None:
        outcome = _run_side_by_side(st, out, quick, cfg, executor, workers)
    else:
        pool = process_pool(workers)
        try:
            outcome = _run_side_by_side(st, out, quick, cfg, pool, workers)
        except BaseException:  # Ctrl-C, an OutputError: do not wait for the other stages
            terminate_pool(pool)
            raise
        pool.shutdown()
    # writing is the last stage; its record is included in what it writes
    t0 = st.start("write")
    paths = _write(outcome, time.perf_counter() - t_start)
    rec = st.record("write", t0, OK, "")
    wall = time.perf_counter() - t_start
    # rewrite summary.json with the final wall time and the write stage included
    _write_summary(dataclasses.replace(outcome, records=tuple(st.records)), wall)
    st.notify(rec)
    return ReproduceResult(
        out_dir=out, report_html=paths["html"], report_md=paths["md"],
        summary_json=paths["json"], figures=outcome.figure_files, runs=outcome.runs,
        stages=tuple(st.records), quantities=outcome.quantities, wall_s=wall, quick=quick)


def _run_serial(st: _Stages, out: Path, quick: bool, cfg: Settings) -> Outcome:
    """Every stage but "write", one by one in the order of :func:`stage_titles`, each
    given the outputs it needs."""
    done: dict[str, Done] = {}
    for step in steps(quick, cfg):
        fin = st.run(step.name, partial(step.call, done))
        done[step.name] = Done(fin.output, fin.record)
    return _outcome(st, out, quick, cfg, {n: d.output for n, d in done.items()})


def _run_side_by_side(st: _Stages, out: Path, quick: bool, cfg: Settings, executor: Executor,
                      workers: int) -> Outcome:
    """Every stage but "write" on ``executor``, merged in the order of the stage list."""
    plan = steps(quick, cfg)
    finished = run_parallel(plan, st.titles, out, quick, executor, workers,
                            on_start=st.announce, on_end=st.notify)
    for step in plan:
        st.merge(finished[step.name])
    return _outcome(st, out, quick, cfg, {n: f.output for n, f in finished.items()})


def _outcome(st: _Stages, out: Path, quick: bool, cfg: Settings,
             outputs: Mapping[str, Any]) -> Outcome:
    runs = [f"{fig}{sfx}" for fig in FIGURES_SIMULATED for sfx, _m in MOTOR_MODELS]
    return Outcome(
        out_dir=out, quick=quick, settings=cfg, records=tuple(st.records),
        quantities=dict(st.quantities), figures=tuple(st.figures),
        figure_files=tuple(st.figure_files), runs=tuple(st.runs),
        simulations=st.simulations, modal=outputs["modal"], sync=outputs["fig7"],
        averaging={t: outputs[f"avg_{t}"] for t in runs},
        sims={t: outputs[f"sim_{t}"] for t in runs}, beyond=outputs["beyond"],
        centre={fig: outputs[f"centre_{fig}"] for fig in FIGURES_SIMULATED},
        motor_map=outputs["motor_map"])


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _version() -> str:
    from vibrosync import __version__

    return __version__


def _write_summary(o: Outcome, wall: float) -> Path:
    doc = build_document(o, wall=wall, created_utc=_now(), version=_version())
    path = o.out_dir / "summary.json"
    atomic_write_text(path, render_json(doc), what="summary file")
    return path


def _write(o: Outcome, wall: float) -> dict[str, Path]:
    doc = build_document(o, wall=wall, created_utc=_now(), version=_version())
    paths = {"json": o.out_dir / "summary.json", "md": o.out_dir / "report.md",
             "html": o.out_dir / "report.html"}
    atomic_write_text(paths["json"], render_json(doc), what="summary file")
    atomic_write_text(paths["md"], render_markdown(doc), what="Markdown report")
    atomic_write_text(paths["html"], render_html(doc), what="HTML report")
    return paths
