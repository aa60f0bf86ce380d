"""The Sphinx documentation in docs/: it builds with warnings as errors (the examples it
shows run during the build, into docs/_generated/), and what it names exists: every
example script, every `flexmech` subcommand, every constant its tables quote."""
import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _pages() -> dict[Path, str]:
    return {p: p.read_text() for p in sorted(DOCS.rglob("*.rst")) if "_build" not in p.parts}


def test_docs_include_every_example_script():
    included = {m for text in _pages().values() for m in re.findall(r"literalinclude:: \.\./examples/(\w+)\.py", text)}
    assert {p.stem for p in EXAMPLES} <= included, f"not in the docs: {sorted({p.stem for p in EXAMPLES} - included)}"


def test_docs_figures_and_outputs_come_from_example_scripts():
    # docs/_generated/NAME/... is written by examples/NAME.py at build time
    named = {m for text in _pages().values() for m in re.findall(r"_generated/(\w+)/", text)}
    assert named, "the docs show no generated figure"
    assert named <= {p.stem for p in EXAMPLES}, f"no example writes {sorted(named - {p.stem for p in EXAMPLES})}"


def test_cli_page_prints_the_help_of_every_flexmech_subcommand():
    import argparse

    from flexmech_auto.cli import build_parser

    parser = build_parser()
    commands = next(a.choices for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    shown = set(re.findall(r"^\.\. flexmech-help:: ([\w-]+)\s*$", (DOCS / "cli.rst").read_text(), re.M))
    assert set(commands) == shown, f"missing {sorted(set(commands) - shown)}, unknown {sorted(shown - set(commands))}"


def test_constants_the_docs_tabulate_exist_in_the_package():
    blocks = [m for text in _pages().values()
              for m in re.finditer(r"^\.\. flexmech-constants:: (\S+)\n\n((?:   .*\n|\n)+)", text, re.M)]
    assert blocks, "no flexmech-constants table found"
    for m in blocks:
        module = importlib.import_module(m[1])
        for line in filter(None, (x.strip() for x in m[2].splitlines())):
            name = line.partition(" -- ")[0].strip()
            assert hasattr(module, name), f"{m[1]} has no {name} (docs/method.rst quotes it)"


@pytest.mark.auto
@pytest.mark.slow
def test_docs_build_as_html_with_warnings_as_errors(auto_install, example_output, tmp_path):
    # What `make docs` runs, into a fresh directory so that every page is read and every
    # warning shown; the example scripts' runs are the test run's own (tests/conftest.py
    # `example_output`: made by tests/test_examples.py, or here when it has not run), which
    # the build takes instead of running the scripts again (again only when they or the
    # package changed since the last build).
    try:
        import sphinx  # noqa: F401
    except ImportError:
        pytest.fail("Sphinx is not installed: pip install 'sphinx>=7' (it belongs to the test extra)")
    prebuilt = {Path(example_output(script)["work"]).parent for script in EXAMPLES}
    assert len({p.parent for p in prebuilt}) == 1, prebuilt
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html",
                           "-D", f"flexmech_prebuilt_dir={next(iter(prebuilt)).parent}", str(DOCS),
                           str(tmp_path / "html")], cwd=ROOT, capture_output=True, text=True, timeout=1800,
                          env={**os.environ, "AUTO_DIR": str(auto_install.root), "MPLBACKEND": "Agg"})
    # Sphinx writes its progress to stdout, its warnings and errors to stderr: those last
    assert proc.returncode == 0, (f"sphinx exited with {proc.returncode}\n--- its output (end) ---\n"
                                  f"{proc.stdout[-2000:]}\n--- its warnings and errors ---\n{proc.stderr[-12000:]}")
    for page in ("index", "getting-started", "tutorial", "method", "auto-files", "cli", "api/index", "api/api"):
        assert (tmp_path / "html" / f"{page}.html").is_file(), page
    html = (tmp_path / "html" / "tutorial.html").read_text()
    for figure in ("fig4.png", "boundaries.png", "fig6_rpm.png", "fig8.png", "fig9.png", "fig10.png"):
        assert figure in html and (tmp_path / "html" / "_images" / figure).is_file(), figure
