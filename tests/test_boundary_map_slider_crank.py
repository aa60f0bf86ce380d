"""Stability boundaries of the slider-crank in the R1-V plane (paper Fig. 5, M = 2,
mu1 = 0.085, R1 = 0.01-0.25, V = 0.2-1.4): the way the map was made before (a curve every
0.01 in R1, 25 curves, and a locus from every event no earlier locus explains) and the
map from four seed curves, each checked against the other; and on the 25-curve sweep:
its events and AUTO's loci agree, the loci pass through the paper's numbers, its tables,
and sweeps resume, survive a failed case and run on a dask cluster.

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
import time

import numpy as np
import pytest

from flexmech_auto.analysis.boundaries import BoundaryPoint, distance_to_locus, unstable_zones
from flexmech_auto.analysis.zones import _edge, follow_zones
from flexmech_auto.maps import sweep as sweeps
from flexmech_auto.maps.boundaries import compute_boundaries, seed_values
from flexmech_auto.maps.sweep import run_sweep
from flexmech_auto.reference import SLIDER_CRANK_M2
from flexmech_auto.runner import AutoRunError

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
def boundaries(auto_install, tmp_path_factory):
    """The 25-curve sweep and its loci: (its directory, its Boundaries)."""
    out = tmp_path_factory.mktemp("sweep")
    return out, compute_boundaries("slider_crank", VALUES, GRID, *V_RANGE, out, workers=2, install=auto_install,
                                   progress=None, fill=False)


@pytest.fixture(scope="module")
def maps(boundaries, auto_install, tmp_path_factory):
    _, sweep = boundaries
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


# -- the 25-curve sweep on its own --------------------------------------------------

def test_slider_crank_every_sweep_event_lies_on_an_auto_locus(boundaries):
    # The two ways agree: each LP/PD of every one of the 25 sweep curves lies within
    # LOCI_TOL of a locus of its type, distances in the (R1, V) plane as above (measured
    # 2026-12-21: 141 events, the farthest 2.4e-4 -- the PD at R1 = 0.09, V = 0.6215, where
    # the narrow flip zone's locus turns back in R1 and its polyline cuts the corner; the
    # next 3.3e-5).  Loci are seeded only by events no earlier locus explains, so most
    # events are checked against loci continued from other crank lengths.
    _, result = boundaries
    assert len(result.points) >= 100
    for p in result.points:
        same = [np.column_stack([l.p, l.V]) for l in result.loci if l.type == p.type and len(l.p) > 1]
        d = min(_distances(np.array([[p.p, p.V]]), q)[0] for q in same)
        assert d <= LOCI_TOL, f"{p.type} at R1 = {p.p:g}, V = {p.V:.6f}: nearest locus of its type {d:.2e} away"
    seeds = {id(locus.seed) for locus in result.loci}
    assert len(result.loci) <= len(result.points) // 3, "loci should each explain several sweep events"
    assert len(seeds) == len(result.loci)


@pytest.mark.parametrize("paper", SLIDER_CRANK_M2, ids=lambda p: f"R1={p.R1:g}-{p.type}-{p.V}")
def test_slider_crank_loci_pass_through_the_papers_events(boundaries, paper):
    # Paper section 4.1.1 numbers (source in flexmech_auto.reference), as points of the
    # R1-V plane: a locus of the same type passes within 1e-3 relative.
    _, result = boundaries
    point = BoundaryPoint(paper.R1, paper.V, paper.type, "paper", float("nan"))
    best = min(distance_to_locus(point, l) for l in result.loci if l.type == paper.type)
    assert best < 1e-3, f"{paper.source}: nearest {paper.type} locus at relative distance {best:.2e}"


def test_slider_crank_boundaries_write_loci_and_sweep_tables(boundaries):
    out, result = boundaries
    loci = (out / "loci.csv").read_text().splitlines()
    assert loci[0] == "locus,type,R1,V,amplitude"
    assert len(loci) - 1 == sum(len(l.p) for l in result.loci)
    events = (out / "sweep_events.csv").read_text().splitlines()
    assert events[0] == "R1,label,type,V,amplitude" and len(events) - 1 == len(result.points)
    # the R1 = 0.04 curve labels its events as the paper does: J1 (jump 0.8034), then P3
    labels = [line.split(",")[1] for line in events[1:] if line.startswith("0.04,")]
    assert labels[0] == "J1" and "P3" in labels


def test_slider_crank_sweep_resumes_finished_cases(boundaries, auto_install):
    out, _ = boundaries
    start = time.perf_counter()
    curves, cases = run_sweep("slider_crank", VALUES, GRID, *V_RANGE, out, workers=2, install=auto_install, progress=None)
    assert [c.status for c in cases] == ["resumed"] * len(GRID)
    assert len(curves) == len(GRID)
    assert time.perf_counter() - start < 20   # loads files, runs no AUTO (a budget, not a benchmark)


def test_slider_crank_sweep_reports_a_failed_case_and_keeps_the_others(auto_install, tmp_path, monkeypatch):
    # One case fails inside AUTO (simulated in the sequential path, which runs the same
    # worker code in this process): it is reported with its parameters and message,
    # the others finish, and a rerun retries only the failed one.
    real = sweeps.compute_curve

    def flaky(name, values, *args, **kwargs):
        if values["R1"] == 0.08:
            raise AutoRunError("AUTO run 'sweep' failed with exit code -6 (killed by SIGABRT)")
        return real(name, values, *args, **kwargs)

    monkeypatch.setattr(sweeps, "compute_curve", flaky)
    messages = []
    curves, cases = run_sweep("slider_crank", VALUES, (0.04, 0.08), 0.2, 1.4, tmp_path, workers=1,
                              install=auto_install, progress=messages.append)
    assert [c.status for c in cases] == ["computed", "failed"]
    assert "SIGABRT" in cases[1].message and len(curves) == 1
    assert any("FAILED R1 = 0.08" in m for m in messages)
    assert (tmp_path / "R1_0.08" / "failed.txt").is_file()
    monkeypatch.setattr(sweeps, "compute_curve", real)
    curves, cases = run_sweep("slider_crank", VALUES, (0.04, 0.08), 0.2, 1.4, tmp_path, workers=1,
                              install=auto_install, progress=None)
    assert [c.status for c in cases] == ["resumed", "computed"]


def test_slider_crank_sweep_on_a_dask_local_cluster_equals_the_local_pool(boundaries, auto_install, tmp_path):
    # --scheduler: the same two cases on a dask.distributed LocalCluster (2 worker
    # processes) give the very same events as the local process pool did.
    distributed = pytest.importorskip("distributed", reason="dask is the optional extra 'dask'")
    out, result = boundaries
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        curves, cases = run_sweep("slider_crank", VALUES, (0.04, 0.12), 0.2, 1.4, tmp_path, install=auto_install,
                                  progress=None, scheduler=cluster.scheduler_address)
    assert [c.status for c in cases] == ["computed", "computed"]
    local = {c.parameters["R1"]: c for c in result.curves}
    for curve in curves:
        expected = local[curve.parameters["R1"]]
        assert [(e.type, e.V) for e in curve.events] == [(e.type, e.V) for e in expected.events]
