"""What a sweep of a described machine evaluates at each point (layer 6).

A sweep whose base is a :class:`~vibrosync.machines.Machine` (axes: field paths,
:mod:`vibrosync.machines.paths`) evaluates one of two per-point quantities
(:class:`vibrosync.sweep.quantities.SweepQuantity`), each point's machine built by
``machine.replace(**{path: value})``:

:class:`MachineClosedForm` -- the linear and first-order results every machine has, from
the result objects ``modes|response|sync --machine`` print:

=====================  ===================================================================
``omega``              ``omega_1`` ... ``omega_N``: natural frequencies, ascending (rad/s),
                       :func:`vibrosync.machines.modes` (K phi = omega^2 M phi)
``stroke``             ``BODY.stroke`` (m): largest chord of the path of each body's
                       centre of mass (and ``POINT.stroke`` of each named point) in the
                       linear steady state (:func:`vibrosync.machines.response`) at the
                       operating phases (:func:`vibrosync.machines.sync.operating_phases`)
``axis_ratio``         ``BODY.axis_ratio`` (1): minor/major axis of that path
``angle``              ``BODY.angle`` (rad): direction of its major axis, in [0, pi)
``peak_acceleration``  ``BODY.peak_acceleration_g`` (g): its largest acceleration / g
``support_forces``     per support, what it passes into its body B (the ground for a
                       ground support) in that steady state
                       (:meth:`vibrosync.machines.linear.Response.support_forces`, as
                       ``response --machine`` prints them): ``SUPPORT.static_fx``,
                       ``SUPPORT.static_fy`` (N) and ``SUPPORT.static_moment`` (N*m), the
                       preload under gravity; ``SUPPORT.dynamic_peak`` (N), the largest
                       |force| of the dynamic part over a period, and
                       ``SUPPORT.dynamic_moment_peak`` (N*m)
``phase``              ``EXCITER.phase`` (rad): alpha_i - alpha_first of each exciter of
                       a group of equal harmonic in its first stable synchronous state
                       (Blekhman's first-order method, :func:`vibrosync.machines.
                       synchronization`; NaN when the group has none)
``stable``             ``hN.stable`` (1/0): the group of harmonic N has a stable state
``coupling``           ``hN.coupling`` (N*m): |G| of a group of two exciters
``capture_torque``     ``hN.capture_torque`` (N*m): of the group's first stable state
=====================  ===================================================================

and the groups ``modes`` (omega), ``response`` (stroke, axis_ratio, angle,
peak_acceleration, support_forces) and ``sync`` (phase, stable, coupling,
capture_torque).  They are cheap (a few small matrices per point), so with no
executor given they run in the client (``default_executor = "serial"``).

:class:`MachineSimulationPoint` -- one run of :func:`vibrosync.machines.simulate_machine`
per point, storing the numbers of :meth:`~vibrosync.machines.MachineSimulation.summary`
(what ``simulate --machine --json`` prints for a machine not laid out as the paper's):
``EXCITER.mean_speed`` (rad/s), for each exciter after the first of its harmonic group
``EXCITER.phase`` (the period-mean phase difference to the first, rad), and for the first
exciter of each higher harmonic its theta against the first of the lowest
(:class:`vibrosync.machines.results.PhaseLock`, e.g. 3 phi(EB1) - phi(EB2)),
``EXCITER.drift`` (rad/s) and ``EXCITER.locked`` (1/0), each body's ``BODY.stroke``,
``BODY.axis_ratio``, ``BODY.angle``, ``BODY.peak_acceleration_g`` over the summary's
window, and the run's status and message.  A point whose machine is laid out as the paper's
(:func:`vibrosync.machines.paper_params`, e.g. ``examples/machines/paper-fig8.toml``) also
stores what ``simulate --machine`` prints for it, the record of the paper machine's
simulation sweep (:class:`vibrosync.sweep.SimulationPoint`: ``theta_after``,
``locked_after``, ``speeds_after_1``, ``X1_after``, ...).

The outputs' names come from the base machine (its bodies, exciters and harmonic groups,
which a path never changes), so that their units are known before the first point.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from vibrosync.errors import ParameterError

__all__ = ["MACHINE_QUANTITIES", "MachineClosedForm", "MachineSimulationPoint",
           "machine_closed_form", "resolve_machine", "split_machine_axes"]

#: Closed-form quantity names of a machine sweep -> the unit of their outputs.
MACHINE_QUANTITIES: dict[str, str] = {
    "omega": "rad/s",
    "stroke": "m",
    "axis_ratio": "1",
    "angle": "rad",
    "peak_acceleration": "g",
    "support_forces": "N or N*m",
    "phase": "rad",
    "stable": "1",
    "coupling": "N*m",
    "capture_torque": "N*m",
}
#: Groups of names.
GROUPS: dict[str, tuple[str, ...]] = {
    "modes": ("omega",),
    "response": ("stroke", "axis_ratio", "angle", "peak_acceleration", "support_forces"),
    "sync": ("phase", "stable", "coupling", "capture_torque"),
}
_PATH = ("stroke", "axis_ratio", "angle", "peak_acceleration")
#: Attribute of :class:`~vibrosync.machines.linear.PathMetrics` of each path quantity.
_PATH_ATTR = {"stroke": "stroke", "axis_ratio": "axis_ratio", "angle": "angle",
              "peak_acceleration": "peak_acceleration_g"}
#: Outputs of ``support_forces`` per support -> unit.
_SUPPORT_OUTPUTS = {"static_fx": "N", "static_fy": "N", "static_moment": "N*m",
                    "dynamic_peak": "N", "dynamic_moment_peak": "N*m"}
#: Quantities that need the steady-state response.
_RESPONSE = (*_PATH, "support_forces")


def _check_names(names: Iterable[str]) -> tuple[str, ...]:
    import difflib

    out: list[str] = []
    for raw in names:
        name = raw.strip()
        if not name:
            continue
        expanded = GROUPS.get(name, (name,))
        for n in expanded:
            if n not in MACHINE_QUANTITIES:
                known = [*MACHINE_QUANTITIES, *GROUPS]
                close = difflib.get_close_matches(n, known, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise ParameterError(
                    f"unknown machine quantity {n!r}{hint} (known: {', '.join(known)})",
                    field_name="quantity")
            if n not in out:
                out.append(n)
    if not out:
        raise ParameterError("quantity: no quantity names given", field_name="quantity")
    return tuple(out)


def _groups(machine: Any) -> list[tuple[int, list[str]]]:
    """(harmonic, exciter names) of every group of two or more exciters."""
    out = []
    for n in sorted({e.harmonic for e in machine.exciters}):
        names = [e.name for e in machine.exciters if e.harmonic == n]
        if len(names) >= 2:
            out.append((n, names))
    return out


def _check_points(machine: Any, points: Mapping[str, Any]) -> dict[str, tuple[str, tuple]]:
    taken = {b.name for b in machine.bodies} | {e.name for e in machine.exciters}
    out = {}
    for label, spec in dict(points).items():
        try:
            body, at = spec
            at = (float(at[0]), float(at[1]))
        except (TypeError, ValueError, IndexError):
            raise ParameterError(f"point {label!r} = {spec!r}: expected (body, (x, y)) "
                                 "(unit: m)", field_name="points") from None
        machine.body_index(body)
        if label in taken:
            raise ParameterError(f"point {label!r}: the name is already a body's or an "
                                 "exciter's", field_name="points")
        if not all(math.isfinite(v) for v in at):
            raise ParameterError(f"point {label!r}: at = {at!r}: must be finite (unit: m)",
                                 field_name="points")
        out[str(label)] = (str(body), at)
    return out


@dataclass(frozen=True, eq=False)
class MachineClosedForm:
    """Closed-form quantities of a described machine, one point per call (module
    docstring).  Built for a base machine by :func:`machine_closed_form`."""

    names: tuple[str, ...]
    points: Mapping[str, tuple[str, tuple[float, float]]] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)
    vectorized: ClassVar[bool] = False
    #: cheap points: run in the client unless the caller gives an executor
    default_executor: ClassVar[str] = "serial"

    def accepts_axis(self, name: str) -> bool:
        """Every axis is a field path of the machine."""
        return False

    def warmup(self, machine: Any) -> None:
        """Nothing to compile."""

    @property
    def key(self) -> str:
        """Identity recorded in a sweep store."""
        pts = ";".join(f"{k}={b}:{a[0]!r},{a[1]!r}" for k, (b, a) in self.points.items())
        return f"machine_closed_form({','.join(self.names)}; points={pts})"

    def __call__(self, machine: Any, extra: Mapping[str, float] | None = None
                 ) -> dict[str, Any]:
        from vibrosync.machines import modes, response, synchronization
        from vibrosync.machines.sync import operating_phases

        out: dict[str, Any] = {}
        names = set(self.names)
        if "omega" in names:
            for k, w in enumerate(modes(machine).frequencies):
                out[f"omega_{k + 1}"] = float(w)
        analyses = None
        if names & {"phase", "stable", "coupling", "capture_torque", *_RESPONSE}:
            analyses = synchronization(machine)
        if names & set(_RESPONSE):
            phases, _ = operating_phases(machine, analyses)
            r = response(machine, phases)
        if "support_forces" in names:
            for f in r.support_forces():
                fx, fy, mz = f.static
                values = {"static_fx": fx, "static_fy": fy, "static_moment": mz,
                          "dynamic_peak": f.dynamic_peak,
                          "dynamic_moment_peak": f.dynamic_moment_peak}
                out.update({f"{f.support}.{k}": float(v) for k, v in values.items()})
        if names & set(_PATH):
            where = [(b.name, b.name, None) for b in machine.bodies]
            where += [(label, body, at) for label, (body, at) in self.points.items()]
            for label, body, at in where:
                pm = r.point(body, at)
                for q in _PATH:
                    if q in names:
                        out[f"{label}.{_PATH_ATTR[q]}"] = float(getattr(pm, _PATH_ATTR[q]))
        for sa in analyses or ():
            h = f"h{sa.harmonic}"
            stable = sa.stable_states
            if "stable" in names:
                out[f"{h}.stable"] = bool(stable)
            if "coupling" in names:
                out[f"{h}.coupling"] = float(sa.coupling)
            if "capture_torque" in names:
                out[f"{h}.capture_torque"] = (float(stable[0].capture_torque) if stable
                                              else math.nan)
            if "phase" in names:
                for k, name in enumerate(sa.exciters):
                    out[f"{name}.phase"] = float(stable[0].phases[k]) if stable else math.nan
        return out


def _closed_form_units(machine: Any, names: tuple[str, ...],
                       points: Mapping[str, Any]) -> dict[str, str]:
    units: dict[str, str] = {}
    if "omega" in names:
        units.update({f"omega_{k + 1}": "rad/s" for k in range(3 * len(machine.bodies))})
    labels = [b.name for b in machine.bodies] + list(points)
    for q in _PATH:
        if q in names:
            units.update({f"{lb}.{_PATH_ATTR[q]}": MACHINE_QUANTITIES[q] for lb in labels})
    if "support_forces" in names:
        units.update({f"{s.name}.{k}": u for s in machine.supports
                      for k, u in _SUPPORT_OUTPUTS.items()})
    for n, group in _groups(machine):
        for q in ("stable", "coupling", "capture_torque"):
            if q in names:
                units[f"h{n}.{q}"] = MACHINE_QUANTITIES[q]
        if "phase" in names:
            units.update({f"{e}.phase": "rad" for e in group})
    return units


def machine_closed_form(machine: Any, names: str | Iterable[str],
                        points: Mapping[str, Any] | None = None) -> MachineClosedForm:
    """A :class:`MachineClosedForm` of ``names`` (a list or a comma-separated string; the
    module docstring) for sweeps of ``machine``; ``points``: ``{label: (body, (x, y))}``,
    points (body frame, m) whose path is reported besides each body's centre of mass."""
    if isinstance(names, str):
        names = names.split(",")
    checked = _check_names(names)
    pts = _check_points(machine, points or {})
    if pts and not set(checked) & set(_PATH):
        raise ParameterError(f"points {', '.join(pts)}: give a path quantity too "
                             f"({', '.join(_PATH)} or response)", field_name="points")
    return MachineClosedForm(checked, pts, _closed_form_units(machine, checked, pts))


@dataclass(frozen=True, eq=False)
class MachineSimulationPoint:
    """One :func:`~vibrosync.machines.simulate_machine` run per point (module docstring);
    ``options`` are its keyword arguments (``t_end``, ``events``, ``rtol``, ...)."""

    options: Mapping[str, Any] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)
    vectorized: ClassVar[bool] = False

    def accepts_axis(self, name: str) -> bool:
        """Every axis is a field path of the machine."""
        return False

    def warmup(self, machine: Any) -> None:
        """A very short run, so that the machine's generated code is compiled and on disk
        before the pool's workers load it."""
        from vibrosync.machines import simulate_machine

        options = {k: v for k, v in self.options.items() if k not in ("events", "progress")}
        options["t_end"] = 0.01
        try:
            simulate_machine(machine, **options)
        except Exception:  # noqa: BLE001 - the real points report their own errors
            pass

    @property
    def key(self) -> str:
        """Identity recorded in a sweep store."""
        items = ", ".join(f"{k}={self.options[k]!r}" for k in sorted(self.options))
        return f"simulate_machine({items})"

    def __call__(self, machine: Any, extra: Mapping[str, float] | None = None
                 ) -> dict[str, Any]:
        from vibrosync.machines import simulate_machine

        return self.outputs(simulate_machine(machine, **self.options))

    @staticmethod
    def outputs(run: Any) -> dict[str, Any]:
        """The numbers a sweep stores for one run (module docstring)."""
        summary = run.summary()
        out: dict[str, Any] = {}
        for name, v in summary.get("mean_speeds", {}).items():
            out[f"{name}.mean_speed"] = v
        for lock in summary.get("phase_differences", []):
            e = lock["exciter"]
            out[f"{e}.phase"] = lock["mean"]
            out[f"{e}.drift"] = lock["drift"]
            out[f"{e}.locked"] = bool(lock["locked"])
        for body, path in summary.get("paths", {}).items():
            for q in _PATH:
                out[f"{body}.{_PATH_ATTR[q]}"] = path[_PATH_ATTR[q]]
        layout = _paper_layout(run.machine)
        if layout is not None:  # the record simulate --machine prints for this layout
            from vibrosync.sweep.simulation_point import SimulationPoint

            out.update(SimulationPoint().outputs(run.to_simulation_result(*layout)))
        out["status"] = str(run.status)
        out["message"] = str(run.message or "")
        return out


def _paper_layout(machine: Any) -> tuple[Any, Any] | None:
    """(params, mount) of a machine laid out as the paper's, else None."""
    from vibrosync.machines import paper_params

    try:
        return paper_params(machine)
    except ParameterError:
        return None


def _simulation_units(machine: Any) -> dict[str, str]:
    from vibrosync.machines.results import lock_pairs

    units = {}
    if _paper_layout(machine) is not None:
        from vibrosync.sweep.simulation_point import SimulationPoint

        units.update(SimulationPoint().units)
    units.update({f"{e.name}.mean_speed": "rad/s" for e in machine.exciters})
    for i, *_ in lock_pairs(machine):  # the phase differences the run's summary holds
        e = machine.exciters[i].name
        units.update({f"{e}.phase": "rad", f"{e}.drift": "rad/s", f"{e}.locked": "1"})
    for b in machine.bodies:
        units.update({f"{b.name}.{_PATH_ATTR[q]}": MACHINE_QUANTITIES[q] for q in _PATH})
    return units


def resolve_machine(machine: Any, quantity: Any,
                    simulate_options: Mapping[str, Any] | None = None) -> Any:
    """The quantity of a sweep of ``machine``: None -> :class:`MachineSimulationPoint`
    (``simulate_options``); names -> :class:`MachineClosedForm`; a per-point
    :class:`~vibrosync.sweep.quantities.SweepQuantity` or callable ``fn(machine)`` as
    for a Params sweep (a vectorized one is refused: a machine's fields are numbers)."""
    from vibrosync.sweep.quantities import as_quantity

    if quantity is None:
        return MachineSimulationPoint(dict(simulate_options or {}),
                                      _simulation_units(machine))
    if simulate_options:
        raise ParameterError(
            "simulate_options given with a quantity: they apply only to simulation sweeps "
            "(quantity=None)", field_name="simulate_options")
    if isinstance(quantity, str) or (not callable(quantity) and isinstance(quantity, Iterable)):
        return machine_closed_form(machine, quantity)
    fn = as_quantity(quantity)
    if fn.vectorized:
        raise ParameterError(
            f"quantity {fn.key!r} is vectorized (called once with arrays of Params fields); "
            "a machine sweep evaluates one machine per point: give machine quantity names "
            f"({', '.join(MACHINE_QUANTITIES)}) or a per-point callable",
            field_name="quantity")
    return fn


def split_machine_axes(machine: Any, names: Iterable[str], fn: Any
                       ) -> tuple[list[str], list[str]]:
    """The axes that are field paths of ``machine`` (checked,
    :func:`vibrosync.machines.paths.check_paths`) and those the quantity accepts."""
    from vibrosync.machines.paths import check_paths

    names = list(names)
    extra = [n for n in names if fn.accepts_axis(n)]
    fields = [n for n in names if n not in extra]
    check_paths(machine, fields)
    return fields, extra
