"""Resonance curves (amplitude vs crank speed V) from AUTO's periodic-orbit branches.

A `ResonanceCurve` holds every continuation point with its stability and Floquet
multipliers, and the bifurcations met along the curve in order (paper section 3: a
multiplier leaving the unit circle through +1 is a fold or jump (LP), through -1 a flip
or period doubling (PD), a complex pair a torus (TR)).  Pure data from parsed files:
no AUTO runs here (the pipeline re-runs AUTO where `unlocated_changes` asks it to).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fortfiles import PointType, point_type

# AUTO's point types of periodic-solution events (AUTO-07p manual, fort.7 TY codes 5-8),
# and the paper's name for each.
EVENT_TYPES = {PointType.LP_ODE: "LP", PointType.BP_ODE: "BP", PointType.PD: "PD", PointType.TR: "TR"}
EVENT_MEANING = {"LP": "fold (jump)", "PD": "flip (period doubling)", "TR": "torus (Neimark-Sacker)", "BP": "branch point"}
# A periodic orbit of the autonomous extended system always has one multiplier 1 (the
# phase); the oscillator contributes one near exp(-4 pi) ~ 3.5e-6.  A multiplier counts
# as the trivial one when it lies this close to 1.
TRIVIAL_MULTIPLIER_TOL = 1e-4


@dataclass(frozen=True)
class Event:
    """A bifurcation on a resonance curve.

    Attributes
    ----------
    type : str
        ``LP`` (fold, jump), ``PD`` (flip, period doubling), ``TR`` (torus), ``BP``.
    V : float
        Non-dimensional crank speed (eq. 34) where AUTO located it.
    amplitude : float
        max |gamma| of the orbit there.
    multipliers : ndarray of complex
        AUTO's Floquet multipliers of that orbit (fort.9).
    index : int
        Position along the curve (index into the curve's point arrays) of the point.
    source : str
        The run that located it (``sweep``, or ``refine-N`` for a re-location).
    piece : int
        Which piece of the curve it belongs to (0 when the curve is one piece).
    label : int
        AUTO's LAB of the event in the run `source` (its orbit is in ``s.<source>``).
    between : bool
        False: `index` is the event's own point (AUTO located it on the curve's run).
        True: it was located by a re-run and lies between points `index` and `index` + 1.
    """

    type: str
    V: float
    amplitude: float
    multipliers: np.ndarray = field(repr=False)
    index: int
    source: str = "sweep"
    piece: int = 0
    label: int = 0
    between: bool = False

    @property
    def critical_multiplier(self) -> complex | None:
        """The Floquet multiplier that makes this event: the non-trivial one nearest +1 (LP),
        -1 (PD), or the unit circle (TR); None if there are no multipliers."""
        m = nontrivial_multipliers(self.multipliers)
        m = m[np.abs(m) > 1e-3]          # the oscillator's ~3.5e-6 is no candidate
        if m.size == 0:
            return None
        if self.type == "LP":
            dist = np.abs(m - 1.0)
        elif self.type == "PD":
            dist = np.abs(m + 1.0)
        else:
            dist = np.abs(np.abs(m) - 1.0)
        return complex(m[int(np.argmin(dist))])

    @property
    def check_distance(self) -> float:
        """How far the critical multiplier is from where the event type puts it (a check of
        AUTO's location: small at a well-located fold or flip)."""
        z = self.critical_multiplier
        if z is None:
            return float("nan")
        return abs(z - 1.0) if self.type == "LP" else abs(z + 1.0) if self.type == "PD" else abs(abs(z) - 1.0)

    def to_dict(self) -> dict:
        z = self.critical_multiplier
        return {
            "type": self.type,
            "V": self.V,
            "amplitude": self.amplitude,
            "multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
            "index": self.index,
            "source": self.source,
            "piece": self.piece,
            "label": self.label,
            "between": self.between,
            "critical_multiplier": None if z is None else [z.real, z.imag],
            "check_distance": self.check_distance,
        }


@dataclass(frozen=True)
class StabilityChange:
    """Stability changes between points i and i+1 with no AUTO event between them
    (a bifurcation stepped over): the pipeline re-runs this stretch with smaller steps."""

    index: int
    V: tuple[float, float]
    kind: str  # which way the critical multiplier left: "LP" (+1), "PD" (-1), "TR" (complex)


@dataclass(frozen=True)
class ResonanceCurve:
    """Amplitude against crank speed along one continuation, with stability and events.

    Arrays have shape (n_points,), in continuation order.

    Attributes
    ----------
    V, amplitude : ndarray of float
        Non-dimensional crank speed and max |gamma| over the orbit.
    stable : ndarray of bool
        From AUTO's sign of PT (negative = stable), i.e. all non-trivial |multipliers| < 1.
    branch, point : ndarray of int
        AUTO's BR and |PT| of each point.
    multipliers : list of ndarray
        Floquet multipliers of each point (fort.9), complex.
    events : list of Event
        In order along the curve.
    parameters : dict
        The model's parameter values (the fixed ones).
    raw : dict
        Paths of AUTO's raw files behind the curve (name -> Path).
    """

    model: str
    parameters: dict
    V: np.ndarray
    amplitude: np.ndarray
    stable: np.ndarray
    branch: np.ndarray
    point: np.ndarray
    multipliers: list = field(repr=False)
    events: list
    raw: dict = field(default_factory=dict)
    piece: np.ndarray | None = None

    def __post_init__(self):
        if self.piece is None:
            object.__setattr__(self, "piece", np.zeros(len(self.V), int))

    @property
    def n_pieces(self) -> int:
        return int(self.piece.max()) + 1 if len(self.piece) else 0

    def events_of(self, kind: str) -> list[Event]:
        return [e for e in self.events if e.type == kind]

    def with_events(self, events: list[Event]) -> "ResonanceCurve":
        ordered = sorted(events, key=lambda e: e.index)   # stable: events at one index keep their order
        return ResonanceCurve(self.model, self.parameters, self.V, self.amplitude, self.stable,
                              self.branch, self.point, self.multipliers, ordered, self.raw, self.piece)

    def passes_through(self, V: float, amplitude: float, V_scale: float, amp_scale: float, tol: float = 2e-3) -> bool:
        """Whether the curve passes within `tol` of the point (V, amplitude), distances in
        V measured in units of `V_scale` and amplitudes of `amp_scale` (e.g. the sweep's
        range and amp_max): the test that a seed orbit lies on a piece already found."""
        p = np.array([V / V_scale, amplitude / amp_scale])
        for k in range(self.n_pieces):
            idx = np.flatnonzero(self.piece == k)
            xy = np.column_stack([self.V[idx] / V_scale, self.amplitude[idx] / amp_scale])
            if len(xy) == 1:
                if np.linalg.norm(xy[0] - p) <= tol:
                    return True
                continue
            a, ab = xy[:-1], xy[1:] - xy[:-1]
            t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
            if np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)) <= tol:
                return True
        return False


def join_runs(parts: list[tuple["ResonanceCurve", bool]]) -> "ResonanceCurve":
    """One piece from the runs that continue it, each (curve, reversed): a backward run
    is reversed so that the piece runs in one direction; the seed orbit that both runs
    start from is kept once (an event on the dropped copy moves to the kept one)."""
    V, amp, stable, br, pt, mult, events = [], [], [], [], [], [], []
    for k, (c, rev) in enumerate(parts):
        n = len(c.V)
        order = np.arange(n)[::-1] if rev else np.arange(n)
        seed_at = None
        if k > 0 and not rev and len(V) > 0 and n > 0:
            order = order[1:]          # the seed point, already there (last) from the reversed run
            seed_at = len(V) - 1
        offset = len(V)
        position = {int(i): offset + j for j, i in enumerate(order)}
        if seed_at is not None:
            position[0] = seed_at
        V += c.V[order].tolist(); amp += c.amplitude[order].tolist(); stable += c.stable[order].tolist()
        br += c.branch[order].tolist(); pt += c.point[order].tolist(); mult += [c.multipliers[i] for i in order]
        ordered_events = reversed(c.events) if rev else c.events    # along the piece's direction
        for e in ordered_events:
            idx = position[e.index]
            if rev and e.between:
                # between points i and i+1 of the run = between j-1 and j of the reversed piece
                idx = position[e.index + 1] if e.index + 1 in position else max(idx - 1, offset)
            events.append(Event(e.type, e.V, e.amplitude, e.multipliers, idx, e.source, e.piece, e.label, e.between))
    first = parts[0][0]
    return ResonanceCurve(first.model, first.parameters, np.array(V, float), np.array(amp, float),
                          np.array(stable, bool), np.array(br, int), np.array(pt, int), mult,
                          sorted(events, key=lambda e: e.index), {})


def combine_pieces(pieces: list["ResonanceCurve"], raw: dict | None = None) -> "ResonanceCurve":
    """All pieces of a curve in one object: arrays concatenated, `piece` numbering them,
    every event told its piece."""
    if len(pieces) == 1:
        p = pieces[0]
        return ResonanceCurve(p.model, p.parameters, p.V, p.amplitude, p.stable, p.branch, p.point,
                              p.multipliers, p.events, dict(raw or {}), np.zeros(len(p.V), int))
    cat = lambda name: np.concatenate([getattr(p, name) for p in pieces])
    events, offset = [], 0
    for k, p in enumerate(pieces):
        events += [Event(e.type, e.V, e.amplitude, e.multipliers, e.index + offset, e.source, k, e.label, e.between)
                   for e in p.events]
        offset += len(p.V)
    first = pieces[0]
    return ResonanceCurve(first.model, first.parameters, cat("V"), cat("amplitude"), cat("stable"), cat("branch"),
                          cat("point"), [m for p in pieces for m in p.multipliers], events, dict(raw or {}),
                          np.concatenate([np.full(len(p.V), k) for k, p in enumerate(pieces)]))


def nontrivial_multipliers(multipliers: np.ndarray) -> np.ndarray:
    """Drop the phase multiplier (the one closest to 1, if within TRIVIAL_MULTIPLIER_TOL)."""
    m = np.asarray(multipliers, dtype=complex)
    if m.size == 0:
        return m
    k = int(np.argmin(np.abs(m - 1.0)))
    if abs(m[k] - 1.0) < TRIVIAL_MULTIPLIER_TOL:
        m = np.delete(m, k)
    return m


def critical_kind(before: np.ndarray, after: np.ndarray) -> str:
    """Which way a multiplier left (or entered) the unit circle between two points."""
    a, b = nontrivial_multipliers(before), nontrivial_multipliers(after)
    if a.size == 0 or b.size == 0:
        return "unknown"
    # the multiplier of largest modulus on the unstable side tells the crossing
    z = (b if np.max(np.abs(b)) >= np.max(np.abs(a)) else a)
    z = z[int(np.argmax(np.abs(z)))]
    if abs(z.imag) > 1e-8:
        return "TR"
    return "LP" if z.real > 0 else "PD"


def resonance_curve(model: str, parameters: dict, branches, diagnostics, continuation: str = "V",
                    amplitude: str = "AMPLITUDE", source: str = "sweep", raw: dict | None = None) -> ResonanceCurve:
    """Build a curve from parsed fort.7 branches and fort.9 diagnostics of one run.

    Parameters
    ----------
    branches : list of fortfiles Branch
        ``read_fort7`` of the sweep run (all its branches, concatenated in order).
    diagnostics : list of fortfiles point diagnostics
        ``read_fort9`` of the same run; matched to points by (branch, point).
    """
    by_point = {(d.branch, d.point): d.multipliers for d in diagnostics}
    V, amp, stable, br, pt, mult, events = [], [], [], [], [], [], []
    for b in branches:
        v_col, a_col = b.column(continuation), b.column(amplitude)
        for i in range(len(b.pt)):
            if not (np.isfinite(v_col[i]) and np.isfinite(a_col[i])):
                break        # the runner stops AUTO at its first NaN point; nothing after it counts
            p = abs(int(b.pt[i]))
            m = by_point.get((abs(int(b.number)), p), np.zeros(0, complex))
            V.append(v_col[i]); amp.append(a_col[i]); stable.append(b.pt[i] < 0)
            br.append(abs(int(b.number))); pt.append(p); mult.append(np.asarray(m, complex))
            kind = EVENT_TYPES.get(point_type(int(b.ty[i])))
            if kind is not None:
                events.append(Event(kind, float(v_col[i]), float(a_col[i]), mult[-1], len(V) - 1, source,
                                    label=int(b.lab[i])))
    return ResonanceCurve(model, dict(parameters), np.array(V, float), np.array(amp, float),
                          np.array(stable, bool), np.array(br, int), np.array(pt, int), mult, events,
                          dict(raw or {}))


def unlocated_changes(curve: ResonanceCurve) -> list[StabilityChange]:
    """Stability changes between neighbouring points with no event at either point, and
    lone events on a stable stretch.

    AUTO flags the first point after a located bifurcation with the new stability, so a
    change at point i+1 is explained when point i or i+1 is an event.  A fold or flip
    with stable orbits on both sides cannot be alone: a multiplier left the unit circle
    and came back within a step or two (a narrow period-doubling zone, two folds), and
    AUTO located only one of the pair; the stretch around it is re-run too.
    """
    explained = {e.index for e in curve.events} | {e.index + 1 for e in curve.events}
    changes = []
    for e in curve.events:
        i = e.index
        if 0 < i < len(curve.V) - 1 and curve.piece[i - 1] == curve.piece[i + 1] and e.type in ("LP", "PD"):
            if curve.stable[i - 1] and curve.stable[i + 1] and curve.stable[i]:
                partners = [o for o in curve.events if o is not e and o.type == e.type and abs(o.index - i) <= 1]
                if not partners:
                    changes.append(StabilityChange(i - 1, (float(curve.V[i - 1]), float(curve.V[i + 1])), e.type))
    for i in range(len(curve.V) - 1):
        if curve.piece[i] != curve.piece[i + 1]:
            continue
        if curve.stable[i] != curve.stable[i + 1] and (i + 1) not in explained and i not in explained:
            kind = critical_kind(curve.multipliers[i], curve.multipliers[i + 1])
            changes.append(StabilityChange(i, (float(curve.V[i]), float(curve.V[i + 1])), kind))
    return changes


def write_curve_csv(curve: ResonanceCurve, path: Path) -> None:
    """``curve.csv``: V, amplitude, stable, branch, point, piece (one row per continuation point)."""
    lines = ["V,amplitude,stable,branch,point,piece"]
    lines += [f"{v!r},{a!r},{int(s)},{b},{p},{k}" for v, a, s, b, p, k in
              zip(curve.V.tolist(), curve.amplitude.tolist(), curve.stable.tolist(), curve.branch.tolist(),
                  curve.point.tolist(), curve.piece.tolist())]
    Path(path).write_text("\n".join(lines) + "\n")


def amplitudes_at(curve: ResonanceCurve, V: float, stable_only: bool = True) -> np.ndarray:
    """Every amplitude the curve takes at speed V (linear between points; all pieces),
    of stable orbits only by default, sorted.  A point exactly at V counts once."""
    out = []
    for i in range(len(curve.V)):
        if curve.V[i] == V and (curve.stable[i] or not stable_only):
            out.append(curve.amplitude[i])
        if i + 1 == len(curve.V) or curve.piece[i] != curve.piece[i + 1]:
            continue
        v0, v1 = curve.V[i], curve.V[i + 1]
        if (v0 - V) * (v1 - V) < 0:
            if stable_only and not (curve.stable[i] and curve.stable[i + 1]):
                continue
            t = (V - v0) / (v1 - v0)
            out.append(curve.amplitude[i] + t * (curve.amplitude[i + 1] - curve.amplitude[i]))
    return np.sort(np.array(out, float))
