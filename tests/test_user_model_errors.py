"""A mechanism of the user's own that cannot be used, through the command line (issue 22,
item 4): ``python -m flexmech_auto curve FILE.py:function ...`` exits 2 with one line
``flexmech: error: ...`` on stderr, naming the file and the part or parameter at fault,
before any AUTO run (no ``raw/`` in ``--out``).  docs/own-mechanism.rst, "What goes
wrong, and what it says", lists these messages; they come from
flexmech_auto/mechanisms/user.py (the name's options, the load, the rigid assembly),
parts.py (a part naming no parameter), base.py (duplicate coordinates) and
parameters.py (Grashof's conditions).

The user's file is written here into the test's directory and named relative to it, as
a user types it; the messages name it by its absolute path.
"""
from __future__ import annotations

import re
import signal
import subprocess
import sys

import pytest

MINE = '''
from dataclasses import replace

import sympy as sp

from flexmech_auto.mechanisms.parts import FlexibleLink, GroundPivot, RigidLink, Slider, parameter, single_loop


def build(n_modes=1):
    """A slider-crank with a flexible rod: the one that works."""
    return single_loop("rod", [FlexibleLink("phi", modes=n_modes)], Slider(mass="M"),
                       [parameter("M", 2.0, "slider mass over rod mass", lower=0.0)])


def unknown_mass():
    """The slider's mass names Ms, which is not in the parameter list."""
    return single_loop("rod", [FlexibleLink("phi")], Slider(mass="Ms"), [])


def two_gammas():
    """Two flexible links whose modes are both called gamma (the default)."""
    return single_loop("rocker", [FlexibleLink("phi2"), FlexibleLink("phi3", length="R3")], GroundPivot("R4"),
                       [parameter("R3", 0.7, "rocker length", lower=0.0),
                        parameter("R4", 0.9, "pivot distance", lower=0.0)])


def divided_guess():
    """A hand-written rigid assembly with R1 in the wrong place: the rod's angle is
    -asin(R1 sin u), written -asin(sin u / R1), which has no real value once
    |sin u| > R1."""
    m = build()
    u, R1 = m.time, m.parameter("R1").symbol
    return replace(m, assembly_guess=(-sp.asin(sp.sin(u) / R1), m.assembly_guess[1]))


def far_pivot():
    """docs/own-mechanism.rst's loop that does not close: the rocker's pivot 3 L away,
    out of reach of a coupler of 1 and a rocker of 0.7."""
    return single_loop("far", [FlexibleLink("phi2"), RigidLink("phi3", "R3")], GroundPivot("R4"),
                       [parameter("R3", 0.7, "rocker length", lower=0.0),
                        parameter("R4", 3.0, "pivot distance", lower=0.0)])


def rocker(R1=0.16):
    """examples/my_crank_rocker.py's linkage: crank R1, rigid coupler 1.2, flexible
    follower 1 (the reference link), pivots 1.12 apart."""
    return single_loop(
        "my_rocker",
        [RigidLink("phi2", "R2", mass="M2"), FlexibleLink("phi3")],
        GroundPivot("R4"),
        [parameter("R1", R1, "crank length over follower length", lower=0.0),
         parameter("R2", 1.2, "coupler length over follower length", lower=0.0),
         parameter("M2", 1.2, "coupler mass over follower mass", lower=0.0),
         parameter("R4", 1.12, "pivot distance over follower length", lower=0.0)])


def long_crank():
    """The same linkage with a crank longer than its follower at the defaults."""
    return rocker(R1=1.05)
'''


@pytest.fixture
def mine(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text(MINE)
    return path


# The one line a C++ runtime writes when the process aborts (SIGABRT) at its exit: seen on
# about 1 in 30 of these error exits on a loaded machine while the plotting warm-up thread
# (flexmech_auto.cli.commands.plotting_ahead) was left running; `cli.main` now joins it
# on every way out, and an abort fails the test.
ABORT = "terminate called without an active exception"


class Refused:
    """One ``flexmech curve`` call: its exit code, its error line and its --out."""

    def __init__(self, proc, out):
        self.proc, self.out = proc, out
        err = proc.stderr
        assert "Traceback" not in err, err
        lines = err.strip().splitlines()
        assert lines and lines[0].startswith("flexmech: error: "), err
        self.line = lines[0]
        self.aborted = proc.returncode == -signal.SIGABRT and lines[1:] == [ABORT]
        assert self.aborted or len(lines) == 1, err

    def exits_2_before_auto(self):
        """No AUTO run started, no abort at exit, and the exit status is 2."""
        assert not (self.out / "raw").exists()
        assert not self.aborted, f"the error exit aborted (SIGABRT, '{ABORT}')"
        assert self.proc.returncode == 2, (self.proc.returncode, self.proc.stderr)


def _curve(model: str, *args: str, cwd) -> Refused:
    """``python -m flexmech_auto curve MODEL ... --out x`` in `cwd`."""
    proc = subprocess.run([sys.executable, "-m", "flexmech_auto", "curve", model, *args, "--out", "x"], cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    return Refused(proc, cwd / "x")


@pytest.mark.parametrize("options", ["@foo", "@2mode@foo"])
def test_user_model_with_an_unknown_option_is_refused_by_the_cli_before_auto(mine, tmp_path, options):
    r = _curve(f"mine.py:build{options}", cwd=tmp_path)
    assert r.line == f"flexmech: error: model 'mine.py:build{options}': unknown option @foo (@Nmode, @exact)"
    r.exits_2_before_auto()


def test_user_model_with_two_links_naming_their_modes_alike_is_refused_for_duplicate_coordinates_before_auto(
        mine, tmp_path):
    r = _curve("mine.py:two_gammas", cwd=tmp_path)
    assert f"{mine.resolve()}:two_gammas: two_gammas() failed: ValueError:" in r.line, r.line
    assert "duplicate coordinate names in ('gamma', 'gamma', 'phi2', 'phi3')" in r.line, r.line
    r.exits_2_before_auto()


def test_user_model_whose_rigid_assembly_has_no_real_value_is_refused_for_its_infinite_residual_before_auto(
        mine, tmp_path):
    r = _curve("mine.py:divided_guess", cwd=tmp_path)
    assert f"{mine.resolve()}:divided_guess: the loop does not close at the rigid assembly at the default " \
           "parameters (residual inf at crank angle" in r.line, r.line
    # the first angle of the check's 24 where |sin u| > R1 = 0.04: 2 pi / 24
    assert "crank angle 0.262 rad; allowed 1e-09" in r.line and "check the assembly_guess" in r.line, r.line
    r.exits_2_before_auto()


def test_user_model_whose_slider_mass_names_no_parameter_is_refused_naming_the_part_before_auto(mine, tmp_path):
    r = _curve("mine.py:unknown_mass", cwd=tmp_path)
    assert f"{mine.resolve()}:unknown_mass: unknown_mass() failed: ValueError: mechanism rod:" in r.line, r.line
    assert "the slider's mass 'Ms' names Ms, which is no parameter; parameters: R1, V, mu1" in r.line, r.line
    r.exits_2_before_auto()


def test_user_crank_rocker_whose_crank_is_not_the_shortest_link_at_its_defaults_is_refused_before_auto(
        mine, tmp_path):
    r = _curve("mine.py:long_crank", cwd=tmp_path)
    assert f"{mine.resolve()}:long_crank: the default parameters of my_rocker: four-bar a1 = R1 = 1.05, " \
           "a2 = R2 = 1.2, a3 = 1, a4 = R4 = 1.12 (lengths / L)" in r.line, r.line
    assert "the crank cannot turn fully: a Grashof crank-rocker needs the crank a1 to be the shortest link, " \
           "but a3 = 1 < a1 = 1.05" in r.line, r.line
    r.exits_2_before_auto()


def test_user_crank_rocker_set_to_a_crank_longer_than_its_follower_is_refused_before_auto(mine, tmp_path):
    # A value given with --set: the geometry check names R1 and the links (the model's
    # equations are derived first, so this one costs the derivation, ~3 s cold).
    r = _curve("mine.py:rocker", "--set", "R1=1.05", cwd=tmp_path)
    assert r.line == ("flexmech: error: four-bar a1 = R1 = 1.05, a2 = R2 = 1.2, a3 = 1, a4 = R4 = 1.12 (lengths / L): "
                    "the crank cannot turn fully: a Grashof crank-rocker needs the crank a1 to be the shortest link, "
                    "but a3 = 1 < a1 = 1.05"), r.line
    r.exits_2_before_auto()


def test_user_model_whose_pivot_is_out_of_reach_is_refused_by_the_geometry_check_before_auto(mine, tmp_path):
    # docs/own-mechanism.rst shows this loop as "residual inf" at the rigid assembly; the
    # default parameters' geometry check meets it first and says which link is too long.
    r = _curve("mine.py:far_pivot", cwd=tmp_path)
    assert f"{mine.resolve()}:far_pivot: the default parameters of far: four-bar a1 = R1 = 0.04, L = 1, " \
           "a3 = R3 = 0.7, a4 = R4 = 3 (lengths / L)" in r.line, r.line
    assert "the linkage cannot assemble at any crank angle: the longest link a4 = 3 is not shorter than the sum of " \
           "the other three" in r.line, r.line
    r.exits_2_before_auto()


@pytest.mark.parametrize("modes", ["0", "-1"])
def test_user_model_with_a_bad_modes_value_is_refused_naming_the_option_before_auto(mine, tmp_path, modes):
    # a catalog model says "the number of modes must be an integer between 1 and 6, got 0"
    r = _curve("mine.py:build", "--modes", modes, cwd=tmp_path)
    assert re.search(r"\bmodes\b", r.line), r.line
    r.exits_2_before_auto()
