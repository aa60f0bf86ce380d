"""Benchmark: the integrator options of `flexmech simulate`, side by side on one speed x
300 crank turns of the same compiled FUNC.

The case is the issue's (slider-crank, M = 9.2, R1 = 0.087, mu1 = 0.085) at V = 0.33, a
stable period-1 orbit, from rest; every option integrates the same 300 turns, one turn
at a time (the Poincare section u = 0 mod 2 pi) or one call stopping at each u = 2 pi k,
at rtol = 1e-10, atol = 1e-12 (the package's tolerances).  Accuracy: the largest
difference of the 300 Poincare points from the package's integrator at rtol = 1e-13,
atol = 1e-15 (checked against scipy's DOP853 at 1e-13 too).

Options (those not installed are reported as skipped, with how to get them):
  * scipy solve_ivp DOP853 and LSODA, FUNC through a ctypes callback (lean binding with
    fixed buffers, as tests/time_domain.py);
  * scipy's integrate.ode('dop853'): Hairer's Fortran DOP853, Python callback;
  * the package's DOP853 in C (csrc/fm_integrate.c) linked with FUNC, without and with
    the tangent of the variational equations (the Lyapunov exponent);
  * numbalsoda's C++ LSODA and DOP853 (PyPI numbalsoda: an sdist, built with cmake, needs
    numba) called with the address of a C wrapper of FUNC (bench/simulate_options.c);
  * GSL's odeiv2 rk8pd and msadams (Debian libgsl-dev) driving the same FUNC in C.
AUTO's own time integration (IPS = -2) is not timed: src/timeint.f90 (FNTI) makes it
the backward Euler method, first order, one Newton solve per step (bench/README-simulate.md).
Reports times, FUNC calls and errors; asserts nothing.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from flexmech_auto.native import _GETP_STUB
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.runner import AutoInstall
from flexmech_auto.simulation import DEFAULT_ATOL, DEFAULT_RTOL, TurnIntegrator, integrator_library

HERE = Path(__file__).resolve().parent
PARAMS = {"M": 9.2, "R1": 0.087, "mu1": 0.085, "F": 0.0}
V = 0.33
TURNS = 300
TWO_PI = 2.0 * np.pi


class _Callback:
    """FUNC's independent part through ctypes with fixed buffers (tests/time_domain.py)."""

    def __init__(self, library, ndim, par):
        dbl = ctypes.POINTER(ctypes.c_double)
        func_t = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int, dbl, ctypes.c_void_p, dbl, ctypes.c_int, dbl, dbl, dbl)

        class UserFunctionList(ctypes.Structure):
            _fields_ = [("func", func_t)]

        self._lib = ctypes.CDLL(str(library))
        self._func = UserFunctionList.in_dll(self._lib, "user").func
        self.ndim, self.n = ndim, ndim - 2
        self.u, self.f = np.zeros(ndim), np.zeros(ndim)
        self.par = par
        self._dfdu, self._dfdp = np.zeros(ndim * ndim), np.zeros(ndim * len(par))
        self._args = [a.ctypes.data_as(dbl) for a in (self.u, self.par, self.f, self._dfdu, self._dfdp)]
        self.calls = 0

    def __call__(self, t, y):
        self.calls += 1
        self.u[:self.n] = y
        self.u[self.n], self.u[self.n + 1] = np.sin(t), np.cos(t)
        pu, pp, pf, pj, pq = self._args
        self._func(self.ndim, pu, None, pp, 0, pf, pj, pq)
        return self.f[:self.n].copy()


def _timed(fn):
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def _build_options_library(model, install, work: Path, gsl: bool) -> Path:
    """bench/simulate_options.c with the model's FUNC (and GSL when asked) in one .so."""
    stub = work / "getp_stub.c"
    stub.write_text(_GETP_STUB)
    lib = work / ("libopts_gsl.so" if gsl else "libopts.so")
    cmd = ["cc", "-O2", "-std=gnu99", "-shared", "-fPIC", f"-I{CSRC}", f"-I{install.include_dir}",
           *(["-DFM_WITH_GSL"] if gsl else []), str(model.source), *[str(CSRC / s) for s in CSRC_SOURCES],
           str(HERE / "simulate_options.c"), str(stub), *(["-lgsl", "-lgslcblas"] if gsl else []), "-lm",
           "-o", str(lib)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return lib


def run() -> dict:
    install = AutoInstall.locate()
    model = prepare_model("slider_crank", install)
    layout = model.layout
    par = np.zeros(layout.npar)
    for k, v in {**PARAMS, "V": V}.items():
        par[layout.parameter_slot(k)] = v
    n = layout.ndim - 2
    lib = integrator_library(model, install)
    rows = []

    def report(name, points, wall, cpu, calls, note=""):
        err = float(np.max(np.abs(np.asarray(points) - ref))) if points is not None else float("nan")
        rows.append({"option": name, "wall_s": wall, "cpu_s": cpu, "func_calls": calls, "max_error": err,
                     "ms_per_turn": 1e3 * cpu / TURNS, "note": note})

    # the reference: the package's DOP853 at rtol 1e-13
    fine = TurnIntegrator(lib, layout, rtol=1e-13, atol=1e-15)
    y = np.zeros(n)
    _, ref, _ = fine.turns(par, y, TURNS)

    fast = {}      # label -> fn(rtol) -> (points, best cpu s of 3), for the work-precision ladder

    def best_of_3(fn):
        best = None
        for _ in range(3):
            pts, _, cpu = _timed(fn)
            best = (pts, cpu) if best is None or cpu < best[1] else best
        return best

    def c_dop853(rtol):
        it = TurnIntegrator(lib, layout, rtol, rtol / 100)
        return best_of_3(lambda: it.turns(par, np.zeros(n), TURNS)[1])
    fast["C DOP853 (ours)"] = c_dop853

    # the package's DOP853 in C
    integ = TurnIntegrator(lib, layout, DEFAULT_RTOL, DEFAULT_ATOL)
    for tangent in (False, True):
        best = None
        for _ in range(3):
            y, st = np.zeros(n), np.zeros(3, np.int64)
            v = np.ones(n) / np.sqrt(n) if tangent else None
            (_, pts, _), wall, cpu = _timed(lambda: integ.turns(par, y, TURNS, tangent=v, stats=st))
            if best is None or cpu < best[2]:
                best = (pts, wall, cpu, int(st[0]))
        report("C DOP853 (csrc/fm_integrate.c)" + (" + tangent (IJAC=1)" if tangent else ""), *best,
               note=f"{TURNS} turns in one ctypes call; best of 3")

    # scipy
    from scipy.integrate import ode, solve_ivp

    cb = _Callback(lib, layout.ndim, par)
    for method in ("DOP853", "LSODA"):
        cb.calls = 0

        def sweep():
            y, out = np.zeros(n), []
            for _ in range(TURNS):
                sol = solve_ivp(cb, (0.0, TWO_PI), y, method=method, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL)
                y = sol.y[:, -1]
                out.append(y)
            return out
        pts, wall, cpu = _timed(sweep)
        report(f"scipy solve_ivp {method}, ctypes callback", pts, wall, cpu, cb.calls, "one solve_ivp per turn")
    cb.calls = 0

    def hairer():
        r = ode(cb).set_integrator("dop853", rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL, nsteps=100000)
        r.set_initial_value(np.zeros(n), 0.0)
        return [r.integrate(TWO_PI * (k + 1)).copy() for k in range(TURNS)]
    pts, wall, cpu = _timed(hairer)
    report("scipy ode('dop853') (Hairer's Fortran), Python callback", pts, wall, cpu, cb.calls,
           "one continuous integration stopping at u = 2 pi k")
    cb.calls = 0
    pts_check = [solve_ivp(cb, (0.0, TWO_PI * TURNS), np.zeros(n), method="DOP853", rtol=1e-13, atol=1e-15,
                           t_eval=TWO_PI * np.arange(1, TURNS + 1)).y.T] if os.environ.get("BENCH_SCIPY_REF") else None

    work = Path(tempfile.mkdtemp(prefix="bench-simulate-options-"))
    try:
        opts = ctypes.CDLL(str(_build_options_library(model, install, work, gsl=False)))
        opts.fm_rhs_plain_set(layout.ndim)
        fptr = ctypes.cast(opts.fm_rhs_plain, ctypes.c_void_p).value
        spec = importlib.util.find_spec("numbalsoda")
        if spec is None or not spec.submodule_search_locations:
            rows.append({"option": "numbalsoda LSODA / DOP853", "note": "skipped: pip install numbalsoda (an sdist: "
                         "cmake and a C++ compiler; pulls numba and llvmlite)"})
        else:
            root = Path(list(spec.submodule_search_locations)[0])
            for name, lib_name, entry in (("LSODA", "liblsoda.so", "lsoda_wrapper"),
                                          ("DOP853", "libdop853.so", "dop853_wrapper")):
                w = getattr(ctypes.CDLL(str(root / lib_name)), entry)
                w.restype = None
                w.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int,
                              ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int,
                              ctypes.c_void_p]
                t_eval = TWO_PI * np.arange(0, TURNS + 1, dtype=float)
                usol = np.empty((TURNS + 1, n))
                ok = np.array(999, np.int32)
                u0 = np.zeros(n)
                _, wall, cpu = _timed(lambda: w(fptr, n, u0.ctypes.data, par.ctypes.data, TURNS + 1,
                                                t_eval.ctypes.data, usol.ctypes.data, DEFAULT_RTOL, DEFAULT_ATOL,
                                                10 ** 7, ok.ctypes.data))
                report(f"numbalsoda {name} (C++), C function pointer", usol[1:], wall, cpu, None,
                       f"one call, output at u = 2 pi k; success={int(ok)}")

                def nbl(rtol, w=w, t_eval=t_eval):
                    def go():
                        out, flag, u0 = np.empty((TURNS + 1, n)), np.array(999, np.int32), np.zeros(n)
                        w(fptr, n, u0.ctypes.data, par.ctypes.data, TURNS + 1, t_eval.ctypes.data, out.ctypes.data,
                          rtol, rtol / 100, 10 ** 7, flag.ctypes.data)
                        return out[1:]
                    return best_of_3(go)
                fast[f"numbalsoda {name}"] = nbl
        if shutil.which("cc") and Path("/usr/include/gsl/gsl_odeiv2.h").is_file():
            g = ctypes.CDLL(str(_build_options_library(model, install, work, gsl=True)))
            f = g.fm_sim_turns_gsl
            f.restype = ctypes.c_int
            dbl = ctypes.POINTER(ctypes.c_double)
            f.argtypes = [ctypes.c_int, ctypes.c_int, dbl, dbl, ctypes.c_int, ctypes.c_double, ctypes.c_double, dbl,
                          ctypes.POINTER(ctypes.c_long)]
            for method, label in ((0, "rk8pd"), (1, "msadams")):
                y, pts, calls = np.zeros(n), np.empty((TURNS, n)), ctypes.c_long(0)
                status, wall, cpu = _timed(lambda: f(method, layout.ndim, par.ctypes.data_as(dbl), y.ctypes.data_as(dbl),
                                                     TURNS, DEFAULT_RTOL, DEFAULT_ATOL, pts.ctypes.data_as(dbl),
                                                     ctypes.byref(calls)))
                report(f"GSL odeiv2 {label} (C)", pts, wall, cpu, calls.value, f"status {status}")

                def gsl(rtol, method=method):
                    def go():
                        y, out, c = np.zeros(n), np.empty((TURNS, n)), ctypes.c_long(0)
                        f(method, layout.ndim, par.ctypes.data_as(dbl), y.ctypes.data_as(dbl), TURNS, rtol,
                          rtol / 100, out.ctypes.data_as(dbl), ctypes.byref(c))
                        return out
                    return best_of_3(go)
                fast[f"GSL {label}"] = gsl
        else:
            rows.append({"option": "GSL odeiv2 rk8pd / msadams", "note": "skipped: apt-get install libgsl-dev"})
    finally:
        shutil.rmtree(work, ignore_errors=True)

    # work against precision: the compiled options at rtol 1e-9 .. 1e-12 (atol = rtol / 100)
    ladder = []
    for rtol in (1e-9, 1e-10, 1e-11, 1e-12):
        for label, fn in fast.items():
            pts, cpu = fn(rtol)
            ladder.append({"option": label, "rtol": rtol, "cpu_s": cpu, "max_error": float(np.max(np.abs(pts - ref)))})

    print(f"slider-crank M = 9.2, R1 = 0.087, V = {V}: {TURNS} turns from rest, rtol {DEFAULT_RTOL:g}, "
          f"atol {DEFAULT_ATOL:g}; error vs the C DOP853 at rtol 1e-13")
    for r in rows:
        if "cpu_s" in r:
            calls = "" if r["func_calls"] is None else f"{r['func_calls']:>9d} FUNC"
            print(f"  {r['option']:<58s} {r['cpu_s']:8.3f} s cpu {r['wall_s']:8.3f} s wall  "
                  f"{r['ms_per_turn']:8.3f} ms/turn  {calls:>14s}  err {r['max_error']:.1e}  ({r['note']})")
        else:
            print(f"  {r['option']:<58s} {r['note']}")
    print("  work against precision (cpu s for 300 turns, best of 3, and the error):")
    for label in fast:
        print(f"    {label:<28s} " + "  ".join(f"rtol {r['rtol']:.0e}: {r['cpu_s']:.3f} s {r['max_error']:.1e}"
                                              for r in ladder if r["option"] == label))
    if pts_check is not None:
        print(f"  reference check: scipy DOP853 at 1e-13 vs the C DOP853 at 1e-13: "
              f"{np.max(np.abs(pts_check[0] - ref)):.1e}")
    return {"case": {"params": PARAMS, "V": V, "turns": TURNS, "rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL},
            "options": rows, "work_precision": ladder, "load_average": os.getloadavg()}


if __name__ == "__main__":
    run()
