"""The four-bar with a flexible follower (issue 12, part 3): the study of
`flexmech_auto.studies.flexible_follower`, on the Fig. 8 four-bar at R1 = 0.04."""
import math

import pytest

from flexmech_auto.studies.flexible_follower import (
    follower_frequency, follower_resonances, nearest_follower_resonance, run_flexible_follower_study)


def test_follower_frequency_ratio_is_that_of_the_four_bar_2flex_docstring():
    # sqrt(S3 / (M R3**3)) at M = 2, R3 = 0.7: 1.2074 at S3 = 1, 3.8180 at S3 = 10
    assert follower_frequency(1.0, 2.0, 0.7) == pytest.approx(1.2074, abs=1e-4)
    assert follower_frequency(10.0, 2.0, 0.7) == pytest.approx(3.8180, abs=1e-4)


def test_follower_resonances_are_the_primary_parametric_and_combination_speeds():
    r = 2.0
    speeds = {label: V for V, label in follower_resonances(r, max_order=3)}
    assert speeds["follower primary, n = 1"] == 2.0 and speeds["follower parametric, n = 2"] == 2.0
    assert speeds["coupler + follower combination, n = 3"] == pytest.approx(1.0)
    assert speeds["follower - coupler combination, n = 1"] == pytest.approx(1.0)
    dV, label = nearest_follower_resonance(0.70, 2.091)
    assert label.startswith("follower parametric, n = 6") and dV == pytest.approx(0.70 - 2 * 2.091 / 6)


@pytest.fixture(scope="module")
def study(tmp_path_factory, auto_install):
    out = tmp_path_factory.mktemp("follower")
    return run_flexible_follower_study(out, install=auto_install, S3_values=(3.0,), R1_values=(0.04,),
                                       boundaries=False, progress=None)


@pytest.mark.auto
def test_four_bar_flexible_follower_keeps_the_rigid_primary_resonance_folds_moved_down(study):
    # The coupler's primary resonance near V = 0.49 (Fig. 8's jump) survives a follower of
    # S3 = 3 (follower frequency 2.09 times the coupler's): both of its folds are matched
    # and move down in V (the flexible follower softens the linkage), by less than 0.03
    # (measured 0.0045 and 0.0153).
    folds = [c for c in study.changes if c.kind == "moved" and c.type == "LP" and c.V_rigid < 0.6]
    assert len(folds) == 2, study.changes
    for c in folds:
        assert -0.03 < c.dV < 0, c


@pytest.mark.auto
def test_four_bar_flexible_follower_adds_flips_near_the_follower_parametric_resonances(study):
    # The rigid four-bar at R1 = 0.04 has no flip below V = 0.8; with S3 = 3 the follower's
    # parametric resonance V = 2 r / n (r = 2.09) brings flips near n = 6 (V = 0.697) and
    # n = 9 (V = 0.465), each within 0.04 of its resonance speed (measured 0.003-0.036).
    added = [c for c in study.changes if c.kind == "added" and c.type == "PD" and c.V_flexible < 0.8]
    assert len(added) >= 2, study.changes
    r = follower_frequency(3.0, 2.0, 0.7)
    for c in added:
        nearest = min(abs(c.V_flexible - V) for V, _ in follower_resonances(r))
        assert nearest < 0.04, c
        assert "V - V_res" in c.resonance
    assert any(abs(c.V_flexible - 2 * r / 6) < 0.02 for c in added), added


@pytest.mark.auto
def test_four_bar_flexible_follower_study_writes_its_tables_and_figure(study):
    md = study.files["events_md"].read_text()
    assert "**S3 = 3** (follower frequency 2.091 times the coupler's)" in md
    assert "Conventions of `four_bar_2flex`: follower: flexible, floating frame from its ground pivot" in md
    rows = study.files["events_csv"].read_text().splitlines()
    assert rows[0].startswith("S3,R1,kind,type") and len(rows) == 1 + len(study.changes)
    assert study.files["curves_png"].read_bytes()[:4] == b"\x89PNG"
    assert all(math.isfinite(c.amplitude) for c in study.changes)
