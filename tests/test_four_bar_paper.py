"""Four-bar with a flexible coupler (paper section 4.2, Figs. 8 and 10; mu1 = 0.01,
counter-clockwise crank, open assembly).  The paper gives figures and four statements,
no numbers (flexmech_auto.reference.FOUR_BAR_STATEMENTS): each is checked on the
computed curves; where one holds only in part, the test checks the part that holds and
says where it fails (the closing note of issue 6 reports the numbers)."""
import numpy as np
import pytest
from floquet_check import check_multipliers

from flexmech_auto.analysis.resonance import amplitudes_at
from flexmech_auto.pipeline import compute_curve
from flexmech_auto.reference import FOUR_BAR_FIG8, FOUR_BAR_FIG10

pytestmark = [pytest.mark.auto, pytest.mark.slow]


@pytest.fixture(scope="module")
def fig8(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("fig8")
    return {R1: compute_curve("four_bar", {**FOUR_BAR_FIG8["fixed"], "R1": R1}, 0.1, 1.35, out / f"R1_{R1}",
                              install=auto_install, progress=None) for R1 in FOUR_BAR_FIG8["R1"]}


@pytest.fixture(scope="module")
def fig10(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("fig10")
    return {R3: compute_curve("four_bar", {**FOUR_BAR_FIG10["fixed"], "R3": R3}, 0.1, 1.35, out / f"R3_{R3}",
                              install=auto_install, progress=None) for R3 in FOUR_BAR_FIG10["R3"]}


def _lowest_stable(curve, V):
    a = amplitudes_at(curve, V)
    return a[0] if len(a) else np.nan


def _jump_fold_is_softening(curve):
    """At the fold of largest V, is the stable orbit that arrives there the smaller one?
    Softening: the resonance peak leans to lower speeds, so on increasing speed the lower
    branch ends at this fold and the response jumps up.  (Hardening: the upper branch
    ends there and the response jumps down.)"""
    lp = max(curve.events_of("LP"), key=lambda e: e.V)
    i = lp.index
    sides = [j for j in (i - 3, i + 4) if 0 <= j < len(curve.V) and curve.piece[j] == curve.piece[i]]
    stable = [j for j in sides if curve.stable[j]]
    unstable = [j for j in sides if not curve.stable[j]]
    assert stable and unstable, "the fold has no stable and unstable neighbours"
    return curve.amplitude[stable[0]] < curve.amplitude[unstable[0]]


@pytest.mark.parametrize("fig, key", [("fig8", 0.04), ("fig8", 0.08), ("fig10", 0.5), ("fig10", 0.7), ("fig10", 0.964286)])
def test_four_bar_jumps_have_a_softening_character(fig, key, request):
    curve = request.getfixturevalue(fig)[key]
    assert _jump_fold_is_softening(curve)


def test_four_bar_r1_008_has_a_period_doubling_boundary(fig8):
    # Fig. 8/9: a period-doubling boundary.  It shows on the R1 = 0.08 curve (below the
    # amplitude limit 0.5); the R1 = 0.04 curve has none in 0.1 <= V <= 1.35.
    assert len(fig8[0.08].events_of("PD")) >= 1
    assert len(fig8[0.04].events_of("PD")) == 0


@pytest.mark.parametrize("V", [0.2, 0.3, 0.4, 0.6, 0.7, 0.9])
def test_four_bar_larger_crank_gives_larger_coupler_response(fig8, V):
    # Fig. 8: at a given V the R1 = 0.08 coupler bends more than the R1 = 0.04 one (the
    # lowest stable orbit at V; above V = 1.06 the R1 = 0.08 period-1 orbit is unstable).
    assert _lowest_stable(fig8[0.08], V) > _lowest_stable(fig8[0.04], V)


@pytest.mark.parametrize("V", [0.7, 1.1, 1.3])
def test_four_bar_longer_follower_amplifies_response_above_the_first_resonance(fig10, V):
    # Fig. 10: R3 = 0.5 < 0.7 < 0.964286 give growing responses at these speeds.  This holds
    # only in part: near the first (superharmonic) resonance, V = 0.4-0.45, and on the
    # main resonance's upper branch at V = 0.9 the order is reversed (see the next test).
    a = [_lowest_stable(fig10[R3], V) for R3 in FOUR_BAR_FIG10["R3"]]
    assert a[0] < a[1] < a[2], a


@pytest.mark.parametrize("V", [0.45, 0.9])
def test_four_bar_longer_follower_reduces_response_near_V_045_and_09(fig10, V):
    # Where the paper's statement fails, recorded so that a change of the model shows.
    a = [_lowest_stable(fig10[R3], V) for R3 in FOUR_BAR_FIG10["R3"]]
    assert a[0] > a[1] > a[2], a


def test_four_bar_floquet_multipliers_match_scipy_monodromy(fig8, auto_install, tmp_path):
    assert check_multipliers("four_bar", fig8[0.04], auto_install, tmp_path) == 2


def test_four_bar_events_say_their_piece(fig8):
    # The R1 = 0.08 curve leaves amp <= 0.5 and comes back: several pieces, each event
    # tagged with its own, and every piece's points kept apart.
    curve = fig8[0.08]
    assert curve.n_pieces >= 2
    assert {e.piece for e in curve.events} <= set(range(curve.n_pieces))
    assert len({e.piece for e in curve.events}) >= 2


def test_four_bar_conventions_clockwise_equals_crossed_by_mirror_symmetry(auto_install, tmp_path):
    # Reflecting the linkage in the ground line turns a counter-clockwise crank on the
    # crossed branch into a clockwise crank on the open one: the two curves must agree
    # (to the continuation's accuracy, 1e-6), while both differ from the default
    # (counter-clockwise, open) at the 1e-3 level, as issue 6 warns.
    values = {**FOUR_BAR_FIG8["fixed"], "R1": 0.04}
    cw = compute_curve("four_bar_cw", values, 0.1, 1.35, tmp_path / "cw", install=auto_install, progress=None)
    crossed = compute_curve("four_bar_crossed", values, 0.1, 1.35, tmp_path / "x", install=auto_install, progress=None)
    ccw = compute_curve("four_bar", values, 0.1, 1.35, tmp_path / "ccw", install=auto_install, progress=None)
    assert [e.type for e in cw.events] == [e.type for e in crossed.events]
    np.testing.assert_allclose([e.V for e in cw.events], [e.V for e in crossed.events], rtol=1e-6)
    jump_ccw = max(e.V for e in ccw.events_of("LP"))
    jump_cw = max(e.V for e in cw.events_of("LP"))
    assert 1e-5 < abs(jump_cw - jump_ccw) / jump_ccw < 1e-2


def test_four_bar_r1_008_narrow_period_doubling_zone_is_resolved_as_a_pair(fig8):
    # Near V = 0.65 a complex pair of multipliers (|z| = 0.97) meets the real axis, one
    # multiplier passes -1 and comes back within two steps: AUTO locates one flip and the
    # orbits on both sides are stable.  The pipeline re-runs the stretch with smaller steps
    # and reports the zone's two ends (measured: 0.64636 and 0.65024).
    pds = [e.V for e in fig8[0.08].events_of("PD") if 0.6 < e.V < 0.7]
    assert len(pds) == 2 and pds[0] < pds[1] and pds[1] - pds[0] < 0.01
