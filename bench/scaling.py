"""Benchmark: how sweeps and single curves scale (slider-crank, M = 2, mu1 = 0.085).

Measured side by side in one run (configurations interleaved, round after round):
  * sweeps: `run_sweep` over 2, 4 and 8 crank lengths spread over R1 = 0.02 ... 0.24 (V
    0.2 ... 1.4), with workers = 1 (in-process, one curve after another) and workers = 2
    (the local process pool), each into a fresh directory (a finished case is resumed,
    not rerun); best of SWEEP_REPEATS; the speed-up of 2 workers.
  * dask: the 4-curve sweep on a `distributed.LocalCluster` (2 worker processes, one
    thread each) through ``scheduler=cluster.scheduler_address``, against the local pool
    with workers = 2 on the same sweep; the cluster's start is timed on its own, and the
    first sweep on a fresh cluster (its workers import the package) is reported apart.
  * NTST: one curve (R1 = 0.04, V 0.1 ... 1.35) with ``sweep_overrides={"NTST": n}`` for
    n = 40 (the default), 80, 120: seconds of `compute_curve` and of its AUTO runs
    (events.json "cost"), best of CURVE_REPEATS.
  * modes: the same curve of `slider_crank` (1 bending mode), `slider_crank_2mode` and
    `slider_crank_3mode` (derived on demand; each model is prepared untimed first), with
    the state dimension of each.  Besides the call and its AUTO runs (a curve may run more
    homotopies at further seed speeds, in parallel), the sweep run's own cost is AUTO's
    "Total Time" in its stdout (CPU seconds), the same run for every model.
Growth is stated as the exponent of a power law through the ends (time ~ NTST^a,
time ~ NDIM^b).  Reports times and ratios; asserts nothing.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.maps.sweep import run_sweep
from flexmech_auto.runner import AutoInstall

SWEEP_VALUES = {"M": 2.0, "mu1": 0.085}
SWEEP_V = (0.2, 1.4)
SWEEP_SIZES = (2, 4, 8)
SWEEP_WORKERS = (1, 2)
SWEEP_REPEATS = 2
DASK_CURVES = 4
DASK_REPEATS = 2
CURVE_VALUES = {"R1": 0.04, "M": 2.0, "mu1": 0.085}
CURVE_V = (0.1, 1.35)
NTST_VALUES = (40, 80, 120)
MODE_MODELS = ("slider_crank", "slider_crank_2mode", "slider_crank_3mode")
CURVE_REPEATS = 3


def crank_lengths(n: int) -> list[float]:
    """n crank lengths spread evenly over 0.02 ... 0.24."""
    return [round(float(r), 4) for r in np.linspace(0.02, 0.24, n)]


class Fresh:
    """Fresh output directories under one temporary root."""

    def __init__(self, root: Path):
        self.root, self.k = root, 0

    def __call__(self, tag: str) -> Path:
        self.k += 1
        return self.root / f"{tag}-{self.k}"


def _sweep(fresh: Fresh, n: int, install, **kwargs) -> tuple[float, list, list]:
    """Seconds of one sweep into a fresh directory, each case's status and AUTO seconds."""
    out = fresh(f"sweep{n}")
    t0 = time.perf_counter()
    _, cases = run_sweep("slider_crank", SWEEP_VALUES, crank_lengths(n), *SWEEP_V, out, install=install,
                         progress=None, **kwargs)
    seconds = time.perf_counter() - t0
    auto = []
    for c in cases:
        try:
            auto.append(json.loads((c.out / "events.json").read_text())["cost"]["auto_seconds"])
        except (OSError, ValueError, KeyError):
            auto.append(None)
    return seconds, [c.status for c in cases], auto


def sweeps(fresh: Fresh, install) -> dict:
    times = {(n, w): [] for n in SWEEP_SIZES for w in SWEEP_WORKERS}
    statuses, auto = {}, {}
    for _ in range(SWEEP_REPEATS):
        for n in SWEEP_SIZES:
            for w in SWEEP_WORKERS:
                seconds, status, cost = _sweep(fresh, n, install, workers=w)
                times[(n, w)].append(seconds)
                statuses[(n, w)] = status
                if w == 1:
                    auto[n] = cost
    table = {}
    for n in SWEEP_SIZES:
        row = {f"workers_{w}_s": min(times[(n, w)]) for w in SWEEP_WORKERS}
        row.update({f"workers_{w}_all_s": times[(n, w)] for w in SWEEP_WORKERS})
        row["speedup_2_workers"] = row["workers_1_s"] / row["workers_2_s"]
        row["per_curve_1_worker_s"] = row["workers_1_s"] / n
        row["per_curve_2_workers_s"] = row["workers_2_s"] / n
        row["failed"] = sum(s == "failed" for w in SWEEP_WORKERS for s in statuses[(n, w)])
        row["R1"] = crank_lengths(n)
        # the cases' own AUTO seconds (the last 1-worker sweep): 2 workers cannot beat
        # max(sum / 2, longest) of these
        cost = [a for a in auto[n] if a is not None]
        row["case_auto_s"] = auto[n]
        row["case_auto_sum_s"] = sum(cost)
        row["case_auto_longest_s"] = max(cost, default=0.0)
        table[n] = row
    return table


def dask_against_pool(fresh: Fresh, install) -> dict:
    try:
        from distributed import LocalCluster
    except ImportError as err:           # the optional extra 'dask' is not installed
        return {"error": f"distributed not importable: {err}"}
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    t_start = time.perf_counter() - t0
    dask_s, pool_s, status = [], [], {}
    try:
        for _ in range(DASK_REPEATS):
            seconds, status["dask"], _ = _sweep(fresh, DASK_CURVES, install, scheduler=cluster.scheduler_address)
            dask_s.append(seconds)
            seconds, status["pool"], _ = _sweep(fresh, DASK_CURVES, install, workers=2)
            pool_s.append(seconds)
    finally:
        t0 = time.perf_counter()
        cluster.close()
        t_close = time.perf_counter() - t0
    warm = dask_s[1:] or dask_s
    return {"curves": DASK_CURVES, "cluster_start_s": t_start, "cluster_close_s": t_close,
            "dask_first_sweep_s": dask_s[0], "dask_warm_sweep_s": min(warm), "dask_all_s": dask_s,
            "pool_2_workers_s": min(pool_s), "pool_all_s": pool_s,
            "dask_warm_over_pool": min(warm) / min(pool_s),
            "dask_first_plus_start_over_pool": (dask_s[0] + t_start) / min(pool_s),
            "failed": {k: sum(s == "failed" for s in v) for k, v in status.items()}}


def _curve(fresh: Fresh, model: str, install, **kwargs) -> dict:
    out = fresh(model)
    t0 = time.perf_counter()
    curve = compute_curve(model, CURVE_VALUES, *CURVE_V, out, install=install, progress=None, **kwargs)
    seconds = time.perf_counter() - t0
    cost = json.loads((out / "events.json").read_text())["cost"]
    return {"s": seconds, "auto_s": cost["auto_seconds"], "auto_runs": cost["auto_runs"], "reruns": cost["reruns"],
            "sweep_total_time_s": _total_time(out / "raw" / "stdout.sweep"),
            "points": len(curve.V), "events": [(e.type, round(e.V, 6)) for e in curve.events],
            "unresolved": len(curve.unresolved)}


def _total_time(stdout: Path) -> float | None:
    """AUTO's own "Total Time" (CPU seconds) of one run, from its terminal output."""
    try:
        lines = [line for line in stdout.read_text().splitlines() if "Total Time" in line]
    except OSError:
        return None
    return float(lines[-1].split()[-1]) if lines else None


def _best(runs: list[dict]) -> dict:
    best = min(runs, key=lambda r: r["s"])
    return {**best, "all_s": [r["s"] for r in runs], "median_s": float(np.median([r["s"] for r in runs]))}


def _exponent(x0: float, x1: float, y0: float, y1: float) -> float:
    return math.log(y1 / y0) / math.log(x1 / x0)


def curves(fresh: Fresh, install) -> dict:
    ndim, errors = {}, {}
    for name in MODE_MODELS:                               # derive / build once, untimed
        try:
            ndim[name] = prepare_model(name, install).layout.ndim
        except Exception as err:  # a model that cannot be made is reported, the rest go on
            errors[name] = f"{type(err).__name__}: {err}"
    by_ntst = {n: [] for n in NTST_VALUES}
    by_model = {name: [] for name in ndim}
    for _ in range(CURVE_REPEATS):
        for n in NTST_VALUES:
            if n == 40 and "slider_crank" in by_model:      # the default NTST is the 1-mode curve
                continue
            by_ntst[n].append(_curve(fresh, "slider_crank", install, sweep_overrides={"NTST": n}))
        for name in list(by_model):
            try:
                by_model[name].append(_curve(fresh, name, install))
            except Exception as err:
                errors[name] = f"{type(err).__name__}: {err}"
                del by_model[name]
    if "slider_crank" in by_model:
        by_ntst[40] = by_model["slider_crank"]
    ntst = {n: _best(r) for n, r in by_ntst.items() if r}
    modes = {name: {**_best(r), "ndim": ndim[name]} for name, r in by_model.items() if r}
    growth = {}
    lo, hi = NTST_VALUES[0], NTST_VALUES[-1]
    if lo in ntst and hi in ntst:
        growth["ntst_exponent_call"] = _exponent(lo, hi, ntst[lo]["s"], ntst[hi]["s"])
        growth["ntst_exponent_auto"] = _exponent(lo, hi, ntst[lo]["auto_s"], ntst[hi]["auto_s"])
    names = [n for n in MODE_MODELS if n in modes]
    if len(names) >= 2:
        a, b = modes[names[0]], modes[names[-1]]
        growth["ndim_exponent_call"] = _exponent(a["ndim"], b["ndim"], a["s"], b["s"])
        growth["ndim_exponent_auto"] = _exponent(a["ndim"], b["ndim"], a["auto_s"], b["auto_s"])
        if a["sweep_total_time_s"] and b["sweep_total_time_s"]:
            growth["ndim_exponent_sweep_run"] = _exponent(a["ndim"], b["ndim"], a["sweep_total_time_s"],
                                                          b["sweep_total_time_s"])
    if lo in ntst and hi in ntst and ntst[lo]["sweep_total_time_s"] and ntst[hi]["sweep_total_time_s"]:
        growth["ntst_exponent_sweep_run"] = _exponent(lo, hi, ntst[lo]["sweep_total_time_s"],
                                                      ntst[hi]["sweep_total_time_s"])
    return {"ntst": ntst, "modes": modes, "growth": growth, "errors": errors}


def run() -> dict:
    install = AutoInstall.locate()
    prepare_model("slider_crank", install)
    load_before = os.getloadavg()
    root = Path(tempfile.mkdtemp(prefix="flexmech-bench-scaling-"))
    fresh = Fresh(root)
    try:
        t0 = time.perf_counter()
        sweep_table = sweeps(fresh, install)
        t_sweeps = time.perf_counter() - t0
        dask = dask_against_pool(fresh, install)
        single = curves(fresh, install)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    load_after = os.getloadavg()

    print(f"machine load (1, 5, 15 min) before {load_before}, after {load_after}")
    print(f"sweeps of slider_crank, M = 2, mu1 = 0.085, V {SWEEP_V[0]}..{SWEEP_V[1]} (best of {SWEEP_REPEATS}, "
          f"{t_sweeps:.0f} s in all)")
    print("  curves   1 worker   2 workers   speed-up   per curve (1 / 2 workers)   cases' AUTO: sum, longest")
    for n, row in sweep_table.items():
        print(f"  {n:6d}   {row['workers_1_s']:7.2f} s  {row['workers_2_s']:7.2f} s   {row['speedup_2_workers']:6.2f}x"
              f"    {row['per_curve_1_worker_s']:.2f} / {row['per_curve_2_workers_s']:.2f} s"
              f"              {row['case_auto_sum_s']:.2f}, {row['case_auto_longest_s']:.2f} s"
              + (f"   ({row['failed']} failed)" if row["failed"] else ""))
    if "error" in dask:
        print(f"  dask: {dask['error']}")
    else:
        print(f"  dask LocalCluster (2 processes x 1 thread), {dask['curves']} curves: start {dask['cluster_start_s']:.2f} s, "
              f"first sweep {dask['dask_first_sweep_s']:.2f} s, warm sweep {dask['dask_warm_sweep_s']:.2f} s; local pool "
              f"(2 workers) {dask['pool_2_workers_s']:.2f} s; dask warm / pool {dask['dask_warm_over_pool']:.2f}")
    print(f"one curve, R1 = 0.04, V {CURVE_V[0]}..{CURVE_V[1]} (compute_curve in-process, best of {CURVE_REPEATS})")
    for n, r in single["ntst"].items():
        print(f"  NTST {n:4d}: {r['s']:6.3f} s, AUTO {r['auto_s']:6.3f} s ({r['auto_runs']} runs; the sweep run "
              f"{r['sweep_total_time_s']} s AUTO Total Time), {r['points']} points, "
              f"events {r['events']}")
    for name, r in single["modes"].items():
        print(f"  {name:20s} NDIM {r['ndim']}: {r['s']:6.3f} s, AUTO {r['auto_s']:6.3f} s ({r['auto_runs']} runs; the "
              f"sweep run {r['sweep_total_time_s']} s AUTO Total Time), "
              f"{r['points']} points, events {r['events']}")
    for k, v in single["growth"].items():
        print(f"  {k}: {v:.2f}")
    for name, err in single["errors"].items():
        print(f"  {name}: {err}")
    return {"sweeps": {str(n): row for n, row in sweep_table.items()}, "sweeps_total_s": t_sweeps,
            "dask": dask, "ntst": {str(n): r for n, r in single["ntst"].items()}, "modes": single["modes"],
            "growth": single["growth"], "errors": single["errors"],
            "loadavg_before": load_before, "loadavg_after": load_after}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2, default=str))
    sys.exit(0)
