"""Benchmark: reading a large fort.8 with our `read_fort8` next to AUTO's own parseS.

The files (at least 50 MB each) come from long AUTO runs of demo `frc` (periodic orbits
of the forced oscillator, every point written to fort.8: NPR=1), cached under
build/bench/: one with the demo's own mesh (NTST=20: many solutions of 14 kB) and one with
a fine mesh (NTST=100: fewer solutions of 70 kB).  Both readers are timed in the same run
on the same (page-cached) file, best of `REPEATS`; AUTO's parseS runs in the numpy-1.23
reference venv (``make ref-venv``), with every solution fully read (its parser is lazy:
``parseS()`` alone only reads the headers).  A checksum over all numbers shows that both
read everything.  Reports times and ratios; asserts nothing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from flexmech_auto.fortfiles import read_constants, read_fort8, write_constants
from flexmech_auto.runner import AutoInstall, build_executable, run_auto

ROOT = Path(__file__).resolve().parent.parent
BENCH_DIR = ROOT / "build" / "bench" / "fort8"
REF_PYTHON = ROOT / "build" / "auto-ref-venv" / "bin" / "python"
MIN_BYTES = 50 * 2 ** 20  # the issue asks for at least 50 MB
REPEATS = 5
TARGET_RATIO = 10.0
# frc.auto's first run, every point written to fort.8, many more points; name -> changes
BIG_RUNS = {
    "ntst20": dict(NPR=1, NMX=3800, DSMAX=0.05, UZR=None, IRS=0),  # the demo's mesh
    "ntst100": dict(NTST=100, NPR=1, NMX=760, DSMAX=0.05, UZR=None, IRS=0),
}

PARSES_TIMER = r"""
import json, sys, time
import numpy
from auto import parseS
path, repeats = sys.argv[1], int(sys.argv[2])
best = None
for _ in range(repeats):
    t0 = time.perf_counter()
    sols = parseS.parseS(path)
    for s in sols:
        s["data"]  # parseS is lazy: this reads the whole solution (mesh, direction, PAR)
    dt = time.perf_counter() - t0
    best = dt if best is None else min(best, dt)
total = 0.0
for s in sols:  # outside the timing: what was read
    total += float(s.coordarray.sum()) + float(s.indepvararray.sum()) + float(numpy.sum(s.PAR.coordarray))
    if "udotps" in s.data:
        total += float(s.data["udotps"].coordarray.sum()) + float(numpy.sum(s.data["rldot"]))
print(json.dumps({"seconds": best, "solutions": len(sols), "checksum": total}))
"""


def make_big_fort8(install: AutoInstall, name: str) -> Path:
    """The cached s-file of long run `name`, made (a few seconds of AUTO) when missing."""
    s_file = BENCH_DIR / f"s.{name}"
    if s_file.is_file() and s_file.stat().st_size >= MIN_BYTES:
        return s_file
    BENCH_DIR.mkdir(parents=True, exist_ok=True)
    demo = install.root / "demos" / "frc"
    exe = build_executable(demo / "frc.f90", install, BENCH_DIR / "exe")
    constants = read_constants(demo / "c.frc").replace(**BIG_RUNS[name])
    result = run_auto(exe, write_constants(constants, BENCH_DIR / f"c.{name}.in"), BENCH_DIR, name, timeout=600)
    size = result.s.stat().st_size
    if size < MIN_BYTES:
        raise RuntimeError(f"the long run {name} wrote only {size / 2**20:.1f} MB; raise its NMX")
    return result.s


def time_ours(path: Path) -> tuple[float, int, float]:
    best = None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        sols = read_fort8(path)
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    total = 0.0
    for s in sols:
        total += float(s.u.sum()) + float(s.t.sum()) + float(s.par.sum())
        if s.udot is not None:
            total += float(s.udot.sum()) + float(np.sum(s.rldot))
    return best, len(sols), total


def time_parseS(path: Path, install: AutoInstall) -> dict | None:
    if not REF_PYTHON.is_file():
        print(f"  (no reference venv at {REF_PYTHON}: `make ref-venv`; parseS not timed)")
        return None
    env = dict(os.environ, PYTHONPATH=str(install.python_dir))
    proc = subprocess.run([str(REF_PYTHON), "-c", PARSES_TIMER, str(path), str(REPEATS)],
                          capture_output=True, text=True, env=env, timeout=1800)
    if proc.returncode != 0:
        raise RuntimeError(f"parseS failed:\n{proc.stdout}{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run() -> dict:
    install = AutoInstall.locate()
    results = {}
    for name in BIG_RUNS:
        path = make_big_fort8(install, name)
        size = path.stat().st_size
        print(f"fort.8 parse, {name}: {path} ({size / 2**20:.1f} MB)")
        ours, n, checksum = time_ours(path)
        print(f"  read_fort8 (ours):   {ours:8.3f} s  {n} solutions, {size / 2**20 / ours:6.0f} MB/s")
        result = {"file": str(path), "megabytes": size / 2 ** 20, "solutions": n, "ours_seconds": ours}
        ref = time_parseS(path, install)
        if ref is not None:
            ratio = ref["seconds"] / ours
            same = ref["solutions"] == n and abs(ref["checksum"] - checksum) <= 1e-9 * abs(checksum)
            print(f"  parseS (AUTO's own): {ref['seconds']:8.3f} s  {ref['solutions']} solutions")
            print(f"  ratio parseS / ours: {ratio:8.1f}x  (target >= {TARGET_RATIO:g}x)"
                  f"{'' if same else '  WARNING: the two readers disagree on the checksum'}")
            result.update(parseS_seconds=ref["seconds"], ratio=ratio, checksums_agree=same)
        results[name] = result
    return results


if __name__ == "__main__":
    sys.exit(0 if run() else 1)
