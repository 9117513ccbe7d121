"""The ``sweep`` and ``sweep-plot`` commands: grids of closed-form quantities or full
simulations into a Zarr store, and a quick picture of one variable of a store.

``sweep`` checks everything before the first point (the axes, given once each; one kind of
quantity; the executor options; the base set against the simulator's limits; the store
writable, not a file), runs :func:`vibrosync.sweep.sweep` with a progress bar on stderr,
and prints the store's dimensions, variables and status counts with the distinct failure
messages (commonest first).  A closed-form grid keeps the points that describe no possible
body, as the paper's maps do, and says how many there are.  After Ctrl-C the completed
chunks stay in the store and the same command resumes.  ``sweep-plot`` draws a heat map
(two axes) or a line (one axis) and warns when the variable is NaN everywhere.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from vibrosync._io import check_output_dir, check_output_file
from vibrosync.cli.app import command, on_interrupt, print_warnings
from vibrosync.cli.inputs import (
    build_inputs,
    build_motors,
    check_physical,
    check_t_end,
    given_option,
    require_scalar,
)
from vibrosync.cli.machine_cmd import MachineOpt
from vibrosync.cli.options import (
    ConfigOpt,
    ConventionChoice,
    ConventionOpt,
    JsonOpt,
    MotorChoice,
    MotorOpt,
    PresetOpt,
    SetOpt,
)
from vibrosync.cli.output import print_json, print_table, progress_bar
from vibrosync.cli.simulate import MethodChoice, MethodOpt, resolved_method
from vibrosync.errors import CliError
from vibrosync.theory.params import Params

__all__ = ["sweep_cmd", "sweep_plot_cmd"]


@command("sweep")
def sweep_cmd(
    axis: Annotated[
        list[str],
        typer.Option(
            "--axis",
            "-a",
            help="Grid axis NAME=START:STOP:NUM (linspace, ends included) or NAME=V1,V2 "
            "(repeatable; NAME is a parameter or motor1.FIELD / motor2.FIELD; with --machine "
            "a field path of the file: body.NAME.mass, support.NAME.kx, exciter.NAME.mass, "
            "exciter.NAME.motor.f_supply, ...).",
        ),
    ],
    store: Annotated[Path, typer.Option("--store", help="Zarr store (created or resumed).")],
    preset_name: PresetOpt = "fig8",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    convention: ConventionOpt = ConventionChoice.consistent,
    quantity: Annotated[
        str | None,
        typer.Option("--quantity", "-q", help="Closed-form quantities, e.g. theta_stable,H1,zeta "
                     "(with --machine: modes, response, sync or omega, stroke, axis_ratio, "
                     "angle, peak_acceleration, support_forces, phase, stable, coupling, "
                     "capture_torque)."),
    ] = None,
    simulate: Annotated[
        bool, typer.Option("--simulate", help="One full simulation per point (Section 7).")
    ] = False,
    t_end: Annotated[float, typer.Option("--t-end", help="Simulated time per point, s.")] = 30.0,
    motor: MotorOpt = MotorChoice.kloss,
    method: MethodOpt = MethodChoice.auto,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", help="Dask scheduler address tcp://HOST:PORT."),
    ] = None,
    workers: Annotated[
        int | None, typer.Option("--workers", "-w", help="Local worker processes.")
    ] = None,
    chunk_size: Annotated[
        int | None, typer.Option("--chunk-size", help="Points per task and per Zarr chunk.")
    ] = None,
    machine: MachineOpt = None,
    point: Annotated[
        list[str] | None,
        typer.Option("--point", help="With --machine and a response quantity: also the path "
                     "of this point, LABEL=BODY:X,Y (body frame, m; repeatable)."),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Sweep closed-form quantities or full simulations over a grid into a Zarr store."""
    base: Any
    if machine is not None:
        # a described machine: its field paths as axes, its own quantities and motors
        from vibrosync.cli.machine_cmd import sweep_base

        base, notes = sweep_base(machine, config, sets, simulate)
        overrides: dict[str, Any] = {}
    else:
        params, overrides = build_inputs(preset_name, config, sets)
        require_scalar(params)
        if overrides and not simulate:
            raise CliError("motor data (motorN.FIELD) apply only to a sweep with --simulate")
        notes = check_physical(params)  # the base set; a simulation refuses its bad points
        base = params
    from vibrosync import sweep as sweep_mod
    from vibrosync.sweep import closed_form
    from vibrosync.sweep.summary import summarize

    axes: dict[str, Any] = {}
    given: dict[str, str] = {}
    for text in axis:
        name, values = sweep_mod.parse_axis(text, path=machine is not None)
        if name in given:
            raise CliError(
                f"--axis {name} is given twice ({given[name]!r} and {text!r}); give each axis "
                "once (list values as NAME=V1,V2,...)"
            )
        given[name] = text
        axes[name] = values
    if simulate == (quantity is not None):
        raise CliError("give exactly one of --quantity NAMES or --simulate")
    if not simulate and given_option("method"):
        raise CliError("--method chooses the integrator of --simulate sweeps; closed-form "
                       "quantities integrate nothing")
    if scheduler is not None and workers is not None:
        raise CliError("--scheduler and --workers exclude each other")
    if workers is not None and workers < 1:
        raise CliError(f"--workers = {workers}: must be >= 1")
    if chunk_size is not None and chunk_size < 1:
        raise CliError(f"--chunk-size = {chunk_size}: must be >= 1")
    if simulate:
        check_t_end(t_end)
    executor: Any = scheduler if scheduler is not None else workers
    if point and (machine is None or simulate):
        raise CliError("--point names a point of a --machine file for its closed-form "
                       "response (--quantity stroke, response, ...)")
    if machine is not None:
        from vibrosync.sweep.machine_quantities import machine_closed_form
        from vibrosync.syntax import parse_point

        points = dict(parse_point(p) for p in point or [])
        kwargs: dict[str, Any] = (
            {"quantity": None, "simulate_options": {"t_end": t_end}} if simulate
            else {"quantity": machine_closed_form(base, quantity or "", points)})
    elif simulate:
        sim_options: dict[str, Any] = {"t_end": t_end, "motors": motor.value}
        if method is not MethodChoice.auto:  # the default keeps the stores' key
            sim_options["method"] = method.value
        if overrides:
            build_motors(params, motor.value, overrides)  # refuse bad motor data up front
            sim_options["motor_overrides"] = overrides
        kwargs = {"quantity": None, "simulate_options": sim_options}
    else:
        kwargs = {"quantity": closed_form(quantity or "", convention=convention.value)}
    grid = sweep_mod.Grid(axes)
    if machine is not None:  # every axis a field of the file, before anything runs
        from vibrosync.machines.paths import check_paths

        check_paths(base, grid.names)
    _check_store(store)
    on_interrupt(
        f"sweep stopped; completed chunks are kept in {str(store)!r}: run the same command "
        "again to resume"
    )
    with progress_bar(f"sweep of {grid.size} points", grid.size, unit="points") as update:
        ds = sweep_mod.sweep(
            base,
            grid,
            store=store,
            executor=executor,
            chunk_size=chunk_size,
            progress=lambda done, total: update(done),
            **kwargs,
        )
    if not simulate and machine is None:
        notes += _impossible_points(params, grid)
    summary = summarize(ds, store, notes)
    if as_json:
        print_json({**summary.to_dict(),
                    **({"method": resolved_method(method)}
                       if simulate and machine is None else {})})
        return
    rows: list[tuple[str, Any, str]] = [
        ("points", summary.points, ""),
        ("dims", ", ".join(f"{k}={v}" for k, v in summary.dims.items()), ""),
        ("variables", ", ".join(summary.variables), ""),
        ("status", ", ".join(f"{k or 'pending'}: {v}" for k, v in summary.status.items()), ""),
    ]
    rows += [(f"{f.status} x{f.count}", f.message, "") for f in summary.failures]
    print_table(f"sweep stored in {store}", rows)
    print_warnings(notes)


def _impossible_points(params: Params, grid: Any) -> list[str]:
    """A warning when closed-form grid points describe no possible body (the simulator's
    limits, :func:`~vibrosync.machine.dynamics.mechanics_violations`); their values are
    kept, as the paper's maps keep them."""
    from vibrosync.machine.dynamics import mechanics_violations

    bad, reason = mechanics_violations(params.replace(**grid.broadcast_values()))
    n_bad = int(np.count_nonzero(bad))
    if not n_bad:
        return []
    first = str(reason[bad].flat[0])
    return [f"{n_bad} of {grid.size} points describe no possible body (first: {first}); "
            "the simulator refuses them, their closed-form values are kept as in the paper"]


def _check_store(store: Path) -> None:
    """Fail before any computation when the sweep store cannot be written."""
    if store.exists() and not store.is_dir():
        raise CliError(
            f"--store {str(store)!r} is a file, not a Zarr store folder; choose another path"
        )
    if store.exists():
        check_output_dir(store, what="sweep store", create=False)
    else:
        check_output_dir(store.parent, what="folder of the sweep store", create=False)


@command("sweep-plot")
def sweep_plot_cmd(
    store: Annotated[Path, typer.Argument(help="Zarr store written by `vibrosync sweep`.")],
    var: Annotated[str, typer.Argument(help="Variable to draw.")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Image file (default STORE-VAR.png).")
    ] = None,
) -> None:
    """Quick heat map (2 axes) or line plot (1 axis) of one variable of a sweep store."""
    from matplotlib.figure import Figure

    from vibrosync._io import atomic_write_with
    from vibrosync.plotting import plot_sweep
    from vibrosync.sweep import open_sweep

    target = out if out is not None else store.with_name(f"{store.stem}-{var}.png")
    fmt = target.suffix.lstrip(".").lower()
    supported = Figure().canvas.get_supported_filetypes()
    if fmt not in supported:
        raise CliError(
            f"--out {str(target)!r}: unknown image format {fmt or '(none)'!r}; use one of "
            f"{', '.join(sorted(supported))}"
        )
    check_output_file(target, what="image")  # before reading and drawing
    if not store.exists():
        raise CliError(f"no sweep store at {str(store)!r}")
    ds = open_sweep(store)
    if var not in ds.data_vars:
        names = ", ".join(map(str, ds.data_vars))
        raise CliError(f"{var!r} is not in the store (variables: {names})")
    values = np.asarray(ds[var].values, dtype=float) if ds[var].dtype.kind in "fiub" else None
    if values is not None and not np.any(np.isfinite(values)):
        statuses = np.asarray(ds["status"].values).ravel() if "status" in ds else []
        counts = ", ".join(f"{k or 'pending'}: {n}" for k, n in
                           zip(*np.unique(statuses, return_counts=True), strict=True))
        typer.echo(f"warning: {var} is NaN at all {values.size} points"
                   + (f" (status {counts})" if counts else "")
                   + "; the picture is empty", err=True)
    drawn = plot_sweep(ds, var)
    atomic_write_with(
        target, lambda fh: drawn["figure"].savefig(fh, format=fmt, dpi=150), what="image"
    )
    typer.echo(f"wrote {target}")

