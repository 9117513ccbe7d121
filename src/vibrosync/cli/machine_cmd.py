"""``--machine FILE.toml`` of ``modes``, ``response``, ``sync``, ``simulate`` and
``lock-range``.

With ``--machine`` a command analyses the machine described in the file
(:mod:`vibrosync.machines`) instead of a parameter set of the paper's machine
(``--config`` and ``--set`` do not apply; ``--preset`` is not used):

* ``modes``: the natural frequencies (rad/s and Hz) and mode shapes of M, K at rest;
* ``response``: at the first stable synchronous state of each group of exciters of equal
  harmonic (phases 0 where nothing synchronizes): the path of every body's centre of mass
  (stroke, axis ratio, angle, peak acceleration in g), of every ``--point
  LABEL=BODY:X,Y`` (body frame, m), and every support's static and dynamic force into
  its body B (the ground);
* ``sync``: every group's synchronous states, stability, capture range and torque; for
  a machine of two exciters at different harmonics (no first-order coupling), the
  numerical averaging instead (:func:`vibrosync.machines.averaging.machine_averaging`:
  the second exciter's motor's locking range of supply frequency, its locked states);
* ``simulate``: a run of the generated equations.  A machine laid out as the paper's
  (:func:`vibrosync.machines.paper_params`, e.g. ``examples/machines/paper-fig8.toml``)
  prints what ``--preset`` prints (the same digest keys, motors and warnings); any other
  machine prints its digest (:meth:`vibrosync.machines.MachineSimulation.summary`: mean
  speeds, phase differences, the path of each centre of mass; a warning where a path
  still changes over the window).  ``--kick TIME:DPHI``
  kicks the second exciter (the paper's EB2).  The motors are those of the file;
* ``lock-range``: the locking range of a motor parameter of the file's motors
  (:func:`vibrosync.analysis.machine_locking.machine_lock_range`; ``--param`` fI,
  motorI.FIELD or EXCITER.FIELD), printed as for ``--preset``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import typer

from vibrosync.cli.inputs import given_option
from vibrosync.cli.output import fmt, print_json, print_table
from vibrosync.errors import CliError

__all__ = ["MachineOpt", "PointOpt", "check_points", "modes", "response", "sync", "simulate",
           "lock_range", "sweep_base",
           "refuse_parameter_options"]

MachineOpt = Annotated[
    Path | None,
    typer.Option("--machine", help="Analyse the machine described in this TOML file "
                 "(examples/machines/); --config and --set do not apply."),
]
PointOpt = Annotated[
    list[str] | None,
    typer.Option("--point", help="response --machine: also the path of this point and its "
                 "stroke, LABEL=BODY:X,Y (body frame, m; repeatable)."),
]


def check_points(command: str, machine: Path | None, points: list[str] | None) -> None:
    """--point is for ``response --machine`` only."""
    if points and (machine is None or command != "response"):
        raise CliError("--point names a point of a --machine file for its response "
                       "(response --machine FILE --point LABEL=BODY:X,Y)")


#: Options of the built-in machine that a machine file replaces (parameter, option).
_BUILT_IN_OPTIONS = (("preset_name", "--preset"), ("motor", "--motor"))


def refuse_parameter_options(config: Any, sets: Any) -> None:
    """--machine replaces the parameter options: --config and --set, and --preset and
    --motor where the user gave them (the file names its own bodies and motors)."""
    if config is not None or sets:
        raise CliError("--machine describes the whole machine: drop --config and --set "
                       "(edit the machine file instead)")
    given = [opt for name, opt in _BUILT_IN_OPTIONS if given_option(name)]
    if given:
        raise CliError(f"--machine describes the whole machine, motors included: drop "
                       f"{' and '.join(given)} (edit the machine file instead)")


def _load(path: Path) -> Any:
    from vibrosync.machines import load_machine

    return load_machine(path)


def modes(path: Path, config: Any, sets: Any, as_json: bool) -> None:
    """``modes --machine``."""
    refuse_parameter_options(config, sets)
    import numpy as np

    from vibrosync.machines import modes as machine_modes

    m = _load(path)
    res = machine_modes(m)
    data = {"coordinates": list(res.coordinates), "frequencies": res.frequencies,
            "frequencies_hz": res.frequencies_hz, "shapes": res.shapes.T}
    if as_json:
        print_json(data)
        return
    # one mode a row (its shape's components in the coordinates' order and units)
    shape_unit = ", ".join("rad" if c.endswith((".psi", ".phi")) else "m"
                           for c in res.coordinates)
    rows: list[tuple[str, Any, str]] = [("coordinates", ", ".join(res.coordinates), "")]
    for k, (w, f, shape) in enumerate(zip(res.frequencies, res.frequencies_hz, res.shapes.T,
                                          strict=True)):
        shape = np.where(np.abs(shape) < 1e-12, 0.0, shape)  # round-off shown as 0
        rows += [(f"mode {k + 1}: frequency", w, "rad/s"), (f"mode {k + 1}: frequency", f, "Hz"),
                 (f"mode {k + 1}: shape", shape, shape_unit)]
    print_table(f"natural frequencies and mode shapes of {m.name} (largest shape component 1)",
                rows)


def _operating_phases(m: Any) -> tuple[Any, dict[str, Any]]:
    from vibrosync.machines.sync import operating_phases

    phases, notes = operating_phases(m)
    return phases, {"notes": list(notes)}


def response(path: Path, config: Any, sets: Any, as_json: bool, *points: str) -> None:
    """``response --machine`` (``points``: ``--point LABEL=BODY:X,Y`` texts)."""
    refuse_parameter_options(config, sets)
    from vibrosync.machines import response as machine_response
    from vibrosync.syntax import parse_point

    named = dict(parse_point(p) for p in points)
    m = _load(path)
    taken = {b.name for b in m.bodies}
    for label, (body, _) in named.items():
        m.body_index(body)
        if label in taken:
            raise CliError(f"--point {label}=...: {label!r} is already a body's name")
    phases, extra = _operating_phases(m)
    r = machine_response(m, phases)
    paths = {b.name: r.point(b.name).to_dict() for b in m.bodies}
    paths.update({label: r.point(body, at).to_dict() for label, (body, at) in named.items()})
    data: dict[str, Any] = {
        "speed": m.speed,
        "phases": {e.name: float(a) for e, a in zip(m.exciters, phases, strict=True)},
        "points": paths,
        "supports": {f.support: f.to_dict() for f in r.support_forces()},
    }
    if as_json:
        data["warnings"] = extra["notes"]
        print_json(data)
        return
    rows: list[tuple[str, Any, str]] = [("speed", m.speed, "rad/s")]
    rows += [(f"phase {k}", v, "rad") for k, v in data["phases"].items()]
    for b, d in data["points"].items():
        rows += [(f"{b}: stroke", d["stroke"], "m"), (f"{b}: axis ratio", d["axis_ratio"], "1"),
                 (f"{b}: angle", d["angle"], "rad"),
                 (f"{b}: peak acceleration", d["peak_acceleration_g"], "g")]
    for s, d in data["supports"].items():
        rows += [(f"{s}: static force", d["static"], "N, N, N*m"),
                 (f"{s}: dynamic peak", d["dynamic_peak"], "N")]
    print_table(f"steady-state response of {m.name} at its operating phases", rows)
    for n in extra["notes"]:
        typer.echo(f"warning: {n}", err=True)


def sync(path: Path, config: Any, sets: Any, as_json: bool) -> None:
    """``sync --machine``."""
    refuse_parameter_options(config, sets)
    from vibrosync.machines import synchronization
    from vibrosync.machines.results import phase_formula

    m = _load(path)
    groups = synchronization(m)
    avg = _averaging(m)
    if as_json:
        print_json({"groups": [g.to_dict() for g in groups]}
                   | ({} if avg is None else {"averaging": avg.to_dict()}))
        return
    rows: list[tuple[str, Any, str]] = []
    for g in groups:
        label = f"harmonic {g.harmonic} ({', '.join(g.exciters)})"
        if math.isfinite(g.coupling):
            rows.append((f"{label}: coupling |G|", g.coupling, "N*m"))
            rows.append((f"{label}: capture range T2 - T1", g.capture_range, "N*m"))
        for k, st in enumerate(g.states):
            tag = "stable" if st.stable else "unstable"
            rows.append((f"{label}: state {k + 1} ({tag}) phases", st.phases, "rad"))
            if st.stable:
                rows.append((f"{label}: state {k + 1} capture torque", st.capture_torque,
                             "N*m"))
    if not groups:
        rows.append(("groups", "none: no two exciters share a harmonic", ""))
    if avg is not None:
        (a, b), (na, nb) = avg.exciters, avg.harmonics
        g = math.gcd(na, nb)
        rows.append(("averaging: theta", phase_formula(((nb // g, a), (-(na // g), b))),
                     "rad"))
        rows.append((f"averaging: {b} supply f0", avg.f_nominal, "Hz"))
        rows.append(("averaging: locking range", avg.locked_range, "Hz"))
        rows.append(("averaging: theta_c", avg.theta_center, "rad"))
        for k, st in enumerate(avg.locked):
            tag = "stable" if st.stable else "unstable"
            rows.append((f"averaging: lock {k + 1} ({tag})", st.theta, "rad"))
        if not avg.locked:
            rows.append(("averaging: locks", "none (f0 outside)", ""))
    print_table(f"synchronization of {m.name}", rows)


def _averaging(m: Any) -> Any:
    """The numerical averaging of a machine of two exciters at different harmonics with
    Kloss or d-q motors (None otherwise)."""
    if len(m.exciters) != 2 or m.exciters[0].harmonic == m.exciters[1].harmonic:
        return None
    from vibrosync.machines.averaging import machine_averaging
    from vibrosync.machines.motors import sized_motors

    motors = sized_motors(m)
    if any(int(x.kind) not in (1, 2) for x in motors):
        return None
    return machine_averaging(m, motors=motors)


def _kicks(m: Any, kick: list[str] | None, t_end: float) -> list[tuple[float, float]]:
    from vibrosync.syntax import parse_kick

    if kick is None:
        return [(20.0, math.pi / 2)] if t_end > 20.0 and len(m.exciters) >= 2 else []
    out = [parse_kick(k) for k in kick]
    for (t, _), text in zip(out, kick, strict=True):
        if not 0 < t < t_end:
            raise CliError(f"--kick {text}: time {t:g} s is outside the run (0, --t-end = "
                           f"{t_end:g} s); move the kick or lengthen --t-end")
    if out and len(m.exciters) < 2:
        raise CliError("--kick: the machine has one exciter; the kick moves the second one")
    return out


def simulate(path: Path, config: Any, sets: Any, t_end: float, kick: list[str] | None,
             rtol: float, atol: float, out: Path | None, as_json: bool) -> None:
    """``simulate --machine``."""
    refuse_parameter_options(config, sets)
    from vibrosync._io import check_output_file
    from vibrosync.cli.app import on_interrupt, print_warnings
    from vibrosync.cli.inputs import check_t_end
    from vibrosync.cli.output import progress_bar
    from vibrosync.cli.simulate import _motor_warnings
    from vibrosync.errors import ParameterError
    from vibrosync.machines import paper_params
    from vibrosync.machines.simulate import MachineKick, simulate_machine
    from vibrosync.simulation import HUNTING_SWING

    m = _load(path)
    check_t_end(t_end)
    kicks = _kicks(m, kick, t_end)
    if out is not None:
        check_output_file(out, what="--out NetCDF file")
    try:
        params, mount = paper_params(m)
    except ParameterError:
        params = mount = None
    events = tuple(MachineKick(t=t, exciter=1, dphi=d) for t, d in kicks)
    on_interrupt("the simulation was stopped; nothing was written")
    with progress_bar("simulating", t_end) as update:
        run = simulate_machine(m, t_end=t_end, events=events, rtol=rtol, atol=atol,
                               progress=update)
    notes: list[str] = []
    if params is not None:  # the paper's layout: the record --preset prints
        result = run.to_simulation_result(params, mount)
        if out is not None:
            result.to_netcdf(out)
        notes = _motor_warnings(params, run.motors)
        digest = result.digest()
        digest_units = digest.units()
        for i in range(2):
            if any(w is not None and w.hunting[i] for w in (digest.before, digest.after)):
                notes.append(f"EB{i + 1} speed swings by more than {HUNTING_SWING:.0%} of its "
                             "mean (see speed_swing_*): the motor hunts or the rotor slips")
        summary = result.to_dict()
    else:
        if out is not None:
            run.to_netcdf(out)
        summary = run.summary()
        for lock in summary.get("phase_differences", []):
            if not lock["locked"]:
                notes.append(f"{lock['exciter']} is not locked to {lock['reference']} over "
                             f"the window (drift {lock['drift']:.3g} rad/s)")
        notes += _settling_notes(run, summary.get("window"))
        summary["status"] = run.status
        summary["motors"] = [mt.to_dict() for mt in run.motors]
    summary["warnings"] = notes
    if as_json:
        print_json(summary)
    else:
        rows = (_paper_rows(summary, digest_units) if params is not None
                else _machine_rows(summary))
        for i, row in enumerate(summary["motors"]):
            rows.append((f"motor{i + 1}", ", ".join(f"{k}={fmt(v)}" for k, v in row.items()),
                         ""))
        print_table(f"simulation ({m.name})", rows)
        print_warnings(notes)
    if run.status != "ok":
        typer.echo(f"warning: simulation {run.status}: {run.message}", err=True)
        raise typer.Exit(code=1)


#: A body's stroke over the two halves of the digest's window differing by more than this
#: fraction of the larger, and by more than _SETTLED_FLOOR of the machine's amplitude rule
#: 2 sum(m r) / sum(M), says that the run has not settled there.
_SETTLED_TOL = 0.05
_SETTLED_FLOOR = 0.01


def _settling_notes(run: Any, window: Any) -> list[str]:
    """A warning for each body whose path still changes over the window (a transient,
    e.g. of the default kick in a lightly damped machine, or a beat): the stroke of each
    half of the window differs by more than 5 % (and 1 % of the amplitude rule)."""
    if not window:
        return []
    t0, t1 = window
    tm = 0.5 * (t0 + t1)
    m = run.machine
    rule = 2 * sum(e.static_moment for e in m.exciters) / sum(t.mass for t in m.totals())
    out = []
    for b in m.bodies:
        a = run.stroke(b.name, None, (t0, tm))
        c = run.stroke(b.name, None, (tm, t1))
        if abs(a - c) > max(_SETTLED_TOL * max(a, c), _SETTLED_FLOOR * rule):
            out.append(f"{b.name}'s path has not settled over the window {t0:g}-{t1:g} s "
                       f"(stroke {a:.3g} m in its first half, {c:.3g} m in its second): "
                       "lengthen --t-end or move the --kick earlier")
    return out


#: Units of the digest rows of a run of a machine not laid out as the paper's.
_STATS_UNITS = {"wall_s": "s"}
_OPTIONS_UNITS = {"rtol": "1", "atol": "1", "sample_dt": "s", "t_end": "s", "max_step": "s",
                  "motor_inertia": "kg*m^2"}


def _paper_rows(summary: dict[str, Any], units: dict[str, str]) -> list[tuple[str, Any, str]]:
    """The rows ``simulate --preset`` prints, with the digest's units."""
    units = {**units, "t_fail": "s"}
    return [(k, v, units.get(k, "")) for k, v in summary.items()
            if k not in ("motors", "warnings")]


def _lock_label(lock: dict[str, Any]) -> str:
    """``EXC - REF`` within a harmonic group; ``b phi(REF) - a phi(EXC)`` across groups
    (:class:`vibrosync.machines.results.PhaseLock`: weights (-a, b))."""
    w_exc, w_ref = lock.get("weights", (1, -1))
    if (w_exc, w_ref) == (1, -1):
        return f"{lock['exciter']} - {lock['reference']}"
    from vibrosync.machines.results import phase_formula

    return phase_formula(((w_exc, lock["exciter"]), (w_ref, lock["reference"])))


def _machine_rows(summary: dict[str, Any]) -> list[tuple[str, Any, str]]:
    """A machine run's digest (:meth:`vibrosync.machines.MachineSimulation.summary`) as
    (quantity, value, unit) rows: one number a row, each with its unit."""
    from vibrosync.machines.linear import PathMetrics
    from vibrosync.machines.results import PhaseLock

    rows: list[tuple[str, Any, str]] = [(k, summary[k], "") for k in ("machine", "status")]
    if summary.get("message"):
        rows.append(("message", summary["message"], ""))
    rows.append(("t_fail", summary.get("t_fail"), "s"))
    rows += [(f"stats: {k}", v, _STATS_UNITS.get(k, ""))
             for k, v in summary.get("stats", {}).items()]
    rows += [(f"options: {k}", v, _OPTIONS_UNITS.get(k, ""))
             for k, v in summary.get("options", {}).items()]
    if "window" in summary:
        rows.append(("window", summary["window"], "s"))
    rows += [(f"{k}: mean speed", v, "rad/s") for k, v in summary.get("mean_speeds", {}).items()]
    lock_units = PhaseLock.units()
    for lock in summary.get("phase_differences", []):
        label = _lock_label(lock)
        rows += [(f"{label}: phase difference", lock["mean"], lock_units["mean"]),
                 (f"{label}: drift", lock["drift"], lock_units["drift"]),
                 (f"{label}: locked", lock["locked"], "")]
    path_units = PathMetrics.units()
    for body, d in summary.get("paths", {}).items():
        rows += [(f"{body}: {k.removesuffix('_g').replace('_', ' ')}", v,
                  path_units.get(k, ""))
                 for k, v in d.items() if k != "body"]
    return rows


def lock_range(path: Path, config: Any, sets: Any, param: str, t_end: float, window: float,
               step: float | None, tolerance: float | None, as_json: bool) -> None:
    """``lock-range --machine``: the search of
    :func:`vibrosync.analysis.machine_locking.machine_lock_range` with the file's motors
    (``--motor`` does not apply), printed as ``lock-range`` prints it."""
    refuse_parameter_options(config, sets)
    import os
    import sys

    from vibrosync.analysis.machine_locking import machine_lock_range, machine_parameter_unit
    from vibrosync.cli.app import print_warnings
    from vibrosync.cli.inputs import check_t_end

    m = _load(path)
    check_t_end(t_end)
    if not (math.isfinite(window) and 0 < window < t_end):
        raise CliError(f"--window = {window!r}: must be in (0, --t-end = {t_end!r}) (unit: s)")
    if step is not None and tolerance is not None and tolerance > step:
        raise CliError(f"--tolerance = {tolerance!r}: must not exceed --step = {step!r}")
    count = {"n": 0}
    show = sys.stderr.isatty() or bool(os.environ.get("VIBROSYNC_PROGRESS"))

    def on_probe(probe: Any) -> None:
        count["n"] += 1
        if show:
            typer.echo(f"  probe {count['n']}: {probe.delta:.6g} locked={probe.locked}",
                       err=True)

    res = machine_lock_range(m, param, t_end=t_end, window=window, step=step,
                             tolerance=tolerance, on_probe=on_probe)
    data = {**res.to_dict(), "warnings": res.warnings()}
    if as_json:
        print_json(data)
        return
    units = res.units(delta=machine_parameter_unit(m, param))
    rows = [(k, data[k], units[k]) for k in ("locked_min", "locked_max", "theta_center",
                                             "center", "half_width", "fit_rms")]
    rows.append(("probes", len(data["points"]), ""))
    print_table(f"locking range of {param} ({m.name}, the file's motors)", rows)
    print_warnings(data["warnings"])


def sweep_base(path: Path, config: Any, sets: Any, simulate: bool) -> tuple[Any, list[str]]:
    """``sweep --machine``: the machine of the file (the sweep's base; its axes are field
    paths, :mod:`vibrosync.machines.paths`) and the notes on it.  --config, --set,
    --preset, --motor, --convention and --method do not apply (the file holds the whole
    machine and its motors; the generated machines have their own stepper)."""
    refuse_parameter_options(config, sets)
    given = [opt for name, opt in (("convention", "--convention"), ("method", "--method"))
             if given_option(name)]
    if given:
        raise CliError(f"--machine: {' and '.join(given)} do not apply (a described "
                       "machine has its own closed forms and its generated stepper)")
    m = _load(path)
    notes: list[str] = []
    if not simulate:
        from vibrosync.machines.sync import operating_phases

        notes += operating_phases(m)[1]
    return m, notes
