"""Flip zones narrower than one sweep step, found (issue 19, item 2): the issue's public
reproducer; the narrowest zones of the seeded light-slider family of tests/hidden_family.py
against its dense scipy referee (the whole family and its ladder: bench/hidden_zones.py).

The slider-crank M = 1.5, mu1 = 0.0395, R1 = 0.09, F = 0.015 has a flip zone 0.613305 -
0.6167255 on its main branch (Newton shooting on the crank-turn map with scipy monodromy
matrices of the same FUNC, tests/shooting.py; the other multiplier -0.787 at each end).
The sweep from V = 0.1 steps over it, from V = 0.610630 to 0.620382: the physical pair,
complex (-0.85 +- 0.24i) one orbit before, is real at both (-0.963 and -0.817, then
-0.930 and -0.848), no multiplier within 0.03 of -1, no label, no count change, so the
near-miss check (5e-3) does not fire.  |prod (1 + z)|, smooth along the branch, falls
0.233, 0.081, 0.0067 and rises 0.0107, 0.092 (`analysis.hidden`): the parabola through
the step has its minimum below zero, the step is re-run with smaller steps, and the
re-run locates both flips.
"""
import pytest
from hidden_family import MATCH_TOL, THRESHOLD, compare

from flexmech_auto.analysis.stability import Counts
from flexmech_auto.catalog import model_name
from flexmech_auto.continuation.curve import compute_curve

pytestmark = pytest.mark.auto

REPRODUCER = {"M": 1.5, "mu1": 0.0395, "R1": 0.09, "F": 0.015}
SHOOTING_FLIPS = (0.613305, 0.6167255)      # Newton shooting, scipy monodromy (tests/shooting.py), to 1e-7
FLIP_TOL = 2e-5


def test_slider_crank_light_slider_flip_zone_inside_one_sweep_step_is_found(auto_install, tmp_path):
    curve = compute_curve("slider_crank", REPRODUCER, 0.1, 1.35, tmp_path, install=auto_install, progress=None)
    flips = sorted((e for e in curve.events_of("PD") if 0.55 < e.V < 0.68), key=lambda e: e.V)
    assert [round(e.V, 4) for e in flips] == [round(v, 4) for v in SHOOTING_FLIPS], [e.V for e in flips]
    for e, v in zip(flips, SHOOTING_FLIPS):
        assert abs(e.V - v) <= FLIP_TOL and e.check_distance <= 1e-2
    # out through -1, then back in
    assert [(e.counts_before, e.counts_after) for e in flips] == [(Counts(0, 0, 0), Counts(0, 1, 0)),
                                                                  (Counts(0, 1, 0), Counts(0, 0, 0))]
    assert curve.unresolved == []


# The same rig with the rod's first three modes: modes 2 and 3 (r = 4 and 9, free pairs at
# |mu| = exp(-pi mu1) = 0.884) turn by 0.8-1.5 rad a sweep step here.  Measured 2026-12-21:
# the flips at 0.61331 and 0.61669 (4e-5 from the 1-mode shooting values) in 9 AUTO runs;
# the check without the modes' free turning flagged their passages instead and missed
# the zone, in 34 runs.
THREE_MODE_FLIP_TOL = 1e-4


@pytest.mark.slow
def test_slider_crank_three_modes_light_slider_flip_zone_inside_one_sweep_step_is_found(auto_install, tmp_path):
    curve = compute_curve(model_name("slider_crank", 3), REPRODUCER, 0.1, 1.35, tmp_path, install=auto_install,
                          progress=None)
    flips = sorted((e for e in curve.events_of("PD") if 0.55 < e.V < 0.68), key=lambda e: e.V)
    assert len(flips) == 2, [e.V for e in flips]
    for e, v in zip(flips, SHOOTING_FLIPS):
        assert abs(e.V - v) <= THREE_MODE_FLIP_TOL, (e.V, v)
    assert [e.counts_after.n_minus - e.counts_before.n_minus for e in flips] == [1, -1]
    assert curve.unresolved == []


# The issue's reproducer of a jumped resonance loop: four_bar_2flex (Fig. 8's four-bar, R1 =
# 0.04, with a flexible follower S3 = 3, r = sqrt(S3 / (M R3**3)) = 2.09 times the
# coupler's frequency) at V = r / 4 = 0.52.  A DSMAX = 0.001 sweep has the loop with these
# seven events (LP, PD, TR), an independent derivation with NTST 120 and DSMAX 5e-4 the same.
LOOP = {"LP": (0.52659, 0.57359, 0.57891, 0.57949), "PD": (0.55, 0.56203), "TR": (0.5738,)}
LOOP_TOL = 1e-4


@pytest.mark.slow
def test_four_bar_2flex_follower_resonance_loop_jumped_by_a_sweep_step_is_swept_again(auto_install, tmp_path):
    # the default sweep from V = 0.1 steps from 0.5173 to 0.5284 across the resonance
    # (the follower pair passes +1 within the step): re-swept with smaller steps, the
    # re-sweep climbs the loop and the sweep goes on from it.  Up to V = 0.65 and
    # amplitude 0.3 (the branch passes 0.256 on its way to the loop): the same sweep steps
    # as the default call, and its large orbits (amplitude 0.33) left out.
    curve = compute_curve("four_bar_2flex", {"R1": 0.04, "S3": 3.0}, 0.1, 0.65, tmp_path, amp_max=0.3,
                          install=auto_install, progress=None, n_seeds=1)
    for kind, speeds in LOOP.items():
        found = [e.V for e in curve.events_of(kind)]
        assert all(min(abs(v - V) for v in found) <= LOOP_TOL for V in speeds), (kind, sorted(found))
    assert curve.amplitude[(curve.V > 0.57) & (curve.V < 0.58)].max() > 0.17       # the loop's top, 0.18
    assert any(".skip" in r for r in curve.raw), "no re-sweep ran"


@pytest.mark.slow
def test_light_slider_flip_zone_1e_3_wide_is_the_dense_scipy_referees(auto_install, tmp_path):
    # the family's ladder case mu1 = 0.0412, F = 0.015: a zone 9.50e-4 wide (0.614539 -
    # 0.615489).  Every flip the referee finds along the branch the pipeline has within
    # MATCH_TOL (measured 2.7e-8), and no other.  The other cases: bench/hidden_zones.py.
    result = compare(THRESHOLD[2], tmp_path, auto_install)
    assert result.referee and not result.missed and not result.spurious, result.summary()
    assert result.worst_dV <= MATCH_TOL and not result.unresolved, result.summary()
