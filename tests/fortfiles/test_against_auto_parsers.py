"""Our readers against AUTO's own: python/auto/parseB.py, parseS.py, parseD.py, parseC.py.

AUTO-07p v0.9.3's parsers run in the helper venv build/auto-ref-venv (``make ref-venv``:
the same Python as the tests, a current numpy; `make test` names it in
FLEXMECH_AUTO_REF_PYTHON) in one subprocess, which dumps what they read as JSON (floats as
repr: exact).  They were written for numpy < 1.24: tests/auto_reference/auto_numpy_compat.py,
loaded first in that subprocess only, gives them back what they use of numpy 1.23 (the
alias numpy.bool, `array == []` answering False).  With numpy 1.23.5 and with numpy 2.5
(Python 3.11, 3.12, 3.13) they read every input below the same, to the last bit.
A reference that cannot run (no reference venv, no numpy in it, AUTO's python/ missing,
the parsers failing) fails the tests that need it, saying how to build it;
FLEXMECH_SKIP_AUTO_REFERENCE=1 skips them instead (with that reason).

Inputs: the output of eleven demos run with our runner (see conftest.DEMO_STAGES:
equilibria, periodic orbits, BVPs, a parabolic PDE, HomCont; folds, Hopf, branch points
with switching, period doubling, torus, user points) and every constants file of AUTO's
demos.

Compared: for fort.7 every branch's BR, column names, PT, TY, LAB and every value; for
fort.8 every header field, mesh, state, free-parameter index, direction and parameter;
for fort.9 every point's branch, point, label and eigenvalues/multipliers; for constants
every key and value.  Numbers agree to 1e-12 relative (in practice: bit for bit).
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.fortfiles import read_constants, read_fort7, read_fort8, read_fort9

from .conftest import ROOT, STAGE_NAMES

pytestmark = pytest.mark.auto

REF_PYTHON = Path(os.environ.get("FLEXMECH_AUTO_REF_PYTHON") or ROOT / "build" / "auto-ref-venv" / "bin" / "python")
COMPAT_DIR = ROOT / "tests" / "auto_reference"    # auto_numpy_compat.py
SKIP_VARIABLE = "FLEXMECH_SKIP_AUTO_REFERENCE"
RTOL = 1e-12  # relative agreement required between our numbers and AUTO's parsers'

# Runs inside the reference venv: reads a job list, writes what AUTO's parsers return.
DUMPER = r'''
import json, platform, re, sys
import auto_numpy_compat                    # before any of AUTO's modules
auto_numpy_compat.install()
import numpy
from auto import parseB, parseC, parseD, parseS

def fort7(path):
    out = []
    for br in parseB.parseBR(path):
        # parse the branch first: on a lazily parsed branch, parseB's point["PT"] is None
        data = br.coordarray.T.tolist()
        points = [br.getIndex(i) for i in range(len(br))]
        out.append({"BR": br["BR"], "columns": [c.strip() for c in br.coordnames],
                    "PT": [p["PT"] for p in points], "TY": [p["TY number"] for p in points],
                    "LAB": [p["LAB"] for p in points], "data": data})
    return out

def fort8(path):
    headers = [s["header"] for s in parseS.fileS(path).solutions]
    out = []
    for header, s in zip(headers, parseS.parseS(path)):
        t = s.indepvararray.tolist()  # reads the solution
        d = {"header": header, "t": t, "u": s.coordarray.T.tolist(), "par": s.PAR.coordarray.tolist()}
        if "Active ICP" in s.data:
            d["icp"] = list(s.data["Active ICP"])
            d["rldot"] = list(map(float, s.data["rldot"]))
            d["udot"] = s.data["udotps"].coordarray.T.tolist()
        out.append(d)
    return out

SUMMARY = re.compile(r"^\s*BR\s+PT\s+TY\s+LAB", re.M)

def fort9(path):
    d = parseD.parseD(path)
    out = []
    line = 1
    for i in range(len(d)):
        item = d[i]
        n_lines = item["Text"].count("\n")
        out.append({"branch": item["Branch number"], "point": item["Point number"], "label": item["Label"],
                    "eigenvalues": item["Eigenvalues"], "multipliers": item["Multipliers"],
                    "first_line": line, "n_lines": n_lines, "summary": bool(SUMMARY.search(item["Text"]))})
        line += n_lines
    return out

def constants(path):
    c = parseC.parseC(path)
    return {k: v for k, v in c.items() if v is not None and k != "new"}

jobs = json.load(open(sys.argv[1]))
result = {}
for kind, path in jobs:
    try:
        result[path] = {"ok": {"b": fort7, "s": fort8, "d": fort9, "c": constants}[kind](path)}
    except Exception as err:  # reported per file by the test
        result[path] = {"error": repr(err)}
result = {"files": result, "python": platform.python_version(), "numpy": numpy.__version__,
          "compat": auto_numpy_compat.APPLIED}
with open(sys.argv[2], "w") as f:
    json.dump(result, f)
'''

HOW_TO_BUILD = (f"build it with `make ref-venv` (or run the tests with `make test`), or point "
                f"FLEXMECH_AUTO_REF_PYTHON at a Python with numpy; {SKIP_VARIABLE}=1 skips these comparisons")


def _cannot_run(why: str):
    """A reference that cannot run fails the test, unless the skip is asked for."""
    if os.environ.get(SKIP_VARIABLE, "") not in ("", "0"):
        pytest.skip(f"comparisons with AUTO's own parsers skipped ({SKIP_VARIABLE} is set): {why}")
    pytest.fail(f"AUTO's own parsers (the reference) cannot run: {why}; {HOW_TO_BUILD}", pytrace=False)


@pytest.fixture(scope="module")
def reference(demo_runs, auto_install_for_demos, tmp_path_factory):
    """What AUTO's parsers read from every demo output file and constants file."""
    if not REF_PYTHON.is_file():
        _cannot_run(f"no reference Python at {REF_PYTHON}")
    probe = subprocess.run([str(REF_PYTHON), "-c", "import numpy"], capture_output=True, text=True)
    if probe.returncode != 0:
        _cannot_run(f"{REF_PYTHON} cannot import numpy: {probe.stderr.strip().splitlines()[-1:]}")
    python_dir = auto_install_for_demos.python_dir
    if not (python_dir / "auto" / "parseS.py").is_file():
        _cannot_run(f"AUTO's python parsers are missing in {python_dir}")
    jobs = []
    for run in demo_runs.values():
        jobs += [("b", str(run.b)), ("s", str(run.s)), ("d", str(run.d)), ("c", str(run.c))]
    jobs += [("c", str(p)) for p in _demo_constants_files(auto_install_for_demos)]
    work = tmp_path_factory.mktemp("reference")
    (work / "dump.py").write_text(DUMPER)
    (work / "jobs.json").write_text(json.dumps(jobs))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(COMPAT_DIR), str(python_dir)]))
    proc = subprocess.run([str(REF_PYTHON), str(work / "dump.py"), str(work / "jobs.json"), str(work / "out.json")],
                          capture_output=True, text=True, env=env, timeout=300)
    if proc.returncode != 0:
        _cannot_run(f"AUTO's parsers failed in {REF_PYTHON}:\n{proc.stdout}{proc.stderr}")
    out = json.loads((work / "out.json").read_text())
    print(f"\nreference: AUTO's parsers on Python {out['python']}, numpy {out['numpy']} ({REF_PYTHON}); "
          f"numpy 1.23 behaviour given back: {', '.join(out['compat']) or 'none needed'}")
    return out["files"]


def _demo_constants_files(install) -> list[Path]:
    return sorted(p for p in (install.root / "demos").glob("*/c.*") if p.is_file())


def _ref(reference, path) -> object:
    entry = reference[str(path)]
    if "error" in entry:
        pytest.fail(f"AUTO's parser could not read {path}: {entry['error']}")
    return entry["ok"]


def assert_numbers_equal(ours, theirs, what: str) -> None:
    """Same shape, same NaN positions, values within RTOL (relative)."""
    ours = np.asarray(ours, dtype=float)
    theirs = np.asarray(theirs, dtype=float)
    assert ours.shape == theirs.shape, f"{what}: shape {ours.shape} != AUTO's {theirs.shape}"
    np.testing.assert_allclose(ours, theirs, rtol=RTOL, atol=0, equal_nan=True, err_msg=what)


@pytest.mark.parametrize("stage", STAGE_NAMES)
def test_fort7_every_branch_and_value_equals_parseB(demo_runs, reference, stage):
    run = demo_runs[stage]
    ours = read_fort7(run.b)
    theirs = _ref(reference, run.b)
    assert len(ours) == len(theirs), f"{run.b}: {len(ours)} branches, parseB {len(theirs)}"
    for k, (b, ref) in enumerate(zip(ours, theirs)):
        what = f"{run.b} branch {k} (BR {b.number})"
        assert b.number == ref["BR"], what
        assert list(b.columns) == ref["columns"], what
        assert b.pt.tolist() == ref["PT"], what
        assert b.ty.tolist() == ref["TY"], what
        assert b.lab.tolist() == ref["LAB"], what
        assert_numbers_equal(b.data, ref["data"], what)


@pytest.mark.parametrize("stage", STAGE_NAMES)
def test_fort8_every_solution_field_equals_parseS(demo_runs, reference, stage):
    run = demo_runs[stage]
    ours = read_fort8(run.s, allow_empty=True)
    theirs = _ref(reference, run.s)
    assert len(ours) == len(theirs) > 0, f"{run.s}: {len(ours)} solutions, parseS {len(theirs)}"
    for sol, ref in zip(ours, theirs):
        what = f"{run.s} LAB {sol.label}"
        assert list(sol.header) == ref["header"], what
        assert_numbers_equal(sol.t, ref["t"], what + " t")
        assert_numbers_equal(sol.u, ref["u"], what + " u")
        assert_numbers_equal(sol.par, ref["par"], what + " PAR")
        assert ("icp" in ref) == (sol.rldot is not None), what + ": direction information"
        if "icp" in ref:
            assert list(sol.free) == ref["icp"], what
            assert_numbers_equal(sol.rldot, ref["rldot"], what + " RLDOT")
            assert_numbers_equal(sol.udot, ref["udot"], what + " UDOT")


@pytest.mark.parametrize("stage", STAGE_NAMES)
def test_fort9_every_point_and_eigenvalue_equals_parseD(demo_runs, reference, stage):
    # parseD cuts the file into pieces at the '=====' bars and lists every eigenvalue and
    # multiplier of a piece; its label is that of the first point summary in the piece.
    # We keep per point the last set printed before its summary, so the sets of our points
    # in a piece, one after the other, must be the piece's list.
    run = demo_runs[stage]
    ours = list(read_fort9(run.d, allow_empty=True))
    pieces = _ref(reference, run.d)
    assert ours, f"{run.d}: no points"
    seen = 0
    for piece in pieces:
        start, stop = piece["first_line"], piece["first_line"] + piece["n_lines"]
        points = [p for p in ours if start <= p.line < stop]
        seen += len(points)
        what = f"{run.d} lines {start}-{stop - 1}"
        assert piece["summary"] == bool(points), what
        if not points:
            assert piece["label"] == 0, what
            continue
        first = points[0]
        assert (first.label, first.branch) == (piece["label"], abs(piece["branch"])), what
        for name in ("eigenvalues", "multipliers"):
            z = np.concatenate([getattr(p, name) for p in points])
            assert_numbers_equal(np.column_stack([z.real, z.imag]).reshape(-1, 2),
                                 np.array(piece[name], float).reshape(-1, 2), f"{what} {name}")
    assert seen == len(ours), f"{run.d}: {len(ours) - seen} of our points are in no piece of parseD's"


@pytest.mark.parametrize("stage", STAGE_NAMES)
def test_stage_constants_equal_parseC(demo_runs, reference, stage):
    # the stage files are written by our write_constants, so this also checks the writer
    run = demo_runs[stage]
    assert normalise_parseC(_ref(reference, run.c)) == _comparable(read_constants(run.c))


def test_every_demo_constants_file_equals_parseC(auto_install_for_demos, reference):
    files = _demo_constants_files(auto_install_for_demos)
    assert len(files) > 300
    differ = []
    for path in files:
        ours = _comparable(read_constants(path))
        theirs = normalise_parseC(_ref(reference, path))
        if ours != theirs:
            keys = sorted(k for k in set(ours) | set(theirs) if ours.get(k) != theirs.get(k))
            differ.append(f"{path}: {[(k, ours.get(k), theirs.get(k)) for k in keys]}")
    assert not differ, "\n".join(differ)


def _comparable(constants) -> dict:
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in constants.items()}


def normalise_parseC(values: dict) -> dict:
    """parseC's representation -> ours: lists of [index, value] pairs become dicts,
    UZR/UZSTOP values tuples, lists tuples."""
    out = {}
    for key, v in values.items():
        if key in ("THL", "THU", "U", "PAR"):
            v = {k: float(x) for k, x in v}
        elif key in ("UZR", "UZSTOP"):
            v = {k: tuple(float(y) for y in (x if isinstance(x, list) else [x])) for k, x in v}
        elif key in ("unames", "parnames"):
            v = {int(k): s for k, s in v}
        elif isinstance(v, list):
            v = tuple(v)
        out[key] = v
    return out
