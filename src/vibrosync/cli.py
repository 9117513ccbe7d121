"""The ``vibrosync`` command line.

Every analysis command takes the same parameter options (``--preset``, ``--config``,
``--set NAME=VALUE``, ``--convention``, ``--json``).  User errors print one line on stderr
and exit with code 2; set ``VIBROSYNC_DEBUG=1`` to see the traceback instead.

The CLI holds no physics: it parses options, calls the library, prints results.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any, TypeVar

import numpy as np
import typer

from vibrosync.params import (
    ParameterError,
    Params,
    field_unit,
    load_config,
    parse_assignment,
    parse_motor_assignment,
    parse_value,
    preset,
    preset_names,
)

app = typer.Typer(
    name="vibrosync",
    help=(
        "Design and analysis of vibrating machines driven by self-synchronizing "
        "eccentric-rotor exciters (Hou et al., Machines 2025, 13, 534)."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


class CliError(Exception):
    """A user error detected by the CLI itself (message printed, exit code 2)."""


class ConventionChoice(StrEnum):
    consistent = "consistent"
    paper = "paper"


class MotorChoice(StrEnum):
    kloss = "kloss"
    dq = "dq"
    ideal = "ideal"


class BackendChoice(StrEnum):
    compiled = "compiled"
    scipy = "scipy"


F = TypeVar("F", bound=Callable[..., Any])


def _fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=2)


def _cli_errors(func: F) -> F:
    """Turn user errors into a one-line message and exit code 2 (no traceback)."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except (ParameterError, CliError, ValueError, FileNotFoundError) as exc:
            if os.environ.get("VIBROSYNC_DEBUG"):
                raise
            _fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)

    return wrapper  # type: ignore[return-value]


# ---------------------------------------------------------------------- common options

PresetOpt = Annotated[
    str,
    typer.Option("--preset", "-p", help=f"Embedded parameter set: {', '.join(preset_names())}."),
]
ConfigOpt = Annotated[
    Path | None,
    typer.Option("--config", "-c", help="TOML file of parameters (applied over the preset)."),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        "-s",
        help="Override one parameter, NAME=VALUE (repeatable; values like 5e4, pi/3); "
        "motor data as motor1.FIELD=VALUE / motor2.FIELD=VALUE (simulate, lock-range, sweep).",
    ),
]
ConventionOpt = Annotated[
    ConventionChoice,
    typer.Option(
        "--convention",
        help=(
            "consistent: J1/J2 in the psi factors and atan2; paper: eta_M = M1/M2 and "
            "arctan(B/A), as printed."
        ),
    ),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Machine-readable JSON on stdout (SI units, rad).")
]


def build_inputs(
    preset_name: str, config: Path | None, sets: Sequence[str] | None
) -> tuple[Params, dict[str, float]]:
    """Parameters and motor data from ``--preset`` (or the file's ``preset`` key),
    ``--config`` (with its ``[motor1]`` / ``[motor2]`` tables) and ``--set`` (``NAME=VALUE``
    or ``motorN.FIELD=VALUE``, which win over the file)."""
    motors: dict[str, float] = {}
    if config is not None:
        # the file's own `preset = ...` key, if any, wins over --preset
        loaded = load_config(config, base=preset_name)
        params = loaded.params
        motors.update(loaded.motors)
    else:
        params = preset(preset_name)
    changes: dict[str, float] = {}
    for item in sets or ():
        motor = parse_motor_assignment(item)
        if motor is not None:
            motors[motor[0]] = motor[1]
            continue
        name, value = parse_assignment(item)
        changes[name] = value
    return (params.replace(**changes) if changes else params), motors


def build_params(preset_name: str, config: Path | None, sets: Sequence[str] | None) -> Params:
    """Parameters from ``--preset`` (or the file's ``preset`` key), ``--config``, ``--set``.

    For the commands without motors: a ``--set motorN.FIELD`` is refused; a file's motor
    tables are read (and checked for form) but have nothing to act on.
    """
    for item in sets or ():
        motor = parse_motor_assignment(item)
        if motor is not None:
            raise CliError(
                f"--set {item}: motor data apply to simulate, lock-range and sweep --simulate"
            )
    return build_inputs(preset_name, config, sets)[0]


def build_motors(params: Params, kind: str, overrides: dict[str, float]) -> tuple[Any, Any]:
    """The Table 2 motors of ``kind`` sized to ``params`` with ``overrides`` applied."""
    from vibrosync.machine.motors import apply_motor_overrides
    from vibrosync.simulation import default_motors

    pair = default_motors(params, kind=kind)
    if overrides and kind == "ideal":
        raise CliError("--motor ideal: ideal drives take no motor data (give --motor kloss|dq)")
    return apply_motor_overrides(pair, overrides) if overrides else pair


def _motor_rows(pair: Sequence[Any]) -> list[dict[str, Any]]:
    """The motors' data (every field with its unit, and the rotor inertia used)."""
    import dataclasses

    rows = []
    for m in pair:
        row: dict[str, Any] = {"model": type(m).__name__}
        for f in dataclasses.fields(m):
            if f.init:
                row[f.name] = getattr(m, f.name)
        if hasattr(m, "inertia"):
            row["rotor_inertia"] = float(m.inertia)
        rows.append(row)
    return rows


def _motor_warnings(params: Params, pair: Sequence[Any]) -> list[str]:
    """One line per motor that would hunt at its operating point (motor_stability)."""
    from vibrosync.simulation import motor_stability

    out = []
    for st in motor_stability(params, pair):
        if not math.isfinite(st.omega):
            out.append(
                f"motor {st.rotor} has no stable operating point: its breakdown torque is "
                "below the closed-form load (the run starts it at the nominal speed)"
            )
        elif st.hunting:
            out.append(
                f"motor {st.rotor} would hunt at {st.omega:.4g} rad/s: an electromechanical "
                f"eigenvalue has real part {st.max_real:.3g} 1/s > 0 (rotor inertia "
                f"{st.inertia:.4g} kg*m^2); a heavier rotor or another sizing moves it"
            )
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else (None if math.isnan(v) else str(v))
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def _print_json(data: dict[str, Any]) -> None:
    typer.echo(json.dumps(_jsonable(data), indent=2))


def _fmt(value: Any) -> str:
    if isinstance(value, (list, tuple, np.ndarray)):
        return ", ".join(_fmt(v) for v in np.asarray(value).ravel().tolist())
    if isinstance(value, (bool, np.bool_)) or value is None:
        return str(value)
    if isinstance(value, (int, float, np.floating, np.integer)):
        return f"{float(value):.6g}"
    return str(value)


def _print_table(title: str, rows: Sequence[tuple[str, Any, str]]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for name, value, unit in rows:
        table.add_row(name, _fmt(value), unit)
    Console().print(table)


def _require_scalar(params: Params) -> None:
    if not params.is_scalar:
        raise CliError("this command needs scalar parameters (use `vibrosync sweep` for arrays)")


def _scalar_params(preset_name: str, config: Path | None, sets: Sequence[str] | None) -> Params:
    """:func:`build_params`, checked to be a single (scalar) parameter set."""
    params = build_params(preset_name, config, sets)
    _require_scalar(params)
    return params


def _emit(title: str, data: dict[str, Any], units: dict[str, str], as_json: bool) -> None:
    """Print ``data`` as JSON or as a table with the unit of each key."""
    if as_json:
        _print_json(data)
    else:
        _print_table(title, [(k, v, units.get(k, "")) for k, v in data.items()])


# ---------------------------------------------------------------------- commands


@app.command("params")
@_cli_errors
def params_cmd(
    preset_name: PresetOpt = "table1",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Show the parameter set (every field with its unit)."""
    params = build_params(preset_name, config, sets)
    data = params.to_dict()
    if as_json:
        _print_json(data)
        return
    _print_table(
        f"parameters ({preset_name})", [(k, v, field_unit(k)) for k, v in data.items()]
    )


@app.command("modes", short_help="Natural frequencies of the x, y and psi chains (Eq 11-14).")
@_cli_errors
def modes_cmd(
    preset_name: PresetOpt = "table1",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    convention: ConventionOpt = ConventionChoice.consistent,
    as_json: JsonOpt = False,
) -> None:
    """Natural frequencies of the x, y and psi chains (Eq. 11-14), rad/s."""
    params = _scalar_params(preset_name, config, sets)
    from vibrosync.modal import natural_frequencies

    data = {d: natural_frequencies(params, d).tolist() for d in ("x", "y", "psi")}
    _emit("natural frequencies, rad/s (Eq. 14)", data, dict.fromkeys(data, "rad/s"), as_json)


@app.command("response", short_help="Steady-state amplitudes, zeta, TSR and poles (Eq 10, 15).")
@_cli_errors
def response_cmd(
    preset_name: PresetOpt = "table1",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    convention: ConventionOpt = ConventionChoice.consistent,
    as_json: JsonOpt = False,
) -> None:
    """Steady-state amplitudes Y1, Y2, X1, X2, zeta (Eq. 10, 15), TSR and poles."""
    params = _scalar_params(preset_name, config, sets)
    from vibrosync.response import amplitudes, poles, trajectory_size_ratio

    conv = convention.value
    amp = amplitudes(params, convention=conv)
    data = {
        "Y1": float(amp.Y1),
        "Y2": float(amp.Y2),
        "X1": float(amp.X1),
        "X2": float(amp.X2),
        "zeta": float(amp.zeta),
        "tsr": float(trajectory_size_ratio(params, body=1, convention=conv)),
        "poles": np.asarray(poles(params, "y")).tolist(),
    }
    units = {"Y1": "m", "Y2": "m", "X1": "m", "X2": "m", "zeta": "1", "tsr": "1"}
    units["poles"] = "rad/s"
    _emit(f"steady-state response ({conv} convention)", data, units, as_json)


@app.command("sync", short_help="Synchronization: A, B, H1, stable phase difference (Eq 20-27).")
@_cli_errors
def sync_cmd(
    preset_name: PresetOpt = "table1",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    convention: ConventionOpt = ConventionChoice.consistent,
    as_json: JsonOpt = False,
) -> None:
    """Synchronization theory: A, B (Eq. 22), H1 (Eq. 26), stable phase difference (Eq. 27)."""
    params = _scalar_params(preset_name, config, sets)
    from vibrosync.synchronization import sync_coefficients

    conv = convention.value
    res = sync_coefficients(params, convention=conv)
    data = {
        "A": float(res.A),
        "B": float(res.B),
        "H1": float(res.H1),
        "chi": float(res.chi),
        "theta_stable": float(res.theta_stable),
        "theta_unstable": float(res.theta_unstable),
        "capture_torque": float(res.capture_torque),
    }
    units = dict.fromkeys(("A", "B", "H1"), "1")
    units.update(dict.fromkeys(("chi", "theta_stable", "theta_unstable"), "rad"))
    units["capture_torque"] = "N*m"
    _emit(f"synchronization ({conv} convention)", data, units, as_json)


def parse_kick(text: str) -> tuple[float, float]:
    """``--kick T:DPHI`` (e.g. ``20:pi/2``): add DPHI rad to EB2's phase at T s."""
    if ":" not in text:
        raise CliError(f"--kick expects TIME:DPHI (e.g. 20:pi/2), got {text!r}")
    t_text, _, d_text = text.partition(":")
    try:
        return parse_value(t_text), parse_value(d_text)
    except ValueError as exc:
        raise CliError(f"--kick {text!r}: {exc}") from None


@contextmanager
def _progress(description: str, total: float) -> Iterator[Callable[[float], None]]:
    """A Rich progress bar on stderr; yields ``update(done)``."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    console = Console(stderr=True)
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f}%"),
        TimeRemainingColumn(),
        console=console,
        transient=True,
        disable=not console.is_terminal and not os.environ.get("VIBROSYNC_PROGRESS"),
    ) as progress:
        task = progress.add_task(description, total=total)
        yield lambda done: progress.update(task, completed=done)


@app.command("simulate")
@_cli_errors
def simulate_cmd(
    preset_name: PresetOpt = "fig8",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    t_end: Annotated[float, typer.Option("--t-end", help="End time, s.")] = 40.0,
    kick: Annotated[
        list[str] | None,
        typer.Option(
            "--kick", help="Perturbation TIME:DPHI added to EB2's phase (repeatable), e.g. 20:pi/2."
        ),
    ] = None,
    motor: Annotated[MotorChoice, typer.Option("--motor", help="Motor model.")] = (
        MotorChoice.kloss
    ),
    backend: Annotated[
        BackendChoice, typer.Option("--backend", help="compiled (Numba) or scipy (solve_ivp).")
    ] = BackendChoice.compiled,
    rtol: Annotated[float, typer.Option("--rtol")] = 1e-8,
    atol: Annotated[float, typer.Option("--atol")] = 1e-10,
    out: Annotated[Path | None, typer.Option("--out", help="Write the run as NetCDF.")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Simulate the full machine with induction motors (Section 7).

    ``wm`` is the operating speed: changing it scales both Table 2 supply frequencies at
    constant V/f; ``--set motor2.f_supply=HZ`` (or a ``[motor2]`` table) sets a motor's own
    data and wins.
    """
    params, overrides = build_inputs(preset_name, config, sets)
    _require_scalar(params)
    from vibrosync import simulation

    if t_end <= 0 or not math.isfinite(t_end):
        raise CliError(f"--t-end = {t_end!r}: must be > 0 (unit: s)")
    kicks = [parse_kick(k) for k in kick] if kick is not None else [(20.0, math.pi / 2)]
    events = tuple(simulation.Kick(t=t, rotor=2, dphi=d) for t, d in kicks if t < t_end)
    motors = build_motors(params, motor.value, overrides)
    warnings = _motor_warnings(params, motors)
    kwargs: dict[str, Any] = dict(
        motors=motors, t_end=t_end, events=events, rtol=rtol, atol=atol, backend=backend.value
    )
    with _progress("simulating", t_end) as update:
        if "progress" in simulation.simulate.__code__.co_varnames:
            kwargs["progress"] = update
        result = simulation.simulate(params, **kwargs)
    if out is not None:
        result.to_netcdf(out)
    summary = result.summary()
    summary["status"] = result.status
    if result.status != "ok":
        summary["message"] = result.message
        summary["t_fail"] = result.t_fail
    for i in range(2):
        if any(summary.get(f"hunting_{w}") and summary[f"hunting_{w}"][i]
               for w in ("before", "after")):
            warnings.append(
                f"EB{i + 1} speed swings by more than {simulation.HUNTING_SWING:.0%} of its "
                "mean (see speed_swing_*): the motor hunts or the rotor slips"
            )
    summary["motors"] = _motor_rows(motors)
    summary["warnings"] = warnings
    if as_json:
        _print_json(summary)
    else:
        rows = [(k, v, "") for k, v in summary.items() if k not in ("motors", "warnings")]
        for i, row in enumerate(summary["motors"]):
            rows.append((f"motor{i + 1}", ", ".join(
                f"{k}={_fmt(v)}" for k, v in row.items()), ""))
        _print_table(f"simulation ({preset_name}, {motor.value} motors)", rows)
        for w in warnings:
            typer.echo(f"warning: {w}", err=True)
    if result.status != "ok":
        typer.echo(f"warning: simulation {result.status}: {result.message}", err=True)
        raise typer.Exit(code=1)


@app.command("sweep")
@_cli_errors
def sweep_cmd(
    axis: Annotated[
        list[str],
        typer.Option(
            "--axis",
            "-a",
            help="Grid axis NAME=START:STOP:NUM (linspace, ends included) or NAME=V1,V2 "
            "(repeatable; NAME is a parameter or motor1.FIELD / motor2.FIELD).",
        ),
    ],
    store: Annotated[Path, typer.Option("--store", help="Zarr store (created or resumed).")],
    preset_name: PresetOpt = "fig8",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    convention: ConventionOpt = ConventionChoice.consistent,
    quantity: Annotated[
        str | None,
        typer.Option("--quantity", "-q", help="Closed-form quantities, e.g. theta_stable,H1,zeta."),
    ] = None,
    simulate: Annotated[
        bool, typer.Option("--simulate", help="One full simulation per point (Section 7).")
    ] = False,
    t_end: Annotated[float, typer.Option("--t-end", help="Simulated time per point, s.")] = 30.0,
    motor: Annotated[MotorChoice, typer.Option("--motor", help="Motor model.")] = (
        MotorChoice.kloss
    ),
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
    as_json: JsonOpt = False,
) -> None:
    """Sweep closed-form quantities or full simulations over a grid into a Zarr store."""
    params, overrides = build_inputs(preset_name, config, sets)
    _require_scalar(params)
    if overrides and not simulate:
        raise CliError("motor data (motorN.FIELD) apply only to a sweep with --simulate")
    from vibrosync import sweep as sweep_mod
    from vibrosync.quantities import closed_form

    axes = dict(sweep_mod.parse_axis(a) for a in axis)
    if simulate == (quantity is not None):
        raise CliError("give exactly one of --quantity NAMES or --simulate")
    if scheduler is not None and workers is not None:
        raise CliError("--scheduler and --workers exclude each other")
    executor: Any = scheduler if scheduler is not None else workers
    if simulate:
        sim_options: dict[str, Any] = {"t_end": t_end, "motors": motor.value}
        if overrides:
            build_motors(params, motor.value, overrides)  # refuse bad motor data up front
            sim_options["motor_overrides"] = overrides
        kwargs: dict[str, Any] = {"quantity": None, "simulate_options": sim_options}
    else:
        kwargs = {"quantity": closed_form(quantity or "", convention=convention.value)}
    grid = sweep_mod.Grid(axes)
    with _progress(f"sweep of {grid.size} points", grid.size) as update:
        ds = sweep_mod.sweep(
            params,
            grid,
            store=store,
            executor=executor,
            chunk_size=chunk_size,
            progress=lambda done, total: update(done),
            **kwargs,
        )
    status = ds["status"].values.ravel().astype(str)
    counts = {str(k): int(v) for k, v in zip(*np.unique(status, return_counts=True), strict=True)}
    data = {
        "store": str(store),
        "dims": {k: int(v) for k, v in ds.sizes.items()},
        "variables": [str(v) for v in ds.data_vars],
        "status": counts,
    }
    if as_json:
        _print_json(data)
        return
    _print_table(
        f"sweep stored in {store}",
        [
            ("points", int(status.size), ""),
            ("dims", ", ".join(f"{k}={v}" for k, v in data["dims"].items()), ""),
            ("variables", ", ".join(data["variables"]), ""),
            ("status", ", ".join(f"{k or 'pending'}: {v}" for k, v in counts.items()), ""),
        ],
    )


@app.command("sweep-plot")
@_cli_errors
def sweep_plot_cmd(
    store: Annotated[Path, typer.Argument(help="Zarr store written by `vibrosync sweep`.")],
    var: Annotated[str, typer.Argument(help="Variable to draw.")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Image file (default STORE-VAR.png).")
    ] = None,
) -> None:
    """Quick heat map (2 axes) or line plot (1 axis) of one variable of a sweep store."""
    from vibrosync.figures import plot_sweep
    from vibrosync.sweep import open_sweep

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
    target = out if out is not None else store.with_name(f"{store.stem}-{var}.png")
    drawn["figure"].savefig(target, dpi=150)
    typer.echo(f"wrote {target}")


@app.command("lock-range")
@_cli_errors
def lock_range_cmd(
    preset_name: PresetOpt = "fig9",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    param: Annotated[
        str,
        typer.Option(
            "--param",
            help="Detuning parameter: f2, f1 (supply frequencies, Hz) or motorI.FIELD.",
        ),
    ] = "f2",
    motor: Annotated[MotorChoice, typer.Option("--motor", help="Motor model.")] = (
        MotorChoice.kloss
    ),
    t_end: Annotated[float, typer.Option("--t-end", help="Simulated time per probe, s.")] = 20.0,
    window: Annotated[
        float, typer.Option("--window", help="Lock judged on the last WINDOW seconds.")
    ] = 8.0,
    step: Annotated[
        float | None, typer.Option("--step", help="First step of the bracket search.")
    ] = None,
    tolerance: Annotated[
        float | None, typer.Option("--tolerance", help="Edge bisection tolerance.")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Locking range of a motor parameter by bracketing simulations, with the Adler fit."""
    params, overrides = build_inputs(preset_name, config, sets)
    _require_scalar(params)
    from vibrosync.analysis.locking import simulated_lock_range

    if motor is MotorChoice.ideal:
        raise CliError("--motor ideal: ideal drives cannot be detuned into or out of lock")
    motors = build_motors(params, motor.value, overrides)
    count = {"n": 0}

    def on_probe(_: Any) -> None:
        count["n"] += 1
        if not as_json:
            typer.echo(f"  probe {count['n']}: {_.delta:.6g} locked={_.locked}", err=True)

    res = simulated_lock_range(
        params,
        motors=motors,
        parameter=param,
        step=step,
        tolerance=tolerance,
        t_end=t_end,
        window=window,
        on_probe=on_probe,
    )
    data = res.to_dict()
    if as_json:
        _print_json(data)
        return
    rows = [
        (k, data[k], "")
        for k in ("locked_min", "locked_max", "theta_center", "center", "half_width", "fit_rms")
    ]
    rows.append(("probes", len(data["points"]), ""))
    _print_table(f"locking range of {param} ({preset_name}, {motor.value} motors)", rows)


@app.command("reproduce")
@_cli_errors
def reproduce_cmd(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")] = Path(
        "reproduce-out"
    ),
    quick: Annotated[
        bool, typer.Option("--quick", help="Coarse grids and short runs (for tests).")
    ] = False,
) -> None:
    """Regenerate every figure and table of the paper and write report.html/.md/summary.json."""
    from vibrosync import report

    with _stage_progress() as progress:
        result = report.reproduce(out, quick=quick, progress=progress)
    typer.echo(f"report written to {Path(out) / 'report.html'}")
    del result


@contextmanager
def _stage_progress() -> Iterator[Any]:
    from rich.console import Console

    console = Console(stderr=True)

    def progress(stage: str, status: str = "start", **info: Any) -> None:
        if status == "start":
            console.print(f"[bold]{stage}[/bold] ...")
        else:
            extra = ", ".join(f"{k}={v}" for k, v in info.items())
            console.print(f"  {stage}: {status}{' (' + extra + ')' if extra else ''}")

    yield progress


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":  # pragma: no cover
    main()
