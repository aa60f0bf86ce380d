"""Benchmark: one slider-crank resonance curve by AUTO, next to brute-force time integration.

Measured side by side in one run (paper section 4.1.1, M = 2, mu1 = 0.085, R1 = 0.04):
  * AUTO: homotopy + sweep + event re-location, compile excluded (cached executable) and
    included (fresh cache);
  * brute force: scipy solve_ivp (DOP853) of the same compiled FUNC (ctypes), sweeping V
    upward from steady state to steady state and bisecting to locate the jump (fold) and
    the period doubling to 1e-3 in V.
Reports times and ratios; asserts nothing (tests assert correctness, not timings).
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.runner import AutoInstall

PARAMS = {"R1": 0.04, "M": 2.0, "mu1": 0.085, "F": 0.0}
TWO_PI = 2.0 * np.pi
# brute force: a steady state is reached when the stroboscopic map moves less than this;
# a period-2 orbit also needs its two points at least PERIOD2_SPLIT apart (a transient
# decaying through a multiplier near -1 alternates too, but its split shrinks to 0)
STEADY_TOL = 1e-8
PERIOD2_SPLIT = 1e-5
MAX_PERIODS = 400
BISECT_TOL = 1e-3


class BruteForce:
    """Time integration of gamma'' = f(gamma, gamma', u) over crank turns (oscillator on its circle)."""

    def __init__(self, func: NativeFunc, layout, params: dict = PARAMS):
        self.func = func
        self.layout = layout
        self.par = np.zeros(layout.npar)
        for name, value in params.items():
            self.par[layout.parameter_slot(name)] = value
        self.rhs_calls = 0

    def _rhs(self, u, y):
        self.rhs_calls += 1
        return self.func(np.array([y[0], y[1], np.sin(u), np.cos(u)]), self.par)[:2]

    def turn(self, y0, V, dense=False):
        self.par[self.layout.parameter_slot("V")] = V
        sol = solve_ivp(self._rhs, (0.0, TWO_PI), y0, method="DOP853", rtol=1e-9, atol=1e-12, dense_output=dense)
        return sol

    def steady_state(self, y0, V):
        """Integrate turn by turn until period-1 or period-2 steady state.

        Returns (state at u = 0, amplitude max|gamma| over the last turn, period 1 or 2)."""
        y = np.asarray(y0, float)
        history = [y]
        for _ in range(MAX_PERIODS):
            y = self.turn(y, V).y[:, -1]
            history.append(y)
            if np.max(np.abs(history[-1] - history[-2])) < STEADY_TOL:
                return y, self._amplitude(y, V), 1
            if (len(history) > 3 and np.max(np.abs(history[-1] - history[-3])) < STEADY_TOL
                    and np.max(np.abs(history[-1] - history[-2])) > PERIOD2_SPLIT):
                return y, self._amplitude(y, V), 2
        return y, self._amplitude(y, V), 0   # not settled within MAX_PERIODS turns

    def _amplitude(self, y, V):
        sol = self.turn(y, V, dense=True)
        return float(np.max(np.abs(sol.sol(np.linspace(0, TWO_PI, 400))[0])))

    def locate_jump(self, V_start, V_stop, dV):
        """Sweep V upward until the amplitude jumps, then bisect (staying on the lower branch)."""
        y, amp, _ = self.steady_state(np.zeros(2), V_start)
        V = V_start
        while V < V_stop:
            y_next, amp_next, _ = self.steady_state(y, V + dV)
            if abs(amp_next - amp) > 0.3 * amp:
                lo, hi, y_lo, amp_lo = V, V + dV, y, amp
                while hi - lo > BISECT_TOL:
                    mid = 0.5 * (lo + hi)
                    y_mid, amp_mid, _ = self.steady_state(y_lo, mid)
                    if abs(amp_mid - amp_lo) > 0.3 * amp_lo:
                        hi = mid
                    else:
                        lo, y_lo, amp_lo = mid, y_mid, amp_mid
                return 0.5 * (lo + hi)
            V, y, amp = V + dV, y_next, amp_next
        return None

    def locate_period_doubling(self, V_start, V_stop, dV):
        """Sweep V upward until the steady state has period 2, then bisect."""
        y, _, period = self.steady_state(np.zeros(2), V_start)
        V = V_start
        while V < V_stop:
            y_next, _, period_next = self.steady_state(y, V + dV)
            if period_next == 2:
                lo, hi, y_lo = V, V + dV, y
                while hi - lo > BISECT_TOL:
                    mid = 0.5 * (lo + hi)
                    y_mid, _, p_mid = self.steady_state(y_lo, mid)
                    if p_mid == 2:
                        hi = mid
                    else:
                        lo, y_lo = mid, y_mid
                return 0.5 * (lo + hi)
            V, y = V + dV, y_next
        return None


def run() -> dict:
    install = AutoInstall.locate()
    work = Path(tempfile.mkdtemp(prefix="bench-slider-crank-"))
    try:
        # AUTO, compile included: a fresh cache, so derive + render + compile + link + run.
        t0 = time.perf_counter()
        from flexmech_auto.continuation.model import clear_model_cache

        clear_model_cache()
        model = prepare_model("slider_crank", install, cache_dir=work / "cache")
        t_prepare = time.perf_counter() - t0
        t0 = time.perf_counter()
        curve = compute_curve("slider_crank", PARAMS, 0.1, 1.35, work / "auto", install=install, progress=None)
        t_curve = time.perf_counter() - t0
        # AUTO's own CPU time from its stdout files ("Total Time")
        totals = []
        for f in sorted((work / "auto" / "raw").glob("stdout.*")):
            for line in f.read_text().splitlines():
                if "Total Time" in line:
                    totals.append(float(line.split()[-1]))
        auto_seconds = sum(totals)
        lp = [e.V for e in curve.events if e.type == "LP"]
        pd = [e.V for e in curve.events if e.type == "PD"]
        # Accuracy: the same curve with a mesh twice as fine, steps 5x smaller and tighter
        # tolerances, as the reference for "every event located to 1e-4".
        from flexmech_auto.codegen import constants as K

        saved = (dict(K.PERIODIC_DEFAULTS), dict(K.SWEEP_STEPS))
        K.PERIODIC_DEFAULTS.update(NTST=80, EPSL=1e-10, EPSU=1e-10, EPSS=1e-8)
        K.SWEEP_STEPS.update(DSMAX=0.002, DS=0.002, NMX=20000)
        try:
            fine = compute_curve("slider_crank", PARAMS, 0.1, 1.35, work / "fine", install=install, progress=None)
        finally:
            K.PERIODIC_DEFAULTS.clear(); K.PERIODIC_DEFAULTS.update(saved[0])
            K.SWEEP_STEPS.clear(); K.SWEEP_STEPS.update(saved[1])
        errors = [abs(a.V - b.V) / b.V for a, b in zip(curve.events, fine.events) if a.type == b.type]
        same_events = [e.type for e in curve.events] == [e.type for e in fine.events]

        # Brute force with the same compiled FUNC.
        lib = build_shared_library(model.source, work / "cache", install=install,
                                   extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
        brute = BruteForce(NativeFunc(lib, model.layout.ndim, model.layout.npar), model.layout)
        t0 = time.perf_counter()
        jump = brute.locate_jump(0.70, 0.9, 0.02)
        t_jump = time.perf_counter() - t0
        t0 = time.perf_counter()
        flip = brute.locate_period_doubling(1.0, 1.2, 0.02)
        t_flip = time.perf_counter() - t0
    finally:
        shutil.rmtree(work, ignore_errors=True)

    result = {
        "auto_total_time_s": auto_seconds,
        "curve_wall_s_compile_excluded": t_curve,
        "curve_wall_s_compile_included": t_curve + t_prepare,
        "auto_events": {"LP": lp, "PD": pd},
        "events_same_as_fine_run": same_events,
        "max_event_error_vs_fine_run": max(errors) if errors else None,
        "brute_jump_V": jump, "brute_jump_s": t_jump,
        "brute_flip_V": flip, "brute_flip_s": t_flip,
        "brute_rhs_calls": brute.rhs_calls,
        "ratio_brute_jump_plus_flip_over_auto_time": (t_jump + t_flip) / auto_seconds,
        "ratio_brute_jump_plus_flip_over_curve_wall": (t_jump + t_flip) / t_curve,
    }
    print("slider-crank resonance curve, R1 = 0.04, M = 2, mu1 = 0.085 (one run, side by side)")
    print(f"  AUTO time (sum of 'Total Time')        {auto_seconds:8.3f} s   LP {lp}  PD {pd}")
    print(f"  events vs a run with NTST=80, DSMAX/5: same list {same_events}, max relative "
          f"difference {max(errors) if errors else float('nan'):.1e}")
    print(f"  curve wall, compile excluded           {t_curve:8.3f} s")
    print(f"  curve wall, compile included           {t_curve + t_prepare:8.3f} s")
    print(f"  brute force: jump at V = {jump}         {t_jump:8.3f} s")
    print(f"  brute force: period doubling at V = {flip}  {t_flip:8.3f} s")
    print(f"  ratio brute (jump + PD) / AUTO time    {result['ratio_brute_jump_plus_flip_over_auto_time']:8.1f}x")
    print(f"  ratio brute (jump + PD) / curve wall   {result['ratio_brute_jump_plus_flip_over_curve_wall']:8.1f}x")
    return result


if __name__ == "__main__":
    run()
