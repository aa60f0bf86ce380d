"""Distances from a point to a polyline: the one implementation every test of "does this
curve (locus, branch, re-run) pass there" uses.  Pure numpy.

Callers scale their coordinates first (V by its range, amplitude by amp_max, R1 and V
relative to a point's own values): the distance is Euclidean in whatever units they pass.
"""

from __future__ import annotations

import numpy as np


def segment_distances(x, y, p) -> np.ndarray:
    """Distance from point `p` = (px, py) to each segment of the polyline through (x, y):
    an array of len(x) - 1 (empty for fewer than two vertices)."""
    xy = np.column_stack([np.asarray(x, float), np.asarray(y, float)])
    p = np.asarray(p, float)
    if len(xy) < 2:
        return np.empty(0)
    a, ab = xy[:-1], xy[1:] - xy[:-1]
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


def polyline_distance(x, y, p) -> float:
    """Smallest distance from point `p` to the polyline through (x, y): to the one vertex
    when there is one, inf when there is none."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) == 0:
        return float("inf")
    if len(x) == 1:
        return float(np.hypot(x[0] - p[0], y[0] - p[1]))
    return float(np.min(segment_distances(x, y, p)))


def nearest_segment(x, y, p) -> int:
    """Index of the segment of the polyline through (x, y) nearest to `p` (the first of
    equals); the polyline needs two vertices or more."""
    return int(np.argmin(segment_distances(x, y, p)))
