"""The safe speeds of a curve (`safe_speeds.SafeSpeeds`) against a simulated speed sweep
of the same equations, away from the curve's events (where the motion slows down and the
grid brackets the event's speed):

* wherever the simulated motion is period-1, a stable period-1 orbit exists
  (`SafeSpeeds.is_safe`): the safe ranges hold every periodic motion the simulation finds;
* wherever the sweep is determined on an orbit (`Step.orbit`), the simulated motion is
  period-1, and every jump the determined sweep meets shows as a jump of the motion;
* where the sweep is not determined (off the period-1 orbits beside stable ones), what
  the simulation found is reported: period-1 (on one of them), or not.

Pure: takes the simulation's arrays (speeds, periods, statuses, the jumps it found), not
the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .safe_speeds import SafeSpeeds

# Speeds within this many simulated steps of an event of the curve are not judged: the
# motion slows down near a fold or a flip (a multiplier near the unit circle), so a
# finite run has not settled there, and the grid brackets the event's speed.
MARGIN_STEPS = 2.0


@dataclass(frozen=True)
class DirectionCheck:
    """One direction's comparison: the speeds judged and those near an event left out;
    `outside` (simulated period-1 where no stable orbit exists), `off` (not period-1
    where the sweep is determined on an orbit), each (speed, simulated period, -1 for a
    failed integration); the jumps of the determined sweep and whether the simulation
    shows each (speed, found); `undetermined` (speed, candidates, simulated period);
    `flips` each flip or torus the determined sweep meets with the simulated period at the
    first speed judged past it (2, 4, ...: period doubled; 0: none found, chaotic or
    quasi-periodic; 1: the motion went to a coexisting period-1 orbit)."""

    direction: str
    judged: int
    skipped: int
    outside: tuple
    off: tuple
    jumps: tuple
    undetermined: tuple
    flips: tuple = ()

    @property
    def agrees(self) -> bool:
        return not self.outside and not self.off and all(found for _, found in self.jumps)


def check_direction(result: SafeSpeeds, direction: str, V, period, status, jumps, events=(),
                    margin_steps: float = MARGIN_STEPS) -> DirectionCheck:
    """`result`'s sweep `direction` against a simulated one: speeds `V` (in sweep order),
    `period` (1 for period-1 motion; 0 none found), `status` (0: integrated), `jumps`
    (pairs of consecutive speeds between which the motion jumped), `events` the speeds of
    the curve's events (default: the orbits' ends)."""
    V = np.asarray(V, float)
    step = float(np.median(np.abs(np.diff(V)))) if len(V) > 1 else 0.0
    margin = margin_steps * step
    near = np.array(list(events) or [t.V for t in result.transitions], float)
    judged, skipped, outside, off, undetermined = 0, 0, [], [], []
    for v, p, s in zip(V, np.asarray(period), np.asarray(status)):
        v = float(v)
        if near.size and np.min(np.abs(near - v)) <= margin:
            skipped += 1
            continue
        judged += 1
        simulated = int(p) if int(s) == 0 else -1
        if simulated == 1 and not result.is_safe(v):
            outside.append((v, simulated))
        st = result.step(direction, v)
        if st is None:
            continue
        if st.orbit is not None and simulated != 1:
            off.append((v, simulated))
        elif not st.determined:
            undetermined.append((v, st.candidates, simulated))
    found, flips = [], []
    up = direction == "up"
    for t in (result.up if up else result.down):
        if t.kind == "jump" and t.to_orbit is not None:
            found.append((t.V, any(min(a, b) - margin <= t.V <= max(a, b) + margin for a, b in jumps)))
        elif t.kind in ("flip", "torus"):
            past = [(float(v), int(p) if int(s) == 0 else -1) for v, p, s in zip(V, period, status)
                    if (v > t.V + margin if up else v < t.V - margin)]
            if past:
                flips.append((t.V, past[0][1]))
    return DirectionCheck(direction, judged, skipped, tuple(outside), tuple(off), tuple(found), tuple(undetermined),
                          tuple(flips))
