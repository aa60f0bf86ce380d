"""Instability zones of the (p, V) plane bounded by the loci (the shading of paper Fig. 5),
p the map's parameter (R1 there; S3, M, ... alike).

A zone of one resonance curve (`boundaries.unstable_zones`) runs, at the curve's value p
of the parameter, from one event to another: a fold (J), a period doubling (P) or a torus
bifurcation (T), each on a locus that AUTO continued in (p, V).  Followed along those two
loci, the zone becomes a band of the plane bounded by them, for as long as

* both loci go on in p on the same side (a locus turning in p, at a cusp, closes the
  band there: the two folds of a jump zone meet at the cusp);
* no other locus enters or leaves the band (the count of locus crossings strictly inside
  it stays what it is at the seed curve): there the stability of the band can change,
  and another curve's zone must say what happens beyond.

An end at the sweep's V_min or V_max (the curve leaves the range while unstable) is
followed as that constant speed.  An end that is neither an event on a locus nor the
range's edge cannot be followed (the curve's piece ends at the amplitude stop there);
such a zone keeps a strip at its own value of p, halfway to the neighbouring curves.

Pure data: nothing here runs AUTO.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .boundaries import BoundaryPoint, Locus, Zone, locus_of, unstable_zones
from .geometry import nearest_segment

# Values of p at which a band is followed: this many steps over the map's range.
FOLLOW_STEPS = 400
# Bisections that locate where a band's crossings change, between two grid points.
BISECT_STEPS = 30
# A zone's end within this fraction of the V range from V_min or V_max is that edge.
EDGE_TOL = 1e-6
# A locus passes through a zone's end event within this (relative, `distance_to_locus`).
END_TOL = 2e-3
# A locus ending this close (a fraction of the p range) to the range's end reaches it.
RANGE_END_TOL = 1e-4
# Half-height of the strip of a zone that cannot be followed and has no neighbouring
# curve, as a fraction of the p range.
STRIP = 0.005


@dataclass(frozen=True)
class Band:
    """An instability zone followed along its loci: for each value p[k] of the map's
    parameter (ascending) it spans V_low[k] <= V <= V_high[k].  `bounds` names its two edges
    (a locus branch or a constant speed); `zone` is the curve's zone it grew from."""

    kind: str
    p: np.ndarray
    V_low: np.ndarray
    V_high: np.ndarray
    bounds: tuple
    zone: Zone


@dataclass(frozen=True)
class _Edge:
    """One edge of a band: a stretch of a locus on which p is monotone (p ascending),
    or a constant speed (`p` spanning everything)."""

    key: tuple
    p: np.ndarray
    V: np.ndarray
    locus: int | None = None      # the locus number, and its points first..last of the stretch
    first: int = 0
    last: int = 0

    def at(self, r) -> np.ndarray:
        return np.interp(r, self.p, self.V)

    @property
    def lo(self) -> float:
        return float(self.p[0])

    @property
    def hi(self) -> float:
        return float(self.p[-1])


def _constant(V: float) -> _Edge:
    return _Edge(("V", V), np.array([-np.inf, np.inf]), np.array([V, V]))


def _branch(locus: Locus, point: BoundaryPoint) -> _Edge | None:
    """The stretch of `locus` through `point` on which p is monotone."""
    P, V = np.asarray(locus.p, float), np.asarray(locus.V, float)
    if len(P) < 2:
        return None
    sr, sv = max(abs(point.p), 1e-12), max(abs(point.V), 1e-12)
    i = nearest_segment(P / sr, V / sv, (point.p / sr, point.V / sv))
    steps = np.sign(np.diff(P))
    d = steps[i]
    if d == 0:
        return None
    j, k = i, i
    while j > 0 and steps[j - 1] == d:
        j -= 1
    while k + 1 < len(steps) and steps[k + 1] == d:
        k += 1
    r, v = P[j:k + 2], V[j:k + 2]
    if d < 0:
        r, v = r[::-1], v[::-1]
    return _Edge(("locus", locus.number, j, k + 1), r, v, locus.number, j, k + 1)


def _edge(end: BoundaryPoint | None, V: float, loci: list[Locus], V_range: tuple[float, float]) -> _Edge | None:
    """The edge of a zone's end: the locus branch through its event, or the range's edge."""
    span = V_range[1] - V_range[0]
    if end is not None:
        locus = locus_of(end, loci, END_TOL)
        if locus is not None:
            return _branch(locus, end)
    if min(abs(V - V_range[0]), abs(V - V_range[1])) <= EDGE_TOL * span:
        return _constant(V)
    return None


def _inside(loci: list[Locus], r: float, low: _Edge, high: _Edge) -> int:
    """How many times the loci cross the line p = r strictly between the two edges,
    the edges' own stretches left out."""
    vl, vh = float(low.at(r)), float(high.at(r))
    n = 0
    for locus in loci:
        P, V = np.asarray(locus.p, float), np.asarray(locus.V, float)
        straddle = np.flatnonzero((P[:-1] - r) * (P[1:] - r) < 0)
        for i in straddle:
            if any(e.locus == locus.number and e.first <= i < e.last for e in (low, high)):
                continue
            v = V[i] + (r - P[i]) / (P[i + 1] - P[i]) * (V[i + 1] - V[i])
            n += vl < v < vh
    return n


def _follow(zone: Zone, low: _Edge, high: _Edge, loci: list[Locus], p_range: tuple[float, float]) -> np.ndarray:
    """The values of p (ascending) the band spans: from the zone's p both ways, on the
    FOLLOW_STEPS grid and to the edges' ends, while the band keeps its inner crossings."""
    lo, hi = max(p_range[0], low.lo, high.lo), min(p_range[1], low.hi, high.hi)
    # AUTO stops a locus at the range's end to within its tolerance: that is the end
    pad = RANGE_END_TOL * (p_range[1] - p_range[0])
    lo = p_range[0] if lo < p_range[0] + pad else lo
    hi = p_range[1] if hi > p_range[1] - pad else hi
    r0 = zone.p
    if not lo <= r0 <= hi:
        return np.array([r0])
    count = _inside(loci, r0, low, high)

    def keeps(r) -> bool:
        return bool(low.at(r) <= high.at(r)) and _inside(loci, r, low, high) == count

    grid = np.linspace(p_range[0], p_range[1], FOLLOW_STEPS + 1)
    kept = [r0]
    for direction, stop in ((+1, hi), (-1, lo)):
        steps = grid[grid > r0] if direction > 0 else grid[grid < r0][::-1]
        good, bad = r0, None
        for r in list(steps[direction * (steps - stop) < 0]) + [stop]:
            if not keeps(r):
                bad = r
                break
            good = float(r)
            kept.append(good)
        if bad is not None:
            # the crossings change between two grid points: the band goes on to where
            # they do (bisected), so that the next band starts where this one ends
            for _ in range(BISECT_STEPS):
                mid = 0.5 * (good + bad)
                good, bad = (mid, bad) if keeps(mid) else (good, mid)
            kept.append(good)
    return np.unique(kept)


def _strip(zone: Zone, curve_p: list[float], p_range: tuple[float, float]) -> np.ndarray:
    """The values of p of a zone that cannot be followed: its own, widened halfway to
    the neighbouring curves (so that such zones of a sweep tile as its curves do), or
    by STRIP of the range where it has no neighbour."""
    others = sorted(r for r in set(curve_p) if r != zone.p)
    below = [zone.p - r for r in others if r < zone.p]
    above = [r - zone.p for r in others if r > zone.p]
    default = STRIP * (p_range[1] - p_range[0])
    down = 0.5 * min(below) if below else (0.5 * min(above) if above else default)
    up = 0.5 * min(above) if above else down
    return np.array([max(zone.p - down, p_range[0]), min(zone.p + up, p_range[1])])


def follow_zones(zones: list[Zone], loci: list[Locus], p_range: tuple[float, float],
                 V_range: tuple[float, float], curve_p: list[float] | None = None) -> list[Band]:
    """The bands of the zones of several curves, each band once (zones of two curves that
    follow the same edges with the same crossings inside give one band).  A zone that
    cannot be followed is drawn at its own value of p, widened halfway to the nearest
    of `curve_p` (the values of p of every curve of the map; default: the zones')."""
    bands, seen = [], set()
    curve_p = list(curve_p) if curve_p is not None else [z.p for z in zones]
    for zone in zones:
        low = _edge(zone.low, zone.V_low, loci, V_range)
        high = _edge(zone.high, zone.V_high, loci, V_range)
        if low is None or high is None or low.key == high.key and low.locus is None:
            r = _strip(zone, curve_p, p_range)
            bands.append(Band(zone.kind, r, np.full(2, zone.V_low), np.full(2, zone.V_high), (None, None), zone))
            continue
        key = (low.key, high.key, _inside(loci, zone.p, low, high))
        if key in seen:
            continue
        seen.add(key)
        r = _follow(zone, low, high, loci, p_range)
        if len(r) < 2:
            r = _strip(zone, curve_p, p_range)
            bands.append(Band(zone.kind, r, np.full(2, zone.V_low), np.full(2, zone.V_high), (low.key, high.key), zone))
            continue
        bands.append(Band(zone.kind, r, low.at(r), high.at(r), (low.key, high.key), zone))
    return bands


def map_bands(curves: list, loci: list[Locus], p_range: tuple[float, float],
              V_range: tuple[float, float], parameter: str) -> list[Band]:
    """The bands of a boundary map over `parameter`: every zone of its curves
    (`unstable_zones`), followed along `loci`, strips widened between the curves'
    values of the parameter."""
    zones = [z for c in curves for z in unstable_zones(c, parameter)]
    return follow_zones(zones, loci, p_range, V_range, [float(c.parameters[parameter]) for c in curves])


def _segment_crossings(a: Locus, b: Locus) -> np.ndarray:
    """p of every point where the polylines of two loci cross in the (p, V) plane."""
    p = np.column_stack([a.p, a.V]).astype(float)
    q = np.column_stack([b.p, b.V]).astype(float)
    if len(p) < 2 or len(q) < 2:
        return np.zeros(0)
    p0, d1 = p[:-1, None, :], np.diff(p, axis=0)[:, None, :]
    q0, d2 = q[None, :-1, :], np.diff(q, axis=0)[None, :, :]
    cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
    w = q0 - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * d2[..., 1] - w[..., 1] * d2[..., 0]) / cross
        u = (w[..., 0] * d1[..., 1] - w[..., 1] * d1[..., 0]) / cross
    hit = (cross != 0) & (t >= 0) & (t < 1) & (u >= 0) & (u < 1)
    if a is b:                       # a locus crossing itself: not at neighbouring segments
        i, j = np.nonzero(hit)
        keep = np.abs(i - j) > 1
        return (p0[i[keep], 0, 0] + t[i[keep], j[keep]] * d1[i[keep], 0, 0])
    i, j = np.nonzero(hit)
    return p0[i, 0, 0] + t[i, j] * d1[i, 0, 0]


def breakpoints(loci: list[Locus], p_range: tuple[float, float]) -> np.ndarray:
    """The values of p inside `p_range` where the arrangement of the loci changes: two
    loci cross, a locus turns in p (a cusp), or a locus ends short of the range's edge.
    Between two neighbouring breakpoints every band keeps its crossings, so that one
    curve there tells the zones of the whole interval (sorted, unique)."""
    lo, hi = p_range
    pad = 1e-4 * (hi - lo)          # a locus stopped by AUTO at the range's edge ends within this
    out = []
    for k, a in enumerate(loci):
        P = np.asarray(a.p, float)
        if len(P) == 0:
            continue
        steps = np.sign(np.diff(P))
        steps = steps[steps != 0]
        turns = np.flatnonzero(np.diff(np.sign(np.diff(P))) != 0) + 1 if len(steps) > 1 else []
        out += [P[i] for i in turns if np.sign(P[i] - P[i - 1]) != np.sign(P[i + 1] - P[i]) != 0]
        out += [P[0], P[-1]]
        for b in loci[k:]:
            out += list(_segment_crossings(a, b))
    r = np.array([x for x in out if lo + pad < x < hi - pad])
    return np.unique(np.round(r, 10)) if len(r) else np.zeros(0)


def uncovered(loci: list[Locus], curve_p: list[float], p_range: tuple[float, float],
              min_gap: float) -> list[float]:
    """Values of p for further curves: the middle of every interval between the loci's
    breakpoints (and the range's ends) that is wider than `min_gap` and holds no curve."""
    lo, hi = p_range
    edges = np.concatenate([[lo], breakpoints(loci, p_range), [hi]])
    curves = np.asarray(sorted(curve_p), float)
    wanted = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b - a <= min_gap:
            continue
        if np.any((curves > a) & (curves < b)):
            continue
        wanted.append(round(float(0.5 * (a + b)), 6))
    return wanted
