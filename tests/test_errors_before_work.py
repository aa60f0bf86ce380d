"""Bad input is refused before any work starts, and a damaged result directory is named
(issue 22, item 6):

* `flexmech simulate` / `fm.simulate` check every argument (speeds, turns, transient,
  directions, workers, the curve directories, the model's parameters by its parameter
  table) before AUTO runs or anything is integrated: one line naming the argument and its
  valid range (a ValueError; the CLI prints ``flexmech: error: ...`` and exits 2).  The
  tests make AUTO's runner and the integrator fail if they are called at all, and check
  that the out directory was never made.
* the down sweep starts from a state of the motion, not from rest: from rest at V = 0.37
  the M = 9.2, R1 = 0.087 slider-crank runs away (the loop stops closing), so a down sweep
  from there had no bounded motion at its first speed where the up sweep was on the
  stable period-1 orbit; it now starts where a run-up from the up sweep's start arrives.
* `fm.load_curve` names the file and what is wrong (a ValueError, `ResultFileError`) for
  a missing or corrupt events.json, a missing or truncated curve.csv, a missing
  multipliers.csv, or one whose indices are no rows of curve.csv.
"""
import csv
import json

import numpy as np
import pytest

import flexmech_auto as fm
from flexmech_auto.analysis.resonance import Event, ResonanceCurve
from flexmech_auto.cli import main
from flexmech_auto.continuation.store import ResultFileError, load_curve, write_curve_outputs

RIG = ["--set", "M=9.2", "--set", "R1=0.087"]       # the README's M = 9.2 rig


class Ran(AssertionError):
    """Work started that the check should have prevented."""


@pytest.fixture
def no_work(monkeypatch):
    """AUTO's runner, the curve, the model build and the integrator all fail if called."""
    import flexmech_auto.api as api
    import flexmech_auto.continuation.model as model
    import flexmech_auto.continuation.run as run
    import flexmech_auto.simulation.sweep as sweep

    def refuse(what):
        def fail(*args, **kwargs):
            raise Ran(f"{what} was called before the input was checked")
        return fail

    monkeypatch.setattr(run, "run_auto", refuse("AUTO's runner"))
    monkeypatch.setattr(api, "compute_curve", refuse("the AUTO curve"))
    monkeypatch.setattr(sweep, "integrator_library", refuse("the integrator's build"))
    monkeypatch.setattr(sweep, "TurnIntegrator", refuse("the integrator"))
    real_prepare = model.prepare_model
    calls = []

    def counted(*args, **kwargs):
        calls.append(args)
        return real_prepare(*args, **kwargs)

    monkeypatch.setattr(model, "prepare_model", counted)
    return calls


def _refused(argv, capsys, out):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.startswith("flexmech: error: ") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    assert not out.exists(), "the out directory was made: work started"
    return err


# ---- flexmech simulate: every argument before any AUTO run or integration ------------

def test_slider_crank_simulate_refuses_transient_past_turns_before_any_auto_run(no_work, capsys, tmp_path):
    # the case: it ran AUTO's curve first and only then refused
    out = tmp_path / "sim"
    err = _refused(["simulate", "slider_crank", *RIG, "--V", "0.30:0.40:0.0005", "--transient", "20",
                    "--turns", "10", "--out", str(out)], capsys, out)
    assert "transient" in err and "0 <= transient < turns" in err and "turns = 10" in err and "20" in err
    assert no_work == [], "the model was prepared before a check that needs none"


@pytest.mark.parametrize("args, words", [
    (["--turns", "0"], ["turns", ">= 1", "got 0"]),
    (["--transient", "-1"], ["transient", "0 <= transient < turns", "-1"]),
    (["--transient", "300"], ["transient", "0 <= transient < turns", "turns = 300"]),
    (["--workers", "0"], ["workers", ">= 1", "got 0"]),
    (["--V", "0.3,nan"], ["V", "> 0", "finite"]),
    (["--V", "0.3,0"], ["--V", "> 0"]),
    (["--V", "0.40:0.30:0.01"], ["--V", "0 < a < b"]),
    (["--V", "0.30:0.40:0"], ["--V", "step > 0"]),
    (["--V", "0.1:1000:1e-6"], ["--V", "speeds, more than"]),
    (["--V", "0.37"], ["two or more", "--no-auto", "--curve"]),          # the overlay's curve needs a range
    (["--set", "V=0.35"], ["V", "--V", "sweeps"]),
    (["--modes", "0"], ["modes", "between 1 and 6"]),
])
def test_slider_crank_simulate_refuses_bad_arguments_in_one_line_before_any_work(args, words, no_work, capsys,
                                                                                 tmp_path):
    out = tmp_path / "sim"
    argv = ["simulate", "slider_crank", *RIG] + ([] if "--V" in args else ["--V", "0.36:0.37:0.0025"]) + args
    err = _refused(argv + ["--out", str(out)], capsys, out)
    assert all(w in err for w in words), err
    assert no_work == [], "the model was prepared before a check that needs none"


@pytest.mark.parametrize("setting, words", [
    ("R1=1.5", ["R1", "(0, 1)"]),
    ("M=-1", ["M", "(0, inf)"]),
    ("mu1=-0.1", ["mu1", "[0, inf)"]),
    ("omega=3", ["omega", "known parameters", "R1", "mu1"]),
])
def test_slider_crank_simulate_checks_its_parameters_by_the_models_table_before_any_auto_run(
        setting, words, no_work, capsys, tmp_path):
    out = tmp_path / "sim"
    err = _refused(["simulate", "slider_crank", "--set", setting, "--V", "0.36:0.37:0.0025", "--out", str(out)],
                   capsys, out)
    assert all(w in err for w in words), err


def test_slider_crank_simulate_refuses_a_curve_directory_that_does_not_exist_or_holds_no_results(
        no_work, capsys, tmp_path):
    out = tmp_path / "sim"
    base = ["simulate", "slider_crank", *RIG, "--V", "0.36:0.37:0.0025", "--out", str(out)]
    err = _refused(base + ["--curve", str(tmp_path / "nowhere")], capsys, out)
    assert "nowhere" in err and "does not exist" in err
    (tmp_path / "empty").mkdir()
    err = _refused(base + ["--curve", str(tmp_path / "empty")], capsys, out)
    assert "empty" in err and "holds no results" in err
    # a damaged curve directory: load_curve's line naming the file
    bad = _curve_dir(tmp_path / "bad")
    (bad / "events.json").write_text('{"model": "slider_crank", "events": [')
    err = _refused(base + ["--curve", str(bad)], capsys, out)
    assert str(bad / "events.json") in err and "not valid JSON" in err


def test_slider_crank_simulate_api_refuses_bad_arguments_before_any_work(no_work, tmp_path):
    out = tmp_path / "sim"
    cases = [
        (dict(V=[0.36, 0.37], turns=10, transient=20), ["transient", "0 <= transient < turns"]),
        (dict(V=[0.36, 0.37], turns=2.5), ["turns", "whole number"]),
        (dict(V=[0.36, 0.37], directions=("up", "sideways")), ["directions", "'up' and/or 'down'"]),
        (dict(V=[0.36, 0.37], directions=()), ["directions", "'up' and/or 'down'"]),
        (dict(V=[0.36, 0.37], workers=0), ["workers", ">= 1"]),
        (dict(V=[]), ["V", "> 0", "at least one"]),
        (dict(V=[0.36, -0.1]), ["V", "> 0"]),
        (dict(V="0.36"), ["V", "sequence of numbers"]),
        (dict(V=[0.36, 0.37], curves=[tmp_path / "nowhere"]), ["nowhere", "does not exist"]),
    ]
    for kwargs, words in cases:
        with pytest.raises(ValueError) as err:
            fm.simulate("slider_crank", M=9.2, R1=0.087, out=out, **kwargs)
        text = str(err.value)
        assert all(w in text for w in words) and "\n" not in text, (kwargs, text)
    with pytest.raises(ValueError, match=r"R1 .* \(0, 1\)"):
        fm.simulate("slider_crank", V=[0.36, 0.37], R1=2.0, out=out)
    assert not out.exists()


# ---- the down sweep starts from a state of the motion ------------------------------

@pytest.mark.auto
def test_slider_crank_from_rest_at_V_037_runs_away_where_the_up_sweeps_state_stays_bounded(auto_install):
    """Why the down sweep could not start from rest: at M = 9.2, R1 = 0.087, V = 0.37 rest
    (gamma = gamma' = 0, the rod straight: an assembled configuration) lies outside the
    basin of the stable period-1 orbit.  Its transient grows until the foreshortened rod
    no longer reaches (the loop cannot close, |gamma| ~ 0.6) within 100 turns; the state
    the up sweep arrives with from V = 0.3675 stays on the orbit."""
    from flexmech_auto.continuation.model import prepare_model
    from flexmech_auto.simulation import TurnIntegrator, integrator_library

    model = prepare_model("slider_crank", auto_install)
    lay = model.layout
    integ = TurnIntegrator(integrator_library(model, auto_install), lay)
    params = model.parameters.validate({"M": 9.2, "R1": 0.087})
    par = np.zeros(lay.npar)
    for k, v in params.items():
        par[lay.parameter_slot(k)] = v
    v_slot = lay.parameter_slot("V")
    par[v_slot] = 0.37
    y = np.zeros(2)
    status, _, _ = integ.turns(par, y, 100, record=False)
    assert status != 0, "rest at V = 0.37 should run away"
    par[v_slot] = 0.3675
    y = np.zeros(2)
    assert integ.turns(par, y, 300, record=False)[0] == 0
    par[v_slot] = 0.37
    status, points, _ = integ.turns(par, y, 300)
    assert status == 0 and np.max(np.abs(points[-1] - points[-2])) < 1e-9     # settled on period 1


@pytest.mark.auto
def test_slider_crank_down_sweep_has_bounded_motion_at_its_first_speed_on_the_up_sweeps_orbit(
        auto_install, capsys, tmp_path):
    """The issue's report: the down sweep from V = 0.37 said "no bounded motion" there,
    where the up sweep was on the stable period-1 orbit.  Now the down sweep starts where a
    run-up from the up sweep's start arrives: bounded, period 1, and its Poincare points
    at V = 0.37 are the up sweep's (the one stable orbit there; measured 1e-16).  Where
    two stable orbits coexist (below the fold at V = 0.3027) the two sweeps may be on
    different ones: the hysteresis the sweeps are there to show."""
    out = tmp_path / "sim"
    rc = main(["simulate", "slider_crank", *RIG, "--V", "0.3675,0.37", "--no-auto", "--out", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0
    assert "no bounded motion" not in printed, printed
    rows = list(csv.DictReader(open(out / "lyapunov.csv")))
    first_down = next(r for r in rows if r["direction"] == "down")
    assert float(first_down["V"]) == 0.37 and first_down["status"] == "0" and first_down["period"] == "1"
    points = {}
    for r in csv.DictReader(open(out / "poincare.csv")):
        if float(r["V"]) == 0.37:
            points.setdefault(r["direction"], []).append([float(r["gamma"]), float(r["gamma_d"])])
    up, down = np.array(points["up"]), np.array(points["down"])
    assert up.shape == down.shape == (200, 2)
    assert np.max(np.abs(up - down)) < 1e-9, np.max(np.abs(up - down))
    doc = json.loads((out / "simulation.json").read_text())
    assert doc["failed"] == {"up": [], "down": []}
    assert doc["start"]["up"] == "rest at V = 0.3675" and doc["start"]["down"].startswith("a run-up's state at V = 0.37")


@pytest.mark.auto
def test_slider_crank_down_sweep_alone_starts_from_the_run_up_too(auto_install):
    sim = fm.simulate("slider_crank", V=[0.3675, 0.37], directions="down", overlay=False, M=9.2, R1=0.087,
                      auto_dir=auto_install.root)
    down = sim.sweep("down")
    assert list(sim.sweeps) == ["down"] and down.V.tolist() == [0.37, 0.3675]
    assert down.status.tolist() == [0, 0] and down.period.tolist() == [1, 1]
    assert "run-up" in sim.starts["down"]


# ---- fm.load_curve: one line naming the file -----------------------------------------

def _curve_dir(out):
    """A small slider-crank curve directory as `flexmech curve` writes it (no AUTO run)."""
    n = 6
    V = np.linspace(0.7, 0.9, n)
    mult = [np.array([1.0, -0.5 + 0.3j, -0.5 - 0.3j, 0.2]) for _ in range(n)]
    curve = ResonanceCurve("slider_crank", {"R1": 0.04, "M": 2.0, "mu1": 0.085, "F": 0.0}, V,
                           0.02 + 0.01 * np.arange(n), np.ones(n, bool), np.ones(n, int), np.arange(1, n + 1),
                           mult, [])
    curve = curve.with_events([Event("LP", 0.8, 0.05, mult[3], 3, "sweep", label=4)])
    write_curve_outputs(curve, out)
    return out


def test_slider_crank_curve_directory_loads_back_as_written(tmp_path):
    c = fm.load_curve(_curve_dir(tmp_path / "c"))
    assert len(c.V) == 6 and [(e.type, e.V, e.index) for e in c.events] == [("LP", 0.8, 3)]
    assert c.data.multipliers[5].tolist() == [1.0, -0.5 + 0.3j, -0.5 - 0.3j, 0.2]
    assert c.V.tolist() == np.linspace(0.7, 0.9, 6).tolist() and c.data.point.tolist() == [1, 2, 3, 4, 5, 6]
    assert c.stable.dtype == bool and c.data.branch.dtype.kind == c.data.piece.dtype.kind == "i"


def _cut(path, keep):
    text = path.read_text()
    path.write_text(text[:keep] if isinstance(keep, int) else keep(text))


@pytest.mark.parametrize("damage, file, words", [
    (lambda d: _cut(d / "events.json", 100), "events.json", ["not valid JSON", "line"]),
    (lambda d: (d / "events.json").write_text("[1, 2]"), "events.json", ["not a curve's record"]),
    (lambda d: (d / "events.json").write_text('{"model": "slider_crank"}'), "events.json", ["no 'parameters'"]),
    (lambda d: _cut(d / "events.json", lambda t: t.replace('"type": "LP"', '"kind": "LP"')), "events.json",
     ["events[0]", "'type'"]),
    (lambda d: (d / "events.json").unlink(), "events.json", ["missing"]),
    (lambda d: (d / "curve.csv").unlink(), "curve.csv", ["missing"]),
    (lambda d: (d / "multipliers.csv").unlink(), "multipliers.csv", ["missing"]),
    (lambda d: _cut(d / "curve.csv", 0), "curve.csv", ["empty"]),
    # cut inside a row: the last row is short of fields
    (lambda d: _cut(d / "curve.csv", lambda t: t[:t.rstrip().rindex(",")] + "\n"), "curve.csv",
     ["line 7", "8 fields", "header has 9"]),
    # cut between rows: the multipliers of the lost rows point past its end
    (lambda d: _cut(d / "curve.csv", lambda t: "\n".join(t.splitlines()[:4]) + "\n"), "multipliers.csv",
     ["index 3", "curve.csv", "3 points", "cut short"]),
    (lambda d: _cut(d / "multipliers.csv", lambda t: t.replace("\n5,", "\n17,")), "multipliers.csv",
     ["index 17", "no point of curve.csv"]),
    (lambda d: _cut(d / "multipliers.csv", lambda t: t.replace("\n0,1,", "\n-1,1,", 1)), "multipliers.csv",
     ["index -1"]),
    (lambda d: _cut(d / "curve.csv", lambda t: t.replace("\n0.7,", "\nabc,", 1)), "curve.csv",
     ["line 2", "V = 'abc'", "not a number"]),
    (lambda d: _cut(d / "curve.csv", lambda t: t.replace("V,amplitude", "speed,amplitude", 1)), "curve.csv",
     ["no column V"]),
])
def test_slider_crank_load_curve_names_the_damaged_file_in_one_line(damage, file, words, tmp_path):
    d = _curve_dir(tmp_path / "c")
    damage(d)
    with pytest.raises(ValueError) as err:
        fm.load_curve(d)
    assert isinstance(err.value, ResultFileError) and err.value.path == d / file
    text = str(err.value)
    assert text.startswith(f"{d / file}: ") and "\n" not in text, text
    assert all(w in text for w in words), text


def test_load_curve_of_a_directory_that_does_not_exist_names_it(tmp_path):
    with pytest.raises(ResultFileError, match="does not exist") as err:
        load_curve(tmp_path / "nowhere")
    assert str(tmp_path / "nowhere") in str(err.value)
