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
"""

from __future__ import annotations

import math
import re
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..analysis.boundaries import Locus, label_events, locus_of
from ..analysis.events import MERGE_AMP_TOL, MERGE_TOL
from ..analysis.resonance import ResonanceCurve
from ..analysis.zones import map_bands
from ..atomic import write_text_atomic
from ..catalog import model_name
from ..fortfiles import ParseError, read_fort7
from ..maps.boundaries import Boundaries, compute_boundaries, seed_crank_lengths
from ..maps.sweep import run_sweep
from ..reference import SLIDER_CRANK_F, SLIDER_CRANK_MU1
from ..runner import AutoInstall

BASE_MODEL = "slider_crank"
# The Fig. 4 study of cli._cmd_slider_crank_study.
VALUES = {"M": 2.0, "mu1": SLIDER_CRANK_MU1, "F": SLIDER_CRANK_F}
V_MIN, V_MAX, AMP_MAX = 0.1, 1.35, 0.5
# The boundary maps (the Makefile's `boundaries` target, default seeds, no sweep).
BOUNDARY_R1 = (0.01, 0.25)
BOUNDARY_V = (0.2, 1.4)
# (modes, kinematics) of the maps drawn side by side; the first is the reference.
BOUNDARY_MAPS = ((1, "simplified"), (2, "simplified"), (1, "exact"))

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
# One mode is "enough" for an event when its speed is within this (relative) of the
# speed with the most modes.
ENOUGH_TOL = 1e-3
# Crank harmonics n of the resonances an event is labelled with.
MAX_ORDER = 12
# The paper's small-deformation limit on max|gamma| (section 4.1.1).
SMALL_DEFORMATION = 0.15
# A point of a locus has a counterpart on another map's loci of its type when one of them
# crosses its R1 within this in V.
LOCUS_NEAR = 0.02
# A zone is followed along a locus when the locus passes within this of its end event
# (relative); used here to count the events of a map that lie on no locus.
LOCUS_TOL = 1e-3


# ---------------------------------------------------------------------------------------
# Resonances of the higher modes
# ---------------------------------------------------------------------------------------

_KIND_ORDER = ("primary", "parametric", "combination")


@dataclass(frozen=True)
class Resonance:
    """A linear resonance of the rod's modes at crank harmonic `n`: ``primary`` (V =
    k**2 / n; superharmonic for n > 1), ``parametric`` (V = 2 k**2 / n) or
    ``combination`` (V = (j**2 + k**2) / n), with `modes` = (k,) or (j, k)."""

    kind: str
    modes: tuple
    n: int

    @property
    def numerator(self) -> int:
        if self.kind == "primary":
            return self.modes[0] ** 2
        if self.kind == "parametric":
            return 2 * self.modes[0] ** 2
        return sum(k * k for k in self.modes)

    @property
    def V(self) -> float:
        return self.numerator / self.n

    @property
    def label(self) -> str:
        if self.kind == "combination":
            who = f"modes {self.modes[0]}+{self.modes[1]} combination"
        elif self.kind == "primary":
            who = f"mode {self.modes[0]} {'primary' if self.n == 1 else 'superharmonic'}"
        else:
            who = f"mode {self.modes[0]} parametric"
        return f"{who}, n = {self.n} (V = {self.numerator}/{self.n} = {self.V:.4f})"


def resonances(max_mode: int, *, min_mode: int = 2, max_order: int = MAX_ORDER) -> list[Resonance]:
    """Every resonance of modes 1..`max_mode` at crank harmonics 1..`max_order` that
    involves a mode >= `min_mode`, sorted by V (then n, then kind)."""
    out = []
    for k in range(1, max_mode + 1):
        for n in range(1, max_order + 1):
            if k >= min_mode:
                out += [Resonance("primary", (k,), n), Resonance("parametric", (k,), n)]
            for j in range(1, k):
                if k >= min_mode:
                    out.append(Resonance("combination", (j, k), n))
    return sorted(out, key=lambda r: (r.V, r.n, _KIND_ORDER.index(r.kind), r.modes))


@dataclass(frozen=True)
class ResonanceLabel:
    """The resonance nearest an event's speed: `distance` = V_event - V_resonance,
    `gap` the distance between the two distinct resonance speeds around the event (how
    telling the nearness is), `same` the other resonances at the same speed."""

    resonance: Resonance
    distance: float
    gap: float
    same: tuple = ()

    @property
    def text(self) -> str:
        also = "".join(f" = {r.label.split(' (')[0]}" for r in self.same)
        return (f"{self.resonance.label}{also}; V - V_res = {self.distance:+.4f} "
                f"(neighbouring resonances {self.gap:.3f} apart)")


def nearest_resonance(V: float, max_mode: int, *, min_mode: int = 2,
                      max_order: int = MAX_ORDER) -> ResonanceLabel | None:
    """The resonance of `resonances(max_mode, ...)` nearest speed `V` (None when there is
    none, e.g. max_mode < min_mode)."""
    found = resonances(max_mode, min_mode=min_mode, max_order=max_order)
    if not found:
        return None
    speeds = np.array([r.V for r in found])
    best = found[int(np.argmin(np.abs(speeds - V)))]
    same = tuple(r for r in found if r is not best and abs(r.V - best.V) <= 1e-12 * best.V)
    distinct = np.unique(np.round(speeds, 12))
    below, above = distinct[distinct <= V], distinct[distinct > V]
    gap = (above[0] - below[-1]) if len(below) and len(above) else math.inf
    return ResonanceLabel(best, V - best.V, float(gap), same)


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
    R1, V = np.asarray(locus.R1, float), np.asarray(locus.V, float)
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
        R1, V = np.asarray(locus.R1, float), np.asarray(locus.V, float)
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
        events = [e for e in curve.events if e.type in ("LP", "PD")]
        for event, point in zip(events, label_events(curve)):
            locus = locus_of(point, boundaries.loci, tol)
            if locus is None:
                continue
            sides = [c for c in (event.counts_before, event.counts_after) if c is not None]
            out[locus.number][0] += 1
            out[locus.number][1] += int(len(sides) == 2 and any(c.unstable == 0 for c in sides))
    return {k: tuple(v) for k, v in out.items()}


# ---------------------------------------------------------------------------------------
# The study
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class BoundaryCase:
    """One boundary map of the study: its model, maps.boundaries' result, its bands, and
    the wall time it took."""

    label: str
    model: str
    boundaries: Boundaries
    bands: list
    seconds: float
    off_locus: int          # events of its curves on no locus
    on_loci: dict = field(default_factory=dict)    # `loci_events`


@dataclass
class ModesStudy:
    """What `run_modes_study` computed and wrote.

    `curves` maps (model, R1) to its curve; `groups` R1 to its EventGroups over the mode
    counts; `kinematics` (R1, n_modes) to the simplified-exact KinematicsPairs; `maps`
    the boundary maps by label (the first the 1-mode reference) and `offsets` each other
    map's LocusOffsets against it (and `offsets_back` the reference's against each);
    `problems` every unresolved change, early end and failed case; `timings` seconds by
    step; `files` what was written."""

    out: Path
    R1_values: tuple
    modes: tuple
    exact_modes: tuple
    curves: dict
    groups: dict
    kinematics: dict
    maps: dict
    offsets: dict
    offsets_back: dict
    duplicates: dict
    problems: list
    summary: str
    timings: dict
    files: dict = field(default_factory=dict)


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


def _f(x, fmt=".6f", empty="-"):
    return empty if x is None else format(x, fmt)


def _pct(x, digits=3):
    return "-" if x is None else f"{100 * x:+.{digits}g} %"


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
                problems.append(f"{name}, R1 = {c.R1:g}: the curve failed: {c.message}")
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
        seeds = seed_crank_lengths(*BOUNDARY_R1)
        for n, kinematics in BOUNDARY_MAPS:
            name = model_name(BASE_MODEL, n, kinematics)
            label = f"{n} mode{'s' if n > 1 else ''}" + (", exact kinematics" if kinematics == "exact" else "")
            if (n, kinematics) == BOUNDARY_MAPS[0]:
                label += " (paper Fig. 5)"
            t = time.perf_counter()
            say(f"[modes] {name}: boundary map R1 {BOUNDARY_R1[0]:g}..{BOUNDARY_R1[1]:g}, "
                f"V {BOUNDARY_V[0]:g}..{BOUNDARY_V[1]:g}")
            b = compute_boundaries(name, VALUES, seeds, *BOUNDARY_V, out / "boundaries" / name, amp_max=AMP_MAX,
                                   workers=workers, install=install, progress=say, R1_range=BOUNDARY_R1)
            bands = map_bands(b.curves, b.loci, BOUNDARY_R1, BOUNDARY_V)
            seconds = time.perf_counter() - t
            timings[f"boundaries {name}"] = seconds
            off = sum(locus_of(p, b.loci, LOCUS_TOL) is None for p in b.points)
            for c in b.cases:
                if c.status == "failed":
                    problems.append(f"{name} map, R1 = {c.R1:g}: the curve failed: {c.message}")
            if off:
                problems.append(f"{name} map: {off} of its {len(b.points)} events lie on no locus "
                                f"(within {LOCUS_TOL:g})")
            for locus in b.loci:
                R1 = np.asarray(locus.R1, float)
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
    study.files.update(_write_figures(study))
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


def _write_figures(study: ModesStudy) -> dict:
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
            V_range=(BOUNDARY_V[0] - 0.02, BOUNDARY_V[1]), R1_range=(0.0, BOUNDARY_R1[1] * 1.03))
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
