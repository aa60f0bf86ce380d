"""Stability boundaries of the slider-crank in the R1-V plane (paper Fig. 5, M = 2,
mu1 = 0.085): sweep events and AUTO loci agree, the loci pass through the paper's
numbers, and sweeps resume and survive a failed case."""
import time

import pytest

from flexmech_auto.maps import sweep
from flexmech_auto.analysis.boundaries import BoundaryPoint, distance_to_locus, locus_of
from flexmech_auto.maps.boundaries import compute_boundaries
from flexmech_auto.maps.sweep import run_sweep
from flexmech_auto.reference import SLIDER_CRANK_M2
from flexmech_auto.runner import AutoRunError

pytestmark = [pytest.mark.auto, pytest.mark.slow]

GRID = (0.04, 0.08, 0.12, 0.16, 0.2)
VALUES = {"M": 2.0, "mu1": 0.085, "F": 0.0}


@pytest.fixture(scope="module")
def boundaries(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("boundaries")
    result = compute_boundaries("slider_crank", VALUES, GRID, 0.2, 1.4, out, workers=2, install=auto_install,
                                progress=None)
    return out, result


def test_slider_crank_every_sweep_event_lies_on_an_auto_locus(boundaries):
    # The two ways agree (1e-3 relative in R1 and V): each LP/PD of every sweep curve is
    # on a locus of its type.  Loci are seeded only by events no earlier locus explains,
    # so most events are checked against loci continued from other crank lengths.
    _, result = boundaries
    assert len(result.points) >= 20
    assert all(locus_of(p, result.loci, 1e-3) is not None for p in result.points)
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
    curves, cases = run_sweep("slider_crank", VALUES, GRID, 0.2, 1.4, out, workers=2, install=auto_install, progress=None)
    assert [c.status for c in cases] == ["resumed"] * len(GRID)
    assert len(curves) == len(GRID)
    assert time.perf_counter() - start < 20   # loads files, runs no AUTO (a budget, not a benchmark)


def test_slider_crank_sweep_reports_a_failed_case_and_keeps_the_others(auto_install, tmp_path, monkeypatch):
    # One case fails inside AUTO (simulated in the sequential path, which runs the same
    # worker code in this process): it is reported with its parameters and message,
    # the others finish, and a rerun retries only the failed one.
    real = sweep.compute_curve

    def flaky(name, values, *args, **kwargs):
        if values["R1"] == 0.08:
            raise AutoRunError("AUTO run 'sweep' failed with exit code -6 (killed by SIGABRT)")
        return real(name, values, *args, **kwargs)

    monkeypatch.setattr(sweep, "compute_curve", flaky)
    messages = []
    curves, cases = run_sweep("slider_crank", VALUES, (0.04, 0.08), 0.2, 1.4, tmp_path, workers=1,
                              install=auto_install, progress=messages.append)
    assert [c.status for c in cases] == ["computed", "failed"]
    assert "SIGABRT" in cases[1].message and len(curves) == 1
    assert any("FAILED R1 = 0.08" in m for m in messages)
    assert (tmp_path / "R1_0.08" / "failed.txt").is_file()
    monkeypatch.setattr(sweep, "compute_curve", real)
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
