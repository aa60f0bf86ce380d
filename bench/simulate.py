"""Benchmark: the diagram of `flexmech simulate`, 200 speeds x 300 turns, up and down.

The issue's command,
    flexmech simulate slider_crank --set M=9.2 --set R1=0.087 --V 0.30:0.40:0.0005 --out sim
(201 speeds, 300 turns each, the first 100 dropped, both directions), through
`compute_simulation` with 2 workers (one thread per direction: the C integrator runs
with the GIL released) and with 1, files written; the AUTO curve for the overlay and
the figure are timed apart.  The target: <= 60 s on 2 cores.  Then the integrator
options on one speed (bench/simulate_options.py).  Reports; asserts nothing.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.plotting_time import plot_bifurcation
from flexmech_auto.simulation import compute_simulation

PARAMS = {"M": 9.2, "R1": 0.087}
SPEEDS = np.round(np.arange(0.30, 0.40 + 1e-9, 0.0005), 10)
TURNS, TRANSIENT = 300, 100


def run(options: bool = True) -> dict:
    work = Path(tempfile.mkdtemp(prefix="bench-simulate-"))
    result = {"speeds": len(SPEEDS), "turns": TURNS, "transient": TRANSIENT, "load_average_before": os.getloadavg()}
    try:
        t0 = time.perf_counter()
        compute_curve("slider_crank", PARAMS, 0.30, 0.40, work / "curve", progress=None)
        result["auto_curve_s"] = time.perf_counter() - t0
        compute_simulation("slider_crank", PARAMS, SPEEDS[:2], None, turns=2, transient=1, progress=None)  # build
        for workers in (2, 1):
            c0, t0 = time.process_time(), time.perf_counter()
            sim = compute_simulation("slider_crank", PARAMS, SPEEDS, work / f"sim{workers}", turns=TURNS,
                                     transient=TRANSIENT, workers=workers, curve_dirs=[work / "curve"], progress=None)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            result[f"workers_{workers}"] = {"wall_s": wall, "cpu_s": cpu, "sweep_s": sim.seconds, **sim.stats,
                                            "failed_speeds": {d: int(np.sum(sw.status != 0))
                                                              for d, sw in sim.sweeps.items()}}
        t0 = time.perf_counter()
        plot_bifurcation(sim, work / "bifurcation.png")
        result["figure_s"] = time.perf_counter() - t0
        periods = {d: {int(p): int(np.sum(sw.period == p)) for p in np.unique(sw.period)} for d, sw in sim.sweeps.items()}
        result["periods"] = periods
        result["chaotic_speeds"] = {d: int(np.sum(sw.lyapunov > 0.01)) for d, sw in sim.sweeps.items()}
    finally:
        shutil.rmtree(work, ignore_errors=True)
    result["load_average_after"] = os.getloadavg()
    w2, w1 = result["workers_2"], result["workers_1"]
    print(f"flexmech simulate slider_crank M = 9.2, R1 = 0.087: {len(SPEEDS)} speeds x {TURNS} turns "
          f"({TRANSIENT} dropped), up and down")
    print(f"  2 workers: {w2['wall_s']:6.2f} s wall ({w2['sweep_s']:.2f} s the sweeps), {w2['cpu_s']:6.2f} s cpu, "
          f"{w2['func_calls']} FUNC calls, {w2['steps']} steps ({w2['rejected_steps']} rejected)")
    print(f"  1 worker:  {w1['wall_s']:6.2f} s wall, {w1['cpu_s']:6.2f} s cpu; speed-up {w1['wall_s'] / w2['wall_s']:.2f}x")
    print(f"  failed speeds (the mechanism cannot assemble: no bounded motion) {w2['failed_speeds']}; "
          f"periods {periods}; exponent > 0.01 at {result['chaotic_speeds']} speeds")
    print(f"  AUTO curve for the overlay {result['auto_curve_s']:.2f} s, bifurcation.png {result['figure_s']:.2f} s; "
          f"load average before {result['load_average_before'][0]:.2f}, after {result['load_average_after'][0]:.2f}")
    if options:
        from bench import simulate_options

        result["options"] = simulate_options.run()
    return result


if __name__ == "__main__":
    run()
