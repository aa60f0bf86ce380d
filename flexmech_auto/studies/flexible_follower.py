"""The four-bar with a flexible follower (issue 12, part 3): what a second flexible link
adds to the paper's section 4.2.

The paper's Fig. 8 four-bar (R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01) is computed with its
rigid follower (`four_bar`) and with a flexible one (`four_bar_2flex`) of bending
stiffness S3 = EI3 / EI = 1, 3 and 10 times the coupler's.  The follower's first mode
then has ``r = sqrt(S3 / (M R3**3))`` times the coupler's first frequency (1.21, 2.09
and 3.82), so new resonances appear near

* V = r / n and V = 2 r / n (the follower's primary and parametric resonances at crank
  harmonic n),
* V = (1 + r) / n and V = |r - 1| / n (combinations with the coupler's mode),

and the coupler's own resonances (V = 1 / n, 2 / n) move as the two links share the
energy.  These are the linear, uncoupled speeds; an event is labelled with the nearest
one, not explained by it.

`run_flexible_follower_study` writes into `out`:

* ``curves/MODEL/R1_*/``: the resonance curves at the Fig. 8 crank lengths;
* ``boundaries/MODEL/``: the R1-V maps over the Fig. 9 range;
* ``follower_events.csv`` / ``follower_events.md``: every event of the flexible-follower
  curves matched to the rigid follower's (moved, added, gone), and how far each locus of
  a flexible-follower map lies from the rigid map's (the zones a flexible follower adds
  or moves), with a summary written from the results;
* ``follower_curves.png`` and ``follower_boundaries.png``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..analysis.zones import map_bands
from ..atomic import write_text_atomic
from ..mechanisms.four_bar_2flex import CONVENTIONS
from ..maps.boundaries import compute_boundaries, seed_values
from ..maps.sweep import run_sweep
from ..reference import FOUR_BAR_FIG8
from ..runner import AutoInstall
from .compare import case_events, locus_offsets, match_events

RIGID, FLEXIBLE = "four_bar", "four_bar_2flex"
VALUES = dict(FOUR_BAR_FIG8["fixed"])          # R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01
S3_VALUES = (1.0, 3.0, 10.0)
R1_VALUES = FOUR_BAR_FIG8["R1"]                # Fig. 8: 0.04 and 0.08
V_MIN, V_MAX = 0.1, 1.35
# Curves stop at max|gamma| = 0.3: twice the small-deformation limit the paper keeps to
# (0.15, section 4.1.1); beyond it the model's deflections mean little.
AMP_MAX = 0.3
BOUNDARY_R1 = (0.01, 0.12)                     # Fig. 9's range
BOUNDARY_V = (0.2, 1.35)
# An event of the flexible-follower curve is the rigid follower's event moved when it has
# the same type and lies within this in (V, amplitude); else it is added.  A fold moves in
# amplitude too: at S3 = 3, R1 = 0.04 the rigid follower's fold (V 0.8196, amplitude
# 0.091) lands at (0.8348, 0.146), 0.057 away; distinct events of one type on one curve
# lie further apart than this.
MATCH_RADIUS = 0.08
# Crank harmonics of the resonances an added event is labelled with.
MAX_ORDER = 12


def follower_frequency(S3: float, M: float, R3: float) -> float:
    """The follower's first pinned-pinned frequency over the coupler's, sqrt(S3 / (M R3**3))
    (`four_bar_2flex`)."""
    return math.sqrt(S3 / (M * R3**3))


def follower_resonances(r: float, max_order: int = MAX_ORDER) -> list[tuple[float, str]]:
    """(V, label) of the linear resonances that involve the follower's first mode of
    frequency ratio `r` (module docstring), at crank harmonics 1..`max_order`."""
    out = []
    for n in range(1, max_order + 1):
        out += [(r / n, f"follower primary, n = {n}"), (2 * r / n, f"follower parametric, n = {n}"),
                ((1 + r) / n, f"coupler + follower combination, n = {n}")]
        if abs(r - 1) > 1e-9:
            out.append((abs(r - 1) / n, f"follower - coupler combination, n = {n}"))
    return sorted(out)


def nearest_follower_resonance(V: float, r: float, max_order: int = MAX_ORDER) -> tuple[float, str]:
    """(V_event - V_resonance, label) of the follower resonance nearest `V`."""
    V_res, label = min(follower_resonances(r, max_order), key=lambda x: abs(x[0] - V))
    return V - V_res, f"{label} (V = {V_res:.4f})"


@dataclass(frozen=True)
class EventChange:
    """One event of the rigid or the flexible-follower curve at one R1, matched: `kind` is
    ``moved`` (both: dV = V_flexible - V_rigid), ``added`` (flexible only, with the nearest
    follower resonance) or ``gone`` (rigid only)."""

    S3: float
    R1: float
    kind: str
    type: str
    V_rigid: float | None
    V_flexible: float | None
    amplitude: float
    resonance: str = ""

    @property
    def dV(self) -> float | None:
        if self.V_rigid is None or self.V_flexible is None:
            return None
        return self.V_flexible - self.V_rigid


@dataclass
class FollowerStudy:
    """The results of `run_flexible_follower_study`: curves by (model tag, R1), maps by
    model tag (``rigid`` or ``S3=...``), the event changes, locus offsets by tag, the
    problems met (failed curves, unresolved changes), timings and files written."""

    curves: dict
    maps: dict
    changes: list
    offsets: dict
    problems: list
    timings: dict
    files: dict
    out: Path


def _tag(S3: float | None) -> str:
    return "rigid" if S3 is None else f"S3={S3:g}"


def run_flexible_follower_study(out, *, install: AutoInstall | None = None, workers: int | None = None,
                                S3_values=S3_VALUES, R1_values=R1_VALUES, boundaries: bool = True,
                                progress: Callable[[str], None] | None = print,
                                V_range=(V_MIN, V_MAX)) -> FollowerStudy:
    """The study of the module docstring.  A script that calls this keeps its work under
    ``if __name__ == "__main__":`` (the sweeps' worker processes).  `V_range` is the
    curves' crank-speed range (default Fig. 8's, V_MIN to V_MAX; the maps keep BOUNDARY_V)."""
    say = progress or (lambda m: None)
    S3_values = tuple(float(s) for s in S3_values)
    if not S3_values or min(S3_values) <= 0:
        raise ValueError(f"S3_values must be follower stiffness ratios > 0, got {S3_values}")
    v_min, v_max = (float(v) for v in V_range)
    if not 0 < v_min < v_max:
        raise ValueError(f"V_range must be (V_min, V_max) with 0 < V_min < V_max, got {tuple(V_range)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    install = install or AutoInstall.locate()
    cases = [(RIGID, None)] + [(FLEXIBLE, S3) for S3 in S3_values]
    curves, maps, timings, problems = {}, {}, {}, []
    for model, S3 in cases:
        tag = _tag(S3)
        values = dict(VALUES) if S3 is None else {**VALUES, "S3": S3}
        t = time.perf_counter()
        say(f"[follower] {tag}: curves at R1 = " + ", ".join(f"{r:g}" for r in R1_values))
        got, sweep = run_sweep(model, values, list(R1_values), v_min, v_max, out / "curves" / tag, amp_max=AMP_MAX,
                               workers=workers, install=install, progress=say)
        timings[f"curves {tag}"] = time.perf_counter() - t
        problems += [f"{tag}, R1 = {c.p:g}: the curve failed: {c.message}" for c in sweep if c.status == "failed"]
        for curve in got:
            curves[(tag, float(curve.parameters["R1"]))] = curve
            if curve.unresolved:
                problems.append(f"{tag}, R1 = {float(curve.parameters['R1']):g}: {len(curve.unresolved)} stability "
                                "changes not located (events.json: unresolved)")
        if boundaries:
            t = time.perf_counter()
            say(f"[follower] {tag}: boundaries over R1 = {BOUNDARY_R1[0]:g}..{BOUNDARY_R1[1]:g}")
            result = compute_boundaries(model, values, seed_values(*BOUNDARY_R1), *BOUNDARY_V,
                                        out / "boundaries" / tag, amp_max=AMP_MAX, workers=workers, install=install,
                                        progress=say, span=BOUNDARY_R1)
            maps[tag] = (result, map_bands(result.curves, result.loci, BOUNDARY_R1, BOUNDARY_V,
                                           result.parameter))
            timings[f"boundaries {tag}"] = time.perf_counter() - t
    changes = _changes(curves, S3_values, R1_values)
    offsets = {tag: locus_offsets(maps[tag][0].loci, maps["rigid"][0].loci, R1_range=BOUNDARY_R1)
               for tag in maps if tag != "rigid"} if "rigid" in maps else {}
    study = FollowerStudy(curves, maps, changes, offsets, problems, timings, {}, out)
    study.files.update(_write_tables(study, S3_values, R1_values))
    study.files.update(_write_figures(study, S3_values, R1_values))
    return study


def _changes(curves: dict, S3_values, R1_values) -> list[EventChange]:
    """Every event of every flexible-follower curve matched to the rigid follower's."""
    out = []
    for R1 in R1_values:
        rigid = curves.get(("rigid", float(R1)))
        if rigid is None:
            continue
        base, _ = case_events(rigid)
        for S3 in S3_values:
            flex = curves.get((_tag(S3), float(R1)))
            if flex is None:
                continue
            r = follower_frequency(S3, VALUES["M"], VALUES["R3"])
            events, _ = case_events(flex)
            for i, j in match_events(base, events, MATCH_RADIUS):
                if i is not None and j is not None:
                    out.append(EventChange(S3, R1, "moved", base[i].type, base[i].V, events[j].V, events[j].amplitude))
                elif j is not None:
                    dV, label = nearest_follower_resonance(events[j].V, r)
                    out.append(EventChange(S3, R1, "added", events[j].type, None, events[j].V, events[j].amplitude,
                                           f"{label}, V - V_res = {dV:+.4f}"))
                else:
                    out.append(EventChange(S3, R1, "gone", base[i].type, base[i].V, None, base[i].amplitude))
    return out


def _f(x, fmt=".5f") -> str:
    return "-" if x is None else format(x, fmt)


def _summary(study: FollowerStudy, S3_values, R1_values) -> list[str]:
    """The summary lines, written from the results."""
    lines = []
    for S3 in S3_values:
        r = follower_frequency(S3, VALUES["M"], VALUES["R3"])
        mine = [c for c in study.changes if c.S3 == S3]
        moved = [c for c in mine if c.kind == "moved"]
        added = [c for c in mine if c.kind == "added"]
        gone = [c for c in mine if c.kind == "gone"]
        worst = max(moved, key=lambda c: abs(c.dV), default=None)
        text = (f"- **S3 = {S3:g}** (follower frequency {r:.3f} times the coupler's): of the rigid follower's "
                f"{len(moved) + len(gone)} events at R1 = {', '.join(f'{x:g}' for x in R1_values)}, "
                f"{len(moved)} kept")
        if worst is not None:
            text += (f", moved by at most {abs(worst.dV):.4f} in V ({worst.type} at V = {worst.V_rigid:.4f}, "
                     f"R1 = {worst.R1:g})")
        text += f", {len(gone)} gone; the flexible follower adds {len(added)} events"
        by_type = {t: sum(1 for c in added if c.type == t) for t in ("LP", "PD", "TR")}
        text += " (" + ", ".join(f"{n} {t}" for t, n in by_type.items() if n) + ")" if added else ""
        lines.append(text + ".")
        offsets = study.offsets.get(_tag(S3), [])
        if offsets:
            new = [o for o in offsets if o.share < 0.5]
            kept = [o for o in offsets if o.share >= 0.5]
            far = max((o.max_dV for o in kept if o.max_dV is not None), default=None)
            text = (f"  Boundaries: {len(offsets)} loci; {len(kept)} follow a locus of the rigid map (at most "
                    f"{_f(far, '.4f')} apart in V where they do), {len(new)} are new")
            if new:
                kinds = {t: sum(1 for o in new if o.type == t) for t in ("LP", "PD")}
                text += (" (" + ", ".join(f"{n} {t}" for t, n in kinds.items() if n) + f") over V = "
                         f"{min(o.V_range[0] for o in new):.3f}..{max(o.V_range[1] for o in new):.3f} (the table "
                         "below lists each)")
            lines.append(text + ".")
    return lines


def _write_tables(study: FollowerStudy, S3_values, R1_values) -> dict:
    rows = ["S3,R1,kind,type,V_rigid,V_flexible,dV,amplitude,nearest_follower_resonance"]
    table = ["| S3 | R1 | change | type | V rigid | V flexible | dV | amplitude | nearest follower resonance |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in study.changes:
        rows.append(f"{c.S3:g},{c.R1:g},{c.kind},{c.type},{_f(c.V_rigid, '.6f')},{_f(c.V_flexible, '.6f')},"
                    f"{_f(c.dV, '.6f')},{c.amplitude:.5f},\"{c.resonance}\"")
        table.append(f"| {c.S3:g} | {c.R1:g} | {c.kind} | {c.type} | {_f(c.V_rigid)} | {_f(c.V_flexible)} | "
                     f"{_f(c.dV, '+.5f')} | {c.amplitude:.4f} | {c.resonance} |")
    loci = ["| S3 | locus | type | R1 range | V range | points near a rigid locus | largest dV there |",
            "|---|---|---|---|---|---|---|"]
    for tag, offsets in study.offsets.items():
        for o in offsets:
            loci.append(f"| {tag[3:]} | {o.locus} | {o.type} | {o.R1_range[0]:.3f}..{o.R1_range[1]:.3f} | "
                        f"{o.V_range[0]:.3f}..{o.V_range[1]:.3f} | {o.matched}/{o.points} | {_f(o.max_dV, '.4f')} |")
    text = ["# The four-bar with a flexible follower", "",
            f"Fig. 8's four-bar ({', '.join(f'{k} = {v:g}' for k, v in VALUES.items())}) with its rigid follower "
            f"(`{RIGID}`) and a flexible one (`{FLEXIBLE}`); curves up to max|gamma| = {AMP_MAX:g}.", "",
            f"Conventions of `{FLEXIBLE}`: {CONVENTIONS}.", "", "## Summary", "",
            *_summary(study, S3_values, R1_values)]
    if study.problems:
        text += ["", "Problems met:", *[f"- {p}" for p in study.problems]]
    text += ["", "## Events against the rigid follower", "", *table]
    if study.offsets:
        text += ["", "## Loci of the flexible-follower maps against the rigid map's", "", *loci]
    text += ["", "Timings: " + ", ".join(f"{k} {v:.0f} s" for k, v in study.timings.items())]
    write_text_atomic(study.out / "follower_events.csv", "\n".join(rows) + "\n")
    write_text_atomic(study.out / "follower_events.md", "\n".join(text) + "\n")
    return {"events_csv": study.out / "follower_events.csv", "events_md": study.out / "follower_events.md"}


def _write_figures(study: FollowerStudy, S3_values, R1_values) -> dict:
    from ..plotting_study import plot_boundary_panels, plot_curve_panels

    tags = ["rigid"] + [_tag(S3) for S3 in S3_values]
    names = {"rigid": "rigid follower", **{_tag(S3): f"S3 = {S3:g}" for S3 in S3_values}}
    panels = [(f"R1 = {R1:g}", [(study.curves[(t, float(R1))], names[t]) for t in tags
                                if (t, float(R1)) in study.curves]) for R1 in R1_values]
    files = {"curves_png": plot_curve_panels(panels, study.out / "follower_curves.png",
                                             "Four-bar, Fig. 8 case: rigid and flexible followers (S3 = EI3 / EI)")}
    if study.maps:
        maps = [(names[t], *study.maps[t]) for t in tags if t in study.maps]
        files["boundaries_png"] = plot_boundary_panels(
            maps, study.out / "follower_boundaries.png",
            "Four-bar instability zones (Fig. 9 range): rigid and flexible followers", V_range=BOUNDARY_V,
            p_range=(0.0, BOUNDARY_R1[1]))
    return files
