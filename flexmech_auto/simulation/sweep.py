"""The simulated speed sweep: `compute_simulation` (a catalog model over crank speeds, up
and/or down, each direction in its own thread) and the sweep of one direction, each speed
starting from the last state of the previous one.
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
from .orbits import auto_orbits, events_of
from .outputs import write_simulation_outputs
from .points import period_of
from .results import Simulation, Sweep

DEFAULT_TURNS = 300
DEFAULT_TRANSIENT = 100
DIRECTIONS = ("up", "down")


def _sweep_one(integ: TurnIntegrator, par: np.ndarray, v_slot: int, direction: str, speeds: np.ndarray,
               turns: int, transient: int, y0: np.ndarray, say, stats: np.ndarray) -> Sweep:
    """One direction of the sweep: `speeds` in the order given, each speed from the last state of
    the one before (from rest after a failure); `stats` (FUNC calls, steps, rejected steps)
    is added to in place."""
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
    events = events_of(sources) if sources else []
    total = sum(stats.values())
    result = Simulation(name, {k: v for k, v in params.items() if k != cont}, tuple(layout.state[:n]), turns,
                        transient, rtol, atol, sweeps, orbits, events, seconds,
                        {"func_calls": int(total[0]), "steps": int(total[1]), "rejected_steps": int(total[2])})
    say(f"[{name}] {len(speeds)} speeds x {turns} turns x {len(directions)} direction(s) in {seconds:.2f} s "
        f"({total[0]} FUNC calls); {len(orbits)} AUTO orbits to compare with")
    if out is not None:
        write_simulation_outputs(result, Path(out))
    return result
