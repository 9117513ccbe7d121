"""Stages "fig6" and "fig7": the synchronization theory of Sections 6.3-6.4 (Eq. 20-27).

* :func:`fig6` -- the sign of the stability coefficient H1 (Eq. 26) over (kpsi1, kpsi2)
  for the three M2 of Fig. 6; the kpsi1 beyond which H1 < 0 for every kpsi2
  (:func:`vibrosync.theory.searches.h1_negative_threshold`, the printed value is
  :data:`~vibrosync.reproduce.paper.KPSI1_H1_THRESHOLD`) and
  whether the H1 > 0 area shrinks with M2.
* :func:`fig7` -- the stable phase difference (Eq. 20, 27) against rl for the Fig. 7
  panels; the printed theoretical SPDs of Table 3 at the two simulated points, H1 there,
  and the effect of the chi rule alone (printed M1/M2 with atan2).

Both receive the :class:`~vibrosync.reproduce.settings.Settings`; :func:`fig7` returns a
:class:`SyncOutput` whose :meth:`SyncOutput.theory_theta` the simulation, centre and table
stages take as the closed-form SPD of a point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vibrosync import plotting
from vibrosync._numeric import TWO_PI
from vibrosync.reproduce import paper
from vibrosync.reproduce.comparison import (
    THEORY_THETA_TOL,
    THEORY_THETA_TOL_TEXT,
    Quantity,
    make_quantity,
)
from vibrosync.reproduce.settings import CONVENTIONS, FIGURES_SIMULATED, Settings
from vibrosync.reproduce.stages.base import FigureOut, StageOutput, scalar
from vibrosync.reproduce.wording import fmt
from vibrosync.theory.conventions import Convention
from vibrosync.theory.params import preset
from vibrosync.theory.searches import circular_span, h1_negative_threshold
from vibrosync.theory.synchronization import stability_coefficient, sync_coefficients

__all__ = ["SyncOutput", "fig6", "fig7"]

TITLES = {
    "fig6": "Fig. 6: sign of H1",
    "fig7": "Fig. 7: stable phase difference versus rl",
}

_CLAIM_M2 = 90.0  # the M2 of the Section 6.3 threshold (Fig. 6b, Table 1's IB)


def fig6(cfg: Settings) -> StageOutput:
    k1 = np.linspace(0.0, paper.KPSI1_MAX, cfg.n_kpsi1)
    k2 = np.linspace(0.0, paper.KPSI2_MAX, cfg.n_kpsi2)
    base = preset("fig8")
    claim = paper.KPSI1_H1_THRESHOLD
    h1: dict[str, dict[float, np.ndarray]] = {}
    thresholds: dict[str, dict[float, float | None]] = {}
    fr: dict[str, list[float]] = {}
    qs: list[Quantity] = []
    for conv in CONVENTIONS:
        h1[conv], fr[conv] = {}, []
        for m2 in paper.M2_PANELS:
            q = base.replace(M2=m2).grid(kpsi2=k2, kpsi1=k1)
            h = np.asarray(stability_coefficient(q, convention=conv), dtype=float)
            h1[conv][m2] = h
            frac = float(np.mean(h > 0))
            fr[conv].append(frac)
            qs.append(make_quantity(
                f"H1_positive_fraction_M2_{m2:g}_{conv}",
                f"share of the (kpsi1, kpsi2) plane with H1 > 0, M2 = {m2:g} kg", frac,
                None, "1", "synchronization.sync_coefficients(...).H1 (Eq. 26)", conv))
    # Section 6.3's claim on a fine kpsi1 grid (10 N*m/rad) with 101 kpsi2 values in
    # [0, 1e5]: the map's grid is too coarse to resolve the boundary near the printed value
    k1f = np.arange(0.0, paper.KPSI1_MAX + 5.0, 10.0)
    k2f = np.linspace(0.0, paper.KPSI2_MAX, 101)
    kmax = f"{paper.KPSI2_MAX:.0e}".replace("e+0", "e")
    for conv in CONVENTIONS:
        thresholds[conv] = {}
        for m2 in paper.M2_PANELS:
            found = h1_negative_threshold(base.replace(M2=m2), k1f, k2f, convention=conv)
            last_pos, th = found.last_positive, found.threshold
            thresholds[conv][m2] = th
            if m2 != _CLAIM_M2:
                continue
            qs.append(make_quantity(
                f"kpsi1_H1_negative_threshold_{conv}",
                f"kpsi1 above which H1 < 0 for all kpsi2 in [0, {kmax}] (Section 6.3, "
                f"M2 = {m2:g})", th, claim.value, claim.unit,
                "sign of synchronization.sync_coefficients(...).H1, kpsi1 step 10 N*m/rad, "
                "101 kpsi2 values", conv, paper_text=claim.text,
                unavailable="H1 is not negative for all kpsi2 anywhere in range",
                note=(f"H1 > 0 persists up to kpsi1 = {fmt(last_pos)} N*m/rad; the printed "
                      f"{claim.text.replace('e4', '')} (x 1e4) truncates this boundary")
                if last_pos and last_pos > claim.value else ""))
            holds = last_pos is None or last_pos <= claim.value
            qs.append(make_quantity(
                f"H1_negative_beyond_7_2e4_{conv}",
                f"H1 < 0 for every kpsi1 > {claim.text}, kpsi2 in [0, {kmax}] "
                f"(M2 = {m2:g}; 1 = yes)", 1.0 if holds else 0.0, 0.5, "1",
                "synchronization.sync_coefficients(...).H1 on the fine grid", conv,
                relation=">", paper_text="yes",
                note="" if holds else (f"H1 > 0 between {claim.text} and {fmt(last_pos)} "
                                       "N*m/rad (a 1 % sliver); true for kpsi1 > "
                                       f"{fmt(th)}")))
    shrinks = {conv: bool(np.all(np.diff(np.asarray(fr[conv], dtype=float)) < 0))
               for conv in CONVENTIONS}
    qs.append(make_quantity(
        "H1_blue_area_shrinks_with_M2_paper",
        "area with H1 > 0 shrinks as M2 grows (Section 6.3; 1 = yes), paper convention",
        1.0 if shrinks["paper"] else 0.0, 0.5, "1", "synchronization.sync_coefficients",
        "paper", relation=">", paper_text="yes"))
    qs.append(make_quantity(
        "H1_blue_area_shrinks_with_M2_consistent",
        "area with H1 > 0 shrinks as M2 grows (1 = yes), consistent convention",
        1.0 if shrinks["consistent"] else 0.0, 0.5, "1", "synchronization.sync_coefficients",
        "consistent", relation=">", paper_text="yes",
        note="" if shrinks["consistent"] else
        "with J1/J2 the sign of H1 (= sign of mu_psi21) does not depend on M2"))
    pts = paper.SIMULATION_POINTS
    drawn = plotting.fig6_h1_sign(
        k1, k2, h1, thresholds=thresholds, claim_kpsi1=claim.value,
        points={f"Fig. {n[-1]}": (pts[n].kpsi1, pts[n].kpsi2) for n in FIGURES_SIMULATED})
    notes = (
        "H1 > 0 share of the plane for M2 = 60, 90, 120 kg: paper convention "
        + ", ".join(f"{v:.3f}" for v in fr["paper"]) + "; consistent "
        + ", ".join(f"{v:.3f}" for v in fr["consistent"]) + ".",
        "Our threshold (yellow, dotted; kpsi1 step 10 N*m/rad) at M2 = 90: paper convention "
        f"{fmt(thresholds['paper'][_CLAIM_M2])}, consistent "
        f"{fmt(thresholds['consistent'][_CLAIM_M2])} N*m/rad; the paper's claim line is red, "
        "dashed.",
    )
    fig = FigureOut(
        drawn["figure"], "fig6_h1_sign", "Fig. 6 — sign of H1 over (kψ1, kψ2)",
        f"Sign of the stability coefficient H1 (Eq. 26) at ωm = {paper.OPERATING_SPEED.text} "
        "rad/s for M2 = 60, 90, 120 kg (paper Fig. 6a-c): black H1 < 0, blue H1 > 0 as in the "
        "paper; top row paper convention, bottom row consistent. Circles: the parameter "
        "points of the Fig. 8 and Fig. 9 simulations (the sign of H1 does not depend on rl "
        "and β1).", notes)
    return StageOutput(quantities=tuple(qs), figures=(fig,))


@dataclass(frozen=True, kw_only=True)
class SyncOutput(StageOutput):
    """Fig. 7's quantities and figure; the closed-form SPD of the simulated points."""

    def theory_theta(self, name: str) -> dict[str, float | None]:
        """The closed-form stable phase difference of preset ``name`` in each convention,
        rad in [0, 2 pi) (None where not finite)."""
        return {conv: self.value(f"theta_stable_{name}_{conv}") for conv in CONVENTIONS}


def fig7(cfg: Settings) -> SyncOutput:
    rl = np.linspace(0.0, paper.RL_MAX, cfg.n_rl)
    base = preset("fig8", M2=paper.FIG7_M2, kpsi2=paper.FIG7_KPSI2)
    theta: dict[str, dict[float, dict[float, np.ndarray]]] = {}
    for conv in CONVENTIONS:
        theta[conv] = {}
        for b1 in paper.BETA1_PANELS:
            theta[conv][b1] = {}
            for kp in paper.FIG7_KPSI1:
                q = base.replace(beta1=b1, kpsi1=kp, rl=rl)
                th = np.asarray(sync_coefficients(q, convention=conv).theta_stable,
                                dtype=float)
                theta[conv][b1][kp] = np.mod(th, TWO_PI)
    qs: list[Quantity] = []
    # the printed theoretical SPDs (Section 7.1, 7.2, Table 3) at the preset points
    for name in FIGURES_SIMULATED:
        printed = paper.THEORY_THETA[name]
        relation, h1_text = paper.H1_SIGN[name]
        for conv in CONVENTIONS:
            s = sync_coefficients(preset(name), convention=conv)
            th = float(np.mod(scalar(s.theta_stable), TWO_PI))
            qs.append(make_quantity(
                f"theta_stable_{name}_{conv}",
                f"theoretical SPD, {name} parameters (Table 3 'Theory Analysis')", th,
                printed.value, "rad", f"synchronization.sync_coefficients({name}).theta_stable"
                " (Eq. 20, 27)", conv, paper_text=printed.text, period=TWO_PI,
                tolerance=THEORY_THETA_TOL,
                note=f"tolerance {THEORY_THETA_TOL_TEXT} rad: the closed form differs from the "
                "printed value by ~1e-4 (fig8) and ~5e-4 (fig9), more than its last digit"
                if conv == "paper"
                else "J1/J2 in the psi factors and atan2 select a different stable zero"))
            qs.append(make_quantity(
                f"H1_{name}_{conv}", f"stability coefficient H1, {name} parameters",
                scalar(s.H1), 0.0, "1", f"synchronization.sync_coefficients({name}).H1 "
                "(Eq. 26)", conv, relation=relation, paper_text=h1_text))
            for attr, value, unit in (("A", s.A, "1"), ("B", s.B, "1"), ("chi", s.chi, "rad"),
                                      ("theta_unstable", s.theta_unstable, "rad"),
                                      ("capture_torque", s.capture_torque, "N*m")):
                qs.append(make_quantity(
                    f"{attr}_{name}_{conv}", f"{attr}, {name} parameters", scalar(value),
                    None, unit, f"synchronization.sync_coefficients({name}).{attr}", conv))
    # the two changes of the consistent convention taken one at a time: the printed M1/M2
    # with the quadrant-correct atan2 isolates the effect of the chi rule
    hybrid = Convention("paper-ratio-atan2", psi_ratio="M", chi_rule="atan2")
    for name in FIGURES_SIMULATED:
        printed = paper.THEORY_THETA[name]
        s = sync_coefficients(preset(name), convention=hybrid)
        st = float(np.mod(scalar(s.theta_stable), TWO_PI))
        un = float(np.mod(scalar(s.theta_unstable), TWO_PI))
        swapped = abs(un - printed.value) < THEORY_THETA_TOL
        qs.append(make_quantity(
            f"theta_stable_{name}_paper_ratio_atan2",
            f"theoretical SPD, {name}, printed M1/M2 in psi but chi = atan2(B, A)", st,
            printed.value, "rad", f"synchronization.sync_coefficients({name}, "
            "Convention(psi_ratio='M', chi_rule='atan2')).theta_stable", "paper",
            paper_text=printed.text, period=TWO_PI, tolerance=THEORY_THETA_TOL,
            note=(f"A < 0 here: the printed {printed.text} rad is the UNSTABLE zero once chi "
                  "is quadrant-correct" if swapped else "")))
    # variation of the SPD for rl in [2, 6] (Section 6.4: 'nearly constant')
    for conv in CONVENTIONS:
        spans = [span for b1 in paper.BETA1_PANELS for kp in paper.FIG7_KPSI1
                 if (span := circular_span(theta[conv][b1][kp][rl >= paper.RL_SPD_CONSTANT]))
                 is not None]
        qs.append(make_quantity(
            f"spd_spread_rl_ge_2_{conv}",
            "largest spread of the SPD over rl in [2, 6] among the six Fig. 7 curves",
            max(spans) if spans else None, None, "rad", "synchronization.sync_coefficients",
            conv, note="Section 6.4: 'when rl exceeds 2 the SPD remains nearly constant'"))
    refs = []
    for name in FIGURES_SIMULATED:
        pt, printed = paper.SIMULATION_POINTS[name], paper.THEORY_THETA[name]
        refs.append((pt.beta1, pt.kpsi1, pt.rl, printed.value,
                     f"paper theory {printed.text} (Fig. {name[-1]} point)"))
    drawn = plotting.fig7_stable_phase(rl, theta, beta1_labels=paper.BETA1_LABELS,
                                      references=refs)
    out = SyncOutput(quantities=tuple(qs))
    notes = tuple(
        f"Fig. {name[-1]} point: paper convention "
        f"{out.value(f'theta_stable_{name}_paper'):.5f} rad, consistent "
        f"{out.value(f'theta_stable_{name}_consistent'):.5f} rad (paper "
        f"{paper.THEORY_THETA[name].text})." for name in FIGURES_SIMULATED
    ) + ("Jumps by π in the paper-convention curves sit where A changes sign "
         "(arctan(B/A) loses the quadrant); gaps in the curves are jumps, not data.",)
    fig = FigureOut(
        drawn["figure"], "fig7_stable_phase", "Fig. 7 — stable phase difference versus rl",
        "Stable zero θ of A sin θ + B cos θ (Eq. 20-27) versus rl for β1 = π/3, π/4, π/6 and "
        "kψ1 = 4e4, 5e4 N·m/rad (M2 = 90 kg, kψ2 = 5000 N·m/rad; paper Fig. 7a-c); top row "
        "paper convention, bottom row consistent. Stars: the paper's theoretical values.",
        notes)
    return SyncOutput(quantities=tuple(qs), figures=(fig,))
