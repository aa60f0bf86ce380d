"""Shared set-up of the whole test run.

* **AUTO or a clear failure.**  A run whose selected tests need AUTO-07p (marked ``auto``,
  or using the ``auto_install`` fixtures) and finds none fails at collection, saying why
  and what to do, instead of skipping hundreds of tests.  ``FLEXMECH_SKIP_AUTO=1`` is the
  explicit opt-out (those tests then skip, each with the reason); ``make test-fast`` sets
  it and deselects them (``-m "not auto and not slow"``).
* **One temporary model cache for the whole run.**  ``FLEXMECH_CACHE`` points every test,
  every subprocess it starts (examples, CLI, docs build) and every pytest-xdist worker at
  one fresh directory, removed at the end: nothing is read from or written to
  ``~/.cache/flexmech_auto``.  ``FLEXMECH_TEST_CACHE=DIR`` keeps it in DIR instead, across
  runs (a warm cache while editing).  The cache is safe for concurrent builders: cards,
  C files and libraries are written through a temporary name and renamed into place
  (``flexmech_auto.atomic``, ``runner.build.publish``).
* **Parallel runs** (``make test`` runs ``pytest -n 2 --dist loadgroup``): tests that share
  a module- or session-scoped fixture are kept on one worker (an ``xdist_group`` each, so
  that the fixture is computed once), and the groups known to be long start first
  (`LONG_RUNNING`), so that the two workers finish together.
* ``example_output``: each script in examples/ runs once per test run, whichever test asks
  first (tests/test_examples.py checks it, tests/test_docs.py hands it to the docs build).
"""
from __future__ import annotations

import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from flexmech_auto.runner import AutoInstall, AutoNotFoundError

ROOT = Path(__file__).resolve().parent.parent
MODELS = Path(__file__).resolve().parent / "models"
EXAMPLES = ROOT / "examples"

SKIP_AUTO = "FLEXMECH_SKIP_AUTO"
# The fixtures that stand for an AUTO install.
AUTO_FIXTURES = ("auto_install", "auto_install_for_demos")
# The run's shared directory (model cache, example outputs), handed to xdist workers.
SHARED = "FLEXMECH_TEST_SHARED"
# Session- or module-scoped fixtures that cost nothing: no reason to keep their users together.
CHEAP_FIXTURES = {"auto_install", "auto_install_for_demos", "exe_cache", "example_output", "tmp_path_factory",
                  "tmpdir_factory", "worker_id", "testrun_uid", "monkeypatch", "cache", "pytestconfig",
                  "record_testsuite_property"}
# Seconds of the longest test files on one pytest-xdist worker of two (make test on a
# clean clone, --durations=0 summed by file; 2026-12-21 21:26, 976 tests in 15 min 17 s,
# the events family since cut to 6 curves: its figure is a guess from its 105 CPU-s
# alone; the modes study 95 s alone at 23:35 after the hidden-crossing check learnt the
# modes' free turning, the hidden zones 18 s and its 3-mode reproducer's 30): under xdist they are handed out longest first, everything else after them in
# collection order, so that the two workers finish together.  The examples come before
# the docs build, which takes their runs.
LONG_RUNNING = {
    "tests/test_modes_study_slider_crank.py": 130,
    "tests/test_examples.py": 228,
    "tests/test_events_family.py": 150,
    "tests/test_simulate_slider_crank.py": 86,
    "tests/test_cascade_slider_crank.py": 85,
    "tests/test_four_bar_paper.py": 78,
    "tests/test_boundary_map_slider_crank.py": 76,
    "tests/test_four_bar_2flex_stiff.py": 65,
    "tests/test_user_model.py": 44,
    "tests/test_derivation_independent.py": 42,
    "tests/codegen/test_auto_c.py": 37,
    "tests/test_follower_study_four_bar.py": 37,
    "tests/test_safe_speeds.py": 33,
    "tests/test_curve_shortcuts.py": 30,
    "tests/test_cascade_rig.py": 29,
    "tests/test_user_model_errors.py": 26,
    "tests/test_docs_claims.py": 25,
    "tests/test_mechanisms_parts.py": 23,
    "tests/test_boundaries_over_parameter.py": 23,
    "tests/test_docs.py": 23,
    "tests/test_hidden_zones.py": 48,
}


def _skip_auto() -> bool:
    return os.environ.get(SKIP_AUTO, "") not in ("", "0")


def _auto_missing() -> str | None:
    """Why AUTO cannot be found (None when it can)."""
    try:
        AutoInstall.locate()
    except AutoNotFoundError as err:
        return str(err)
    return None


def _no_auto_message(why: str) -> str:
    return (f"AUTO-07p not available: {why}\n"
            f"The selected tests need it: `make test` builds it (make auto), or set AUTO_DIR to a build.  "
            f"To run without AUTO: `make test-fast` (pytest -m \"not auto and not slow\"), or set {SKIP_AUTO}=1 "
            f"to skip every test that needs AUTO (each says so).")


# ----------------------------------------------------------------------------- the run's directories

def pytest_configure(config):
    workerinput = getattr(config, "workerinput", None)
    if workerinput is not None and SHARED in workerinput:          # an xdist worker: the controller's
        shared, owned = Path(workerinput[SHARED]), False
    elif os.environ.get(SHARED) and os.environ.get("PYTEST_XDIST_WORKER"):
        shared, owned = Path(os.environ[SHARED]), False
    else:
        shared, owned = Path(tempfile.mkdtemp(prefix="flexmech-tests-")), True
    cache = Path(os.environ.get("FLEXMECH_TEST_CACHE") or shared / "model-cache")
    cache.mkdir(parents=True, exist_ok=True)
    (shared / "examples").mkdir(exist_ok=True)
    os.environ[SHARED] = str(shared)
    os.environ["FLEXMECH_CACHE"] = str(cache)
    config._flexmech_shared = (shared, owned)


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    """pytest-xdist, in the controller: every worker shares the controller's directory."""
    node.workerinput[SHARED] = str(node.config._flexmech_shared[0])


def pytest_unconfigure(config):
    shared, owned = getattr(config, "_flexmech_shared", (None, False))
    if owned:
        shutil.rmtree(shared, ignore_errors=True)


def pytest_report_header(config):
    shared, _ = config._flexmech_shared
    return [f"flexmech: model cache FLEXMECH_CACHE={os.environ['FLEXMECH_CACHE']} (shared by the run: {shared})"]


# ----------------------------------------------------------------------------- AUTO or a clear failure

def _needs_auto(item) -> bool:
    return item.get_closest_marker("auto") is not None or any(f in item.fixturenames for f in AUTO_FIXTURES)


def pytest_collection_finish(session):
    """Fail the run at once when the selected tests need AUTO and there is none (unless
    FLEXMECH_SKIP_AUTO=1)."""
    if _skip_auto() or not any(_needs_auto(item) for item in session.items):
        return
    why = _auto_missing()
    if why is not None:
        raise pytest.UsageError(_no_auto_message(why))


@pytest.fixture(scope="session")
def auto_install() -> AutoInstall:
    """The AUTO install the tests run against.  None: a failure saying why, or a skip when
    FLEXMECH_SKIP_AUTO=1 (the run has already failed at collection otherwise)."""
    try:
        return AutoInstall.locate()
    except AutoNotFoundError as err:
        if _skip_auto():
            pytest.skip(f"AUTO-07p not available ({SKIP_AUTO} is set): {err}")
        pytest.fail(_no_auto_message(str(err)), pytrace=False)


@pytest.fixture(scope="session")
def exe_cache(tmp_path_factory) -> Path:
    """One executable cache for the whole session (builds are keyed by source hash)."""
    return tmp_path_factory.mktemp("exe-cache")


# ----------------------------------------------------------------------------- parallel runs

def _shared_fixtures(item) -> list[str]:
    """The costly fixtures of a wider scope than the test that `item` uses, each named by
    where it is defined."""
    info = getattr(item, "_fixtureinfo", None)
    out = []
    for name in getattr(item, "fixturenames", ()):
        if name in CHEAP_FIXTURES or info is None or name not in info.name2fixturedefs:
            continue
        fixturedef = info.name2fixturedefs[name][-1]
        if fixturedef.scope != "function":
            out.append(f"{fixturedef.baseid or '<root>'}::{name}")
    return out


@pytest.hookimpl(tryfirst=True)        # before any plugin reads the xdist_group marks
def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist: one xdist_group for every test file whose tests use a costly
    shared fixture (the whole file, so that a fixture asked for by
    ``request.getfixturevalue`` is covered too), files that share a session fixture
    joined; and the long groups of `LONG_RUNNING` first."""
    if not (getattr(config, "workerinput", None) is not None or os.environ.get("PYTEST_XDIST_WORKER")):
        return
    parent: dict[str, str] = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def file_of(item) -> str:
        return item.nodeid.split("::")[0]

    grouped = set()
    for item in items:
        for fixture in _shared_fixtures(item):
            parent[find(file_of(item))] = find(fixture)
            grouped.add(file_of(item))
    for item in items:
        if file_of(item) in grouped:
            item.add_marker(pytest.mark.xdist_group(min(f for f in grouped if find(f) == find(file_of(item)))))

    def cost(item) -> float:
        return LONG_RUNNING.get(file_of(item), 0.0)

    order = {item.nodeid: k for k, item in enumerate(items)}
    # longest first; within a cost, collection order
    items.sort(key=lambda item: (-cost(item), order[item.nodeid]))


# ----------------------------------------------------------------------------- the examples, once

def _run_example(script: Path, where: Path, auto_dir: Path) -> dict:
    """`python examples/NAME.py NAME` in `where`/work, as the docs build runs it (the
    output directory named after the script); what it did, as plain data."""
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        import flexmech_docs                                   # the docs build's own stamp
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    stamp = flexmech_docs._stamp(script, flexmech_docs._sources_hash(ROOT))
    work = where / "work"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    env = {**os.environ, "AUTO_DIR": str(auto_dir), "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"}
    try:
        proc = subprocess.run([sys.executable, str(script), script.stem], cwd=work, capture_output=True, text=True,
                              timeout=900.0, env=env)
        result = {"returncode": proc.returncode, "stdout": proc.stdout, "stderr": proc.stderr}
    except subprocess.TimeoutExpired as err:
        result = {"returncode": None, "stdout": err.stdout or "", "stderr": f"timed out after {err.timeout} s"}
        if isinstance(result["stdout"], bytes):
            result["stdout"] = result["stdout"].decode(errors="replace")
    result.update(name=script.stem, stamp=stamp, work=str(work))
    return result


@pytest.fixture(scope="session")
def example_output(auto_install):
    """``example_output(script)``: the run of examples/NAME.py with output directory NAME
    (a dict: returncode, stdout, stderr, work = its working directory, stamp = the docs
    build's stamp of the script and the package's sources), made once per test run by
    whichever test asks first; a concurrent asker (another xdist worker) waits for it."""
    root = Path(os.environ[SHARED]) / "examples"

    def get(script: Path) -> dict:
        where = root / script.stem
        where.mkdir(parents=True, exist_ok=True)
        with open(where / ".lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            done = where / "result.json"
            if done.is_file():
                return json.loads(done.read_text())
            result = _run_example(script, where, auto_install.root)
            done.write_text(json.dumps(result))
            return result

    return get
