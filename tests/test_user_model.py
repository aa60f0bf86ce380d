"""A mechanism of the user's own, ``path/to/file.py:function`` (issue 12, part 4): loading,
the errors a user meets before AUTO runs, and the commands end to end."""
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from flexmech_auto.catalog import catalog_entry, model_name
from flexmech_auto.mechanisms.user import load_mechanism

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "my_crank_rocker.py"

ROCKER = '''
from flexmech_auto.mechanisms.parts import FlexibleLink, GroundPivot, RigidLink, parameter, single_loop


def build(n_modes=1):
    return single_loop(
        "my_rocker",
        [RigidLink("phi2", "R2", mass="M2"), FlexibleLink("phi3", modes=n_modes)],
        GroundPivot("R4"),
        [parameter("R1", 0.05, "crank length over follower length", lower=0.0),
         parameter("R2", 1.4, "coupler length over follower length", lower=0.0),
         parameter("M2", 0.5, "coupler mass over follower mass", lower=0.0),
         parameter("R4", 1.3, "pivot distance over follower length", lower=0.0)])
'''


def _flexmech(*args, cwd):
    return subprocess.run([sys.executable, "-m", "flexmech_auto", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


@pytest.fixture
def rocker_file(tmp_path):
    path = tmp_path / "my_linkage.py"
    path.write_text(ROCKER)
    return path


def test_user_crank_rocker_loads_as_a_model_with_its_options(rocker_file):
    mech = load_mechanism(rocker_file, "build", n_modes=2)
    assert mech.coordinate_names == ("gamma1", "gamma2", "phi2", "phi3")
    assert mech.parameter_names == ("R1", "V", "R2", "M2", "R4", "mu1")
    name = model_name(f"{rocker_file}:build", 2, None)
    assert name == f"{rocker_file.resolve()}:build@2mode"
    entry = catalog_entry(name)
    assert entry.kwargs == {"n_modes": 2} and entry.spec.name == "my_linkage_build_2mode"
    assert entry.homotopy == "R1" and entry.continuation == "V"


def test_user_model_cache_key_follows_the_file_content(rocker_file):
    before = catalog_entry(f"{rocker_file}:build").spec
    rocker_file.write_text(ROCKER.replace("0.05", "0.06"))
    after = catalog_entry(f"{rocker_file}:build").spec
    assert before.name == after.name and before.description != after.description   # the SHA-256 in it


@pytest.mark.parametrize("text, function, match", [
    (None, "build", "cannot read"),
    ("def build(:\n", "build", r"does not load: syntax error at line 1"),
    ("import no_such_module_xyz\n", "build", r"does not load: ModuleNotFoundError"),
    ("def other():\n    pass\n", "build", r"has no function 'build'; its functions: other"),
    ("def build():\n    return 42\n", "build", r"build\(\) must return a Mechanism .* got int"),
    ("def build():\n    raise RuntimeError('boom')\n", "build", r"build\(\) failed: RuntimeError: boom"),
    ("from flexmech_auto.mechanisms import slider_crank\nfrom dataclasses import replace\nimport sympy as sp\n"
     "def build():\n    m = slider_crank()\n    return replace(m, assembly_guess=(sp.S(0), m.assembly_guess[1]))\n",
     "build", r"the loop does not close at the rigid assembly at the default parameters \(residual 0.04"),
])
def test_user_model_that_cannot_be_used_gets_an_error_naming_the_file(tmp_path, text, function, match):
    path = tmp_path / "mine.py"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ValueError, match=match) as err:
        entry = catalog_entry(f"{path}:{function}")
        entry.build(**entry.kwargs)
    assert "mine.py" in str(err.value)


def test_user_model_without_the_asked_option_says_which_option(rocker_file):
    entry = catalog_entry(model_name(f"{rocker_file}:build", None, "exact"))
    with pytest.raises(ValueError, match=r"--kinematics needs a function that takes kinematics="):
        entry.build(**entry.kwargs)


def test_user_model_name_without_a_function_is_explained():
    with pytest.raises(ValueError, match=r"path/to/file.py:function"):
        catalog_entry("my_linkage.py:")


def test_user_crank_rocker_that_cannot_turn_is_refused_by_the_cli_before_auto(rocker_file, tmp_path):
    proc = _flexmech("curve", f"{rocker_file.name}:build", "--set", "R1=0.95", "--out", "x", cwd=tmp_path)
    assert proc.returncode == 2
    assert "flexmech: error: four-bar a1 = R1 = 0.95, a2 = R2 = 1.4" in proc.stderr
    assert "the crank cannot turn fully" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "x" / "raw").exists()


@pytest.mark.auto
def test_user_crank_rocker_runs_through_curve_and_generate_from_its_own_directory(rocker_file, tmp_path, auto_install):
    # The command, with the file named relative to the working directory.
    proc = _flexmech("curve", f"{rocker_file.name}:build", "--set", "R1=0.05", "--out", "mine", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "mine" / "events.json").read_text())
    assert doc["parameters"]["R1"] == 0.05 and doc["events"], doc["events"]
    assert "my_linkage.py:build" in doc["conventions"]
    assert (tmp_path / "mine" / "curve.png").is_file()
    proc = _flexmech("generate", f"{rocker_file.name}:build", "--root", "gen", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "gen" / "my_linkage_build" / "my_linkage_build.c").is_file()


@pytest.mark.auto
def test_example_crank_rocker_file_is_a_model_of_the_command_line(tmp_path, auto_install):
    # examples/my_crank_rocker.py:build, as the README shows it: two modes on the
    # follower, so the option reaches the user's function; its first fold is that of the
    # one-mode model within 1e-3 relative (measured 3e-5: the second mode, 16 times
    # stiffer, barely moves the primary resonance of the first).
    outs = {}
    for modes in ("1", "2"):
        proc = _flexmech("curve", f"{EXAMPLE}:build", "--set", "R1=0.16", "--modes", modes, "--V-max", "0.3",
                         "--amp-max", "0.25", "--out", f"m{modes}", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        outs[modes] = json.loads((tmp_path / f"m{modes}" / "events.json").read_text())
    folds = {m: [e["V"] for e in d["events"] if e["type"] == "LP"] for m, d in outs.items()}
    assert folds["1"] and folds["2"], folds
    assert abs(folds["2"][0] - folds["1"][0]) < 1e-3 * folds["1"][0], folds


def test_user_crank_rocker_that_cannot_turn_at_its_defaults_gets_the_grashof_reason(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text(ROCKER.replace('parameter("R1", 0.05', 'parameter("R1", 0.95'))
    entry = catalog_entry(f"{path}:build")
    with pytest.raises(ValueError, match=r"mine.py:build: the default parameters of my_rocker: four-bar a1 = R1 = "
                                         r"0.95.*the crank cannot turn fully"):
        entry.build(**entry.kwargs)


@pytest.mark.auto
def test_user_model_edited_between_two_calls_of_one_session_is_derived_anew(rocker_file, tmp_path, auto_install):
    from flexmech_auto.continuation.model import prepare_model

    name = f"{rocker_file}:build"
    first = prepare_model(name, auto_install, cache_dir=tmp_path / "cache")
    assert first.parameters.defaults["M2"] == 0.5
    rocker_file.write_text(ROCKER.replace('parameter("M2", 0.5', 'parameter("M2", 0.7'))
    second = prepare_model(name, auto_install, cache_dir=tmp_path / "cache")
    assert second.parameters.defaults["M2"] == 0.7 and second.content_hash != first.content_hash
    # each version's C has a path of its own: deriving the second did not overwrite the
    # first's file, which a process still building the first would then compile
    assert first.source != second.source
    assert hashlib.sha256(first.source.read_bytes()).hexdigest()[:16] == first.content_hash


@pytest.mark.auto
def test_example_crank_rocker_goes_through_boundaries_cascade_and_simulate(tmp_path, auto_install):
    # Every command takes the file's function as its model (issue 12, part 4).
    model = f"{EXAMPLE}:build"
    runs = {
        "boundaries": ["boundaries", model, "--R1", "0.12:0.2", "--seeds", "2", "--V-min", "0.2", "--V-max", "0.3",
                       "--amp-max", "0.25", "--out", "b"],
        "cascade": ["cascade", model, "--set", "R1=0.16", "--V-min", "0.55", "--V-max", "0.65", "--levels", "1",
                    "--amp-max", "0.25", "--out", "c"],
        "simulate": ["simulate", model, "--set", "R1=0.16", "--V", "0.22:0.26:0.02", "--turns", "40",
                     "--transient", "10", "--no-auto", "--out", "s"],
    }
    for what, args in runs.items():
        proc = _flexmech(*args, cwd=tmp_path)
        assert proc.returncode == 0, f"{what}: {proc.stderr}"
    cascade = json.loads((tmp_path / "c" / "cascade.json").read_text())
    assert [b["period"] for b in cascade["branches"]][:2] == [1, 2], cascade["branches"]
    assert (tmp_path / "b" / "loci.csv").is_file() and (tmp_path / "s" / "poincare.csv").is_file()
