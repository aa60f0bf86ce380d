"""Analysis of the recorded Poincare points: `period_of` (the period of a sweep's points
at one speed), `set_distance` (an attractor against an AUTO orbit) and `jumps` (the
changes of branch along a sweep).
"""

from __future__ import annotations

import numpy as np

from .results import Sweep

# Period detection on the recorded points: the smallest p <= MAX_PERIOD with
# |P[k + p] - P[k]| <= PERIOD_TOL (max norm) over the last PERIOD_WINDOW points.
MAX_PERIOD = 16
PERIOD_TOL = 1e-7
PERIOD_WINDOW = 32


def period_of(points: np.ndarray, tol: float = PERIOD_TOL, max_period: int = MAX_PERIOD,
              window: int = PERIOD_WINDOW) -> int:
    """The smallest p <= max_period with ``max |P[k + p] - P[k]| <= tol`` over the last
    `window` points (0 when there is none, or when the points are not finite)."""
    pts = np.asarray(points, float)
    if not np.all(np.isfinite(pts)):
        return 0
    for p in range(1, max_period + 1):
        w = min(window, len(pts) - p)
        if w < 1:
            break
        if np.max(np.abs(pts[-w:] - pts[-w - p:-p])) <= tol:
            return p
    return 0


def set_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance (max norm) between two point sets, shapes (k, n) and (l, n):
    how far the simulated attractor lies from an AUTO orbit's Poincare points."""
    d = np.max(np.abs(np.asarray(a)[:, None, :] - np.asarray(b)[None, :, :]), axis=2)
    return float(max(np.min(d, axis=1).max(), np.min(d, axis=0).max()))


def jumps(sweep: Sweep, factor: float = 5.0, floor: float = 0.05) -> list[tuple[float, float]]:
    """The jumps of a sweep: consecutive speeds (V_k, V_k+1) whose attractors' centroids
    (the mean of `Sweep.attractor`) lie farther apart (max norm) than `factor` times the
    median such step and than `floor` times the largest ``|point|`` of the sweep, and than
    the steps either side: a change of branch, not the drift along one.  A flip moves the centroid continuously (the two
    points of the new orbit split either side of the old one), so it is no jump.  In
    sweep order."""
    S = len(sweep.V)
    if S < 2:
        return []
    c = np.array([np.mean(sweep.attractor(k), axis=0) for k in range(S)])
    d = np.max(np.abs(np.diff(c, axis=0)), axis=1)
    finite = np.isfinite(d)
    if not finite.any():
        return []
    scale = float(np.nanmax(np.abs(sweep.points)))
    limit = max(factor * float(np.median(d[finite])), floor * scale)
    # the largest of its neighbours: the approach to a fold steepens (a square root),
    # so the step before the jump may pass the limit too
    dd = np.where(finite, d, -np.inf)
    peak = (dd >= np.r_[-np.inf, dd[:-1]]) & (dd >= np.r_[dd[1:], -np.inf])
    return [(float(sweep.V[k]), float(sweep.V[k + 1])) for k in np.flatnonzero(finite & (d > limit) & peak)]
