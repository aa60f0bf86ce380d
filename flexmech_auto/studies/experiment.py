"""The slider-crank apparatus of section 4.1.2 in physical units (paper Fig. 6): the
resonance curves of its four crank lengths in rpm, every analytical speed the paper
reports next to the computed one, and the period-doubling cascade of the 1 in crank near
780 rpm.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..analysis.paper import csv_and_markdown, relative_error
from ..analysis.resonance import ResonanceCurve
from ..maps.cascade import compute_cascade
from ..continuation.rig import model_rig, write_rig
from ..maps.sweep import run_sweep
from ..physical import EXPERIMENT, EXPERIMENT_EVENTS, PAPER_M_PRINTED, PAPER_MU1, paper_experiment_rig, paper_rig
from ..progress import Say, to_stderr
from ..runner import AutoInstall


@dataclass(frozen=True)
class ExperimentCase:
    """One crank length of the section 4.1.2 apparatus: its curve and the paper's events."""

    crank_length_in: float
    R1: float
    curve: ResonanceCurve
    comparisons: list      # (ReportedEvent, computed rpm or None)


def compute_experiment(out: str | os.PathLike, *, M: float | None = None, rpm_max: float = 2300.0,
                       install: AutoInstall | None = None, progress: Say | None = to_stderr,
                       workers: int | None = None) -> list[ExperimentCase]:
    """The M = 9.2 apparatus of section 4.1.2 in physical units: resonance curves of the
    four crank lengths, and every analytical speed the paper reports next to the computed one.

    Each crank is a general rig (`physical.paper_rig`) mapped onto the model's parameters
    by `continuation.rig.model_rig`: R1 = a / L from the crank length, M set to the
    paper's analysis value 9.2 (the masses give 9.237, see physical.PAPER_M_PRINTED; `M`
    sets another), mu1 = 0.085 as the paper pairs with the damping ratio 0.02, F = 0;
    the mapping goes into each curve's events.json.  The k-th reported jump of a crank
    is compared with the k-th fold (LP) along its curve, the k-th reported period
    doubling with the k-th flip (PD)."""
    M = PAPER_M_PRINTED if M is None else M
    out = Path(out)
    mappings = [model_rig("slider_crank", replace(paper_rig(crank), parameters={"M": M}), install)
                for crank in EXPERIMENT["crank_lengths_in"]]
    fixed = {k: v for k, v in mappings[0].parameters.items() if k != "R1"}
    if any({k: v for k, v in m.parameters.items() if k != "R1"} != fixed for m in mappings):
        raise ValueError("the experiment's cranks map onto different fixed parameters: " +
                         "; ".join(str(m.parameters) for m in mappings))
    rig = mappings[0]
    V_max = rig.V_from_rpm(rpm_max)
    R1s = [m.parameters["R1"] for m in mappings]
    curves, cases = run_sweep("slider_crank", fixed, R1s, 0.1, V_max, out,
                              workers=workers, install=install, progress=progress)
    failed = [c for c in cases if c.status == "failed"]
    if failed:
        raise RuntimeError("experiment cases failed: " + "; ".join(f"{c.out.name}: {c.message}" for c in failed))
    for case, mapping in zip(cases, mappings):
        write_rig(case.out, mapping)
    result = []
    for crank_in, R1, curve in zip(EXPERIMENT["crank_lengths_in"], R1s, curves):
        reported = [e for e in EXPERIMENT_EVENTS if abs(e.crank_length_in - crank_in) < 1e-9]
        rows = []
        for kind in ("LP", "PD"):
            computed = [rig.rpm_from_V(e.V) for e in curve.events_of(kind)]
            mine = [e for e in reported if e.type == kind]
            if kind == "PD" and any(e.rpm_low != e.rpm_high for e in mine):
                # "between 1400 and 1467 rpm": the period-2 zone's two ends
                for e in mine:
                    rows.append((e, computed[0] if computed else None, "low end"))
                    rows.append((e, computed[1] if len(computed) > 1 else None, "high end"))
            else:
                for k, e in enumerate(mine):
                    rows.append((e, computed[k] if len(computed) > k else None, ""))
        result.append(ExperimentCase(crank_in, R1, curve, rows))
    return result


def experiment_table(cases: list[ExperimentCase]) -> tuple[str, str]:
    """(CSV, Markdown) of the paper's section 4.1.2 speeds next to the computed ones."""
    rows = []
    for case in cases:
        for e, rpm, which in case.comparisons:
            paper = e.rpm_low if which in ("", "low end") else e.rpm_high
            err = relative_error(rpm, paper)
            cv = "" if rpm is None else f"{rpm:.1f}"
            es = "" if err is None else f"{err:.2e}"
            label = e.type + (f" ({which})" if which else "")
            rows.append(([f"{case.crank_length_in:g}", f"{case.R1:.6f}", e.type, which, f"{paper:g}", cv, es,
                          f"{e.rel_tol:g}", f'"{e.source}"'],
                         [f"{case.crank_length_in:g}", f"{case.R1:.5f}", label, f"{paper:g}", cv or "not found",
                          es or "-", f"{e.rel_tol:g}"]))
    return csv_and_markdown(
        ["crank_in", "R1", "type", "which", "paper_rpm", "computed_rpm", "relative_error", "tolerance", "source"],
        ["crank [in]", "R1 = a/L", "event", "paper [rpm]", "computed [rpm]", "relative error", "tolerance"], rows)


# The 1 in crank's cascade is computed over this window of crank speed [rpm]: around the
# paper's "period-doubling cascade ... expected near 780 rpm" (section 4.1.2).
CASCADE_RPM = (700.0, 860.0)


def experiment_cascade(cases: list[ExperimentCase], out: Path, levels: int, install: AutoInstall | None = None,
                       workers: int | None = None) -> str:
    """The period-doubling cascade of the 1 in crank near 780 rpm, in rpm: its figure
    (cascade_1in_rpm.png, the paper's 780 rpm marked) and a paragraph for the table."""
    from ..plotting import plot_cascade

    case = next(c for c in cases if abs(c.crank_length_in - 1.0) < 1e-9)
    rig = model_rig("slider_crank", paper_rig(1.0), install)       # the 1 in crank as a general rig
    values = {k: v for k, v in case.curve.parameters.items() if k in ("M", "F")}
    values.update(R1=case.R1, mu1=PAPER_MU1)
    lo, hi = (rig.V_from_rpm(r) for r in CASCADE_RPM)
    result = compute_cascade("slider_crank", values, lo, hi, out / "cascade_1in", levels=levels, install=install,
                             workers=workers)
    write_rig(out / "cascade_1in", rig)
    plot_cascade(result.branches, out / "cascade_1in_rpm.png",
                 f"1 in crank (R1 = {case.R1:.4f}, M = {values['M']:g}): period doubling near 780 rpm",
                 x_scale=rig.rpm_from_V(1.0), y_scale=paper_experiment_rig().deflection(1.0, "in"),
                 xlabel="crank speed [rpm]",
                 ylabel="mid-span rod deflection [in]", marks=((780.0, "paper: cascade expected near 780 rpm"),))
    lines = [f"Period-doubling cascade of the 1 in crank between {CASCADE_RPM[0]:g} and {CASCADE_RPM[1]:g} rpm "
             f"(`cascade_1in/`, `cascade_1in_rpm.png`); the paper: \"a period-doubling cascade is expected\" "
             f"near 780 rpm.", ""]
    # what is not settled first: every change no AUTO run located, with its branch and period
    unresolved = [(b, u) for b in result.branches for u in b.curve.unresolved]
    if unresolved:
        lines += [f"**{len(unresolved)} stability changes not located** (`cascade_1in/cascade.json`, \"unresolved\"):"]
        lines += [f"- branch {b.number}, period {b.period}: {u.kind} between {rig.rpm_from_V(u.V[0]):.1f} and "
                  f"{rig.rpm_from_V(u.V[1]):.1f} rpm ({u.reason})" for b, u in unresolved] + [""]
    for b in result.branches:
        flips = [e for e in b.curve.events if e.type == "PD"]
        stable = "stable somewhere" if b.curve.stable.any() else "unstable throughout"
        lines.append(f"- branch {b.number}, period {b.period}" + (
            f", born at the flip at {rig.rpm_from_V(b.origin.V):.1f} rpm" if b.origin is not None else "")
            + f" ({stable}): flips at " + (", ".join(f"{rig.rpm_from_V(e.V):.1f}" for e in flips) or "none")
            + " rpm")
    for seq in result.sequences:
        rpm = [rig.rpm_from_V(v) for v in seq.V]
        lines.append(f"- successive flips, periods {'-'.join(str(p) for p in seq.periods)}: "
                     + ", ".join(f"{r:.1f}" for r in rpm) + " rpm; Feigenbaum ratios "
                     + (", ".join(f"{d:.3g}" for d in seq.deltas) or "(one pair: 4.669 assumed)")
                     + (f"; a converging cascade, accumulating near {rig.rpm_from_V(seq.V_accumulation):.1f} rpm"
                        if seq.converging else "; not a converging cascade (the flips do not close in on one speed)"))
    cascades = [seq for seq in result.sequences if seq.converging]
    lines.append("")
    if cascades:
        for seq in cascades:
            at = rig.rpm_from_V(seq.V_accumulation)
            below = [e for e in result.branches[0].curve.events if e.type == "PD" and e.V < seq.V_accumulation]
            text = (f"What this says of the paper's sentence: the computed period-doubling cascade closes in on "
                    f"{at:.0f} rpm ({(at - 780.0) / 780.0:+.1%} from the paper's 780), its flips following one "
                    f"another from {rig.rpm_from_V(seq.V[0]):.0f} rpm as the speed comes down.")
            for e in below:
                born = next((b for b in result.branches if b.origin is e), None)
                near = None
                if born is not None and len(born.curve.V):
                    k = int(np.argmin(np.abs(born.curve.V - e.V)))
                    near = bool(born.curve.stable[k])
                text += (f" Run up in speed from below, the period-1 orbit loses stability first at its flip at "
                         f"{rig.rpm_from_V(e.V):.1f} rpm, below the cascade"
                         + ("" if near is None else ", where the period-2 orbit born is "
                            + ("stable (a supercritical flip)." if near else "unstable (a subcritical flip: no "
                               "stable period-2 orbit takes over there)."))
                         )
            lines.append(text)
    else:
        lines.append("What this says of the paper's sentence: no converging cascade was found in this window.")
    return "\n".join(lines) + "\n"


def experiment_study(out: Path, *, M: float | None = None, cascade_levels: int = 0,
                     install: AutoInstall | None = None, workers: int | None = None):
    """The whole section 4.1.2 study into `out`: Fig. 6 in rpm, ``events_vs_paper.csv``
    and ``.md`` (with the cascade's paragraph when `cascade_levels`), as a
    `studies.paper.Study`."""
    from ..atomic import write_text_atomic
    from ..plotting import plot_experiment
    from .paper import Study

    out = Path(out)
    cases = compute_experiment(out, M=M, install=install, workers=workers)
    fig = out / "fig6_resonance_curves_rpm.png"
    plot_experiment(cases, paper_experiment_rig(), fig,
                    "Slider-crank apparatus of sec. 4.1.2 (M = 9.2, 38 Hz rod), paper Fig. 6")
    csv, md = experiment_table(cases)
    if cascade_levels:
        md += "\n" + experiment_cascade(cases, out, cascade_levels, install, workers)
    write_text_atomic(out / "events_vs_paper.csv", csv)
    write_text_atomic(out / "events_vs_paper.md", md)
    files = [fig, out / "events_vs_paper.md"] + ([out / "cascade_1in_rpm.png"] if cascade_levels else [])
    return Study(md, files, [(f"{case.crank_length_in:g} in crank", case.curve) for case in cases])
