"""The safe speeds of a settled resonance curve: the crank-speed ranges where a stable
periodic orbit exists and which orbit each range is on, the jumps at its folds going up
and going down with the hysteresis between them, the flips (and tori) where the motion
leaves the period-1 orbits, and what a slow run-up from rest and a run-down meet.  A pure
function of the curve (`safe_speeds`), no AUTO runs, no files.

Rules (Beale & Lee 1996, section 3: a multiplier leaving the unit circle through +1 is a
fold, a jump; through -1 a flip, period doubling; as a complex pair a torus):

* an **orbit** is a stretch of the curve between two stability changes along one piece
  whose every segment is stable (`analysis.track.stability_track`: events a re-run
  located between two points are in their place); it ends at a fold (LP), a flip (PD),
  a torus (TR), a branch point (BP), the computed range (V_min, V_max), the piece's end
  short of it (the amplitude stop), or a change no run located (``unlocated``);
* at an orbit's **fold** the motion jumps to the stable orbit there, continuing in the
  same direction, nearest in amplitude (none: off the computed orbits); a jump up from
  orbit a to b and one down from b to a make a **hysteresis** loop between their speeds;
* at a **flip** the motion turns period-2 (a supercritical flip) or leaves for another
  attractor, chaotic motion included; at a **torus** it turns quasi-periodic.  What it
  does then is not on the period-1 curve: a stable period-2 or chaotic motion may
  persist beside the stable period-1 orbits (the simulation says: `simulate`), so a
  **sweep** (quasi-static, up from V_min on the stable orbit of least amplitude there,
  the motion from rest; down from V_max where the sweep up ends) is *determined* only up
  to the first speed where it leaves the period-1 orbits; beyond it, each interval lists
  the stable orbits the motion may be on (none: no stable period-1 orbit there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .resonance import EVENT_MEANING, ResonanceCurve
from .track import stability_track

# What ends an orbit, in words.
END_MEANING = {**EVENT_MEANING, "range": "end of the computed speed range",
               "amplitude stop": "end of the computed piece (the amplitude stop)",
               "unlocated": "a stability change no AUTO run located"}


@dataclass(frozen=True)
class Tolerances:
    """The named tolerances of `safe_speeds`, each relative to the curve's speed span.

    same_speed : two speeds closer than this count as one (an orbit's end and another's
        start, an orbit covering a speed).
    range_end : an orbit's end within this of the curve's lowest or highest speed is the
        end of the computed range (AUTO stops a sweep at V_max to about 1e-8).
    """

    same_speed: float = 1e-9
    range_end: float = 1e-6


@dataclass(frozen=True)
class End:
    """What bounds an orbit at one end: `kind` (LP, PD, TR, BP, ``range``, ``amplitude
    stop``, ``unlocated``), its speed and amplitude, and the event (None for the others)."""

    kind: str
    V: float
    amplitude: float
    event: object = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class Orbit:
    """One stable stretch of the curve: numbered 1, 2, ... by its lowest speed; its piece,
    speeds, amplitudes (min and max over it), the ends at its lowest and highest speed, and
    its points (`first` to `last`, indices into the curve's arrays)."""

    number: int
    piece: int
    V_low: float
    V_high: float
    amplitude_min: float
    amplitude_max: float
    low: End
    high: End
    first: int = 0
    last: int = 0

    def points(self) -> np.ndarray:
        """Indices into the curve's arrays of its points, ends included."""
        return np.arange(self.first, self.last + 1)

    def covers(self, V: float, tol: float) -> bool:
        """Whether the orbit exists at `V` (its ends included, within `tol`)."""
        return self.V_low - tol <= V <= self.V_high + tol

    def amplitude_at(self, curve: ResonanceCurve, V: float) -> float:
        """Its amplitude at `V` (linear between the curve's points; the nearer end outside)."""
        idx = self.points()
        v = np.r_[curve.V[idx], self.low.V, self.high.V]
        a = np.r_[curve.amplitude[idx], self.low.amplitude, self.high.amplitude]
        order = np.argsort(v)
        return float(np.interp(V, v[order], a[order]))


@dataclass(frozen=True)
class Transition:
    """What ends orbit `from_orbit` at speed `V` met in `direction` (``up`` at the orbit's
    highest speed, ``down`` at its lowest): `kind` is ``jump`` (a fold: to orbit
    `to_orbit`, or off the computed orbits when None), ``flip`` (period doubling),
    ``torus`` or ``leaves`` (a piece's end, a change no run located); `coexisting` the
    other stable orbits there, continuing in that direction."""

    direction: str
    kind: str
    V: float
    from_orbit: int | None
    to_orbit: int | None
    amplitude_from: float | None = None
    amplitude_to: float | None = None
    coexisting: tuple = ()


@dataclass(frozen=True)
class Span:
    """A speed interval with orbits: a safe range (the stable orbits there), or a
    hysteresis loop (`orbits` = (a, b): up on a until its jump to b, down on b until its
    jump back to a)."""

    V_low: float
    V_high: float
    orbits: tuple


@dataclass(frozen=True)
class Step:
    """One interval of a sweep: on orbit `orbit` (determined), or off the period-1 orbits
    (`orbit` None) with `candidates` the stable orbits it may be on (empty: none exists
    there, the motion is off them for certain)."""

    V_low: float
    V_high: float
    orbit: int | None
    candidates: tuple = ()

    @property
    def determined(self) -> bool:
        return self.orbit is not None or not self.candidates


@dataclass(frozen=True)
class SafeSpeeds:
    """The safe speeds of one curve (`safe_speeds`).

    Attributes
    ----------
    model, parameters : the curve's
    V_range : (float, float)
        The curve's lowest and highest speed.
    orbits : tuple of Orbit
    safe : tuple of Span
        Where at least one stable orbit exists, with the orbits there.
    unsafe : tuple of (float, float)
        Where none does (within V_range).
    transitions : tuple of Transition
        Every orbit's end but the computed range's: its jump (a fold, up at the orbit's
        highest speed, down at its lowest), flip, torus or other end, by speed.
    hysteresis : tuple of Span
        Each loop (`orbits` = (the orbit of the jump up, the orbit of the jump down)).
    up, down : tuple of Transition
        What the sweep meets while determined, in its order.
    paths : dict
        ``{"up": (Step, ...), "down": (...)}`` in the sweep's order.
    unsettled : tuple of str
        Stability changes of the curve no AUTO run located (its ``unresolved``).
    tolerances : Tolerances
    """

    model: str
    parameters: dict
    V_range: tuple
    orbits: tuple
    safe: tuple
    unsafe: tuple
    transitions: tuple
    hysteresis: tuple
    up: tuple
    down: tuple
    paths: dict
    unsettled: tuple
    tolerances: Tolerances

    def orbit(self, number: int) -> Orbit:
        return self.orbits[number - 1]

    def step(self, direction: str, V: float) -> Step | None:
        """The interval of sweep `direction` holding `V` (the first one, at a boundary)."""
        for st in self.paths[direction]:
            if st.V_low <= V <= st.V_high:
                return st
        return None

    def is_safe(self, V: float) -> bool:
        """Whether a stable period-1 orbit exists at `V`."""
        return any(s.V_low <= V <= s.V_high for s in self.safe)


def _end(node, first_or_last: bool, V_range: tuple, tol: float) -> End:
    kinds = [e.type for e in node.events if e.type in ("LP", "PD", "TR", "BP")]
    if kinds:
        event = next(e for e in node.events if e.type == kinds[0])
        return End(kinds[0], node.V, node.amplitude, event)
    if first_or_last and (abs(node.V - V_range[0]) <= tol or abs(node.V - V_range[1]) <= tol):
        return End("range", node.V, node.amplitude)
    return End("amplitude stop" if first_or_last else "unlocated", node.V, node.amplitude)


def stable_orbits(curve: ResonanceCurve, tolerances: Tolerances = Tolerances()) -> tuple:
    """The curve's stable stretches (`Orbit`), numbered by their lowest speed."""
    nodes = stability_track(curve)
    if not nodes:
        return ()
    V_range = (float(np.min(curve.V)), float(np.max(curve.V)))
    span = max(V_range[1] - V_range[0], 1e-300)
    tol = tolerances.range_end * span
    stretches, start = [], None
    for k, node in enumerate(nodes):
        last = k + 1 == len(nodes) or nodes[k + 1].piece != node.piece
        ok = not last and node.stable and nodes[k + 1].stable_before
        if ok and start is None:
            start = k
        if not ok and start is not None:
            stretches.append((start, k))
            start = None
    found = []
    for a, b in stretches:
        piece = [n for n in nodes[a: b + 1]]
        first = a == 0 or nodes[a - 1].piece != nodes[a].piece
        last = b + 1 == len(nodes) or nodes[b + 1].piece != nodes[b].piece
        ends = (_end(nodes[a], first, V_range, tol), _end(nodes[b], last, V_range, tol))
        low, high = ends if nodes[a].V <= nodes[b].V else ends[::-1]
        amps = [n.amplitude for n in piece]
        # its points: from the first node's orbit (or the point after, for an event between
        # two points) to the last node's
        first = nodes[a].index + (1 if nodes[a].events and nodes[a].events[0].between else 0)
        found.append((min(n.V for n in piece), max(n.V for n in piece), nodes[a].piece, min(amps), max(amps),
                      low, high, first, max(first, nodes[b].index)))
    found.sort(key=lambda f: (f[0], f[3]))
    return tuple(Orbit(k + 1, *f[2:3], f[0], f[1], *f[3:]) for k, f in enumerate(found))


def _union(orbits, tol: float) -> list:
    spans = []
    for o in sorted(orbits, key=lambda o: o.V_low):
        if spans and o.V_low <= spans[-1][1] + tol:
            spans[-1][1] = max(spans[-1][1], o.V_high)
        else:
            spans.append([o.V_low, o.V_high])
    return spans


def _ends(curve, orbits, tol: float) -> list:
    """Every orbit's end but the computed range's, as the `Transition` met there in the
    direction that reaches it (up at an orbit's highest speed, down at its lowest)."""
    out = []
    for o in orbits:
        for direction, end in (("up", o.high), ("down", o.low)):
            if end.kind == "range":
                continue
            up = direction == "up"
            at = end.V
            others = [x for x in orbits if x is not o and x.covers(at, tol)
                      and (x.V_high > at + tol if up else x.V_low < at - tol)]
            a_from = o.amplitude_at(curve, at)
            if end.kind == "LP":
                target = min(others, key=lambda x: abs(x.amplitude_at(curve, at) - a_from)) if others else None
                out.append(Transition(direction, "jump", at, o.number, None if target is None else target.number,
                                      a_from, None if target is None else target.amplitude_at(curve, at),
                                      tuple(x.number for x in others if x is not target)))
            else:
                out.append(Transition(direction, {"PD": "flip", "TR": "torus"}.get(end.kind, "leaves"), at, o.number,
                                      None, a_from, None, tuple(x.number for x in others)))
    return sorted(out, key=lambda t: (t.V, t.direction))


def _off(orbits, lo: float, hi: float, up: bool, tol: float) -> list:
    """Steps off the period-1 orbits from lo to hi (in the sweep's order), split where the
    stable orbits there change."""
    cuts = sorted({lo, hi, *[o.V_low for o in orbits if lo < o.V_low < hi],
                   *[o.V_high for o in orbits if lo < o.V_high < hi]})
    steps = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b - a <= tol:
            continue
        mid = 0.5 * (a + b)
        steps.append(Step(a, b, None, tuple(o.number for o in orbits if o.V_low <= mid <= o.V_high)))
    return steps if up else steps[::-1]


def _sweep(orbits, ends, direction: str, start, V_range, tol: float):
    """(transitions met while determined, steps) of the sweep in `direction` from orbit
    `start` (None: off the period-1 orbits from the start)."""
    up = direction == "up"
    mine = {(t.from_orbit, t.direction): t for t in ends}
    V = V_range[0] if up else V_range[1]
    current, transitions, steps = start, [], []
    while current is not None:
        at = current.V_high if up else current.V_low
        steps.append(Step(V, at, current.number) if up else Step(at, V, current.number))
        t = mine.get((current.number, direction))
        if t is None:                   # the orbit reaches the computed range
            return tuple(transitions), tuple(steps)
        transitions.append(t)
        V, current = at, (orbits[t.to_orbit - 1] if t.kind == "jump" and t.to_orbit is not None else None)
    steps += _off(orbits, V, V_range[1], True, tol) if up else _off(orbits, V_range[0], V, False, tol)
    return tuple(transitions), tuple(steps)


def _loops(ends) -> list:
    """The hysteresis loops: a jump up from a to b at V_up and one down from b to a at
    V_down < V_up."""
    loops = []
    for u in ends:
        if u.direction != "up" or u.kind != "jump" or u.to_orbit is None:
            continue
        for d in ends:
            if (d.direction == "down" and d.kind == "jump" and d.from_orbit == u.to_orbit
                    and d.to_orbit == u.from_orbit and d.V < u.V):
                loops.append(Span(d.V, u.V, (u.from_orbit, u.to_orbit)))
    return sorted(loops, key=lambda s: s.V_low)


def safe_speeds(curve: ResonanceCurve, tolerances: Tolerances = Tolerances()) -> SafeSpeeds:
    """The safe speeds of a settled curve (the module's rules)."""
    if len(curve.V) == 0:
        raise ValueError("safe_speeds takes a curve with points; this one has none")
    V_range = (float(np.min(curve.V)), float(np.max(curve.V)))
    tol = tolerances.same_speed * max(V_range[1] - V_range[0], 1e-300)
    orbits = stable_orbits(curve, tolerances)
    safe = [Span(a, b, tuple(o.number for o in orbits if o.V_low <= b + tol and o.V_high >= a - tol))
            for a, b in _union(orbits, tol)]
    unsafe, V = [], V_range[0]
    for s in safe:
        if s.V_low > V + tol:
            unsafe.append((V, s.V_low))
        V = max(V, s.V_high)
    if V < V_range[1] - tol:
        unsafe.append((V, V_range[1]))
    ends = _ends(curve, orbits, tol)
    at_min = [o for o in orbits if o.covers(V_range[0], tol)]
    start = min(at_min, key=lambda o: o.amplitude_at(curve, V_range[0])) if at_min else None
    up, up_steps = _sweep(orbits, ends, "up", start, V_range, tol)
    # down from where the sweep up ends (off the period-1 orbits when it ends so)
    top = up_steps[-1].orbit if up_steps and up_steps[-1].V_high >= V_range[1] - tol else None
    down, down_steps = _sweep(orbits, ends, "down", None if top is None else orbits[top - 1], V_range, tol)
    unsettled = tuple(f"a {u.kind} between V = {u.V[0]:.6g} and {u.V[1]:.6g} ({u.reason})" for u in curve.unresolved)
    return SafeSpeeds(curve.model, dict(curve.parameters), V_range, orbits, tuple(safe), tuple(unsafe), tuple(ends),
                      tuple(_loops(ends)), up, down, {"up": up_steps, "down": down_steps}, unsettled, tolerances)
