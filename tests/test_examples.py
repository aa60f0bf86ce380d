"""The scripts in examples/ (which the docs include) run as a user runs them: in a
directory of their own, with an output directory as their one argument, exiting 0 and
writing every file they print a ``wrote PATH`` line for.

Each runs once per test run (tests/conftest.py `example_output`), as the docs build runs
it: ``python examples/NAME.py NAME``; the docs build test takes these runs instead of
running the scripts again."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _run(script: Path, cwd: Path, *args: str, env: dict | None = None, timeout: float = 900.0):
    return subprocess.run([sys.executable, str(script), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, "MPLBACKEND": "Agg", **(env or {})})


def test_examples_directory_holds_the_scripts_the_docs_name():
    names = {p.stem for p in EXAMPLES}
    assert {"one_curve", "boundary_map", "paper_fig4", "rig_in_rpm", "read_auto_files"} <= names, names


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_explains_itself_with_help_without_running_auto(script, tmp_path):
    # --help is argparse's: the first line of the module docstring and the OUT argument
    proc = _run(script, tmp_path, "--help", timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "out" in proc.stdout and "temporary" in proc.stdout, proc.stdout
    assert not any(tmp_path.iterdir()), "--help wrote files"


@pytest.mark.auto
@pytest.mark.slow
@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs_and_writes_every_file_it_names(script, auto_install, example_output):
    run = example_output(script)             # python examples/NAME.py NAME, in a directory of its own
    work, out = Path(run["work"]), script.stem
    assert run["returncode"] == 0, f"exit {run['returncode']}\n{run['stdout']}\n{run['stderr']}"
    wrote = [line.split(None, 1)[1] for line in run["stdout"].splitlines() if line.startswith("wrote ")]
    assert wrote, f"{script.name} printed no 'wrote PATH' line:\n{run['stdout']}"
    for name in wrote:
        path = work / name
        assert Path(name).parts[0] == out, f"{name} is outside the output directory given"
        assert path.is_file() and path.stat().st_size > 0, f"{name} is missing or empty"
    # every figure is a PNG of a reasonable size (the docs show them)
    for png in [work / n for n in wrote if n.endswith(".png")]:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size < 400_000, png
