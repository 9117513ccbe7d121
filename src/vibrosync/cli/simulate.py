"""The ``simulate`` command: one full simulation of the machine with its motors (Section 7).

Builds the parameter set and the Table 2 motors (``--motor``, motor data from ``--set
motorN.FIELD=VALUE`` or the file's ``[motorN]`` tables), checks the run options before the
run (``--t-end``, ``--kick TIME:DPHI`` inside the run, tolerances in their ranges, the
``--out`` file writable), runs :func:`vibrosync.simulation.simulate` and prints the
run's record (:meth:`vibrosync.simulation.SimulationResult.to_dict`: the digest of
:meth:`~vibrosync.simulation.SimulationResult.digest`, the status, the motors used) and the
warnings: a motor that would hunt at its operating point
(:func:`vibrosync.simulation.motor_stability`), a rotor whose speed swings by more than
:data:`vibrosync.simulation.HUNTING_SWING` of its mean.  A run that failed (stalled,
diverged, non-finite) prints its digest and exits with 1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer

from vibrosync._io import check_output_file
from vibrosync.cli import machine_cmd
from vibrosync.cli.app import command, on_interrupt, print_warnings
from vibrosync.cli.inputs import (
    build_inputs,
    build_motors,
    check_t_end,
    effective_preset,
    require_scalar,
)
from vibrosync.cli.options import (
    BackendChoice,
    ConfigOpt,
    JsonOpt,
    MotorChoice,
    MotorOpt,
    PresetOpt,
    SetOpt,
)
from vibrosync.cli.output import fmt, print_json, print_table, progress_bar
from vibrosync.errors import CliError
from vibrosync.syntax import parse_kick
from vibrosync.theory.params import Params

__all__ = ["simulate_cmd", "MethodChoice", "MethodOpt", "resolved_method"]


class MethodChoice(StrEnum):
    """``--method`` of the compiled backend (``simulate(method=...)``; also ``sweep
    --simulate`` and ``lock-range``)."""

    auto = "auto"
    dop853 = "dop853"
    fast = "dop853-fast"


MethodOpt = Annotated[
    MethodChoice,
    typer.Option(
        "--method",
        help="Integration method of the compiled backend: auto (= dop853-fast), dop853 (the "
        "reference right-hand side: earlier results to the last bit) or dop853-fast (equal "
        "to round-off, faster).",
    ),
]


def resolved_method(method: MethodChoice) -> str:
    """The method ``--method`` runs (recorded in the JSON output): "auto" resolved."""
    from vibrosync.simulation.backends import resolve_method

    return resolve_method(method.value, "compiled")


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


@command("simulate")
def simulate_cmd(
    preset_name: PresetOpt = "fig8",
    config: ConfigOpt = None,
    sets: SetOpt = None,
    t_end: Annotated[float, typer.Option("--t-end", help="End time, s.")] = 40.0,
    kick: Annotated[
        list[str] | None,
        typer.Option(
            "--kick",
            help="Perturbation TIME:DPHI added to EB2's phase (repeatable), e.g. 20:pi/2; "
            "TIME inside (0, --t-end).  Default: the paper's 20:pi/2 when --t-end > 20 s, "
            "no kick otherwise.",
        ),
    ] = None,
    motor: MotorOpt = MotorChoice.kloss,
    backend: Annotated[
        BackendChoice, typer.Option("--backend", help="compiled (Numba) or scipy (solve_ivp).")
    ] = BackendChoice.compiled,
    method: MethodOpt = MethodChoice.auto,
    rtol: Annotated[float, typer.Option("--rtol", help="Relative tolerance, 1e-14 to 1e-2.")] = (
        1e-8
    ),
    atol: Annotated[float, typer.Option("--atol", help="Absolute tolerance, 1e-16 to 1e-4.")] = (
        1e-10
    ),
    out: Annotated[Path | None, typer.Option("--out", help="Write the run as NetCDF.")] = None,
    as_json: JsonOpt = False,
    machine: machine_cmd.MachineOpt = None,
) -> None:
    """Simulate the full machine with induction motors (Section 7).

    ``wm`` is the operating speed: changing it scales both Table 2 supply frequencies at
    constant V/f; ``--set motor2.f_supply=HZ`` (or a ``[motor2]`` table) sets a motor's own
    data and wins.
    """
    if machine is not None:
        if method is not MethodChoice.auto:
            raise CliError("--method applies to the built-in machine, not to --machine files")
        return machine_cmd.simulate(machine, config, sets, t_end, kick, rtol, atol, out, as_json)
    params, overrides = build_inputs(preset_name, config, sets)
    require_scalar(params)
    check_t_end(t_end)
    if kick is not None:
        kicks = [parse_kick(k) for k in kick]
        for (t, _), text in zip(kicks, kick, strict=True):
            if not 0 < t < t_end:
                raise CliError(
                    f"--kick {text}: time {t:g} s is outside the run (0, --t-end = {t_end:g} s); "
                    "move the kick or lengthen --t-end"
                )
    else:  # the paper's perturbation, when the run reaches it
        kicks = [(20.0, math.pi / 2)] if t_end > 20.0 else []
    if out is not None:  # before the run, not after it
        check_output_file(out, what="--out NetCDF file")
    from vibrosync import simulation

    for option, value, (lo, hi) in (
        ("--rtol", rtol, simulation.RTOL_RANGE),
        ("--atol", atol, simulation.ATOL_RANGE),
    ):
        if not lo <= value <= hi:
            raise CliError(f"{option} = {value!r}: must be in [{lo:g}, {hi:g}] (unit: 1)")
    events = tuple(simulation.Kick(t=t, rotor=2, dphi=d) for t, d in kicks)
    on_interrupt("the simulation was stopped; nothing was written")
    motors = build_motors(params, motor.value, overrides)
    notes = _motor_warnings(params, motors)
    kwargs: dict[str, Any] = dict(
        motors=motors, t_end=t_end, events=events, rtol=rtol, atol=atol, backend=backend.value,
        method=method.value,
    )
    with progress_bar("simulating", t_end) as update:
        if "progress" in simulation.simulate.__code__.co_varnames:
            kwargs["progress"] = update
        result = simulation.simulate(params, **kwargs)
    if out is not None:
        result.to_netcdf(out)
    digest = result.digest()
    for i in range(2):
        if any(w is not None and w.hunting[i] for w in (digest.before, digest.after)):
            notes.append(
                f"EB{i + 1} speed swings by more than {simulation.HUNTING_SWING:.0%} of its "
                "mean (see speed_swing_*): the motor hunts or the rotor slips"
            )
    data = {**result.to_dict(), "method": result.options["method"]}
    if as_json:
        print_json({**data, "warnings": notes})
    else:
        units = {**digest.units(), "t_fail": "s"}
        rows = [(k, v, units.get(k, "")) for k, v in data.items() if k != "motors"]
        for i, row in enumerate(data["motors"]):
            rows.append((f"motor{i + 1}", ", ".join(
                f"{k}={fmt(v)}" for k, v in row.items()), ""))
        name = effective_preset(preset_name, config)
        print_table(f"simulation ({name}, {motor.value} motors)", rows)
        print_warnings(notes)
    if result.status != "ok":
        typer.echo(f"warning: simulation {result.status}: {result.message}", err=True)
        raise typer.Exit(code=1)
