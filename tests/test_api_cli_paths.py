"""The API and CLI paths no other test takes (issue 22, "Paths never exercised"):
`fm.cascade` and `fm.simulate` on small real cases, and ``--modes`` / ``--kinematics``
(``modes=`` / ``kinematics=``) on boundaries, cascade and simulate.

The case is the paper's Fig. 4 slider-crank, M = 2, mu1 = 0.085, R1 = 0.04, whose
period-1 curve flips at V = 1.0714 (paper section 4.1.1) into a stable period-2 orbit
(supercritical; tests/test_simulate_slider_crank.py), folds at V = 0.8034 and has one
stable orbit, of small amplitude, below V = 0.5252.  With the exact kinematics the fold
is at V = 0.7975 and the flip at V = 0.9227 (docs/method.rst's table).  Each AUTO call
runs on a narrow window (a few seconds each):

* cascade, V 1.04 .. 1.10, levels = 1: the period-1 curve, its flip, the period-2
  branch.  Measured: the flip at V = 1.071406; AUTO's PERIOD 2 pi on the curve and 4 pi
  on the branch; the branch's first orbit's two gamma multipliers multiply to 0.42040,
  the square of the flip orbit's 0.64840 (the monodromy over two turns is the square of
  the one-turn map's; over one turn their product would be 0.648);
* simulate at V = 0.40 and 0.45, 80 turns (60 dropped), both ways: the recorded points
  are AUTO's orbits' own Poincare points to 3e-9 (largest |multiplier| 0.766, so 60
  turns take the start's 4e-3 off to 4e-10); stated tolerance 1e-6, as in
  tests/test_simulate_slider_crank.py;
* ``--modes 2`` / ``--kinematics exact`` on each command, on a window without events
  (V 0.40 .. 0.45), checked by the model named in the files and by what only that model
  has: six Floquet multipliers and four states with two modes, the exact rod
  kinematics in the model's origin.
"""
from __future__ import annotations

import json
import math
import tempfile
import threading
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import flexmech_auto as fm  # noqa: E402
from flexmech_auto.analysis import stability  # noqa: E402
from flexmech_auto.cli import main  # noqa: E402
from flexmech_auto.fortfiles import read_fort8  # noqa: E402

VALUES = {"M": 2.0, "mu1": 0.085, "R1": 0.04}
SETS = ["--set", "M=2", "--set", "mu1=0.085", "--set", "R1=0.04"]
FLIP = 1.0714                 # paper section 4.1.1 (docs/getting-started.rst), to 4 decimals
EXACT_FOLD, EXACT_FLIP = 0.7975, 0.9227     # docs/method.rst, exact kinematics, R1 = 0.04
DECIMALS_4 = 5e-5             # half a unit of the 4th decimal the documented speeds are given to
SIM_TOL = 1e-6                # simulated Poincare points against AUTO's orbit
TWO_PI = 2.0 * math.pi
EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "my_crank_rocker.py"


@pytest.fixture(autouse=True)
def _plotting_joined():
    """The command's plotting warm-up thread (cli.commands.plotting_ahead), which a command
    that fails on its arguments starts and never joins, joined after each test: left
    drawing, it can abort the interpreter at its exit (SIGABRT, "terminate called without
    an active exception"; tests/test_user_model_errors.py)."""
    yield
    for thread in threading.enumerate():
        if thread.name == "flexmech-plotting":
            thread.join(timeout=60)


@pytest.fixture
def no_leftovers(tmp_path, monkeypatch):
    """An empty temporary directory for tempfile and an empty working directory: a call
    with ``out=None`` must leave both empty."""
    tmp, cwd = tmp_path / "tmp", tmp_path / "cwd"
    tmp.mkdir()
    cwd.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.chdir(cwd)
    yield tmp, cwd


def _periods(s_files) -> list[float]:
    """AUTO's PERIOD, PAR(11), of every orbit in these s-files."""
    return [float(sol.par[10]) for path in s_files for sol in read_fort8(path)]


def _gamma_pair_product(multipliers) -> complex:
    """The product of the two largest non-trivial multipliers (the rod's gamma, gamma';
    the third is the drive oscillator's exp(-2 T)): the determinant of the rod's
    monodromy matrix."""
    m = stability.nontrivial(multipliers)
    top = m[np.argsort(-np.abs(m))[:2]]
    return complex(top[0] * top[1])


def _same_event(a, b) -> bool:
    return (a.type, a.V, a.label, a.source) == (b.type, b.V, b.label, b.source)


# ---- fm.cascade --------------------------------------------------------------------

@pytest.mark.auto
def test_slider_crank_cascade_api_switches_at_the_flip_near_1_0714_to_a_branch_of_twice_the_period(
        auto_install, tmp_path):
    c = fm.cascade("slider_crank", V_min=1.04, V_max=1.10, levels=1, out=tmp_path / "c", workers=1,
                   auto_dir=auto_install.root, **VALUES)
    assert c.out == tmp_path / "c"
    assert [(b.number, b.period, b.parent) for b in c.branches] == [(0, 1, None), (1, 2, 0)]
    parent, doubled = c.branches
    assert parent.curve.model == "slider_crank" and parent.curve.parameters["R1"] == 0.04
    # its origin is the flip of the period-1 curve, AUTO's PD at -1, where the paper has it
    flips = parent.curve.events_of("PD")
    assert len(flips) == 1 and _same_event(doubled.origin, flips[0])
    assert abs(doubled.origin.V - FLIP) < DECIMALS_4, doubled.origin.V
    assert np.min(np.abs(np.asarray(doubled.origin.multipliers) + 1.0)) < 1e-4, doubled.origin.multipliers
    # AUTO's own PERIOD: 2 pi on every orbit of the curve, 4 pi on every orbit of the branch
    for branch, turns in ((parent, 1), (doubled, 2)):
        periods = _periods(p for k, p in branch.curve.raw.items() if k.startswith("s."))
        assert periods and np.allclose(periods, turns * TWO_PI, rtol=0, atol=1e-8), (branch.number, periods)
    # supercritical: the stable period-2 branch lies past the flip, where period 1 is unstable
    assert np.all(doubled.curve.V > doubled.origin.V) and np.all(doubled.curve.stable)
    assert not np.any(parent.curve.stable[parent.curve.V > doubled.origin.V + 1e-3])
    # and the files say the same
    doc = json.loads((tmp_path / "c" / "cascade.json").read_text())
    assert [(b["period"], b["parent"], b["from_flip_V"]) for b in doc["branches"]] == \
        [(1, None, None), (2, 0, doubled.origin.V)]
    assert (tmp_path / "c" / doc["branches"][1]["dir"] / "events.json").is_file()


@pytest.mark.auto
def test_slider_crank_cascade_api_with_out_none_keeps_the_branches_in_memory_and_leaves_no_files(
        auto_install, no_leftovers):
    tmp, cwd = no_leftovers
    c = fm.cascade("slider_crank", V_min=1.04, V_max=1.10, levels=1, out=None, workers=1,
                   auto_dir=auto_install.root, **VALUES)
    assert sorted(tmp.iterdir()) == [] and sorted(cwd.iterdir()) == []
    assert c.out is None and all(b.out is None and b.curve.raw == {} for b in c.branches)
    assert [b.period for b in c.branches] == [1, 2]
    parent, doubled = c.branches
    assert len(doubled.curve.V) > 2 and doubled.curve.multipliers[0].size == 4
    # the branch's first orbit, just past the flip, is the flip orbit run twice: the rod's
    # monodromy over its two turns is the square of the one-turn map's, so the product of
    # its two gamma multipliers is the square of the flip orbit's (measured 7e-5 apart)
    at_flip = _gamma_pair_product(doubled.origin.multipliers)
    first = _gamma_pair_product(doubled.curve.multipliers[0])
    assert abs(first - at_flip**2) < 2e-3 * abs(at_flip**2), (first, at_flip)
    assert abs(first - at_flip) > 0.1, "a period-1 orbit would have the flip orbit's own product"


# ---- fm.simulate -------------------------------------------------------------------

@pytest.mark.auto
def test_slider_crank_simulate_api_with_out_none_lands_on_autos_stable_orbits_and_leaves_no_files(
        auto_install, no_leftovers):
    tmp, cwd = no_leftovers
    speeds = [0.40, 0.45]
    sim = fm.simulate("slider_crank", V=speeds, turns=80, transient=60, out=None, workers=1,
                      auto_dir=auto_install.root, **VALUES)
    assert sorted(tmp.iterdir()) == [] and sorted(cwd.iterdir()) == []
    assert sim.model == "slider_crank" and sim.state == ("gamma", "gamma_d")
    assert sorted(sim.sweeps) == ["down", "up"] and sim.turns == 80 and sim.transient == 60
    for V in speeds:
        # AUTO's curve over the speeds (computed into the temporary directory) has an
        # orbit at each end of the range: the homotopy's at V_min, the sweep's stop at V_max
        orbit = min(sim.auto, key=lambda o: abs(o.V - V))
        assert abs(orbit.V - V) < 1e-5, (V, orbit.V)
        assert orbit.turns == 1 and orbit.stable and orbit.max_multiplier < 0.8, orbit
        target = orbit.points[0]
        assert np.linalg.norm(target) > 1e3 * SIM_TOL      # rest is not AUTO's orbit
        for direction, sweep in sim.sweeps.items():
            k = int(np.flatnonzero(np.isclose(sweep.V, V))[0])
            assert sweep.status[k] == 0 and sweep.period[k] == 1, (direction, V)
            off = np.max(np.abs(sweep.points[k] - target))
            assert off < SIM_TOL, (direction, V, off)
            assert sweep.lyapunov[k] < 0, (direction, V)


# ---- modes= and kinematics= through the API ------------------------------------------

@pytest.mark.auto
def test_slider_crank_boundaries_api_with_exact_kinematics_follows_the_exact_fold_at_0_7975(auto_install):
    b = fm.boundaries("slider_crank", kinematics="exact", R1=(0.035, 0.045), seed_R1=[0.04], V_min=0.78, V_max=0.82,
                      fill=False, workers=1, auto_dir=auto_install.root, M=2, mu1=0.085)
    assert b.out is None and b.fills == () and [c.model for c in b.curves] == ["slider_crank_exact"]
    folds = b.curves[0].data.events_of("LP")
    assert len(folds) == 1 and abs(folds[0].V - EXACT_FOLD) < DECIMALS_4, folds   # simplified: 0.8034
    (locus,) = b.loci
    order = np.argsort(locus.p)
    assert locus.type == "LP" and locus.p.min() < 0.036 and locus.p.max() > 0.044
    assert abs(np.interp(0.04, locus.p[order], locus.V[order]) - EXACT_FOLD) < DECIMALS_4


@pytest.mark.auto
def test_slider_crank_cascade_api_with_exact_kinematics_doubles_at_the_exact_flip_0_9227(auto_install, tmp_path):
    c = fm.cascade("slider_crank", kinematics="exact", V_min=0.90, V_max=0.95, levels=1, out=tmp_path / "c",
                   workers=1, auto_dir=auto_install.root, **VALUES)
    assert [(b.period, b.curve.model) for b in c.branches] == [(1, "slider_crank_exact"), (2, "slider_crank_exact")]
    origin = c.branches[1].origin
    assert origin.type == "PD" and abs(origin.V - EXACT_FLIP) < DECIMALS_4, origin.V    # simplified: 1.0714
    periods = _periods(p for k, p in c.branches[1].curve.raw.items() if k.startswith("s."))
    assert periods and np.allclose(periods, 2 * TWO_PI, rtol=0, atol=1e-8), periods
    doc = json.loads((tmp_path / "c" / "period1" / "events.json").read_text())
    assert doc["model"] == "slider_crank_exact" and "kinematics='exact'" in doc["origin"]


@pytest.mark.auto
def test_slider_crank_simulate_api_with_two_modes_integrates_both_modes(auto_install):
    sim = fm.simulate("slider_crank", modes=2, V=[0.40, 0.45], turns=20, transient=5, overlay=False, out=None,
                      workers=1, auto_dir=auto_install.root, **VALUES)
    assert sim.model == "slider_crank_2mode" and sim.auto == []
    assert sim.state == ("gamma1", "gamma2", "gamma1_d", "gamma2_d")
    for sweep in sim.sweeps.values():
        assert sweep.points.shape == (2, 15, 4) and np.all(sweep.status == 0)
        # the second mode moves too (forced through the coupling), far less than the first
        g1, g2 = np.abs(sweep.points[..., 0]).max(), np.abs(sweep.points[..., 1]).max()
        assert 0 < g2 < 0.1 * g1, (g1, g2)


@pytest.mark.parametrize("call, words", [
    (lambda out: fm.cascade("slider_crank", modes=0, out=out, **VALUES), ["modes", "between 1 and 6", "0"]),
    (lambda out: fm.cascade("slider_crank", kinematics="rigid", out=out, **VALUES), ["kinematics", "'rigid'"]),
    (lambda out: fm.simulate("slider_crank", modes=7, V=[0.4], out=out, **VALUES), ["modes", "between 1 and 6", "7"]),
    (lambda out: fm.simulate("slider_crank", kinematics="rigid", V=[0.4], out=out, **VALUES),
     ["kinematics", "'rigid'"]),
    (lambda out: fm.boundaries("slider_crank", modes=0, out=out, M=2), ["modes", "between 1 and 6"]),
    (lambda out: fm.boundaries("slider_crank", kinematics="rigid", out=out, M=2), ["kinematics", "'rigid'"]),
])
def test_api_refuses_a_bad_modes_or_kinematics_value_before_any_work(call, words, tmp_path):
    with pytest.raises(ValueError) as err:
        call(tmp_path / "out")
    assert all(w in str(err.value) for w in words), str(err.value)
    assert not (tmp_path / "out").exists()


@pytest.mark.auto
def test_api_refuses_an_unknown_kinematics_for_a_user_model_before_any_work(auto_install, tmp_path):
    # the catalog models refuse it (above); the argparse choices keep it off the command line
    with pytest.raises(ValueError, match="kinematics"):
        fm.simulate(f"{EXAMPLE}:build", kinematics="rigid", V=[0.2], turns=2, transient=0, overlay=False,
                    out=tmp_path / "out", auto_dir=auto_install.root)
    assert not (tmp_path / "out").exists()


# ---- --modes and --kinematics on the command line --------------------------------------

CLI_WINDOW = ["--V-min", "0.40", "--V-max", "0.45"]     # no event of any of these models
CLI_RUNS = {
    "boundaries": (["boundaries", "slider_crank", "--set", "M=2", "--set", "mu1=0.085", "--R1", "0.035:0.045",
                    "--seed-R1", "0.04", *CLI_WINDOW], "R1_0.04"),
    "cascade": (["cascade", "slider_crank", *SETS, *CLI_WINDOW, "--levels", "1"], "period1"),
    "simulate": (["simulate", "slider_crank", *SETS, "--V", "0.40,0.45", "--turns", "20", "--transient", "5",
                  "--no-auto"], None),
}
CLI_OPTIONS = {
    "modes": (["--modes", "2"], "slider_crank_2mode", "n_modes=2, kinematics='simplified'"),
    "kinematics": (["--kinematics", "exact"], "slider_crank_exact", "n_modes=1, kinematics='exact'"),
}


@pytest.mark.auto
@pytest.mark.parametrize("option", sorted(CLI_OPTIONS))
@pytest.mark.parametrize("command", sorted(CLI_RUNS))
def test_cli_modes_and_kinematics_options_reach_the_model_they_name(command, option, auto_install, tmp_path, capsys):
    args, curve_dir = CLI_RUNS[command]
    flag, model, origin = CLI_OPTIONS[option]
    out = tmp_path / "o"
    rc = main(["--auto-dir", str(auto_install.root), *args, *flag, "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    n_modes = 2 if option == "modes" else 1
    if command == "simulate":
        doc = json.loads((out / "simulation.json").read_text())
        assert doc["model"] == model
        assert len(doc["state"]) == 2 * n_modes
        header = (out / "poincare.csv").read_text().splitlines()[0].split(",")
        assert header[3:] == doc["state"]
        return
    doc = json.loads((out / curve_dir / "events.json").read_text())
    assert doc["model"] == model and origin in doc["origin"], (doc["model"], doc["origin"])
    curve = fm.load_curve(out / curve_dir)
    # AUTO's own multipliers: gamma and gamma' of each mode, and the drive's two
    assert curve.model == model and {len(m) for m in curve.data.multipliers} == {2 * n_modes + 2}
    assert len(curve.V) > 2 and curve.V.min() <= 0.4 + 1e-9 and curve.V.max() >= 0.45 - 1e-6


@pytest.mark.parametrize("command", sorted(CLI_RUNS))
@pytest.mark.parametrize("flag, words", [
    (["--modes", "0"], ["modes", "between 1 and 6", "got 0"]),
    (["--modes", "7"], ["modes", "between 1 and 6", "got 7"]),
])
def test_cli_refuses_a_bad_modes_value_in_one_line_before_work(command, flag, words, capsys, tmp_path):
    args, _ = CLI_RUNS[command]
    rc = main([*args, *flag, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("flexmech: error:") and len(err.strip().splitlines()) == 1, err
    assert all(w in err for w in words), err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", sorted(CLI_RUNS))
def test_cli_refuses_an_unknown_kinematics_before_work(command, capsys, tmp_path):
    args, _ = CLI_RUNS[command]
    with pytest.raises(SystemExit) as stop:
        main([*args, "--kinematics", "rigid", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert stop.value.code == 2
    assert f"flexmech {command}: error: argument --kinematics: invalid choice: 'rigid'" in err, err
    assert not (tmp_path / "o").exists()
