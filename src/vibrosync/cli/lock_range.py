"""The ``lock-range`` command: the locking range of a detuning parameter by simulations.

Checks the options before the first probe (no ideal drives, ``--window`` inside the run,
``--step`` and ``--tolerance`` positive with the tolerance not above the step), builds the
Table 2 motors with the given motor data, and runs
:func:`vibrosync.analysis.locking.simulated_lock_range`: a bracket search on the two edges
of the locked interval of ``--param`` (f2, f1 or motorI.FIELD) with the Adler-law fit of
the locked points.  Each probe is shown on stderr when it is a terminal (or
``VIBROSYNC_PROGRESS=1``); the result is :meth:`vibrosync.analysis.locking.LockRange.to_dict`.
"""

from __future__ import annotations

import math
import os
import sys
from typing import Annotated, Any

import typer

from vibrosync.cli import machine_cmd
from vibrosync.cli.app import command, print_warnings
from vibrosync.cli.inputs import (
    build_inputs,
    build_motors,
    check_t_end,
    effective_preset,
    require_scalar,
)
from vibrosync.cli.options import ConfigOpt, JsonOpt, MotorChoice, MotorOpt, PresetOpt, SetOpt
from vibrosync.cli.output import print_json, print_table
from vibrosync.cli.simulate import MethodChoice, MethodOpt, resolved_method
from vibrosync.errors import CliError

__all__ = ["lock_range_cmd"]


@command("lock-range")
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
    motor: MotorOpt = MotorChoice.kloss,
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
    method: MethodOpt = MethodChoice.auto,
    as_json: JsonOpt = False,
    machine: machine_cmd.MachineOpt = None,
) -> None:
    """Locking range of a motor parameter by bracketing simulations, with the Adler fit."""
    if machine is not None:
        if method is not MethodChoice.auto:
            raise CliError("--method applies to the built-in machine, not to --machine files")
        return machine_cmd.lock_range(machine, config, sets, param, t_end, window, step,
                                      tolerance, as_json)
    params, overrides = build_inputs(preset_name, config, sets)
    require_scalar(params)
    from vibrosync.analysis.locking import parameter_unit, simulated_lock_range

    if motor is MotorChoice.ideal:
        raise CliError("--motor ideal: ideal drives cannot be detuned into or out of lock")
    check_t_end(t_end)
    if not (math.isfinite(window) and 0 < window < t_end):
        raise CliError(f"--window = {window!r}: must be in (0, --t-end = {t_end!r}) (unit: s)")
    for option, value in (("--step", step), ("--tolerance", tolerance)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise CliError(
                f"{option} = {value!r}: must be finite and > 0 (unit of --param {param})"
            )
    if step is not None and tolerance is not None and tolerance > step:
        raise CliError(f"--tolerance = {tolerance!r}: must not exceed --step = {step!r}")
    motors = build_motors(params, motor.value, overrides)
    count = {"n": 0}

    # probes are progress: on stderr when it is a terminal (or VIBROSYNC_PROGRESS=1)
    show = sys.stderr.isatty() or bool(os.environ.get("VIBROSYNC_PROGRESS"))

    def on_probe(_: Any) -> None:
        count["n"] += 1
        if show:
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
        simulate_options={"method": method.value},
    )
    data = {**res.to_dict(), "method": resolved_method(method), "warnings": res.warnings()}
    if as_json:
        print_json(data)
        return
    units = res.units(delta=parameter_unit(motors, param))
    rows = [
        (k, data[k], units[k])
        for k in ("locked_min", "locked_max", "theta_center", "center", "half_width", "fit_rms")
    ]
    rows.append(("probes", len(data["points"]), ""))
    rows.append(("method", data["method"], ""))
    name = effective_preset(preset_name, config)
    print_table(f"locking range of {param} ({name}, {motor.value} motors)", rows)
    print_warnings(data["warnings"])
