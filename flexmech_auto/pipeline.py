"""The one place that chains generate -> build -> run AUTO -> parse -> analyse.

`compute_curve` computes one resonance curve of a catalog model: a homotopy from the
exact trivial orbit of STPNT to the requested crank length, the sweep in crank speed,
and re-location (with smaller steps) of every stability change AUTO stepped over.  Each
case runs in its own directory and keeps AUTO's raw files next to its parsed results,
which are written atomically.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .analysis.resonance import Event, ResonanceCurve, resonance_curve, unlocated_changes, write_curve_csv
from .codegen.auto_c import layout_of, render_c
from .codegen.catalog import catalog_entry
from .codegen.constants import homotopy_constants, render_constants, sweep_constants
from .eom import derive_eom
from .fortfiles import read_fort7, read_fort8, read_fort9
from .runner import AutoInstall, build_executable, run_auto

CSRC = Path(__file__).resolve().parent.parent / "csrc"
CSRC_SOURCES = ("fm_linalg.c", "fm_newton.c")
# Re-location of a stepped-over stability change: restart from the last labelled orbit
# before it with DSMAX divided by this factor, at most REFINE_ROUNDS times.
REFINE_FACTOR = 5.0
REFINE_ROUNDS = 3
DEFAULT_AMP_MAX = 0.5


def _progress_default(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@dataclass(frozen=True)
class Model:
    """A catalog model ready to run: its equations' layout and its AUTO executable."""

    name: str
    entry: object
    mechanism: object
    layout: object
    source: Path
    executable: Path


_MODEL_CACHE: dict[tuple, Model] = {}


def _cache_dir() -> Path:
    return Path(os.environ.get("FLEXMECH_CACHE", Path.home() / ".cache" / "flexmech_auto"))


def prepare_model(name: str, install: AutoInstall | None = None, cache_dir: Path | None = None) -> Model:
    """Derive, render and build model `name` (cached in-process and on disk by content)."""
    install = install or AutoInstall.locate()
    key = (name, install.root)
    if key in _MODEL_CACHE:
        return _MODEL_CACHE[key]
    entry = catalog_entry(name)
    mechanism = entry.build(**entry.kwargs)
    eom = derive_eom(mechanism)
    text = render_c(eom, entry.spec)
    cache = Path(cache_dir or _cache_dir())
    src_dir = cache / "src"
    src_dir.mkdir(parents=True, exist_ok=True)
    src = src_dir / f"{name}.c"
    if not src.is_file() or src.read_text() != text:
        tmp = src.with_name(src.name + f".tmp{os.getpid()}")
        tmp.write_text(text)
        os.replace(tmp, src)
    exe = build_executable(src, install, cache / "exe", extra_sources=[CSRC / s for s in CSRC_SOURCES],
                           include_dirs=[CSRC])
    model = Model(name, entry, mechanism, layout_of(eom), src, exe)
    _MODEL_CACHE[key] = model
    return model


def _write_constants(path: Path, constants) -> Path:
    path.write_text(render_constants(constants))
    return path


def compute_curve(
    name: str,
    values: dict,
    V_min: float,
    V_max: float,
    out: str | os.PathLike,
    *,
    amp_max: float = DEFAULT_AMP_MAX,
    install: AutoInstall | None = None,
    progress: Callable[[str], None] | None = _progress_default,
    refine: bool = True,
) -> ResonanceCurve:
    """One resonance curve of catalog model `name`, written to `out`.

    Parameters
    ----------
    values : dict
        Parameter values by name (the rest take their defaults); validated against the
        mechanism's ranges before AUTO runs.
    V_min, V_max : float
        Crank-speed range of the sweep (non-dimensional, eq. 34); the homotopy runs at
        V_min.
    out : path
        Directory for ``curve.csv``, ``events.json`` and AUTO's raw files.

    Raises
    ------
    ValueError
        For a parameter outside its range or an unknown name, before AUTO runs.
    """
    say = progress or (lambda m: None)
    entry = catalog_entry(name)
    mechanism = entry.build(**entry.kwargs)
    params = mechanism.validate(dict(values))
    cont = entry.continuation
    if not (0 < V_min < V_max):
        raise ValueError(f"the crank-speed range needs 0 < V_min < V_max; got V_min={V_min}, V_max={V_max}")
    if not amp_max > 0:
        raise ValueError(f"amp_max must be > 0; got {amp_max}")
    model = prepare_model(name, install)
    layout = model.layout
    out = Path(out)
    raw = out / "raw"
    raw.mkdir(parents=True, exist_ok=True)

    # Stage 1: homotopy from STPNT's exact orbit (homotopy parameter 0) at V = V_min.
    target = params[entry.homotopy]
    start = {k: v for k, v in params.items() if k != entry.homotopy}
    start[cont] = V_min
    c1 = homotopy_constants(layout, entry.homotopy, target).with_(PAR={**start, entry.homotopy: 0.0})
    say(f"[{name}] stage 1: homotopy {entry.homotopy} 0 -> {target:g} at {cont} = {V_min:g}")
    r1 = run_auto(model.executable, _write_constants(raw / "c.in.homotopy", c1), raw, "homotopy")
    # Stage 2: the sweep.
    c2 = sweep_constants(layout, cont, V_min, V_max, amp_max, irs="UZ1")
    say(f"[{name}] stage 2: sweep {cont} {V_min:g} -> {V_max:g} (stops at {layout.amplitude_name} > {amp_max:g})")
    r2 = run_auto(model.executable, _write_constants(raw / "c.in.sweep", c2), raw, "sweep", restart=r1.s)
    raw_files = {"b.sweep": r2.b, "s.sweep": r2.s, "d.sweep": r2.d, "b.homotopy": r1.b}
    curve = resonance_curve(name, params, read_fort7(r2.b), read_fort9(r2.d), continuation=cont,
                            amplitude=layout.amplitude_name, raw=raw_files)
    say(f"[{name}] {len(curve.V)} points, {len(curve.events)} events ({r1.seconds + r2.seconds:.2f} s of AUTO)")

    if refine:
        curve = _relocate_stepped_over(model, curve, c2, r2, raw, say)
    write_curve_outputs(curve, out)
    return curve


def _relocate_stepped_over(model: Model, curve: ResonanceCurve, c2, sweep_run, raw: Path, say) -> ResonanceCurve:
    """Re-run each stability change without an event from the last label before it, with
    smaller steps, until AUTO locates the bifurcation (NOTES pitfall: a complex pair can
    reach -1 within one step)."""
    changes = unlocated_changes(curve)
    if not changes:
        return curve
    solutions = read_fort8(sweep_run.s)
    labelled = sorted((s.point, s.label) for s in solutions)
    events = list(curve.events)
    for n, change in enumerate(changes, start=1):
        point_after = int(curve.point[change.index + 1])
        before = [(p, lab) for p, lab in labelled if p <= int(curve.point[change.index])]
        if not before:
            continue
        p0, lab = before[-1]
        steps = point_after - p0 + 2
        dsmax = c2.DSMAX
        found = None
        for round_ in range(1, REFINE_ROUNDS + 1):
            dsmax /= REFINE_FACTOR
            nmx = int(steps * (c2.DSMAX / dsmax)) + 20
            c = c2.with_(IRS=lab, DS=dsmax, DSMAX=dsmax, NMX=nmx, NPR=100000)
            tag = f"refine{n}.{round_}"
            say(f"[{model.name}] stability change near {model.entry.continuation} = {change.V[0]:.5g} without an event "
                f"({change.kind}?): re-locating from label {lab} with DSMAX = {dsmax:g}")
            r = run_auto(model.executable, _write_constants(raw / f"c.in.{tag}", c), raw, tag, restart=sweep_run.s)
            sub = resonance_curve(curve.model, curve.parameters, read_fort7(r.b), read_fort9(r.d),
                                  continuation=model.entry.continuation, amplitude=model.layout.amplitude_name,
                                  source=tag)
            lo, hi = sorted(change.V)
            pad = 0.05 * (hi - lo) + 1e-9
            hits = [e for e in sub.events if lo - pad <= e.V <= hi + pad]
            if hits:
                found = hits
                break
        if found:
            for e in found:
                events.append(Event(e.type, e.V, e.amplitude, e.multipliers, change.index, e.source, e.piece))
            say(f"[{model.name}]   located: " + ", ".join(f"{e.type} at {e.V:.6g}" for e in found))
        else:
            say(f"[{model.name}]   not located after {REFINE_ROUNDS} refinements; kept as an unresolved change")
    return curve.with_events(events)


def write_curve_outputs(curve: ResonanceCurve, out: Path) -> None:
    """``curve.csv`` and ``events.json`` in `out`, each written atomically."""
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f".curve.csv.tmp{os.getpid()}"
    write_curve_csv(curve, tmp)
    os.replace(tmp, out / "curve.csv")
    doc = {
        "model": curve.model,
        "parameters": curve.parameters,
        "events": [e.to_dict() for e in curve.events],
        "unresolved_stability_changes": [
            {"index": c.index, "V": list(c.V), "kind": c.kind}
            for c in unlocated_changes(curve)
            if not any(e.index == c.index for e in curve.events)
        ],
        "raw": {k: os.path.relpath(v, out) for k, v in curve.raw.items()},
    }
    tmp = out / f".events.json.tmp{os.getpid()}"
    tmp.write_text(json.dumps(doc, indent=2) + "\n")
    os.replace(tmp, out / "events.json")
