"""Benchmark: the user's whole `flexmech curve` call against a careful stand-alone AUTO run.

The curve: ``flexmech curve slider_crank --set R1=0.04 --set M=2 --set mu1=0.085`` (V from
0.1 to 1.35, the CLI's defaults; paper Fig. 4, M = 2, mu1 = 0.085).  The goal ("speed"
issue): a warm call is at least GOAL_RATIO times faster than a careful stand-alone AUTO
run of the same curve, and takes at most GOAL_SECONDS with the PNG written.

Measured side by side in one run (warm calls and careful runs interleaved):
  * warm: the `flexmech` console script next to this interpreter, as a user runs it (cwd
    a temporary directory outside the checkout, a fresh --out each time), wall clock of
    the whole process: Python start, imports, AUTO, files, PNG.  One untimed call first
    fills the model cache; best and median of WARM_REPEATS.
  * cold: the same call with FLEXMECH_CACHE an empty directory (the model derived with
    SymPy, its C rendered and compiled), COLD_REPEATS times, each with its own empty cache.
  * careful: what an AUTO user does by hand with the same generated executable: the
    homotopy R1 0 -> 0.04 at V = 0.1, then the sweep in V with NTST 120, DSMAX = DS =
    2.5e-3, JAC 0 (AUTO differences FUNC for the Jacobian) and NMX 20000, everything else
    as the pipeline's sweep (the homotopy uses NTST 120 and JAC 0 too).  Only the AUTO
    processes' wall time is counted (bare subprocesses in a directory with fort.2/fort.3),
    the generous side for the stand-alone run; best and median of CAREFUL_REPEATS.  Its
    LP/PD labels are listed next to the call's events.
  * the ratio careful / warm, best against best and median against median, each against
    GOAL_RATIO, and the warm call against GOAL_SECONDS.
  * map: the default Fig. 5 map, the whole warm ``flexmech boundaries`` call of MAP_CALL
    (paper Fig. 5: M = 2, mu1 = 0.085, R1 0.01-0.25, V 0.2-1.4; 4 seed curves, the
    curves its loci ask for, the loci), MAP_REPEATS times interleaved with the careful
    runs, and its ratio to the one careful curve (issue 22: at most GOAL_MAP_RATIO).
  * breakdown of one warm call (a fresh process with time marks, median of
    BREAKDOWN_REPEATS): Python start, imports, compute_curve (of which AUTO, events.json
    "cost"), waiting for the plotting warm-up thread, plotting, and the rest up to exit.
  * the floor (`floor`): AUTO runs and process starts of the call, the cost of one AUTO
    process start (NMX = 1), continuation steps and Newton iterations (the d. file), the
    cost of one FUNC call with and without its Jacobian (a tight C loop over the sweep's
    orbits, compiled with the pipeline's flags), FUNC calls counted and timed inside AUTO
    (the same model with a counting FUNC), and the estimate FUNC cost x calls next to the
    AUTO time of the sweep (bare runs of the call's own constants) and the best warm call.
The machine's load average before and after is reported: other processes on its cores
slow every number here.

Reports times and ratios; asserts nothing (tests assert correctness, not timings).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexmech_auto.continuation.constants import homotopy_constants, sweep_constants
from flexmech_auto.fortfiles import read_constants, read_fort7, read_fort8
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.continuation.constants import write_constants
from flexmech_auto.runner import AutoInstall, Toolchain, build_executable, run_auto

MODEL = "slider_crank"
VALUES = {"R1": 0.04, "M": 2.0, "mu1": 0.085}
V_MIN, V_MAX, AMP_MAX = 0.1, 1.35, 0.5          # the CLI's defaults
CALL = ["curve", MODEL, "--set", "R1=0.04", "--set", "M=2", "--set", "mu1=0.085"]
WARM_REPEATS = 7
COLD_REPEATS = 2
CAREFUL_REPEATS = 3
BREAKDOWN_REPEATS = 3
START_REPEATS = 7
CAREFUL = dict(NTST=120, DSMAX=2.5e-3, DS=2.5e-3, JAC=0, NMX=20000)
GOAL_RATIO = 8.0                 # issue 22, item 7 (was 5 in the speed issue)
MAP_CALL = ["boundaries", MODEL, "--set", "M=2", "--set", "mu1=0.085", "--R1", "0.01:0.25", "--V-min", "0.2",
            "--V-max", "1.4"]
MAP_REPEATS = 3
GOAL_MAP_RATIO = 1.5             # issue 22, item 7: the map / the careful curve
GOAL_SECONDS = 0.8
# seconds of calls per kind in the tight C loop of FUNC
FUNC_LOOP_SECONDS = 1.0


def flexmech_command() -> Path:
    """The `flexmech` console script of this interpreter's environment."""
    return Path(sys.executable).parent / "flexmech"


def _call(out: Path, env: dict, cwd: Path, call: list[str] = CALL) -> float:
    """Wall seconds of one `flexmech` process (`call`, the curve) into the fresh directory `out`."""
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    subprocess.run([str(flexmech_command()), *call, "--out", str(out)], check=True, capture_output=True,
                   env=env, cwd=cwd)
    return time.perf_counter() - start


def bare_auto(exe: Path, constants: Path, workdir: Path, restart: Path | None = None,
              env: dict | None = None) -> float:
    """Run an AUTO executable once in `workdir` (fort.2, optional fort.3), as by hand; the
    process's wall seconds.  fort.7/8/9 stay in `workdir`."""
    shutil.rmtree(workdir, ignore_errors=True)
    workdir.mkdir(parents=True)
    shutil.copyfile(constants, workdir / "fort.2")
    if restart is not None:
        shutil.copyfile(restart, workdir / "fort.3")
    env = dict(env or os.environ, OMP_NUM_THREADS="1")
    start = time.perf_counter()
    subprocess.run([str(exe)], cwd=workdir, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def careful_constants(layout) -> tuple:
    """(homotopy, sweep) constants of the careful stand-alone run."""
    start = {"V": V_MIN, "M": VALUES["M"], "mu1": VALUES["mu1"], "F": 0.0, "R1": 0.0}
    c1 = homotopy_constants(layout, "R1", VALUES["R1"]).with_(PAR=start, NTST=CAREFUL["NTST"], JAC=CAREFUL["JAC"])
    c2 = sweep_constants(layout, "V", V_MIN, V_MAX, AMP_MAX, irs="UZ1").with_(**CAREFUL)
    return c1, c2


def careful_run(model, work: Path) -> dict:
    """One careful stand-alone run (homotopy, then sweep): AUTO wall seconds and labels."""
    c1, c2 = careful_constants(model.layout)
    work.mkdir(parents=True, exist_ok=True)
    h = bare_auto(model.executable, write_constants(c1, work / "c.careful.homotopy"), work / "homotopy")
    s = bare_auto(model.executable, write_constants(c2, work / "c.careful.sweep"), work / "sweep",
                  restart=work / "homotopy" / "fort.8")
    events, points = [], 0
    for branch in read_fort7(work / "sweep" / "fort.7"):
        V = branch.column("V")
        points += len(branch)
        events += [(t, float(V[i])) for i, t in enumerate(branch.type_names) if t in ("LP", "PD")]
    return {"homotopy_s": h, "sweep_s": s, "auto_s": h + s, "events": events, "points": points}


def compare_events(call: list[tuple[str, float]], careful: list[tuple[str, float]]) -> dict:
    """Each event of the call next to the careful run's nearest label of its type."""
    rows, worst = [], 0.0
    for kind, V in call:
        same = [v for k, v in careful if k == kind]
        near = min(same, key=lambda v: abs(v - V)) if same else None
        diff = None if near is None else abs(near - V)
        worst = max(worst, diff) if diff is not None else float("inf")
        rows.append({"type": kind, "call_V": V, "careful_V": near, "abs_diff": diff})
    kinds = sorted(k for k, _ in call) == sorted(k for k, _ in careful)
    return {"pairs": rows, "same_types_and_counts": kinds, "max_abs_diff_V": worst if rows else None}


# A fresh process with time marks around the phases of one warm call.
BREAKDOWN_CHILD = r"""
import json, sys, threading, time
marks = [["python started", time.time()]]
def mark(name):
    marks.append([name, time.time()])
import flexmech_auto.cli as cli
mark("import flexmech_auto.cli")
import flexmech_auto.continuation.curve as pipeline
try:                                  # the CLI may reach compute_curve through the Python API
    import flexmech_auto.api as api
except ImportError:
    api = None
mark("import flexmech_auto.continuation.curve and .api (numpy, the analysis)")
real_curve = pipeline.compute_curve
def compute_curve(*args, **kwargs):
    mark("argument parsing, AutoInstall.locate, warm-up thread start")
    result = real_curve(*args, **kwargs)
    mark("compute_curve")
    for t in threading.enumerate():
        if t.name == "flexmech-plotting":
            t.join()
    mark("waiting for the plotting warm-up thread")
    import flexmech_auto.plotting as plotting
    mark("import flexmech_auto.plotting (left over)")
    real_plot = plotting.plot_resonance_curves
    def plot(*a, **k):
        mark("the title string")
        out = real_plot(*a, **k)
        mark("plot_resonance_curves (figure, PNG)")
        return out
    plotting.plot_resonance_curves = plot
    return result
pipeline.compute_curve = compute_curve
if api is not None and getattr(api, "compute_curve", None) is real_curve:
    api.compute_curve = compute_curve
marks_file = sys.argv[1]
sys.argv = ["flexmech", *json.loads(sys.argv[2])]
code = getattr(cli, "command", cli.main)()     # as the console script: command() where there is one
mark("printing, main returned")
with open(marks_file, "w") as f:
    json.dump(marks, f)
raise SystemExit(code)
"""


def breakdown(tmp: Path) -> dict:
    """Median seconds of each phase of a warm call over BREAKDOWN_REPEATS fresh processes."""
    script = tmp / "breakdown_child.py"
    script.write_text(BREAKDOWN_CHILD)
    runs = []
    for k in range(BREAKDOWN_REPEATS):
        out = tmp / f"breakdown-out{k}"
        shutil.rmtree(out, ignore_errors=True)
        marks_file = tmp / f"breakdown{k}.marks.json"
        t0 = time.time()
        subprocess.run([sys.executable, str(script), str(marks_file), json.dumps(CALL + ["--out", str(out)])], check=True,
                       capture_output=True, cwd=tmp)
        t_end = time.time()
        marks = json.loads(marks_file.read_text())
        cost = json.loads((out / "events.json").read_text())["cost"]
        phases = {"python start (spawn to the first line)": marks[0][1] - t0}
        for (_, a), (name, b) in zip(marks, marks[1:]):
            phases[name] = b - a
        phases["interpreter exit"] = t_end - marks[-1][1]
        phases["total"] = t_end - t0
        if "compute_curve" in phases:
            phases["  of compute_curve: AUTO runs (events.json cost)"] = cost["auto_seconds"]
            phases["  of compute_curve: the rest (parsing, analysis, files)"] = phases["compute_curve"] - cost["auto_seconds"]
        runs.append(phases)
    names = list(dict.fromkeys(n for r in runs for n in r))
    return {n: statistics.median(r[n] for r in runs if n in r) for n in names}


# ---------------------------------------------------------------------------------------
# The floor: what one warm curve cannot go below with this AUTO and this FUNC
# ---------------------------------------------------------------------------------------

# A tight loop over FUNC (with and without dfdu) and over a no-op through the same pointer.
FUNC_DRIVER_C = r"""
#define WRAPPER
#include "auto_f2c.h"
#include <time.h>
extern const user_function_list user;
double getp(const char *code, integer ic, const doublereal *u) { (void)code; (void)ic; (void)u; return 0.0; }
static int noop(integer ndim, const doublereal *u, const integer *icp, const doublereal *par, integer ijac,
                doublereal *f, doublereal *dfdu, doublereal *dfdp)
{ (void)u; (void)icp; (void)par; (void)ijac; (void)dfdu; (void)dfdp; f[0] = (double)ndim; return 0; }
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv)
{
    /* argv[1]: "ndim npar n" then n rows of ndim state values and npar parameters */
    FILE *in = fopen(argv[1], "r");
    double seconds = argc > 2 ? atof(argv[2]) : 1.0;
    int ndim, npar, n;
    if (!in || fscanf(in, "%d %d %d", &ndim, &npar, &n) != 3) return 2;
    double *u = malloc(sizeof(double) * ndim * n), *par = malloc(sizeof(double) * npar * n);
    for (int k = 0; k < n; ++k) {
        for (int i = 0; i < ndim; ++i) if (fscanf(in, "%lf", &u[k * ndim + i]) != 1) return 2;
        for (int i = 0; i < npar; ++i) if (fscanf(in, "%lf", &par[k * npar + i]) != 1) return 2;
    }
    double *f = calloc(ndim, sizeof(double)), *dfdu = calloc(ndim * ndim, sizeof(double));
    double *dfdp = calloc(ndim * npar, sizeof(double));
    int icp[2] = {2, 11};
    user_func_t *fns[3] = {user.func, user.func, noop};
    const int ijac[3] = {0, 1, 0};
    const char *names[3] = {"func", "func_jac", "noop"};
    double sink = 0.0;
    for (int w = 0; w < 3; ++w) {
        double best = 1e30;
        for (int rep = 0; rep < 5; ++rep) {          /* best of 5 rounds of seconds / 5 each */
            long calls = 0;
            double t0 = now(), t;
            do {
                for (int k = 0; k < n; ++k) {
                    fns[w](ndim, u + k * ndim, icp, par + k * npar, ijac[w], f, dfdu, dfdp);
                    sink += f[0] + dfdu[0];
                }
                calls += n;
                t = now() - t0;
            } while (t < seconds / 5);
            if (t / calls < best) best = t / calls;
        }
        printf("%s %.6e\n", names[w], best);
    }
    fprintf(stderr, "%g\n", sink);
    return 0;
}
"""

# The model's FUNC counted and timed inside AUTO: the model file is included with its own
# `user` table renamed, and this file's table points AUTO at counted_func instead.  The
# counts and seconds are written at exit to $FM_COUNT_FILE.
COUNTING_C = r"""
#define user fm_model_user
#include MODEL_C
#undef user
#include <time.h>
static long long fm_calls[2];
static double fm_seconds[2];
static double fm_now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static int counted_func(integer ndim, const doublereal *u, const integer *icp, const doublereal *par, integer ijac,
                        doublereal *f, doublereal *dfdu, doublereal *dfdp)
{
    double t0 = fm_now();
    int r = func(ndim, u, icp, par, ijac, f, dfdu, dfdp);
    fm_seconds[ijac != 0] += fm_now() - t0;
    fm_calls[ijac != 0] += 1;
    return r;
}
const user_function_list user = { counted_func, stpnt, bcnd, icnd, fopt, pvls, 0 };
__attribute__((destructor)) static void fm_report(void)
{
    const char *path = getenv("FM_COUNT_FILE");
    FILE *out = path ? fopen(path, "w") : NULL;
    if (!out) return;
    double t0 = fm_now(), t1 = t0;
    for (int k = 0; k < 100000; ++k) t1 = fm_now();          /* the cost of one fm_now() */
    fprintf(out, "%lld %lld %.9e %.9e %.9e\n", fm_calls[0], fm_calls[1], fm_seconds[0], fm_seconds[1],
            (t1 - t0) / 100000);
    fclose(out);
}
"""


def newton_iterations(d_file: Path) -> dict:
    """From a d. file (fort.9): rows of AUTO's iteration tables (``BR PT IT PAR L2-NORM``):
    IT = 0 rows are predictors (one per step attempt, special-point location included),
    IT >= 1 rows are Newton corrections; and the "Iterations" line of each converged point."""
    predictors = corrections = 0
    per_point = []
    in_table = False
    for line in d_file.read_text().splitlines():
        if line.split()[:3] == ["BR", "PT", "IT"]:
            in_table = True
            continue
        fields = line.split()
        if in_table and len(fields) == 5 and all(re.fullmatch(r"-?\d+", f) for f in fields[:3]):
            if int(fields[2]) == 0:
                predictors += 1
            else:
                corrections += 1
            continue
        in_table = False
        if "Iterations   :" in line:
            per_point.append(int(line.split(":")[1]))
    return {"predictors": predictors, "newton_corrections": corrections, "converged_points": len(per_point),
            "mean_iterations_per_point": float(np.mean(per_point)) if per_point else None}


def _compile(sources: list[Path], out: Path, install: AutoInstall, includes: list[Path]) -> Path:
    tc = Toolchain()
    objects = []
    for s in sources:
        obj = out.parent / (s.name + ".o")
        subprocess.run([tc.cc, *tc.cflags, f"-I{install.include_dir}", *[f"-I{d}" for d in includes], "-c", str(s),
                        "-o", str(obj)], check=True, capture_output=True)
        objects.append(str(obj))
    subprocess.run([tc.cc, *objects, "-lm", "-o", str(out)], check=True, capture_output=True)
    return out


def func_costs(model, install: AutoInstall, s_file: Path, work: Path) -> dict:
    """Seconds per FUNC call (ijac 0 and 1) and per no-op call in a tight C loop, over every
    mesh point of every orbit saved in `s_file`.  The model and csrc/ are compiled as the
    pipeline compiles them (separate objects, the toolchain's flags)."""
    work.mkdir(parents=True, exist_ok=True)
    npar = 36
    rows = []
    for sol in read_fort8(s_file):
        par = np.zeros(npar)
        par[:len(sol.par)] = sol.par
        rows += [np.concatenate([u, par]) for u in sol.u]
    states = work / "states.txt"
    with open(states, "w") as f:
        f.write(f"{model.layout.ndim} {npar} {len(rows)}\n")
        for r in rows:
            f.write(" ".join(repr(float(v)) for v in r) + "\n")
    driver = work / "func_driver.c"
    driver.write_text(FUNC_DRIVER_C)
    exe = _compile([Path(model.source), *[CSRC / s for s in CSRC_SOURCES], driver], work / "func_driver", install,
                   [CSRC])
    proc = subprocess.run([str(exe), str(states), str(FUNC_LOOP_SECONDS)], check=True, capture_output=True, text=True)
    costs = {name: float(v) for name, v in (line.split() for line in proc.stdout.splitlines())}
    costs["states"] = len(rows)
    return costs


def counting_executable(model, install: AutoInstall, work: Path) -> Path:
    """The model's AUTO executable with a FUNC that counts and times its calls
    (COUNTING_C), built as the pipeline builds the model's own."""
    work.mkdir(parents=True, exist_ok=True)
    src = work / f"counting_{model.name}.c"
    src.write_text(f'#define MODEL_C "{Path(model.source).resolve()}"\n' + COUNTING_C)
    return build_executable(src, install, work / "exe", extra_sources=[CSRC / s for s in CSRC_SOURCES],
                            include_dirs=[CSRC])


def counted_runs(exe: Path, constants: dict[str, Path], work: Path) -> dict:
    """Runs of the counting executable `exe`, one per constants file in order, each from
    the previous run's solutions: FUNC calls with and without dfdu, and the seconds
    inside FUNC (less the timer's own cost)."""
    result = {}
    restart = None
    for run, path in constants.items():
        counts = work / f"counts.{run}"
        seconds = bare_auto(exe, path, work / run, restart=restart, env=dict(os.environ, FM_COUNT_FILE=str(counts)))
        n0, n1, s0, s1, timer = counts.read_text().split()
        n0, n1, s0, s1, timer = int(n0), int(n1), float(s0), float(s1), float(timer)
        result[run] = {"wall_s": seconds, "func_calls": n0, "func_jac_calls": n1,
                       "inside_func_s": s0 + s1 - (n0 + n1) * timer, "timer_s": timer}
        restart = work / run / "fort.8"
    return result


def _wall(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - start


def process_start(model, work: Path) -> float:
    """Best wall seconds of an AUTO process of the model that takes one step (NMX = 1)."""
    c1 = homotopy_constants(model.layout, "R1", VALUES["R1"]).with_(
        PAR={"V": V_MIN, "M": VALUES["M"], "mu1": VALUES["mu1"], "F": 0.0, "R1": 0.0}, NMX=1)
    work.mkdir(parents=True, exist_ok=True)
    path = write_constants(c1, work / "c.nmx1")
    return min(bare_auto(model.executable, path, work / "nmx1") for _ in range(START_REPEATS))


def floor(model, install: AutoInstall, call_dir: Path, work: Path, warm_s: float, call_breakdown: dict) -> dict:
    """Where one warm curve's time goes, and what it cannot go below (see the module doc).
    `warm_s` is the best warm call (the least disturbed by other load)."""
    raw = call_dir / "raw"
    doc = json.loads((call_dir / "events.json").read_text())
    runs = sorted(p.name[len("b."):] for p in raw.glob("b.*"))
    c_sweep = read_constants(raw / "c.in.sweep")
    ntst, ncol = int(c_sweep["NTST"]), int(c_sweep["NCOL"])
    steps = {r: sum(len(b) for b in read_fort7(raw / f"b.{r}")) for r in runs}
    iterations = {r: newton_iterations(raw / f"d.{r}") for r in runs}
    start_s = process_start(model, work)
    costs = func_costs(model, install, raw / "s.sweep", work / "func")
    counting = counting_executable(model, install, work / "counting")
    counted = counted_runs(counting, {"homotopy": raw / "c.in.homotopy", "sweep": raw / "c.in.sweep"},
                           work / "counted")
    # the careful stand-alone run, counted the same way: where its time goes
    c1, c2 = careful_constants(model.layout)
    careful = counted_runs(counting, {"homotopy": write_constants(c1, work / "c.careful.homotopy"),
                                      "sweep": write_constants(c2, work / "c.careful.sweep")}, work / "careful")
    # the same two runs with the call's own executable, bare: the AUTO time of the curve
    # and through the pipeline's runner (run_auto: scratch directory, NaN watch, renames)
    auto = {}
    for _ in range(3):
        h = bare_auto(model.executable, raw / "c.in.homotopy", work / "h")
        s = bare_auto(model.executable, raw / "c.in.sweep", work / "s", restart=work / "h" / "fort.8")
        t = time.perf_counter()
        run_auto(model.executable, raw / "c.in.homotopy", work / "r", "homotopy")
        r = run_auto(model.executable, raw / "c.in.sweep", work / "r", "sweep", restart=work / "r" / "s.homotopy")
        t = time.perf_counter() - t
        auto = {"homotopy_s": min(h, auto.get("homotopy_s", h)), "sweep_s": min(s, auto.get("sweep_s", s)),
                "run_auto_both_s": min(t, auto.get("run_auto_both_s", t)),
                "run_auto_sweep_seconds": min(r.seconds, auto.get("run_auto_sweep_seconds", r.seconds))}
    python = {name: min(_wall([sys.executable, "-c", code]) for _ in range(START_REPEATS))
              for name, code in (("python_bare_start_s", "pass"), ("python_import_numpy_s", "import numpy"),
                                 ("python_import_cli_s", "import flexmech_auto.cli"))}
    t0, t1 = costs["func"], costs["func_jac"]
    sw = counted["sweep"]
    nfpr = 2   # free parameters of a periodic-orbit sweep: V and PERIOD (ICP's further names only print)
    jac_iterations = sw["func_jac_calls"] / (ntst * ncol)
    floor_counted = sw["func_calls"] * t0 + sw["func_jac_calls"] * t1
    it = iterations["sweep"]
    # textbook: each Newton correction with a new Jacobian costs, at each of NTST*NCOL
    # collocation points, FUNC with dfdu (JAC=-1) and NFPR more FUNC calls for dfdp
    floor_textbook = (t1 + nfpr * t0) * ntst * ncol * it["newton_corrections"]
    careful_per_point = (2 * model.layout.ndim + 1 + nfpr) * t0   # JAC=0: central differences in u
    return {
        "auto_runs": len(runs), "runs": runs, "reruns": doc["cost"].get("reruns"),
        "process_starts": {"auto": len(runs), "python": 1},
        "auto_process_start_s": start_s,               # NMX = 1, best of START_REPEATS
        "ntst": ntst, "ncol": ncol, "collocation_points": ntst * ncol, "jac": c_sweep["JAC"],
        "steps": steps,                                # points in each run's b. file
        "iterations": iterations,                      # each run's d. file
        "func_s": t0, "func_jac_s": t1, "noop_call_s": costs["noop"], "loop_states": costs["states"],
        # per collocation point and Newton iteration that builds the Jacobian:
        "per_point_jac_m1_s": t1 + nfpr * t0,          # JAC=-1: FUNC with dfdu + NFPR FUNC for dfdp
        "per_point_jac0_s": careful_per_point,         # JAC=0: 2 NDIM + 1 + NFPR FUNC
        "counted": counted,                            # FUNC calls and seconds inside AUTO
        "careful_counted": careful,                    # the same for the careful run
        "sweep_jacobian_iterations": jac_iterations,   # dfdu calls / collocation points
        "floor_func_counted_s": floor_counted,         # counted calls x tight-loop costs
        "floor_func_textbook_s": floor_textbook,       # (FUNC+dfdu + 2 FUNC) x points x corrections
        "func_inside_auto_s": sw["inside_func_s"],
        "auto_homotopy_s": auto["homotopy_s"], "auto_sweep_s": auto["sweep_s"],   # bare, best of 3
        "auto_sweep_minus_func_s": auto["sweep_s"] - sw["inside_func_s"],
        # both runs through run_auto (wall around the calls; best of 3) against bare
        "run_auto_both_s": auto["run_auto_both_s"], "run_auto_sweep_seconds": auto["run_auto_sweep_seconds"],
        "run_auto_overhead_s": auto["run_auto_both_s"] - auto["homotopy_s"] - auto["sweep_s"],
        **python,                                      # fresh interpreters, best of START_REPEATS
        "warm_call_best_s": warm_s,
        "call_minus_auto_s": warm_s - auto["sweep_s"] - auto["homotopy_s"],
        "breakdown": call_breakdown,
    }


def run() -> dict:
    install = AutoInstall.locate()
    model = prepare_model(MODEL, install)
    env = dict(os.environ)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="flexmech-bench-whole-call-") as tmp:
        tmp = Path(tmp)
        _call(tmp / "warmup", env, tmp)                         # fills the model cache (untimed)
        _call(tmp / "map-warmup", env, tmp, MAP_CALL)           # untimed, as the curve's first call
        warm, careful, maps = [], [], []
        for k in range(WARM_REPEATS):                           # side by side: interleaved
            warm.append(_call(tmp / f"warm{k}", env, tmp))
            if k < CAREFUL_REPEATS:
                careful.append(careful_run(model, tmp / f"careful{k}"))
            if k < MAP_REPEATS:
                maps.append(_call(tmp / f"map{k}", env, tmp, MAP_CALL))
        map_curves = len(list((tmp / "map0").glob("R1_*")))
        cold = []
        for k in range(COLD_REPEATS):
            cache = tmp / f"cold-cache{k}"
            cache.mkdir()
            cold.append(_call(tmp / f"cold{k}", dict(env, FLEXMECH_CACHE=str(cache)), tmp))
        doc = json.loads((tmp / "warm0" / "events.json").read_text())
        call_events = [(e["type"], float(e["V"])) for e in doc["events"]]
        best_careful = min(careful, key=lambda c: c["auto_s"])
        events = compare_events(call_events, best_careful["events"])
        parts = breakdown(tmp)
        warm_best, warm_median = min(warm), statistics.median(warm)
        where = floor(model, install, tmp / "warm0", tmp / "floor", warm_best, parts)

    load_after = os.getloadavg()
    careful_all = [c["auto_s"] for c in careful]
    careful_median = statistics.median(careful_all)
    ratio = best_careful["auto_s"] / warm_best
    ratio_median = careful_median / warm_median
    map_ratio, map_ratio_median = min(maps) / best_careful["auto_s"], statistics.median(maps) / careful_median
    result = {
        "loadavg_before": load_before, "loadavg_after": load_after,
        "warm_best_s": warm_best, "warm_median_s": warm_median, "warm_all_s": warm,
        "cold_s": cold,
        "careful_auto_s_best": best_careful["auto_s"], "careful_auto_s_median": careful_median,
        "careful_auto_s_all": careful_all,
        "careful_homotopy_s": best_careful["homotopy_s"], "careful_sweep_s": best_careful["sweep_s"],
        "careful_sweep_points": best_careful["points"],
        "ratio_careful_over_warm_best": ratio, "ratio_careful_over_warm_median": ratio_median,
        "goal_ratio": GOAL_RATIO, "goal_ratio_met_best": ratio >= GOAL_RATIO,
        "goal_ratio_met_median": ratio_median >= GOAL_RATIO,
        "goal_seconds": GOAL_SECONDS, "goal_seconds_met_best": warm_best <= GOAL_SECONDS,
        "goal_seconds_met_median": warm_median <= GOAL_SECONDS,
        "map_s_all": maps, "map_curves": map_curves,
        "ratio_map_over_careful_best": map_ratio, "ratio_map_over_careful_median": map_ratio_median,
        "goal_map_ratio": GOAL_MAP_RATIO, "goal_map_ratio_met_best": map_ratio <= GOAL_MAP_RATIO,
        "goal_map_ratio_met_median": map_ratio_median <= GOAL_MAP_RATIO,
        "call_cost": doc["cost"],
        "events_call_vs_careful": events,
        "breakdown_median_s": parts,
        "floor": where,
    }
    print(f"machine load (1, 5, 15 min) before {load_before}, after {load_after}")
    print(f"whole `flexmech curve {' '.join(CALL[1:])}` call (V {V_MIN}..{V_MAX}), side by side")
    def met(ok):
        return "met" if ok else "NOT met"

    print(f"  warm call, best / median of {WARM_REPEATS}     {warm_best:7.3f} / {warm_median:7.3f} s   "
          f"(goal <= {GOAL_SECONDS} s: {met(warm_best <= GOAL_SECONDS)} / {met(warm_median <= GOAL_SECONDS)})")
    print(f"  cold call (empty model cache)        " + " / ".join(f"{c:7.3f}" for c in cold) + " s")
    print(f"  careful AUTO (NTST 120, DSMAX 2.5e-3, JAC 0), best / median of {CAREFUL_REPEATS}: "
          f"{best_careful['auto_s']:7.3f} / {careful_median:7.3f} s (best: homotopy {best_careful['homotopy_s']:.3f}, "
          f"sweep {best_careful['sweep_s']:.3f}, {best_careful['points']} points)")
    print(f"  ratio careful / warm, best / median  {ratio:7.2f}x / {ratio_median:5.2f}x  (goal >= {GOAL_RATIO:g}x: "
          f"{met(ratio >= GOAL_RATIO)} / {met(ratio_median >= GOAL_RATIO)})")
    print(f"  Fig. 5 map (`flexmech {' '.join(MAP_CALL)}`, {map_curves} curves), best / median of {MAP_REPEATS}: "
          f"{min(maps):7.3f} / {statistics.median(maps):7.3f} s = {map_ratio:.2f}x / {map_ratio_median:.2f}x the careful "
          f"curve (goal <= {GOAL_MAP_RATIO:g}x: {met(map_ratio <= GOAL_MAP_RATIO)} / "
          f"{met(map_ratio_median <= GOAL_MAP_RATIO)})")
    for p in events["pairs"]:
        print(f"  {p['type']}: call V = {p['call_V']:.7f}, careful V = {p['careful_V']}, |diff| = {p['abs_diff']}")
    print("  one warm call, median of %d (s):" % BREAKDOWN_REPEATS)
    for name, s in parts.items():
        print(f"    {name:60s} {s:7.3f}")
    sw = where["counted"]["sweep"]
    print(f"  floor: {where['auto_runs']} AUTO runs; one AUTO process start {where['auto_process_start_s'] * 1e3:.1f} ms; "
          f"sweep {where['steps'].get('sweep')} points, {where['iterations']['sweep']['newton_corrections']} Newton "
          f"corrections, {where['sweep_jacobian_iterations']:.0f} of them with a new Jacobian")
    print(f"         FUNC {where['func_s'] * 1e6:.3f} us, FUNC+dfdu {where['func_jac_s'] * 1e6:.3f} us (tight C loop); "
          f"the sweep calls FUNC {sw['func_calls']} + {sw['func_jac_calls']} times (with dfdu)")
    print(f"         -> FUNC time {where['floor_func_counted_s']:.3f} s (measured inside AUTO "
          f"{sw['inside_func_s']:.3f} s) of the sweep's {where['auto_sweep_s']:.3f} s AUTO wall; "
          f"the best call minus its AUTO runs {where['call_minus_auto_s']:.3f} s")
    cs = where["careful_counted"]["sweep"]
    print(f"         careful sweep: FUNC {cs['func_calls']} + {cs['func_jac_calls']} calls (with dfdu), "
          f"{cs['inside_func_s']:.3f} s inside FUNC of its {cs['wall_s']:.3f} s (counting build)")
    print(f"         run_auto overhead over bare AUTO (2 runs) {where['run_auto_overhead_s'] * 1e3:.1f} ms; Python start "
          f"{where['python_bare_start_s']:.3f} s, + numpy {where['python_import_numpy_s']:.3f} s, "
          f"import flexmech_auto.cli {where['python_import_cli_s']:.3f} s")
    return result


if __name__ == "__main__":
    print(json.dumps(run(), indent=2, default=str))
