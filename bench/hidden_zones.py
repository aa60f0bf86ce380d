"""Benchmark: narrow flip zones (issue 19, item 2) on the seeded light-slider family of
tests/hidden_family.py, the pipeline's flips against the dense scipy referee, and the
public reproducer's whole curve with its time.

    .venv/bin/python -m bench hidden_zones    # N_CASES drawn cases and the THRESHOLD ladder, ~10 min

Measured 2026-12-21 on 2 busy cores (load 5-8): the drawn cases lz00-lz03 have zones 1.35e-2
- 2.26e-2 wide (F of both signs), the ladder 3.42e-3, 1.48e-3, 9.50e-4, 5.03e-4 (F > 0) and
4.20e-3, 2.94e-3, 2.01e-3 (F < 0); the pipeline found every flip of the referee, none
other, worst |dV| 8.7e-7 (one case at a time: tests/hidden_family.py's `compare`).

Prints, per case, the referee's flips and the pipeline's, what was missed or spurious, the
worst |dV| and the zone widths; then the family's totals (size, worst |dV|, narrowest zone
found, narrowest missed).  Asserts nothing (tests/test_hidden_zones.py asserts a few cases).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

TESTS = Path(__file__).resolve().parent.parent / "tests"
N_CASES = int(os.environ.get("HIDDEN_ZONES_CASES", "12"))
REPRODUCER = {"M": 1.5, "mu1": 0.0395, "R1": 0.09, "F": 0.015}


def run() -> dict:
    sys.path.insert(0, str(TESTS))
    from hidden_family import THRESHOLD, compare, draw_family            # tests' helpers: the referee

    from flexmech_auto.continuation.curve import compute_curve

    out = Path(tempfile.mkdtemp(prefix="bench_hidden_"))
    t = time.perf_counter()
    curve = compute_curve("slider_crank", REPRODUCER, 0.1, 1.35, out / "reproducer", progress=None)
    reproducer = {"seconds": time.perf_counter() - t,
                  "flips": [round(e.V, 6) for e in curve.events_of("PD") if 0.55 < e.V < 0.68],
                  "unresolved": len(curve.unresolved)}
    print(f"reproducer {REPRODUCER}: flips in 0.55-0.68 {reproducer['flips']}, "
          f"{reproducer['unresolved']} unresolved, {reproducer['seconds']:.2f} s")
    results = []
    for case in draw_family(N_CASES) + THRESHOLD:
        c = compare(case, out / case.name)
        print("  " + c.summary(), flush=True)
        results.append(c)
    found = [w for c in results for w in c.found_zones]
    summary = {
        "reproducer": reproducer,
        "cases": len(results),
        "referee_flips": sum(len(c.referee) for c in results),
        "missed": sum(len(c.missed) for c in results),
        "spurious": sum(len(c.spurious) for c in results),
        "worst_dV": max((c.worst_dV for c in results), default=0.0),
        "zones": sum(len(c.zones) for c in results),
        "narrowest_zone_found": min(found, default=None),
        "pipeline_seconds_max": max((c.seconds["pipeline"] for c in results), default=0.0),
    }
    print(summary)
    return summary


if __name__ == "__main__":
    print(run())
