"""What the docs say a computation gives, computed again and compared at the precision the
docs print (issue 22: the tolerance of a test is the claim it backs; when a measured
figure changes, the claim changes with it).  Each test reads the figures from the page
that states them, so that a page edited without its test, or a test without its page,
fails here.

* README.md, "Troubleshooting: is every event real?": the reproducer's 9 events, its
  table (speed, the run that located it, the counts on either side), the labels it
  rejects and why, and its cost (events.json "cost").
* README.md, "Speed": a warm call of the paper's R1 = 0.04 curve has the events of the
  careful stand-alone AUTO run (`bench/whole_call.py`'s `careful_run`, NTST 120, DSMAX
  2.5e-3, JAC 0) to the README's figure.
* docs/method.rst, "Simplified or exact kinematics": the table of the events that exact
  kinematics moves, and "by up to 14 %".
* The tolerances of other test files that back a figure of the docs are the figures the
  docs print (the README's map loci, docs/api/models.rst's stiff follower).

The AUTO part: the reproducer (7 AUTO runs), four Fig. 4 curves and the careful run
(5.3 s of AUTO on a quiet machine, bench/README.md).  Measured 2026-12-21 for the whole
file: 24 CPU-seconds, AUTO's included; 57 s of wall time with the load average at 8-10 on
2 cores.
"""
import ast
import contextlib
import importlib.util
import io
import json
import re
from pathlib import Path

import pytest

from flexmech_auto.cli import main
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.fortfiles import read_constants
from flexmech_auto.studies.compare import pair_kinematics

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
METHOD = ROOT / "docs" / "method.rst"
MODELS = ROOT / "docs" / "api" / "models.rst"
TESTS = ROOT / "tests"


def _section(path: Path, heading: str) -> str:
    """The text of the section of `path` whose heading line is `heading`, up to the next
    heading of the same kind."""
    text = path.read_text()
    if path.suffix == ".md":
        m = re.search(rf"^## {re.escape(heading)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    else:
        m = re.search(rf"^{re.escape(heading)}\n-+\n(.*?)(?=^\S[^\n]*\n-+\n|\Z)", text, re.M | re.S)
    assert m, f"{path.name} has no section {heading!r}"
    return m[1]


def _said(pattern: str, text: str, where: str) -> re.Match:
    """The claim `pattern` (whitespace: any run of it, line breaks included) in `text`."""
    m = re.search(pattern.replace(" ", r"\s+"), text, re.M)
    assert m, f"{where} no longer says {pattern!r}: change this test with it"
    return m


def _constant(test_file: str, name: str):
    """A module-level constant of another test file, read without importing it."""
    tree = ast.parse((TESTS / test_file).read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f"{test_file} has no constant {name}")


# ---------------------------------------------------------------------------------------
# The tolerances of other tests are the figures the docs print (no AUTO)
# ---------------------------------------------------------------------------------------

def test_readme_map_loci_figure_is_the_boundary_map_tests_tolerance():
    said = _said(r"its loci lie within ([0-9.e-]+) of those of the former 25-curve sweep",
                 README.read_text(), "README.md")
    assert float(said[1]) == _constant("test_boundary_map_slider_crank.py", "LOCI_TOL")


def test_models_page_stiff_follower_figures_are_the_stiff_tests_tolerances():
    text = MODELS.read_text()
    at_1e3 = _said(r"At S3 = 1e3 the curve of Fig. 8 is ``four_bar``'s: its three folds within ([0-9.e-]+) in V "
                   r"and amplitude, the curve within ([0-9.e-]+),", text, "docs/api/models.rst")
    at_1e4 = _said(r"its folds are ``four_bar``'s to ([0-9.e-]+) in V and ([0-9.e-]+) in amplitude", text,
                   "docs/api/models.rst")
    stiff = "test_four_bar_2flex_stiff.py"
    assert float(at_1e3[1]) == _constant(stiff, "FOLD_TOL_1E3")
    assert float(at_1e3[2]) == _constant(stiff, "CURVE_TOL_1E3")
    assert float(at_1e4[1]) == _constant(stiff, "FOLD_TOL_1E4_V")
    assert float(at_1e4[2]) == _constant(stiff, "FOLD_TOL_1E4_AMP")


# ---------------------------------------------------------------------------------------
# README "Troubleshooting": the reproducer
# ---------------------------------------------------------------------------------------

TROUBLESHOOTING = "Troubleshooting: is every event real?"


@pytest.fixture(scope="module")
def reproducer(auto_install, tmp_path_factory):
    """The README's command, through the CLI: (events.json, what it printed on stdout and
    stderr, the --out directory)."""
    text = _section(README, TROUBLESHOOTING)
    command = _said(r"\.venv/bin/flexmech curve (slider_crank --set M=5 --set mu1=0.05 --set R1=0.1) --out h1", text,
                    "README.md (Troubleshooting)")
    out = tmp_path_factory.mktemp("reproducer") / "h1"
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        rc = main(["--auto-dir", str(auto_install.root), "curve", *command[1].split(), "--out", str(out)])
    assert rc == 0, stdout.getvalue() + stderr.getvalue()
    return json.loads((out / "events.json").read_text()), stdout.getvalue() + stderr.getvalue(), out


def _counts(text: str) -> list[int]:
    return [int(x) for x in re.findall(r"\d+", text)]


@pytest.mark.auto
@pytest.mark.slow
def test_readme_reproducer_prints_its_events_and_has_its_table(reproducer):
    doc, printed, out = reproducer
    text = _section(README, TROUBLESHOOTING)
    n = int(_said(r"Now it prints (\d+) events", text, "README.md (Troubleshooting)")[1])
    assert len(doc["events"]) == n == 9
    assert len(re.findall(r"^(?:LP|PD|TR|BP)\s+V = ", printed, re.M)) == n, printed
    assert doc["unresolved"] == []
    rows = re.findall(r"^\| (LP|PD|TR|BP) \| ([0-9.]+) \| (.+?) \| (\(.*?\)) → (\(.*?\)) \|$", text, re.M)
    assert len(rows) == 3, rows
    previous = None
    for kind, V, located_by, before, after in rows:
        digits = len(V.split(".")[1])
        found = [e for e in doc["events"] if e["type"] == kind and f"{e['V']:.{digits}f}" == V]
        assert len(found) == 1, (kind, V, [(e["type"], e["V"]) for e in doc["events"]])
        e = found[0]
        assert e["counts_before"] == _counts(before) and e["counts_after"] == _counts(after), (V, e)
        # "a re-run": located by a re-run, not the sweep; "the same re-run": the row
        # above's; "with NTST 80": that re-run's constants
        assert re.fullmatch(r"sweep\.r\d+", e["source"]), (V, e["source"])
        if located_by.startswith("the same re-run"):
            assert e["source"] == previous, (V, e["source"], previous)
        ntst = re.search(r"NTST (\d+)", located_by)
        if ntst:
            assert read_constants(out / "raw" / f"c.{e['source']}")["NTST"] == int(ntst[1]), (V, e["source"])
        previous = e["source"]


@pytest.mark.auto
@pytest.mark.slow
def test_readme_reproducer_rejects_the_labels_it_names_for_the_reasons_it_gives(reproducer):
    doc, _, out = reproducer
    text = _section(README, TROUBLESHOOTING)
    lp = _said(r"AUTO's `LP` at ([0-9.]+) \(multiplier ([0-9.]+), ([0-9.]+) from \+1\) and at ([0-9.]+) "
               r"\(([0-9.]+) ± ([0-9.]+)i\) are not folds", text, "README.md (Troubleshooting)")
    counts = _said(r"two count changes near V = ([0-9.]+) seen with NTST (\d+) are not there with NTST (\d+)", text,
                   "README.md (Troubleshooting)")
    rejected = doc["rejected"]
    # the README names every one of them: two labels, two count changes
    assert len(rejected) == 4, rejected

    def digits(s):
        return len(s.split(".")[1])

    def label_at(V):
        found = [r for r in rejected if r["type"] == "LP" and r["label"] and f"{r['V']:.{digits(V)}f}" == V]
        assert len(found) == 1, (V, rejected)
        return found[0]

    first = label_at(lp[1])
    m = first["critical_multiplier"]
    assert m[1] == 0 and f"{m[0]:.{digits(lp[2])}f}" == lp[2] and f"{1 - m[0]:.{digits(lp[3])}f}" == lp[3], first
    assert f"{1 - m[0]:.3f} from +1" in first["reason"], first
    second = label_at(lp[4])
    m = second["critical_multiplier"]
    assert f"{m[0]:.{digits(lp[5])}f}" == lp[5] and f"{abs(m[1]):.{digits(lp[6])}f}" == lp[6], second
    # the count changes: no AUTO label, within one unit of the printed last digit of V,
    # seen on the sweep's mesh and gone on the re-run's
    near, coarse, fine = float(counts[1]), int(counts[2]), int(counts[3])
    changes = [r for r in rejected if not r["label"] and r["critical_multiplier"] is None]
    assert len(changes) == 2, rejected
    assert read_constants(out / "raw" / "c.sweep")["NTST"] == coarse
    for r in changes:
        assert abs(r["V"] - near) <= 10.0 ** -digits(counts[1]), r
        assert r["source"] == "sweep" and re.search(rf"is not there in re-run sweep\.r\d+ \(NTST {fine},", r["reason"]), r


@pytest.mark.auto
@pytest.mark.slow
def test_readme_reproducer_cost_is_events_json_cost(reproducer):
    # README: "The whole call makes 7 AUTO runs, 5 of them re-runs (events.json "cost")";
    # bench/README.md's events_curve row says the same, "7 (5)".  Measured 2026-12-21:
    # auto_runs 7, reruns 5 (the homotopy, the sweep, 5 re-runs).
    doc, printed, _ = reproducer
    text = _section(README, TROUBLESHOOTING)
    said = _said(r"The whole call makes (\d+) AUTO runs, (\d+) of them re-runs", text, "README.md (Troubleshooting)")
    runs, reruns = int(said[1]), int(said[2])
    assert (doc["cost"]["auto_runs"], doc["cost"]["reruns"]) == (runs, reruns) == (7, 5), doc["cost"]
    bench = (ROOT / "bench" / "README.md").read_text()
    row = _said(r"^\| issue 9 reproducer .*\| (\d+) \((\d+)\) \| \d+ / \d+ \|$", bench, "bench/README.md")
    assert (int(row[1]), int(row[2])) == (runs, reruns)
    assert f"{runs} AUTO runs ({reruns} re-runs)" in printed


# ---------------------------------------------------------------------------------------
# Fig. 4 curves: README "Speed" and docs/method.rst's exact-kinematics table
# ---------------------------------------------------------------------------------------

FIG4 = {"M": 2.0, "mu1": 0.085, "F": 0.0}
V_MIN, V_MAX, AMP_MAX = 0.1, 1.35, 0.5           # the CLI's defaults, the modes study's range


@pytest.fixture(scope="module")
def fig4(auto_install, tmp_path_factory):
    """The Fig. 4 curves at R1 = 0.04 and 0.2, simplified and exact kinematics, as
    `flexmech curve slider_crank --set R1=... --set M=2 --set mu1=0.085 [--kinematics
    exact]` computes them: {(model, R1): ResonanceCurve}."""
    out = tmp_path_factory.mktemp("fig4")
    return {(name, R1): compute_curve(name, {**FIG4, "R1": R1}, V_MIN, V_MAX, out / f"{name}_{R1:g}",
                                      amp_max=AMP_MAX, install=auto_install, progress=None)
            for name in ("slider_crank", "slider_crank_exact") for R1 in (0.04, 0.2)}


def _whole_call_bench():
    """bench/whole_call.py, loaded from its file (bench/ is not a package the tests import)."""
    spec = importlib.util.spec_from_file_location("_bench_whole_call", ROOT / "bench" / "whole_call.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.auto
@pytest.mark.slow
def test_readme_warm_call_has_the_careful_runs_events_to_the_readmes_figure(fig4, auto_install, tmp_path):
    # README "Speed": "... a careful stand-alone AUTO run of the same curve (NTST 120, DSMAX
    # 2.5e-3, JAC 0: 5.3 s) and with the same events to 3e-7".  Measured 2026-12-21: LP
    # 0.80340504407 / 0.80340504405 (2e-11), LP 0.52520893954 / 0.52520894745 (7.9e-9), PD
    # 1.0713910012 / 1.0713912076 (2.06e-7): the claim, rounded up, is 3e-7.
    said = _said(r"a careful stand-alone AUTO run of the same curve \(NTST 120, DSMAX 2.5e-3, JAC 0: [0-9.]+ s\) "
                 r"and with the same events to ([0-9.e-]+);", README.read_text(), "README.md (Speed)")
    tol = float(said[1])
    assert tol == 3e-7
    bench = _whole_call_bench()
    assert bench.CAREFUL == dict(NTST=120, DSMAX=2.5e-3, DS=2.5e-3, JAC=0, NMX=20000)
    assert bench.VALUES == {"R1": 0.04, "M": 2.0, "mu1": 0.085} and (bench.V_MIN, bench.V_MAX) == (V_MIN, V_MAX)
    careful = bench.careful_run(prepare_model("slider_crank", auto_install), tmp_path / "careful")
    call = [(e.type, e.V) for e in fig4[("slider_crank", 0.04)].events]
    compared = bench.compare_events(call, careful["events"])
    assert compared["same_types_and_counts"], (call, careful["events"])
    assert compared["max_abs_diff_V"] <= tol, compared["pairs"]


def _kinematics_table() -> list[dict]:
    """The rows of docs/method.rst's table: R1, type, and the printed speeds and changes."""
    text = _section(METHOD, "Simplified or exact kinematics")
    table = text[text.index(".. list-table::"):]
    rows = []
    for m in re.finditer(r"^   \* - (.*)\n((?:     - .*\n)+)", table, re.M):
        cells = [m[1]] + [c[len("     - "):] for c in m[2].splitlines()]
        rows.append(cells)
    assert rows[0] == ["R1", "event", "V, simplified", "V, exact", "change"], rows[0]
    out = []
    for R1, event, simplified, exact, change in rows[1:]:
        split = [x.strip() for x in simplified.split(",")], [x.strip() for x in exact.split(",")], \
            [x.strip() for x in change.split(",")]
        assert len({len(x) for x in split}) == 1, (R1, event)
        kind = re.search(r"\((LP|PD)\)", event)[1]
        out += [{"R1": float(R1), "type": kind, "simplified": s, "exact": x, "change": c} for s, x, c in zip(*split)]
    return out


@pytest.mark.auto
@pytest.mark.slow
def test_method_page_exact_kinematics_table_is_what_the_package_computes(fig4):
    # docs/method.rst: "moves the events of the R1 = 0.04 and 0.2 curves to lower speeds, by
    # up to 14 %" and its table, at the table's precision: V to 4 decimals, the change to
    # 0.1 %.  Measured 2026-12-21 (every event of the four curves, 10 pairs): -0.74 % (LP
    # 0.8034, R1 = 0.04) to -13.88 % (PD 1.0714, R1 = 0.04).
    rows = _kinematics_table()
    assert len(rows) == 6, rows
    pairs = {R1: pair_kinematics(fig4[("slider_crank", R1)].events, fig4[("slider_crank_exact", R1)].events, R1, 1)
             for R1 in (0.04, 0.2)}
    for row in rows:
        digits = len(row["simplified"].split(".")[1])
        found = [p for p in pairs[row["R1"]] if p.type == row["type"] and p.simplified is not None
                 and f"{p.simplified.V:.{digits}f}" == row["simplified"]]
        assert len(found) == 1, (row, [(p.type, p.simplified and p.simplified.V) for p in pairs[row["R1"]]])
        p = found[0]
        assert p.exact is not None, row
        assert f"{p.exact.V:.{len(row['exact'].split('.')[1])}f}" == row["exact"], (row, p.exact.V)
        printed = re.fullmatch(r"−([0-9.]+) %", row["change"])
        assert printed, row
        assert f"{-100 * p.change:.{len(printed[1].split('.')[1])}f}" == printed[1], (row, p.change)
    text = _section(METHOD, "Simplified or exact kinematics")
    up_to = _said(r"to lower speeds, by up to (\d+) %", text, "docs/method.rst")
    every = [p for R1 in pairs for p in pairs[R1]]
    assert all(p.simplified is not None and p.exact is not None and p.change < 0 for p in every), every
    assert f"{max(-100 * p.change for p in every):.0f}" == up_to[1]
