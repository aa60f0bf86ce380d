"""A doubled branch that retraces: its orbits of 2p crank turns are really orbits of p
turns (or fewer) traversed twice.

At a flip of a branch of period p, AUTO switches to the branch of period 2p.  Where the
switch does not take, or where the new branch runs back into a branch of lower period (at
one of that branch's flips, located or not), AUTO goes on along the lower-period orbits,
each traversed twice.  Such an orbit repeats after half its period: in AUTO's scaled
time t in [0, 1), u(t + 1/2) = u(t).  A genuine orbit of period 2p does not: at its birth
from the flip it moves away from the doubled orbit like the square root of the distance
in V, so a few steps from the flip its two halves differ by a few percent of the orbit.
On a retraced stretch AUTO's multipliers are the lower-period orbit's squared, so every
flip of that orbit shows there as a +1 crossing (AUTO's BP or LP labels): not events of
the branch.

`half_period_gap` measures it on one orbit of fort.8, exactly as AUTO holds it: the
collocation polynomial of degree NCOL on each mesh interval (the NCOL + 1 values fort.8
writes there), evaluated half a period on from every mesh point.  Pure numpy: no AUTO
runs, no files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import stability
from .resonance import ResonanceCurve

# An orbit retraces when its two halves differ by at most this, relative to each state
# component's range over the orbit (the largest over the components).  A retraced orbit
# differs from itself shifted by half its period only by the collocation error, the two
# halves lying on different mesh intervals: 2.4e-6 to 2.2e-5 on the retraced period-4
# orbits of the M = 9.2 rig's period-8 run (R1 = 1 / 11.5, NTST 320); the genuine
# period-8 orbits there differ by 1.8e-2 one step (1.75e-3 in V) from their flip and by
# 0.05 to 0.14 elsewhere.  Only an orbit at a branch point, where a genuine branch meets
# the retraced one, lies in between.
RETRACE_TOL = 1e-3


def collocation_values(t: np.ndarray, u: np.ndarray, ncol: int, s: np.ndarray) -> np.ndarray:
    """The orbit of fort.8 (mesh `t`, shape (NTST * NCOL + 1,), states `u`, one row a mesh
    point) at the scaled times `s` in [0, 1]: on each of its NTST intervals the
    polynomial of degree `ncol` through the NCOL + 1 values written there (AUTO's own
    representation of the collocation solution).  Shape (len(s), NDIM)."""
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    s = np.atleast_1d(np.asarray(s, float))
    if ncol < 1 or (len(t) - 1) % ncol or len(t) != len(u):
        raise ValueError(f"a fort.8 orbit has NTST * NCOL + 1 mesh points; got {len(t)} with NCOL = {ncol}")
    ends = t[::ncol]                                        # the NTST + 1 interval ends
    k = np.clip(np.searchsorted(ends, s, side="right") - 1, 0, len(ends) - 2)
    nodes = k[:, None] * ncol + np.arange(ncol + 1)         # (len(s), NCOL + 1) mesh indices
    x = t[nodes]
    # Lagrange weights of each node at s
    w = np.ones_like(x)
    for j in range(ncol + 1):
        for m in range(ncol + 1):
            if m != j:
                w[:, j] *= (s - x[:, m]) / (x[:, j] - x[:, m])
    return np.sum(w[:, :, None] * u[nodes], axis=1)


def half_period_gap(t: np.ndarray, u: np.ndarray, ncol: int) -> float:
    """How far an orbit is from repeating after half its period: the largest difference
    |u(t + 1/2) - u(t)| over the mesh points t, each component over its own range over
    the orbit (components that do not vary are left out).  0 for an orbit of half the
    period traversed twice (to the collocation error); see RETRACE_TOL."""
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    shifted = collocation_values(t, u, ncol, np.mod(t[:-1] + 0.5, 1.0))
    scale = np.ptp(u, axis=0)
    varies = scale > 1e-12 * max(1.0, float(np.max(np.abs(u))))
    if not np.any(varies):
        return 0.0
    diff = np.abs(shifted - u[:-1])[:, varies] / scale[varies]
    return float(np.max(diff))


def retraces(t: np.ndarray, u: np.ndarray, ncol: int, tol: float = RETRACE_TOL) -> bool:
    """Whether the orbit repeats after half its period (`half_period_gap` <= `tol`)."""
    return half_period_gap(t, u, ncol) <= tol


@dataclass(frozen=True)
class Retrace:
    """Where a run of a doubled branch meets, or starts to retrace, a lower-period orbit:
    its points ``[0, keep)`` are the branch (``keep == 0``: none of it is); `at` (the
    index in the run), `V` and `gap` are those of its first saved orbit that repeats
    after half its period, `genuine_gap`
    that of the last saved orbit before it (None: there is none).  `stretch`: the next
    saved orbit repeats too (the run goes on along the lower-period orbit traversed twice)
    or there is none; else the run only met it there, at one of that orbit's flips, and
    went on along its own orbits shifted by half their period (a bubble's far end).
    `reason` is the sentence for the record."""

    keep: int
    at: int
    V: float
    gap: float
    genuine_gap: float | None
    stretch: bool
    reason: str


def retrace_cut(run: ResonanceCurve, gaps: list[tuple[int, float]], tol: float = RETRACE_TOL) -> Retrace | None:
    """Where `run` starts to retrace, from the `half_period_gap` of its saved orbits
    (`gaps`: (index in the run, gap), in run order); None where no saved orbit retraces.

    The run is the branch up to its last saved orbit that does not retrace, and on from
    it up to the first +1 crossing before the first one that does: there the branch meets
    the orbit of lower period traversed twice (its multiplier +1: AUTO's BP or LP label,
    or a change of the counts), and the points from that one on are dropped.  With
    neither in between, the run is kept up to its last genuine saved orbit."""
    gaps = sorted(gaps)
    first = next((k for k, (_, g) in enumerate(gaps) if g <= tol), None)
    if first is None:
        return None
    k_bad, gap = gaps[first]
    j, genuine = (gaps[first - 1] if first else (-1, None))
    stretch = first + 1 >= len(gaps) or gaps[first + 1][1] <= tol
    keep = j + 1
    labels = [e.index for e in run.events if e.type in ("LP", "BP") and j < e.index <= k_bad]
    counts = run.counts
    crossing = [i + 1 for i in range(max(j, 0), k_bad) if counts[i] is not None and counts[i + 1] is not None
                and any(kind == "LP" for kind, _ in stability.crossings(counts[i], counts[i + 1]))]
    if labels:
        keep = max(keep, min(labels))
    elif crossing:
        keep = max(keep, min(crossing))
    where = f"from V = {run.V[keep]:.6g} on" if keep < len(run.V) else "at its end"
    halves = (f"(at V = {run.V[k_bad]:.6g} the two halves differ by {gap:.1e} of the orbit, tolerance {tol:g}"
              + ("" if genuine is None else f"; {genuine:.1e} at V = {run.V[j]:.6g}, the last saved orbit before")
              + ")")
    reason = (f"its orbits {where} repeat after half their period {halves}: an orbit of half the period "
              f"traversed twice" if stretch else
              f"it meets an orbit of half the period at V = {run.V[k_bad]:.6g} {halves}, at a flip of that orbit")
    return Retrace(keep, k_bad, float(run.V[k_bad]), float(gap), genuine, stretch, reason)
