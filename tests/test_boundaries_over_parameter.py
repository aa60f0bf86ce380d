"""Boundary maps over a parameter other than the crank length (issue 21, items 1-2).

The slider-crank's M-V map at R1 = 0.04, mu1 = 0.085 (M from 1 to 10, V 0.6-1.2) is the
run of examples/slider_crank_M_map.py (made once per test run, `example_output`; the
docs show it): seed curves at M = 2.125, 4.375, 6.625, 8.875, none at M = 2.  Against it,
the M = 2 curve computed here on its own (paper section 4.1.1: the jump at V = 0.8034,
the flip at 1.0714):

* the loci pass through the M = 2 curve's events to the curve's own accuracy.  The curve
  is run three ways: over the map's V 0.6-1.2, the same finer (NTST 80, DSMAX / 4), and
  over the paper's Fig. 4 range V 0.1-1.35; its own accuracy for an event is the spread
  of the event over the three runs (at least AUTO's convergence tolerance EPSL = 1e-8).
  The locus of the event's type, read at M = 2 (a cubic through its four points around
  M = 2), lies within that of one of the runs' events.  Measured 2026-12-21: the jump's
  runs spread 5.3e-8 (0.80340500 from V 0.6, the same finer, 0.80340504 from V 0.1-0.2),
  the locus 1.2e-8 from the first; the flip's runs spread 9.5e-6 (1.0714011 from V 0.6,
  1.0714008 finer, 1.0713910 from V 0.2), the locus 9e-8 from the last (a flip is
  located to AUTO's EPSS, 1e-6 of the arclength, and how a run brackets it differs);
* its files, directories and figure name M; a cross-check sweep's events lie on a seed's
  loci (a small map, M 1.5-2.5); its curves run on a dask cluster as on the local pool.

Torus loci: the four-bar with a flexible follower (R1 = 0.04, R3 = 0.7, R4 = 0.9, M = 2,
mu1 = 0.01, V 0.80-0.86) has a torus bifurcation at V = 0.8292 on its S3 = 2.125 curve;
its locus, continued in (V, S3) with AUTO's torus angle free, passes through the torus
bifurcation of the S3 = 2.25 curve computed on its own (V = 0.85158: 3.6e-7 away,
relative, measured 2026-12-21), and the zone beyond it is shaded as a torus zone.

Bad ranges are refused in one line naming the parameter and its valid range, before any
AUTO run.
"""
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import flexmech_auto as fm  # noqa: E402
from flexmech_auto.analysis.boundaries import BoundaryPoint, Locus, distance_to_locus, locus_of  # noqa: E402
from flexmech_auto.cli import main  # noqa: E402
from flexmech_auto.continuation.constants import PERIODIC_DEFAULTS  # noqa: E402
from flexmech_auto.continuation.curve import compute_curve  # noqa: E402
from flexmech_auto.continuation.store import load_curve  # noqa: E402
from flexmech_auto.maps.sweep import run_sweep  # noqa: E402

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "slider_crank_M_map.py"
FIXED = {"R1": 0.04, "mu1": 0.085}
V_RANGE = (0.6, 1.2)                 # the example's
PAPER_RANGE = (0.1, 1.35)            # paper Fig. 4
PAPER = {"LP": 0.8034, "PD": 1.0714}  # the M = 2 curve's jump and flip (paper section 4.1.1)
FINE = {"NTST": 80, "DSMAX": 0.0025}
EPSL = PERIODIC_DEFAULTS["EPSL"]
# The four-bar with a flexible follower, and its torus bifurcations.
FOLLOWER = {"R1": 0.04, "R3": 0.7, "R4": 0.9, "M": 2.0, "mu1": 0.01}
FOLLOWER_V = (0.80, 0.86)
TORUS_TOL = 1e-5


def _loci(path: Path, parameter: str) -> list[Locus]:
    rows: dict = {}
    for row in csv.DictReader(path.open()):
        rows.setdefault((int(row["locus"]), row["type"]), []).append(
            (float(row[parameter]), float(row["V"]), float(row["amplitude"])))
    return [Locus(n, t, *np.array(v).T, None) for (n, t), v in rows.items()]


@pytest.fixture(scope="module")
def m_map(auto_install, example_output, tmp_path_factory):
    run = example_output(EXAMPLE)
    assert run["returncode"] == 0, run["stdout"] + run["stderr"]
    where = Path(run["work"]) / EXAMPLE.stem / "map"
    out = tmp_path_factory.mktemp("m2")
    runs = [compute_curve("slider_crank", {**FIXED, "M": 2.0}, *V_RANGE, out / "M2", install=auto_install,
                          progress=None),
            compute_curve("slider_crank", {**FIXED, "M": 2.0}, *V_RANGE, out / "M2_fine", install=auto_install,
                          progress=None, sweep_overrides=FINE),
            compute_curve("slider_crank", {**FIXED, "M": 2.0}, *PAPER_RANGE, out / "M2_fig4", install=auto_install,
                          progress=None)]
    return where, _loci(where / "loci.csv", "M"), runs


def _read_at(locus: Locus, p: float) -> list[float]:
    """The locus's speeds at the parameter's value `p`: a cubic through its four points
    around each crossing of p (two at the ends)."""
    P, V = np.asarray(locus.p, float), np.asarray(locus.V, float)
    out = []
    for i in np.flatnonzero((np.minimum(P[:-1], P[1:]) <= p) & (p <= np.maximum(P[:-1], P[1:])) & (P[:-1] != P[1:])):
        k = np.arange(max(i - 1, 0), min(i + 3, len(P)))
        out.append(float(np.polyval(np.polyfit(P[k] - p, V[k], len(k) - 1), 0.0)))
    return out


@pytest.mark.auto
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["LP", "PD"])
def test_slider_crank_M_map_loci_pass_through_the_M2_curves_jump_and_flip_to_its_own_accuracy(m_map, kind):
    _, loci, runs = m_map
    V = []
    for run in runs:
        (event,) = [e for e in run.events if e.type == kind and V_RANGE[0] < e.V < V_RANGE[1]]
        V.append(event.V)
    assert all(abs(v - PAPER[kind]) < 5e-5 for v in V)      # the paper's printed digits
    own_accuracy = max((max(V) - min(V)) / min(V), EPSL)
    assert own_accuracy < 1e-4, f"the M = 2 curve's runs put its {kind} at {V}"
    read = [v for locus in loci if locus.type == kind for v in _read_at(locus, 2.0)]
    off = min(abs(r - v) / v for r in read for v in V)
    assert off <= own_accuracy, f"{kind} locus at M = 2 is {off:.2e} from the curve's runs {V} (own {own_accuracy:.1e})"


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_M_map_names_M_in_its_files_directories_and_figure(m_map):
    where, loci, _ = m_map
    assert (where / "loci.csv").read_text().splitlines()[0] == "locus,type,M,V,amplitude"
    events = (where / "sweep_events.csv").read_text().splitlines()
    assert events[0] == "M,label,type,V,amplitude"
    seeds = sorted(float(d.name[2:]) for d in where.glob("M_*"))
    assert {2.125, 4.375, 6.625, 8.875} <= set(seeds) and not list(where.glob("R1_*"))
    for d in where.glob("M_*"):
        c = load_curve(d)
        assert c.parameters["M"] == float(d.name[2:]) and c.parameters["R1"] == 0.04
    # every locus stays in the map's range of M, and the M = 2 line is crossed by a fold and a flip locus
    assert all(1 - 1e-6 <= l.p.min() and l.p.max() <= 10 + 1e-6 for l in loci)
    assert {"LP", "PD"} <= {l.type for l in loci if l.p.min() < 2 < l.p.max()}


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_M_map_cross_check_sweep_lies_on_the_seed_locus_and_the_figure_names_M(auto_install, tmp_path):
    # --sweep over M: one seed curve (M = 2.125) around the jump, cross-check curves every
    # 0.5 in M (1.5, 2, 2.5): their jumps lie on the seed's fold locus, none missed
    b = fm.boundaries("slider_crank", over=("M", 1.5, 2.5), seed_at=[2.125], sweep=0.5, fill=False, V_min=0.75,
                      V_max=0.85, out=tmp_path / "map", workers=2, auto_dir=auto_install.root, **FIXED)
    assert b.parameter == "M" and b.result.span == (1.5, 2.5) and b.seeds == (2.125,)
    checks = [p for p in b.points if p.p in (1.5, 2.0, 2.5)]
    assert sorted({p.p for p in checks}) == [1.5, 2.0, 2.5] and not b.missed
    assert all(locus_of(p, b.loci, 1e-3) is not None for p in checks)
    assert sorted(float(d.name[2:]) for d in (tmp_path / "map").glob("M_*")) == [1.5, 2.0, 2.125, 2.5]
    ax = b.plot(label_at=2.125)
    assert ax.get_ylabel() == "slider mass over rod mass, M = Ms / (mbar L)"


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_curves_over_M_on_a_dask_local_cluster_equal_the_local_pools(auto_install, m_map, tmp_path):
    distributed = pytest.importorskip("distributed", reason="dask is the optional extra 'dask'")
    where, _, _ = m_map
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        curves, cases = run_sweep("slider_crank", FIXED, (2.125, 4.375), *V_RANGE, tmp_path, install=auto_install,
                                  progress=None, scheduler=cluster.scheduler_address, parameter="M")
    assert [c.status for c in cases] == ["computed", "computed"] and [c.p for c in cases] == [2.125, 4.375]
    for curve in curves:
        local = load_curve(where / f"M_{curve.parameters['M']:g}")
        assert [(e.type, e.V) for e in curve.events] == [(e.type, e.V) for e in local.events]


@pytest.mark.auto
@pytest.mark.slow
def test_four_bar_2flex_torus_locus_in_S3_passes_through_another_curves_torus(auto_install, tmp_path):
    b = fm.boundaries("four_bar_2flex", over=("S3", 2.0, 2.3), seed_at=[2.125], V_min=FOLLOWER_V[0],
                      V_max=FOLLOWER_V[1], amp_max=0.3, fill=False, out=tmp_path / "map", workers=2,
                      auto_dir=auto_install.root, **FOLLOWER)
    tori = [l for l in b.loci if l.type == "TR"]
    assert len(tori) == 1 and tori[0].seed.label == "T1" and abs(tori[0].seed.V - 0.8292) < 1e-4
    assert tori[0].p.min() < 2.25 < tori[0].p.max()
    # AUTO's torus angle PAR(12) free beside the period (locus_constants(torus=True))
    n = tori[0].number
    assert "ICP = ['V', 'S3', 'PERIOD', 12, 'AMPLITUDE']" in (tmp_path / "map" / "loci" / f"c.in.locus{n}.fw").read_text()
    other = fm.curve("four_bar_2flex", S3=2.25, V_min=FOLLOWER_V[0], V_max=FOLLOWER_V[1], amp_max=0.3,
                     out=tmp_path / "S3_2.25", auto_dir=auto_install.root, **FOLLOWER)
    (torus,) = [e for e in other.events if e.type == "TR"]
    assert distance_to_locus(BoundaryPoint(2.25, torus.V, "TR", "T1", torus.amplitude), tori[0]) < TORUS_TOL
    # the zone the torus bounds is shaded as a torus zone, in green
    assert any(band.kind == "torus" for band in b.bands)
    from flexmech_auto.plotting import ZONE_COLORS
    ax = b.plot()
    assert ZONE_COLORS["torus"] in {matplotlib.colors.to_hex(c.get_facecolor()[0]) for c in ax.collections}


@pytest.mark.auto
@pytest.mark.parametrize("over, words", [
    (("M", -1, 10), ["M = -1..10", "valid range (0, inf)"]),
    (("M", 10, 1), ["range of M", "a < b", "10..1"]),
    (("M", 2, 2), ["range of M", "a < b", "2..2"]),
    (("S3", 1, 10), ["no parameter 'S3'", "M"]),
    (("V", 0.2, 1.0), ["V is the crank speed"]),
])
def test_slider_crank_map_over_a_bad_range_is_refused_before_any_auto_run(over, words, auto_install, tmp_path):
    with pytest.raises(ValueError) as err:
        fm.boundaries("slider_crank", over=over, R1=0.04, out=tmp_path / "b", auto_dir=auto_install.root)
    message = str(err.value)
    assert all(w in message for w in words) and "\n" not in message, message
    assert not list(tmp_path.glob("b/*_*")), "a curve ran"


@pytest.mark.auto
@pytest.mark.parametrize("args, words", [
    (["--over", "M", "10:1"], ["--over M", "a < b"]),
    (["--over", "M", "0:10"], ["M = 0..10", "valid range (0, inf)"]),
    (["--over", "M", "1:10", "--R1", "0.01:0.2"], ["--R1", "--set R1="]),
    (["--over", "M", "1:10", "--seed-at", "0.5"], ["--seed-at", "0.5", "outside", "M"]),
    (["--over", "M", "1:10", "--seed-R1", "0.04"], ["--seed-R1", "--seed-at"]),
    (["--over", "M", "1:10", "--set", "M=2"], ["M is the parameter the map runs over"]),
])
def test_slider_crank_boundaries_over_refuse_bad_input_in_one_line(args, words, capsys, tmp_path, auto_install):
    rc = main(["--auto-dir", str(auto_install.root), "boundaries", "slider_crank", "--set", "R1=0.04", *args,
               "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("flexmech: error:") and len(err.strip().splitlines()) == 1, err
    assert all(w in err for w in words), err
