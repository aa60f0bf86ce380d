"""What the modes study (`studies.modes`) writes from its results: the figures
(``modes_curves.png``, ``modes_exact_curves.png``, ``modes_boundaries.png``, drawn by
`plotting_study`), the tables ``modes_events.csv`` and ``modes_events.md``, and the
summary at the top of the latter, written from the results only.  Runs no AUTO.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from ..catalog import model_name
from .compare import EXACT_MATCH_RADIUS, LOCUS_NEAR, MODE_MATCH_RADIUS, SMALL_DEFORMATION
from .mode_resonances import MAX_ORDER
from .modes_case import AMP_MAX, BASE_MODEL, BOUNDARY_R1, BOUNDARY_V, V_MAX, V_MIN, VALUES, ModesStudy

# One mode is "enough" for an event when its speed is within this (relative) of the
# speed with the most modes.
ENOUGH_TOL = 1e-3


def _f(x, fmt=".6f", empty="-"):
    return empty if x is None else format(x, fmt)


def _pct(x, digits=3):
    return "-" if x is None else f"{100 * x:+.{digits}g} %"


def write_figures(study: ModesStudy) -> dict:
    """The study's figures (module docstring), by name: their paths."""
    from ..plotting_study import plot_boundary_panels, plot_curve_panels

    files = {}
    n_label = lambda n: f"{n} mode{'s' if n > 1 else ''}"
    panels = []
    for R1 in study.R1_values:
        drawn = [(study.curves[(model_name(BASE_MODEL, n), R1)], n_label(n)) for n in study.modes
                 if (model_name(BASE_MODEL, n), R1) in study.curves]
        panels.append((f"R1 = {R1:g}", drawn))
    files["curves"] = plot_curve_panels(
        panels, study.out / "modes_curves.png",
        "Slider-crank, M = 2, mu1 = 0.085: resonance curves with " + ", ".join(str(n) for n in study.modes)
        + " bending modes (max|gamma_1|)")
    if study.exact_modes:
        panels = []
        for R1 in study.R1_values:
            drawn = []
            for n in study.exact_modes:
                for kinematics in ("simplified", "exact"):
                    key = (model_name(BASE_MODEL, n, kinematics), R1)
                    if key in study.curves:
                        drawn.append((study.curves[key], f"{n_label(n)}, {kinematics}"))
            panels.append((f"R1 = {R1:g}", drawn))
        files["exact_curves"] = plot_curve_panels(
            panels, study.out / "modes_exact_curves.png",
            "Slider-crank, M = 2, mu1 = 0.085: the paper's simplified kinematics against exact kinematics")
    if study.maps:
        files["boundaries"] = plot_boundary_panels(
            [(m.label, m.boundaries, m.bands) for m in study.maps.values()], study.out / "modes_boundaries.png",
            "Slider-crank instability zones, M = 2, mu1 = 0.085: 1 mode (paper Fig. 5), 2 modes, exact kinematics",
            V_range=(BOUNDARY_V[0] - 0.02, BOUNDARY_V[1]), p_range=(0.0, BOUNDARY_R1[1] * 1.03))
    return files


# ---------------------------------------------------------------------------------------
# Tables and summary
# ---------------------------------------------------------------------------------------

CSV_COLUMNS = ("section", "R1", "group", "type", "model", "n_modes", "kinematics", "V", "amplitude",
               "higher_mode_share", "higher_mode", "bounds_stable", "reference_model", "change", "change_vs_previous", "status",
               "resonance", "resonance_V", "resonance_distance")


def _csv_value(x) -> str:
    if x is None:
        return ""
    if isinstance(x, float):
        return repr(x)
    text = str(x)
    return f'"{text}"' if ("," in text or '"' in text) else text


def tables(study: ModesStudy) -> tuple[str, str]:
    """(modes_events.csv, modes_events.md) of `study`: the summary, one table per crank
    length over the mode counts, one per crank length and mode count of the two
    kinematics, the loci of the other maps against the 1-mode one, and the problems."""
    rows = [",".join(CSV_COLUMNS)]
    ref_name = model_name(BASE_MODEL, study.modes[-1])
    for R1, groups in study.groups.items():
        for g_id, g in enumerate(groups, start=1):
            res = g.resonance
            for n in g.counts:
                e = g.members[n]
                rows.append(",".join(_csv_value(x) for x in (
                    "modes", R1, g_id, g.type, model_name(BASE_MODEL, n), n, "simplified",
                    None if e is None else e.V, None if e is None else e.amplitude,
                    None if e is None else e.share, None if e is None else e.share_mode,
                    None if e is None else e.bounds_stable, ref_name,
                    g.change(n), g.change_from_previous(n), g.status,
                    None if res is None else res.resonance.label, None if res is None else res.resonance.V,
                    None if res is None else res.distance)))
    for (R1, n), pairs in study.kinematics.items():
        for p_id, p in enumerate(pairs, start=1):
            status = "both" if p.simplified and p.exact else ("only simplified" if p.simplified else "only exact")
            for kinematics, e in (("simplified", p.simplified), ("exact", p.exact)):
                rows.append(",".join(_csv_value(x) for x in (
                    "kinematics", R1, p_id, p.type, model_name(BASE_MODEL, n, kinematics), n, kinematics,
                    None if e is None else e.V, None if e is None else e.amplitude,
                    None if e is None else e.share, None if e is None else e.share_mode,
                    None if e is None else e.bounds_stable, model_name(BASE_MODEL, n),
                    p.change if kinematics == "exact" else None,
                    None, status, None, None, None)))
    csv = "\n".join(rows) + "\n"

    md = [study.summary, ""]
    counts = study.modes
    md += ["## Events over the mode counts", "",
           f"Each row is one event followed over the mode counts (same type, nearest in (V, amplitude) within "
           f"{MODE_MATCH_RADIUS:g}).  Changes are relative to the speed with {counts[-1]} modes; "
           f"'share' is max|gamma_k| / max|gamma_1| (largest k >= 2, with k) on the event's orbit with the most modes "
           f"that have it; 'stable side': the orbit on one side of the event is stable (the curve loses its "
           f"stability there).  Resonances: V = k^2/n, 2k^2/n, (j^2+k^2)/n, n <= {MAX_ORDER}, involving a mode "
           f">= 2.", ""]
    for R1, groups in study.groups.items():
        md += [f"### R1 = {R1:g}", ""]
        head = ["#", "type"] + [f"V, {n} mode{'s' if n > 1 else ''}" for n in counts] + \
               [f"{n} vs {counts[-1]}" for n in counts[:-1]] + [f"amplitude ({counts[-1]})", "share (k)",
                                                                 "stable side", "note"]
        md += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for g_id, g in enumerate(groups, start=1):
            rep = g.representative
            share = "-" if rep.share is None else f"{rep.share:.3f} ({rep.share_mode})"
            note = "" if g.status == "all" else g.status
            if g.resonance is not None:
                note += f"; nearest resonance: {g.resonance.text}"
            cells = [str(g_id), g.type] + [_f(g.V(n)) for n in counts] + \
                    [_pct(g.change(n)) for n in counts[:-1]] + [f"{rep.amplitude:.4f}", share,
                                                                 {True: "yes", False: "no", None: "?"}[rep.bounds_stable],
                                                                 note]
            md.append("| " + " | ".join(cells) + " |")
        md.append("")
    if study.kinematics:
        md += ["## Simplified against exact kinematics", "",
               f"Events matched by type, nearest in (V, amplitude) within {EXACT_MATCH_RADIUS:g}; change = "
               f"(V_exact - V_simplified) / V_simplified.", ""]
        for (R1, n), pairs in study.kinematics.items():
            md += [f"### R1 = {R1:g}, {n} mode{'s' if n > 1 else ''}", "",
                   "| type | V simplified | V exact | change | amplitude simplified | amplitude exact |",
                   "|---|---|---|---|---|---|"]
            for p in pairs:
                md.append(f"| {p.type} | {_f(p.simplified and p.simplified.V)} | {_f(p.exact and p.exact.V)} | "
                          f"{_pct(p.change)} | {_f(p.simplified and p.simplified.amplitude, '.4f')} | "
                          f"{_f(p.exact and p.exact.amplitude, '.4f')} |")
            md.append("")
    if study.maps:
        ref = next(iter(study.maps.values()))
        md += ["## Boundary maps", "",
               f"R1 {BOUNDARY_R1[0]:g}..{BOUNDARY_R1[1]:g}, V {BOUNDARY_V[0]:g}..{BOUNDARY_V[1]:g}, default seeds "
               f"(R1 = {', '.join(f'{r:g}' for r in ref.boundaries.seeds)}).", "",
               "| map | model | curves | loci | events | events on no locus | time (s) |", "|---|---|---|---|---|---|---|"]
        for m in study.maps.values():
            b = m.boundaries
            md.append(f"| {m.label} | {m.model} | {len(b.curves)} | {len(b.loci)} | {len(b.points)} | {m.off_locus} | "
                      f"{m.seconds:.1f} |")
        md.append("")
        for label in study.offsets:
            near = EXACT_MATCH_RADIUS if "exact" in study.maps[label].model else LOCUS_NEAR
            for title, rows_, other in ((f"Loci of the {label} map against the {ref.label} map", study.offsets[label],
                                         ref.label),
                                        (f"Loci of the {ref.label} map against the {label} map",
                                         study.offsets_back[label], label)):
                md += [f"### {title}", "",
                       f"|dV| at equal R1 to the nearest locus of the same type of the {other} map, where one crosses "
                       f"within {near:g}.", "",
                       f"| locus | type | R1 range | V range | points with max abs(gamma_1) <= {SMALL_DEFORMATION:g} | "
                       "points with a counterpart | counterpart | median abs(dV) | 95 % abs(dV) | max abs(dV) | "
                       "max abs(dV)/V | curves' events on it (bounding a stable orbit) |",
                       "|---|---|---|---|---|---|---|---|---|---|---|---|"]
                own = study.maps[label if rows_ is study.offsets[label] else ref.label].on_loci
                for o in rows_:
                    n_on, n_stable = own.get(o.locus, (0, 0))
                    md.append(f"| {o.locus} | {o.type} | {o.R1_range[0]:.3f}-{o.R1_range[1]:.3f} | "
                              f"{o.V_range[0]:.3f}-{o.V_range[1]:.3f} | {o.small}/{o.points} | {o.matched}/{o.points} | "
                              f"{o.counterpart if o.counterpart is not None else '-'} | {_f(o.median_dV, '.2e')} | "
                              f"{_f(o.p95_dV, '.2e')} | {_f(o.max_dV, '.2e')} | {_f(o.max_relative, '.2e')} | "
                              f"{n_on} ({n_stable}) |")
                md.append("")
    md += ["## Problems", ""] + ([f"* {p}" for p in study.problems] or ["None: every curve ran from V_min to its stops "
                                                                          "and every stability change was located."])
    dup = {k: v for k, v in study.duplicates.items() if v}
    if dup:
        md += ["", "Events found twice on one curve (a closed branch swept both ways from its seed), counted once: "
               + "; ".join(f"{name}, R1 = {R1:g}: {v}" for (name, R1), v in dup.items()) + "."]
    md += ["", "## Timings", "", "| step | wall time (s) |", "|---|---|"]
    md += [f"| {k} | {v:.1f} |" for k, v in study.timings.items()]
    return csv, "\n".join(md) + "\n"


def _modes(n: int) -> str:
    return f"{n} mode{'s' if n != 1 else ''}"


def summary_text(study: ModesStudy) -> str:
    """The written summary at the top of modes_events.md, from the results only."""
    counts = study.modes
    first, ref = counts[0], counts[-1]
    lines = ["# The slider-crank with more modes and exact kinematics",
             "",
             f"M = {VALUES['M']:g}, mu1 = {VALUES['mu1']:g}, F = {VALUES['F']:g}, V {V_MIN:g}..{V_MAX:g}, amplitude "
             f"stop {AMP_MAX:g}; R1 = {', '.join(f'{r:g}' for r in study.R1_values)}; "
             f"{', '.join(str(n) for n in counts)} bending modes"
             + (f", exact kinematics with {', '.join(str(n) for n in study.exact_modes)}" if study.exact_modes else "")
             + ".  Written by flexmech_auto.studies.modes from the results below.", "", "## Summary", ""]
    groups = [g for gs in study.groups.values() for g in gs]
    shared = [g for g in groups if g.members[first] is not None and g.members[ref] is not None]
    if shared:
        ch1 = [abs(g.change(first)) for g in shared]
        worst = max(shared, key=lambda g: abs(g.change(first)))
        enough = [g for g in shared if abs(g.change(first)) <= ENOUGH_TOL]
        per_R1 = [f"R1 = {R1:g}: {sum(1 for g in gs if g in shared)} events, at most "
                  f"{100 * max((abs(g.change(first)) for g in gs if g in shared), default=0):.2g} %"
                  for R1, gs in study.groups.items()]
        lines.append(
            f"* **Where one mode is enough.**  Of the {len(shared)} events that the {first}-mode and the "
            f"{ref}-mode curves share, {len(enough)} move by less than {100 * ENOUGH_TOL:g} % from {first} to "
            f"{ref} modes (median {100 * float(np.median(ch1)):.2g} %, largest {100 * max(ch1):.2g} %: the "
            f"{worst.type} at V = {worst.V(ref):.5f}, R1 = {worst.R1:g}).  By crank length: {'; '.join(per_R1)}.")
    steps = []
    for n in counts[1:-1]:
        both = [g for g in groups if g.V(n) is not None and g.V(ref) is not None]
        if both:
            w = max(both, key=lambda g: abs(g.change(n)))
            steps.append(f"the {len(both)} events of the {n}-mode curves that the {ref}-mode ones have too lie "
                         f"within {100 * abs(w.change(n)):.2g} % of them (largest: the {w.type} at V = {w.V(ref):.4f}, "
                         f"R1 = {w.R1:g})")
    if steps:
        lines.append("* **Past one mode** the events converge: " + "; ".join(steps) + ".")
    new = [g for g in groups if g.only_with_more_modes]
    lost = [g for g in groups if g.lost]
    if new:
        by_R1: dict = {}
        for g in new:
            by_R1.setdefault(g.R1, []).append(g)
        shares_new = [g.representative.share for g in new if g.representative.share is not None]
        shares_old = [g.representative.share for g in shared if g.representative.share is not None]
        modes_new = sorted({g.representative.share_mode for g in new if g.representative.share_mode is not None})
        text = (f"* **Where it is not.**  {len(new)} events appear only with more modes: "
                + "; ".join(f"R1 = {R1:g}: {len(gs)} (V {min(g.representative.V for g in gs):.3f}-"
                            f"{max(g.representative.V for g in gs):.3f}; "
                            + ", ".join(f"{c} from {_modes(k)} on" for k, c in sorted(Counter(g.first for g in gs).items()))
                            + ")" for R1, gs in sorted(by_R1.items())))
        quiet = [r for r in study.groups if r not in by_R1]
        if quiet:
            text += f"; none at R1 = {', '.join(f'{r:g}' for r in quiet)}"
        text += "."
        if shares_new and shares_old:
            text += (f"  On their orbits the higher modes carry max|gamma_k|/max|gamma_1| = {min(shares_new):.3f}-"
                     f"{max(shares_new):.3f} (largest for k = {', '.join(str(k) for k in modes_new)}), against at "
                     f"most {max(shares_old):.3f} at the events one mode has too")
        text += (f"; {sum(g.representative.amplitude > SMALL_DEFORMATION for g in new)} of them lie above the paper's "
                 f"small-deformation limit max|gamma_1| = {SMALL_DEFORMATION:g}.")
        losing = [g for g in new if g.representative.bounds_stable]
        if losing:
            text += (f"  {len(losing)} of them are where a stable orbit loses its stability (the others are "
                     "further multipliers leaving the circle on orbits already unstable): " + ", ".join(
                         f"R1 = {g.R1:g} {g.type} V = {g.representative.V:.4f} (amplitude "
                         f"{g.representative.amplitude:.3f})" for g in losing) + ".")
        else:
            text += "  None of them bounds a stable orbit: they are further multipliers leaving the circle on " \
                    "orbits already unstable."
        lines.append(text)
        near = sorted(new, key=lambda g: (g.R1, g.representative.V))
        lines.append("* **Higher-mode resonances** nearest the new events (linear speeds, crank harmonics n <= "
                     f"{MAX_ORDER}; nearness is telling only against the gap between neighbouring resonances, in the "
                     "table): " + "; ".join(
                         f"R1 = {g.R1:g} {g.type} V = {g.members[g.first].V:.4f}: "
                         f"{g.resonance.resonance.label.split(' (')[0]} (V_res = {g.resonance.resonance.V:.4f}, "
                         f"{g.resonance.distance:+.4f})" for g in near if g.resonance is not None) + ".")
    else:
        lines.append(f"* No event appears only with more modes: one mode finds every event of the {ref}-mode "
                     "curves.")
    if lost:
        lines.append(f"* {len(lost)} events of fewer modes are not on the {ref}-mode curves: " + "; ".join(
            f"R1 = {g.R1:g} {g.type} V = {g.representative.V:.4f} ({g.status})" for g in lost) + ".")
    if study.kinematics:
        pairs = [p for ps in study.kinematics.values() for p in ps]
        both = [p for p in pairs if p.change is not None]
        small = [p for p in both if max(p.simplified.amplitude, p.exact.amplitude) <= SMALL_DEFORMATION]
        only_x = [p for p in pairs if p.simplified is None]
        only_s = [p for p in pairs if p.exact is None]
        if both:
            big = max(both, key=lambda p: abs(p.change))
            text = (f"* **Exact kinematics** moves the {len(both)} events it shares with the simplified kinematics by "
                    f"{100 * min(abs(p.change) for p in both):.2g}-{100 * max(abs(p.change) for p in both):.2g} % "
                    f"(largest: the {big.type} at V = {big.simplified.V:.4f} -> {big.exact.V:.4f}, R1 = {big.R1:g}, "
                    f"{_modes(big.n_modes)}); {sum(p.change < 0 for p in both)} of them to lower speeds")
            if small:
                text += (f"; below max|gamma_1| = {SMALL_DEFORMATION:g}, {len(small)} events move by "
                         f"{100 * min(abs(p.change) for p in small):.2g}-{100 * max(abs(p.change) for p in small):.2g} %")
            text += " (the reading notes estimate 0.5-14 %)."
            if only_x:
                low = [p for p in only_x if p.exact.amplitude <= SMALL_DEFORMATION]
                text += (f"  {len(only_x)} events appear only with exact kinematics (amplitudes "
                         f"{min(p.exact.amplitude for p in only_x):.3f}-{max(p.exact.amplitude for p in only_x):.3f})")
                if low:
                    text += (f", {len(low)} of them below {SMALL_DEFORMATION:g}: " + ", ".join(
                        f"R1 = {p.R1:g} {_modes(p.n_modes)} {p.type} V = {p.exact.V:.4f}" for p in low))
                text += "."
            if only_s:
                text += f"  {len(only_s)} events of the simplified kinematics have no match with the exact one."
            lines.append(text)
    if study.maps:
        ref_map = next(iter(study.maps.values()))
        for label, offs in study.offsets.items():
            back = study.offsets_back[label]
            kept = [o for o in back if o.share >= 0.5]
            newl = [o for o in offs if o.share < 0.5]
            text = (f"* **Boundaries, {label}** ({len(study.maps[label].boundaries.loci)} loci against "
                    f"{len(ref_map.boundaries.loci)}): ")
            if kept:
                text += (f"{len(kept)} of the {len(back)} loci of the {ref_map.label} map have a counterpart along "
                         f"at least half their points, at median |dV| {min(o.median_dV for o in kept):.1e}-"
                         f"{max(o.median_dV for o in kept):.1e}, 95 % of the points within "
                         f"{max(o.p95_dV for o in kept):.1e} and all within {max(o.max_dV for o in kept):.1e} "
                         f"({100 * max(o.max_relative for o in kept):.2g} % of V) at equal R1")
            else:
                text += f"no locus of the {ref_map.label} map has a counterpart along half its points"
            if newl:
                low = [o for o in newl if o.small]
                on = study.maps[label].on_loci
                bounding = [o for o in newl if on.get(o.locus, (0, 0))[1]]
                text += (f"; {len(newl)} loci have none along most of their points (new with this model: R1 "
                         f"{min(o.R1_range[0] for o in newl):.3f}-{max(o.R1_range[1] for o in newl):.3f}, V "
                         f"{min(o.V_range[0] for o in newl):.3f}-{max(o.V_range[1] for o in newl):.3f}), "
                         f"{len(low)} of them with points below max|gamma_1| = {SMALL_DEFORMATION:g}; ")
                if bounding:
                    text += (f"{len(bounding)} of them (loci " + ", ".join(str(o.locus) for o in bounding)
                             + ") carry an event of the map's curves where a stable orbit loses its stability, "
                             "the others only events on orbits already unstable")
                else:
                    text += "none of them carries an event where a stable orbit loses its stability"
            lines.append(text + ".")
    if study.problems:
        cases = sorted({p.split(":")[0] for p in study.problems})
        lines.append(f"* **Problems** ({len(study.problems)}, listed at the end) in: {'; '.join(cases)}.  The events of "
                     "these curves are located; what lies past an early end or at an unresolved change is not.")
    else:
        lines.append("* **Problems**: none; every curve ran to its stops and every stability change was located.")
    return "\n".join(lines)
