"""Slider-crank with a flexible rod (paper section 4.1.1, M = 2, mu1 = 0.085, F = 0):
every number the paper reports, computed end to end (energies -> generated C -> AUTO ->
parsed curves), and the Floquet multipliers against an independent monodromy matrix.

Tolerances:
  * each bifurcation speed: half a unit in the paper's last printed digit, 0.5e-4 (the text
    prints four decimals; source of each number in flexmech_auto.reference), plus
    COMPUTATION_MARGIN.  Measured errors, computed - printed: +0.5e-5 (0.8034), -0.9e-5
    (1.0714), +3.2e-5 (0.7322), -1.9e-5 (0.4203), -0.6e-5 (0.3641), -2.7e-5 (0.4941),
    -2.3e-5 (0.5785): at most 3.2e-5 absolute, 5.5e-5 relative, of both signs (the
    paper's numbers are rounded, not truncated).
  * multipliers: 1e-4 absolute against an independent monodromy matrix.
"""
import json

import numpy as np
import pytest
from floquet_check import check_multipliers

from flexmech_auto.analysis.paper import compare_with_paper
from flexmech_auto.analysis.track import amplitudes_at
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.reference import SLIDER_CRANK_M2, SLIDER_CRANK_M2_R1_015_ORDER

pytestmark = [pytest.mark.auto, pytest.mark.slow]

R1_CASES = (0.04, 0.08, 0.15, 0.2)
V_MIN, V_MAX, AMP_MAX = 0.1, 1.35, 0.5

# The computation's own uncertainty of an event speed: the same curves with NTST = 80,
# DSMAX and DS 0.002 (a fifth), EPSL = EPSU = 1e-10, EPSS = 1e-8 move the seven events by
# at most 5e-7 (R1 = 0.2, PD 0.5784768 -> 0.5784773); twice that.
COMPUTATION_MARGIN = 1e-6
# Paper sec. 4.1.1: "non-dimensional amplitudes beyond 0.15 will violate the assumptions of
# small deformation"; every event the paper reports lies below it.
SMALL_DEFORMATION = 0.15


@pytest.fixture(scope="module")
def curves(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("slider_crank")
    return {
        R1: compute_curve("slider_crank", {"R1": R1, "M": 2.0, "mu1": 0.085, "F": 0.0}, V_MIN, V_MAX,
                          out / f"R1_{R1:g}", amp_max=AMP_MAX, install=auto_install, progress=None)
        for R1 in R1_CASES
    }


@pytest.mark.parametrize("paper", SLIDER_CRANK_M2, ids=lambda p: f"R1={p.R1:g}-{p.type}{p.order}-{p.V}")
def test_slider_crank_m2_bifurcation_speed_rounds_to_the_papers_four_decimals(curves, paper):
    (row,) = compare_with_paper(curves[paper.R1], [paper])
    assert row.computed_V is not None, f"no {paper.type} #{paper.order} on the R1 = {paper.R1} curve"
    assert row.rounds_to_paper(COMPUTATION_MARGIN), f"{paper.source}: computed {row.computed_V:.7f}"


def test_slider_crank_m2_r1_015_events_come_in_the_papers_order(curves):
    # Fig. 5 text: trekking the R1 = 0.15 curve from low to high speed meets J1-J2-P3-P4-J5-J6-P7.
    # P7 is the period doubling that a coarse step steps over (a complex pair reaching -1
    # within one step); the pipeline must re-locate it.
    kinds = tuple(e.type for e in curves[0.15].events if e.type in ("LP", "PD"))
    assert kinds == SLIDER_CRANK_M2_R1_015_ORDER


def test_slider_crank_curve_writes_csv_and_events_json(curves):
    curve = curves[0.04]
    out = curve.raw["b.sweep"].parent.parent
    rows = (out / "curve.csv").read_text().splitlines()
    assert rows[0] == "V,amplitude,stable,n_plus,n_minus,n_complex,branch,point,piece" and len(rows) == len(curve.V) + 1
    # the counts agree with AUTO's stable flag (its own count, tolerance 1e-5) at every
    # regular point: stable <=> none outside (at an event a multiplier sits on the circle)
    on_events = {e.index for e in curve.events if not e.between}
    for i, row in enumerate(rows[1:]):
        v, a, stable, n_plus, n_minus, n_complex, *_ = row.split(",")
        if n_plus != "" and i not in on_events:
            assert (stable == "1") == (int(n_plus) + int(n_minus) + int(n_complex) == 0), row
    doc = json.loads((out / "events.json").read_text())
    assert doc["model"] == "slider_crank" and doc["parameters"]["R1"] == 0.04
    assert [e["type"] for e in doc["events"]] == [e.type for e in curve.events]
    assert doc["unresolved"] == [] and doc["cost"]["auto_runs"] >= 2
    for name in ("b.sweep", "s.sweep", "d.sweep"):
        assert (out / "raw" / name).stat().st_size > 0


def test_slider_crank_m2_curves_cover_every_speed_from_0_1_to_1_35_below_amplitude_0_5(curves):
    # The sweeps stop at V = 0.1 and 1.35 and at AMPLITUDE = 0.5 (UZSTOP): no point lies
    # outside, both speed ends are reached (none of the four curves meets the amplitude
    # stop: measured largest amplitudes 0.257, 0.383, 0.466, 0.496), and every speed in
    # between has an orbit on the curve, stable or not (no gap between pieces).  AUTO
    # locates a UZSTOP point to EPSS = 1e-6 (c.slider_crank.2; measured within 5e-8).
    grid = np.linspace(V_MIN, V_MAX, 126)[1:-1]    # every 0.01 between the ends (checked above)
    for R1, curve in curves.items():
        assert np.all(curve.amplitude <= AMP_MAX + 1e-6), R1
        assert curve.V.min() >= V_MIN - 1e-6 and curve.V.max() <= V_MAX + 1e-6, R1
        assert abs(curve.V.min() - V_MIN) <= 1e-6 and abs(curve.V.max() - V_MAX) <= 1e-6, (R1, curve.V.min(), curve.V.max())
        gaps = [V for V in grid if len(amplitudes_at(curve, V, stable_only=False)) == 0]
        assert not gaps, (R1, gaps)


def test_slider_crank_floquet_multipliers_match_scipy_monodromy(curves, auto_install, tmp_path):
    # Two labelled orbits of the R1 = 0.04 curve, one stable and one unstable: AUTO's two
    # non-trivial multipliers against the eigenvalues of a monodromy matrix from scipy
    # time integration of the same (generated, compiled) FUNC, to 1e-4.
    assert check_multipliers("slider_crank", curves[0.04], auto_install, tmp_path) == 2


def test_slider_crank_second_mode_barely_moves_the_r1_004_events(curves, auto_install, tmp_path):
    # Not from the paper (it uses one mode): with a second pinned-pinned mode (16 times
    # stiffer) the R1 = 0.04 jump and flip move by less than 1e-3 relative (measured:
    # LP 0.803405 -> 0.803385, PD 1.071391 -> 1.07154).
    two = compute_curve("slider_crank_2mode", {"R1": 0.04, "M": 2.0, "mu1": 0.085}, 0.1, 1.35, tmp_path / "2mode",
                        install=auto_install, progress=None)
    one = curves[0.04]
    for kind in ("LP", "PD"):
        v1, v2 = one.events_of(kind)[0].V, two.events_of(kind)[0].V
        assert v1 != v2 and abs(v2 - v1) / v1 < 1e-3


# Each LP has a non-trivial Floquet multiplier at +1 and each PD one at -1: AUTO's location
# of every event against the multipliers it reports there (|z - 1| or |z + 1|).
# Within the paper's small-deformation range (amplitude <= 0.15): the multipliers' own
# accuracy, 1e-4 (AUTO's against a scipy monodromy matrix, floquet_check), plus fort.9's
# print resolution of 1e-5 (six significant digits).  Measured: at most 9e-5 (R1 = 0.2,
# PD 0.5785).
CHECK_DISTANCE_TOL = 1.1e-4
# Beyond it (large-amplitude folds and flips, none reported by the paper) the multiplier
# runs through +1 or -1 so steeply that NTST = 40 places it up to 5.1e-3 off (R1 = 0.2, fold
# at V = 0.3041, amplitude 0.49; 1.5e-4, 1.6e-4 and 9.6e-4 at the others; with NTST = 80
# all of them are below 3.3e-4).  The bound is that measurement, not a derived one: 6e-3.
# (The pipeline itself rejects labels farther than 1e-2, so 1e-2 could not fail.)
CHECK_DISTANCE_TOL_LARGE = 6e-3


def test_slider_crank_every_event_is_confirmed_by_its_multipliers(curves):
    for curve in curves.values():
        for e in curve.events:
            tol = CHECK_DISTANCE_TOL if e.amplitude <= SMALL_DEFORMATION else CHECK_DISTANCE_TOL_LARGE
            assert e.check_distance <= tol, (curve.parameters["R1"], e.type, e.V, e.amplitude, e.critical_multiplier)


def test_slider_crank_r1_008_jump_is_the_fold_after_a_narrow_low_amplitude_pair(curves):
    # flexmech_auto.reference compares the paper's R1 = 0.08 jump (0.7322) with the third
    # fold along the curve: that reading assumes exactly two folds come first, a narrow
    # pair at small amplitude the text does not mention.  Check the assumption itself.
    folds = curves[0.08].events_of("LP")
    assert len(folds) >= 3
    assert all(e.amplitude < 0.06 for e in folds[:2]) and abs(folds[0].V - folds[1].V) < 0.01
    assert folds[2].amplitude > 0.06
