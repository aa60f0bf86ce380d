"""The four-bar with a flexible follower (issue 12, part 3): the study of
`flexmech_auto.studies.flexible_follower`, on the Fig. 8 four-bar at R1 = 0.04.

The study runs once, S3 = 3, over V = 0.1-0.85 (`V_range`; the study's default is Fig. 8's
0.1-1.35): every fact below lies under V = 0.8, and 0.85 keeps the rigid fold at 0.8196
and its flexible match at 0.8348 inside.  Below 0.85 the window's curves are the whole
range's (the flexible one's 29 events alike to 1e-6); the flexible curve costs 37 AUTO runs
and 25 s instead of 48 runs and 76 s (load 3-4.5), the stretch above 0.85 the dearest.
"""
import math
import re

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


V_RANGE = (0.1, 0.85)


@pytest.fixture(scope="module")
def study(tmp_path_factory, auto_install):
    out = tmp_path_factory.mktemp("follower")
    return run_flexible_follower_study(out, install=auto_install, S3_values=(3.0,), R1_values=(0.04,),
                                       boundaries=False, progress=None, V_range=V_RANGE)


def test_flexible_follower_study_refuses_a_reversed_speed_range_before_any_work(tmp_path):
    with pytest.raises(ValueError, match=r"V_range must be \(V_min, V_max\) with 0 < V_min < V_max"):
        run_flexible_follower_study(tmp_path / "study", V_range=(0.85, 0.1), progress=None)
    assert not (tmp_path / "study").exists()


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


def _resonance_speeds(r, max_order=12):
    """The follower's linear resonance speeds, written out from the formulas of the
    module docstring of `studies.flexible_follower` (not by its `follower_resonances`):
    (V, family, n) for V = r / n, 2 r / n, (1 + r) / n, |r - 1| / n, n = 1..max_order."""
    out = []
    for n in range(1, max_order + 1):
        out += [(r / n, "follower primary", n), (2 * r / n, "follower parametric", n),
                ((1 + r) / n, "coupler + follower combination", n), (abs(r - 1) / n, "follower - coupler combination", n)]
    return out


_LABEL = re.compile(r"^(?P<family>.+), n = (?P<n>\d+) \(V = (?P<V>[0-9.]+)\), V - V_res = (?P<dV>[+-][0-9.]+)$")


@pytest.mark.auto
def test_four_bar_flexible_follower_adds_flips_near_the_follower_parametric_resonances(study):
    # The rigid four-bar at R1 = 0.04 has no flip below V = 0.8; with S3 = 3 the follower's
    # parametric resonance V = 2 r / n (r = 2.09) brings flips near n = 9 (V = 0.4647) and
    # n = 6 (V = 0.6971).  Measured 2026-12-21: 12 added flips below V = 0.8: 0.4779-0.4809
    # (four, n = 9: +0.0132 to +0.0162), 0.5466-0.5713 (four, on the resonance loop, nearest
    # the combination |r - 1| / 2 = 0.5456), 0.6613, 0.7000, 0.7065 (n = 6: -0.0358, +0.0029,
    # +0.0094) and 0.6565 (nearest the combination (1 + r) / 5 = 0.6182: +0.0382).
    # Any speed of 0.2-0.8 lies within 0.04 of some resonance (they are at most 0.079
    # apart there), so the distance alone says nothing.  Demanded instead: each flip's label
    # is the resonance nearest it by the formulas (family, n, V_res and V - V_res as
    # printed, to their 4 decimals), and there are flips labelled with the parametric
    # n = 9 and n = 6, within 0.02 and 0.01 of them.  (A flip so labelled lies in 0.4532-
    # 0.4900, or 0.6577-0.7350, halfway to the neighbouring resonances: a flip near another
    # resonance fails.)
    added = [c for c in study.changes if c.kind == "added" and c.type == "PD" and c.V_flexible < 0.8]
    assert len(added) >= 2, study.changes
    r = follower_frequency(3.0, 2.0, 0.7)
    assert r == pytest.approx(2.0912, abs=1e-4)
    speeds = _resonance_speeds(r)
    labelled = {}
    for c in added:
        m = _LABEL.match(c.resonance)
        assert m, c.resonance
        V_res, family, n = min(speeds, key=lambda s: abs(s[0] - c.V_flexible))
        # two families can share a speed (2 r / 6 = r / 3): the label names one of them
        tied = {(f, k) for V, f, k in speeds if abs(V - V_res) < 1e-12}
        assert (m["family"], int(m["n"])) in tied, (c.V_flexible, c.resonance, tied)
        assert m["V"] == f"{V_res:.4f}" and m["dV"] == f"{c.V_flexible - V_res:+.4f}", (c.V_flexible, c.resonance)
        labelled.setdefault((m["family"], int(m["n"])), []).append(c.V_flexible - V_res)
    for n, within in ((9, 0.02), (6, 0.01)):
        near = labelled.get(("follower parametric", n), [])
        assert near and min(abs(d) for d in near) < within, (n, labelled)


@pytest.mark.auto
def test_four_bar_flexible_follower_study_writes_its_tables_and_figure(study):
    md = study.files["events_md"].read_text()
    assert "**S3 = 3** (follower frequency 2.091 times the coupler's)" in md
    assert "Conventions of `four_bar_2flex`: follower: flexible, floating frame from its ground pivot" in md
    rows = study.files["events_csv"].read_text().splitlines()
    assert rows[0].startswith("S3,R1,kind,type") and len(rows) == 1 + len(study.changes)
    assert study.files["curves_png"].read_bytes()[:4] == b"\x89PNG"
    assert all(math.isfinite(c.amplitude) for c in study.changes)
