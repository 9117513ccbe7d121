"""The explorer's on-demand views: "Simulate" and "Lock range" (Panel widgets).

Each view reads its options as the command line reads them (``--t-end``, ``--kick``,
``--window``, ``--tolerance``: the same words in the messages), sends the job to the
background worker (:class:`vibrosync.explore.jobs.JobRunner`) and shows its progress with
a bar and a cancel button.  The worker's events arrive on its reader thread and are
handed to the page's document with ``add_next_tick_callback`` (the one Bokeh call that is
safe from another thread), so the server's event loop never waits for a run.
"""

from __future__ import annotations

import html
import io
import math
from collections.abc import Callable
from functools import partial
from typing import Any

import panel as pn

from vibrosync.errors import CliError, ParameterError
from vibrosync.explore import plots
from vibrosync.explore.jobs import JobEvent, JobRunner
from vibrosync.explore.style import html_pane
from vibrosync.explore.tasks import LockRangeSpec, SimulationSpec
from vibrosync.syntax import parse_kick, parse_value

__all__ = ["SimulateView", "LockRangeView", "parse_kicks"]

#: What the page needs from the inputs: (params or None, motor data, motor kind, title).
InputsFn = Callable[[], tuple[Any, dict[str, float], str, str]]


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return ", ".join(_fmt(v) for v in value)
    return html.escape(str(value))


def _number(text: str, option: str, unit: str) -> float:
    """A run option read as the command line reads it (expressions such as 2*pi too)."""
    try:
        return parse_value(text)
    except ParameterError as exc:
        raise CliError(f"{option} {text!r}: {exc}") from None


def parse_t_end(text: str, option: str = "--t-end") -> float:
    """A run length, with the command line's message for a bad one."""
    t_end = _number(text, option, "s")
    if not (math.isfinite(t_end) and t_end > 0):
        raise CliError(f"{option} = {t_end!r}: must be finite and > 0 (unit: s)")
    return t_end


def parse_kicks(text: str, t_end: float) -> tuple[tuple[float, float], ...]:
    """``--kick`` values (several separated by commas); empty: the paper's 20:pi/2 when
    the run is longer than 20 s, none otherwise (as ``vibrosync simulate``)."""
    items = [s.strip() for s in text.replace(";", ",").split(",") if s.strip()]
    if not items:
        return ((20.0, math.pi / 2),) if t_end > 20.0 else ()
    kicks = []
    for item in items:
        t, d = parse_kick(item)
        if not 0 < t < t_end:
            raise CliError(f"--kick {item}: time {t:g} s is outside the run (0, --t-end = "
                           f"{t_end:g} s); move the kick or lengthen --t-end")
        kicks.append((t, d))
    return tuple(kicks)


class _JobView:
    """Shared parts of a view that runs one job at a time: buttons, bar, status."""

    task = ""
    label = ""

    def __init__(self, runner: JobRunner, inputs: InputsFn, doc: Any) -> None:
        self.runner, self.inputs, self.doc = runner, inputs, doc
        self.job: int | None = None
        self.run = pn.widgets.Button(name=self.label, button_type="primary", width=130,
                                     css_classes=[f"run-{self.task}"])
        self.cancel = pn.widgets.Button(name="Cancel", button_type="warning", width=90,
                                        disabled=True, css_classes=[f"cancel-{self.task}"])
        self.bar = pn.indicators.Progress(value=0, max=1000, active=False, height=18,
                                          sizing_mode="stretch_width", bar_color="primary",
                                          css_classes=[f"bar-{self.task}"])
        self.status = html_pane("", css_classes=[f"status-{self.task}"],
                                   sizing_mode="stretch_width")
        self.run.on_click(lambda _e: self.start())
        self.cancel.on_click(lambda _e: self.stop())

    #: option name (state.OPTIONS) -> attribute of its box
    _option_boxes: dict[str, str] = {}

    def option_widgets(self) -> list[Any]:
        """The boxes of the run options (their text goes into the URL)."""
        return [getattr(self, a) for a in self._option_boxes.values()]

    def options(self) -> dict[str, str]:
        """The run options as typed, by their names in the URL."""
        return {k: getattr(self, a).value for k, a in self._option_boxes.items()}

    # to be provided by the views
    def spec(self) -> Any:
        raise NotImplementedError

    def show(self, result: dict[str, Any]) -> None:
        raise NotImplementedError

    def clear(self) -> None:
        raise NotImplementedError

    def _say(self, text: str, kind: str = "info") -> None:
        self.status.object = (f'<div class="run-status {kind}" data-kind="{kind}">'
                              f"{html.escape(text)}</div>")

    def start(self) -> None:
        if self.job is not None:
            return
        try:
            spec = self.spec()
        except ParameterError as exc:
            from vibrosync.explore.inputs import cli_line

            self._say(cli_line(exc), "error")
            return
        if spec is None:
            self._say("fix the inputs marked in red first", "error")
            return
        self.clear()
        self.run.disabled, self.cancel.disabled = True, False
        self.bar.value, self.bar.active = 0, True
        self._say("starting…")
        self.job = self.runner.submit(self.task, spec, self._from_worker)

    def stop(self) -> None:
        if self.job is not None:
            self._say("cancelling…")
            self.runner.cancel(self.job)

    def close(self) -> None:
        """Cancel this view's job (the page went away)."""
        if self.job is not None:
            self.runner.cancel(self.job)

    def _from_worker(self, event: JobEvent) -> None:  # the runner's reader thread
        self.doc.add_next_tick_callback(partial(self._on_event, event))

    def _on_event(self, event: JobEvent) -> None:  # the page's document
        if event.job != self.job:
            return
        if event.kind == "progress":
            if event.fraction is None:
                self.bar.value = -1  # indeterminate: the bar moves
            else:
                self.bar.value = int(1000 * event.fraction)
            self._say(event.text)
            return
        if event.kind in ("queued", "started"):
            self._say(event.text or "running…")
            return
        self.job = None
        self.run.disabled, self.cancel.disabled = False, True
        self.bar.active = False
        if event.kind == "done":
            self.bar.value = 1000
            self.show(event.result)
        elif event.kind == "cancelled":
            self.bar.value = 0
            self._say(event.text or "cancelled", "cancelled")
        elif event.kind == "error":
            self.bar.value = 0
            self._say(event.text, "error")
        else:
            self.bar.value = 0
            self._say("the run failed: " + event.text.strip().splitlines()[-1], "error")


def _download(label: str, filename: str, getter: Callable[[], bytes | None],
              css: str) -> Any:
    def callback() -> Any:
        data = getter()
        return io.BytesIO(data or b"")

    return pn.widgets.FileDownload(callback=callback, filename=filename, label=label,
                                   button_type="light", disabled=True, width=150,
                                   css_classes=[css])


#: The files of a run and of a locking range: (label, file name, key of the result, CSS).
_RUN_FILES = [("NetCDF", "vibrosync-run.nc", "netcdf", "dl-netcdf"),
              ("CSV", "vibrosync-run.csv", "csv", "dl-csv"),
              ("PNG", "vibrosync-run.png", "png", "dl-png"),
              ("summary JSON", "vibrosync-run.json", "summary_json", "dl-json")]
_LOCK_FILES = [("JSON", "vibrosync-lock-range.json", "json", "dl-lock-json"),
               ("CSV", "vibrosync-lock-range.csv", "csv", "dl-lock-csv")]


def _downloads(view: Any, rows: list[tuple[str, str, str, str]]) -> list[Any]:
    """Download buttons (label, file name, key of ``view.result``, CSS class) of a view's
    last result; each reads the result when clicked (nothing before a run)."""
    def getter(key: str) -> Callable[[], bytes | None]:
        return lambda: None if view.result is None else view.result[key]

    return [_download(label, filename, getter(key), css) for label, filename, key, css in rows]


class SimulateView(_JobView):
    """The "Simulate" tab: options, run, the Fig. 8-style panels and the verdict."""

    task = "simulate"
    label = "Simulate"
    _option_boxes = {"t_end": "t_end", "kick": "kick"}

    def __init__(self, runner: JobRunner, inputs: InputsFn, doc: Any,
                 options: dict[str, str]) -> None:
        super().__init__(runner, inputs, doc)
        self.t_end = pn.widgets.TextInput(name="run length --t-end (s)", value=options["t_end"],
                                          width=150, css_classes=["opt-t_end"])
        self.kick = pn.widgets.TextInput(name="kicks --kick TIME:DPHI (s:rad)",
                                         value=options["kick"], width=230,
                                         placeholder="20:pi/2 when the run is > 20 s",
                                         css_classes=["opt-kick"])
        self.result: dict[str, Any] | None = None
        self.verdict = html_pane("", css_classes=["sim-verdict"],
                                    sizing_mode="stretch_width")
        self.summary = html_pane("", sizing_mode="stretch_width", css_classes=["sim-summary"])
        self.image = pn.pane.PNG(None, sizing_mode="stretch_width", max_width=1600,
                                 css_classes=["sim-figure"])
        self.downloads = _downloads(self, _RUN_FILES)
        caption = html_pane(
            "<p class='caption'>Fig. 8-style panels of the run (Section 7): (a) x and (b) y "
            "displacements of the VB and the IB with the last periods enlarged, (c) θ = 3φ1 − "
            "φ2 mod 2π with the closed-form stable θ of both conventions, (d) VB and (e) IB "
            "centroid paths, (f) rotor speeds. The verdict reads the run's summary as "
            "<code>vibrosync simulate</code> does (locked: θ drifts by less than 5e-4 rad/s; "
            "with a kick, <i>returned</i>: locked again within 0.05 rad).</p>",
            sizing_mode="stretch_width")
        self.panel = pn.Column(
            pn.Row(self.t_end, self.kick, sizing_mode="stretch_width"),
            pn.Row(self.run, self.cancel, self.bar, sizing_mode="stretch_width"),
            self.status, self.verdict,
            pn.Row(*self.downloads, sizing_mode="stretch_width"),
            self.image, caption, self.summary,
            sizing_mode="stretch_width", name="Simulate",
        )

    def spec(self) -> SimulationSpec | None:
        params, motors, kind, title = self.inputs()
        if params is None:
            return None
        t_end = parse_t_end(self.t_end.value)
        kicks = parse_kicks(self.kick.value, t_end)
        return SimulationSpec(params=params, motor_kind=kind, motors=dict(motors),
                              t_end=t_end, kicks=kicks, title=title)

    def clear(self) -> None:
        self.result = None
        self.verdict.object = ""
        for d in self.downloads:
            d.disabled = True

    def show(self, result: dict[str, Any]) -> None:
        self.result = result
        state = html.escape(str(result["state"]))
        ok = result["status"] == "ok" and state in ("ok", "locked")
        self.verdict.object = (
            f'<div class="verdict {"good" if ok else "bad"}" data-state="{state}" '
            f'data-status="{html.escape(result["status"])}"><b>Verdict: {state}</b> — '
            f"{html.escape(result['verdict'])}</div>")
        self._say(f"finished in {result['wall_s']:.2f} s of simulator time", "done")
        self.image.object = result["png"]
        s = result["summary"]
        rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>"
                       for k, v in s.items() if k not in ("motors", "warnings"))
        motors = "".join(
            f"<tr><td>motor{i + 1}</td><td>{html.escape(', '.join(f'{k}={_fmt(v)}' for k, v in m.items()))}</td></tr>"  # noqa: E501
            for i, m in enumerate(s.get("motors", [])))
        notes = "".join(f"<li>warning: {html.escape(w)}</li>" for w in s.get("warnings", []))
        self.summary.object = (f"<details><summary>summary (as <code>vibrosync simulate "
                               f"--json</code>)</summary><table class='numbers'>{rows}{motors}"
                               f"</table><ul>{notes}</ul></details>")
        for d in self.downloads:
            d.disabled = False


class LockRangeView(_JobView):
    """The "Lock range" tab: the locking range of a motor parameter and the Adler fit."""

    task = "lock-range"
    label = "Lock range"
    _option_boxes = {"lock_param": "param_", "lock_t_end": "t_end",
                     "lock_window": "window", "lock_tolerance": "tolerance"}

    def __init__(self, runner: JobRunner, inputs: InputsFn, doc: Any,
                 options: dict[str, str]) -> None:
        super().__init__(runner, inputs, doc)
        self.param_ = pn.widgets.TextInput(name="detuned --param", value=options["lock_param"],
                                           width=170, css_classes=["opt-lock_param"],
                                           placeholder="f2, f1 or motorN.FIELD")
        self.t_end = pn.widgets.TextInput(name="run per probe --t-end (s)",
                                          value=options["lock_t_end"], width=150,
                                          css_classes=["opt-lock_t_end"])
        self.window = pn.widgets.TextInput(name="lock window --window (s)",
                                           value=options["lock_window"], width=150,
                                           css_classes=["opt-lock_window"])
        self.tolerance = pn.widgets.TextInput(name="edge --tolerance",
                                              value=options["lock_tolerance"], width=150,
                                              placeholder="step/32",
                                              css_classes=["opt-lock_tolerance"])
        self.result: dict[str, Any] | None = None
        self.live = plots.lock_range_figure()
        self.table = html_pane("", sizing_mode="stretch_width", css_classes=["lock-result"])
        self.downloads = _downloads(self, _LOCK_FILES)
        caption = html_pane(
            "<p class='caption'>Each probe is a full simulation of --t-end seconds without "
            "a kick, judged locked on its last --window seconds (θ bounded); the edges are "
            "bracketed and bisected, and the locked θ is fitted with the phase-locking law "
            "θ = θc − arcsin((δ − c)/h), as <code>vibrosync lock-range</code> does. The "
            "motor data and model are those of the Simulate tab. Save the figure as PNG with "
            "its toolbar.</p>", sizing_mode="stretch_width")
        self.panel = pn.Column(
            pn.Row(self.param_, self.t_end, self.window, self.tolerance,
                   sizing_mode="stretch_width"),
            pn.Row(self.run, self.cancel, self.bar, sizing_mode="stretch_width"),
            self.status, self.table, pn.Row(*self.downloads),
            pn.pane.Bokeh(self.live.figure, sizing_mode="stretch_width"), caption,
            sizing_mode="stretch_width", name="Lock range",
        )

    def spec(self) -> LockRangeSpec | None:
        params, motors, kind, title = self.inputs()
        if params is None:
            return None
        name = self.param_.value.strip() or "f2"
        t_end = parse_t_end(self.t_end.value)
        window = _number(self.window.value, "--window", "s")
        if not (math.isfinite(window) and 0 < window < t_end):
            raise CliError(f"--window = {window!r}: must be in (0, --t-end = {t_end!r}) "
                           "(unit: s)")
        tolerance = None
        if self.tolerance.value.strip():
            tolerance = _number(self.tolerance.value, "--tolerance", "")
            if not (math.isfinite(tolerance) and tolerance > 0):
                raise CliError(f"--tolerance = {tolerance!r}: must be finite and > 0 (unit "
                               f"of --param {name})")
        if kind == "ideal":
            raise CliError("--motor ideal: ideal drives cannot be detuned into or out of "
                           "lock")
        return LockRangeSpec(params=params, motor_kind=kind, motors=dict(motors),
                             parameter=name, t_end=t_end, window=window,
                             tolerance=tolerance, title=title)

    def clear(self) -> None:
        self.result = None
        self.table.object = ""
        self.live.update(None)
        for d in self.downloads:
            d.disabled = True

    def show(self, result: dict[str, Any]) -> None:
        self.result = result
        r = result["result"]
        name = self.param_.value.strip() or "f2"
        unit = "Hz" if name in ("f1", "f2") else "unit of the field"
        rows = [("locked from", r["locked_min"], unit), ("locked to", r["locked_max"], unit),
                ("centre c (Adler fit)", r["center"], unit),
                ("half width h", r["half_width"], unit),
                ("θ at the centre θc", r["theta_center"], "rad"),
                ("fit rms", r["fit_rms"], "rad"), ("probes", result["probes"], "")]
        body = "".join(f"<tr><td>{k}</td><td class='v' data-q='{k}'>{_fmt(v)}</td>"
                       f"<td>{u}</td></tr>" for k, v, u in rows)
        self.table.object = f"<table class='numbers'>{body}</table>"
        self.live.update(r, result["fit_curve"], f"{name} ({unit})")
        self._say(f"{result['probes']} probes", "done")
        for d in self.downloads:
            d.disabled = False
