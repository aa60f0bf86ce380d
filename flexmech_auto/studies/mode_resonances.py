"""The linear resonances of the slider-crank rod's bending modes, and the one nearest a
speed: the labels the modes study (`studies.modes`) gives an event that appears only
with more modes.

Mode k's scaled natural frequency is k**2 / V per crank radian
(`flexmech_auto.mechanisms.slider_crank`), so at crank harmonic n it resonates near

* V = k**2 / n (primary, n = 1, and superharmonic resonances),
* V = 2 k**2 / n (parametric resonances),
* V = (j**2 + k**2) / n (combination resonances of modes j < k).

These resonance speeds are linear, zero-amplitude ones: the orbits at the events are
large and their frequencies shifted, so a label says which resonance is nearest and how
far it is (with the gap between its neighbours), not that it is the cause.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Crank harmonics n of the resonances an event is labelled with.
MAX_ORDER = 12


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
