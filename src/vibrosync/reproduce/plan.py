"""The stages of ``vibrosync reproduce`` as a plan: each stage, the stages it needs, and how
it is called with their outputs.

Contract
--------
:func:`steps` lists one :class:`Step` per stage of
:func:`stage_titles` but "write", in that order.  A step's
``needs`` are the names of the stages whose outputs (or records) it takes; ``call(done)``
runs the stage with ``done`` mapping at least those names to their :class:`Done`.  The
serial runner runs the steps in order; the parallel runner
(:mod:`vibrosync.reproduce.parallel`) runs a step as soon as the steps it needs are done,
in another process, which rebuilds the same plan and looks the step up by its name (so a
step itself is never pickled, only the :class:`Done` of what it needs).

Every stage receives exactly what it received when the stages ran one by one: None for a
stage that produced nothing, the reason of the "beyond" stage for the centre stages, and
for the "tables" stage the reasons of every stage before it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any

from vibrosync.reproduce.outcome import StageRecord
from vibrosync.reproduce.settings import FIGURES_SIMULATED, MOTOR_MODELS, Settings
from vibrosync.reproduce.stages import (
    averaging,
    beyond,
    centre,
    modal,
    motor_map,
    response,
    simulation,
    sync,
    tables,
)
from vibrosync.reproduce.stages.base import StageOutput

__all__ = ["Done", "Step", "steps", "stage_titles", "COST"]


@dataclass(frozen=True)
class Done:
    """A finished stage as the stages that need it see it: its output (None when it
    produced nothing) and its record."""

    output: StageOutput | None
    record: StageRecord


@dataclass(frozen=True)
class Step:
    """One stage: its name, the stages it needs and how it is called with them."""

    name: str
    needs: tuple[str, ...]
    call: Callable[[Mapping[str, Done]], StageOutput]


#: Rough wall time of each stage of the full run on a quiet machine, s (measured with
#: benchmarks/bench_reproduce.py); the parallel runner starts the longest chain of
#: stages first.  Only the order they give matters, not the values.
COST: dict[str, float] = {
    "fig2": 6.0, "fig3": 0.8, "fig4_5": 1.1, "fig6": 4.0, "fig7": 0.9,
    "avg_fig8": 3.1, "avg_fig8_dq": 6.5, "avg_fig9": 1.2, "avg_fig9_dq": 3.2,
    "sim_fig8": 2.1, "sim_fig8_dq": 2.0, "sim_fig9": 1.7, "sim_fig9_dq": 1.7,
    "beyond": 33.0, "centre_fig8": 0.7, "centre_fig9": 1.1, "motor_map": 3.1,
}


def _out(done: Mapping[str, Done], name: str) -> Any:
    return done[name].output


def _sim(fig: str, sfx: str, m: str, cfg: Settings, done: Mapping[str, Done]) -> StageOutput:
    mo, sy, a = _out(done, "modal"), _out(done, "fig7"), _out(done, f"avg_{fig}{sfx}")
    return simulation.run(
        fig, sfx, m, cfg, omega_n1_y=mo.omega_n1_y if mo is not None else None,
        theory_theta=sy.theory_theta(fig) if sy is not None else {},
        theta_avg=a.theta_locked if a is not None else None)


def _beyond(quick: bool, done: Mapping[str, Done]) -> StageOutput:
    return beyond.run(quick, {fig: _out(done, f"avg_{fig}") for fig in FIGURES_SIMULATED})


def _centre(fig: str, done: Mapping[str, Done]) -> StageOutput:
    by, sy = _out(done, "beyond"), _out(done, "fig7")
    lr = by.lock_ranges.get(fig) if by is not None else None
    why = (done["beyond"].record.reason
           or f"no simulated locking range of {fig} (see Beyond the paper)")
    return centre.run(fig, lr, why, sy.theory_theta(fig) if sy is not None else {})


def _tables(before: tuple[str, ...], done: Mapping[str, Done]) -> StageOutput:
    tags = [f"{fig}{sfx}" for fig in FIGURES_SIMULATED for sfx, _m in MOTOR_MODELS]
    reasons = {n: done[n].record.reason for n in before if done[n].record.reason}
    return tables.run(_out(done, "fig7"), {t: _out(done, f"sim_{t}") for t in tags},
                      {t: _out(done, f"avg_{t}") for t in tags}, reasons)


def stage_titles() -> list[tuple[str, str]]:
    """(name, title) of every stage, in the order they run, the final "write" included."""
    return [
        ("modal", modal.TITLE),
        *response.TITLES.items(),
        *sync.TITLES.items(),
        *[(f"avg_{fig}{suffix}", averaging.title(fig, m))
          for fig in FIGURES_SIMULATED for suffix, m in MOTOR_MODELS],
        *[(f"sim_{fig}{suffix}", simulation.title(fig, m))
          for fig in FIGURES_SIMULATED for suffix, m in MOTOR_MODELS],
        ("beyond", beyond.TITLE),
        *[(f"centre_{fig}", centre.title(fig)) for fig in FIGURES_SIMULATED],
        ("motor_map", motor_map.TITLE),
        ("tables", tables.TITLE),
        ("write", "Write report"),
    ]


def steps(quick: bool, cfg: Settings) -> list[Step]:
    """Every stage but "write", in the order of ``stage_titles()``."""
    runs = [(fig, sfx, m, f"{fig}{sfx}") for fig in FIGURES_SIMULATED
            for sfx, m in MOTOR_MODELS]
    out = [
        Step("modal", (), lambda done: modal.run()),
        Step("fig2", (), lambda done: response.fig2(cfg)),
        Step("fig3", (), lambda done: response.fig3(cfg)),
        Step("fig4_5", (), lambda done: response.fig4_5(cfg)),
        Step("fig6", (), lambda done: sync.fig6(cfg)),
        Step("fig7", (), lambda done: sync.fig7(cfg)),
    ]
    out += [Step(f"avg_{tag}", (), partial(_avg, fig, sfx, m, cfg))
            for fig, sfx, m, tag in runs]
    out += [Step(f"sim_{tag}", ("modal", "fig7", f"avg_{tag}"), partial(_sim, fig, sfx, m, cfg))
            for fig, sfx, m, tag in runs]
    out.append(Step("beyond", tuple(f"avg_{fig}" for fig in FIGURES_SIMULATED),
                    partial(_beyond, quick)))
    out += [Step(f"centre_{fig}", ("beyond", "fig7"), partial(_centre, fig))
            for fig in FIGURES_SIMULATED]
    out.append(Step("motor_map", (), lambda done: motor_map.run(cfg)))
    before = tuple(s.name for s in out)
    out.append(Step("tables", before, partial(_tables, before)))
    return out


def _avg(fig: str, sfx: str, m: str, cfg: Settings, done: Mapping[str, Done]) -> StageOutput:
    return averaging.run(fig, sfx, m, cfg)
