"""The slider-crank with more bending modes, and with exact kinematics (issue 12, part 2).

The paper's Fig. 4 case (section 4.1.1: M = 2, mu1 = 0.085, F = 0, V from 0.1 to 1.35,
amplitude stop 0.5) is computed with 1 to 4 pinned-pinned bending modes and with the
exact kinematics (the foreshortening velocity kept in the kinetic energy), at several
crank lengths R1.  The events of the curves (folds LP, flips PD, tori TR) are matched
across the mode counts (same type, nearest in speed and amplitude), so that the change
each mode brings is read off event by event: where one mode is enough, where it is not.

An event that appears only with more modes is labelled by the nearest linear resonance
of a higher mode.  Mode k's scaled natural frequency is k**2 / V per crank radian
(`flexmech_auto.mechanisms.slider_crank`), so at crank harmonic n it resonates near

* V = k**2 / n (primary, n = 1, and superharmonic resonances),
* V = 2 k**2 / n (parametric resonances),
* V = (j**2 + k**2) / n (combination resonances of modes j < k),

and each such event also carries the share of the higher modes on its orbit,
max |gamma_k| / max |gamma_1| (the largest over k >= 2), read from AUTO's output.  These
resonance speeds are linear, zero-amplitude ones: the orbits at the events are large and
their frequencies shifted, so the label says which resonance is nearest and how far it
is (with the gap between its neighbours), not that it is the cause.

`run_modes_study` writes, into `out`:

* ``curves/MODEL/R1_*/``: every curve (`maps.sweep.run_sweep`: resumed when finished);
* ``modes_events.csv`` and ``modes_events.md``: the tables, the latter with a summary
  written from the results;
* ``modes_curves.png`` (a panel per R1, the curves of every mode count overlaid) and
  ``modes_exact_curves.png`` (simplified against exact kinematics);
* ``boundaries/MODEL/`` and ``modes_boundaries.png``: the R1-V boundary maps of 1 mode
  (the paper's Fig. 5), 2 modes and 1 mode with exact kinematics, side by side, and in
  the tables how far the loci of the other maps lie from the 1-mode ones.

The events are matched by `studies.compare` and labelled by `studies.mode_resonances`;
the case and the results are `studies.modes_case`'s, the tables, summary and figures
`studies.modes_report`'s.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable

import numpy as np

from ..analysis.boundaries import locus_of
from ..analysis.resonance import ResonanceCurve
from ..analysis.zones import map_bands
from ..atomic import write_text_atomic
from ..catalog import model_name
from ..maps.boundaries import compute_boundaries, seed_values
from ..maps.sweep import run_sweep
from ..runner import AutoInstall
from .compare import (EXACT_MATCH_RADIUS, LOCUS_NEAR, LOCUS_TOL, case_events, group_by_modes, loci_events,
                      locus_offsets, pair_kinematics)
from .modes_case import (AMP_MAX, BASE_MODEL, BOUNDARY_MAPS, BOUNDARY_R1, BOUNDARY_V, V_MAX, V_MIN, VALUES,
                         BoundaryCase, ModesStudy)
from .modes_report import summary_text, tables, write_figures


def _curve_problems(model: str, R1: float, curve: ResonanceCurve) -> list[str]:
    """Unresolved changes of `curve` (those of one kind told together), and every end of
    a piece that is neither at the speed range's ends nor at the amplitude stop (where
    AUTO's continuation stopped)."""
    out = []
    kinds: dict = {}
    for u in curve.unresolved:
        kinds.setdefault(u.kind, []).append(u)
    for kind, us in kinds.items():
        V = [v for u in us for v in u.V]
        amp = [a for u in us for a in u.amplitude]
        reasons = sorted({u.reason for u in us})
        where = (f"at V = {min(V):.6f}" if max(V) - min(V) < 5e-7 else f"between V = {min(V):.6f} and {max(V):.6f}")
        out.append(f"{model}, R1 = {R1:g}: {len(us)} unresolved {kind} change{'s' if len(us) > 1 else ''} {where} "
                   f"(amplitude {min(amp):.4f}-{max(amp):.4f}): {'; '.join(reasons)}")
    if len(curve.V) and float(np.max(curve.V)) < V_MAX - 1e-5:
        out.append(f"{model}, R1 = {R1:g}: no orbit of the curve reaches V_max = {V_MAX:g} (its largest V is "
                   f"{float(np.max(curve.V)):.4f}): the stretch beyond is not computed")
    for k in range(curve.n_pieces):
        idx = np.flatnonzero(curve.piece == k)
        for end in (idx[0], idx[-1]):
            V, amp = float(curve.V[end]), float(curve.amplitude[end])
            if min(abs(V - V_MIN), abs(V - V_MAX)) <= 1e-5 or amp >= AMP_MAX * (1 - 1e-4):
                continue
            out.append(f"{model}, R1 = {R1:g}: piece {k} ends at V = {V:.6f}, amplitude {amp:.4f}, inside the range "
                       f"and below the amplitude stop (AUTO's continuation stopped there; the curve beyond is not known)")
    return out


def run_modes_study(out, *, install: AutoInstall | None = None, workers: int | None = None,
                    R1_values=(0.04, 0.08, 0.15, 0.2), modes=(1, 2, 3, 4), boundaries: bool = True,
                    progress: Callable[[str], None] | None = print, exact_modes=(1, 2)) -> ModesStudy:
    """The convergence study of the slider-crank (module docstring): the curves of every
    (R1, mode count) and of the exact kinematics at `exact_modes`, the event tables, the
    figures and, with `boundaries`, the three boundary maps.  A script that calls this
    keeps its work under ``if __name__ == "__main__":`` (the sweeps' worker processes).

    `modes` must hold 1 (the reference of "one mode is enough") and at least one more
    count; `exact_modes` (possibly empty) must be among `modes`."""
    say = progress or (lambda m: None)
    modes = tuple(sorted(dict.fromkeys(int(n) for n in modes)))
    exact_modes = tuple(sorted(dict.fromkeys(int(n) for n in exact_modes)))
    R1_values = tuple(dict.fromkeys(float(r) for r in R1_values))
    if len(modes) < 2 or modes[0] != 1:
        raise ValueError(f"modes must hold 1 and at least one more count, got {modes}")
    if not set(exact_modes) <= set(modes):
        raise ValueError(f"exact_modes {exact_modes} must be among modes {modes}")
    if not R1_values:
        raise ValueError("R1_values is empty")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    install = install or AutoInstall.locate()
    wall = time.perf_counter()
    timings: dict = {}
    problems: list[str] = []
    curves: dict = {}
    duplicates: dict = {}

    cases = [(n, "simplified") for n in modes] + [(n, "exact") for n in exact_modes]
    for n, kinematics in cases:
        name = model_name(BASE_MODEL, n, kinematics)
        t = time.perf_counter()
        say(f"[modes] {name}: curves at R1 = " + ", ".join(f"{r:g}" for r in R1_values))
        got, sweep_cases = run_sweep(name, VALUES, R1_values, V_MIN, V_MAX, out / "curves" / name, amp_max=AMP_MAX,
                                     workers=workers, install=install, progress=say)
        timings[f"curves {name}"] = time.perf_counter() - t
        for c in sweep_cases:
            if c.status == "failed":
                problems.append(f"{name}, R1 = {c.p:g}: the curve failed: {c.message}")
        for curve in got:
            R1 = float(curve.parameters["R1"])
            curves[(name, R1)] = curve
            problems += _curve_problems(name, R1, curve)

    events: dict = {}
    for key, curve in curves.items():
        events[key], duplicates[key] = case_events(curve)

    groups: dict = {}
    for R1 in R1_values:
        keys = {n: (model_name(BASE_MODEL, n), R1) for n in modes}
        per_count = {n: events[key] for n, key in keys.items() if key in events}
        if len(per_count) == len(modes):
            groups[R1] = group_by_modes(per_count, R1)
    pairs: dict = {}
    for R1 in R1_values:
        for n in exact_modes:
            s, x = (model_name(BASE_MODEL, n), R1), (model_name(BASE_MODEL, n, "exact"), R1)
            if s in events and x in events:
                pairs[(R1, n)] = pair_kinematics(events[s], events[x], R1, n)

    maps: dict = {}
    offsets: dict = {}
    offsets_back: dict = {}
    if boundaries:
        seeds = seed_values(*BOUNDARY_R1)
        for n, kinematics in BOUNDARY_MAPS:
            name = model_name(BASE_MODEL, n, kinematics)
            label = f"{n} mode{'s' if n > 1 else ''}" + (", exact kinematics" if kinematics == "exact" else "")
            if (n, kinematics) == BOUNDARY_MAPS[0]:
                label += " (paper Fig. 5)"
            t = time.perf_counter()
            say(f"[modes] {name}: boundary map R1 {BOUNDARY_R1[0]:g}..{BOUNDARY_R1[1]:g}, "
                f"V {BOUNDARY_V[0]:g}..{BOUNDARY_V[1]:g}")
            b = compute_boundaries(name, VALUES, seeds, *BOUNDARY_V, out / "boundaries" / name, amp_max=AMP_MAX,
                                   workers=workers, install=install, progress=say, span=BOUNDARY_R1)
            bands = map_bands(b.curves, b.loci, BOUNDARY_R1, BOUNDARY_V, b.parameter)
            seconds = time.perf_counter() - t
            timings[f"boundaries {name}"] = seconds
            off = sum(locus_of(p, b.loci, LOCUS_TOL) is None for p in b.points)
            for c in b.cases:
                if c.status == "failed":
                    problems.append(f"{name} map, R1 = {c.p:g}: the curve failed: {c.message}")
            if off:
                problems.append(f"{name} map: {off} of its {len(b.points)} events lie on no locus "
                                f"(within {LOCUS_TOL:g})")
            for locus in b.loci:
                R1 = np.asarray(locus.p, float)
                if len(R1) and (R1.min() < BOUNDARY_R1[0] - 1e-3 or R1.max() > BOUNDARY_R1[1] + 1e-3):
                    problems.append(f"{name} map: locus {locus.number} ({locus.type}) runs over R1 = "
                                    f"{R1.min():.4f}-{R1.max():.4f}, past the map's range (AUTO did not stop at "
                                    f"its bound); only its points inside the range are compared and drawn")
            maps[label] = BoundaryCase(label, name, b, bands, seconds, off, loci_events(b))
        reference = next(iter(maps.values()))
        for label, m in list(maps.items())[1:]:
            near = EXACT_MATCH_RADIUS if "exact" in m.model else LOCUS_NEAR
            offsets[label] = locus_offsets(m.boundaries.loci, reference.boundaries.loci, near, BOUNDARY_R1)
            offsets_back[label] = locus_offsets(reference.boundaries.loci, m.boundaries.loci, near, BOUNDARY_R1)

    study = ModesStudy(out, R1_values, modes, exact_modes, curves, groups, pairs, maps, offsets, offsets_back,
                       duplicates, problems, "", timings)
    t = time.perf_counter()
    study.files.update(write_figures(study))
    timings["figures"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - wall
    study.summary = summary_text(study)
    csv, md = tables(study)
    write_text_atomic(out / "modes_events.csv", csv)
    write_text_atomic(out / "modes_events.md", md)
    study.files["csv"] = out / "modes_events.csv"
    study.files["md"] = out / "modes_events.md"
    say(f"[modes] wrote {', '.join(str(p) for p in study.files.values())} in {timings['total']:.1f} s")
    return study
