"""The wheel works outside the checkout: built from this tree, installed into a fresh
venv, it derives, compiles and runs a slider-crank curve from another directory, with
its C support sources from inside the installed package and its model cache in the
given cache directory.

The wheel is built from a copy of the tree's packaging files (pyproject.toml, setup.py,
MANIFEST.in, README.md, LICENSE, flexmech_auto/, csrc/) in the test's temporary
directory, so that setuptools' ``build/`` and ``*.egg-info`` land there and not in the
checkout, and with ``--no-build-isolation``: the build backend is the test environment's
own (setuptools and wheel are in the test extra), nothing is downloaded.

The fresh venv gets the wheel alone (``pip install --no-deps``); its dependencies
(numpy, scipy, sympy, matplotlib) come from the test's own environment through a
``.pth`` line, which adds that site-packages directory to the path but runs none of its
own ``.pth`` files -- so the checkout's editable install stays out of it.
"""
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

pytestmark = [pytest.mark.auto, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]
# What a build of the wheel reads from the tree (the sdist's files, MANIFEST.in).
PACKAGING = ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE", "flexmech_auto", "csrc")


def _run(cmd, **kwargs):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{cmd} failed:\n{done.stdout[-2000:]}\n{done.stderr[-3000:]}"
    return done


def _copy_tree(target: Path) -> Path:
    """The packaging files of the checkout in `target` (no caches, no build products)."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build", "*.o", "*.so")
    target.mkdir(parents=True)
    for name in PACKAGING:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, target / name, ignore=ignore)
        else:
            shutil.copy2(source, target / name)
    return target


def test_slider_crank_curve_from_an_installed_wheel_in_another_directory(auto_install, tmp_path):
    dist = tmp_path / "dist"
    tree = _copy_tree(tmp_path / "tree")
    _run([sys.executable, "-m", "pip", "wheel", tree, "--no-deps", "--no-build-isolation", "--no-index", "-q",
          "-w", dist])
    (wheel,) = dist.glob("flexmech_auto-*.whl")
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv])      # this pip installs into it (5 s less)
    python = venv / "bin" / "python"
    site = _run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip()
    Path(site, "test_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", "--no-index", wheel])

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "AUTO_DIR": str(auto_install.root), "FLEXMECH_CACHE": str(tmp_path / "cache")}
    where = _run([python, "-c", "import flexmech_auto.codegen.support as p; print(p.__file__); print(p.CSRC)"],
                 cwd=elsewhere, env=env).stdout.split()
    assert where[0].startswith(str(venv)) and where[1].startswith(str(venv)) and where[1].endswith("_csrc")
    _run([venv / "bin" / "flexmech", "curve", "slider_crank", "--set", "R1=0.04", "--set", "M=2", "--set", "mu1=0.085",
          "--V-min", "0.7", "--V-max", "0.9", "--out", "c"], cwd=elsewhere, env=env)
    doc = json.loads((elsewhere / "c" / "events.json").read_text())
    first = doc["events"][0]
    # the jump of paper section 4.1.1, R1 = 0.04: V = 0.8034 (1e-3 relative)
    assert first["type"] == "LP" and abs(first["V"] - 0.8034) / 0.8034 < 1e-3
    assert (elsewhere / "c" / "curve.png").stat().st_size > 0
    assert any((tmp_path / "cache" / "exe").iterdir())            # built into the given cache
