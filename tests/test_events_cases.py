"""Named cases of the event bookkeeping (issue 9) that the seeded family does not pin
down: a continuation that turns back without a fold, a sweep AUTO lets run past its
range, a flip zone narrower than one sweep step.  Each runs the real AUTO."""
import numpy as np
import pytest

from flexmech_auto.continuation.curve import compute_curve

pytestmark = pytest.mark.auto


@pytest.fixture(scope="module")
def long_follower(auto_install, tmp_path_factory):
    # four-bar with a follower longer than the coupler (R3 = 1.1, Fig. 10's R1, R4, M):
    # the sweep from V = 0.2 turns at V = 0.2506 where no multiplier is near +1 (0.968 +-
    # 0.05i), and AUTO cannot locate its stop at V = 0.2 on a piece swept downwards
    values = {"R1": 0.1, "R3": 1.1, "R4": 0.90714, "M": 0.8143, "mu1": 0.01}
    return compute_curve("four_bar", values, 0.2, 1.35, tmp_path_factory.mktemp("long_follower"),
                         install=auto_install, progress=None)


def test_four_bar_long_follower_reversal_is_rejected_and_the_sweep_goes_on_past_it(long_follower):
    curve = long_follower
    (reversal,) = [r for r in curve.rejected if "reversal" in r.reason]
    assert reversal.type == "LP" and abs(reversal.V - 0.2506) < 1e-3
    assert abs(reversal.critical_multiplier - 1) > 1e-2          # no multiplier near +1 there
    first = curve.piece == 0
    # the first piece no longer ends back at V_min: it passes the turn and reaches the
    # folds beyond it (the ones the second seed's piece had to supply before)
    assert curve.V[first].max() > 0.48
    assert curve.unresolved == []


def test_four_bar_long_follower_curve_stays_inside_its_speed_range(long_follower):
    # AUTO ran a downward sweep of this curve past V_min = 0.2 into negative speeds when
    # it could not locate the stop ("possible special point"): the sweep ends there
    assert long_follower.V.min() >= 0.2 - 1e-9 and long_follower.V.max() <= 1.35 + 1e-9
    assert all(0.2 <= e.V <= 1.35 for e in long_follower.events)


def test_slider_crank_narrow_flip_zone_inside_one_sweep_step_is_found(auto_install, tmp_path):
    # a flip zone 0.3686-0.3710 lies between two orbits of the sweep (V = 0.3625 and
    # 0.3710), the second with a multiplier at -0.9977: no label, no count change; the
    # orbit whose multiplier comes near -1 and turns away is re-run
    values = {"M": 3.3595, "mu1": 0.062, "R1": 0.219, "F": -0.0488}
    curve = compute_curve("slider_crank", values, 0.1, 1.35, tmp_path, amp_max=0.3, install=auto_install,
                          progress=None)
    flips = sorted(e.V for e in curve.events_of("PD") if 0.36 < e.V < 0.375 and e.amplitude < 0.06)
    assert len(flips) == 2 and flips[0] < flips[1] and flips[1] - flips[0] < 3e-3
    zone = [e for e in curve.events if e.type == "PD" and e.V in flips]
    assert [e.counts_after.n_minus for e in zone] == [1, 0]     # out through -1, then back in
    assert curve.unresolved == []
    assert all(e.check_distance <= 1e-2 for e in curve.events)
