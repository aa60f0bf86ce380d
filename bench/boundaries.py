"""Benchmark: the slider-crank R1-V boundaries (paper Fig. 5, M = 2, mu1 = 0.085).

Measured side by side in one run on this machine, each a whole `flexmech boundaries`
call as a user runs it (a subprocess, from a directory outside the checkout, the model
cache warm):
  * the default: loci from 4 seed curves, curves added where the loci's arrangement
    changes between curves, zones followed along the loci (the issue's goal: <= 10 s);
  * the same with the cross-check `--sweep 0.01` (25 more curves);
  * the former default, from Python: a curve every 0.01 and a locus from every event no
    earlier locus explains (`compute_boundaries(GRID, fill=False)`), and how far its loci
    lie from the default's (the goal: within 2e-3);
  * the brute-force way: time integration (the compiled FUNC under scipy's DOP853) at a
    few crank lengths, locating the first jump and the first period doubling by sweeping V
    and bisecting to 1e-3, extrapolated to the 25 crank lengths of the grid (it finds one
    jump and one flip per crank length, where the loci give every boundary);
  * a map over another parameter (issue 21): the S3-V map of `four_bar_2flex` (the
    follower's stiffness S3 = EI3 / EI from 1 to 10 at the Fig. 8 four-bar, R1 = 0.04,
    crank speeds V 0.55-0.75 around the follower's parametric resonances), a whole
    `flexmech boundaries --over S3 1:10` call, cache warm (goal: <= 2 min on 2 cores);
    `python -m bench.boundaries follower` runs it alone.
Reports times and ratios; asserts nothing.
"""

from __future__ import annotations

import csv
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.maps.boundaries import compute_boundaries
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.runner import AutoInstall

from .slider_crank_curve import BruteForce

VALUES = {"M": 2.0, "mu1": 0.085, "F": 0.0}
GRID = [round(0.01 * k, 10) for k in range(1, 26)]
ARGS = ["boundaries", "slider_crank", "--set", "M=2", "--set", "mu1=0.085", "--R1", "0.01:0.25",
        "--V-min", "0.2", "--V-max", "1.4"]
FOLLOWER_ARGS = ["boundaries", "four_bar_2flex", "--over", "S3", "1:10", "--set", "R1=0.04", "--set", "R3=0.7",
                 "--set", "R4=0.9", "--set", "M=2", "--set", "mu1=0.01", "--V-min", "0.55", "--V-max", "0.75",
                 "--amp-max", "0.3", "--workers", "2"]
BRUTE_R1 = (0.04, 0.12)
BRUTE_WINDOWS = {0.04: ((0.70, 0.9), (1.0, 1.2)), 0.12: ((0.38, 0.5), (0.5, 0.7))}


def _call(extra: list[str], out: Path, cwd: Path, args: list[str] = ARGS) -> float:
    """Wall time of one `flexmech boundaries` process."""
    exe = Path(sys.executable).parent / "flexmech"
    t0 = time.perf_counter()
    subprocess.run([str(exe), *args, *extra, "--out", str(out)], cwd=cwd, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _loci(path: Path, parameter: str = "R1") -> dict:
    loci = {}
    for row in csv.DictReader(path.open()):
        loci.setdefault((int(row["locus"]), row["type"]), []).append((float(row[parameter]), float(row["V"])))
    return {k: np.array(v) for k, v in loci.items()}


def _load() -> str:
    return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def run_follower() -> dict:
    """The S3-V map of four_bar_2flex as a user runs it: one `flexmech boundaries --over S3`
    call (the model cache warm from earlier calls), timed, with the CPU its processes
    used (AUTO included) and the load average around it: on a shared machine the CPU
    seconds over the 2 cores bound what it would take there alone."""
    work = Path(tempfile.mkdtemp(prefix="bench-follower-map-"))
    try:
        before, cpu0 = _load(), resource.getrusage(resource.RUSAGE_CHILDREN)
        t_call = _call([], work / "map", work, FOLLOWER_ARGS)
        cpu1, after = resource.getrusage(resource.RUSAGE_CHILDREN), _load()
        loci = _loci(work / "map" / "loci.csv", "S3")
        with (work / "map" / "sweep_events.csv").open() as f:
            events = list(csv.DictReader(f))
        curves = len(list((work / "map").glob("S3_*")))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    kinds = sorted({k for _, k in loci})
    res = {"follower_map_call_s": t_call, "follower_map_cpu_s": cpu, "follower_curves": curves,
           "follower_loci": len(loci), "follower_loci_types": kinds, "follower_events": len(events),
           "load_before": before, "load_after": after}
    print("four_bar_2flex S3-V map, S3 1-10, V 0.55-0.75, R1 = 0.04 (one `flexmech boundaries --over S3 1:10` call)")
    print(f"  wall {t_call:8.2f} s, CPU {cpu:.1f} s (AUTO included; / 2 cores = {cpu / 2:.1f} s)   goal <= 120 s")
    print(f"  {curves} curves, {len(events)} events, {len(loci)} loci ({', '.join(kinds)}); load {before} -> {after}")
    return res


def run() -> dict:
    return {**run_fig5(), **run_follower()}


def run_fig5() -> dict:
    install = AutoInstall.locate()
    work = Path(tempfile.mkdtemp(prefix="bench-boundaries-"))
    try:
        model = prepare_model("slider_crank", install)
        _call([], work / "warm", work)                     # the model cache warm, as for a user's second call
        t_default = min(_call([], work / f"default{k}", work) for k in range(3))
        t_sweep = _call(["--sweep", "0.01"], work / "sweep", work)
        t0 = time.perf_counter()
        former = compute_boundaries("slider_crank", VALUES, GRID, 0.2, 1.4, work / "former", workers=2,
                                    install=install, progress=None, fill=False)
        t_former = time.perf_counter() - t0
        default, former_loci = _loci(work / "default0" / "loci.csv"), _loci(work / "former" / "loci.csv")
        apart = max(_farthest(former_loci, default, 0.01, 0.25), _farthest(default, former_loci, 0.01, 0.25))
        n_curves = len(list((work / "default0").glob("R1_*")))
        lib = build_shared_library(model.source, work / "cache", install=install,
                                   extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
        func = NativeFunc(lib, model.layout.ndim, model.layout.npar)
        brute = {}
        for R1 in BRUTE_R1:
            bf = BruteForce(func, model.layout, {**VALUES, "R1": R1})
            (j0, j1), (p0, p1) = BRUTE_WINDOWS[R1]
            t0 = time.perf_counter()
            jump = bf.locate_jump(j0, j1, 0.02)
            flip = bf.locate_period_doubling(p0, p1, 0.02)
            brute[R1] = (jump, flip, time.perf_counter() - t0)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    per_R1 = sum(t for _, _, t in brute.values()) / len(brute)
    extrapolated = per_R1 * len(GRID)
    res = {
        "default_call_s": t_default, "default_curves": n_curves, "default_loci": len(default),
        "sweep_0.01_call_s": t_sweep,
        "former_default_25_curves_s": t_former, "former_loci": len(former.loci),
        "ratio_former_over_default": t_former / t_default,
        "loci_apart_max": apart,
        "brute": {str(k): v for k, v in brute.items()},
        "brute_extrapolated_to_grid_s": extrapolated,
        "ratio_brute_over_default": extrapolated / t_default,
    }
    print("slider-crank R1-V boundaries, M = 2, R1 0.01-0.25 (one run, side by side; whole calls)")
    print(f"  flexmech boundaries (default, best of 3) {t_default:8.2f} s   ({n_curves} curves: 4 seeds and those "
          f"added between the loci's crossings; {len(default)} loci)   goal <= 10 s")
    print(f"  flexmech boundaries --sweep 0.01         {t_sweep:8.2f} s")
    print(f"  former default: 25 curves + loci        {t_former:8.2f} s   ({len(former.loci)} loci; "
          f"{res['ratio_former_over_default']:.1f}x the default)")
    print(f"  loci of the two ways apart by at most    {apart:.1e}   (in the (R1, V) plane; goal 2e-3)")
    for R1, (jump, flip, t) in brute.items():
        print(f"  brute force at R1 = {R1}: jump {jump}, flip {flip}   {t:8.2f} s")
    print(f"  brute force extrapolated to 25 R1        {extrapolated:8.1f} s   "
          f"(ratio {res['ratio_brute_over_default']:.1f}x, and it finds 2 of the boundaries only)")
    return res


if __name__ == "__main__":
    if sys.argv[1:] == ["follower"]:
        run_follower()
    else:
        run()
