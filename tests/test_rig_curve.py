"""A four-bar rig in physical units (examples/four_bar_rig.toml) runs the same curve as
the non-dimensional run with its parameters converted by hand, and its outputs carry rpm
and mm beside V and the amplitude: events.json's rig entry, curve.csv's columns, the CLI
(`flexmech curve --rig`).  Real AUTO on the generated C.
"""
import csv
import json
import math

import pytest

import flexmech_auto as fm
from flexmech_auto.cli import main

pytestmark = pytest.mark.auto

RIG = __import__("pathlib").Path(__file__).resolve().parent.parent / "examples" / "four_bar_rig.toml"

# The rig by hand, SI (the file's mm, g, GPa): the coupler 250 mm, 12 x 3 mm aluminium.
L, EI, MBAR = 0.250, 70e9 * 12e-3 * (3e-3) ** 3 / 12, 2700.0 * 12e-3 * 3e-3
F1 = math.pi / (2 * L**2) * math.sqrt(EI / MBAR)          # Hz
RPM = (2500.0, 7000.0)
HAND = dict(R1=0.010 / L, R3=0.175 / L, R4=0.225 / L, M=0.0486 / (MBAR * L), mu1=2 * 0.005 / (6650.0 / 60 / F1))
# The two runs differ only in the last bits of their parameters (the mapping divides in
# another order): their events agree to AUTO's own convergence, far below this.
SAME_EVENT_TOL = 1e-9


@pytest.fixture(scope="module")
def runs(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("rig-curve")
    physical = fm.curve("four_bar", rig=RIG, rpm=RPM, out=out / "physical", auto_dir=auto_install.root)
    by_hand = fm.curve("four_bar", V_min=RPM[0] / 60 / F1, V_max=RPM[1] / 60 / F1, out=out / "hand",
                       auto_dir=auto_install.root, **HAND)
    return out, physical, by_hand


def test_rig_curve_has_the_events_of_the_hand_converted_run(runs):
    out, physical, by_hand = runs
    assert {k: physical.parameters[k] for k in HAND} == pytest.approx(HAND, rel=1e-14)
    assert physical.events, "the Fig. 8 proportions' curve has events between 2500 and 7000 rpm"
    assert [e.type for e in physical.events] == [e.type for e in by_hand.events]
    for a, b in zip(physical.events, by_hand.events):
        assert abs(a.V - b.V) <= SAME_EVENT_TOL and abs(a.amplitude - b.amplitude) <= SAME_EVENT_TOL


def test_rig_outputs_give_rpm_and_mm_beside_v_and_the_amplitude(runs):
    out, physical, _ = runs
    doc = json.loads((out / "physical" / "events.json").read_text())
    rig = doc["rig"]
    assert rig["rpm_per_V"] == pytest.approx(60 * F1, rel=1e-14)
    assert rig["mm_per_gamma"] == pytest.approx(250.0, rel=1e-14)
    assert set(rig["sources"]) == {"R1", "M", "mu1", "R3", "R4"}
    for e, p in zip(doc["events"], rig["events"]):
        assert p["rpm"] == pytest.approx(60 * F1 * e["V"], rel=1e-14)
        assert p["deflection_mm"] == pytest.approx(250.0 * e["amplitude"], rel=1e-14)
    rows = list(csv.DictReader((out / "physical" / "curve.csv").open()))
    assert {"V", "rpm", "amplitude", "deflection_mm"} <= set(rows[0])
    for row in rows[:: max(1, len(rows) // 20)]:
        assert float(row["rpm"]) == pytest.approx(60 * F1 * float(row["V"]), rel=1e-14)
        assert float(row["deflection_mm"]) == pytest.approx(250.0 * float(row["amplitude"]), rel=1e-14)
    assert float(rows[0]["rpm"]) == pytest.approx(RPM[0], rel=1e-9)
    # the curve reads back as before (load_curve takes its own columns)
    back = fm.load_curve(out / "physical")
    assert [(e.type, e.V) for e in back.events] == [(e.type, e.V) for e in physical.events]


def test_cli_curve_with_a_rig_and_rpm(runs, auto_install, capsys):
    out, physical, _ = runs
    code = main(["--auto-dir", str(auto_install.root), "curve", "four_bar", "--rig", str(RIG), "--rpm",
                 f"{RPM[0]:g}:{RPM[1]:g}", "--out", str(out / "cli")])
    assert code == 0
    printed = capsys.readouterr().out
    assert "rpm" in printed
    assert (out / "cli" / "curve.png").stat().st_size > 0
    back = fm.load_curve(out / "cli")
    assert [(e.type, e.V) for e in back.events] == [(e.type, e.V) for e in physical.events]
    assert main(["curve", "four_bar", "--rpm", "100:200", "--out", str(out / "bad")]) == 2
    assert "--rpm gives crank speeds in rev/min, which need --rig FILE" in capsys.readouterr().err


def test_paper_rig_cascade_in_rpm_keeps_the_experiments_flips(auto_install, tmp_path):
    # studies/experiment.py's cascade of the 1 in crank through the general rig: the flips
    # the tutorial quotes (793.6 and 833.8 rpm of the period-1 orbit, 813.0 of the
    # period-2 one born at 833.8), to the 0.05 rpm of their printed digits.
    c = fm.cascade("slider_crank", rig=fm.paper_rig(1.0), rpm=(780.0, 860.0), levels=1, out=tmp_path / "c",
                   auto_dir=auto_install.root)
    rig = fm.model_rig("slider_crank", fm.paper_rig(1.0))
    flips = sorted((b.period, round(float(rig.rpm_from_V(e.V)), 1)) for b in c.branches for e in b.curve.events
                   if e.type == "PD")
    assert [p for p, _ in flips][:2] == [1, 1]
    assert [r for _, r in flips][:2] == pytest.approx([793.6, 833.8], abs=0.05)
    assert any(p == 2 and abs(r - 813.0) <= 0.05 for p, r in flips), flips
    assert json.loads((tmp_path / "c" / "events.json").read_text())["rig"]["rpm_per_V"] == pytest.approx(2280.0,
                                                                                                         rel=1e-12)


def test_boundaries_with_a_rig_take_r1_from_their_range(auto_install, tmp_path):
    b = fm.boundaries("slider_crank", rig=fm.paper_rig(0.5), R1=(0.03, 0.06), seeds=1, rpm=(900.0, 1300.0),
                      out=tmp_path / "b", workers=1, auto_dir=auto_install.root)
    assert b.seeds == (0.045,)
    for curve in b.curves:          # the seed and the curves added between the loci's crossings
        assert {k: v for k, v in curve.parameters.items() if k != "R1"} == {"M": 9.2, "mu1": 0.085, "F": 0.0}
        assert 0.03 <= curve.parameters["R1"] <= 0.06
    header = (tmp_path / "b" / "loci.csv").read_text().splitlines()[0].split(",")
    assert header.index("rpm") == header.index("V") + 1 and b.loci
    doc = json.loads(next((tmp_path / "b").glob("*/events.json")).read_text())
    assert any("crank.length not used: R1 is the map's range" in n for n in doc["rig"]["notes"])
