"""Figures of the synchronization theory: Fig. 6 (sign of H1, Eq. 26) and Fig. 7 (stable
phase difference, Eq. 20, 27) of Hou et al. 2025 (Section 6.3-6.4), and Fig. 7 against
the numerically averaged full model (layer 7, plotting).

Each function draws the precomputed arrays it is given, keyed by convention name and the
swept parameter (see :mod:`vibrosync.plotting`); it computes nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib import colors
from matplotlib.lines import Line2D

from vibrosync.plotting.common import (
    axes_grid,
    break_jumps,
    grid_map,
    pi_axis,
    shared_legend,
)

__all__ = ["fig6_h1_sign", "fig7_stable_phase", "fig7_theory_vs_averaging"]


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
    fig, axes = axes_grid(axes, len(convs), len(m2s), (4.0 * len(m2s), 3.5 * len(convs) + 0.5))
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
            mesh = grid_map(ax, k1, k2, s, cmap=cmap, norm=norm)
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
    pi_axis(ax, "y")
    ax.set_xlim(float(np.min(rl)), float(np.max(rl)))
    ax.set_xlabel("rl = l / le2 (1)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)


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
    fig, axes = axes_grid(axes, len(convs), len(betas), (4.2 * len(betas), 3.4 * len(convs) + 0.3))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "markers": []}
    for i, conv in enumerate(convs):
        for j, b1 in enumerate(betas):
            ax = axes[i, j]
            for k, (kp, th) in enumerate(theta[conv][b1].items()):
                (ln,) = ax.plot(rl, break_jumps(th), color=f"C{k}", linewidth=1.6,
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
    shared_legend(fig, out["lines"] + out["markers"])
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
    fig, axes = axes_grid(axes, 1, len(betas), (4.2 * len(betas), 3.9))
    out: dict[str, Any] = {"figure": fig, "axes": axes, "lines": [], "markers": []}
    styles = {"consistent": "-", "paper": ":"}
    for j, b1 in enumerate(betas):
        ax = axes[0, j]
        for k, kp in enumerate(points[b1]):
            for conv, th_by_beta in theory.items():
                (ln,) = ax.plot(rl, break_jumps(th_by_beta[b1][kp]), color=f"C{k}",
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
    shared_legend(fig, out["lines"] + out["markers"], ncol=3)
    fig.suptitle("Beyond the paper — Fig. 7 theory against the averaged full model "
                 "(Kloss motors, M2 = 90 kg, kψ2 = 5000 N·m/rad)")
    return out
