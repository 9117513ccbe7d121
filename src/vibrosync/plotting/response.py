"""Figures of the steady-state response: Fig. 2 (absorption map), Fig. 3 (amplitude-frequency
curves), Fig. 4 (time response), Fig. 5 (VB trajectory) of Hou et al. 2025 (Section 6.1-6.2,
Eq. 10, 15) (layer 7, plotting).

Each function draws the precomputed arrays it is given, keyed by convention name and a21
(see :mod:`vibrosync.plotting`); it computes nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib import colors

from vibrosync.plotting.common import axes_grid, grid_map
from vibrosync.plotting.style import CONVENTION_STYLES, a21_color

__all__ = [
    "fig2_absorption_map",
    "fig3_amplitude_frequency",
    "fig4_time_response",
    "fig5_trajectory",
]


# ---------------------------------------------------------------------- Fig. 2


def fig2_absorption_map(
    wm: np.ndarray,
    ky1: np.ndarray,
    zeta: Mapping[str, Mapping[float, np.ndarray]],
    *,
    operating_point: tuple[float, float] | None = None,
    zones: Mapping[float, Mapping[str, tuple[float, float]]] | None = None,
    vmin: float = 0.05,
    vmax: float = 30.0,
    contours: Sequence[float] = (1.0, 3.0),
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 2: the absorption coefficient zeta = Y1/Y2 (Eq. 15) over (omega_m, ky1).

    Parameters
    ----------
    wm, ky1 : 1-D arrays
        Grid axes: fundamental speed omega_m [rad/s] (horizontal) and VB-IB stiffness ky1
        [N/m] (vertical).
    zeta : mapping convention -> mapping a21 -> array (len(ky1), len(wm))
        Precomputed zeta.  One row of panels per convention, one column per a21.
    operating_point : (omega_m, ky1), optional
        Marked with a star (Section 6.1: 49.23 rad/s, 1.235e6 N/m).
    zones : mapping a21 -> mapping zone name -> (omega_m, ky1), optional
        A point on the crest of each absorption zone found in the a21 panels
        (``"low-frequency"``, ``"high-frequency"``, Section 6.1), labelled with an arrow.
    vmin, vmax : float
        Limits of the logarithmic colour scale; values outside are clipped.
    contours : sequence of float
        zeta levels drawn as labelled contour lines (1: absorption starts; 3: the paper's
        'VB amplitude more than three times the IB amplitude').

    The colour scale is logarithmic and clipped to [vmin, vmax] so that both the
    absorption crests (zeta >> 1) and the amplifying region (zeta < 1) stay readable.
    """
    convs = list(zeta)
    a21s = list(zeta[convs[0]])
    fig, axes = axes_grid(axes, len(convs), len(a21s), (4.2 * len(a21s), 3.6 * len(convs) + 0.4))
    norm = colors.LogNorm(vmin=vmin, vmax=vmax, clip=True)
    out: dict[str, Any] = {"figure": fig, "axes": axes, "meshes": [], "markers": [], "zones": [],
                           "contours": []}
    ky_scale = 1e6
    for i, conv in enumerate(convs):
        for j, a21 in enumerate(a21s):
            ax = axes[i, j]
            z = np.asarray(zeta[conv][a21], dtype=float)
            z = np.where(np.isfinite(z) & (z > 0), z, np.nan)
            mesh = grid_map(ax, wm, np.asarray(ky1) / ky_scale, z, norm=norm, cmap="inferno")
            out["meshes"].append(mesh)
            if contours:
                with np.errstate(invalid="ignore"):
                    cs = ax.contour(wm, np.asarray(ky1) / ky_scale, z, levels=list(contours),
                                    colors=["0.85", "cyan"][: len(contours)],
                                    linewidths=0.8)
                ax.clabel(cs, fmt=lambda v: f"ζ={v:g}", fontsize=7)
                out["contours"].append(cs)
            span = float(wm[-1] - wm[0])
            for k, (zone, (zw, zk)) in enumerate(((zones or {}).get(a21) or {}).items()):
                # low-frequency zone: label to the right of its crest, high: to the left
                k = 0 if zone.startswith("low") else 1
                dx = 0.10 * span if k == 0 else -0.38 * span
                ann = ax.annotate(
                    f"{zone}\nabsorption zone", xy=(zw, zk / ky_scale),
                    xytext=(zw + dx, zk / ky_scale * (0.80 if k == 0 else 1.12)),
                    color="white", fontsize=8, ha="left", va="center",
                    arrowprops={"arrowstyle": "->", "color": "white", "lw": 1.0},
                )
                out["zones"].append(ann)
            if operating_point is not None:
                (star,) = ax.plot(
                    operating_point[0], operating_point[1] / ky_scale, marker="*",
                    markersize=13, color="white", markeredgecolor="black", linestyle="none",
                    label=f"operating point ({operating_point[0]:g} rad/s, "
                    f"{operating_point[1]:.4g} N/m)",
                )
                out["markers"].append(star)
            ax.set_xlabel("fundamental speed ωm (rad/s)")
            ax.set_ylabel("ky1 (10⁶ N/m)")
            ax.set_title(f"({'abc'[j] if j < 3 else j}) a21 = {a21:g}, {conv} convention")
            ax.grid(False)
            if i == 0 and j == 0:
                ax.legend(loc="lower right", fontsize=7, framealpha=0.8)
    cb = fig.colorbar(out["meshes"][0], ax=axes, shrink=0.9, extend="both")
    cb.set_label("ζ = Y1/Y2 (1), log scale, clipped")
    out["colorbar"] = cb
    fig.suptitle("Fig. 2 — vibration absorption coefficient ζ versus ky1 and ωm")
    return out


# ---------------------------------------------------------------------- Fig. 3


def fig3_amplitude_frequency(
    omega: np.ndarray,
    amplitudes: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    *,
    poles: Sequence[float] = (),
    pole_labels: Sequence[str] = ("ωh1", "ωn1", "ωh2", "ωn2"),
    operating_speed: float | None = None,
    ylim: tuple[float, float] | None = None,
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 3: Y1 and Y2 (Section 4.2) versus the excitation frequency, log scale.

    ``amplitudes[convention][a21] = (Y1, Y2)`` in metres over ``omega`` [rad/s];
    ``poles`` (rad/s) are marked with dotted vertical lines (Section 6.1: 5.9, 17.7, 61.9,
    185.8 rad/s); one panel per a21, conventions overlaid (paper solid, consistent dashed).
    """
    convs = list(amplitudes)
    a21s = list(amplitudes[convs[0]])
    fig, axes = axes_grid(axes, 1, len(a21s), (4.4 * len(a21s), 3.8))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "poles": []}
    omega = np.asarray(omega, dtype=float)
    for j, a21 in enumerate(a21s):
        ax = axes[0, j]
        for conv in convs:
            y1, y2 = amplitudes[conv][a21]
            st = CONVENTION_STYLES.get(conv, {})
            for yv, name, c in ((y1, "Y1 (VB)", "tab:red"), (y2, "Y2 (IB)", "tab:blue")):
                yv = np.where(np.isfinite(yv) & (np.asarray(yv) > 0), yv, np.nan) * 1e3
                (ln,) = ax.plot(omega, yv, color=c, label=f"{name}, {conv}", **st)
                out["lines"].append(ln)
        for k, w in enumerate(poles):
            vl = ax.axvline(w, color="0.3", linestyle=":", linewidth=1.0)
            lab = pole_labels[k] if k < len(pole_labels) else f"pole {k + 1}"
            ax.annotate(
                f"{lab}\n{w:.1f}", xy=(w, 1.0 if k % 2 == 0 else 0.86),
                xycoords=("data", "axes fraction"),
                xytext=(2, -2), textcoords="offset points", ha="left", va="top", fontsize=7,
            )
            out["poles"].append(vl)
        if operating_speed is not None:
            out["poles"].append(
                ax.axvline(operating_speed, color="tab:green", linewidth=1.0, alpha=0.7)
            )
        ax.set_yscale("log")
        if ylim is not None:
            ax.set_ylim(ylim[0] * 1e3, ylim[1] * 1e3)
        ax.set_xlim(omega.min(), omega.max())
        ax.set_xlabel("excitation frequency ω (rad/s)")
        ax.set_ylabel("amplitude (mm)")
        ax.set_title(f"({'abc'[j] if j < 3 else j}) a21 = {a21:g}")
        if j == 0:
            ax.legend(loc="lower left", fontsize=7, ncol=2)
    fig.suptitle(
        "Fig. 3 — y amplitudes Y1 (VB), Y2 (IB) versus excitation frequency; dotted: poles"
        + (f"; green: ωm = {operating_speed:g} rad/s" if operating_speed is not None else "")
    )
    return out


# ---------------------------------------------------------------------- Fig. 4


def fig4_time_response(
    t: np.ndarray,
    responses: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    *,
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 4: y1(t), y2(t) of the steady state (Eq. 10, both phases zero).

    ``responses[convention][a21] = (y1, y2)`` in metres sampled at ``t`` [s]; one panel
    per a21, conventions overlaid (paper solid, consistent dashed).
    """
    convs = list(responses)
    a21s = list(responses[convs[0]])
    fig, axes = axes_grid(axes, 1, len(a21s), (4.4 * len(a21s), 3.5))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": []}
    for j, a21 in enumerate(a21s):
        ax = axes[0, j]
        for conv in convs:
            y1, y2 = responses[conv][a21]
            st = CONVENTION_STYLES.get(conv, {})
            (l1,) = ax.plot(t, np.asarray(y1) * 1e3, color="tab:red", label=f"y1 VB, {conv}", **st)
            (l2,) = ax.plot(t, np.asarray(y2) * 1e3, color="tab:blue", label=f"y2 IB, {conv}", **st)
            out["lines"] += [l1, l2]
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("y displacement (mm)")
        ax.set_title(f"({'abc'[j] if j < 3 else j}) a21 = {a21:g}")
        ax.set_xlim(float(np.min(t)), float(np.max(t)))
        if j == 0:
            ax.legend(loc="lower left", fontsize=7, ncol=2)
    fig.suptitle("Fig. 4 — steady-state y response of VB and IB (Eq. 10, phases zero)")
    return out


# ---------------------------------------------------------------------- Fig. 5


def fig5_trajectory(
    trajectories: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    tsr: Mapping[str, Mapping[float, float]] | None = None,
    *,
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 5: the VB centroid path (x1, y1) over one period, with its TSR printed.

    ``trajectories[convention][a21] = (x1, y1)`` in metres; ``tsr[convention][a21]`` the
    trajectory size ratio (defined in :func:`vibrosync.theory.response.trajectory_size_ratio`).
    """
    convs = list(trajectories)
    a21s = list(trajectories[convs[0]])
    fig, axes = axes_grid(axes, 1, len(a21s), (4.0 * len(a21s), 4.0))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "texts": []}
    for j, a21 in enumerate(a21s):
        ax = axes[0, j]
        lines = []
        for conv in convs:
            x, y = trajectories[conv][a21]
            st = CONVENTION_STYLES.get(conv, {})
            (ln,) = ax.plot(
                np.asarray(x) * 1e3, np.asarray(y) * 1e3,
                color=a21_color(a21, j) if conv == convs[0] else "black", label=conv, **st,
            )
            out["lines"].append(ln)
            lines.append(ln)
            # mark the start of the period (tau = 0) to show the sense of travel
            ax.plot(np.asarray(x)[0] * 1e3, np.asarray(y)[0] * 1e3, "o", color="0.2", ms=3)
        if tsr is not None:
            txt = "\n".join(
                f"TSR {conv}: {float(tsr[conv][a21]):.4f}" for conv in convs if conv in tsr
            )
            out["texts"].append(
                ax.text(0.03, 0.97, txt, transform=ax.transAxes, va="top", fontsize=8,
                        bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"})
            )
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x1 (mm)")
        ax.set_ylabel("y1 (mm)")
        ax.set_title(f"({'abc'[j] if j < 3 else j}) a21 = {a21:g}")
        ax.legend(loc="lower right", fontsize=7)
    fig.suptitle("Fig. 5 — VB centroid trajectory over one fundamental period")
    return out
