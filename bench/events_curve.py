"""Benchmark: the whole `flexmech curve` call, with every stability change accounted for,
next to the same call before the events rework (issue 9), in one run.

Cases: the issue's reproducer (slider-crank M = 5, mu1 = 0.05, R1 = 0.1: a flip right
before a fold, a fold AUTO located 0.74 off +1, a fold reported 17 times) and the paper's
Fig. 4 curves (M = 2, mu1 = 0.085, R1 = 0.04, 0.08, 0.2).  Each call is a fresh process
on a warm model cache (one untimed call first), as a user runs it: imports, parameter
checks, every AUTO run, the files and the PNG.  The baseline is the package at
BASELINE (a git worktree, same venv, same AUTO build), when git can make one.

Reports seconds (best of REPEATS), the ratio new / baseline, what AUTO's runs took by
their own count (events.json "cost"), and the events, rejected labels and unresolved
changes.  Asserts nothing: tests assert correctness, not timings.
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

from flexmech_auto.runner import AutoInstall

ROOT = Path(__file__).resolve().parent.parent
# The last commit before the events rework of issue 9 (one boolean of stability per point).
BASELINE = "f821bc9"
REPEATS = 3
CASES = {
    "issue 9 reproducer (M 5, mu1 0.05, R1 0.1)": ["--set", "M=5", "--set", "mu1=0.05", "--set", "R1=0.1"],
    "paper Fig. 4 R1 = 0.04": ["--set", "R1=0.04", "--set", "M=2", "--set", "mu1=0.085"],
    "paper Fig. 4 R1 = 0.08": ["--set", "R1=0.08", "--set", "M=2", "--set", "mu1=0.085"],
    "paper Fig. 4 R1 = 0.2": ["--set", "R1=0.2", "--set", "M=2", "--set", "mu1=0.085"],
}
# The budget for the reproducer's whole call on 2 cores.
BUDGET_SECONDS = 3.0


def _call(pythonpath: Path, args: list[str], out: Path, env: dict) -> float:
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    # run outside the checkout: `python -m` puts the working directory first on sys.path
    subprocess.run([sys.executable, "-m", "flexmech_auto", "curve", "slider_crank", *args, "--out", str(out)],
                   check=True, capture_output=True, env={**env, "PYTHONPATH": str(pythonpath)}, cwd=out.parent)
    return time.perf_counter() - start


def _baseline(tmp: Path) -> Path | None:
    where = tmp / "baseline"
    done = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(where), BASELINE],
                          capture_output=True)
    return where if done.returncode == 0 else None


def run() -> dict:
    env = dict(os.environ, AUTO_DIR=str(AutoInstall.locate().root), OMP_NUM_THREADS="1")
    results = {}
    with tempfile.TemporaryDirectory(prefix="flexmech-bench-events-") as tmp:
        tmp = Path(tmp)
        base = _baseline(tmp)
        try:
            for name, args in CASES.items():
                row = {}
                for label, tree in (("new", ROOT), ("baseline", base)):
                    if tree is None:
                        continue
                    out = tmp / f"{label}-out"
                    _call(tree, args, out, env)                        # warms the model cache
                    row[f"{label}_s"] = min(_call(tree, args, out, env) for _ in range(REPEATS))
                    doc = json.loads((out / "events.json").read_text())
                    row[f"{label}_events"] = len(doc["events"])
                    if label == "new":
                        row.update(auto_runs=doc["cost"]["auto_runs"], reruns=doc["cost"]["reruns"],
                                   auto_s=round(doc["cost"]["auto_seconds"], 3), rejected=len(doc["rejected"]),
                                   unresolved=len(doc["unresolved"]))
                if "baseline_s" in row:
                    row["new_over_baseline"] = round(row["new_s"] / row["baseline_s"], 3)
                row = {k: round(v, 3) if isinstance(v, float) else v for k, v in row.items()}
                results[name] = row
                print(f"[bench events_curve] {name}: {row}", file=sys.stderr)
        finally:
            if base is not None:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], capture_output=True)
    first = next(iter(results.values()))
    results["budget"] = {"reproducer_whole_call_s": first["new_s"], "budget_s": BUDGET_SECONDS,
                         "within": first["new_s"] <= BUDGET_SECONDS}
    return results
