"""Benchmark: whole `flexmech cascade` calls on the M = 9.2 rig (issue 20, item 4).

Windows (both at --levels 3, down to period 8, on a warm model cache):
  * wide: the README's example widened, as a new user runs it:
    ``flexmech cascade slider_crank --set M=9.2 --set mu1=0.085 --set R1=0.087
    --V-min 0.25 --V-max 0.45 --levels 3`` (goal: <= WIDE_GOAL_S on 2 cores);
  * narrow: the window of `make slider_crank` (``studies.experiment.experiment_cascade``:
    the 1 in crank, R1 = 1 / 11.5, between CASCADE_RPM = 700 and 860 rpm of the 38 Hz
    rod), through the same command (goal: <= NARROW_GOAL_S).
Each call is a fresh process (cwd a temporary directory outside the checkout, a fresh
--out): Python start, imports, every AUTO run, the files and the PNG.  One untimed
curve call first fills the model cache; each window runs REPEATS times, best and all.
``python -m bench.cascade narrow`` runs one window.

Reports, per window: seconds, the AUTO runs and their own seconds by branch
(events.json "cost" of each branch directory), the branches (period, points, NTST of
their runs, steps), the unresolved changes and what was cut or dropped as retraced
(cascade.json); the load average before and after.  Asserts nothing: the tests assert
correctness, not timings.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from flexmech_auto.fortfiles import read_constants
from flexmech_auto.physical import PAPER_M_PRINTED, PAPER_MU1, paper_experiment_rig
from flexmech_auto.runner import AutoInstall
from flexmech_auto.studies.experiment import CASCADE_RPM

REPEATS = 1
WIDE_GOAL_S = 90.0
NARROW_GOAL_S = 30.0


def windows() -> dict:
    """The two windows' command-line arguments (after ``cascade slider_crank``)."""
    rig = paper_experiment_rig()
    R1 = rig.crank_ratios[-1]                     # the 1 in crank: 1 / 11.5
    lo, hi = (rig.V_from_rpm(r) for r in CASCADE_RPM)
    return {
        "wide": ["--set", "M=9.2", "--set", "mu1=0.085", "--set", "R1=0.087", "--V-min", "0.25", "--V-max", "0.45",
                 "--levels", "3"],
        "narrow": ["--set", f"M={PAPER_M_PRINTED!r}", "--set", f"mu1={PAPER_MU1!r}", "--set", "F=0.0",
                   "--set", f"R1={R1!r}", "--V-min", repr(lo), "--V-max", repr(hi), "--levels", "3"],
    }


def _call(args: list[str], out: Path, env: dict) -> float:
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "flexmech_auto", "cascade", "slider_crank", *args, "--out", str(out)],
                   check=True, capture_output=True, env=env, cwd=out.parent)
    return time.perf_counter() - start


def _branches(out: Path) -> list[dict]:
    """What each branch's runs cost (its events.json "cost"), its points and NTST."""
    doc = json.loads((out / "cascade.json").read_text())
    rows = []
    for b in doc["branches"]:
        where = out / b["dir"]
        cost = json.loads((where / "events.json").read_text()).get("cost", {})
        ntst = sorted({int(read_constants(c)["NTST"]) for c in (where / "raw").glob("c.in.*")})
        rows.append({"branch": b["branch"], "period": b["period"], "points": b["points"],
                     "auto_runs": cost.get("auto_runs"), "reruns": cost.get("reruns"),
                     "auto_s": round(cost.get("auto_seconds", 0.0), 2), "ntst": ntst,
                     "unresolved": b.get("unresolved"), "retraced": len(b.get("retraced", []))})
    return rows


def run(names: tuple = ("wide", "narrow")) -> dict:
    """Both windows (or those named), as the module docstring says."""
    env = dict(os.environ, AUTO_DIR=str(AutoInstall.locate().root), OMP_NUM_THREADS="1")
    results = {"load_before": os.getloadavg()}
    with tempfile.TemporaryDirectory(prefix="flexmech-bench-cascade-") as tmp:
        tmp = Path(tmp)
        subprocess.run([sys.executable, "-m", "flexmech_auto", "curve", "slider_crank", "--set", "M=9.2",
                        "--set", "R1=0.087", "--V-min", "0.3", "--V-max", "0.31", "--out", str(tmp / "warm")],
                       check=True, capture_output=True, env=env, cwd=tmp)          # warms the model cache
        for name, args in windows().items():
            if name not in names:
                continue
            out = tmp / name
            times = [_call(args, out, env) for _ in range(REPEATS)]
            doc = json.loads((out / "cascade.json").read_text())
            row = {"seconds": round(min(times), 1), "all": [round(t, 1) for t in times],
                   "goal_s": WIDE_GOAL_S if name == "wide" else NARROW_GOAL_S,
                   "branches": _branches(out), "unresolved": len(doc.get("unresolved", [])),
                   "dropped": len(doc.get("dropped", [])), "auto_runs": doc["cost"].get("auto_runs"),
                   "flips": [[s["periods"], [round(v, 6) for v in s["V"]]] for s in doc["sequences"]]}
            row["within"] = row["seconds"] <= row["goal_s"]
            results[name] = row
            print(f"[bench cascade] {name}: {row['seconds']} s (goal {row['goal_s']:g}), "
                  f"{len(row['branches'])} branches, {row['unresolved']} unresolved", file=sys.stderr)
    results["load_after"] = os.getloadavg()
    return results


if __name__ == "__main__":
    print(json.dumps(run(tuple(sys.argv[1:]) or ("wide", "narrow")), indent=2, default=str))
