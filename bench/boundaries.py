"""Benchmark: the slider-crank R1-V boundaries (paper Fig. 5, M = 2, mu1 = 0.085).

Measured side by side in one run on this machine:
  * the sweep over R1 = 0.01 ... 0.25 (25 curves) with 1 worker and with 2 workers;
  * the loci (AUTO ISW=2) of every fold and period doubling found, after the sweep;
  * Fig. 5 the fast way: loci continued from the events of 4 seed curves only
    (R1 = 0.02, 0.08, 0.15, 0.22), sweep and loci together, 2 workers;
  * the brute-force way: time integration (the compiled FUNC under scipy's DOP853) at a
    few crank lengths, locating the first jump and the first period doubling by sweeping V
    and bisecting to 1e-3, extrapolated to the 25 crank lengths of the grid (it finds one
    jump and one flip per crank length, where the loci give every boundary).
Reports times and ratios; asserts nothing.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from flexmech_auto.pipeline import CSRC, CSRC_SOURCES, compute_boundaries, prepare_model, run_sweep
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.runner import AutoInstall

from .slider_crank_curve import BruteForce

VALUES = {"M": 2.0, "mu1": 0.085, "F": 0.0}
GRID = [round(0.01 * k, 10) for k in range(1, 26)]
SEED_GRID = (0.02, 0.08, 0.15, 0.22)
BRUTE_R1 = (0.04, 0.12)
BRUTE_WINDOWS = {0.04: ((0.70, 0.9), (1.0, 1.2)), 0.12: ((0.38, 0.5), (0.5, 0.7))}


def run() -> dict:
    install = AutoInstall.locate()
    work = Path(tempfile.mkdtemp(prefix="bench-boundaries-"))
    try:
        model = prepare_model("slider_crank", install)
        times = {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            run_sweep("slider_crank", VALUES, GRID, 0.2, 1.4, work / f"sweep{workers}", workers=workers,
                      install=install, progress=None)
            times[workers] = time.perf_counter() - t0
        # loci after a finished sweep: compute_boundaries resumes the sweep (no AUTO) and
        # continues the loci
        t0 = time.perf_counter()
        result = compute_boundaries("slider_crank", VALUES, GRID, 0.2, 1.4, work / "sweep2", workers=2,
                                    install=install, progress=None)
        t_loci = time.perf_counter() - t0
        t0 = time.perf_counter()
        fast = compute_boundaries("slider_crank", VALUES, SEED_GRID, 0.2, 1.4, work / "seeds", workers=2,
                                  install=install, progress=None, R1_range=(GRID[0], GRID[-1]))
        t_fast = time.perf_counter() - t0
        # the fast loci must explain every event of the full sweep (1e-3)
        from flexmech_auto.analysis.boundaries import locus_of
        unexplained = sum(locus_of(p, fast.loci, 1e-3) is None for p in result.points)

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
        "sweep_25_curves_1_worker_s": times[1], "sweep_25_curves_2_workers_s": times[2],
        "speedup_2_workers": times[1] / times[2],
        "loci_s": t_loci, "n_loci": len(result.loci), "n_sweep_events": len(result.points),
        "fig5_total_2_workers_s": times[2] + t_loci,
        "fig5_from_4_seed_curves_s": t_fast, "fast_loci": len(fast.loci),
        "full_sweep_events_not_on_fast_loci": unexplained,
        "brute": {str(k): v for k, v in brute.items()},
        "brute_extrapolated_to_grid_s": extrapolated,
        "ratio_brute_over_fig5_total": extrapolated / (times[2] + t_loci),
    }
    print("slider-crank R1-V boundaries, M = 2, 25 crank lengths (one run, side by side)")
    print(f"  sweep, 1 worker                        {times[1]:8.2f} s")
    print(f"  sweep, 2 workers                       {times[2]:8.2f} s   (speed-up {res['speedup_2_workers']:.2f}x)")
    print(f"  loci after the sweep                   {t_loci:8.2f} s   ({len(result.loci)} loci through "
          f"{len(result.points)} sweep events)")
    print(f"  Fig. 5 total with 2 workers            {times[2] + t_loci:8.2f} s")
    print(f"  Fig. 5 from 4 seed curves + loci       {t_fast:8.2f} s   ({len(fast.loci)} loci; "
          f"{unexplained} of the full sweep's {len(result.points)} events on none)")
    for R1, (jump, flip, t) in brute.items():
        print(f"  brute force at R1 = {R1}: jump {jump}, flip {flip}   {t:8.2f} s")
    print(f"  brute force extrapolated to 25 R1      {extrapolated:8.1f} s   "
          f"(ratio {res['ratio_brute_over_fig5_total']:.1f}x, and it finds 2 of the boundaries only)")
    return res


if __name__ == "__main__":
    run()
