"""The orbits either side of one event of a resonance curve, and their Floquet multipliers
two ways: AUTO's (fort.9) and the eigenvalues of a monodromy matrix that scipy integrates
from the variational equations of the same compiled FUNC.  Used by
tests/test_events_family.py; everything returns plain picklable data, so that a process
pool can run several curves at once (`run_curve`, `run_sides`).

The side orbits
---------------
From the event's own orbit (label ``event.label`` of ``s.<event.source>``) AUTO takes one
step of pseudo-arclength h each way: DS = +h and DS = -h, IADS = 0 (the step is h), NMX =
2, NPR = 1, ILP = 0 and ISP = 1 (multipliers computed, nothing located, so that AUTO
cannot land on the event again instead of stepping past it), on a mesh of SIDE_NTST =
160 intervals.  On that mesh AUTO's multipliers of the side orbits agree with scipy's to
1e-4 over the full family (tests/test_events_family.py, FLEXMECH_EVENTS_FAMILY=full),
except next to sc00's fold and flip 2e-7 apart in V at V = 0.9009, where a multiplier
goes round the circle |z| = 0.85 within a few 1e-6 of arclength: there they differ by up
to 4.9e-4, on multipliers 0.15 to 0.42 off the circle.  (On the sweeps' NTST 40 mesh they
differ by up to 1.2e-2 next to sharp folds, where the multiplier near +1 changes fast
along the branch.)

The step h is the smallest of `H_LADDER` (doubling from 1e-5 to 6.4e-4, then `H_MAX`;
from an eighth of the distance for an event within 8e-5 of another, `ladder`) at
which the two side orbits have different counts (`stability.count`) and every
non-trivial multiplier of both lies at least MARGIN = 1e-3 from the unit circle:
measurably off it, 100 times COUNT_TOL and 10 times the AUTO-scipy differences near it.
A label a little away from its event (check_distance up to LABEL_TOL = 1e-2 is accepted;
a remesh moves a sharp fold further) needs an h that carries the orbits past it: the
ladder finds it (at most 6.4e-4 over the full family).  No other event between: H_MAX is
a tenth of the sweep's DSMAX (less than the fine run's DSMAX/4); the test checks that the
counts change by exactly one crossing of the event's kind, and that both side orbits lie
nearer the event than half its distance to any other event of the curve (they reach at
most 0.26 of it over the full family).
"""
from __future__ import annotations

import ctypes
import math
import os
import resource
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from flexmech_auto.analysis import stability
from flexmech_auto.continuation.constants import sweep_constants
from flexmech_auto.fortfiles import read_fort7, read_fort8, read_fort9
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.continuation.constants import write_constants
from flexmech_auto.runner import AutoError, AutoInstall, run_auto

# Every non-trivial multiplier of both side orbits lies this far from the unit circle.
MARGIN = 1e-3
# Mesh of the side runs.
SIDE_NTST = 160
# Side steps tried, smallest first (pseudo-arclength in AUTO's norm).
H_MAX = 1e-3
H_LADDER = tuple(1e-5 * 2 ** k for k in range(7)) + (H_MAX,)      # 1e-5 ... 6.4e-4, 1e-3
# DOP853 tolerances of the variational equations over one crank turn.
RTOL, ATOL = 1e-11, 1e-13


@dataclass(frozen=True)
class Side:
    """One side orbit: its V and amplitude, AUTO's and scipy's multipliers and counts."""

    V: float
    amplitude: float
    auto_multipliers: tuple          # AUTO's non-trivial ones (stability.nontrivial)
    auto_counts: tuple               # stability.Counts.as_tuple()
    scipy_multipliers: tuple         # eigenvalues of the monodromy matrix (none trivial)
    scipy_counts: tuple
    auto_clearance: float            # min ||z| - 1| over AUTO's non-trivial multipliers
    scipy_clearance: float           # the same over scipy's

    @property
    def difference(self) -> float:
        """Largest |AUTO - scipy| over the non-trivial multipliers, paired nearest first
        (the oscillator's radial multiplier ~3.5e-6 left out)."""
        a = [z for z in self.auto_multipliers if abs(z) > 1e-3]
        s = list(self.scipy_multipliers)
        if len(a) != len(s):
            return math.inf
        worst = 0.0
        for z in a:
            k = int(np.argmin([abs(z - w) for w in s]))
            worst = max(worst, abs(z - s.pop(k)))
        return worst


@dataclass(frozen=True)
class SideCheck:
    """The two side orbits of one event (`minus`: DS = -h, `plus`: DS = +h), the step h
    chosen, and the smaller steps tried: (h, AUTO's counts and clearance at DS < 0, the
    same at DS > 0)."""

    type: str
    V: float
    amplitude: float
    counts_before: tuple | None
    counts_after: tuple | None
    h: float | None = None
    minus: Side | None = None
    plus: Side | None = None
    tried: tuple = ()
    error: str = ""


@dataclass(frozen=True)
class CaseResult:
    """One parameter set: its base and fine curves (or the error), the side checks of the
    base curve's events, and the wall-clock seconds of each part (`seconds`) and its CPU
    seconds, AUTO's included (`cpu`)."""

    name: str
    base: object = None
    fine: object = None
    sides: tuple = ()
    seconds: dict = field(default_factory=dict)
    cpu: dict = field(default_factory=dict)
    error: str = ""


def library(model_name: str, cache_dir: Path, install: AutoInstall | None = None) -> Path:
    """The model's FUNC as a shared library (built once, cached by content)."""
    install = install or AutoInstall.locate()
    model = prepare_model(model_name, install)
    return build_shared_library(model.source, cache_dir, install=install,
                                extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])


class Jacobian:
    """`NativeFunc.jacobian` with fixed buffers (the same call of FUNC, IJAC = 1, on zeroed
    dfdu and dfdp: the same numbers, and `monodromy` bit for bit the same), for the some
    10^3 calls of one monodromy: 2.5-3 times faster (measured: 38 -> 13 ms a slider-crank
    turn)."""

    def __init__(self, func: NativeFunc, par):
        dbl = ctypes.POINTER(ctypes.c_double)
        self.ndim = nd = func.ndim
        self.par = np.ascontiguousarray(par, dtype=float)
        self.u = np.zeros(nd)
        self.f = np.zeros(nd)
        self.dfdu = np.zeros(nd * nd)
        self.dfdp = np.zeros(nd * func.npar)
        self._func = func._func
        self._args = [a.ctypes.data_as(dbl) for a in (self.u, self.par, self.f, self.dfdu, self.dfdp)]

    def __call__(self, y, angle: float):
        """(f, dfdu) at state (y, sin angle, cos angle), as NativeFunc.jacobian returns them
        (views of the buffers: used before the next call)."""
        n = len(y)
        self.u[:n] = y
        self.u[n], self.u[n + 1] = math.sin(angle), math.cos(angle)
        self.dfdu[:] = 0.0
        self.dfdp[:] = 0.0
        pu, ppar, pf, pj, pp = self._args
        self._func(self.ndim, pu, None, ppar, 1, pf, pj, pp)
        return self.f, self.dfdu.reshape(self.ndim, self.ndim).T


def monodromy(func: NativeFunc, par, y0, u0: float, n: int) -> np.ndarray:
    """The monodromy matrix of the independent coordinates and speeds (n x n) over one
    crank turn from angle u0: y' = f(y, u), Phi' = df/dy Phi, Phi(u0) = I, with FUNC's own
    dfdu and the oscillator held on its circle (x_s = sin u, y_c = cos u).  The reduced
    system is periodic in u, not autonomous: it has no trivial multiplier."""
    par = np.asarray(par, float)
    jacobian = Jacobian(func, par)

    def rhs(u, z):
        f, J = jacobian(z[:n], u)
        return np.concatenate((f[:n], (J[:n, :n] @ z[n:].reshape(n, n)).ravel()))

    z0 = np.r_[np.asarray(y0, float), np.eye(n).ravel()]
    sol = solve_ivp(rhs, (u0, u0 + 2 * np.pi), z0, method="DOP853", rtol=RTOL, atol=ATOL)
    if not sol.success:
        raise RuntimeError(f"solve_ivp: {sol.message}")
    return sol.y[n:, -1].reshape(n, n)


def orbit_multipliers(func: NativeFunc, solution, n: int) -> np.ndarray:
    """Monodromy eigenvalues of one AUTO solution (its state and crank angle at t = 0)."""
    u0 = math.atan2(solution.u[0, n], solution.u[0, n + 1])
    return np.linalg.eigvals(monodromy(func, solution.par, solution.u[0, :n], u0, n))


def count_reduced(eig) -> stability.Counts:
    """`stability.Counts` of the reduced system's eigenvalues (none is trivial: all count)."""
    out = np.asarray(eig, complex)
    out = out[np.abs(out) > 1.0 + stability.COUNT_TOL]
    real = np.abs(out.imag) <= stability.REAL_TOL
    return stability.Counts(int(np.sum(real & (out.real > 0))), int(np.sum(real & (out.real < 0))),
                            int(np.sum(~real)) // 2)


def clearance(multipliers) -> float:
    """How far the multipliers nearest the unit circle lie from it: min ||z| - 1| over the
    non-trivial ones (`stability.nontrivial`: AUTO's trivial 1 dropped; the oscillator's
    ~3.5e-6 is never near)."""
    m = np.asarray(multipliers, complex)
    return float(np.min(np.abs(np.abs(m) - 1.0))) if m.size else float("nan")


def _step(model, event, restart: Path, ntst: int, h: float, sign: int, V_range, work: Path):
    """One AUTO step of size h from the event's orbit: (V, amplitude, solution, AUTO's
    multipliers)."""
    tag = f"side{'+' if sign > 0 else '-'}{h:.3g}"
    c = sweep_constants(model.layout, model.entry.continuation, *V_range, 1.0, irs=event.label).with_(
        IRS=event.label, DS=sign * h, DSMAX=h, DSMIN=h / 10, IADS=0, NMX=2, NPR=1, ILP=0, ISP=1, NTST=ntst,
        UZSTOP={})
    r = run_auto(model.executable, write_constants(c, work / f"c.in.{tag}"), work, tag, restart=restart)
    points = [(b, i) for b in read_fort7(r.b) for i in range(len(b.pt))]
    if len(points) < 2:
        raise AutoError(f"side run {tag} from label {event.label} of s.{event.source} wrote {len(points)} point(s)")
    b, i = points[-1]
    solution = read_fort8(r.s)[-1]
    multipliers = read_fort9(r.d).find(abs(int(b.number)), abs(int(b.pt[i]))).multipliers
    return (float(b.column(model.entry.continuation)[i]), float(b.column(model.layout.amplitude_name)[i]),
            solution, multipliers)


def _side(func, n, step) -> Side:
    V, amp, solution, multipliers = step
    eig = orbit_multipliers(func, solution, n)
    return Side(V, amp, tuple(complex(x) for x in stability.nontrivial(multipliers)),
                stability.count(multipliers).as_tuple(), tuple(complex(x) for x in eig),
                count_reduced(eig).as_tuple(), clearance(stability.nontrivial(multipliers)), clearance(eig))


def ladder(nearest: float) -> tuple[float, ...]:
    """`H_LADDER`, started lower for an event within 8e-5 (in V and amplitude) of another
    one: from a step of an eighth of that distance (a flip next to a fold, 1e-5 apart)."""
    if not nearest < 8 * H_LADDER[0]:
        return H_LADDER
    h0 = max(nearest / 8, 1e-9)
    return tuple(h0 * 2 ** k for k in range(64) if h0 * 2 ** k < H_LADDER[0]) + H_LADDER


def check_event_sides(model_name: str, event, raw: Path, lib: Path, work: Path, V_range,
                      install: AutoInstall | None = None, nearest: float = math.inf) -> SideCheck:
    """The side orbits of `event` of a curve whose raw files are in `raw` (see the module
    docstring for the choice of h; `nearest` is the distance to the nearest other event,
    see `ladder`); errors are returned in `SideCheck.error`."""
    model = prepare_model(model_name, install)
    n = model.layout.ndim - 2
    func = NativeFunc(lib, model.layout.ndim, model.layout.npar)
    restart = Path(raw) / f"s.{event.source}"
    work.mkdir(parents=True, exist_ok=True)
    counts = lambda c: None if c is None else c.as_tuple()
    check = SideCheck(event.type, event.V, event.amplitude, counts(event.counts_before), counts(event.counts_after))
    tried = []
    try:
        for h in ladder(nearest):
            minus = _step(model, event, restart, SIDE_NTST, h, -1, V_range, work)
            plus = _step(model, event, restart, SIDE_NTST, h, +1, V_range, work)
            cm, cp = (clearance(stability.nontrivial(s[3])) for s in (minus, plus))
            km, kp = (stability.count(s[3]) for s in (minus, plus))
            if min(cm, cp) >= MARGIN and km != kp:
                return SideCheck(**{**check.__dict__, "h": h, "minus": _side(func, n, minus),
                                    "plus": _side(func, n, plus), "tried": tuple(tried)})
            tried.append((h, km.as_tuple(), cm, kp.as_tuple(), cp))
    except (AutoError, RuntimeError, KeyError, ValueError) as err:
        return SideCheck(**{**check.__dict__, "tried": tuple(tried),
                            "error": f"{type(err).__name__}: {str(err).splitlines()[0]}"})
    return SideCheck(**{**check.__dict__, "tried": tuple(tried),
                        "error": f"no step h <= {H_MAX:g} reaches orbits of different counts with every multiplier "
                                 f"{MARGIN:g} off the unit circle on both sides: (h, counts and clearance at DS < 0, "
                                 f"at DS > 0) = " + ", ".join(f"({h:.3g}, {a}, {x:.2g}, {b}, {y:.2g})"
                                                              for h, a, x, b, y in tried)})


def cpu_seconds() -> float:
    """CPU seconds of this process and of its children waited for (AUTO's runs)."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                 resource.getrusage(resource.RUSAGE_CHILDREN)))


def run_curve(model: str, values: dict, V_min: float, V_max: float, amp_max: float, overrides: dict | None,
              out: str, auto_dir: str):
    """A process-pool job: one curve (on one core, workers=1), with the pipeline's sweep
    constants or `overrides`.  Returns (curve or None, wall seconds, CPU seconds, error
    message or "")."""
    os.environ["OMP_NUM_THREADS"] = "1"
    t, c = time.perf_counter(), cpu_seconds()
    try:
        curve = compute_curve(model, values, V_min, V_max, out, amp_max=amp_max, install=AutoInstall.locate(auto_dir),
                              progress=None, sweep_overrides=overrides, workers=1)
    except Exception as err:  # reported by the tests of this case, the others go on
        return (None, time.perf_counter() - t, cpu_seconds() - c,
                f"{type(err).__name__}: {err}\n{traceback.format_exc(limit=3)}")
    return curve, time.perf_counter() - t, cpu_seconds() - c, ""


def run_sides(model: str, events: list, raw: str, lib: str, work: str, V_range, auto_dir: str):
    """A process-pool job: the side checks of a curve's events.  Returns (side checks,
    wall seconds, CPU seconds)."""
    os.environ["OMP_NUM_THREADS"] = "1"
    t, c = time.perf_counter(), cpu_seconds()
    install = AutoInstall.locate(auto_dir)

    def nearest(k, e):
        return min((math.hypot(o.V - e.V, o.amplitude - e.amplitude) for j, o in enumerate(events)
                    if j != k and o.piece == e.piece), default=math.inf)

    sides = tuple(check_event_sides(model, e, Path(raw), Path(lib), Path(work) / str(k), V_range, install,
                                    nearest(k, e))
                  for k, e in enumerate(events))
    return sides, time.perf_counter() - t, cpu_seconds() - c
