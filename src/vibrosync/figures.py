"""One drawing function per figure of Hou et al., *Machines* 2025, 13, 534.

The functions here draw; they never compute physics.  Every input is a result already
computed by the library (``response``, ``synchronization``, ``simulation``) and passed in
as arrays or mappings of arrays; :mod:`vibrosync.report` does that wiring.

Each function takes ``axes=`` (an array of Matplotlib axes of the documented shape) or
creates its own :class:`matplotlib.figure.Figure` (no pyplot, so no global state and no
GUI backend is touched) and returns a ``dict`` of the artists it made, always with the
keys ``"figure"`` and ``"axes"``.

Theory figures take results keyed by convention name (``"paper"``, ``"consistent"``, see
:mod:`vibrosync.theory.conventions`) so that both readings of the paper's formulas are drawn
side by side (maps) or overlaid (curves: paper solid, consistent dashed).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib import colors
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from vibrosync.errors import ParameterError

__all__ = [
    "CONVENTION_LABELS",
    "CONVENTION_STYLES",
    "style",
    "fig2_absorption_map",
    "fig3_amplitude_frequency",
    "fig4_time_response",
    "fig5_trajectory",
    "fig6_h1_sign",
    "fig7_stable_phase",
    "fig7_theory_vs_averaging",
    "simulation_figure",
    "kick_return_figure",
    "verdict_maps",
    "plot_sweep",
    "save",
]

#: How each convention is named in legends and titles.
CONVENTION_LABELS: dict[str, str] = {
    "paper": "paper convention (M1/M2 in psi, arctan)",
    "consistent": "consistent convention (J1/J2 in psi, atan2)",
}

#: Line styles of the conventions in overlaid curves.
CONVENTION_STYLES: dict[str, dict[str, Any]] = {
    "paper": {"linestyle": "-", "linewidth": 1.6},
    "consistent": {"linestyle": "--", "linewidth": 1.4},
}

#: Matplotlib settings used for every figure (readable at 100 % zoom in a report).
STYLE: dict[str, Any] = {
    "font.size": 10,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "legend.fontsize": 8,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "figure.titlesize": 12,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "savefig.dpi": 130,
    "svg.fonttype": "none",
}

_PI_TICKS = (0.0, np.pi / 2, np.pi, 3 * np.pi / 2, 2 * np.pi)
_PI_LABELS = ("0", "π/2", "π", "3π/2", "2π")
_A21_COLORS = {0.4: "tab:blue", 0.6: "tab:orange", 1.0: "tab:green"}


def style() -> Any:
    """A context manager applying :data:`STYLE` (``with figures.style(): ...``)."""
    import matplotlib as mpl

    return mpl.rc_context(STYLE)


def save(fig: Figure, stem: str | Any, formats: Sequence[str] = ("png", "svg")) -> list[Any]:
    """Write ``fig`` as ``stem.png`` and ``stem.svg``; return the paths written."""
    from pathlib import Path

    from vibrosync._io import atomic_write_with, output_error

    stem = Path(stem)
    try:
        stem.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise output_error("figure folder", stem.parent, exc) from None
    out = []
    for fmt in formats:
        path = stem.with_suffix("." + fmt)
        # the figures use constrained layout, so no second "tight" layout pass is needed;
        # written to a temporary file and renamed, so a failure leaves no partial image
        atomic_write_with(
            path, lambda fh, fmt=fmt: fig.savefig(fh, format=fmt), what=f"{fmt} figure"
        )
        out.append(path)
    return out


# ---------------------------------------------------------------------- helpers


def _axes(axes: Any, nrows: int, ncols: int, figsize: tuple[float, float]) -> tuple[Figure, Any]:
    if axes is None:
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=False)
        return fig, axes
    axes = np.asarray(axes, dtype=object).reshape(nrows, ncols)
    return axes.flat[0].figure, axes


def _color(a21: float, i: int) -> str:
    for key, c in _A21_COLORS.items():
        if abs(float(a21) - key) < 1e-9:
            return c
    return f"C{i}"


def _pi_axis(ax: Any, axis: str = "y") -> None:
    if axis == "y":
        ax.set_ylim(0, 2 * np.pi)
        ax.set_yticks(_PI_TICKS, _PI_LABELS)
    else:
        ax.set_xlim(0, 2 * np.pi)
        ax.set_xticks(_PI_TICKS, _PI_LABELS)


def _break_jumps(y: np.ndarray, jump: float = 1.0) -> np.ndarray:
    """Insert NaN where consecutive samples jump by more than ``jump`` (no vertical lines)."""
    y = np.asarray(y, dtype=float).copy()
    if y.size > 1:
        big = np.abs(np.diff(y)) > jump
        y[1:][big] = np.nan
    return y


def _fmt_pi(value: float) -> str:
    return f"{value:.4g}"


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
    fig, axes = _axes(axes, len(convs), len(a21s), (4.2 * len(a21s), 3.6 * len(convs) + 0.4))
    norm = colors.LogNorm(vmin=vmin, vmax=vmax, clip=True)
    out: dict[str, Any] = {"figure": fig, "axes": axes, "meshes": [], "markers": [], "zones": [],
                           "contours": []}
    ky_scale = 1e6
    for i, conv in enumerate(convs):
        for j, a21 in enumerate(a21s):
            ax = axes[i, j]
            z = np.asarray(zeta[conv][a21], dtype=float)
            z = np.where(np.isfinite(z) & (z > 0), z, np.nan)
            mesh = ax.pcolormesh(
                wm, np.asarray(ky1) / ky_scale, z, norm=norm, cmap="inferno",
                shading="auto", rasterized=True,
            )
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
    fig, axes = _axes(axes, 1, len(a21s), (4.4 * len(a21s), 3.8))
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
    fig, axes = _axes(axes, 1, len(a21s), (4.4 * len(a21s), 3.5))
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
    fig, axes = _axes(axes, 1, len(a21s), (4.0 * len(a21s), 4.0))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "texts": []}
    for j, a21 in enumerate(a21s):
        ax = axes[0, j]
        lines = []
        for conv in convs:
            x, y = trajectories[conv][a21]
            st = CONVENTION_STYLES.get(conv, {})
            (ln,) = ax.plot(
                np.asarray(x) * 1e3, np.asarray(y) * 1e3, color=_color(a21, j) if conv == convs[0]
                else "black", label=conv, **st,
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


# ---------------------------------------------------------------------- Fig. 6


def fig6_h1_sign(
    kpsi1: np.ndarray,
    kpsi2: np.ndarray,
    h1: Mapping[str, Mapping[float, np.ndarray]],
    *,
    claim_kpsi1: float | None = 7.2e4,
    thresholds: Mapping[str, Mapping[float, float | None]] | None = None,
    points: Mapping[str, tuple[float, float]] | None = None,
    points_on: float | None = 90.0,
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 6: sign of the stability coefficient H1 (Eq. 26) over (kpsi1, kpsi2).

    ``h1[convention][M2]`` is an array (len(kpsi2), len(kpsi1)).  Black: H1 < 0, blue:
    H1 > 0 (the paper's colours).  ``claim_kpsi1`` draws the paper's claim line
    (Section 6.3: H1 < 0 for every kpsi1 > 7.2e4); ``thresholds[conv][M2]`` our computed
    threshold (None: no such kpsi1 in range); ``points`` named (kpsi1, kpsi2) marks drawn
    on the panel with ``M2 == points_on``.
    """
    convs = list(h1)
    m2s = list(h1[convs[0]])
    fig, axes = _axes(axes, len(convs), len(m2s), (4.0 * len(m2s), 3.5 * len(convs) + 0.5))
    cmap = colors.ListedColormap(["black", "0.6", "tab:blue"])
    norm = colors.BoundaryNorm([-1.5, -0.5, 0.5, 1.5], cmap.N)
    out: dict[str, Any] = {"figure": fig, "axes": axes, "meshes": [], "lines": [], "markers": []}
    k1 = np.asarray(kpsi1) / 1e4
    k2 = np.asarray(kpsi2) / 1e4
    for i, conv in enumerate(convs):
        for j, m2 in enumerate(m2s):
            ax = axes[i, j]
            s = np.sign(np.asarray(h1[conv][m2], dtype=float))
            s = np.where(np.isfinite(s), s, 0.0)
            mesh = ax.pcolormesh(k1, k2, s, cmap=cmap, norm=norm, shading="auto",
                                 rasterized=True)
            out["meshes"].append(mesh)
            if claim_kpsi1 is not None:
                out["lines"].append(
                    ax.axvline(claim_kpsi1 / 1e4, color="red", linestyle="--", linewidth=1.3,
                               label=f"paper: H1 < 0 for kψ1 > {claim_kpsi1:.2g}")
                )
            if thresholds is not None:
                th = thresholds.get(conv, {}).get(m2)
                if th is not None and np.isfinite(th):
                    out["lines"].append(
                        ax.axvline(th / 1e4, color="yellow", linestyle=":", linewidth=1.5,
                                   label=f"ours: H1 < 0 for kψ1 > {th:.4g}")
                    )
            if points is not None and points_on is not None and abs(m2 - points_on) < 1e-9:
                for m, (name, (p1, p2)) in enumerate(points.items()):
                    (mk,) = ax.plot(p1 / 1e4, p2 / 1e4, marker="o", markersize=7,
                                    color="white", markeredgecolor="red", linestyle="none")
                    # labels above the marks, staggered so that close points stay legible
                    ax.annotate(name, (p1 / 1e4, p2 / 1e4), xytext=(0, 8 + 12 * (m % 2)),
                                textcoords="offset points", color="white", fontsize=8,
                                ha="center")
                    out["markers"].append(mk)
            ax.set_xlabel("kψ1 (10⁴ N·m/rad)")
            ax.set_ylabel("kψ2 (10⁴ N·m/rad)")
            ax.set_title(f"({'abc'[j] if j < 3 else j}) M2 = {m2:g} kg, {conv} convention")
            ax.grid(False)
            ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    handles = [
        Line2D([], [], marker="s", color="tab:blue", linestyle="none", markersize=9,
               label="H1 > 0"),
        Line2D([], [], marker="s", color="black", linestyle="none", markersize=9,
               label="H1 < 0"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=2)
    fig.suptitle("Fig. 6 — sign of the stability coefficient H1 versus kψ1, kψ2 (ωm = 49.23 rad/s)")
    return out


# ---------------------------------------------------------------------- Fig. 7


def _rl_panel(ax: Any, rl: np.ndarray, ylabel: str, title: str) -> None:
    """Axes of a phase-versus-rl panel (Fig. 7 and its comparison)."""
    _pi_axis(ax, "y")
    ax.set_xlim(float(np.min(rl)), float(np.max(rl)))
    ax.set_xlabel("rl = l / le2 (1)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)


def _shared_legend(fig: Figure, artists: Sequence[Any], ncol: int | None = None) -> None:
    """One legend below all panels, one entry per distinct label."""
    seen: dict[str, Any] = {}
    for artist in artists:
        seen.setdefault(artist.get_label(), artist)
    fig.legend(list(seen.values()), list(seen), loc="outside lower center",
               ncol=ncol or len(seen))


def fig7_stable_phase(
    rl: np.ndarray,
    theta: Mapping[str, Mapping[float, Mapping[float, np.ndarray]]],
    *,
    beta1_labels: Mapping[float, str] | None = None,
    references: Sequence[tuple[float, float, float, float, str]] = (),
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 7: stable phase difference theta = 3 phi1 - phi2 (Eq. 20, 27) versus rl.

    ``theta[convention][beta1][kpsi1]`` arrays over ``rl`` in [0, 2 pi) (NaN where no
    stable zero exists).  One row per convention, one column per beta1.  ``references``:
    ``(beta1, kpsi1, rl, theta, label)`` printed values marked with stars (Section 7:
    0.8946 rad and 3.334 rad).  Jumps larger than 1 rad are drawn as gaps, not lines.
    """
    convs = list(theta)
    betas = list(theta[convs[0]])
    fig, axes = _axes(axes, len(convs), len(betas), (4.2 * len(betas), 3.4 * len(convs) + 0.3))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "markers": []}
    for i, conv in enumerate(convs):
        for j, b1 in enumerate(betas):
            ax = axes[i, j]
            for k, (kp, th) in enumerate(theta[conv][b1].items()):
                (ln,) = ax.plot(rl, _break_jumps(th), color=f"C{k}", linewidth=1.6,
                                label=f"kψ1 = {kp:.3g} N·m/rad")
                out["lines"].append(ln)
            for rb, rk, rr, rt, lab in references:
                if abs(rb - b1) < 1e-9:
                    ks = list(theta[conv][b1])
                    c = f"C{ks.index(rk)}" if rk in ks else "k"
                    (mk,) = ax.plot(rr, rt, marker="*", markersize=12, color=c,
                                    markeredgecolor="black", linestyle="none", label=lab)
                    out["markers"].append(mk)
            name = beta1_labels.get(b1, f"{b1:.4g}") if beta1_labels else f"{b1:.4g}"
            _rl_panel(ax, rl, "stable phase difference θ (rad)",
                      f"({'abc'[j] if j < 3 else j}) β1 = {name}, {conv} convention")
    # one legend for all panels (curves fill the panels' corners)
    _shared_legend(fig, out["lines"] + out["markers"])
    fig.suptitle("Fig. 7 — stable phase difference versus rl (M2 = 90 kg, kψ2 = 5000 N·m/rad)")
    return out


def fig7_theory_vs_averaging(
    rl: np.ndarray,
    theory: Mapping[str, Mapping[float, Mapping[float, np.ndarray]]],
    points: Mapping[float, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    *,
    beta1_labels: Mapping[float, str] | None = None,
    axes: Any = None,
) -> dict[str, Any]:
    """Fig. 7 curves (closed form, Eq. 27) against the numerically averaged full model.

    ``theory[convention][beta1][kpsi1]``: closed-form SPD over ``rl`` (consistent solid,
    paper dotted); ``points[beta1][kpsi1] = (rl, theta_c)``: SPD of balanced motors from
    :func:`vibrosync.averaging.averaged_phase_dynamics` (circles; NaN where it failed).
    One column per beta1.
    """
    betas = list(points)
    fig, axes = _axes(axes, 1, len(betas), (4.2 * len(betas), 3.9))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "markers": []}
    styles = {"consistent": "-", "paper": ":"}
    for j, b1 in enumerate(betas):
        ax = axes[0, j]
        for k, kp in enumerate(points[b1]):
            for conv, th_by_beta in theory.items():
                (ln,) = ax.plot(rl, _break_jumps(th_by_beta[b1][kp]), color=f"C{k}",
                                linestyle=styles.get(conv, "--"), linewidth=1.4,
                                label=f"closed form, {conv}, kψ1 = {kp:.3g}")
                out["lines"].append(ln)
            r_pts, th_pts = points[b1][kp]
            (mk,) = ax.plot(r_pts, th_pts, marker="o", markersize=6, linestyle="none",
                            color=f"C{k}", markeredgecolor="black",
                            label=f"numerical averaging, kψ1 = {kp:.3g}")
            out["markers"].append(mk)
        name = beta1_labels.get(b1, f"{b1:.4g}") if beta1_labels else f"{b1:.4g}"
        _rl_panel(ax, rl, "θc, balanced motors (rad)", f"({'abc'[j] if j < 3 else j}) β1 = {name}")
    _shared_legend(fig, out["lines"] + out["markers"], ncol=3)
    fig.suptitle("Beyond the paper — Fig. 7 theory against the averaged full model "
                 "(Kloss motors, M2 = 90 kg, kψ2 = 5000 N·m/rad)")
    return out


# ---------------------------------------------------------------------- Fig. 8 / 9


def simulation_figure(
    data: Any,
    *,
    title: str,
    kick_time: float | None = None,
    theory: Mapping[str, float] | None = None,
    paper_value: float | None = None,
    paper_speeds: Sequence[float] = (),
    locked_theta: float | None = None,
    zoom_periods: float = 3.0,
    fundamental_speed: float | None = None,
    steady_window: tuple[float, float] | None = None,
    max_points: int = 20000,
    axes: Any = None,
) -> dict[str, Any]:
    """Figs. 8 and 9: the time simulation of Section 7, panels (a)-(f) as in the paper.

    ``data`` is the ``SimulationResult.data`` Dataset (coordinate ``t``; variables x1 y1
    x2 y2 [m], theta [rad], dphi1 dphi2 [rad/s]).  ``axes`` shape (2, 3):
    (a) x1, x2 with an enlarged last few periods, (b) the same for y, (c) theta wrapped to
    [0, 2 pi) with the theoretical values ``theory[name]`` (conventions, or other named
    predictions such as numerical averaging) and the paper's simulated
    ``paper_value``, (d) VB path over the whole run, (e) IB path over ``steady_window``,
    (f) EB speeds with ``paper_speeds``.  Whole-run curves use every k-th sample so that
    at most ``max_points`` are drawn (the enlarged windows use all samples; theta too).
    """
    fig, axes = _axes(axes, 2, 3, (14.0, 8.4))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "insets": []}
    t = np.asarray(data["t"].values, dtype=float)
    t_end = float(t[-1])
    period = 2 * np.pi / fundamental_speed if fundamental_speed else (t_end - t[0]) / 200
    zoom = (max(float(t[0]), t_end - zoom_periods * period), t_end)
    if steady_window is None:
        steady_window = (max(t[0], t_end - 2 * period), t_end)
    # whole-run curves are drawn from at most ~max_points samples (zooms use all samples)
    step = max(1, int(np.ceil(t.size / max_points)))
    ts = t[::step]

    def series(ax: Any, a: str, b: str, label: str) -> None:
        va = np.asarray(data[a].values) * 1e3
        vb = np.asarray(data[b].values) * 1e3
        out["lines"] += ax.plot(ts, va[::step], color="tab:red", linewidth=0.5,
                                label=f"{a} (VB)", rasterized=True)
        out["lines"] += ax.plot(ts, vb[::step], color="tab:blue", linewidth=0.5,
                                label=f"{b} (IB)", rasterized=True)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(f"{label} displacement (mm)")
        ax.set_xlim(t[0], t_end)
        if kick_time is not None:
            ax.axvline(kick_time, color="0.4", linestyle=":", linewidth=1.0)
        ax.legend(loc="upper left", fontsize=7, ncol=2)
        ins = ax.inset_axes((0.58, 0.06, 0.4, 0.34))
        m = (t >= zoom[0]) & (t <= zoom[1])
        ins.plot(t[m], va[m], color="tab:red", linewidth=0.8)
        ins.plot(t[m], vb[m], color="tab:blue", linewidth=0.8)
        ins.set_xlim(*zoom)
        ins.tick_params(labelsize=6)
        ins.set_title(f"enlarged: t = {zoom[0]:.2f}–{zoom[1]:.2f} s", fontsize=6, pad=2)
        out["insets"].append(ins)

    series(axes[0, 0], "x1", "x2", "x")
    axes[0, 0].set_title("(a) x displacements of VB and IB")
    series(axes[0, 1], "y1", "y2", "y")
    axes[0, 1].set_title("(b) y displacements of VB and IB")

    ax = axes[0, 2]
    th = np.mod(np.asarray(data["theta"].values, dtype=float), 2 * np.pi)
    out["lines"] += ax.plot(t, th, ",", color="k", label="simulation θ mod 2π", rasterized=True)
    theory_colors = {"paper": "tab:green", "consistent": "tab:purple"}
    for conv, val in (theory or {}).items():
        if val is not None and np.isfinite(val):
            out["lines"].append(ax.axhline(
                val, color=theory_colors.get(conv, "tab:brown"),
                linestyle=CONVENTION_STYLES.get(conv, {}).get("linestyle", ":"),
                linewidth=1.2,
                label=(f"theory, {conv}: {val:.4f}" if conv in theory_colors
                       else f"{conv}: {val:.4f}")))
    if paper_value is not None:
        out["lines"].append(ax.axhline(paper_value, color="tab:orange", linestyle="-.",
                                       linewidth=1.2, label=f"paper simulation: {paper_value:g}"))
    if locked_theta is not None and np.isfinite(locked_theta):
        out["lines"].append(ax.axhline(locked_theta, color="tab:red", linewidth=0.8,
                                       alpha=0.6, label=f"ours, locked: {locked_theta:.4f}"))
    if kick_time is not None:
        ax.axvline(kick_time, color="0.4", linestyle=":", linewidth=1.0)
    _pi_axis(ax, "y")
    ax.set_xlim(t[0], t_end)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("θ = 3φ1 − φ2 mod 2π (rad)")
    ax.set_title("(c) phase difference")
    # below the panel: theta fills the whole band 0..2 pi when the rotors slip
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=2, fontsize=7,
              framealpha=0.9)

    ax = axes[1, 0]
    m = (t >= steady_window[0]) & (t <= steady_window[1])
    x1 = np.asarray(data["x1"].values) * 1e3
    y1 = np.asarray(data["y1"].values) * 1e3
    out["lines"] += ax.plot(x1[::step], y1[::step], linewidth=0.3, color="0.65",
                            rasterized=True, label="whole run")
    out["lines"] += ax.plot(x1[m], y1[m], linewidth=1.2, color="tab:red",
                            label=f"t = {steady_window[0]:.2f}–{steady_window[1]:.2f} s")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x1 (mm)")
    ax.set_ylabel("y1 (mm)")
    ax.set_title("(d) VB centroid trajectory")
    ax.legend(loc="upper left", fontsize=7)

    ax = axes[1, 1]
    m = (t >= steady_window[0]) & (t <= steady_window[1])
    out["lines"] += ax.plot(np.asarray(data["x2"].values)[m] * 1e3,
                            np.asarray(data["y2"].values)[m] * 1e3, linewidth=0.9,
                            color="tab:blue")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x2 (mm)")
    ax.set_ylabel("y2 (mm)")
    ax.set_title(f"(e) IB centroid trajectory, t = {steady_window[0]:.2f}–{steady_window[1]:.2f} s")

    ax = axes[1, 2]
    out["lines"] += ax.plot(ts, np.asarray(data["dphi1"].values)[::step], color="tab:green",
                            linewidth=0.7, label="EB1 dφ1/dt", rasterized=True)
    out["lines"] += ax.plot(ts, np.asarray(data["dphi2"].values)[::step], color="tab:purple",
                            linewidth=0.7, label="EB2 dφ2/dt", rasterized=True)
    for k, v in enumerate(paper_speeds):
        out["lines"].append(ax.axhline(v, color="tab:orange", linestyle="-.", linewidth=0.9,
                                       label="paper steady speeds" if k == 0 else None))
    if kick_time is not None:
        ax.axvline(kick_time, color="0.4", linestyle=":", linewidth=1.0)
    ax.set_xlim(t[0], t_end)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("rotor speed (rad/s)")
    ax.set_title("(f) rotation speeds of the EBs")
    ax.legend(loc="center right", fontsize=7)
    fig.suptitle(title)
    return out


def plot_sweep(ds: Any, var: str, *, ax: Any = None) -> dict[str, Any]:
    """Quick look at one variable of a sweep (:func:`vibrosync.sweep.sweep` dataset).

    One grid axis: a line over the axis coordinate.  Two grid axes: a heat map (first axis
    on y, second on x).  A Monte-Carlo sample (dimension ``point``): a scatter of the
    variable against the first sampled coordinate.  Points that were not computed or
    failed are NaN and left blank.  Returns the artists (keys ``figure``, ``axes``,
    ``artist`` and, for a heat map, ``colorbar``).
    """
    if var not in ds.data_vars:
        raise ParameterError(f"{var!r} is not a variable of the sweep ({', '.join(ds.data_vars)})")
    da = ds[var]
    if da.dtype.kind not in "fiub":
        raise ParameterError(f"{var!r} is not numeric (dtype {da.dtype}); choose a result variable")
    fig, axes = _axes(ax, 1, 1, (6.4, 4.8))
    ax = axes[0, 0]
    unit = da.attrs.get("units", "")
    label = f"{var} ({unit})" if unit else var
    out: dict[str, Any] = {"figure": fig, "axes": ax}
    dims = list(da.dims)
    if dims == ["point"]:
        coord = next(c for c in ds.coords if c != "point" and ds[c].dims == ("point",))
        out["artist"] = ax.scatter(ds[coord].values, da.values, s=8)
        ax.set_xlabel(coord)
        ax.set_ylabel(label)
    elif len(dims) == 1:
        (line,) = ax.plot(ds[dims[0]].values, da.values, marker="o", ms=3)
        out["artist"] = line
        ax.set_xlabel(dims[0])
        ax.set_ylabel(label)
    elif len(dims) == 2:
        y, x = dims
        mesh = ax.pcolormesh(ds[x].values, ds[y].values, np.asarray(da.values, dtype=float),
                             shading="auto")
        out["artist"] = mesh
        out["colorbar"] = fig.colorbar(mesh, ax=ax, label=label)
        ax.set_xlabel(x)
        ax.set_ylabel(y)
    else:
        raise ParameterError(
            f"{var!r} has {len(dims)} grid axes {dims}: select down to 1 or 2 first"
        )
    ax.set_title(f"sweep: {var}")
    return out


# ---------------------------------------------------------------------- kick and return


def _wrap_about(values: Any, centre: float) -> np.ndarray:
    """Values wrapped into [centre - pi, centre + pi)."""
    return np.mod(np.asarray(values, dtype=float) - centre + np.pi, 2 * np.pi) + centre - np.pi


def _pi_ticks(ax: Any, lo: float, hi: float) -> None:
    """y ticks at the multiples of pi/2 in [lo, hi], labelled in pi."""
    names = {0: "0", 1: "π/2", 2: "π", 3: "3π/2", 4: "2π"}
    ks = range(int(np.ceil(lo / (np.pi / 2))), int(np.floor(hi / (np.pi / 2))) + 1)
    ticks, labels = [], []
    for k in ks:
        a = abs(k)
        text = names.get(a, f"{a / 2:g}π" if a % 2 == 0 else f"{a}π/2")
        ticks.append(k * np.pi / 2)
        labels.append(("−" if k < 0 else "") + text)
    ax.set_yticks(ticks, labels)


def kick_return_figure(
    data: Any,
    *,
    title: str,
    kick_time: float,
    theory: Mapping[str, float | None] | None = None,
    windows: Sequence[tuple[tuple[float, float], str, float | None]] = (),
    reference_theta: float | None = None,
    band: float | None = None,
    fundamental_speed: float | None = None,
    paper_value: float | None = None,
    axes: Any = None,
) -> dict[str, Any]:
    """theta(t) of a run with a kick: does it lock, get knocked off and come back?

    ``data``: ``SimulationResult.data`` (``t`` [s], ``theta`` [rad], continuous).  ``axes``
    shape (1, 2).  (a) theta wrapped into [ref - pi, ref + pi) around ``reference_theta``
    (the locked value before the kick; so that a lock near 0 = 2 pi is not cut in two),
    with horizontal lines for ``theory`` (name -> rad, wrapped the same way; the
    conventions ``paper``/``consistent`` in their styles, other names dotted) and
    ``paper_value``; the analysis ``windows`` ((t0, t1), verdict text, locked theta or
    None) shaded, with their locked values.  (b) the continuous theta minus its locked value
    before the kick (``reference_theta`` on the branch of the first window; thin: samples;
    thick: mean over one fundamental period
    2 pi / ``fundamental_speed``), with +-``band`` strips at 0 and at the whole turns the
    run reaches: the kick shows as a jump of -pi/2, a return as the decay into a strip (at
    -2 pi after a phase slip).
    """
    fig, axes = _axes(axes, 1, 2, (13.0, 4.8))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": []}
    t = np.asarray(data["t"].values, dtype=float)
    th_raw = np.asarray(data["theta"].values, dtype=float)
    ref = (float(reference_theta) if reference_theta is not None and np.isfinite(reference_theta)
           else float(np.mod(th_raw[-1], 2 * np.pi)))
    lo, hi = ref - np.pi, ref + np.pi
    ax = axes[0, 0]
    out["lines"] += ax.plot(t, _wrap_about(th_raw, ref), ",", color="k",
                            label="simulation θ", rasterized=True)
    theory_colors = {"paper": "tab:green", "consistent": "tab:purple"}
    for name, val in (theory or {}).items():
        if val is None or not np.isfinite(val):
            continue
        style_ = CONVENTION_STYLES.get(name, {"linestyle": ":", "linewidth": 1.2})
        lab = (f"theory, {name} convention: {val:.4f} rad" if name in theory_colors
               else f"{name}: {val:.4f} rad")
        out["lines"].append(ax.axhline(float(_wrap_about(val, ref)),
                                       color=theory_colors.get(name, "tab:brown"),
                                       linestyle=style_.get("linestyle", ":"),
                                       linewidth=1.3, label=lab))
    if paper_value is not None:
        out["lines"].append(ax.axhline(float(_wrap_about(paper_value, ref)),
                                       color="tab:orange", linestyle="-.", linewidth=1.2,
                                       label=f"paper simulation: {paper_value:g} rad"))
    shades = ("tab:blue", "tab:red")
    for k, ((t0, t1), verdict, theta) in enumerate(windows):
        c = shades[k % 2]
        ax.axvspan(t0, t1, color=c, alpha=0.10)
        if theta is not None and np.isfinite(theta):
            w = float(_wrap_about(theta, ref))
            out["lines"] += ax.plot([t0, t1], [w, w], color=c, linewidth=2.2,
                                    label=f"{verdict}: θ = {theta:.4f} rad")
        else:
            out["lines"] += ax.plot([], [], color=c, linewidth=6, alpha=0.3, label=verdict)
    ax.axvline(kick_time, color="0.3", linestyle=":", linewidth=1.0)
    ax.annotate("π/2 kick", (kick_time, lo), xytext=(3, 4), textcoords="offset points",
                fontsize=8, color="0.3")
    ax.set_ylim(lo, hi)
    _pi_ticks(ax, lo, hi)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("θ = 3φ1 − φ2, wrapped to θ before the kick ± π (rad)", fontsize=9)
    ax.set_title("(a) phase difference θ(t)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=7,
              framealpha=0.9)

    ax = axes[0, 1]
    # the locked value before the kick on the continuous branch of theta: the mean over the
    # first analysis window (or the 2 s before the kick), moved to reference_theta + 2 pi k
    w0, w1 = windows[0][0] if windows else (kick_time - 2.0, kick_time)
    pre = (t >= w0) & (t < min(w1, kick_time))
    base = float(np.mean(th_raw[pre])) if pre.any() else float(th_raw[0])
    if reference_theta is not None and np.isfinite(reference_theta):
        base = ref + 2 * np.pi * round((base - ref) / (2 * np.pi))
    dev = th_raw - base
    out["lines"] += ax.plot(t, dev, linewidth=0.3, color="0.6", rasterized=True,
                            label="samples")
    if fundamental_speed and t.size > 2:
        k = int(round(2 * np.pi / fundamental_speed / float(t[1] - t[0])))
        if 2 <= k < t.size:
            c = np.cumsum(np.concatenate(([0.0], dev)))
            mean = (c[k:] - c[:-k]) / k
            tc = t[k // 2: k // 2 + mean.size]
            out["lines"] += ax.plot(tc, mean, linewidth=1.4, color="k",
                                    label="mean over one period 2π/ωm")
    d_lo, d_hi = float(np.min(dev)), float(np.max(dev))
    d_lo, d_hi = min(d_lo, -np.pi / 2) - 0.3, max(d_hi, 0.0) + 0.3
    if band is not None:
        turns = range(int(np.ceil((d_lo - band) / (2 * np.pi))),
                      int(np.floor((d_hi + band) / (2 * np.pi))) + 1)
        for n_turn in turns:
            ax.axhspan(2 * np.pi * n_turn - band, 2 * np.pi * n_turn + band,
                       color="tab:green", alpha=0.3,
                       label=(f"θ before the kick ± {band:g} rad (mod 2π)"
                              if n_turn == 0 else None))
    ax.axvline(kick_time, color="0.3", linestyle=":", linewidth=1.0)
    ax.set_ylim(d_lo, d_hi)
    _pi_ticks(ax, d_lo, d_hi)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("θ(t) − θ locked before the kick (rad)")
    ax.set_title("(b) continuous θ relative to its locked value before the kick")
    ax.legend(loc="best", fontsize=7, framealpha=0.9)
    fig.suptitle(title)
    return out


def verdict_maps(
    panels: Sequence[Mapping[str, Any]],
    categories: Mapping[int, tuple[str, str]],
    *,
    title: str = "",
    axes: Any = None,
) -> dict[str, Any]:
    """Categorical maps of run verdicts, one panel per entry of ``panels``.

    Each panel: ``x``, ``y`` (1-d coordinates), ``codes`` (2-d, rows = y), ``text``
    (2-d strings written in the cells, e.g. theta), ``title``, ``xlabel``, ``ylabel``.
    ``categories``: code -> (label, colour); one shared legend below.  ``axes`` shape
    (1, len(panels)).  Cells are evenly spaced whatever the coordinate values (the tick
    labels give them).
    """
    from matplotlib.patches import Patch

    n = len(panels)
    fig, axes = _axes(axes, 1, n, (5.6 * n, 4.6))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "images": []}
    codes_sorted = sorted(categories)
    cmap = colors.ListedColormap([categories[c][1] for c in codes_sorted])
    norm = colors.BoundaryNorm(np.arange(len(codes_sorted) + 1) - 0.5, cmap.N)
    index = {c: i for i, c in enumerate(codes_sorted)}
    for k, panel in enumerate(panels):
        ax = axes[0, k]
        codes = np.asarray(panel["codes"], dtype=float)
        idx = np.vectorize(lambda v: index.get(int(v), np.nan) if np.isfinite(v) else np.nan,
                           otypes=[float])(codes)
        out["images"].append(ax.imshow(idx, origin="lower", cmap=cmap, norm=norm,
                                       aspect="auto", interpolation="nearest"))
        x, y = np.asarray(panel["x"]), np.asarray(panel["y"])
        ax.set_xticks(range(x.size), [f"{v:g}" for v in x])
        ax.set_yticks(range(y.size), [f"{v:g}" for v in y])
        ax.grid(False)
        text = panel.get("text")
        if text is not None:
            for i in range(codes.shape[0]):
                for j in range(codes.shape[1]):
                    if text[i][j]:
                        code = int(codes[i, j]) if np.isfinite(codes[i, j]) else None
                        face = categories.get(code, ("", "white"))[1]
                        r, g, b = colors.to_rgb(face)
                        dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.45
                        ax.text(j, i, text[i][j], ha="center", va="center", fontsize=8,
                                color="white" if dark else "black")
        ax.set_xlabel(panel.get("xlabel", ""))
        ax.set_ylabel(panel.get("ylabel", ""))
        ax.set_title(panel.get("title", ""))
    handles = [Patch(facecolor=categories[c][1], edgecolor="0.5", label=categories[c][0])
               for c in codes_sorted]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 3),
               fontsize=8)
    if title:
        fig.suptitle(title)
    return out
