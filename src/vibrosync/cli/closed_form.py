"""The closed-form commands: ``params``, ``modes``, ``response``, ``sync``.

Each evaluates the theory of :mod:`vibrosync.theory` for one scalar parameter set and
prints the values with their units: the parameter set itself, the natural frequencies of
the x, y and psi chains (Eq. 11-14), the steady-state amplitudes, zeta and the trajectory
size ratio (Eq. 10, 15) with the poles, the synchronization coefficients A, B (Eq. 22),
H1 (Eq. 26) and the stable phase difference (Eq. 27).  Warnings of the theory (a pole, an
undefined phase difference) and a J2 below the exciters' share go to stderr or the
``warnings`` list of ``--json``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vibrosync.cli import machine_cmd
from vibrosync.cli.app import command, result_warnings
from vibrosync.cli.inputs import build_params, check_physical, effective_preset, scalar_params
from vibrosync.cli.options import (
    ConfigOpt,
    ConventionChoice,
    ConventionOpt,
    JsonOpt,
    PresetOpt,
    SetOpt,
)
from vibrosync.cli.output import emit, print_json, print_table
from vibrosync.theory.params import Params, field_unit

__all__ = ["params_cmd", "modes_cmd", "response_cmd", "sync_cmd"]


@command("params")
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
        print_json(data)
        return
    print_table(
        f"parameters ({effective_preset(preset_name, config)})",
        [(k, v, field_unit(k)) for k, v in data.items()],
    )


def _closed_form_command(
    name: str,
    short_help: str,
    doc: str,
    title: Callable[[str], str],
    compute: Callable[[Params, str], Any],
    *,
    always_warnings: bool = True,
) -> Callable[..., None]:
    """Register one closed-form command: the scalar set, its physical limits, the result's
    ``to_dict()`` with its ``units()``, and the warnings the computation raised.

    ``title(convention)`` heads the table; ``compute(params, convention)`` returns a result
    with ``to_dict()``/``units()``.  Without ``always_warnings`` the JSON output carries a
    ``warnings`` list only when the set breaks a physical limit (``modes``, which raises
    no warnings of its own).
    """

    def run(
        preset_name: PresetOpt = "table1",
        config: ConfigOpt = None,
        sets: SetOpt = None,
        convention: ConventionOpt = ConventionChoice.consistent,
        as_json: JsonOpt = False,
        machine: machine_cmd.MachineOpt = None,
        point: machine_cmd.PointOpt = None,
    ) -> None:
        machine_cmd.check_points(name, machine, point)
        if machine is not None:  # a described machine (vibrosync.cli.machine_cmd)
            return getattr(machine_cmd, name)(machine, config, sets, as_json, *point or [])
        params = scalar_params(preset_name, config, sets)
        limits = check_physical(params)
        conv = convention.value
        with result_warnings() as notes:
            res = compute(params, conv)
        shown: list[str] | None = limits + notes
        if not always_warnings and not shown:
            shown = None
        emit(title(conv), res.to_dict(), res.units(), as_json, shown)

    run.__doc__ = doc
    run.__name__ = run.__qualname__ = f"{name}_cmd"
    return command(name, short_help=short_help)(run)


def _modes(params: Params, convention: str) -> Any:
    from vibrosync.theory.modal import all_natural_frequencies

    return all_natural_frequencies(params)


def _response(params: Params, convention: str) -> Any:
    # the undamped Eq. 10 values the paper uses, and beside them the damped steady state
    # (exact FRF with the damping fields): finite at a pole, changed by damping
    from vibrosync.theory.response import response_summary

    return response_summary(params, convention=convention)


def _sync(params: Params, convention: str) -> Any:
    from vibrosync.theory.synchronization import sync_coefficients

    return sync_coefficients(params, convention=convention)


modes_cmd = _closed_form_command(
    "modes", "Natural frequencies of the x, y and psi chains (Eq 11-14).",
    "Natural frequencies of the x, y and psi chains (Eq. 11-14), rad/s.",
    lambda conv: "natural frequencies, rad/s (Eq. 14)", _modes, always_warnings=False,
)
response_cmd = _closed_form_command(
    "response", "Steady-state amplitudes, zeta, TSR and poles (Eq 10, 15).",
    "Steady-state amplitudes Y1, Y2, X1, X2, zeta (Eq. 10, 15), TSR and poles.",
    lambda conv: f"steady-state response ({conv} convention; *_damped: exact damped FRF)",
    _response,
)
sync_cmd = _closed_form_command(
    "sync", "Synchronization: A, B, H1, stable phase difference (Eq 20-27).",
    "Synchronization theory: A, B (Eq. 22), H1 (Eq. 26), stable phase difference (Eq. 27).",
    lambda conv: f"synchronization ({conv} convention)", _sync,
)
