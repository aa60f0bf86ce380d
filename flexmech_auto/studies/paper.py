"""The paper's own studies, end to end: section 4.1 (the slider-crank of Fig. 4 against
the paper's speeds) and section 4.2 (the four-bar of Figs. 8, 9 and 10).

Each study writes its figures and tables into its directory and returns a `Study`: the
text to show, the files written, and every curve with a label for its warnings.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..analysis.paper import compare_with_paper, comparison_table
from ..analysis.zones import map_bands
from ..atomic import write_text_atomic
from ..continuation.curve import compute_curve
from ..maps.boundaries import compute_boundaries
from ..reference import FOUR_BAR_FIG8, FOUR_BAR_FIG10, SLIDER_CRANK_F, SLIDER_CRANK_M2, SLIDER_CRANK_MU1
from ..runner import AutoInstall

# The crank lengths of the paper's Fig. 4 (M = 2).
FIG4_R1 = (0.04, 0.08, 0.2)
FOUR_BAR_CONVENTIONS = "counter-clockwise crank, open assembly (B above the ground line)"
# Fig. 9's grid of crank lengths and its speed range.
FIG9_R1 = tuple(round(0.01 * k, 10) for k in range(1, 13))
FIG9_V = (0.2, 1.35)


@dataclass(frozen=True)
class Study:
    """What a study made: `text` to show (its table), the `files` written, and its
    `curves` as (label, curve) pairs, whose unresolved changes the caller reports."""

    text: str
    files: list
    curves: list = field(default_factory=list)


def slider_crank_study(out: Path, install: AutoInstall | None = None) -> Study:
    """Section 4.1: the resonance curves of Fig. 4 (M = 2, mu1 = 0.085, R1 = 0.04, 0.08,
    0.2) and every speed the paper reports next to the computed one."""
    from ..plotting import plot_resonance_curves

    out = Path(out)
    curves, rows = [], []
    for R1 in FIG4_R1:
        values = {"R1": R1, "M": 2.0, "mu1": SLIDER_CRANK_MU1, "F": SLIDER_CRANK_F}
        case = out / f"R1_{R1:g}"
        curve = compute_curve("slider_crank", values, 0.1, 1.35, case, amp_max=0.5, install=install)
        plot_resonance_curves([curve], case / "curve.png", f"slider-crank, M = 2, mu1 = 0.085, R1 = {R1:g}")
        curves.append(curve)
        rows += compare_with_paper(curve, SLIDER_CRANK_M2)
    fig = plot_resonance_curves(curves, out / "fig4_resonance_curves.png",
                                "Slider-crank resonance curves, M = 2, mu1 = 0.085 (paper Fig. 4)",
                                labels=[f"R1 = {c.parameters['R1']:g}" for c in curves])
    csv, md = comparison_table(rows)
    write_text_atomic(out / "events_vs_paper.csv", csv)
    write_text_atomic(out / "events_vs_paper.md", md)
    return Study(md, [fig, out / "events_vs_paper.csv", out / "events_vs_paper.md"],
                 [(f"R1 = {c.parameters['R1']:g}", c) for c in curves])


def four_bar_study(out: Path, install: AutoInstall | None = None, workers: int | None = None) -> Study:
    """Section 4.2: Fig. 8 (R1 = 0.04, 0.08), Fig. 9 (R1-V boundaries), Fig. 10 (R3)."""
    from ..plotting import plot_boundaries, plot_resonance_curves

    out = Path(out)
    fig8 = []
    for R1 in FOUR_BAR_FIG8["R1"]:
        values = {**FOUR_BAR_FIG8["fixed"], "R1": R1}
        fig8.append(compute_curve("four_bar", values, 0.1, 1.35, out / "fig8" / f"R1_{R1:g}", install=install))
    plot_resonance_curves(fig8, out / "fig8_resonance_curves.png",
                          f"Four-bar, R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01 (paper Fig. 8)\n{FOUR_BAR_CONVENTIONS}",
                          labels=[f"R1 = {c.parameters['R1']:g}" for c in fig8])
    grid = list(FIG9_R1)
    bounds = compute_boundaries("four_bar", FOUR_BAR_FIG8["fixed"], grid, *FIG9_V, out / "fig9_boundaries",
                                workers=workers, install=install)
    bands = map_bands(bounds.curves, bounds.loci, (grid[0], grid[-1]), FIG9_V, bounds.parameter)
    plot_boundaries(bounds, bands, out / "fig9_boundaries.png",
                    f"Four-bar instability zones, R3 = 0.7, R4 = 0.9, M = 2 (paper Fig. 9)\n{FOUR_BAR_CONVENTIONS}",
                    label_at=0.08)
    fig10 = []
    for R3 in FOUR_BAR_FIG10["R3"]:
        values = {**FOUR_BAR_FIG10["fixed"], "R3": R3}
        fig10.append(compute_curve("four_bar", values, 0.1, 1.35, out / "fig10" / f"R3_{R3:g}", install=install))
    plot_resonance_curves(fig10, out / "fig10_resonance_curves.png",
                          f"Four-bar, R1 = 0.06, R4 = 0.90714, M = 0.8143 (paper Fig. 10)\n{FOUR_BAR_CONVENTIONS}",
                          labels=[f"R3 = {c.parameters['R3']:g}" for c in fig10])
    lines = ["| figure | case | event | V | amplitude | piece |", "|---|---|---|---|---|---|"]
    for fig, curves, key in (("8", fig8, "R1"), ("10", fig10, "R3")):
        for c in curves:
            for e in c.events:
                lines.append(f"| {fig} | {key} = {c.parameters[key]:g} | {e.type} | {e.V:.5f} | {e.amplitude:.4f} | {e.piece} |")
    write_text_atomic(out / "events.md", f"Four-bar events ({FOUR_BAR_CONVENTIONS}).\n\n" + "\n".join(lines) + "\n")
    files = [out / name for name in ("fig8_resonance_curves.png", "fig9_boundaries.png", "fig10_resonance_curves.png",
                                     "events.md")]
    labelled = [(", ".join(f"{k} = {c.parameters[k]:g}" for k in ("R1", "R3")), c) for c in fig8 + bounds.curves + fig10]
    return Study("\n".join(lines), files, labelled)
