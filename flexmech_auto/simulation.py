"""Time-domain verification beside the continuation (`flexmech simulate`).

The same generated equations AUTO continues, integrated over many crank turns at each
crank speed of a sweep, up and down, each speed starting from the last state of the
previous one (so the jumps show their hysteresis):

* the drive is put on its circle (oscillator state (sin u, cos u), u the crank angle);
  the independent coordinates and their speeds y (``layout.state`` without the
  oscillator's ``xs, yc``: n = NDIM - 2 of them, any number of modes) obey the
  2 pi-periodic ODE y' = f(y, u), ' = d/du, of FUNC's first n components;
* the integrator is DOP853 in C (csrc/fm_integrate.c), linked into one shared library
  with the model's FUNC and called once per speed through ctypes: no Python in the
  inner loop (measured against scipy's solve_ivp, GSL and others in
  bench/README-simulate.md: 18x faster than solve_ivp's DOP853 through a callback; the
  issue's 201 speeds x 300 turns both ways take ~37 s of CPU per direction, one thread
  each);
* after `transient` turns, every turn's end (u = 0 mod 2 pi) is recorded: the Poincare
  points of the once-per-turn map;
* over the recorded turns one tangent vector of the variational equations
  v' = J v, J the n x n block of FUNC's own dfdu (IJAC = 1), renormalised once per turn,
  gives the largest Lyapunov exponent **per crank turn** (divide by 2 pi for per unit of
  u = crank angle; per second of time multiply by the crank speed in turns per second).
  On a stable periodic orbit of k turns it is ln|mu| / k, mu the orbit's largest
  non-trivial Floquet multiplier: negative; it reaches 0 at a fold or flip and is
  positive on a chaotic attractor.

Beside the simulated points, `auto_orbits` gives the AUTO branches' own Poincare points:
for every labelled orbit of a curve's (or a cascade's) s-files, the state where the
oscillator's angle is 0 mod 2 pi, by AUTO's own piecewise polynomials (degree NCOL on
each mesh interval).  AUTO's orbit starts at crank angle 0 only where STPNT put it
((xs, yc) = (0, 1) at t = 0): its integral phase condition lets the orbit slide in time
along a continuation, and a branch switch at a flip starts wherever the flip's orbit
was.  Measured at t = 0: 4e-6 .. 0.018 rad along the M = 2, R1 = 0.04 curve, 0.19 rad on
its period-2 branch, 0.04 .. 0.05 rad for M = 9.2, R1 = 0.087; the first mesh point
would be off by that times ``|gamma'|``, ~3e-3, against the 1e-6 asked for.  So the point
is located by the oscillator's angle, not taken as the first mesh point.

Plain data and files: no plotting here (`plotting_time` draws ``bifurcation.png``).
"""

from __future__ import annotations

import csv
import ctypes
import io
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .analysis import stability
from .analysis.resonance import Event, ResonanceCurve
from .atomic import write_text_atomic
from .fortfiles import read_fort8, read_fort9
from .native import build_shared_library
from .codegen.support import CSRC, csrc_sources
from .continuation.model import cache_root, prepare_model
from .continuation.store import load_curve
from .progress import Say, quiet, to_stderr
from .runner import AutoInstall

TWO_PI = 2.0 * np.pi
INTEGRATOR_SOURCE = "fm_integrate.c"
# DOP853's tolerances.  Measured on the slider-crank (bench/README-simulate.md): the
# Poincare point after 300 turns is within 4e-12 of a run at rtol 1e-13, far below the
# 1e-6 the comparison with AUTO asks; 1e-11 costs 1.4x the time for 2e-12.
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-12
DEFAULT_TURNS = 300
DEFAULT_TRANSIENT = 100
# Period detection on the recorded points: the smallest p <= MAX_PERIOD with
# |P[k + p] - P[k]| <= PERIOD_TOL (max norm) over the last PERIOD_WINDOW points.
MAX_PERIOD = 16
PERIOD_TOL = 1e-7
PERIOD_WINDOW = 32
# fm_integrate.c's status codes.
STATUS_NAMES = {0: "ok", 1: "FUNC failed (the mechanism cannot assemble, or f is not finite)",
                2: "step size too small (the mechanism stops assembling)",
                3: "over 10000 steps in one turn (the motion runs into a configuration where the mechanism "
                   "stops assembling)", 4: "bad argument", 5: "out of memory"}
DIRECTIONS = ("up", "down")


# ----------------------------------------------------------------------------------------
# The compiled integrator

def integrator_library(model, install: AutoInstall | None = None, cache_dir: Path | None = None) -> Path:
    """The shared library of `model`'s FUNC with csrc/ and the turn integrator
    (csrc/fm_integrate.c), built once and cached by content."""
    install = install or AutoInstall.locate()
    cache = Path(cache_dir or cache_root()) / "so"
    return build_shared_library(model.source, cache, install=install,
                                extra_sources=csrc_sources(INTEGRATOR_SOURCE),
                                include_dirs=[CSRC])


class TurnIntegrator:
    """``fm_sim_turns`` of a model's shared library: DOP853 over whole crank turns.

    One instance may be used from several threads at once (each call gets its own
    arrays; the C code is re-entrant and ctypes releases the GIL during the call)."""

    def __init__(self, library: str | os.PathLike, layout, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL):
        self._lib = ctypes.CDLL(str(library))
        dbl = ctypes.POINTER(ctypes.c_double)
        f = self._lib.fm_sim_turns
        f.restype = ctypes.c_int
        f.argtypes = [ctypes.c_int, ctypes.c_int, dbl, dbl, dbl, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                      dbl, dbl, dbl, ctypes.POINTER(ctypes.c_long)]
        self._f, self._dbl = f, dbl
        self.ndim, self.npar = layout.ndim, layout.npar
        self.n = layout.ndim - 2
        self.rtol, self.atol = float(rtol), float(atol)

    def turns(self, par: np.ndarray, y: np.ndarray, turns: int, *, tangent: np.ndarray | None = None,
              h: np.ndarray | None = None, record: bool = True, stats: np.ndarray | None = None):
        """Integrate `turns` turns from state `y` at u = 0 (y, `tangent` and the step size
        `h`, a 1-array, are updated in place).  Returns (status, points (turns, n) or None,
        ln growth of the tangent per turn or None)."""
        p = lambda a: None if a is None else a.ctypes.data_as(self._dbl)
        assert y.dtype == float and y.flags.c_contiguous and y.shape == (self.n,)
        h = np.zeros(1) if h is None else h
        points = np.empty((turns, self.n)) if record else None
        growth = np.empty(turns) if tangent is not None else None
        st = np.zeros(3, np.int64) if stats is None else stats
        status = self._f(self.ndim, self.npar, p(par), p(y), p(tangent), int(turns), self.rtol, self.atol, p(h),
                         p(points), p(growth), st.ctypes.data_as(ctypes.POINTER(ctypes.c_long)))
        return status, points, growth


# ----------------------------------------------------------------------------------------
# Results

@dataclass(frozen=True)
class Sweep:
    """One direction of a simulated speed sweep.

    Attributes
    ----------
    direction : str
        ``up`` or ``down``.
    V : ndarray, shape (S,)
        The speeds, in the order swept.
    points : ndarray, shape (S, R, n)
        The recorded Poincare points (state at u = 0 mod 2 pi after each of the last R =
        turns - transient turns); NaN where the integration failed.
    lyapunov : ndarray, shape (S,)
        Largest Lyapunov exponent per crank turn over the recorded turns (NaN on failure).
    period : ndarray of int, shape (S,)
        Period of the recorded points in turns (`period_of`), 0 when none up to MAX_PERIOD
        (chaotic, quasi-periodic, or not settled).
    status : ndarray of int, shape (S,)
        fm_integrate.c's status (0: ok; `STATUS_NAMES`).  After a failure the next speed
        starts from rest.
    """

    direction: str
    V: np.ndarray
    points: np.ndarray = field(repr=False)
    lyapunov: np.ndarray
    period: np.ndarray
    status: np.ndarray

    @property
    def last(self) -> np.ndarray:
        """The last recorded point at each speed, shape (S, n)."""
        return self.points[:, -1, :]

    def attractor(self, k: int) -> np.ndarray:
        """The distinct points of the attractor at speed index k: the last `period` points
        (all recorded points when no period was found)."""
        p = int(self.period[k])
        return self.points[k, -p:, :] if p > 0 else self.points[k]


@dataclass(frozen=True)
class AutoOrbit:
    """A labelled AUTO orbit's own Poincare points.

    V: crank speed; turns: its period in crank turns (PAR(11) / 2 pi); points: shape
    (turns, n), the state at crank angle 0 mod 2 pi in order along the orbit; stable: no
    non-trivial multiplier outside the unit circle (None without multipliers);
    multipliers: from the d-file; phase: the crank angle at AUTO's t = 0 (first mesh
    point), in (-pi, pi]; source: the s-file; label: its LAB."""

    V: float
    turns: int
    points: np.ndarray = field(repr=False)
    stable: bool | None
    multipliers: np.ndarray = field(repr=False)
    phase: float
    source: str
    label: int

    @property
    def max_multiplier(self) -> float | None:
        """The largest modulus of a non-trivial multiplier (None without multipliers)."""
        m = stability.nontrivial(self.multipliers)
        return float(np.max(np.abs(m))) if m.size else None


@dataclass(frozen=True)
class Simulation:
    """A simulated speed sweep with the AUTO orbits it is drawn over.

    `state` names the n components of every point (``layout.state`` without the
    oscillator); `lyapunov` values are per crank turn.  `events` are the AUTO events
    (LP, PD, ...) of the curves given for the overlay."""

    model: str
    parameters: dict
    state: tuple[str, ...]
    turns: int
    transient: int
    rtol: float
    atol: float
    sweeps: dict
    auto: list = field(default_factory=list, repr=False)
    events: list = field(default_factory=list)
    seconds: float = 0.0
    stats: dict = field(default_factory=dict)

    def sweep(self, direction: str) -> Sweep:
        return self.sweeps[direction]


# ----------------------------------------------------------------------------------------
# Analysis of recorded points

def period_of(points: np.ndarray, tol: float = PERIOD_TOL, max_period: int = MAX_PERIOD,
              window: int = PERIOD_WINDOW) -> int:
    """The smallest p <= max_period with ``max |P[k + p] - P[k]| <= tol`` over the last
    `window` points (0 when there is none, or when the points are not finite)."""
    pts = np.asarray(points, float)
    if not np.all(np.isfinite(pts)):
        return 0
    for p in range(1, max_period + 1):
        w = min(window, len(pts) - p)
        if w < 1:
            break
        if np.max(np.abs(pts[-w:] - pts[-w - p:-p])) <= tol:
            return p
    return 0


def set_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance (max norm) between two point sets, shapes (k, n) and (l, n):
    how far the simulated attractor lies from an AUTO orbit's Poincare points."""
    d = np.max(np.abs(np.asarray(a)[:, None, :] - np.asarray(b)[None, :, :]), axis=2)
    return float(max(np.min(d, axis=1).max(), np.min(d, axis=0).max()))


def jumps(sweep: Sweep, factor: float = 5.0, floor: float = 0.05) -> list[tuple[float, float]]:
    """The jumps of a sweep: consecutive speeds (V_k, V_k+1) whose attractors' centroids
    (the mean of `Sweep.attractor`) lie farther apart (max norm) than `factor` times the
    median such step and than `floor` times the largest ``|point|`` of the sweep, and than
    the steps either side: a change of branch, not the drift along one.  A flip moves the centroid continuously (the two
    points of the new orbit split either side of the old one), so it is no jump.  In
    sweep order."""
    S = len(sweep.V)
    if S < 2:
        return []
    c = np.array([np.mean(sweep.attractor(k), axis=0) for k in range(S)])
    d = np.max(np.abs(np.diff(c, axis=0)), axis=1)
    finite = np.isfinite(d)
    if not finite.any():
        return []
    scale = float(np.nanmax(np.abs(sweep.points)))
    limit = max(factor * float(np.median(d[finite])), floor * scale)
    # the largest of its neighbours: the approach to a fold steepens (a square root),
    # so the step before the jump may pass the limit too
    dd = np.where(finite, d, -np.inf)
    peak = (dd >= np.r_[-np.inf, dd[:-1]]) & (dd >= np.r_[dd[1:], -np.inf])
    return [(float(sweep.V[k]), float(sweep.V[k + 1])) for k in np.flatnonzero(finite & (d > limit) & peak)]


# ----------------------------------------------------------------------------------------
# AUTO's own Poincare points

def _lagrange(ts: np.ndarray, ys: np.ndarray, t: float) -> np.ndarray:
    """The polynomial through (ts, ys) (rows) at t."""
    w = np.ones(len(ts))
    for i in range(len(ts)):
        for j in range(len(ts)):
            if i != j:
                w[i] *= (t - ts[j]) / (ts[i] - ts[j])
    return w @ ys


def _orbit_at(sol, t: float) -> np.ndarray:
    """AUTO's orbit at scaled time t in [0, 1]: its polynomial of degree NCOL on the mesh
    interval holding t (fort.8 keeps NCOL + 1 equally spaced values per interval)."""
    ncol = sol.header.NCOL
    ntst = (len(sol.t) - 1) // ncol
    mesh = sol.t[::ncol]
    j = int(np.clip(np.searchsorted(mesh, t, side="right") - 1, 0, ntst - 1))
    sl = slice(j * ncol, j * ncol + ncol + 1)
    return _lagrange(sol.t[sl], sol.u[sl], t)


def poincare_points_of(sol, n: int, period_slot: int = 10) -> tuple[int, np.ndarray, float]:
    """(turns, points (turns, n), phase) of one AUTO periodic solution: the state where the
    oscillator's angle atan2(xs, yc) is 0 mod 2 pi, in order along the orbit from t = 0,
    and the angle at t = 0."""
    T = float(sol.par[period_slot])
    turns = int(round(T / TWO_PI))
    if turns < 1 or abs(T - TWO_PI * turns) > 1e-6 * turns:
        raise ValueError(f"period {T} is not a whole number of crank turns")
    xs, yc = n, n + 1
    phase = float(np.arctan2(sol.u[0, xs], sol.u[0, yc]))
    out = []
    for m in range(turns):
        # the oscillator turns once per 2 pi of u, T t in scaled time: angle = phase + T t
        t = ((TWO_PI * (m + 1) - phase) / T) % 1.0
        for _ in range(3):                      # refine on AUTO's own oscillator state
            z = _orbit_at(sol, t)
            t = (t - np.arctan2(z[xs], z[yc]) / T) % 1.0
        out.append((t, _orbit_at(sol, t)[:n]))
    out.sort(key=lambda p: p[0])
    return turns, np.array([p for _, p in out]), phase


def _curve_dir(path: Path) -> ResonanceCurve | None:
    """The curve of a `flexmech curve` directory (curve.csv and events.json), else None."""
    if not ((path / "curve.csv").is_file() and (path / "events.json").is_file()):
        return None
    try:
        return load_curve(path)
    except (OSError, ValueError, KeyError):
        return None


def _solution_files(source) -> list[Path]:
    """The s-files behind `source`: a ResonanceCurve (its raw files), a curve directory
    (curve.csv, events.json), any other directory (every ``s.*`` below it: a cascade's
    ``period1/``, ``branchN_periodP/``), or an s-file."""
    if isinstance(source, ResonanceCurve):
        return sorted(Path(p) for k, p in source.raw.items() if k.startswith("s."))
    path = Path(source)
    if path.is_file():
        return [path]
    curve = _curve_dir(path)
    if curve is not None:
        return _solution_files(curve)
    return sorted(p for p in path.rglob("s.*") if p.is_file())


def auto_orbits(sources: Iterable, layout, parameters: dict, continuation: str = "V",
                rel_tol: float = 1e-6) -> list[AutoOrbit]:
    """Every labelled periodic orbit in the s-files of `sources` (see `_solution_files`)
    whose parameters other than `continuation` equal `parameters` (to `rel_tol`: AUTO
    ends a homotopy at its target to ~1e-7, e.g. R1 = 0.040000003), with its Poincare
    points and stability (from the d-file beside it), sorted by V."""
    n = layout.ndim - 2
    fixed = {layout.parameter_slot(k): float(v) for k, v in parameters.items() if k != continuation}
    v_slot = layout.parameter_slot(continuation)
    period_slot = layout.parameter_slot("PERIOD")
    seen, out = set(), []
    for s_file in dict.fromkeys(p.resolve() for src in sources for p in _solution_files(src)):
        try:
            solutions = read_fort8(s_file, allow_empty=True)
        except (OSError, ValueError):
            continue
        d_file = s_file.with_name("d." + s_file.name[2:])
        diag = None
        if d_file.is_file():
            try:
                diag = read_fort9(d_file, allow_empty=True)
            except (OSError, ValueError):
                diag = None
        for sol in solutions:
            if sol.header.NTST <= 0 or sol.ndim != layout.ndim or len(sol.par) <= period_slot:
                continue
            if any(abs(sol.par[s] - v) > rel_tol * max(1.0, abs(v)) for s, v in fixed.items()):
                continue
            try:
                turns, points, phase = poincare_points_of(sol, n, period_slot)
            except ValueError:
                continue
            mult = np.array([], complex)
            if diag is not None:
                try:
                    mult = np.asarray(diag.find(sol.branch, sol.point).multipliers, complex)
                except (KeyError, AttributeError):
                    mult = np.array([], complex)
            counts = stability.count(mult) if mult.size else None
            key = (round(float(sol.par[v_slot]), 12), turns, tuple(np.round(points[0], 10)))
            if key in seen:
                continue
            seen.add(key)
            out.append(AutoOrbit(float(sol.par[v_slot]), turns, points,
                                 None if counts is None else counts.unstable == 0, mult, phase,
                                 s_file.name, sol.label))
    out.sort(key=lambda o: (o.V, o.turns))
    return out


def _events_of(sources: Iterable) -> list[Event]:
    """The AUTO events of `sources`: a curve's, or those an ``events.json`` lists (a
    cascade's: every branch's), once each (type and V to 1e-9)."""
    events = []
    for src in sources:
        if isinstance(src, ResonanceCurve):
            events += src.events
            continue
        path = Path(src)
        curve = _curve_dir(path) if path.is_dir() else None
        if curve is not None:
            events += curve.events
        elif (path / "events.json").is_file():
            try:
                doc = json.loads((path / "events.json").read_text())
                events += [Event.from_dict(e) for e in doc.get("events", [])]
            except (OSError, ValueError, KeyError, TypeError):
                pass
    unique = {(e.type, round(e.V, 9)): e for e in events}
    return sorted(unique.values(), key=lambda e: e.V)


# ----------------------------------------------------------------------------------------
# The sweep

def _sweep_one(integ: TurnIntegrator, par: np.ndarray, v_slot: int, direction: str, speeds: np.ndarray,
               turns: int, transient: int, y0: np.ndarray, say, stats: np.ndarray) -> Sweep:
    n, R = integ.n, turns - transient
    S = len(speeds)
    par = par.copy()
    points = np.full((S, R, n), np.nan)
    lyap = np.full(S, np.nan)
    period = np.zeros(S, int)
    status = np.zeros(S, int)
    y = np.array(y0, float)
    v = np.ones(n) / np.sqrt(n)
    h = np.zeros(1)
    step = max(1, S // 10)
    for k, V in enumerate(speeds):
        par[v_slot] = V
        rc = 0
        if transient:
            rc, _, _ = integ.turns(par, y, transient, h=h, record=False, stats=stats)
        if rc == 0:
            rc, pts, growth = integ.turns(par, y, R, tangent=v, h=h, stats=stats)
            if rc == 0:
                points[k] = pts
                lyap[k] = float(np.mean(growth))
                period[k] = period_of(pts)
        status[k] = rc
        if rc != 0:
            say(f"[simulate {direction}] V = {V:.6g}: {STATUS_NAMES.get(rc, rc)}; the next speed starts from rest")
            y = np.zeros(n)
            v = np.ones(n) / np.sqrt(n)
            h[0] = 0.0
        if (k + 1) % step == 0 or k == S - 1:
            say(f"[simulate {direction}] {k + 1}/{S} speeds (V = {V:.6g}: period {period[k]}, "
                f"Lyapunov {lyap[k]:+.4g} per turn)")
    return Sweep(direction, np.asarray(speeds, float), points, lyap, period, status)


def compute_simulation(
    name: str,
    values: dict,
    V_values: Sequence[float],
    out: str | os.PathLike | None,
    *,
    turns: int = DEFAULT_TURNS,
    transient: int = DEFAULT_TRANSIENT,
    directions: Sequence[str] = DIRECTIONS,
    workers: int | None = None,
    curve_dirs: Iterable = (),
    y0: Sequence[float] | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    install: AutoInstall | None = None,
    progress: Say | None = to_stderr,
) -> Simulation:
    """Simulate catalog model `name` over the crank speeds `V_values`, up and/or down.

    Parameters
    ----------
    values : dict
        Parameter values by name (the rest take their defaults), validated as for a curve;
        not the crank speed.
    V_values : sequence of float
        The speeds (any order: ``up`` sweeps them ascending, ``down`` descending).
    out : path or None
        Directory for ``poincare.csv``, ``lyapunov.csv`` and ``simulation.json`` (written
        atomically); None: nothing is written.
    turns, transient : int
        Crank turns per speed, and how many of them are dropped before recording.
    directions : sequence of str
        ``"up"`` and/or ``"down"``; each starts from `y0` (default: rest, y = 0) at its
        first speed and runs in its own thread (`workers`, default one per direction up
        to the cores).
    curve_dirs : iterable
        AUTO results to compare with: curve directories (`flexmech curve`), cascade or
        any directories holding AUTO's s./d. files, or ResonanceCurve objects; their
        labelled orbits' Poincare points go to `Simulation.auto`, their events to
        `Simulation.events`.
    rtol, atol : float
        DOP853's tolerances.
    """
    say = progress or quiet
    wall = time.perf_counter()
    if not 0 <= transient < turns:
        raise ValueError(f"need 0 <= transient < turns; got transient={transient}, turns={turns}")
    bad = [d for d in directions if d not in DIRECTIONS]
    if bad or not directions:
        raise ValueError(f"directions are 'up' and/or 'down'; got {list(directions)}")
    speeds = np.unique(np.asarray(V_values, float))
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ValueError("the crank speeds must be > 0 (at least one)")
    model = prepare_model(name, install)
    cont = model.entry.continuation
    if cont in values:
        raise ValueError(f"{cont} is the crank speed the simulation sweeps: give its values as V_values (--V), "
                         f"not a value of {cont}")
    params = model.parameters.validate(dict(values))
    layout = model.layout
    lib = integrator_library(model, install)
    integ = TurnIntegrator(lib, layout, rtol, atol)
    par = np.zeros(layout.npar)
    for k, v in params.items():
        par[layout.parameter_slot(k)] = v
    v_slot = layout.parameter_slot(cont)
    n = integ.n
    start = np.zeros(n) if y0 is None else np.asarray(y0, float)
    if start.shape != (n,):
        raise ValueError(f"y0 needs {n} values ({', '.join(layout.state[:n])}); got {start.shape}")
    order = {"up": speeds, "down": speeds[::-1]}
    stats = {d: np.zeros(3, np.int64) for d in directions}
    say(f"[{name}] simulating {len(speeds)} speeds x {turns} turns ({transient} dropped), "
        f"{' and '.join(directions)}")
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(directions)))
    run = lambda d: _sweep_one(integ, par, v_slot, d, order[d], turns, transient, start, say, stats[d])
    if n_workers > 1:
        with ThreadPoolExecutor(max_workers=n_workers) as pool:
            sweeps = dict(zip(directions, pool.map(run, directions)))
    else:
        sweeps = {d: run(d) for d in directions}
    seconds = time.perf_counter() - wall
    sources = list(curve_dirs)
    orbits = auto_orbits(sources, layout, params, cont) if sources else []
    events = _events_of(sources) if sources else []
    total = sum(stats.values())
    result = Simulation(name, {k: v for k, v in params.items() if k != cont}, tuple(layout.state[:n]), turns,
                        transient, rtol, atol, sweeps, orbits, events, seconds,
                        {"func_calls": int(total[0]), "steps": int(total[1]), "rejected_steps": int(total[2])})
    say(f"[{name}] {len(speeds)} speeds x {turns} turns x {len(directions)} direction(s) in {seconds:.2f} s "
        f"({total[0]} FUNC calls); {len(orbits)} AUTO orbits to compare with")
    if out is not None:
        write_simulation_outputs(result, Path(out))
    return result


# ----------------------------------------------------------------------------------------
# Files

def _csv_text(header: list[str], rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def write_simulation_outputs(sim: Simulation, out: Path) -> None:
    """``poincare.csv`` (one row per recorded point: direction, V, turn, the state),
    ``lyapunov.csv`` (one row per speed and direction: the exponent per turn, the period,
    the status), ``auto_poincare.csv`` (the AUTO orbits' points) and ``simulation.json``
    (settings, cost, jumps), each written atomically."""
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for d, sw in sim.sweeps.items():
        R = sw.points.shape[1]
        for k, V in enumerate(sw.V):
            for r in range(R):
                rows.append([d, repr(float(V)), sim.transient + r + 1] + [f"{x:.15g}" for x in sw.points[k, r]])
    write_text_atomic(out / "poincare.csv", _csv_text(["direction", "V", "turn", *sim.state], rows))
    rows = [[d, repr(float(V)), f"{sw.lyapunov[k]:.10g}", int(sw.period[k]), int(sw.status[k])]
            for d, sw in sim.sweeps.items() for k, V in enumerate(sw.V)]
    write_text_atomic(out / "lyapunov.csv",
                      _csv_text(["direction", "V", "lyapunov_per_turn", "period", "status"], rows))
    rows = [[repr(o.V), o.turns, m, "" if o.stable is None else int(o.stable), o.source, o.label]
            + [f"{x:.15g}" for x in o.points[m]] for o in sim.auto for m in range(o.turns)]
    write_text_atomic(out / "auto_poincare.csv",
                      _csv_text(["V", "turns", "point", "stable", "source", "label", *sim.state], rows))
    doc = {
        "model": sim.model, "parameters": sim.parameters, "state": list(sim.state),
        "turns": sim.turns, "transient": sim.transient, "rtol": sim.rtol, "atol": sim.atol,
        "lyapunov_unit": "per crank turn (divide by 2 pi for per unit crank angle)",
        "poincare_section": "u = 0 mod 2 pi (crank angle; oscillator (sin u, cos u) = (0, 1))",
        "integrator": "DOP853 in C on the compiled FUNC (csrc/fm_integrate.c)",
        "seconds": sim.seconds, "cost": sim.stats,
        "jumps": {d: jumps(sw) for d, sw in sim.sweeps.items()},
        "failed": {d: [float(V) for V, s in zip(sw.V, sw.status) if s != 0] for d, sw in sim.sweeps.items()},
        "auto_events": [{"type": e.type, "V": e.V} for e in sim.events],
    }
    write_text_atomic(out / "simulation.json", json.dumps(doc, indent=2) + "\n")
