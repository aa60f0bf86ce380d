"""Stability boundaries in the plane of the crank speed V and one parameter p of the
model (paper Fig. 5: p = R1, the crank length; any other parameter, S3, M, ..., alike).

Two ways, which must agree:
  * from sweeps: the LP, PD and TR events of resonance curves over a grid of p, labelled
    as the paper does, J (jump, fold) or P (period doubling), numbered in order along each
    curve ("trekking the backbone curve from low to high speed": J1-J2-P3-P4-J5-J6-P7 at
    R1 = 0.15), and T (torus, Neimark-Sacker: the paper reports none) numbered on its own;
  * loci: AUTO's two-parameter continuation (ISW=2) of each fold, period doubling and
    torus bifurcation in (V, p).

The parameter p is data: every point, locus and zone holds its value as `p`, and the
map's parameter name is passed in where a curve is read (`label_events`,
`unstable_zones`) or a table written.  Pure data: the pipeline runs AUTO; this module
labels, checks and tabulates.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .geometry import polyline_distance
from .resonance import ResonanceCurve
from .track import stability_track

# The events that bound zones, and their letters: the paper's J (jump, fold) and P
# (period doubling), numbered together along a curve; T (torus), numbered on its own.
PAPER_PREFIX = {"LP": "J", "PD": "P", "TR": "T"}
BOUNDARY_TYPES = tuple(PAPER_PREFIX)


@dataclass(frozen=True)
class BoundaryPoint:
    """One LP, PD or TR event of a sweep curve, labelled like the paper (J1, P3, ...; T1);
    `p` is the value of the map's parameter on the curve (R1 in Fig. 5)."""

    p: float
    V: float
    type: str
    label: str
    amplitude: float


@dataclass(frozen=True)
class Locus:
    """A curve of folds (LP), period doublings (PD) or torus bifurcations (TR) in the
    (p, V) plane of the map's parameter p and the crank speed.

    Arrays have shape (n_points,), in continuation order; `seed` names the sweep event
    it was continued from.
    """

    number: int
    type: str
    p: np.ndarray
    V: np.ndarray
    amplitude: np.ndarray
    seed: BoundaryPoint


def boundary_events(curve: ResonanceCurve) -> list:
    """The curve's events that bound zones (LP, PD, TR), in order along it."""
    return [e for e in curve.events if e.type in PAPER_PREFIX]


def label_events(curve: ResonanceCurve, parameter: str) -> list[BoundaryPoint]:
    """The LP, PD and TR events of a curve (`boundary_events`) as points at its value of
    `parameter`: J for LP and P for PD numbered together in order along it (the
    paper's), T for TR numbered on its own."""
    p = float(curve.parameters[parameter])
    points, k, t = [], 0, 0
    for e in boundary_events(curve):
        if e.type == "TR":
            t += 1
            label = f"T{t}"
        else:
            k += 1
            label = f"{PAPER_PREFIX[e.type]}{k}"
        points.append(BoundaryPoint(p, e.V, e.type, label, e.amplitude))
    return points


def distance_to_locus(point: BoundaryPoint, locus: Locus) -> float:
    """Smallest distance, in the (p, V) plane, from the point to the locus polyline.

    Both coordinates are relative to the point's own values (so 1e-3 means 0.1 %)."""
    sp, sv = max(abs(point.p), 1e-12), max(abs(point.V), 1e-12)
    return polyline_distance(np.asarray(locus.p) / sp, np.asarray(locus.V) / sv, (point.p / sp, point.V / sv))


def locus_of(point: BoundaryPoint, loci: list[Locus], tol: float) -> Locus | None:
    """The locus of the point's type passing within `tol` of it, if any."""
    best = None
    for locus in loci:
        if locus.type != point.type:
            continue
        d = distance_to_locus(point, locus)
        if d <= tol and (best is None or d < best[0]):
            best = (d, locus)
    return best[1] if best else None


# A locus retraces another when this share of its points lie on it (`retraces`).
RETRACE_SHARE = 0.9


def retraces(locus: Locus, loci: list[Locus], tol: float) -> Locus | None:
    """The locus of the same type that `locus` runs along (RETRACE_SHARE of its points
    within `tol` of it, relative as in `distance_to_locus`), if any: the same curve of
    folds or flips continued twice."""
    for other in loci:
        if other.type != locus.type:
            continue
        near = sum(distance_to_locus(BoundaryPoint(float(r), float(v), locus.type, "", 0.0), other) <= tol
                   for r, v in zip(locus.p, locus.V))
        if near >= RETRACE_SHARE * len(locus.p):
            return other
    return None


@dataclass(frozen=True)
class Zone:
    """An interval of V at one value p of the map's parameter where the period-1 orbit
    is unstable.

    kind is "jump" (between two folds: the unstable middle branch), "period doubling"
    (between period doublings), "torus" (between torus bifurcations) or "mixed"."""

    p: float
    V_low: float
    V_high: float
    kind: str
    # the fold or period doubling at each end, when the end is one (else None: the end of
    # the curve's piece, or a change no label explains)
    low: BoundaryPoint | None = None
    high: BoundaryPoint | None = None


# An event within this (relative) of a zone's extreme speed is that end of the zone.
END_V_TOL = 1e-5


# A zone's kind by the types of the events at its ends.
ZONE_KINDS = {frozenset({"LP"}): "jump", frozenset({"PD"}): "period doubling", frozenset({"TR"}): "torus"}


def _end_point(p: float, node) -> BoundaryPoint | None:
    """The LP, PD or TR event of a zone's end node, as a point of the (p, V) plane."""
    for e in node.events:
        if e.type in PAPER_PREFIX:
            return BoundaryPoint(p, e.V, e.type, e.type, e.amplitude)
    return None


def unstable_zones(curve: ResonanceCurve, parameter: str) -> list[Zone]:
    """The V-intervals of the curve's unstable stretches, each from the event (or orbit)
    where the period-1 orbit loses stability to the one where it regains it, along the
    nodes of `stability_track` (so that a narrow zone whose two ends a re-run located
    between two stable orbits of the sweep counts too).  The zones are at the curve's
    value of `parameter`, the map's."""
    p = float(curve.parameters[parameter])
    nodes = stability_track(curve)
    zones = []
    k, n = 0, len(nodes)
    while k < n:
        if nodes[k].stable:
            k += 1
            continue
        j = k
        while j + 1 < n and not nodes[j + 1].stable and nodes[j + 1].piece == nodes[k].piece:
            j += 1
        # bounded by the stable neighbours on the same piece; an event node (or an orbit
        # with its AUTO event) at the start is the boundary itself
        a = k - 1 if k > 0 and nodes[k - 1].piece == nodes[k].piece else k
        b = j + 1 if j + 1 < n and nodes[j + 1].piece == nodes[j].piece else j
        if a < k and nodes[k].events and not nodes[a].events:
            a = k
        stretch = nodes[a:b + 1]
        types = {e.type for node in (nodes[a], nodes[k], nodes[j], nodes[b]) for e in node.events}
        kind = ZONE_KINDS.get(frozenset(types), "mixed")
        V_low, V_high = min(x.V for x in stretch), max(x.V for x in stretch)
        ends = [x for x in stretch if _end_point(p, x) is not None]
        # a located fold is V's extreme to AUTO's tolerance, and an orbit next to it may
        # lie a little beyond: the end is the event within END_V_TOL of the extreme
        pad = END_V_TOL * max(abs(V_low), abs(V_high), 1e-12)
        low = min(ends, key=lambda x: x.V, default=None)
        high = max(ends, key=lambda x: x.V, default=None)
        zones.append(Zone(p, V_low, V_high, kind,
                          _end_point(p, low) if low is not None and low.V - V_low <= pad else None,
                          _end_point(p, high) if high is not None and V_high - high.V <= pad else None))
        k = j + 1
    return zones


def write_sweep_events_csv(points: list[BoundaryPoint], path: Path, parameter: str) -> None:
    """Every curve's events, one a row, the first column named for the map's `parameter`."""
    lines = [f"{parameter},label,type,V,amplitude"]
    lines += [f"{p.p!r},{p.label},{p.type},{p.V!r},{p.amplitude!r}" for p in points]
    Path(path).write_text("\n".join(lines) + "\n")


def write_loci_csv(loci: list[Locus], path: Path, parameter: str) -> None:
    """Every locus point, one a row, the parameter's column named for it."""
    lines = [f"locus,type,{parameter},V,amplitude"]
    for locus in loci:
        lines += [f"{locus.number},{locus.type},{r!r},{v!r},{a!r}"
                  for r, v, a in zip(locus.p.tolist(), locus.V.tolist(), locus.amplitude.tolist())]
    Path(path).write_text("\n".join(lines) + "\n")
