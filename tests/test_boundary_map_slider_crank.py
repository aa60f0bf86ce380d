"""The slider-crank boundary map from four seed curves (paper Fig. 5, M = 2, mu1 = 0.085,
R1 = 0.01-0.25, V = 0.2-1.4), checked against the way it was made before: a curve every
0.01 in R1 (25 curves) and a locus from every event no earlier locus explains.

* The loci agree: every point of either set within LOCI_TOL = 5e-4 (the README's "its
  loci lie within 5e-4 of those of the former 25-curve sweep") of a locus of the same
  type of the other, distances in the (R1, V) plane (both non-dimensional), over
  the inner crank lengths (each set stops at the range's ends to AUTO's tolerance).
* The zones agree: at each crank length of the sweep, the V-intervals where the sweep's
  own curve is unstable (`unstable_zones`) and the bands that the seed map follows along
  its loci cover the same speeds to ZONE_TOL = 5e-3 in V (the measure of their symmetric
  difference).  Zones with an end that no locus bounds (the curve's piece ends at the
  amplitude stop) are left out on both sides: the map draws them as strips.
"""
import numpy as np
import pytest

from flexmech_auto.analysis.boundaries import unstable_zones
from flexmech_auto.analysis.zones import _edge, follow_zones
from flexmech_auto.maps.boundaries import compute_boundaries, seed_values

pytestmark = [pytest.mark.auto, pytest.mark.slow]

VALUES = {"M": 2.0, "mu1": 0.085, "F": 0.0}
R1_RANGE = (0.01, 0.25)
V_RANGE = (0.2, 1.4)
GRID = [round(0.01 * k, 10) for k in range(1, 26)]
# README.md ("Speed"): "its loci lie within 5e-4 of those of the former 25-curve sweep"
# (tests/test_docs_claims.py checks that it quotes this number).  Measured 2026-12-21:
# the sweep's loci within 2.25e-4 of the seed map's, the seed map's within 4.57e-4 of
# the sweep's.
LOCI_TOL = 5e-4
ZONE_TOL = 5e-3


@pytest.fixture(scope="module")
def maps(auto_install, tmp_path_factory):
    sweep = compute_boundaries("slider_crank", VALUES, GRID, *V_RANGE, tmp_path_factory.mktemp("sweep"), workers=2,
                               install=auto_install, progress=None, fill=False)
    seeds = compute_boundaries("slider_crank", VALUES, seed_values(*R1_RANGE), *V_RANGE,
                               tmp_path_factory.mktemp("seeds"), workers=2, install=auto_install, progress=None,
                               span=R1_RANGE)
    return sweep, seeds


def _distances(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    t = np.clip(((points[:, None, :] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0, 1)
    return np.linalg.norm(a + t[..., None] * ab - points[:, None, :], axis=-1).min(axis=1)


def _worst(loci, others) -> float:
    worst = 0.0
    for locus in loci:
        pts = np.column_stack([locus.p, locus.V])
        pts = pts[(pts[:, 0] > R1_RANGE[0] + 1e-3) & (pts[:, 0] < R1_RANGE[1] - 1e-3)]
        same = [np.column_stack([o.p, o.V]) for o in others if o.type == locus.type and len(o.p) > 1]
        assert same, f"no {locus.type} locus in the other map"
        worst = max(worst, float(np.max(np.min([_distances(pts, q) for q in same], axis=0))))
    return worst


def test_slider_crank_seed_map_is_four_curves_and_what_its_loci_ask_for(maps):
    _, seeds = maps
    assert seeds.seeds == (0.04, 0.1, 0.16, 0.22)
    assert len(seeds.curves) == len(seeds.seeds) + len(seeds.fills) < 12
    assert all(c.status != "failed" for c in seeds.cases)


def test_slider_crank_loci_from_four_seed_curves_match_the_loci_of_the_full_sweep(maps):
    sweep, seeds = maps
    assert sorted(l.type for l in seeds.loci).count("LP") >= 3 and any(l.type == "PD" for l in seeds.loci)
    worst = _worst(sweep.loci, seeds.loci), _worst(seeds.loci, sweep.loci)
    assert max(worst) <= LOCI_TOL, f"sweep -> seeds {worst[0]:.3g}, seeds -> sweep {worst[1]:.3g}"


def _covers(V: np.ndarray, intervals) -> np.ndarray:
    inside = np.zeros(len(V), bool)
    for a, b in intervals:
        inside |= (V >= a) & (V <= b)
    return inside


def test_slider_crank_zones_followed_along_the_loci_match_every_sweep_curve(maps):
    sweep, seeds = maps
    zones = [z for c in seeds.curves for z in unstable_zones(c, "R1")]
    bands = [b for b in follow_zones(zones, seeds.loci, R1_RANGE, V_RANGE) if b.bounds != (None, None)]
    V = np.linspace(*V_RANGE, 120001)
    dV = V[1] - V[0]
    checked = 0
    for curve in sweep.curves:
        r = float(curve.parameters["R1"])
        if not R1_RANGE[0] < r < R1_RANGE[1]:
            continue
        own = unstable_zones(curve, "R1")
        truth = _covers(V, [[z.V_low, z.V_high] for z in own])
        # the speeds of a zone with an end no locus bounds are not compared
        strips = _covers(V, [[z.V_low, z.V_high] for z in own
                             if _edge(z.low, z.V_low, sweep.loci, V_RANGE) is None
                             or _edge(z.high, z.V_high, sweep.loci, V_RANGE) is None])
        got = _covers(V, [[float(np.interp(r, b.p, b.V_low)), float(np.interp(r, b.p, b.V_high))]
                          for b in bands if b.p[0] <= r <= b.p[-1]])
        difference = np.sum((truth != got) & ~strips) * dV
        assert difference < ZONE_TOL, (f"R1 = {r:g}: {difference:.4f} of V differs; sweep curve's zones "
                                       f"{[(z.V_low, z.V_high) for z in own]}")
        checked += 1
    assert checked == len(GRID) - 2
