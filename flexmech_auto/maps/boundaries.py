"""The stability boundaries of a model in the (R1, V) plane (paper Figs. 5 and 9): seed
curves (`sweep.run_sweep`), a locus (`loci.compute_locus`) from every fold and flip no
earlier locus explains, curves added where the loci's arrangement changes between
curves, and the files ``sweep_events.csv`` and ``loci.csv``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.boundaries import Locus, label_events, locus_of, retraces, write_loci_csv, write_sweep_events_csv
from ..analysis.zones import uncovered
from ..atomic import write_atomic
from ..continuation.curve import DEFAULT_AMP_MAX
from ..continuation.model import prepare_model
from ..fortfiles import ParseError
from ..progress import Say, quiet, to_stderr
from ..runner import AutoError, AutoInstall
from .loci import compute_locus
from .sweep import run_sweep


@dataclass(frozen=True)
class Boundaries:
    """Events, loci and curves of one R1-V study (paper Fig. 5).

    `points` are the LP and PD events of every curve; `seeds` the crank lengths of the
    curves whose events seeded the loci; `missed` the events of the other curves (a
    cross-checking sweep) that no locus seeded from the seed curves explains: each of
    them seeded a locus of its own."""

    points: list
    loci: list
    curves: list
    cases: list
    seeds: tuple = ()
    missed: list = field(default_factory=list)
    fills: tuple = ()


# Seed curves of a boundary map by default (`seed_crank_lengths`).
DEFAULT_BOUNDARY_SEEDS = 4
# Curves added where the loci's arrangement changes between curves: at most FILL_CURVES
# in each of FILL_ROUNDS rounds, in intervals wider than FILL_MIN_GAP of the R1 range.
FILL_CURVES = 6
FILL_ROUNDS = 2
FILL_MIN_GAP = 0.01


def crank_length_grid(lo: float, hi: float, step: float) -> list[float]:
    """lo, lo + step, ..., never past hi (rounded to 1e-10): a sweep's crank lengths."""
    if not step > 0:
        raise ValueError(f"the sweep's step in R1 must be > 0, got {step}")
    n = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return [round(lo + k * step, 10) for k in range(n)]


def seed_crank_lengths(lo: float, hi: float, n: int = DEFAULT_BOUNDARY_SEEDS) -> list[float]:
    """n crank lengths at the middles of n equal parts of [lo, hi] (rounded to 1e-4):
    the seed curves of a boundary map.  For the paper's Fig. 5 range 0.01-0.25 they are
    0.04, 0.10, 0.16, 0.22: every locus of that map crosses one of them."""
    if not (0 < lo < hi) or n < 1:
        raise ValueError(f"seed crank lengths need 0 < lo < hi and n >= 1; got lo={lo}, hi={hi}, n={n}")
    return list(dict.fromkeys(round(lo + (k + 0.5) * (hi - lo) / n, 4) for k in range(n)))


def compute_boundaries(
    name: str,
    values: dict,
    R1_values,
    V_min: float,
    V_max: float,
    out: str | os.PathLike,
    *,
    amp_max: float = DEFAULT_AMP_MAX,
    workers: int | None = None,
    install: AutoInstall | None = None,
    progress: Say | None = to_stderr,
    scheduler: str | None = None,
    tol: float = 1e-3,
    R1_range: tuple[float, float] | None = None,
    sweep_values=None,
    fill: bool = True,
) -> Boundaries:
    """Stability boundaries in the (R1, V) plane: AUTO loci (ISW=2) continued from the
    events of the seed curves at `R1_values`, over `R1_range` (default: the curves' own
    range), each from an event that no earlier locus passes within `tol` of.

    With `sweep_values`, curves at those crank lengths too (in the same parallel sweep):
    a cross-check.  Their events that no seed locus explains are listed in `missed` and
    seed loci of their own, after the seed curves'.  With `fill`, curves are added (in
    `fills`) in every interval of R1 between the breakpoints of the loci's arrangement
    that holds none (`analysis.zones.uncovered`), so that each zone is known there.

    Writes ``sweep_events.csv`` (every curve's events) and ``loci.csv`` in `out`
    (atomically); the curves are in ``out/R1_*/`` and the loci's AUTO files in
    ``out/loci/``."""
    say = progress or quiet
    out = Path(out)
    install = install or AutoInstall.locate()
    seeds = list(dict.fromkeys(float(r) for r in R1_values))
    checks = [float(r) for r in (sweep_values or ()) if float(r) not in seeds]
    curves, cases = run_sweep(name, values, seeds + checks, V_min, V_max, out, amp_max=amp_max, workers=workers,
                              install=install, progress=progress, scheduler=scheduler)
    points = [p for c in curves for p in label_events(c)]
    write_atomic(out / "sweep_events.csv", lambda path: write_sweep_events_csv(points, path))
    model = prepare_model(name, install)
    entry = model.entry
    every = seeds + checks
    lo, hi = R1_range if R1_range is not None else (float(min(every)), float(max(every)))
    bounds = {entry.homotopy: (lo, hi), entry.continuation: (V_min, V_max)}
    loci: list = []
    missed: list = []
    retraced: list = []      # events whose own locus retraced an earlier one: on that locus
    homotopy = entry.homotopy

    def continue_loci(group, role):
        """Loci from the events of `group` that no locus so far explains."""
        for curve in group:
            events = [e for e in curve.events if e.type in ("LP", "PD")]
            for event, point in zip(events, label_events(curve)):
                if locus_of(point, loci, tol) is not None:
                    continue
                tag = f"locus{len(loci) + 1}"
                say(f"[{name}] {tag}: continuing {point.label} ({event.type}) of {role} curve {homotopy} = "
                    f"{point.R1:g}, {entry.continuation} = {point.V:.5g} in ({entry.continuation}, {homotopy})")
                try:
                    found = compute_locus(model, curve, event, bounds, amp_max, out / "loci", tag,
                                          workers=workers or os.cpu_count() or 1)
                except (AutoError, ParseError) as err:  # a locus AUTO cannot follow is reported, the rest go on
                    say(f"[{name}]   {tag} failed: {err}".splitlines()[0])
                    continue
                if found is None:
                    say(f"[{name}]   {tag}: AUTO could not start the locus")
                    continue
                locus = Locus(len(loci) + 1, event.type, *found, seed=point)
                same = retraces(locus, loci, tol)
                if same is not None:
                    # an event a locus's polyline cuts past (near a cusp, where AUTO's
                    # steps are long) continues that very locus again: not kept
                    say(f"[{name}]   {tag} retraces locus{same.number}: not kept")
                    retraced.append(point)
                    continue
                if role == "sweep":
                    missed.append(point)
                loci.append(locus)

    continue_loci([c for c in curves if float(c.parameters[homotopy]) in seeds], "seed")
    continue_loci([c for c in curves if float(c.parameters[homotopy]) not in seeds], "sweep")
    # Zones follow the loci between the crank lengths where the loci's arrangement
    # changes (analysis.zones.breakpoints); an interval between two of them that holds no
    # curve gets one, so that its zones are known, not guessed.
    fills: list[float] = []
    for _ in range(FILL_ROUNDS if fill else 0):
        have = [float(c.parameters[homotopy]) for c in curves] + [c.R1 for c in cases if c.status == "failed"]
        extra = uncovered(loci, have, (lo, hi), FILL_MIN_GAP * (hi - lo))[:FILL_CURVES]
        if not extra:
            break
        say(f"[{name}] {len(extra)} more curve(s) where the loci's arrangement changes between curves: "
            f"{homotopy} = " + ", ".join(f"{r:g}" for r in extra))
        more, more_cases = run_sweep(name, values, extra, V_min, V_max, out, amp_max=amp_max, workers=workers,
                                     install=install, progress=progress, scheduler=scheduler)
        curves, cases, fills = curves + more, cases + more_cases, fills + extra
        points += [p for c in more for p in label_events(c)]
        continue_loci(more, "fill")
    write_atomic(out / "sweep_events.csv", lambda path: write_sweep_events_csv(points, path))
    write_atomic(out / "loci.csv", lambda path: write_loci_csv(loci, path))
    unexplained = [p for p in points if locus_of(p, loci, tol) is None and p not in retraced]
    check_note = (f"; of the {sum(p.R1 in checks for p in points)} events of the {len(checks)} cross-check "
                  f"curves, {len(missed)} were on no seed locus") if checks else ""
    say(f"[{name}] {len(points)} events on {len(curves)} curves, {len(loci)} loci; {len(unexplained)} events on no "
        f"locus{check_note}")
    return Boundaries(points, loci, curves, cases, tuple(seeds), missed, tuple(fills))
