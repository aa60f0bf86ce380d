"""Every stability change of one AUTO run accounted for: labels against multiplier counts.

Along a run, the non-trivial Floquet multipliers outside the unit circle are counted at
every point (`stability.count`).  Each change of the counts between two neighbouring
points is one crossing of the circle or more (`stability.crossings`): through +1 a fold
or branch point, through -1 a flip, a complex pair a torus.  `account_run` matches
AUTO's labels to those crossings:

* a label is **confirmed** when its critical multiplier lies within
  `stability.LABEL_TOL` of where its type puts it, a crossing of its kind happens on one
  of its two sides, and (a fold) its V is extremal among its neighbours;
* a label the multipliers contradict is **rejected**, with the reason;
* a crossing that no label claims is **pending**: the pipeline re-runs AUTO over its
  bracket with smaller steps (`relocation.py`) until AUTO locates it, or reports it as
  unresolved.

A label whose multiplier is on target but changes no count may sit on a narrow zone
whose two ends AUTO stepped over (a multiplier out and back within a step): it is
pending too, as a ``pair``, and rejected only when smaller steps show no crossing.  A
rejected fold at which the run turns in V with no multiplier near +1 is a reversal of the
continuation, not a fold of the orbit (`RunAccount.reversal`): the pipeline restarts the
run past it with smaller steps.

Pure data: no AUTO runs, no files.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import stability
from .hidden import POSITIVE_AXIS, hidden_crossings
from .resonance import Event, RejectedLabel, ResonanceCurve, Unresolved
from .stability import LABEL_TOL, Counts

# A fold lies where V is extremal along the curve: AUTO's fold point may lie short of a
# neighbour by at most this, relative to V.  At a sharp fold the steps are nearly
# perpendicular to V and the neighbours' V scatter by ~1e-5 (relative) around the turn
# (slider-crank M = 5, mu1 = 0.05, R1 = 0.1, V = 0.30118); the unconverged location of
# the issue was 6e-4 short of its neighbour.
FOLD_V_TOL = 1e-4
# The same event met by two runs (a sweep and a re-run over the same stretch) is one:
# same type, V within MERGE_TOL and amplitude within MERGE_AMP_TOL, relative (re-runs use
# a finer mesh: a fold moves by up to 1e-5 in V, relative, from NTST 40 to 80, and the
# amplitude, a maximum over the mesh, by up to 1e-4).
MERGE_TOL = 5e-5
MERGE_AMP_TOL = 1e-3
# A rejected fold label at which the run turns in V, with no +1 crossing within this many
# points of it, is a reversal of the continuation, not a fold of the orbit.
REVERSAL_CLEARANCE = 3
# An orbit with a multiplier this close to the unit circle (||z| - 1|), far from any event
# (NEAR_CLEARANCE points), is re-run: a zone narrower than one step can hide there
# (slider-crank M = 3.36, mu1 = 0.062, R1 = 0.219, F = -0.049: a flip zone 0.3686-0.3710
# between two sweep orbits, one of them at -0.9977).
NEAR_CIRCLE = 5e-3
NEAR_CLEARANCE = 2


@dataclass(frozen=True)
class Change:
    """A stability change of a run that no label there explains, between points `lo` and
    `hi` of the run (hi = lo + 1 for a count change).

    kind: ``LP``, ``PD``, ``TR`` (the crossing), ``pair`` for a label whose multiplier is
    on target with no count change around it (`label` is that label), or ``near`` for an
    orbit with a multiplier close to the circle or a step inside which a crossing can hide
    (`near_kind` says which side; `why`, for the latter, what says so: `hidden.Hidden.why`)."""

    kind: str
    lo: int
    hi: int
    counts_before: Counts | None
    counts_after: Counts | None
    label: Event | None = None
    near_kind: str | None = None
    why: str | None = None

    def bracket(self, run: ResonanceCurve) -> tuple[tuple[float, float], tuple[float, float]]:
        """(V, amplitude) pairs of the two orbits bracketing the change."""
        return ((float(run.V[self.lo]), float(run.V[self.hi])),
                (float(run.amplitude[self.lo]), float(run.amplitude[self.hi])))

    @property
    def event_type(self) -> str:
        """The event type the change would be: its crossing, a pair's label type, or the
        side a near miss comes close to."""
        return self.label.type if self.kind == "pair" else self.near_kind if self.kind == "near" else self.kind

    def unresolved(self, run: ResonanceCurve, source: str, reason: str) -> Unresolved:
        """The change reported unresolved, with its bracket on `run`, the run that
        looked for it (`source`) and why it was not located."""
        (w0, w1), (b0, b1) = self.bracket(run)
        return Unresolved(self.event_type, (w0, w1), (b0, b1), self.counts_before, self.counts_after, source, reason)

    def refuted(self, run: ResonanceCurve, source: str, reason: str) -> RejectedLabel:
        """The count change rejected: a finer run shows no crossing of its kind there (no
        AUTO label: label 0, at the bracket's first orbit of `run`, the run `source`)."""
        (w0, _), (b0, _) = self.bracket(run)
        return RejectedLabel(self.kind, w0, b0, source, 0, reason)


@dataclass(frozen=True)
class RunAccount:
    """One run's labels and count changes, sorted out (see the module docstring).

    `events` carry the run's own indices; `reversal` is the index of the first rejected
    fold at which the run turns in V with no multiplier crossing +1 nearby, or None.
    Everything is accounted over the whole run; the pipeline decides what a reversal
    cuts."""

    events: list
    rejected: list
    pending: list
    reversal: int | None = None


def _event_kind(label_type: str) -> str:
    """The crossing a label claims: folds and branch points both cross +1."""
    return "LP" if label_type in ("LP", "BP") else label_type


def fold_overshoot(run: ResonanceCurve, i: int) -> float:
    """How far, relative to V, a neighbour of point i lies beyond it in V on the side of
    the turn (0 when V[i] is extremal among i-1, i, i+1, or i is an end of the run)."""
    if i <= 0 or i >= len(run.V) - 1:
        return 0.0
    a, v, b = run.V[i - 1], run.V[i], run.V[i + 1]
    if (v - a) * (v - b) >= 0:          # a maximum or a minimum
        return 0.0
    return float(min(abs(v - a), abs(v - b)) / max(abs(v), 1e-300))


def _turns_near(run: ResonanceCurve, i: int) -> bool:
    """Whether V has an extremum at point i - 1, i or i + 1 of the run."""
    dv = np.diff(run.V)
    return any(0 < k < len(run.V) - 1 and dv[k - 1] * dv[k] < 0 for k in (i - 1, i, i + 1))


def account_run(run: ResonanceCurve, near_misses: bool = True, hidden: bool = True, rates=()) -> RunAccount:
    """Sort out one AUTO run: its labels (the candidate `run.events` of `resonance_curve`)
    against the crossings its multiplier counts show.  `near_misses` adds the orbits
    whose multiplier comes close to the circle and turns away (`_near_misses`): for a
    sweep, not for the short re-runs of its changes, whose steps are far smaller.
    `hidden` adds the steps inside which the trend of the multipliers says a crossing can
    hide (`hidden.hidden_crossings`: a complex pair through the real axis, a multiplier
    dipping through the circle), for sweeps and re-runs alike; `rates` are the modes'
    r_k times the orbit's crank turns (`RunContext.modal_rates`), by which it leaves out
    the pairs of modes a step samples too coarsely."""
    counts = run.counts
    open_crossings = []           # [k, kind, direction]: between points k and k + 1
    for k in range(len(run.V) - 1):
        if counts[k] is not None and counts[k + 1] is not None:
            open_crossings += [[k, kind, d] for kind, d in stability.crossings(counts[k], counts[k + 1])]
    events, rejected, pairs = [], [], []
    reversal = None
    for label in run.events:
        i, kind = label.index, _event_kind(label.type)
        z = label.critical_multiplier
        dist = stability.distance(label.type, z)
        mine = [c for c in open_crossings if c[1] == kind and c[0] in (i - 1, i)]

        def reject(reason):
            rejected.append(RejectedLabel.of(label, reason))

        if not dist <= LABEL_TOL:
            where = {"LP": "+1", "BP": "+1", "PD": "-1"}.get(label.type, "the unit circle")
            reject(f"critical multiplier {_fmt(z)} is {dist:.3g} from {where} (tolerance {LABEL_TOL:g})")
            if label.type == "LP" and reversal is None and _turns_near(run, i) \
                    and not any(c[1] == "LP" and abs(c[0] + 0.5 - i) <= REVERSAL_CLEARANCE for c in open_crossings):
                reversal = i
            continue
        overshoot = fold_overshoot(run, i) if label.type == "LP" else 0.0
        if overshoot > FOLD_V_TOL:
            reject(f"not at the turning point: a neighbouring orbit lies {overshoot:.3g} (relative) beyond it in V "
                   f"(tolerance {FOLD_V_TOL:g}); AUTO's location did not converge")
            continue
        if not mine:
            pairs.append(Change("pair", max(i - 1, 0), min(i + 1, len(run.V) - 1), counts[max(i - 1, 0)],
                                counts[min(i + 1, len(run.V) - 1)], label))
            continue
        # the crossing on the side where the label's own count differs from its neighbour's
        c = min(mine, key=lambda c: abs(c[0] + 0.5 - i))
        open_crossings.remove(c)
        events.append(replace(label, counts_before=counts[c[0]], counts_after=counts[c[0] + 1]))
    pending = [Change(kind, k, k + 1, counts[k], counts[k + 1]) for k, kind, _ in open_crossings] + pairs
    if near_misses:
        pending += _near_misses(run, counts, events, pending)
    if hidden:
        pending += _hidden(run, counts, pending, rates)
    return RunAccount(events, rejected, sorted(pending, key=lambda c: c.lo), reversal)


def _near_misses(run: ResonanceCurve, counts, events, pending) -> list[Change]:
    """Orbits where a non-trivial multiplier comes within NEAR_CIRCLE of the unit circle
    and turns away, with no event, label or count change within NEAR_CLEARANCE points: a
    zone both ends of which lie within one step (out and back through -1 between two
    orbits) shows only so.  Each is pending as a ``near`` change over its two
    neighbouring steps."""
    busy = {e.index for e in run.events} | {c.lo for c in pending} | {c.hi for c in pending}

    def gap(i):
        z = stability.nontrivial(run.multipliers[i])
        z = z[np.abs(z) > 1e-3]
        return (np.inf, None) if z.size == 0 else (float(np.min(np.abs(np.abs(z) - 1.0))),
                                                   complex(z[int(np.argmin(np.abs(np.abs(z) - 1.0)))]))

    gaps = [gap(i)[0] for i in range(len(run.V))]
    out = []
    for i in range(1, len(run.V) - 1):
        # a multiplier that comes within NEAR_CIRCLE of the circle and turns away there
        # (a strict minimum of its distance): not one that creeps along it
        if counts[i] is None or not gaps[i] <= NEAR_CIRCLE or not gaps[i] < min(gaps[i - 1], gaps[i + 1]):
            continue
        if any(abs(i - j) <= NEAR_CLEARANCE for j in busy):
            continue
        near = gap(i)[1]
        kind = "TR" if abs(near.imag) > stability.REAL_TOL else ("LP" if near.real > 0 else "PD")
        out.append(Change("near", i - 1, i + 1, counts[i - 1], counts[i + 1], near_kind=kind))
        busy.add(i)
    return out


def _hidden(run: ResonanceCurve, counts, pending, rates=()) -> list[Change]:
    """The steps of `hidden.hidden_crossings`, each pending as a ``near`` change, steps
    next to one another (or to a near miss) as one change over them all; none within
    NEAR_CLEARANCE points of a label of its kind (there the crossing multiplier is near
    by itself).  A step next to a pending count change is kept: `relocate.group_changes`
    re-runs the two together."""
    labelled = [(e.index, _event_kind(e.type)) for e in run.events]
    steps = [h for h in hidden_crossings(run.V, run.amplitude, run.multipliers, counts, rates)
             if not any(k == h.kind and min(abs(h.lo - j), abs(h.hi - j)) <= NEAR_CLEARANCE for j, k in labelled)]
    near = [c for c in pending if c.kind == "near"]
    out: list[Change] = []
    for h in steps:
        if any(c.lo <= h.lo and h.hi <= c.hi for c in near):
            continue                               # a near miss's re-run covers it
        if out and h.lo <= out[-1].hi:
            # one change over both; a possible +1 crossing says so (settle re-sweeps those)
            first = h if h.why == POSITIVE_AXIS else out[-1]
            out[-1] = replace(out[-1], hi=h.hi, counts_after=counts[h.hi], near_kind=first.kind if first is h
                              else out[-1].near_kind, why=first.why)
            continue
        out.append(Change("near", h.lo, h.hi, counts[h.lo], counts[h.hi], near_kind=h.kind, why=h.why))
    return out


def merge_events(events: list[Event]) -> list[Event]:
    """Events of the same type at the same place (V within MERGE_TOL and amplitude within
    MERGE_AMP_TOL, relative) kept once: the first met."""
    kept: list[Event] = []
    for e in events:
        if not any(o.type == e.type and o.piece == e.piece and _close(o.V, e.V, MERGE_TOL)
                   and _close(o.amplitude, e.amplitude, MERGE_AMP_TOL) for o in kept):
            kept.append(e)
    return kept


def _close(a: float, b: float, tol: float) -> bool:
    return abs(a - b) <= tol * max(abs(a), abs(b), 1e-3)


def _fmt(z: complex | None) -> str:
    if z is None:
        return "none"
    return f"{z.real:.5g}" if z.imag == 0 else f"{z.real:.5g}{z.imag:+.5g}i"
