"""simulate(): one run of the machine with its motors (Section 7)."""

from __future__ import annotations

import dataclasses
import inspect
import math
import mmap
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from vibrosync.errors import ParameterError
from vibrosync.machine.dynamics import N_MECH, Mount, check_mechanics, pack_params
from vibrosync.machine.sizing import (
    linear_steady_state,
    motor_inertias,
    operating_speeds,
    resolve_motors,
    with_motor_inertia,
)
from vibrosync.simulation.backends import MAX_STEPS, _run_compiled, _run_scipy, resolve_method
from vibrosync.simulation.events import Kick
from vibrosync.simulation.result import SimulationResult
from vibrosync.simulation.samples import RunSamples
from vibrosync.theory.params import Params

__all__ = ["simulate", "simulate_options", "RTOL_RANGE", "ATOL_RANGE", "DOP853_STABILITY"]


def _positive(name: str, value: Any, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r}: expected a number (unit: {unit})") from None
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} = {value!r}: must be finite and > 0 (unit: {unit})")
    return v


#: Results of recent set-up steps, each a pure function of frozen parameter and motor
#: values: the default motors sized to a point (:func:`resolve_motors` with None or a
#: name: closed-form loads at several speeds), their operating speeds (the closed-form
#: balance of :func:`operating_speeds`, about 4 ms), the steady initial state
#: (:func:`linear_steady_state`) and the fastest mode of the chains (eigenvalues).
#: Together a few ms per point, up to a quarter of a batched 40 s run; repeated runs of
#: one machine are common (kicks, tolerance studies, repeated commands and batches).
_CACHE_SIZE = 64
_MOTORS_CACHE: dict[Any, tuple[Any, Any]] = {}
_SPEEDS_CACHE: dict[Any, tuple[float, float]] = {}
_STEADY_CACHE: dict[Any, np.ndarray] = {}
_MODE_CACHE: dict[Any, tuple[float, str]] = {}


def _remembered(cache: dict[Any, Any], key: Callable[[], Any], compute: Callable[[], Any]) -> Any:
    """``compute()``, remembered in ``cache`` under ``key()`` (not when unhashable: a
    motor model that is not a frozen dataclass)."""
    try:
        k = key()
        value = cache.get(k)
    except TypeError:
        return compute()
    if value is None:
        value = compute()
        if len(cache) >= _CACHE_SIZE:
            cache.clear()
        cache[k] = value
    return value


def _params_key(params: Params) -> tuple[Any, ...]:
    return tuple(getattr(params, f.name) for f in dataclasses.fields(params))


def _motors_key(motors: tuple[Any, Any]) -> tuple[Any, ...]:
    return tuple((type(m), m) for m in motors)


def _operating_speeds(params: Params, motors: tuple[Any, Any]) -> tuple[float, float]:
    """``operating_speeds(params, motors, overloaded="nominal")``, remembered."""
    return _remembered(_SPEEDS_CACHE, lambda: (_params_key(params), _motors_key(motors)),
                       lambda: operating_speeds(params, motors, overloaded="nominal"))


def _resolve_motors(params: Params, motors: Any) -> tuple[Any, Any]:
    """``resolve_motors(params, motors)``, the default motors (None or a name) remembered."""
    if motors is not None and not isinstance(motors, str):
        return resolve_motors(params, motors)
    return _remembered(_MOTORS_CACHE, lambda: (_params_key(params), motors),
                       lambda: resolve_motors(params, motors))


def _steady_state(params: Params, speeds: tuple[float, float], mount: Mount) -> np.ndarray:
    """``linear_steady_state(params, speeds, mount=mount)``, remembered (read-only)."""
    def compute() -> np.ndarray:
        y = np.array(linear_steady_state(params, speeds, mount=mount), dtype=float)
        y.setflags(write=False)
        return y

    return _remembered(_STEADY_CACHE, lambda: (_params_key(params), tuple(speeds), mount),
                       compute)


def _initial_state(
    params: Params, motors: tuple[Any, Any], initial_state: Any, n: int, mount: Mount
) -> np.ndarray:
    """The state at t = 0 (see :func:`simulate`, ``initial_state``)."""
    y = np.zeros(n)
    if isinstance(initial_state, str) or initial_state is None:
        mode = initial_state or "steady"
        if mode not in ("rest", "spin", "steady"):
            raise ParameterError(
                f"initial_state = {initial_state!r}: expected 'rest', 'spin', 'steady' or "
                "an array"
            )
        if mode == "rest":
            speeds = tuple(float(m.speed) if int(m.kind) == 0 else 0.0 for m in motors)
            y[14], y[15] = speeds
        else:
            speeds = _operating_speeds(params, motors)
            if mode == "spin":
                y[14], y[15] = speeds
            else:
                y[:N_MECH] = _steady_state(params, speeds, mount)
        arr = y[:N_MECH].copy()
    else:
        arr = np.asarray(initial_state, dtype=float).ravel()
        if arr.size == n:
            y[:] = arr
            arr = None
        elif arr.size == N_MECH:
            y[:N_MECH] = arr
        else:
            raise ParameterError(
                f"initial_state has {arr.size} values: expected {N_MECH} (mechanical) or {n} "
                "(with the motors' states)"
            )
    if arr is not None:
        k = N_MECH
        for i, m in enumerate(motors):
            if m.n_states:
                y[k:k + m.n_states] = np.asarray(m.initial_states(float(arr[14 + i])),
                                                 dtype=float)
                k += m.n_states
    if not np.all(np.isfinite(y)):
        j = int(np.flatnonzero(~np.isfinite(y))[0])
        raise ParameterError(f"initial_state[{j}] = {y[j]!r}: must be finite")
    for i, m in enumerate(motors):
        if int(m.kind) == 0 and y[14 + i] != float(m.speed):
            raise ParameterError(
                f"initial_state: dphi{i + 1} = {y[14 + i]!r} differs from the ideal drive's "
                f"prescribed speed {float(m.speed)!r} (unit: rad/s)"
            )
    return y


#: Tolerances accepted by :func:`simulate`.  rtol below 1e-14 is under the float64
#: rounding of a step; above 1e-2 the error control no longer resolves the response (a
#: "stall" or "divergence" then is an artefact of the tolerance, not of the machine).
RTOL_RANGE = (1e-14, 1e-2)
#: atol applies to every state in SI units: the body displacements are about 1e-3 m, so an
#: atol above 1e-4 leaves them unresolved; below 1e-16 it is under their rounding.
ATOL_RANGE = (1e-16, 1e-4)
#: |h lambda| at which DOP853 loses stability on the imaginary axis (5.96) and on the
#: negative real axis (6.39): an explicit run needs at least t_end |lambda|max / 6 steps.
DOP853_STABILITY = 6.0
#: Bytes of memory used per sample and state component (the sample array, the Dataset
#: built from it and one copy when it is written), to refuse runs that cannot fit.
_BYTES_PER_SAMPLE_STATE = 3 * 8


def _fastest_mode(params: Params) -> tuple[float, str]:
    """Largest |eigenvalue| (1/s) of the damped linear chains x, y, psi, and its chain.

    The explicit integrator's step is bounded by DOP853_STABILITY / |lambda|max whatever
    the tolerance, so this bounds the number of steps from below before a run starts.
    """
    from vibrosync.theory.modal import chain

    best, where = 0.0, "y"
    for d in ("x", "y", "psi"):
        ch = chain(params, d)
        m = np.diag([float(ch.m1), float(ch.m2)])
        k1, k2, c1, c2 = (float(v) for v in (ch.k1, ch.k2, ch.c1, ch.c2))
        K = np.array([[k1, -k1], [-k1, k1 + k2]])
        C = np.array([[c1, -c1], [-c1, c1 + c2]])
        minv = np.linalg.inv(m)
        system = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ K, -minv @ C]])
        lam = float(np.max(np.abs(np.linalg.eigvals(system))))
        if lam > best:
            best, where = lam, d
    return best, where


def _check_budget(params: Params, t_end: float, rtol: float, atol: float) -> None:
    """Refuse tolerances outside the ranges above and runs that must exhaust the step
    budget (e.g. a body of 1e-9 kg on a 1e6 N/m spring), before any work is done."""
    for name, value, (lo, hi) in (("rtol", rtol, RTOL_RANGE), ("atol", atol, ATOL_RANGE)):
        if not lo <= value <= hi:
            raise ParameterError(
                f"{name} = {value!r}: must be in [{lo:g}, {hi:g}] (unit: 1)", field_name=name
            )
    lam, where = _remembered(_MODE_CACHE, lambda: _params_key(params),
                             lambda: _fastest_mode(params))
    steps = t_end * lam / DOP853_STABILITY
    if steps > MAX_STEPS:
        names = {"x": ("M1", "kx1", "fx1"), "y": ("M1", "ky1", "fy1"),
                 "psi": ("J1", "kpsi1", "fpsi1")}[where]
        values = ", ".join(f"{k} = {getattr(params, k):g}" for k in names)
        raise ParameterError(
            f"the fastest mode of the {where} chain ({lam:.3g} 1/s at {values}) "
            f"needs at least {steps:.3g} integration steps for t_end = {t_end:g} s, more than "
            f"the step budget {MAX_STEPS:.3g}: shorten t_end or check the values and their units",
            field_name=where,
        )


def _check_memory(t_end: float, sample_dt: float, n_columns: int) -> None:
    """Refuse a sampling grid that does not fit in the available memory (before allocating)."""
    from vibrosync._io import available_memory

    samples = t_end / sample_dt + 2
    need = samples * n_columns * _BYTES_PER_SAMPLE_STATE
    have = available_memory()
    if have is not None and need > have:
        raise ParameterError(
            f"t_end / sample_dt = {t_end:g} s / {sample_dt:g} s = {samples:.3g} samples need "
            f"about {need / 1e9:.3g} GB, more than the {have / 1e9:.3g} GB available: shorten "
            "t_end or raise sample_dt (unit: s)",
            field_name="t_end",
        )


def simulate(
    params: Params,
    *,
    motors: Any = None,
    t_end: float = 40.0,
    events: Sequence[Kick] = (),
    initial_state: Any = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    backend: str = "compiled",
    method: str = "auto",
    exact_rotation: bool = True,
    mount: Mount = "paper",
    sample_dt: float = 1e-3,
    max_step: float = math.inf,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the machine from t = 0 to t_end (Section 7).

    Parameters
    ----------
    params : Params
        One (scalar) parameter set; n (frequency ratio) only enters theta = n phi1 - phi2.
    motors : None, "kloss", "dq", "ideal" or (motor1, motor2)
        None = "kloss": Table 2 motors sized to :func:`load_torques` (:func:`default_motors`).
        A pair of :mod:`vibrosync.machine.motors` models or :class:`FreeRotor`.
    t_end : float
        End time, s.
    events : sequence of Kick
        Phase perturbations, e.g. ``(paper_kick(),)``.
    initial_state : None, "steady", "spin", "rest" or array
        The paper does not say how its runs start.  None = "steady" (default): rotors at
        phases 0 turning at their operating speeds (:func:`operating_speeds`), bodies on
        the closed-form linear steady state for those speeds
        (:func:`linear_steady_state`), so that the run starts near its operating point
        without a long free-vibration transient or a passage through resonances.
        "spin": rotors at the operating speeds, bodies at rest.  "rest": everything at
        rest at static equilibrium, phases 0 (ideal drives at their speed): a start-up
        through the resonances, where sized Table 2 motors can be captured (Sommerfeld
        effect).  Motor states: ``initial_states(speed)``.  Array: 16 mechanical values
        [q, qdot] (motor states then from initial_states at those speeds) or the full
        state.
    rtol, atol : float
        Integrator tolerances (error per step, DOP853 norm).
    backend : "compiled" or "scipy"
    method : "auto", "dop853" or "dop853-fast"
        Integration method of the compiled backend ("auto":
        :data:`vibrosync.simulation.backends.AUTO_METHOD`).  Both are the same DOP853
        (step control, dense output, health checks); "dop853" calls the reference
        right-hand side (:mod:`vibrosync.machine.rhs`: the results of earlier versions to
        the last bit), "dop853-fast" the fast one (:mod:`vibrosync.machine.fast_rhs`,
        equal to round-off: runs agree with "dop853" to the tolerance, not to the last
        bit).  The scipy backend takes "auto" only.
    exact_rotation : bool
        Exact R(psi2) (default) or the linearized form of Eq. 7.
    mount : "paper" or "eq1"
        Shaft mount geometry (:mod:`vibrosync.machine.dynamics`); default "paper".
    sample_dt : float
        Output sampling interval, s (dense output, not a step size).
    max_step : float
        Largest step, s.
    progress : callable, optional
        Called with the simulated time (s) about once per simulated second.

    Returns
    -------
    SimulationResult
    """
    run = _prepare(params, motors=motors, t_end=t_end, events=events,
                   initial_state=initial_state, rtol=rtol, atol=atol, backend=backend,
                   method=method, exact_rotation=exact_rotation, mount=mount,
                   sample_dt=sample_dt, max_step=max_step)
    integrate = _run_compiled if backend == "compiled" else _run_scipy
    outcome = integrate(
        run.machine, run.P, run.pair, run.n_states, run.y0, run.t_end, run.kicks, run.t_out,
        run.out, run.rtol, run.atol, run.max_step, run.exact_rotation, run.mount, progress,
        run.method,
    )
    return _finish(run, *outcome)


def simulate_options(given: Mapping[str, Any], *, refused: Sequence[str] = ()) -> dict[str, Any]:
    """The keyword options of :func:`simulate` with their defaults, ``given`` applied.

    The one list of the simulator's options (:func:`simulate_batch` takes the same ones);
    a name that :func:`simulate` does not take, or one of ``refused`` (options the
    caller cannot honour), raises :class:`ParameterError` naming the accepted ones.
    """
    defaults = {name: p.default for name, p in inspect.signature(simulate).parameters.items()
                if p.kind is inspect.Parameter.KEYWORD_ONLY and name not in refused}
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise ParameterError(
            f"unknown simulation option(s) {', '.join(map(repr, unknown))}: expected one of "
            f"{', '.join(defaults)}",
            field_name=unknown[0],
        )
    return {**defaults, **given}


@dataclasses.dataclass
class _Run:
    """One run, checked and set up (:func:`_prepare`), for a backend to integrate."""

    params: Params
    pair: tuple[Any, Any]
    n_states: list[int]
    y0: np.ndarray
    machine: Params  # params with the motors' rotor inertia on the EBs
    P: np.ndarray
    t_end: float
    t_out: np.ndarray
    out: np.ndarray | None
    kicks: list[Kick]
    rtol: float
    atol: float
    max_step: float
    exact_rotation: bool
    mount: Mount
    method: str
    options: dict[str, Any]


def _prepare(params: Params, *, motors: Any, t_end: float, events: Sequence[Kick],
             initial_state: Any, rtol: float, atol: float, backend: str, method: str,
             exact_rotation: bool, mount: Mount, sample_dt: float, max_step: float,
             allocate: bool = True) -> _Run:
    """Check the arguments of :func:`simulate` and set up the run (``out`` allocated
    unless ``allocate`` is False: the caller provides the sample array then)."""
    if not isinstance(params, Params):
        raise ParameterError(f"params: expected a Params, got {type(params).__name__}")
    check_mechanics(params, mount)
    t_end = _positive("t_end", t_end, "s")
    rtol = _positive("rtol", rtol, "1")
    atol = _positive("atol", atol, "1")
    sample_dt = _positive("sample_dt", sample_dt, "s")
    max_step = _positive("max_step", max_step, "s") if math.isfinite(max_step) else math.inf
    if backend not in ("compiled", "scipy"):
        raise ParameterError(f"backend = {backend!r}: expected 'compiled' or 'scipy'")
    method = resolve_method(method, backend)
    _check_budget(params, t_end, rtol, atol)
    events = tuple(events)
    for ev in events:
        if not isinstance(ev, Kick):
            raise ParameterError(f"events: {ev!r} is not a Kick")
        if ev.t >= t_end:
            raise ParameterError(f"Kick.t = {ev.t!r}: must be < t_end = {t_end!r} (unit: s)")
    pair = _resolve_motors(params, motors)
    n_states = [int(m.n_states) for m in pair]
    n = N_MECH + sum(n_states)
    if allocate:
        _check_memory(t_end, sample_dt, n + 2)
    y0 = _initial_state(params, pair, initial_state, n, mount)
    machine = with_motor_inertia(params, pair)  # the rotors carry the motors' own rotors
    P = pack_params(machine, exact_rotation=exact_rotation, mount=mount)

    t_out = sample_times(t_end, sample_dt)
    # rows [0, k_out) are written by the backend
    out = sample_array((t_out.size, n + 2)) if allocate else None
    options = {
        "backend": backend, "method": method, "rtol": rtol, "atol": atol,
        "exact_rotation": bool(exact_rotation), "mount": mount, "sample_dt": sample_dt,
        "t_end": t_end,
        "max_step": None if math.isinf(max_step) else max_step,
        "motor_inertia": list(motor_inertias(pair)),
    }
    return _Run(params, pair, n_states, y0, machine, P, t_end, t_out, out,
                sorted(events, key=lambda k: k.t), rtol, atol, max_step, bool(exact_rotation),
                mount, method, options)


#: Sample arrays from this size on get pages of the base size (see :func:`sample_array`).
_SMALL_PAGES_FROM = 4 << 20


def sample_array(shape: tuple[int, ...]) -> np.ndarray:
    """An uninitialised float64 array for a run's samples, in memory pages of the base size.

    NumPy asks the kernel for transparent huge pages for arrays of 4 MB or more
    (``madvise(MADV_HUGEPAGE)``); where the kernel then compacts memory on the first touch
    of each page (``/sys/kernel/mm/transparent_hugepage/defrag`` = madvise, as on this
    project's virtual machines), writing the samples of a 40 s run (5.8 MB at 1 ms) cost
    from 2 to 48 ms of system time per run, varying from call to call, against 2-3 ms
    with base pages (benchmarks/bench_batch.py, "sys").  The samples are written once,
    in order, so huge pages gain nothing here: the array is an anonymous mapping marked
    ``MADV_NOHUGEPAGE`` (freed with the array).  Small arrays, and systems without
    ``madvise``, use ``np.empty``.
    """
    nbytes = int(np.prod(shape)) * 8
    if nbytes < _SMALL_PAGES_FROM or not hasattr(mmap, "MADV_NOHUGEPAGE"):
        return np.empty(shape)
    buf = mmap.mmap(-1, nbytes)
    try:
        buf.madvise(mmap.MADV_NOHUGEPAGE)
    except OSError:  # not supported by this kernel: the pages are what they are
        pass
    return np.frombuffer(buf, dtype=float).reshape(shape)


def sample_times(t_end: float, sample_dt: float) -> np.ndarray:
    """The sample times of a run: 0, sample_dt, ... up to t_end (t_end included)."""
    m_out = int(math.floor(t_end / sample_dt + 1e-9)) + 1
    t_out = np.arange(m_out) * sample_dt
    if t_end - t_out[-1] > 1e-9 * sample_dt:
        t_out = np.append(t_out, t_end)
    return t_out


def _finish(run: _Run, status: str, t_fail: float | None, k_out: int, stats: Any,
            message: str) -> SimulationResult:
    """The result of an integrated run (samples [0, k_out) of ``run.out``; its Dataset is
    built when first asked for, :mod:`vibrosync.simulation.samples`)."""
    data = RunSamples.of_run(run.params, run.n_states, run.t_out[:k_out], run.out[:k_out])
    return SimulationResult(
        data=data, stats=stats, status=status, message=message, t_fail=t_fail,
        params=run.params, motors=tuple(run.pair), events=tuple(run.kicks),
        options=dict(run.options),
    )
