"""The stability boundaries of a model in the plane of the crank speed V and one of its
parameters p (paper Figs. 5 and 9: p = R1, the default; S3, M, ... alike): seed curves
(`sweep.run_sweep`), a locus (`loci.compute_locus`) from every fold, flip and torus no
earlier locus explains, curves added where the loci's arrangement changes between
curves, and the files ``sweep_events.csv`` and ``loci.csv`` (their columns named for p).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.boundaries import (Locus, boundary_events, label_events, locus_of, retraces, write_loci_csv,
                                   write_sweep_events_csv)
from ..analysis.zones import uncovered
from ..atomic import write_atomic
from ..continuation.curve import DEFAULT_AMP_MAX
from ..continuation.model import prepare_model
from ..fortfiles import ParseError
from ..progress import Say, quiet, to_stderr
from ..runner import AutoError, AutoInstall
from .loci import compute_locus
from .sweep import check_parameter, default_parameter, run_sweep


@dataclass(frozen=True)
class Boundaries:
    """Events, loci and curves of one p-V study (paper Fig. 5: p = R1), `parameter`
    naming p and `span` its range.

    `points` are the LP, PD and TR events of every curve; `seeds` the values of p of the
    curves whose events seeded the loci; `missed` the events of the other curves (a
    cross-checking sweep) that no locus seeded from the seed curves explains: each of
    them seeded a locus of its own; `fills` the values of p of the curves added where
    the loci's arrangement changes."""

    parameter: str
    span: tuple
    points: list
    loci: list
    curves: list
    cases: list
    seeds: tuple = ()
    missed: list = field(default_factory=list)
    fills: tuple = ()
    label: str = ""          # how a figure names the parameter (`parameter_label`)


# Seed curves of a boundary map by default (`seed_values`).
DEFAULT_BOUNDARY_SEEDS = 4
# Curves added where the loci's arrangement changes between curves: at most FILL_CURVES
# in each of FILL_ROUNDS rounds, in intervals wider than FILL_MIN_GAP of the map's range.
FILL_CURVES = 6
FILL_ROUNDS = 2
FILL_MIN_GAP = 0.01


def sweep_grid(lo: float, hi: float, step: float) -> list[float]:
    """lo, lo + step, ..., never past hi (rounded to 1e-10): a cross-check sweep's values."""
    if not step > 0:
        raise ValueError(f"the sweep's step must be > 0, got {step}")
    n = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return [round(lo + k * step, 10) for k in range(n)]


def seed_values(lo: float, hi: float, n: int = DEFAULT_BOUNDARY_SEEDS) -> list[float]:
    """n values at the middles of n equal parts of [lo, hi] (rounded to 4 decimals, more
    for a range narrower than 0.1): the seed curves of a boundary map.  For the paper's
    Fig. 5 range of R1, 0.01-0.25, they are 0.04, 0.10, 0.16, 0.22: every locus of that
    map crosses one of them; for M from 1 to 10, 2.125, 4.375, 6.625, 8.875."""
    if not lo < hi or n < 1:
        raise ValueError(f"seed values need lo < hi and n >= 1; got lo={lo}, hi={hi}, n={n}")
    digits = max(4, 3 - int(math.floor(math.log10(hi - lo))))
    return list(dict.fromkeys(round(lo + (k + 0.5) * (hi - lo) / n, digits) for k in range(n)))


# The crank-length range of a map over the default parameter when none is given: the
# paper's Fig. 5 (R1 from 0.01 to 0.25).
DEFAULT_SPAN = (0.01, 0.25)


def map_request(name: str, over, crank, parameters: dict) -> tuple[str, tuple, dict]:
    """(parameter, (a, b), the other parameters) of a map request, checked for its form
    (the ranges themselves by `check_map_range`).  `over` is ``(NAME, a, b)``, or None
    for a map over the model's crank length (`sweep.default_parameter`) whose range is
    `crank` ``(a, b)`` (default `DEFAULT_SPAN`); with `over` given, `crank` is a value of
    the crank length instead, like any fixed parameter in `parameters`."""
    crank_name = default_parameter(name)
    fixed = dict(parameters)
    if over is None:
        parameter, span = crank_name, DEFAULT_SPAN if crank is None else crank
        try:
            lo, hi = (float(x) for x in span)
        except (TypeError, ValueError):
            raise ValueError(f"{crank_name} is the crank-length range of the map: give it as {crank_name}=(a, b), "
                             f"got {span!r}") from None
    else:
        try:
            parameter, lo, hi = over
            parameter, lo, hi = str(parameter), float(lo), float(hi)
        except (TypeError, ValueError):
            raise ValueError(f"over takes (NAME, a, b), a parameter and its range, got {over!r}") from None
        if crank is not None:
            if parameter == crank_name:
                raise ValueError(f"{crank_name} is the map's parameter (over={over!r}): give its range once")
            fixed[crank_name] = crank
    if parameter in fixed:
        raise ValueError(f"{parameter} is the parameter the map runs over: give its range, not a value")
    return parameter, (lo, hi), fixed


def map_seeds(parameter: str, lo: float, hi: float, n: int, given=None, option: str = "seed_at") -> list[float]:
    """The seed values of a map over `parameter` in [lo, hi]: `given` (named `option` in
    the error), each inside the range, or `seed_values` of `n` seeds."""
    if not lo < hi:
        raise ValueError(f"the map's range of {parameter} needs a < b, got {lo:g}..{hi:g}")
    if given is not None:
        seeds = [float(r) for r in given]
        if not seeds or any(not lo <= r <= hi for r in seeds):
            raise ValueError(f"{option} must be values of {parameter} inside the range {lo:g}..{hi:g}, "
                             f"got {list(given)}")
        return seeds
    if int(n) < 1:
        raise ValueError(f"seeds takes a number of seed curves >= 1, got {n}")
    return seed_values(lo, hi, int(n))


def parameter_label(table, parameter: str) -> str:
    """How a figure's axis names `parameter`: its description and, where the table gives
    one, its meaning ("crank length over the reference link's length, R1 = a1 / L")."""
    valid = next(r for r in table.ranges if r.name == parameter)
    if valid.meaning and valid.meaning != valid.description:
        return f"{valid.description}, {parameter} = {valid.meaning}"
    return f"{valid.description}, {parameter}"


def check_map_range(name: str, table, parameter: str, lo: float, hi: float) -> tuple[float, float]:
    """(lo, hi) as floats if they make a range lo < hi of `parameter` inside its valid
    range (the model's `ParameterTable`); else a one-line ValueError naming the
    parameter and both ranges.  Before any work."""
    check_parameter(name, table, parameter)
    valid = next(r for r in table.ranges if r.name == parameter)
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ValueError(f"the map's range of {parameter} takes two numbers a < b, got {lo!r}, {hi!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"the map's range of {parameter} needs a < b, got {lo:g}..{hi:g} "
                         f"({parameter} is valid in {valid.range_text})")
    if not (valid.contains(lo) and valid.contains(hi)):
        raise ValueError(f"the map's range {parameter} = {lo:g}..{hi:g} leaves {parameter}'s valid range "
                         f"{valid.range_text} ({valid.meaning})")
    return lo, hi


def compute_boundaries(
    name: str,
    values: dict,
    at,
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
    span: tuple[float, float] | None = None,
    sweep_values=None,
    fill: bool = True,
    parameter: str | None = None,
) -> Boundaries:
    """Stability boundaries in the (p, V) plane of `parameter` (default: the crank length,
    `sweep.default_parameter`: R1) and the crank speed: AUTO loci (ISW=2) continued in
    (V, p) from the events of the seed curves at the values `at` of p, over `span`
    (default: the curves' own range), each from an event that no earlier locus passes
    within `tol` of.  `values` holds the other parameters.

    With `sweep_values`, curves at those values of p too (in the same parallel sweep):
    a cross-check.  Their events that no seed locus explains are listed in `missed` and
    seed loci of their own, after the seed curves'.  With `fill`, curves are added (in
    `fills`) in every interval of p between the breakpoints of the loci's arrangement
    that holds none (`analysis.zones.uncovered`), so that each zone is known there.

    Writes ``sweep_events.csv`` (every curve's events) and ``loci.csv`` in `out`
    (atomically), their columns named for p; the curves are in ``out/<p>_*/`` and the
    loci's AUTO files in ``out/loci/``."""
    say = progress or quiet
    out = Path(out)
    install = install or AutoInstall.locate()
    parameter = parameter or default_parameter(name)
    seeds = list(dict.fromkeys(float(r) for r in at))
    checks = [float(r) for r in (sweep_values or ()) if float(r) not in seeds]
    every = seeds + checks
    if not seeds:
        raise ValueError(f"a boundary map needs at least one seed value of {parameter}")
    if parameter in values:
        raise ValueError(f"{parameter} is the parameter the map runs over: give its range, not a value "
                         f"({parameter} = {values[parameter]!r})")
    model = prepare_model(name, install)
    lo, hi = span if span is not None else (float(min(every)), float(max(every)))
    if span is not None or hi > lo:
        lo, hi = check_map_range(name, model.parameters, parameter, lo, hi)
        for end in (lo, hi):                 # the model's own checks (a four-bar's crank) at both ends
            model.parameters.validate({**values, parameter: end})
    outside = [r for r in every if not lo <= r <= hi]
    if outside:
        raise ValueError(f"values of {parameter} {outside} outside the map's range {lo:g}..{hi:g}")
    curves, cases = run_sweep(name, values, every, V_min, V_max, out, amp_max=amp_max, workers=workers,
                              install=install, progress=progress, scheduler=scheduler, parameter=parameter)
    points = [p for c in curves for p in label_events(c, parameter)]
    write_atomic(out / "sweep_events.csv", lambda path: write_sweep_events_csv(points, path, parameter))
    entry = model.entry
    bounds = {parameter: (lo, hi), entry.continuation: (V_min, V_max)}
    loci: list = []
    missed: list = []
    retraced: list = []      # events whose own locus retraced an earlier one: on that locus

    def continue_loci(group, role):
        """Loci from the events of `group` that no locus so far explains."""
        for curve in group:
            for event, point in zip(boundary_events(curve), label_events(curve, parameter)):
                if locus_of(point, loci, tol) is not None:
                    continue
                tag = f"locus{len(loci) + 1}"
                say(f"[{name}] {tag}: continuing {point.label} ({event.type}) of {role} curve {parameter} = "
                    f"{point.p:g}, {entry.continuation} = {point.V:.5g} in ({entry.continuation}, {parameter})")
                try:
                    found = compute_locus(model, curve, event, parameter, bounds, amp_max, out / "loci", tag,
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

    continue_loci([c for c in curves if float(c.parameters[parameter]) in seeds], "seed")
    continue_loci([c for c in curves if float(c.parameters[parameter]) not in seeds], "sweep")
    # Zones follow the loci between the values of p where the loci's arrangement
    # changes (analysis.zones.breakpoints); an interval between two of them that holds no
    # curve gets one, so that its zones are known, not guessed.
    fills: list[float] = []
    for _ in range(FILL_ROUNDS if fill else 0):
        have = [float(c.parameters[parameter]) for c in curves] + [c.p for c in cases if c.status == "failed"]
        extra = uncovered(loci, have, (lo, hi), FILL_MIN_GAP * (hi - lo))[:FILL_CURVES]
        if not extra:
            break
        say(f"[{name}] {len(extra)} more curve(s) where the loci's arrangement changes between curves: "
            f"{parameter} = " + ", ".join(f"{r:g}" for r in extra))
        more, more_cases = run_sweep(name, values, extra, V_min, V_max, out, amp_max=amp_max, workers=workers,
                                     install=install, progress=progress, scheduler=scheduler, parameter=parameter)
        curves, cases, fills = curves + more, cases + more_cases, fills + extra
        points += [p for c in more for p in label_events(c, parameter)]
        continue_loci(more, "fill")
    write_atomic(out / "sweep_events.csv", lambda path: write_sweep_events_csv(points, path, parameter))
    write_atomic(out / "loci.csv", lambda path: write_loci_csv(loci, path, parameter))
    unexplained = [p for p in points if locus_of(p, loci, tol) is None and p not in retraced]
    check_note = (f"; of the {sum(p.p in checks for p in points)} events of the {len(checks)} cross-check "
                  f"curves, {len(missed)} were on no seed locus") if checks else ""
    say(f"[{name}] {len(points)} events on {len(curves)} curves, {len(loci)} loci; {len(unexplained)} events on no "
        f"locus{check_note}")
    return Boundaries(parameter, (lo, hi), points, loci, curves, cases, tuple(seeds), missed, tuple(fills),
                      parameter_label(model.parameters, parameter))
