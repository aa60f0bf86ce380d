"""A cascade's record: the sequences of successive flips with their Feigenbaum ratios and
accumulation speeds, every unresolved change with its branch and period, and the files
``events.json`` and ``cascade.json`` (`maps.cascade` computes the branches).

For each sequence of successive flips V_1 (period 1 -> 2), V_2 (2 -> 4), ..., the
Feigenbaum ratios delta_k = (V_k - V_{k-1}) / (V_{k+1} - V_k) and the accumulation speed
V_inf = V_n + (V_n - V_{n-1}) / (delta - 1) (with the last measured delta, or Feigenbaum's
4.669 when one ratio cannot be formed) estimate where the periodic orbits give way to
chaos; a line whose flips close in on one speed is a cascade proper (`Sequence.converging`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic

FEIGENBAUM_DELTA = 4.669201609


@dataclass(frozen=True)
class Sequence:
    """Successive flips V_1 (period 1 -> 2), V_2 (2 -> 4), ... down one line of descent,
    with the Feigenbaum ratios and the estimated accumulation speed."""

    periods: tuple
    V: tuple
    deltas: tuple
    V_accumulation: float
    delta_used: float

    @property
    def converging(self) -> bool:
        """A cascade proper: three flips or more, moving one way in V, each gap shorter
        than the one before (every ratio > 1; Feigenbaum's limit is 4.669)."""
        steps = np.diff(self.V)
        return len(self.V) >= 3 and bool(np.all(steps > 0) or np.all(steps < 0)) and all(d > 1 for d in self.deltas)


def feigenbaum_sequences(branches: list, links: list = ()) -> list[Sequence]:
    """Every line of descent of two or more successive flips, from each period-1 flip
    down, with its ratios and accumulation estimate.

    A flip of a branch of period p belongs to the branch of period 2p it was switched to,
    or, for the far end of a "bubble", to the branch that came back to it (`links`:
    (branch number, parent number, flip)).  The next flip of the line is the one of that
    branch nearest to it along the branch."""
    by_number = {b.number: b for b in branches}
    child_of = {}
    for b in branches:
        if b.origin is not None:
            child_of[(b.parent, id(b.origin))] = b
    for number, parent, flip in links:
        child_of.setdefault((parent, id(flip)), by_number[number])

    def successor(child, flip: Event) -> Event | None:
        flips = [e for e in child.curve.events if e.type == "PD"]
        if not flips:
            return None
        V, amp = child.curve.V, child.curve.amplitude
        scale_V, scale_a = max(float(np.ptp(V)), 1e-12), max(float(np.ptp(amp)), 1e-12)
        start = int(np.argmin(np.hypot((V - flip.V) / scale_V, (amp - flip.amplitude) / scale_a)))
        steps = np.r_[0.0, np.cumsum(np.hypot(np.diff(V) / scale_V, np.diff(amp) / scale_a))]
        return min(flips, key=lambda e: abs(steps[e.index] - steps[start]))

    def paths(branch, flip: Event, trail):
        trail = trail + [(branch.period, flip.V)]
        child = child_of.get((branch.number, id(flip)))
        nxt = successor(child, flip) if child is not None else None
        if nxt is None:
            yield trail
        else:
            yield from paths(child, nxt, trail)

    out = []
    root = branches[0]
    for flip in (e for e in root.curve.events if e.type == "PD"):
        for trail in paths(root, flip, []):
            if len(trail) < 2:
                continue
            V = [v for _, v in trail]
            deltas = tuple((V[k] - V[k - 1]) / (V[k + 1] - V[k]) for k in range(1, len(V) - 1)
                           if V[k + 1] != V[k])
            delta = deltas[-1] if deltas else FEIGENBAUM_DELTA
            V_inf = V[-1] + (V[-1] - V[-2]) / (delta - 1) if delta != 1 else float("nan")
            out.append(Sequence(tuple(p for p, _ in trail), tuple(V), deltas, float(V_inf), float(delta)))
    return out


def unresolved_changes(branches: list) -> list[dict]:
    """Every change of every branch that no AUTO run located, with its branch and period
    (the top-level record of cascade.json and events.json, and of the summaries)."""
    return [{"branch": b.number, "period": b.period, **u.to_dict()} for b in branches for u in b.curve.unresolved]


def write_cascade_outputs(branches: list, sequences: list[Sequence], links: list, out: Path,
                          cost: dict | None = None, dropped: list = ()) -> None:
    """``events.json`` (every event of every branch, with `period` and the parent flip;
    every unresolved change, with its branch and period) and ``cascade.json`` (the
    unresolved changes first, the branches with what was cut of them, the flips whose
    doubled branch was dropped, the sequences of flips, their Feigenbaum ratios and
    accumulation speeds), atomically."""
    events = []
    for b in branches:
        for e in b.curve.events:
            events.append({**e.to_dict(), "period": b.period, "branch": b.number,
                           "parent": None if b.parent is None else {"branch": b.parent, "V": b.origin.V,
                                                                    "amplitude": b.origin.amplitude}})
    unresolved = unresolved_changes(branches)
    doc = {"unresolved": unresolved, "branches": [
        {"branch": b.number, "period": b.period, "parent": b.parent,
         "from_flip_V": None if b.origin is None else b.origin.V, "points": int(len(b.curve.V)),
         "V_range": [float(np.min(b.curve.V)), float(np.max(b.curve.V))], "dir": os.path.relpath(b.out, out),
         "way": b.way, "unresolved": len(b.curve.unresolved),
         "retraced": [{"run": name, "reason": why} for name, why in b.retraced],
         "meets_half_period_at_V": [{"run": name, "V": V} for name, V in b.meets]} for b in branches],
        "dropped": [{"parent": p, "flip_V": f.V, "period": period, "reason": why} for p, f, period, why in dropped],
        "links": [{"branch": n, "parent": p, "flip_V": f.V} for n, p, f in links],
        "sequences": [{"periods": list(s.periods), "V": list(s.V), "feigenbaum_ratios": list(s.deltas),
                       "delta_used": s.delta_used, "V_accumulation": s.V_accumulation} for s in sequences],
        "feigenbaum_delta": FEIGENBAUM_DELTA, "cost": cost or {}}
    write_text_atomic(out / "events.json", json.dumps({"unresolved": unresolved, "events": events}, indent=2) + "\n")
    write_text_atomic(out / "cascade.json", json.dumps(doc, indent=2) + "\n")
