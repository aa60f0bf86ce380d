"""The safe speeds (flexmech_auto.analysis.safe_speeds) of the paper's three Fig. 4
slider-crank curves (R1 = 0.04, 0.08, 0.2; M = 2, mu1 = 0.085), computed by the real AUTO:
checked against the curves' own stability flags point by point (not through the
analysis's track), against the events they are made of, and against the simulated
sweeps up and down of the same equations (tests marked slow).
"""
import json

import numpy as np
import pytest

import flexmech_auto as fm
from flexmech_auto.analysis.safe_speeds import safe_speeds
from flexmech_auto.cli import main

pytestmark = pytest.mark.auto

FIG4 = dict(M=2.0, mu1=0.085, V_min=0.1, V_max=1.35)
R1S = (0.04, 0.08, 0.2)


@pytest.fixture(scope="module")
def curves(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("safe-speeds")
    return {R1: fm.curve("slider_crank", R1=R1, out=out / f"R1_{R1:g}", auto_dir=auto_install.root, **FIG4)
            for R1 in R1S}


def stable_somewhere(c, V: float) -> bool:
    """From the curve's own arrays: some segment between two stable points of one piece
    spans V (the independent reading of the flags)."""
    for i in range(len(c.V) - 1):
        if c.data.piece[i] == c.data.piece[i + 1] and c.stable[i] and c.stable[i + 1] \
                and min(c.V[i], c.V[i + 1]) <= V <= max(c.V[i], c.V[i + 1]):
            return True
    return False


@pytest.mark.parametrize("R1", R1S)
def test_safe_ranges_are_where_the_curves_flags_say_a_stable_orbit_is(curves, R1):
    c = curves[R1]
    result = safe_speeds(c.data)
    events = np.array([e.V for e in c.events])
    # the largest distance between neighbouring points: within it of an event the flags
    # (which see a change only at the next point) and the located event may differ
    spacing = float(np.max(np.abs(np.diff(c.V))))
    grid = np.linspace(result.V_range[0], result.V_range[1], 1500)
    safe = lambda V: any(s.V_low <= V <= s.V_high for s in result.safe)
    wrong = [V for V in grid if safe(V) != stable_somewhere(c, V)
             and not (events.size and np.min(np.abs(events - V)) <= spacing)]
    assert not wrong, f"R1 = {R1}: safe ranges and flags disagree at V = {wrong[:5]}"
    # each safe range ends at an event or at the computed range
    ends = [s.V_low for s in result.safe] + [s.V_high for s in result.safe]
    for V in ends:
        assert np.min(np.abs(np.r_[events, result.V_range] - V)) <= 1e-12, (R1, V)


def test_r1_004_orbits_jumps_hysteresis_and_flip_are_the_curves_events(curves):
    # Paper section 4.1.1, R1 = 0.04: the jump at 0.8034 going up, back at 0.5252 going
    # down, the flip at 1.0714 (the events as located, to the last digit).
    c = curves[0.04]
    lp_up, lp_down, pd = (e.V for e in c.events)
    result = safe_speeds(c.data)
    assert [(o.low.kind, o.high.kind) for o in result.orbits] == [("range", "LP"), ("LP", "PD")]
    assert [(t.direction, t.kind, t.V, t.from_orbit, t.to_orbit) for t in result.transitions] == [
        ("down", "jump", lp_down, 2, 1), ("up", "jump", lp_up, 1, 2), ("up", "flip", pd, 2, None)]
    assert [(h.V_low, h.V_high, h.orbits) for h in result.hysteresis] == [(lp_down, lp_up, (1, 2))]
    top = result.V_range[1]                 # AUTO stops the sweep at V_max = 1.35 to about 1e-8
    assert abs(top - 1.35) < 1e-7
    assert [(s.V_low, s.V_high) for s in result.safe] == [(0.1, pd)] and result.unsafe == ((pd, top),)
    # the run-up from rest is determined up to the flip; the run-down, from the motion
    # past the flip, is left open wherever a stable orbit exists
    assert [(st.orbit, st.V_high) for st in result.paths["up"]][:2] == [(1, lp_up), (2, pd)]
    assert all(not st.determined for st in result.paths["down"] if st.candidates)


@pytest.mark.slow
def test_r1_004_safe_speeds_agree_with_the_simulated_sweeps_up_and_down(curves, auto_install, tmp_path):
    # Every speed the simulation finds period-1 motion at is safe, the run-up is period-1
    # on its orbits and jumps where the fold is (63 speeds, 150 turns each: about 20 s of
    # CPU; make the three curves' check with `flexmech safe-speeds --simulate`).
    c = curves[0.04]
    report = fm.safe_speeds(c.out, out=tmp_path, simulate=True, speeds=np.linspace(0.1, 1.34, 63), turns=150,
                            transient=75, auto_dir=auto_install.root)
    up, down = report.checks["up"], report.checks["down"]
    assert up.agrees and down.agrees, report.text
    assert up.judged > 40 and down.judged > 40
    assert [ok for _, ok in up.jumps] == [True]
    doc = json.loads((tmp_path / "safe_speeds.json").read_text())
    assert doc["simulated"]["up"]["agrees"] and (tmp_path / "safe_speeds.png").stat().st_size > 0



def test_cli_safe_speeds_of_a_curve_directory(curves, capsys, tmp_path):
    c = curves[0.08]
    assert main(["safe-speeds", "-", "--curve", str(c.out), "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "## Where a stable period-1 orbit exists" in printed and "## Hysteresis" in printed
    doc = json.loads((tmp_path / "safe_speeds.json").read_text())
    result = safe_speeds(c.data)
    assert [(s["low"]["V"], s["high"]["V"]) for s in doc["safe"]] == [(s.V_low, s.V_high) for s in result.safe]
    assert main(["safe-speeds", "slider_crank", "--curve", str(c.out), "--out", str(tmp_path)]) == 2
    assert "give MODEL (its curve is computed) or --curve DIR" in capsys.readouterr().err
