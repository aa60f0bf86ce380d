"""The simulated speed sweep: `compute_simulation` (a catalog model over crank speeds, up
and/or down, each direction in its own thread) and the sweep of one direction, each speed
starting from the last state of the previous one; `run_up`, where the down sweep starts;
`check_simulation` (`check_request`, `check_parameters`, `orbits.check_sources`), the
one-line errors of a request before any work starts.

Where each direction starts.  The up sweep starts from rest (y = 0: the rod straight and
still at crank angle 0, an assembled configuration) at the lowest speed.  The down sweep
cannot start from rest at the highest speed: rest is a configuration of the mechanism but
not a state of its motion there, and from it the transient may run away (the slider-crank
of M = 9.2, R1 = 0.087 from rest at V = 0.37: after 17 turns the deflection reaches
``|gamma| = 0.61``, where the foreshortened rod, ``1 - pi^2 gamma^2 / 4 = 0.08`` long, no
longer reaches the slider's line, ``R1 |sin u| = 0.078`` away, and the loop cannot close;
the up sweep, arriving from V = 0.3675, stays on the stable period-1 orbit there).
So the down sweep starts where a run-up from the up sweep's start arrives: from rest at
the lowest speed through the speeds ascending, `transient` turns at each (`run_up`); and
after a speed with no bounded motion it starts again from the run-up's state at the next
speed (from rest where the run-up found none either).
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from ..continuation.model import prepare_model
from ..progress import Say, quiet, to_stderr
from ..runner import AutoInstall
from .integrator import DEFAULT_ATOL, DEFAULT_RTOL, STATUS_NAMES, TurnIntegrator, integrator_library
from .orbits import auto_orbits, check_sources, events_of
from .outputs import write_simulation_outputs
from .points import period_of
from .results import Simulation, Sweep

DEFAULT_TURNS = 300
DEFAULT_TRANSIENT = 100
DIRECTIONS = ("up", "down")


def _whole(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_request(V_values, turns, transient, directions, workers) -> tuple[np.ndarray, tuple[str, ...]]:
    """The one-line errors of a simulation request that need no model, before any work
    starts: (the speeds, sorted and once each; the directions, once each, in order).

    Raises
    ------
    ValueError
        Naming the argument and its valid range: `turns` a whole number >= 1, `transient`
        a whole number with 0 <= transient < turns, `directions` ``up`` and/or ``down``,
        `workers` None or a whole number >= 1, `V_values` at least one finite speed > 0.
    """
    if not _whole(turns) or turns < 1:
        raise ValueError(f"turns takes a whole number of crank turns per speed >= 1, got {turns!r}")
    if not _whole(transient) or not 0 <= transient < turns:
        raise ValueError(f"transient takes the turns dropped before recording, a whole number with "
                         f"0 <= transient < turns (turns = {turns}), got transient = {transient!r}")
    if isinstance(directions, str):
        directions = (directions,)
    try:
        chosen = tuple(dict.fromkeys(directions))
    except TypeError:
        chosen = ()
    if not chosen or any(d not in DIRECTIONS for d in chosen):
        raise ValueError(f"directions takes 'up' and/or 'down', got {directions!r}")
    if workers is not None and (not _whole(workers) or workers < 1):
        raise ValueError(f"workers takes a whole number of threads >= 1 (or None: one per direction), "
                         f"got {workers!r}")
    if isinstance(V_values, (str, bytes)):
        raise ValueError(f"V takes crank speeds > 0 (a sequence of numbers), got {V_values!r}")
    try:
        speeds = np.asarray(V_values, float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"V takes crank speeds > 0 (a sequence of numbers), got {V_values!r}") from None
    if speeds.size == 0:
        raise ValueError(f"V takes crank speeds > 0 (finite, at least one), got none: {V_values!r}")
    bad = speeds[~(np.isfinite(speeds) & (speeds > 0))]
    if bad.size:
        raise ValueError(f"V takes crank speeds > 0 (finite, at least one), got {bad[:5].tolist()}"
                         + (f" and {bad.size - 5} more" if bad.size > 5 else "") + f" among {speeds.size} speeds")
    return np.unique(speeds), chosen


def check_parameters(model, values: dict, speeds: np.ndarray) -> dict:
    """The model's parameters for a simulation over `speeds`, validated by its parameter
    table (`ParameterTable.validate`: every name known, every value in its range, the
    loop's check), the speeds in the range of its crank speed, which `values` must not
    give.  Returns every parameter by name, the crank speed at its default."""
    cont = model.entry.continuation
    if cont in values:
        raise ValueError(f"{cont} is the crank speed the simulation sweeps: give its values as V (--V), "
                         f"not a value of {cont}")
    params = model.parameters.validate(dict(values))
    speed = next((r for r in model.parameters.ranges if r.name == cont), None)
    if speed is not None:
        for v in (float(np.min(speeds)), float(np.max(speeds))):
            speed.check(v)
    return params


def check_simulation(name: str, values: dict, V_values, turns, transient, directions, workers, curves,
                     overlay: bool, auto_dir=None) -> tuple[np.ndarray, tuple, list, AutoInstall]:
    """Every check of `fm.simulate`, before AUTO runs or anything is integrated: the
    request (`check_request`), the `curves` to draw (`check_sources`), two or more speeds
    for the curve an `overlay` without `curves` computes over them, and the parameters
    (`check_parameters`, on the model's parameter table); then the AUTO install of
    `auto_dir` is found.  Returns (speeds, directions, the curves as paths or
    ResonanceCurve objects, the install)."""
    speeds, directions = check_request(V_values, turns, transient, directions, workers)
    sources = [Path(c) if isinstance(c, (str, os.PathLike)) else c for c in curves]
    if overlay and not sources and len(speeds) < 2:
        raise ValueError(f"the AUTO overlay computes a curve over the speeds V, which needs two or more distinct "
                         f"speeds; got {[float(v) for v in speeds]} (give curves / --curve to draw, or "
                         f"overlay=False / --no-auto)")
    check_sources(sources)
    check_parameters(prepare_model(name), values, speeds)
    return speeds, directions, sources, AutoInstall.locate(auto_dir)


def run_up(integ: TurnIntegrator, par: np.ndarray, v_slot: int, speeds: np.ndarray, turns_each: int,
           y0: np.ndarray, stats: np.ndarray) -> np.ndarray:
    """The states a run-up arrives with: from `y0` at the first of `speeds` (ascending),
    `turns_each` turns at each speed, the next from the last state (from rest after a
    failure), as the up sweep goes but recording nothing.  Row k (shape (S, n)): the state
    after the turns at speeds[k], NaN where the motion was not bounded."""
    par = par.copy()
    states = np.full((len(speeds), integ.n), np.nan)
    y, h = np.array(y0, float), np.zeros(1)
    for k, V in enumerate(speeds):
        par[v_slot] = V
        rc, _, _ = integ.turns(par, y, turns_each, h=h, record=False, stats=stats)
        if rc == 0:
            states[k] = y
        else:
            y, h[0] = np.zeros(integ.n), 0.0
    return states


def _sweep_one(integ: TurnIntegrator, par: np.ndarray, v_slot: int, direction: str, speeds: np.ndarray,
               turns: int, transient: int, y0: np.ndarray, say, stats: np.ndarray,
               restarts: np.ndarray | None = None) -> Sweep:
    """One direction of the sweep: `speeds` in the order given, each speed from the last state of
    the one before.  The first speed, and a speed after one with no bounded motion, start
    from `restarts` there (row k for speeds[k]) where it has a finite row, else from `y0`
    at the first speed and from rest after a failure.  `stats` (FUNC calls, steps, rejected
    steps) is added to in place."""
    n, R = integ.n, turns - transient
    S = len(speeds)
    par = par.copy()
    points = np.full((S, R, n), np.nan)
    lyap = np.full(S, np.nan)
    period = np.zeros(S, int)
    status = np.zeros(S, int)
    usable = lambda k: restarts is not None and bool(np.all(np.isfinite(restarts[k])))
    y = np.array(restarts[0] if usable(0) else y0, float)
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
            nxt = k + 1 < S and usable(k + 1)
            say(f"[simulate {direction}] V = {V:.6g}: {STATUS_NAMES.get(rc, rc)}; the next speed starts from "
                + ("the run-up's state there" if nxt else "rest"))
            y = np.array(restarts[k + 1], float) if nxt else np.zeros(n)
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
        ``"up"`` and/or ``"down"``, each in its own thread (`workers`, default one per
        direction up to the cores).  The up sweep starts from `y0` at the lowest speed; the
        down sweep from `y0` at the highest speed when `y0` is given, else from the state a
        run-up from rest at the lowest speed arrives with there (`run_up`: `transient` turns
        per speed, `turns` when transient is 0; see the module's docstring for why not from
        rest).  After a speed with no bounded motion the up sweep starts again from rest,
        the down sweep from the run-up's state at the next speed where it has one.
    workers : int, optional
        Threads (default: one per direction, up to the cores).
    curve_dirs : iterable
        AUTO results to compare with: curve directories (`flexmech curve`), cascade or
        any directories holding AUTO's s./d. files, or ResonanceCurve objects; their
        labelled orbits' Poincare points go to `Simulation.auto`, their events to
        `Simulation.events`.
    y0 : sequence of float, optional
        The state (``layout.state`` without the oscillator) each direction starts from at
        its first speed; default: as above.
    rtol, atol : float
        DOP853's tolerances.

    Raises
    ------
    ValueError
        Before any integration: an argument out of its range (`check_request`), a
        parameter (`check_parameters`), a directory of `curve_dirs` that does not exist or
        holds no results (`check_sources`), a `y0` of the wrong size.
    """
    say = progress or quiet
    wall = time.perf_counter()
    speeds, directions = check_request(V_values, turns, transient, directions, workers)
    sources = list(curve_dirs)
    check_sources(sources)
    model = prepare_model(name, install)
    cont = model.entry.continuation
    params = check_parameters(model, values, speeds)
    layout = model.layout
    n = layout.ndim - 2
    start = np.zeros(n) if y0 is None else np.asarray(y0, float)
    if start.shape != (n,) or not np.all(np.isfinite(start)):
        raise ValueError(f"y0 takes {n} finite values ({', '.join(layout.state[:n])}); got {y0!r}")
    lib = integrator_library(model, install)
    integ = TurnIntegrator(lib, layout, rtol, atol)
    par = np.zeros(layout.npar)
    for k, v in params.items():
        par[layout.parameter_slot(k)] = v
    v_slot = layout.parameter_slot(cont)
    order = {"up": speeds, "down": speeds[::-1]}
    stats = {d: np.zeros(3, np.int64) for d in directions}
    say(f"[{name}] simulating {len(speeds)} speeds x {turns} turns ({transient} dropped), "
        f"{' and '.join(directions)}")
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(directions)))

    def run(d: str) -> Sweep:
        restarts = None
        if d == "down" and y0 is None:
            restarts = run_up(integ, par, v_slot, speeds, transient or turns, start, stats[d])[::-1]
        return _sweep_one(integ, par, v_slot, d, order[d], turns, transient, start, say, stats[d], restarts)

    if n_workers > 1:
        with ThreadPoolExecutor(max_workers=n_workers) as pool:
            sweeps = dict(zip(directions, pool.map(run, directions)))
    else:
        sweeps = {d: run(d) for d in directions}
    seconds = time.perf_counter() - wall
    lo, hi, each = f"{speeds[0]:.6g}", f"{speeds[-1]:.6g}", transient or turns
    starts = {"up": f"{'rest' if y0 is None else 'y0'} at V = {lo}",
              "down": f"y0 at V = {hi}" if y0 is not None else f"a run-up's state at V = {hi} (from rest at V = {lo}, "
                      f"{each} turns a speed; after a failure, its state at the next speed)"}
    orbits = auto_orbits(sources, layout, params, cont) if sources else []
    events = events_of(sources) if sources else []
    total = sum(stats.values())
    result = Simulation(name, {k: v for k, v in params.items() if k != cont}, tuple(layout.state[:n]), turns,
                        transient, rtol, atol, sweeps, orbits, events, seconds,
                        {"func_calls": int(total[0]), "steps": int(total[1]), "rejected_steps": int(total[2])},
                        {d: starts[d] for d in directions})
    say(f"[{name}] {len(speeds)} speeds x {turns} turns x {len(directions)} direction(s) in {seconds:.2f} s "
        f"({total[0]} FUNC calls); {len(orbits)} AUTO orbits to compare with")
    if out is not None:
        write_simulation_outputs(result, Path(out))
    return result
