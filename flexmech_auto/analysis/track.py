"""A curve's stability along it, node by node: its orbits in order, with the events that
re-runs located between two orbits put in their place, and the amplitudes a curve takes
at one speed.  Pure data, for the zones of a map (`boundaries`, `zones`) and for tests
that read a curve at a speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .resonance import ResonanceCurve


@dataclass(frozen=True)
class TrackNode:
    """One node of `stability_track`: an orbit of the curve (with the AUTO events located
    on it, if any) or an event located between two orbits.  `stable_before` and `stable`
    say whether the curve is stable just before and just after the node along its piece
    (the same for an orbit without events; from the events' counts otherwise)."""

    V: float
    amplitude: float
    stable: bool
    piece: int
    index: int
    events: tuple = ()
    stable_before: bool = True


def _sides(events, fallback: bool) -> tuple[bool, bool]:
    """(stable before, stable after) a node carrying `events`, in order along the piece."""
    before = events[0].counts_before.unstable == 0 if events and events[0].counts_before is not None else fallback
    after = events[-1].counts_after.unstable == 0 if events and events[-1].counts_after is not None else fallback
    return before, after


def stability_track(curve: ResonanceCurve) -> list[TrackNode]:
    """The curve's orbits in order with the events that re-runs located between two of
    them put in their place, each saying whether the curve is stable before and after it.

    A narrow zone whose two ends both lie between the same two orbits (a flip pair a
    sweep stepped over) shows only here: both orbits are stable."""
    at, between = {}, {}
    for e in curve.events:
        (between if e.between else at).setdefault(e.index, []).append(e)
    nodes = []
    for i in range(len(curve.V)):
        here = tuple(at.get(i, ()))
        before, after = _sides(here, bool(curve.stable[i]))
        nodes.append(TrackNode(float(curve.V[i]), float(curve.amplitude[i]), after, int(curve.piece[i]), i, here,
                               before))
        inside = between.get(i, [])
        if inside and i + 1 < len(curve.V) and curve.piece[i + 1] == curve.piece[i]:
            v0, v1 = curve.V[i], curve.V[i + 1]
            span = v1 - v0 if v1 != v0 else 1.0
            state = after
            for e in sorted(inside, key=lambda e: (e.V - v0) / span):
                before, state = _sides((e,), not state)
                nodes.append(TrackNode(float(e.V), float(e.amplitude), state, int(curve.piece[i]), i, (e,), before))
    return nodes


def amplitudes_at(curve: ResonanceCurve, V: float, stable_only: bool = True) -> np.ndarray:
    """Every amplitude the curve takes at speed V (linear between the nodes of
    `stability_track`; all pieces), of stable orbits only by default, sorted.  A node
    exactly at V counts once (an event's orbit counts as stable when either side is)."""
    nodes = stability_track(curve)
    out = []
    for k, a in enumerate(nodes):
        if a.V == V and (a.stable or a.stable_before or not stable_only):
            out.append(a.amplitude)
        if k + 1 == len(nodes) or nodes[k + 1].piece != a.piece:
            continue
        b = nodes[k + 1]
        if (a.V - V) * (b.V - V) < 0:
            if stable_only and not (a.stable and b.stable_before):
                continue
            t = (V - a.V) / (b.V - a.V)
            out.append(a.amplitude + t * (b.amplitude - a.amplitude))
    return np.sort(np.array(out, float))
