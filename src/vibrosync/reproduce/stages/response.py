"""Stages "fig2", "fig3", "fig4_5": the steady-state response of Section 6.1-6.2.

* :func:`fig2` -- the absorption coefficient zeta = Y1/Y2 (Eq. 15) over (ky1, wm) for the
  three a21 of Fig. 2, its crests (:func:`vibrosync.theory.searches.absorption_crests`) and
  zeta at the operating point (the Abstract's "more than three times").
* :func:`fig3` -- Y1, Y2 against the excitation frequency (Fig. 3) with the poles.
* :func:`fig4_5` -- y1, y2 over two periods (Eq. 10, Fig. 4) and the VB path with its
  trajectory size ratio (Fig. 5, Section 6.2: "TSR increases with a21").

Each receives the :class:`~vibrosync.reproduce.settings.Settings` and returns a
:class:`~vibrosync.reproduce.stages.base.StageOutput` (quantities and figures).  The x and
y chains do not depend on the convention; both are computed and drawn to show it.
"""

from __future__ import annotations

import numpy as np

from vibrosync import plotting
from vibrosync._numeric import TWO_PI
from vibrosync.reproduce import paper
from vibrosync.reproduce.comparison import Quantity, make_quantity
from vibrosync.reproduce.settings import CONVENTIONS, Settings
from vibrosync.reproduce.stages.base import FigureOut, StageOutput, scalar
from vibrosync.theory import response
from vibrosync.theory.params import preset
from vibrosync.theory.searches import absorption_crests

__all__ = ["fig2", "fig3", "fig4_5"]

TITLES = {
    "fig2": "Fig. 2: absorption coefficient map",
    "fig3": "Fig. 3: amplitude-frequency curves",
    "fig4_5": "Figs. 4-5: steady-state response and VB trajectory",
}

A21 = paper.A21_PANELS


def fig2(cfg: Settings) -> StageOutput:
    wm = np.linspace(*cfg.wm_range, cfg.n_wm)
    ky1 = np.linspace(0.0, paper.KY1_MAX, cfg.n_ky1)
    base = preset("table1")
    zeta: dict[str, dict[float, np.ndarray]] = {}
    for conv in CONVENTIONS:
        zeta[conv] = {}
        for a21 in A21:
            q = base.replace(a21=a21).grid(ky1=ky1, wm=wm)
            zeta[conv][a21] = response.absorption_coefficient(q, convention=conv)
    diff = max(float(np.nanmax(np.abs(zeta["paper"][a] - zeta["consistent"][a])))
               for a in A21)
    # crests per a21 (the high-frequency one fades as a21 grows, Section 6.1)
    ref = absorption_crests(wm, ky1, zeta["paper"][A21[0]])
    zones = {a21: absorption_crests(wm, ky1, zeta["paper"][a21], reference=ref)
             for a21 in A21}
    ws, ks = paper.OPERATING_SPEED, paper.OPERATING_KY1
    drawn = plotting.fig2_absorption_map(wm, ky1, zeta, operating_point=(ws.value, ks.value),
                                        zones=zones)
    # zeta at the operating point (Fig. 2c; the Abstract: 'the amplitude of the vibration
    # body can exceed three times that of the isolation body')
    qs: list[Quantity] = []
    for conv in CONVENTIONS:
        for a21 in A21:
            z = scalar(response.amplitudes(base.replace(a21=a21), convention=conv).zeta)
            key = f"zeta_operating_point_a21_{a21:g}_{conv}"
            lab = f"zeta = Y1/Y2 at ({ks.text} N/m, {ws.text} rad/s), a21 = {a21:g}"
            src = "response.amplitudes(table1).zeta (Eq. 15)"
            if a21 == 1.0:
                qs.append(make_quantity(key, lab + f" (claim: {paper.ZETA_CLAIM.text})", z,
                                        paper.ZETA_CLAIM.value, "1", src, conv, relation=">",
                                        paper_text=paper.ZETA_CLAIM.text))
            else:
                qs.append(make_quantity(key, lab, z, None, "1", src, conv))
    notes = [
        f"{len(ky1)} x {len(wm)} grid per panel, 6 panels.",
        f"Largest |zeta(paper) - zeta(consistent)| over all panels: {diff:.3g} (zeta uses "
        "only the y chain, where the two conventions agree).",
    ]
    for a21, zz in zones.items():
        found = ", ".join(f"{nm} at wm = {w:.1f} rad/s" for nm, (w, _k) in zz.items())
        k_row = next(iter(zz.values()))[1] if zz else float("nan")
        notes.append(f"a21 = {a21:g}: crests on the row ky1 = {k_row:.3g} N/m: "
                     f"{found or 'none found'} (paper convention map).")
    fig = FigureOut(
        drawn["figure"], "fig2_absorption_map", "Fig. 2 — absorption coefficient ζ(ky1, ωm)",
        "ζ = Y1/Y2 (Eq. 15) over ωm and ky1 for a21 = 0.4, 0.6, 1 (paper Fig. 2a-c); top row "
        "paper convention, bottom row consistent; log colour scale clipped to [0.05, 30]; "
        f"contours ζ = 1 and ζ = 3; star: operating point ({ws.text} rad/s, {ks.text} N/m).",
        tuple(notes))
    return StageOutput(quantities=tuple(qs), figures=(fig,))


def fig3(cfg: Settings) -> StageOutput:
    omega = np.linspace(*cfg.omega_range, cfg.n_omega)
    base = preset("table1")
    curves: dict[str, dict[float, tuple[np.ndarray, np.ndarray]]] = {}
    for conv in CONVENTIONS:
        curves[conv] = {}
        for a21 in A21:
            am = response.amplitude_curve(base.replace(a21=a21), omega, convention=conv)
            curves[conv][a21] = (np.asarray(am.Y1), np.asarray(am.Y2))
    pl = np.asarray(response.poles(base, "y"), dtype=float)
    shifts = [float(np.max(np.abs(np.asarray(response.poles(base.replace(a21=a), "y")) - pl)))
              for a in A21]
    ws = paper.OPERATING_SPEED
    drawn = plotting.fig3_amplitude_frequency(omega, curves, poles=pl, operating_speed=ws.value,
                                             ylim=(1e-4, 1e-1))
    printed = ", ".join(p.text for _name, p in paper.POLES_Y)
    fig = FigureOut(
        drawn["figure"], "fig3_amplitude_frequency", "Fig. 3 — y amplitudes versus frequency",
        "Y1 (VB) and Y2 (IB), the peaks of |y| over a period with both phases zero, versus "
        "the excitation frequency for a21 = 0.4, 0.6, 1 (paper Fig. 3a-c); dotted lines: the "
        f"poles ωh1 = ωn1/3, ωn1, ωh2 = ωn2/3, ωn2; green: ωm = {ws.text} rad/s.",
        (f"Poles: {', '.join(f'{w:.4f}' for w in pl)} rad/s (paper: {printed}); "
         f"they do not move with a21 (largest shift {max(shifts):.1e} rad/s), as the paper "
         "says.",
         "Paper and consistent conventions coincide (y chain only)."))
    return StageOutput(figures=(fig,))


def fig4_5(cfg: Settings) -> StageOutput:
    base = preset("table1")
    periods = 2
    resp: dict[str, dict[float, tuple[np.ndarray, np.ndarray]]] = {}
    traj: dict[str, dict[float, tuple[np.ndarray, np.ndarray]]] = {}
    tsr: dict[str, dict[float, float]] = {}
    t_plot = None
    qs: list[Quantity] = []
    for conv in CONVENTIONS:
        resp[conv], traj[conv], tsr[conv] = {}, {}, {}
        for a21 in A21:
            p = base.replace(a21=a21)
            ss = response.steady_state(p, convention=conv, num=cfg.n_period)
            tau = np.asarray(ss["tau"].values, dtype=float)
            y1 = np.asarray(ss["y1"].values, dtype=float)
            y2 = np.asarray(ss["y2"].values, dtype=float)
            # repeat the computed period (drop a duplicated end point if tau reaches 2 pi)
            if np.isclose(tau[-1] - tau[0], TWO_PI):
                tau, y1, y2 = tau[:-1], y1[:-1], y2[:-1]
            t_one = tau / p.wm
            T = TWO_PI / p.wm
            t_plot = np.concatenate([t_one + k * T for k in range(periods)])
            resp[conv][a21] = (np.tile(y1, periods), np.tile(y2, periods))
            tr = response.trajectory(p, 1, convention=conv, num=cfg.n_period)
            traj[conv][a21] = (np.asarray(tr["x"].values), np.asarray(tr["y"].values))
            tsr[conv][a21] = scalar(response.trajectory_size_ratio(p, 1, convention=conv))
            qs.append(make_quantity(
                f"tsr_vb_a21_{a21:g}_{conv}", f"TSR of the VB path, a21 = {a21:g} (Fig. 5)",
                tsr[conv][a21], None, "1", "response.trajectory_size_ratio(table1, body=1)",
                conv, note="the paper prints no TSR value; it says TSR grows with a21"))
            if a21 == 1.0:
                am = response.amplitudes(p, convention=conv)
                qs.append(make_quantity(f"Y1_operating_point_{conv}", "Y1 at the operating "
                                        "point, a21 = 1", scalar(am.Y1), None, "m",
                                        "response.amplitudes(table1).Y1", conv))
                qs.append(make_quantity(f"Y2_operating_point_{conv}", "Y2 at the operating "
                                        "point, a21 = 1", scalar(am.Y2), None, "m",
                                        "response.amplitudes(table1).Y2", conv))
    grows = {conv: bool(np.all(np.diff([tsr[conv][a] for a in A21]) > 0))
             for conv in CONVENTIONS}
    qs.append(make_quantity(
        "tsr_grows_with_a21", "TSR increases with a21 (Section 6.2 claim; 1 = yes)",
        1.0 if grows["paper"] else 0.0, 0.5, "1", "response.trajectory_size_ratio", "paper",
        relation=">", paper_text="increases",
        note="" if grows["paper"] else "our TSR does not increase monotonically with a21"))
    out4 = plotting.fig4_time_response(t_plot, resp)
    out5 = plotting.fig5_trajectory(traj, tsr)
    period = TWO_PI / paper.OPERATING_SPEED.value
    figs = (
        FigureOut(
            out4["figure"], "fig4_time_response", "Fig. 4 — steady-state y response",
            "y1 (VB) and y2 (IB) of Eq. 10 with both phases zero over two fundamental periods "
            f"(2π/ωm = {period:.3f} s) for a21 = 0.4, 0.6, 1 (paper Fig. 4a-c). Three crests "
            "per period, two heights.",
            ("Paper and consistent conventions coincide (y chain only): dashed lies on "
             "solid.",)),
        FigureOut(
            out5["figure"], "fig5_trajectory", "Fig. 5 — VB centroid trajectory",
            "Path (x1, y1) of the VB centroid over one period, phases zero, a21 = 0.4, 0.6, 1 "
            "(paper Fig. 5a-c), with the trajectory size ratio TSR (largest sub-loop "
            "diameter / diameter of the whole path; definition in "
            "response.trajectory_size_ratio). The dot marks τ = 0.",
            ("TSR: " + ", ".join(f"a21 = {a:g}: {tsr['paper'][a]:.4f}" for a in A21)
             + ("; increases with a21 as the paper says." if grows["paper"]
                else "; does NOT increase monotonically with a21."),)),
    )
    return StageOutput(quantities=tuple(qs), figures=figs)
