"""AUTO's own Poincare points, for the overlay: `poincare_points_of` one periodic solution
(located by the oscillator's angle on AUTO's piecewise polynomials), `auto_orbits` of every
labelled orbit in a curve's or cascade's s-files, and `events_of` their AUTO events.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np

from ..analysis import stability
from ..analysis.resonance import Event, ResonanceCurve
from ..continuation.store import load_curve
from ..fortfiles import read_fort8, read_fort9
from .results import AutoOrbit

TWO_PI = 2.0 * np.pi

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


def check_sources(sources: Iterable) -> None:
    """The one-line errors of the AUTO results a simulation is drawn over, before any work
    starts: every path must exist and hold results, a curve directory (curve.csv,
    events.json; read back by `load_curve`, whose error names the damaged file), a cascade
    or any directory with AUTO's ``s.*`` files below it, or an s-file.  ResonanceCurve
    objects pass as they are."""
    for src in sources:
        if isinstance(src, ResonanceCurve):
            continue
        try:
            path = Path(src)
        except TypeError:
            raise ValueError(f"curves takes result directories (a flexmech curve or cascade out) or AUTO "
                             f"s-files, got {src!r}") from None
        if not path.exists():
            raise ValueError(f"curve directory {path} does not exist (curves / --curve take a flexmech curve or "
                             f"cascade directory, or an AUTO s-file)")
        if path.is_file():
            try:
                if not read_fort8(path):
                    raise ValueError("no solutions")
            except (OSError, ValueError) as err:
                raise ValueError(f"{path}: not an AUTO solution file (s.NAME) of periodic orbits: "
                                 f"{str(err).splitlines()[0] if str(err) else type(err).__name__}") from None
            continue
        if (path / "curve.csv").exists():
            load_curve(path)            # ResultFileError naming the file and what is wrong
            continue
        if (path / "events.json").exists():     # a cascade's: every branch's events
            try:
                doc = json.loads((path / "events.json").read_text())
                [Event.from_dict(e) for e in doc.get("events", [])]
            except json.JSONDecodeError as err:
                raise ValueError(f"{path / 'events.json'}: not valid JSON (line {err.lineno}, column {err.colno}: "
                                 f"{err.msg})") from None
            except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
                raise ValueError(f"{path / 'events.json'}: not a curve's or a cascade's events "
                                 f"({type(err).__name__}: {err})") from None
        if not any(p.is_file() for p in path.rglob("s.*")):
            raise ValueError(f"{path} holds no results: no curve.csv and events.json of a flexmech curve, no AUTO "
                             f"s-file (s.NAME) below it")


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


def events_of(sources: Iterable) -> list[Event]:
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
