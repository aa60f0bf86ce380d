"""Slider-crank of the paper's Fig. 4 (section 4.1.1: M = 2, mu1 = 0.085, F = 0, V 0.1 to
1.35) with 1, 2 and 3 bending modes and with exact kinematics: the convergence study
(`flexmech_auto.studies.modes`) against the real AUTO, at R1 = 0.04 and 0.2, and its
bookkeeping (resonance labels of `studies.mode_resonances`, event matching of
`studies.compare`) on synthetic input.

The AUTO part runs the study once (no boundary maps, exact kinematics with 1 mode only):
74 AUTO runs, 95 s alone on 2 cores (2026-12-21 at 5566f16, after `analysis.hidden` learnt
the modes' free turning; it was 109 runs, 108-141 s, the 3-mode curves 67 of them: the
damped higher modes' pairs, all at |mu| = exp(-pi mu1) = 0.766, flagged steps where nothing
crosses).  The 3-mode curves took 8 (R1 = 0.04) and 30 (R1 = 0.2) runs, the 2-mode ones 4
and 22; since the lowest mode is judged as before (its free turning not used), the 3-mode
R1 = 0.04 curve takes 13.
With 1, 3 and 4 modes it was 176 runs and 617 s at load 6; 3 against 4 modes then agreed
within 3.35e-7 (R1 = 0.04) and 1.354e-6 (R1 = 0.2) over the events all shared.
"""
import csv
import io
import math
import re

import pytest

from flexmech_auto.catalog import model_name
from flexmech_auto.studies.compare import CaseEvent, case_events, group_by_modes, match_events
from flexmech_auto.studies.mode_resonances import Resonance, nearest_resonance, resonances
from flexmech_auto.studies.modes import run_modes_study

R1_CASES = (0.04, 0.2)
MODES = (1, 2, 3)
MIDDLE, MOST = MODES[1], MODES[-1]
# The convergence claims (below), each the tolerance that backs it: the largest relative
# change of V against 3 modes, over the events the 1-, 2- and 3-mode curves share, with 1
# and with 2 modes.  Measured 2026-12-21:
#   R1 = 0.04 (3 events): 1 mode 1.449e-4 (the PD at 1.0714), 2 modes 5.65e-6 (the same PD);
#   R1 = 0.2  (7 events): 1 mode 3.917e-4 (the LP at 0.3641), 2 modes 1.394e-5 (the LP at 0.3041).
CONVERGENCE_TOL = {0.04: {1: 1.5e-4, 2: 6e-6}, 0.2: {1: 4e-4, 2: 1.4e-5}}


@pytest.fixture(scope="module")
def study(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("modes_study")
    return run_modes_study(out, install=auto_install, R1_values=R1_CASES, modes=MODES, exact_modes=(1,),
                           boundaries=False, progress=None)


def _shared(groups):
    """The events that the 1-, 2- and 3-mode curves all have."""
    return [g for g in groups if all(g.members[n] is not None for n in MODES)]


# ---------------------------------------------------------------------------------------
# Against AUTO
# ---------------------------------------------------------------------------------------

@pytest.mark.auto
@pytest.mark.slow
@pytest.mark.parametrize("R1", R1_CASES)
def test_slider_crank_events_with_2_and_3_modes_agree_closer_than_1_mode_with_3(study, R1):
    # The relative changes of V against 3 modes, over the events all three share, are at
    # most CONVERGENCE_TOL[R1]: R1 = 0.04 (3 events): 1 mode 1.5e-4, 2 modes 6e-6; R1 = 0.2
    # (7 events): 1 mode 4e-4, 2 modes 1.4e-5 (measured: see CONVERGENCE_TOL).  Demanded
    # too: every event closer with 2 modes than with 1, and the largest 2-mode change at
    # least ten times below the largest 1-mode one (measured: 26 and 28 times).
    assert study.groups[R1][0].reference == MOST
    shared = _shared(study.groups[R1])
    assert len(shared) >= 3, [(g.type, g.representative.V) for g in study.groups[R1]]
    for g in shared:
        assert abs(g.change(MIDDLE)) <= abs(g.change(1)), (g.type, g.V(1), g.V(MIDDLE), g.V(MOST))
    worst1 = max(abs(g.change(1)) for g in shared)
    worst_middle = max(abs(g.change(MIDDLE)) for g in shared)
    assert 0 < worst_middle <= worst1 / 10, (worst1, worst_middle)
    assert worst1 <= CONVERGENCE_TOL[R1][1], worst1
    assert worst_middle <= CONVERGENCE_TOL[R1][MIDDLE], worst_middle


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_r1_004_one_mode_finds_every_event_of_three_modes(study):
    # At R1 = 0.04 (the paper's LP 0.8034, LP 0.5252, PD 1.0714) the higher modes add no
    # event and remove none: every group has all three mode counts.
    assert [g.status for g in study.groups[0.04]] == ["all"] * len(study.groups[0.04])


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_r1_02_events_only_with_more_modes_are_on_unstable_orbits_the_second_mode_carries(study):
    # At R1 = 0.2 the 2- and 3-mode curves have events the 1-mode curve has not (measured:
    # 10, at V 0.68-1.28, 6 with 2 and 3 modes, 3 with 3 only, 1 with 2 only (the LP at
    # 0.6817), on a branch that the 1-mode curve lacks).  On their orbits mode 2
    # carries max|gamma_2| / max|gamma_1| = 0.150-0.566 (the largest higher mode there is
    # always k = 2), against at most 0.023 at the events that one mode has too; and every
    # one of them lies on orbits already unstable on both sides (1-mode Fig. 5: R1 = 0.2,
    # V > 0.6 is inside the period-doubling zone), so that the higher modes do not move
    # where the period-1 orbits lose their stability here.
    # Demanded: at least one such event, each with share >= 0.1 and k = 2 and no stable
    # side, every shared event's share below 0.05.
    groups = study.groups[0.2]
    new = [g for g in groups if g.only_with_more_modes]
    assert new
    for g in new:
        e = g.representative
        assert e.share >= 0.1 and e.share_mode == 2, (g.type, e.V, e.share, e.share_mode)
        assert e.bounds_stable is False, (g.type, e.V)
    for g in _shared(groups):
        assert g.representative.share < 0.05, (g.type, g.representative.V, g.representative.share)


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_r1_02_new_events_near_v_080_sit_at_mode_2_resonance_with_fifth_harmonic(study):
    # Mode 2's scaled natural frequency is 4 / V per crank radian: with the fifth crank
    # harmonic it resonates at V = 4/5.  The new events near V = 0.80 (measured: PD
    # 0.80130, LP 0.80130, PD 0.80902 with 3 modes, none with 2; their orbits have
    # max|gamma_2| = 0.56 max|gamma_1|) are labelled with that resonance, 0.0013-0.0090
    # from it.
    # Demanded: at least one new event within 0.02 of V = 0.8, each such labelled (mode
    # 2, n = 5) and within 0.01 of it; the neighbouring resonances (n <= 12, modes <= 3)
    # lie 0.018 apart there, so the label is not a foregone conclusion.
    near = [g for g in study.groups[0.2] if g.only_with_more_modes and abs(g.representative.V - 0.8) < 0.02]
    assert near, [(g.type, g.representative.V) for g in study.groups[0.2] if g.only_with_more_modes]
    for g in near:
        assert g.resonance.resonance == Resonance("primary", (2,), 5), g.resonance.text
        assert abs(g.resonance.distance) < 0.01, g.resonance.text


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_exact_kinematics_moves_every_event_to_lower_speed_by_half_to_fifteen_percent(study):
    # The foreshortening velocity adds axial inertia to the bending motion: lower natural
    # frequencies, so every event comes at a lower crank speed.  Measured (1 mode):
    # -0.74 % (LP 0.8034, R1 = 0.04) to -13.9 % (PD 1.0714, R1 = 0.04); the reading notes
    # estimate 0.5-14 %.  Demanded: each event of the simplified curve matched, each moved
    # down by 0.5-15 %, and no event added.
    for R1 in R1_CASES:
        pairs = study.kinematics[(R1, 1)]
        assert all(p.simplified is not None and p.exact is not None for p in pairs), pairs
        for p in pairs:
            assert -0.15 < p.change < -0.005, (R1, p.type, p.simplified.V, p.exact.V)


@pytest.mark.auto
@pytest.mark.slow
def test_modes_table_parses_and_holds_every_case_and_its_summary_numbers(study):
    rows = list(csv.DictReader(io.StringIO((study.out / "modes_events.csv").read_text())))
    # every event of every curve of the study is in the table once, in its section
    cases = [(model_name("slider_crank", n), "modes") for n in MODES] + [("slider_crank", "kinematics"),
                                                                         ("slider_crank_exact", "kinematics")]
    for R1 in R1_CASES:
        for model, section in cases:
            listed = sorted(float(r["V"]) for r in rows if r["section"] == section and r["model"] == model
                            and float(r["R1"]) == R1 and r["V"])
            events, _ = case_events(study.curves[(model, R1)])
            assert listed == sorted(e.V for e in events), (model, R1, section)
    # the changes in the table are the events' own
    for r in rows:
        if r["section"] == "modes" and r["V"] and r["change"]:
            ref = [x for x in rows if x["section"] == "modes" and x["R1"] == r["R1"] and x["group"] == r["group"]
                   and x["model"] == r["reference_model"]]
            assert math.isclose(float(r["change"]), float(r["V"]) / float(ref[0]["V"]) - 1, abs_tol=1e-12), r
    md = (study.out / "modes_events.md").read_text()
    for R1 in R1_CASES:
        assert f"### R1 = {R1:g}\n" in md and f"### R1 = {R1:g}, 1 mode\n" in md
    # the summary's largest 1-mode change is the table's
    largest = max(abs(float(r["change"])) for r in rows if r["section"] == "modes" and r["n_modes"] == "1"
                  and r["status"] == "all")
    said = float(re.search(r"largest ([0-9.e+-]+) %: the", md)[1])
    assert math.isclose(said, 100 * largest, rel_tol=0.05), (said, largest)
    for png in ("modes_curves.png", "modes_exact_curves.png"):
        assert (study.out / png).stat().st_size > 10_000


# ---------------------------------------------------------------------------------------
# Bookkeeping on synthetic input
# ---------------------------------------------------------------------------------------

def test_resonances_of_mode_2_are_its_primary_parametric_and_combination_speeds():
    found = resonances(2, max_order=4)
    want = sorted([4 / n for n in range(1, 5)] + [8 / n for n in range(1, 5)] + [5 / n for n in range(1, 5)])
    assert [r.V for r in found] == pytest.approx(want)
    assert {r.modes for r in found} == {(2,), (1, 2)}            # mode 1 alone (V = 1/n, 2/n) is left out
    assert resonances(1) == [] and nearest_resonance(0.5, 1) is None


def test_nearest_resonance_labels_synthetic_speeds():
    # 0.34: mode 1's 1/3 is not a candidate; mode 2's nearest (n <= 4) is 4/4
    label = nearest_resonance(0.34, 2, max_order=4)
    assert label.resonance == Resonance("primary", (2,), 4) and label.distance == pytest.approx(0.34 - 1.0)
    # 1.30: mode 2 with the third harmonic, 4/3, which is also its parametric 8/6; the
    # resonances around are 5/4 and 4/3
    label = nearest_resonance(1.30, 2)
    assert label.resonance == Resonance("primary", (2,), 3)
    assert label.distance == pytest.approx(1.30 - 4 / 3)
    assert Resonance("parametric", (2,), 6) in label.same
    assert label.gap == pytest.approx(4 / 3 - 5 / 4)
    # with three modes 9/7 = 1.2857 is nearer
    assert nearest_resonance(1.29, 3).resonance == Resonance("primary", (3,), 7)
    assert "V = 9/7" in nearest_resonance(1.29, 3).text


def test_match_events_pairs_same_type_nearest_and_leaves_far_ones_alone():
    a = [CaseEvent("LP", 0.4719, 0.0437), CaseEvent("LP", 0.4692, 0.0593), CaseEvent("PD", 1.0, 0.1)]
    b = [CaseEvent("LP", 0.4692, 0.0593), CaseEvent("LP", 0.4719, 0.0437), CaseEvent("PD", 1.05, 0.1),
         CaseEvent("LP", 1.0, 0.1)]
    pairs = match_events(a, b, radius=0.02)
    assert pairs == [(0, 1), (1, 0), (2, None), (None, 2), (None, 3)]
    assert match_events(a, b, radius=0.06)[2] == (2, 2)


def test_group_by_modes_follows_events_over_counts_and_labels_the_new_ones():
    events = {1: [CaseEvent("LP", 0.5000, 0.1), CaseEvent("PD", 0.7000, 0.1)],
              2: [CaseEvent("LP", 0.5001, 0.1), CaseEvent("PD", 1.3000, 0.12, 0.2, 2)],
              4: [CaseEvent("LP", 0.5002, 0.1), CaseEvent("PD", 1.3010, 0.12, 0.2, 2)]}
    groups = group_by_modes(events, 0.1)
    assert [(g.type, g.status) for g in groups] == [("LP", "all"), ("PD", "not with 2, 4 modes"),
                                                    ("PD", "only with >= 2 modes")]
    lp, lost, new = groups
    assert lp.change(1) == pytest.approx(0.5 / 0.5002 - 1) and lp.change_from_previous(4) == pytest.approx(
        0.5002 / 0.5001 - 1)
    assert lost.lost and not new.lost and new.first == 2
    assert new.resonance.resonance == Resonance("primary", (2,), 3)     # from the 2-mode event's V = 1.3
    assert lp.resonance is None and lost.resonance is None
