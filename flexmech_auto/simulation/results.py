"""The results of a simulation, plain data: `Sweep` (one direction of a speed sweep),
`AutoOrbit` (a labelled AUTO orbit's own Poincare points) and `Simulation` (a sweep up
and/or down with the AUTO orbits and events it is drawn over).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis import stability

@dataclass(frozen=True)
class Sweep:
    """One direction of a simulated speed sweep.

    Attributes
    ----------
    direction : str
        ``up`` or ``down``.
    V : ndarray, shape (S,)
        The speeds, in the order swept.
    points : ndarray, shape (S, R, n)
        The recorded Poincare points (state at u = 0 mod 2 pi after each of the last R =
        turns - transient turns); NaN where the integration failed.
    lyapunov : ndarray, shape (S,)
        Largest Lyapunov exponent per crank turn over the recorded turns (NaN on failure).
    period : ndarray of int, shape (S,)
        Period of the recorded points in turns (`period_of`), 0 when none up to MAX_PERIOD
        (chaotic, quasi-periodic, or not settled).
    status : ndarray of int, shape (S,)
        fm_integrate.c's status (0: ok; `STATUS_NAMES`).  After a failure the next speed
        starts from rest (up) or from the run-up's state there (down; `sweep.run_up`).
    """

    direction: str
    V: np.ndarray
    points: np.ndarray = field(repr=False)
    lyapunov: np.ndarray
    period: np.ndarray
    status: np.ndarray

    @property
    def last(self) -> np.ndarray:
        """The last recorded point at each speed, shape (S, n)."""
        return self.points[:, -1, :]

    def attractor(self, k: int) -> np.ndarray:
        """The distinct points of the attractor at speed index k: the last `period` points
        (all recorded points when no period was found)."""
        p = int(self.period[k])
        return self.points[k, -p:, :] if p > 0 else self.points[k]


@dataclass(frozen=True)
class AutoOrbit:
    """A labelled AUTO orbit's own Poincare points.

    V: crank speed; turns: its period in crank turns (PAR(11) / 2 pi); points: shape
    (turns, n), the state at crank angle 0 mod 2 pi in order along the orbit; stable: no
    non-trivial multiplier outside the unit circle (None without multipliers);
    multipliers: from the d-file; phase: the crank angle at AUTO's t = 0 (first mesh
    point), in (-pi, pi]; source: the s-file; label: its LAB."""

    V: float
    turns: int
    points: np.ndarray = field(repr=False)
    stable: bool | None
    multipliers: np.ndarray = field(repr=False)
    phase: float
    source: str
    label: int

    @property
    def max_multiplier(self) -> float | None:
        """The largest modulus of a non-trivial multiplier (None without multipliers)."""
        m = stability.nontrivial(self.multipliers)
        return float(np.max(np.abs(m))) if m.size else None


@dataclass(frozen=True)
class Simulation:
    """A simulated speed sweep with the AUTO orbits it is drawn over.

    `state` names the n components of every point (``layout.state`` without the
    oscillator); `lyapunov` values are per crank turn.  `events` are the AUTO events
    (LP, PD, ...) of the curves given for the overlay; `starts` says where each direction
    started."""

    model: str
    parameters: dict
    state: tuple[str, ...]
    turns: int
    transient: int
    rtol: float
    atol: float
    sweeps: dict
    auto: list = field(default_factory=list, repr=False)
    events: list = field(default_factory=list)
    seconds: float = 0.0
    stats: dict = field(default_factory=dict)
    starts: dict = field(default_factory=dict)     # direction -> where it started, in words

    def sweep(self, direction: str) -> Sweep:
        return self.sweeps[direction]
