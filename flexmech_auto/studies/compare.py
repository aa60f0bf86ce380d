"""Events and loci compared across models and cases: the distinct events of a curve
(`case_events`, with the higher modes' share of each), matched one to one between two
curves (`match_events`), followed over the mode counts of one crank length
(`group_by_modes`) or paired between simplified and exact kinematics
(`pair_kinematics`), and how far the loci of one boundary map lie from another's
(`locus_offsets`, `loci_events`).

Used by the modes study (`studies.modes`) and the flexible-follower study
(`studies.flexible_follower`).  An event found only with more modes is labelled by
`studies.mode_resonances.nearest_resonance`.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass

import numpy as np

from ..analysis.boundaries import Locus, boundary_events, label_events, locus_of
from ..analysis.events import MERGE_AMP_TOL, MERGE_TOL
from ..analysis.resonance import ResonanceCurve
from ..fortfiles import ParseError, read_fort7
from ..maps.boundaries import Boundaries
from .mode_resonances import MAX_ORDER, ResonanceLabel, nearest_resonance

# Two events of neighbouring mode counts are the same event when they have the same
# type and lie within this of each other in (V, amplitude) (hypot of the differences),
# the nearest pairs first.  Measured: the events the 1- and 4-mode curves share move by
# at most 1.6e-4 in V and 1.5e-4 in amplitude, those of 3 and 4 modes by at most 2.6e-4;
# two distinct events of one type on one curve lie 8.0e-3 or more apart (the flips at
# V = 0.8013 and 0.8090, R1 = 0.2), so that nearest-first keeps them apart.
MODE_MATCH_RADIUS = 0.02
# The same for simplified against exact kinematics, which moves events by up to 14 %
# (the reading notes' estimate; a flip at V = 1.07 moves by 0.15).
EXACT_MATCH_RADIUS = 0.2
# The paper's small-deformation limit on max|gamma| (section 4.1.1).
SMALL_DEFORMATION = 0.15
# A point of a locus has a counterpart on another map's loci of its type when one of them
# crosses its R1 within this in V.
LOCUS_NEAR = 0.02
# A zone is followed along a locus when the locus passes within this of its end event
# (relative); used here to count the events of a map that lie on no locus.
LOCUS_TOL = 1e-3


# ---------------------------------------------------------------------------------------
# Events of the cases, matched across mode counts and kinematics
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CaseEvent:
    """One event of one curve: its type, speed and amplitude (max |gamma_1|), the share
    of the higher modes on its orbit (max over k >= 2 of max |gamma_k| / max |gamma_1|,
    with that k; None for one mode), and whether the orbit on one side of it is stable
    (`bounds_stable`: the curve loses its stability there, rather than an unstable orbit
    gaining another unstable multiplier; None where the counts are not known)."""

    type: str
    V: float
    amplitude: float
    share: float | None = None
    share_mode: int | None = None
    bounds_stable: bool | None = None


_AMP_COLUMN = re.compile(r"AMP_gamma(\d+)")


def case_events(curve: ResonanceCurve) -> tuple[list[CaseEvent], int]:
    """The distinct events of `curve` (an event found twice, e.g. on a closed branch
    swept both ways from its seed, once: same type, V within MERGE_TOL and amplitude
    within MERGE_AMP_TOL, relative), with the higher modes' share of each, and how many
    repeats were dropped."""
    files: dict = {}
    out: list[CaseEvent] = []
    dropped = 0
    for e in curve.events:
        if any(o.type == e.type and abs(o.V - e.V) <= MERGE_TOL * max(1.0, abs(e.V))
               and abs(o.amplitude - e.amplitude) <= MERGE_AMP_TOL * max(abs(e.amplitude), 1e-12) for o in out):
            dropped += 1
            continue
        share = _share(curve, e, files)
        sides = [c for c in (e.counts_before, e.counts_after) if c is not None]
        stable = any(c.unstable == 0 for c in sides) if len(sides) == 2 else None
        out.append(CaseEvent(e.type, float(e.V), float(e.amplitude), *share, stable))
    return out, dropped


def _share(curve: ResonanceCurve, event, files: dict) -> tuple[float | None, int | None]:
    """max_k>=2 max|gamma_k| / max|gamma_1| at the event's labelled orbit (AUTO's b-file of
    the run that located it), and that k; (None, None) with one mode or no such row."""
    path = curve.raw.get(f"b.{event.source}")
    if path is None or not event.label:
        return None, None
    if path not in files:
        try:
            files[path] = read_fort7(path)
        except (OSError, ParseError):
            files[path] = []
    for branch in files[path]:
        if event.label not in branch.lab:
            continue
        i = branch.index_of_label(event.label)
        amps = {int(m[1]): float(branch.column(c)[i]) for c in branch.columns if (m := _AMP_COLUMN.fullmatch(c))}
        if not amps or not event.amplitude > 0:
            return None, None
        k = max(amps, key=amps.get)
        return amps[k] / float(event.amplitude), k
    return None, None


def match_events(a: list, b: list, radius: float) -> list[tuple[int | None, int | None]]:
    """One-to-one pairs of events of two lists (objects with type, V, amplitude): same
    type, nearest first in (V, amplitude) (the hypot of the differences), never farther
    than `radius`.  Returns (i, j) index pairs, (i, None) for an event of `a` alone and
    (None, j) for one of `b` alone, in the order of `a`, then the rest of `b`."""
    candidates = sorted((math.hypot(x.V - y.V, x.amplitude - y.amplitude), i, j)
                        for i, x in enumerate(a) for j, y in enumerate(b) if x.type == y.type)
    pair_of_a, used_b = {}, set()
    for d, i, j in candidates:
        if d > radius:
            break
        if i in pair_of_a or j in used_b:
            continue
        pair_of_a[i] = j
        used_b.add(j)
    pairs = [(i, pair_of_a.get(i)) for i in range(len(a))]
    return pairs + [(None, j) for j in range(len(b)) if j not in used_b]


@dataclass(frozen=True)
class EventGroup:
    """One event followed over the mode counts of one crank length: `members` maps each
    count (ascending) to its event there, or None where the curve of that count has
    none.  `resonance` labels an event missing with the fewest modes."""

    R1: float
    type: str
    members: dict
    resonance: ResonanceLabel | None = None

    @property
    def counts(self) -> list[int]:
        return list(self.members)

    @property
    def reference(self) -> int:
        return self.counts[-1]

    @property
    def present(self) -> list[int]:
        return [n for n, e in self.members.items() if e is not None]

    @property
    def first(self) -> int:
        return self.present[0]

    @property
    def representative(self) -> CaseEvent:
        """The event with the most modes that has it."""
        return self.members[self.present[-1]]

    @property
    def only_with_more_modes(self) -> bool:
        return self.members[self.counts[0]] is None

    @property
    def lost(self) -> bool:
        """Present with fewer modes, not with the most."""
        return self.members[self.reference] is None and not self.only_with_more_modes

    def V(self, n: int) -> float | None:
        e = self.members.get(n)
        return None if e is None else e.V

    def change(self, n: int, against: int | None = None) -> float | None:
        """(V_n - V_against) / V_against, against the most modes by default."""
        against = self.reference if against is None else against
        a, b = self.V(n), self.V(against)
        return None if a is None or b is None else (a - b) / b

    def change_from_previous(self, n: int) -> float | None:
        """The change count `n` brings: against the next smaller count of the study."""
        k = self.counts.index(n)
        return None if k == 0 else self.change(n, self.counts[k - 1])

    @property
    def status(self) -> str:
        """"all", "only with >= N modes" (from N on), "only with N, M modes" or "not with
        N, M modes"."""
        counts, present = self.counts, self.present
        if present == counts:
            return "all"
        if self.only_with_more_modes:
            if present == counts[counts.index(present[0]):]:
                return f"only with >= {present[0]} modes"
            return "only with " + ", ".join(str(n) for n in present) + " modes"
        missing = [n for n in counts if self.members[n] is None]
        return "not with " + ", ".join(str(n) for n in missing) + " mode" + ("s" if missing != [1] else "")


def group_by_modes(events: dict, R1: float, radius: float = MODE_MATCH_RADIUS,
                   max_order: int = MAX_ORDER) -> list[EventGroup]:
    """The events of the curves of several mode counts (`events`: count -> list of
    CaseEvent) of one crank length, grouped into EventGroups: matched from the most
    modes down, each count against the group's event at the nearest larger count that
    has it (`match_events` within `radius`).  An event missing with the fewest modes is
    labelled by `nearest_resonance` among the resonances of the modes of the model where
    it first appears that involve a mode >= 2.  Sorted by V."""
    counts = sorted(events)
    groups: list[dict] = [{counts[-1]: e} for e in events[counts[-1]]]
    for n in reversed(counts[:-1]):
        reps = [g[min(g)] for g in groups]
        for i, j in match_events(reps, events[n], radius):
            if j is None:
                continue
            if i is None:
                groups.append({n: events[n][j]})
            else:
                groups[i][n] = events[n][j]
    out = []
    for g in groups:
        members = {n: g.get(n) for n in counts}
        rep = g[max(g)]
        group = EventGroup(R1, rep.type, members)
        if group.only_with_more_modes:
            group = EventGroup(R1, rep.type, members,
                               nearest_resonance(group.members[group.first].V, group.first, max_order=max_order))
        out.append(group)
    return sorted(out, key=lambda g: (g.representative.V, g.type))


@dataclass(frozen=True)
class KinematicsPair:
    """An event of the simplified-kinematics curve and its match on the exact one (either
    may be None) at one crank length and mode count."""

    R1: float
    n_modes: int
    type: str
    simplified: CaseEvent | None
    exact: CaseEvent | None

    @property
    def change(self) -> float | None:
        """(V_exact - V_simplified) / V_simplified."""
        if self.simplified is None or self.exact is None:
            return None
        return (self.exact.V - self.simplified.V) / self.simplified.V


def pair_kinematics(simplified: list, exact: list, R1: float, n_modes: int,
                    radius: float = EXACT_MATCH_RADIUS) -> list[KinematicsPair]:
    """The events of the two kinematics matched (`match_events` within `radius`), sorted
    by the simplified speed (exact-only events by their own)."""
    pairs = []
    for i, j in match_events(simplified, exact, radius):
        s = simplified[i] if i is not None else None
        x = exact[j] if j is not None else None
        pairs.append(KinematicsPair(R1, n_modes, (s or x).type, s, x))
    return sorted(pairs, key=lambda p: ((p.simplified or p.exact).V, p.type))


# ---------------------------------------------------------------------------------------
# Loci of two maps
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class LocusOffset:
    """How far a locus of one map lies from the loci of another (same type), in V at
    equal R1: `matched` of its `points` have a locus of the other map crossing their R1
    within LOCUS_NEAR in V, mostly locus `counterpart`; the median and largest |dV| over
    those, and the largest |dV| / V."""

    locus: int
    type: str
    R1_range: tuple
    V_range: tuple
    points: int
    matched: int
    counterpart: int | None
    median_dV: float | None
    p95_dV: float | None
    max_dV: float | None
    max_relative: float | None
    small: int = 0          # points with max|gamma_1| <= SMALL_DEFORMATION

    @property
    def share(self) -> float:
        return self.matched / self.points if self.points else 0.0


def _speeds_at(locus: Locus, r: float) -> np.ndarray:
    """The speeds at which `locus` crosses R1 = r (its polyline, interpolated)."""
    R1, V = np.asarray(locus.p, float), np.asarray(locus.V, float)
    if len(R1) < 2:
        return V[R1 == r] if len(R1) else np.zeros(0)
    lo, hi = R1[:-1], R1[1:]
    hit = np.flatnonzero((np.minimum(lo, hi) <= r) & (r <= np.maximum(lo, hi)))
    out = []
    for i in hit:
        span = hi[i] - lo[i]
        t = 0.0 if span == 0 else (r - lo[i]) / span
        out.append(V[i] + t * (V[i + 1] - V[i]))
    return np.array(out)


def locus_offsets(loci: list[Locus], others: list[Locus], near: float = LOCUS_NEAR,
                  R1_range: tuple | None = None) -> list[LocusOffset]:
    """For every locus of `loci`, how far `others` (same type) lie from it (`LocusOffset`),
    over its points inside `R1_range` (all by default)."""
    out = []
    for locus in loci:
        dV, rel, who = [], [], []
        R1, V = np.asarray(locus.p, float), np.asarray(locus.V, float)
        amp = np.asarray(locus.amplitude, float)
        if R1_range is not None:
            inside = (R1 >= R1_range[0] - 1e-6) & (R1 <= R1_range[1] + 1e-6)
            R1, V, amp = R1[inside], V[inside], amp[inside]
        if len(R1) == 0:
            continue
        for r, v in zip(R1, V):
            best = None
            for other in others:
                if other.type != locus.type:
                    continue
                s = _speeds_at(other, r)
                if len(s):
                    d = float(np.min(np.abs(s - v)))
                    if best is None or d < best[0]:
                        best = (d, other.number)
            if best is not None and best[0] <= near:
                dV.append(best[0])
                rel.append(best[0] / abs(v))
                who.append(best[1])
        out.append(LocusOffset(locus.number, locus.type, (float(R1.min()), float(R1.max())),
                               (float(V.min()), float(V.max())), len(R1), len(dV),
                               Counter(who).most_common(1)[0][0] if who else None,
                               float(np.median(dV)) if dV else None, float(np.percentile(dV, 95)) if dV else None,
                               max(dV) if dV else None, max(rel) if rel else None,
                               int(np.sum(amp <= SMALL_DEFORMATION))))
    return out


def loci_events(boundaries: Boundaries, tol: float = LOCUS_TOL) -> dict:
    """For every locus of a map (by number): (how many events of the map's curves lie on
    it within `tol`, how many of those bound a stable orbit: a stable orbit on one side
    of the event, so that the locus bounds a region of stable period-1 orbits there)."""
    out = {locus.number: [0, 0] for locus in boundaries.loci}
    for curve in boundaries.curves:
        for event, point in zip(boundary_events(curve), label_events(curve, boundaries.parameter)):
            locus = locus_of(point, boundaries.loci, tol)
            if locus is None:
                continue
            sides = [c for c in (event.counts_before, event.counts_after) if c is not None]
            out[locus.number][0] += 1
            out[locus.number][1] += int(len(sides) == 2 and any(c.unstable == 0 for c in sides))
    return {k: tuple(v) for k, v in out.items()}
