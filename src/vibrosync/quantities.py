"""Named quantities a parameter sweep can evaluate.

:mod:`vibrosync.sweep` knows only callables; this module turns names into them.

Two kinds of callable exist:

* **vectorized** (attribute ``vectorized = True``): called once with a :class:`Params`
  whose fields are arrays and returns a mapping ``name -> ndarray`` broadcastable to the
  parameter shape.  All closed-form quantities (Eq. 10-27 of Hou et al., *Machines* 2025,
  13, 534) are of this kind: a 1e6-point map is one NumPy evaluation.
* **per point**: called once per grid point with a scalar :class:`Params` and returns a
  mapping ``name -> number`` (plus optional ``"status"`` and ``"message"`` strings).
  :class:`SimulationPoint` runs :func:`vibrosync.simulation.simulate` (Section 7) and keeps
  its summary; :class:`ClosedFormPoint` evaluates closed-form quantities one point at a time
  (useful to exercise executors without the integrator).

Per-point callables may accept axes that are not :class:`Params` fields: they declare it
with ``accepts_axis(name) -> bool`` and then receive those values as ``extra={name: value}``.
:class:`SimulationPoint` accepts ``motor1.<attr>`` and ``motor2.<attr>`` (any field of the
motor dataclasses of :mod:`vibrosync.machine.motors`, e.g. ``motor2.f_supply``).

The physics lives in :mod:`vibrosync.theory.synchronization`, :mod:`vibrosync.theory.response`,
:mod:`vibrosync.theory.modal` and :mod:`vibrosync.simulation`; they are imported lazily, when a
quantity that needs them is evaluated.
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vibrosync.theory.conventions import get_convention
from vibrosync.theory.params import ParameterError, Params

__all__ = [
    "Quantity",
    "QUANTITIES",
    "quantity_names",
    "evaluate",
    "closed_form",
    "ClosedForm",
    "ClosedFormPoint",
    "SimulationPoint",
    "resolve",
]


@dataclass(frozen=True)
class Quantity:
    """A named closed-form quantity: ``source`` computes a result object, ``attr`` picks it.

    ``source`` is ``"module:function"`` called as ``function(params, convention=...)``
    (or ``function(params, direction)`` for modal sources, see ``args``); results from the
    same source are computed once per :func:`evaluate` call.
    """

    name: str
    unit: str
    doc: str
    source: str
    attr: str
    args: tuple[Any, ...] = ()
    index: int | None = None  # take [..., index] of the attribute (modal frequencies)
    uses_convention: bool = True


def _q(name: str, unit: str, doc: str, source: str, attr: str | None = None, **kw: Any) -> Quantity:
    return Quantity(name, unit, doc, source, name if attr is None else attr, **kw)


_SYNC = "vibrosync.theory.synchronization:sync_coefficients"
_AMP = "vibrosync.theory.response:amplitudes"
_NAT = "vibrosync.theory.modal:natural_frequencies"
_PARAMS = "params"  # attribute of Params itself

_LIST = [
    # Synchronization, Section 5
    _q("A", "1", "Coefficient A of the coupling term, Eq. 22.", _SYNC),
    _q("B", "1", "Coefficient B of the coupling term, Eq. 22.", _SYNC),
    _q("chi", "rad", "Phase chi of A sin(theta) + B cos(theta), Eq. 26.", _SYNC),
    _q("H1", "1", "Stability coefficient H1, Eq. 26.", _SYNC),
    _q("theta_stable", "rad", "Stable phase difference 3 phi1 - phi2, Eq. 27.", _SYNC),
    _q("theta_unstable", "rad", "Unstable phase difference, Eq. 27.", _SYNC),
    _q("capture_torque", "N*m", "Largest motor torque difference the coupling absorbs.", _SYNC),
    # Steady response, Section 4.2
    _q("Y1", "m", "VB amplitude in y, max |y1| over one period (Eq. 10, Section 4.2).", _AMP),
    _q("Y2", "m", "IB amplitude in y, max |y2| over one period (Eq. 10).", _AMP),
    _q("X1", "m", "VB amplitude in x, max |x1| over one period (Eq. 10).", _AMP),
    _q("X2", "m", "IB amplitude in x, max |x2| over one period (Eq. 10).", _AMP),
    _q("zeta", "1", "Amplitude ratio zeta = Y1/Y2, Eq. 15.", _AMP),
    # Natural frequencies, Eq. 12-14
    *(
        _q(
            f"omega_{d}{i + 1}",
            "rad/s",
            f"Natural frequency {i + 1} of the {d} chain, Eq. 12-14.",
            _NAT,
            "",
            args=(d,),
            index=i,
            uses_convention=False,
        )
        for d in ("x", "y", "psi")
        for i in range(2)
    ),
    # Derived parameters (Section 2)
    _q("l", "m", "Shaft distance l = rl * le2 (Section 2).", _PARAMS, uses_convention=False),
    _q(
        "le2",
        "m",
        "Equivalent radius of the IB, sqrt(J2/M2) (Section 2).",
        _PARAMS,
        uses_convention=False,
    ),
    _q("eta1", "1", "Small parameter eps = mo1/M2 (Eq. 10).", _PARAMS, uses_convention=False),
]

#: Registry of the closed-form quantities by name.
QUANTITIES: dict[str, Quantity] = {q.name: q for q in _LIST}


def quantity_names() -> tuple[str, ...]:
    """Names accepted by :func:`closed_form` and ``sweep(..., quantity=[...])``."""
    return tuple(QUANTITIES)


def _check_names(names: Iterable[str]) -> tuple[str, ...]:
    out = []
    for raw in names:
        name = raw.strip()
        if not name:
            continue
        if name not in QUANTITIES:
            close = difflib.get_close_matches(name, QUANTITIES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ParameterError(
                f"unknown quantity {name!r}{hint} (known: {', '.join(QUANTITIES)})",
                field_name="quantity",
            )
        if name not in out:
            out.append(name)
    if not out:
        raise ParameterError("quantity: no quantity names given", field_name="quantity")
    return tuple(out)


def _call_source(source: str, params: Params, args: tuple[Any, ...], convention: Any) -> Any:
    if source == _PARAMS:
        return params
    module, _, func = source.partition(":")
    fn = getattr(importlib.import_module(module), func)
    if args:
        return fn(params, *args)
    return fn(params, convention=convention)


def evaluate(
    params: Params, names: Iterable[str], *, convention: Any = "consistent"
) -> dict[str, np.ndarray]:
    """Closed-form quantities ``names`` for ``params`` (array fields broadcast).

    Each source function (``sync_coefficients`` Eq. 22-27, ``amplitudes`` Eq. 10/15,
    ``natural_frequencies`` Eq. 12-14) is called once for all the names it provides.
    Returns ``name -> ndarray`` of shape ``params.shape``.
    """
    names = _check_names(names)
    cache: dict[tuple[str, tuple[Any, ...]], Any] = {}
    out: dict[str, np.ndarray] = {}
    shape = params.shape
    for name in names:
        q = QUANTITIES[name]
        key = (q.source, q.args)
        if key not in cache:
            cache[key] = _call_source(q.source, params, q.args, convention)
        res = cache[key]
        value = res if not q.attr else getattr(res, q.attr)
        value = np.asarray(value, dtype=float)
        if q.index is not None:
            value = value[..., q.index]
        out[name] = np.broadcast_to(value, shape) if value.shape != shape else value
    return out


def _convention_name(convention: Any) -> str:
    return (
        convention if isinstance(convention, str) else getattr(convention, "name", repr(convention))
    )


@dataclass(frozen=True)
class ClosedForm:
    """Vectorized closed-form evaluator: ``ClosedForm(("H1", "zeta"))(params) -> dict``.

    One call evaluates every name over all array fields of ``params`` (no loop over points).
    """

    names: tuple[str, ...]
    convention: Any = "consistent"
    vectorized: bool = field(default=True, init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", _check_names(self.names))
        get_convention(self.convention)  # an unknown convention fails here, not per point

    def __call__(self, params: Params) -> dict[str, np.ndarray]:
        return evaluate(params, self.names, convention=self.convention)

    @property
    def units(self) -> dict[str, str]:
        return {n: QUANTITIES[n].unit for n in self.names}

    @property
    def key(self) -> str:
        """Identity recorded in a sweep store (resume refuses another quantity)."""
        return (
            f"closed_form({','.join(self.names)}; convention={_convention_name(self.convention)})"
        )


def closed_form(names: str | Iterable[str], *, convention: Any = "consistent") -> ClosedForm:
    """A :class:`ClosedForm` from names (a list or a comma-separated string)."""
    if isinstance(names, str):
        names = names.split(",")
    return ClosedForm(tuple(names), convention)


@dataclass(frozen=True)
class ClosedFormPoint:
    """Per-point version of :class:`ClosedForm` (same formulas, one scalar point per call)."""

    names: tuple[str, ...]
    convention: Any = "consistent"

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", _check_names(self.names))
        get_convention(self.convention)  # an unknown convention fails here, not per point

    def __call__(self, params: Params) -> dict[str, float]:
        return {
            k: float(v) for k, v in evaluate(params, self.names, convention=self.convention).items()
        }

    @property
    def units(self) -> dict[str, str]:
        return {n: QUANTITIES[n].unit for n in self.names}

    @property
    def key(self) -> str:
        conv = _convention_name(self.convention)
        return f"closed_form_point({','.join(self.names)}; convention={conv})"


# ---------------------------------------------------------------------- simulation

_MOTOR_PREFIXES = ("motor1.", "motor2.")


def _motor_axis(name: str) -> tuple[int, str] | None:
    for i, prefix in enumerate(_MOTOR_PREFIXES):
        if name.startswith(prefix) and len(name) > len(prefix):
            return i, name[len(prefix) :]
    return None


def _finite_or_nan(value: Any) -> float:
    if value is None:
        return math.nan
    if isinstance(value, (bool, np.bool_)):
        return 1.0 if value else 0.0
    return float(value)


@dataclass(frozen=True, eq=False)
class SimulationPoint:
    """One time simulation per point (Section 7): ``simulate(params, **options).summary()``.

    ``options`` are keyword arguments of :func:`vibrosync.simulation.simulate` (``motors``,
    ``t_end``, ``events``, ``rtol``, ...), plus ``motor_kind`` ("kloss", "dq", "ideal": the
    Table 2 motors of that model sized to the point's load,
    :func:`vibrosync.simulation.default_motors`, when ``motors`` is not given) and
    ``motor_overrides`` ({"motor1.FIELD": value}: applied to every point's motors before
    the axes, :func:`vibrosync.machine.motors.apply_motor_overrides`).  Axes
    ``motor1.<attr>`` / ``motor2.<attr>`` replace that field of the motor (the ``motors``
    option, or those default motors for the point's parameters).  Amplitudes ``X1_after``
    ... ``Psi2_after`` are the largest |coordinate| over the summary's "after" window.
    The summary's lists (``speeds_before`` etc.) are returned as ``speeds_before_1``,
    ``speeds_before_2``; booleans as 1.0/0.0; None as NaN; the result's ``status`` and
    ``message`` go to the sweep's status variables.
    """

    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "options", dict(self.options or {}))

    def accepts_axis(self, name: str) -> bool:
        """True for ``motor1.<field>`` / ``motor2.<field>`` of the motor dataclasses."""
        parsed = _motor_axis(name)
        if parsed is None:
            return False
        i, attr = parsed
        motors = self.options.get("motors")
        if motors is None or isinstance(motors, str):
            from vibrosync.machine.motors import table2_motors

            kind = motors or self.options.get("motor_kind") or "kloss"
            motors = table2_motors(kind=kind)
        return attr in {f.name for f in dataclasses.fields(motors[i]) if f.init}

    def _motors(self, params: Params, extra: Mapping[str, float]) -> Any:
        motors = self.options.get("motors")
        if motors is None:
            motors = self.options.get("motor_kind")  # None or "kloss" / "dq" / "ideal"
        changes = {**dict(self.options.get("motor_overrides") or {}), **dict(extra)}
        if not changes:
            return motors
        if motors is None or isinstance(motors, str):
            from vibrosync.simulation import default_motors

            motors = default_motors(params, motors or "kloss")
        for name in changes:
            if _motor_axis(name) is None:
                raise ParameterError(f"unknown sweep axis {name!r}", field_name=name)
        from vibrosync.machine.motors import apply_motor_overrides

        # f_supply is detuned as a constant-V/f inverter would (the curve shifts with the
        # synchronous speed; replacing f_supply alone would pivot a Kloss curve)
        return apply_motor_overrides(motors, changes)

    def warmup(self, params: Params) -> None:
        """Run a very short simulation so that Numba writes its on-disk cache once; local
        pool workers then load the compiled kernels instead of each compiling them."""
        from vibrosync.simulation import simulate

        options = {k: v for k, v in self.options.items()
                   if k not in ("motor_kind", "motor_overrides", "events")}
        options["motors"] = self._motors(params, {})
        options["t_end"] = 0.01
        try:
            simulate(params, **options)
        except Exception:  # noqa: BLE001 - the real points report their own errors
            pass

    def __call__(self, params: Params, extra: Mapping[str, float] | None = None) -> dict[str, Any]:
        return self.outputs(self.run(params, extra))

    def run(self, params: Params, extra: Mapping[str, float] | None = None) -> Any:
        """The point's :class:`~vibrosync.simulation.SimulationResult`."""
        from vibrosync.simulation import simulate

        options = {k: v for k, v in self.options.items()
                   if k not in ("motor_kind", "motor_overrides")}
        options["motors"] = self._motors(params, extra or {})
        return simulate(params, **options)

    def outputs(self, result: Any) -> dict[str, Any]:
        """The numbers a sweep stores for one run (see the class docstring)."""
        out: dict[str, Any] = {}
        summary = result.summary()
        for key, value in summary.items():
            if isinstance(value, (list, tuple, np.ndarray)):
                for j, v in enumerate(np.ravel(value)):
                    out[f"{key}_{j + 1}"] = _finite_or_nan(v)
            elif isinstance(value, str):
                continue
            else:
                out[key] = _finite_or_nan(value)
        if result.status == "ok":
            # Largest |coordinate| over the summary's "after" window (Section 4.2 definition).
            amp = result.amplitudes(*result.windows()[1])
            for name in ("X1", "Y1", "Psi1", "X2", "Y2", "Psi2"):
                out[f"{name}_after"] = float(getattr(amp, name))
        out["status"] = str(result.status)
        out["message"] = str(result.message or "")
        return out

    @property
    def units(self) -> dict[str, str]:
        return {
            "speeds_before_1": "rad/s",
            "speeds_before_2": "rad/s",
            "speeds_after_1": "rad/s",
            "speeds_after_2": "rad/s",
            "theta_before": "rad",
            "theta_after": "rad",
            "drift_before": "rad/s",
            "drift_after": "rad/s",
            "wall_s": "s",
            "X1_after": "m",
            "Y1_after": "m",
            "Psi1_after": "rad",
            "X2_after": "m",
            "Y2_after": "m",
            "Psi2_after": "rad",
        }

    @property
    def key(self) -> str:
        """Identity recorded in a sweep store.  Equivalent spellings of the default motors
        (``motors=None``, ``motor_kind="kloss"``, ``motors="kloss"``) give the same key."""
        opts = dict(self.options)
        kind = opts.pop("motor_kind", None)
        if opts.get("motors") is None:
            opts["motors"] = kind or "kloss"
        items = ", ".join(f"{k}={opts[k]!r}" for k in sorted(opts))
        return f"simulate({items})"


def resolve(
    quantity: None | str | Iterable[str] | Callable[..., Any],
    simulate_options: Mapping[str, Any] | None = None,
) -> Callable[..., Any]:
    """The callable a sweep evaluates.

    None -> :class:`SimulationPoint` (``simulate_options``); a name, comma list or list of
    names -> :class:`ClosedForm` (vectorized); a callable is returned unchanged.
    """
    if quantity is None:
        return SimulationPoint(simulate_options or {})
    if simulate_options:
        raise ParameterError(
            "simulate_options given with a quantity: they apply only to simulation sweeps "
            "(quantity=None)",
            field_name="simulate_options",
        )
    if callable(quantity):
        return quantity
    if isinstance(quantity, str):
        return closed_form(quantity)
    return closed_form(list(quantity))
