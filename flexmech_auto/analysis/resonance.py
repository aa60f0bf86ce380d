"""Resonance curves (amplitude vs crank speed V) from AUTO's periodic-orbit branches.

A `ResonanceCurve` holds every continuation point with its stability, Floquet
multipliers and their counts by side of the unit circle (`stability.Counts`), and the
bifurcations met along the curve in order (paper section 3: a multiplier leaving the
unit circle through +1 is a fold or jump (LP), through -1 a flip or period doubling
(PD), a complex pair a torus (TR)).  Every event is an AUTO label that the multipliers
confirm (`events.account_run`); labels they contradict are kept apart as `rejected`,
and changes of the counts that no AUTO run could locate as `unresolved`.  Pure data
from parsed files: no AUTO runs here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..fortfiles import PointType, point_type
from .geometry import polyline_distance
from . import stability
from .stability import Counts

# AUTO's point types of periodic-solution events (AUTO-07p manual, fort.7 TY codes 5-8),
# and the paper's name for each.
EVENT_TYPES = {PointType.LP_ODE: "LP", PointType.BP_ODE: "BP", PointType.PD: "PD", PointType.TR: "TR"}
EVENT_MEANING = {"LP": "fold (jump)", "PD": "flip (period doubling)", "TR": "torus (Neimark-Sacker)", "BP": "branch point"}


@dataclass(frozen=True)
class Event:
    """A bifurcation on a resonance curve, located by AUTO and confirmed by the multipliers.

    Attributes
    ----------
    type : str
        ``LP`` (fold, jump), ``PD`` (flip, period doubling), ``TR`` (torus), ``BP``.
    V : float
        Non-dimensional crank speed (eq. 34) where AUTO located it.
    amplitude : float
        ``max |gamma|`` of the orbit there.
    multipliers : ndarray of complex
        AUTO's Floquet multipliers of that orbit (fort.9).
    index : int
        Position along the curve (index into the curve's point arrays) of the point.
    source : str
        The run that located it (``sweep``, or ``sweep.r1``, ``sweep.r1.2`` for the re-runs that located it).
    piece : int
        Which piece of the curve it belongs to (0 when the curve is one piece).
    label : int
        AUTO's LAB of the event in the run `source` (its orbit is in ``s.<source>``).
    between : bool
        False: `index` is the event's own point (AUTO located it on the curve's run).
        True: it was located by a re-run and lies between points `index` and `index` + 1.
    counts_before, counts_after : Counts or None
        Multipliers outside the unit circle on the orbits just before and just after it
        along the run that located it (`stability.Counts`).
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
    counts_before: Counts | None = None
    counts_after: Counts | None = None

    @property
    def critical_multiplier(self) -> complex | None:
        """The Floquet multiplier that crossed: the non-trivial one nearest +1 (LP, BP),
        -1 (PD), or the complex one nearest the unit circle (TR); None without multipliers."""
        return stability.critical(self.type, self.multipliers)

    @property
    def check_distance(self) -> float:
        """How far the critical multiplier is from where the event type puts it (small at a
        well-located event; accepted only below `stability.LABEL_TOL`)."""
        return stability.distance(self.type, self.critical_multiplier)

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
            "counts_before": None if self.counts_before is None else list(self.counts_before.as_tuple()),
            "counts_after": None if self.counts_after is None else list(self.counts_after.as_tuple()),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Event":
        counts = lambda c: None if c is None else Counts(*c)
        return cls(d["type"], d["V"], d["amplitude"], np.array([complex(*z) for z in d["multipliers"]]),
                   d["index"], d["source"], d.get("piece", 0), d.get("label", 0), d.get("between", False),
                   counts(d.get("counts_before")), counts(d.get("counts_after")))


@dataclass(frozen=True)
class RejectedLabel:
    """An AUTO label the Floquet multipliers contradict: not an event (`reason` says why)."""

    type: str
    V: float
    amplitude: float
    source: str
    label: int
    reason: str
    critical_multiplier: complex | None = None
    piece: int = 0

    @classmethod
    def of(cls, label: "Event", reason: str) -> "RejectedLabel":
        """Label `label` (a candidate event of a run) rejected for `reason`."""
        return cls(label.type, label.V, label.amplitude, label.source, label.label, reason, label.critical_multiplier)

    def to_dict(self) -> dict:
        z = self.critical_multiplier
        return {"type": self.type, "V": self.V, "amplitude": self.amplitude, "source": self.source,
                "label": self.label, "reason": self.reason, "piece": self.piece,
                "critical_multiplier": None if z is None else [z.real, z.imag]}

    @classmethod
    def from_dict(cls, d: dict) -> "RejectedLabel":
        z = d.get("critical_multiplier")
        return cls(d["type"], d["V"], d["amplitude"], d["source"], d["label"], d["reason"],
                   None if z is None else complex(*z), d.get("piece", 0))


@dataclass(frozen=True)
class Unresolved:
    """A change of the multiplier counts that no AUTO run located: its bracket.

    `V` and `amplitude` are the two orbits (in run order) between which the count changed;
    `kind` the event the change would be (LP, PD, TR), or ``reversal`` where the
    continuation turned back without a fold (the curve beyond is not computed)."""

    kind: str
    V: tuple[float, float]
    amplitude: tuple[float, float]
    counts_before: Counts | None
    counts_after: Counts | None
    source: str
    reason: str
    piece: int = 0

    @classmethod
    def reversal(cls, run: "ResonanceCurve", i: int, source: str, reason: str) -> "Unresolved":
        """The continuation's turn in V between points i - 1 and i of `run`, no fold."""
        return cls("reversal", (float(run.V[i - 1]), float(run.V[i])),
                   (float(run.amplitude[i - 1]), float(run.amplitude[i])), None, None, source, reason)

    def to_dict(self) -> dict:
        c = lambda x: None if x is None else list(x.as_tuple())
        return {"kind": self.kind, "V": list(self.V), "amplitude": list(self.amplitude),
                "counts_before": c(self.counts_before), "counts_after": c(self.counts_after),
                "source": self.source, "reason": self.reason, "piece": self.piece}

    @classmethod
    def from_dict(cls, d: dict) -> "Unresolved":
        c = lambda x: None if x is None else Counts(*x)
        return cls(d["kind"], tuple(d["V"]), tuple(d["amplitude"]), c(d["counts_before"]), c(d["counts_after"]),
                   d["source"], d["reason"], d.get("piece", 0))


@dataclass(frozen=True)
class ResonanceCurve:
    """Amplitude against crank speed along one continuation, with stability and events.

    Arrays have shape (n_points,), in continuation order.

    Attributes
    ----------
    V, amplitude : ndarray of float
        Non-dimensional crank speed and ``max |gamma|`` over the orbit.
    stable : ndarray of bool
        No non-trivial multiplier outside the unit circle (`counts`); AUTO's sign of PT
        (negative = stable) where it wrote no multipliers.
    branch, point : ndarray of int
        AUTO's BR and ``|PT|`` of each point.
    multipliers : list of ndarray
        Floquet multipliers of each point (fort.9), complex.
    events : list of Event
        In order along the curve; each confirmed by the multipliers.
    parameters : dict
        The model's parameter values (the fixed ones).
    raw : dict
        Paths of AUTO's raw files behind the curve (name -> Path).
    piece : ndarray of int
        Which piece each point belongs to.
    rejected : list of RejectedLabel
        AUTO labels that are not events.
    unresolved : list of Unresolved
        Count changes no AUTO run could locate.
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
    rejected: list = field(default_factory=list)
    unresolved: list = field(default_factory=list)

    def __post_init__(self):
        if self.piece is None:
            object.__setattr__(self, "piece", np.zeros(len(self.V), int))

    @property
    def counts(self) -> list[Counts | None]:
        """`stability.Counts` of every point (None where AUTO wrote no multipliers)."""
        return [stability.count(m) for m in self.multipliers]

    @property
    def n_pieces(self) -> int:
        return int(self.piece.max()) + 1 if len(self.piece) else 0

    def events_of(self, kind: str) -> list[Event]:
        return [e for e in self.events if e.type == kind]

    def with_events(self, events: list[Event], rejected: list | None = None,
                    unresolved: list | None = None) -> "ResonanceCurve":
        """A copy with these events (sorted along the curve; events at one index keep their
        order) and, when given, these rejected labels and unresolved changes."""
        ordered = sorted(events, key=lambda e: e.index)
        return replace(self, events=ordered, rejected=self.rejected if rejected is None else list(rejected),
                       unresolved=self.unresolved if unresolved is None else list(unresolved))

    def passes_through(self, V: float, amplitude: float, V_scale: float, amp_scale: float, tol: float = 2e-3) -> bool:
        """Whether the curve passes within `tol` of the point (V, amplitude), distances in
        V measured in units of `V_scale` and amplitudes of `amp_scale` (e.g. the sweep's
        range and amp_max): the test that a seed orbit lies on a piece already found."""
        p = np.array([V / V_scale, amplitude / amp_scale])
        for k in range(self.n_pieces):
            idx = np.flatnonzero(self.piece == k)
            if polyline_distance(self.V[idx] / V_scale, self.amplitude[idx] / amp_scale, p) <= tol:
                return True
        return False


def join_runs(parts: list[tuple["ResonanceCurve", bool]]) -> "ResonanceCurve":
    """One piece from the runs that continue it, each (curve, reversed): a backward run
    is reversed so that the piece runs in one direction; the seed orbit that both runs
    start from is kept once (an event on the dropped copy moves to the kept one)."""
    V, amp, stable, br, pt, mult, events, rejected, unresolved = [], [], [], [], [], [], [], [], []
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
            before, after = e.counts_before, e.counts_after
            if rev:
                before, after = after, before
                if e.between:
                    # between points i and i+1 of the run = between j-1 and j of the reversed piece
                    idx = position[e.index + 1] if e.index + 1 in position else max(idx - 1, offset)
            events.append(replace(e, index=idx, counts_before=before, counts_after=after))
        rejected += c.rejected
        unresolved += [replace(u, V=u.V[::-1], amplitude=u.amplitude[::-1], counts_before=u.counts_after,
                               counts_after=u.counts_before) if rev else u for u in c.unresolved]
    first = parts[0][0]
    return ResonanceCurve(first.model, first.parameters, np.array(V, float), np.array(amp, float),
                          np.array(stable, bool), np.array(br, int), np.array(pt, int), mult,
                          sorted(events, key=lambda e: e.index), {}, None, rejected, unresolved)


def slice_run(run: "ResonanceCurve", lo: int, hi: int) -> "ResonanceCurve":
    """Points lo .. hi - 1 of one run, with the events that lie on them (re-indexed)."""
    keep = slice(lo, hi)
    events = [replace(e, index=e.index - lo) for e in run.events if lo <= e.index < hi]
    return ResonanceCurve(run.model, run.parameters, run.V[keep], run.amplitude[keep], run.stable[keep],
                          run.branch[keep], run.point[keep], run.multipliers[keep], events, dict(run.raw), None,
                          list(run.rejected), list(run.unresolved))


def chain_runs(parts: list["ResonanceCurve"]) -> "ResonanceCurve":
    """Runs that continue one another in one direction, each starting on the last orbit of
    the one before (a restart past a reversal): that orbit is kept once."""
    out = parts[0]
    for p in parts[1:]:
        p = slice_run(p, 1, len(p.V))
        n = len(out.V)
        events = out.events + [replace(e, index=e.index + n) for e in p.events]
        out = ResonanceCurve(out.model, out.parameters, np.r_[out.V, p.V], np.r_[out.amplitude, p.amplitude],
                             np.r_[out.stable, p.stable], np.r_[out.branch, p.branch], np.r_[out.point, p.point],
                             list(out.multipliers) + list(p.multipliers), events, dict(out.raw), None,
                             out.rejected + [r for r in p.rejected if r not in out.rejected],
                             out.unresolved + [u for u in p.unresolved if u not in out.unresolved])
    return out


def combine_pieces(pieces: list["ResonanceCurve"], raw: dict | None = None) -> "ResonanceCurve":
    """All pieces of a curve in one object: arrays concatenated, `piece` numbering them,
    every event, rejected label and unresolved change told its piece."""
    events, rejected, unresolved, offset = [], [], [], 0
    for k, p in enumerate(pieces):
        events += [replace(e, index=e.index + offset, piece=k) for e in p.events]
        rejected += [replace(r, piece=k) for r in p.rejected]
        unresolved += [replace(u, piece=k) for u in p.unresolved]
        offset += len(p.V)
    cat = lambda name: np.concatenate([getattr(p, name) for p in pieces])
    first = pieces[0]
    return ResonanceCurve(first.model, first.parameters, cat("V"), cat("amplitude"), cat("stable"), cat("branch"),
                          cat("point"), [m for p in pieces for m in p.multipliers], events, dict(raw or {}),
                          np.concatenate([np.full(len(p.V), k) for k, p in enumerate(pieces)]), rejected, unresolved)


def resonance_curve(model: str, parameters: dict, branches, diagnostics, continuation: str = "V",
                    amplitude: str = "AMPLITUDE", source: str = "sweep", raw: dict | None = None) -> ResonanceCurve:
    """Build a curve from parsed fort.7 branches and fort.9 diagnostics of one run.

    Its `events` are the run's AUTO labels (LP, BP, PD, TR) as they stand: candidates,
    which `events.account_run` confirms against the multipliers or rejects.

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
            counts = stability.count(m)
            # stable: no non-trivial multiplier outside the unit circle (AUTO's own sign of
            # PT where it wrote no multipliers); the two agree except at AUTO's labels,
            # where its flag may already say the other side
            V.append(v_col[i]); amp.append(a_col[i])
            stable.append(counts.unstable == 0 if counts is not None else b.pt[i] < 0)
            br.append(abs(int(b.number))); pt.append(p); mult.append(np.asarray(m, complex))
            kind = EVENT_TYPES.get(point_type(int(b.ty[i])))
            if kind is not None:
                events.append(Event(kind, float(v_col[i]), float(a_col[i]), mult[-1], len(V) - 1, source,
                                    label=int(b.lab[i])))
    return ResonanceCurve(model, dict(parameters), np.array(V, float), np.array(amp, float),
                          np.array(stable, bool), np.array(br, int), np.array(pt, int), mult, events,
                          dict(raw or {}))


def write_curve_csv(curve: ResonanceCurve, path: Path) -> None:
    """``curve.csv``: V, amplitude, stable, the multiplier counts n_plus, n_minus, n_complex
    (`stability.Counts`; empty where AUTO wrote no multipliers), branch, point, piece (one
    row per continuation point)."""
    lines = ["V,amplitude,stable,n_plus,n_minus,n_complex,branch,point,piece"]
    for v, a, s, c, b, p, k in zip(curve.V.tolist(), curve.amplitude.tolist(), curve.stable.tolist(), curve.counts,
                                   curve.branch.tolist(), curve.point.tolist(), curve.piece.tolist()):
        n = ",," if c is None else f"{c.n_plus},{c.n_minus},{c.n_complex}"
        lines.append(f"{v!r},{a!r},{int(s)},{n},{b},{p},{k}")
    Path(path).write_text("\n".join(lines) + "\n")
