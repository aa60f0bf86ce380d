"""The one place that chains generate -> build -> run AUTO -> parse -> analyse.

`compute_curve` computes one resonance curve of a catalog model: homotopies from the
exact trivial orbit of STPNT to the requested crank length at several seed speeds, the
sweeps in crank speed from each seed that starts a new piece, and re-location (with
smaller steps) of every stability change AUTO stepped over.  `run_sweep` runs curves
over a grid of crank lengths in parallel and resumes finished ones; `compute_boundaries`
adds AUTO's two-parameter loci (paper Fig. 5); `compute_experiment` the section 4.1.2
apparatus in physical units.  Each case runs in its own directory and keeps AUTO's raw
files next to its parsed results, which are written atomically.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from .analysis.events import FOLD_V_TOL, MERGE_TOL, account_run, merge_events
from .analysis.resonance import (Event, RejectedLabel, ResonanceCurve, Unresolved, chain_runs, combine_pieces,
                                 join_runs, slice_run, write_curve_csv)
from .analysis.stability import COUNT_TOL, LABEL_TOL
from .atomic import write_atomic as _atomic
from .atomic import write_text_atomic
from .codegen.catalog import catalog_entry
from .codegen.constants import homotopy_constants, sweep_constants
from .fortfiles import ParseError, read_fort7, read_fort8
from .parameters import ParameterTable
from .relocation import (EXTRA_STEPS, REFINE_FACTOR, REFINE_NTST, STEP_MARGIN, Ledger, read_run, settle_run,
                         write_constants)
from .runner import AutoError, AutoInstall, build_executable, run_auto



def _csrc_dir() -> Path:
    """The hand-written C linked into every model: the copy a wheel ships inside the
    package (``flexmech_auto/_csrc``, see setup.py), else ``csrc/`` of the checkout."""
    here = Path(__file__).resolve().parent
    packaged = here / "_csrc"
    return packaged if packaged.is_dir() else here.parent / "csrc"


CSRC = _csrc_dir()
CSRC_SOURCES = ("fm_linalg.c", "fm_newton.c", "fm_partition.c")
DEFAULT_AMP_MAX = 0.5
# Version of a finished case's files (2: multiplier counts, confirmed events, rejected
# labels and unresolved changes, multipliers.csv); a case of another version is rerun.
CASE_FORMAT = 2
DEFAULT_SEEDS = 5


def _progress_default(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@dataclass(frozen=True)
class Model:
    """A catalog model ready to run: its equations' layout, its parameters and its AUTO
    executable.  Plain data: a warm call gets it from the model cache without SymPy."""

    name: str
    entry: object
    parameters: ParameterTable
    layout: object
    source: Path
    executable: Path
    content_hash: str
    description: str = ""

    @property
    def conventions(self) -> str:
        """What events.json records of the model: the catalog's description, and the
        mechanism's own where it adds to it (a user's mechanism)."""
        own = self.description.strip()
        spec = self.entry.spec.description
        return spec if not own or own in spec else f"{spec}\n{own}"


@dataclass(frozen=True)
class _Card:
    """What deriving a model gives, kept in the model cache (``cards/``): the layout, the
    parameter table, the generated C file with its content hash, and the mechanism's
    description."""

    layout: object
    parameters: ParameterTable
    source: Path
    content_hash: str
    description: str = ""


_MODEL_CACHE: dict[tuple, Model] = {}
# The package files that decide a generated model: a change to any of them derives anew.
_GENERATOR_FILES = ("parameters.py", "eom.py", "mechanisms/*.py", "codegen/*.py", "codegen/templates/*.in")


def _cache_dir() -> Path:
    """The model cache: ``$FLEXMECH_CACHE``, else the user's cache directory
    (``$XDG_CACHE_HOME/flexmech_auto``, else ``~/.cache/flexmech_auto``)."""
    if os.environ.get("FLEXMECH_CACHE"):
        return Path(os.environ["FLEXMECH_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "flexmech_auto"


def _generator_fingerprint() -> str:
    """Hash of the package sources that generate models (`_GENERATOR_FILES`)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for pattern in _GENERATOR_FILES:
        for f in sorted(root.glob(pattern)):
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]


def _derive(entry, name: str, cache: Path) -> _Card:
    """Build the mechanism, derive its equations and render its C file (SymPy: the cold path)."""
    from .codegen.auto_c import layout_of, render_c  # SymPy, imported only here
    from .eom import derive_eom
        
    mechanism = entry.build(**entry.kwargs)
    eom = derive_eom(mechanism)
    text = render_c(eom, entry.spec)
    src_dir = cache / "src"
    src_dir.mkdir(parents=True, exist_ok=True)
    src = src_dir / f"{name}.c"
    if not src.is_file() or src.read_text() != text:
        write_text_atomic(src, text)
    return _Card(layout_of(eom), mechanism.parameter_table(), src, hashlib.sha256(text.encode()).hexdigest()[:16],
                 mechanism.description)


def _read_card(path: Path) -> _Card | None:
    """A card from the model cache, or None when it is missing, unreadable or stale (its C
    file gone or changed)."""
    try:
        card = pickle.loads(path.read_bytes())
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError, TypeError, ValueError):
        return None
    if not isinstance(card, _Card) or not card.source.is_file():
        return None
    if hashlib.sha256(card.source.read_bytes()).hexdigest()[:16] != card.content_hash:
        return None
    return card


def prepare_model(name: str, install: AutoInstall | None = None, cache_dir: Path | None = None) -> Model:
    """Model `name` ready to run: derived, rendered and built once, then cached in-process
    and on disk (its card by the catalog recipe and the generator's sources, its
    executable by content), so that a warm call runs no SymPy."""
    install = install or AutoInstall.locate()
    cache = Path(cache_dir or _cache_dir())
    entry = catalog_entry(name)
    # The spec is in the key: a user's model carries its file's hash there, so that an
    # edit between two calls of one session derives anew.
    key = (name, install.root, cache, repr(entry.spec))
    if key in _MODEL_CACHE and _MODEL_CACHE[key].executable.is_file() and _MODEL_CACHE[key].source.is_file():
        return _MODEL_CACHE[key]
    recipe = hashlib.sha256(f"{entry.recipe}\0{entry.spec!r}\0{_generator_fingerprint()}".encode()).hexdigest()[:16]
    # File names from the spec's name: a user model's name is a path (``file.py:function``).
    card_path = cache / "cards" / f"{entry.spec.name}-{recipe}.pkl"
    card = _read_card(card_path)
    if card is None:
        card = _derive(entry, entry.spec.name, cache)
        card_path.parent.mkdir(parents=True, exist_ok=True)
        _atomic(card_path, lambda tmp: tmp.write_bytes(pickle.dumps(card)))
    exe = build_executable(card.source, install, cache / "exe", extra_sources=[CSRC / s for s in CSRC_SOURCES],
                           include_dirs=[CSRC])
    model = Model(name, entry, card.parameters, card.layout, card.source, exe, card.content_hash, card.description)
    _MODEL_CACHE[key] = model
    return model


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
    n_seeds: int = DEFAULT_SEEDS,
    sweep_overrides: dict | None = None,
    workers: int | None = None,
    seed_all: bool = False,
) -> ResonanceCurve:
    """One resonance curve of catalog model `name`, written to `out`.

    Parameters
    ----------
    values : dict
        Parameter values by name (the rest take their defaults); validated against the
        mechanism's ranges before AUTO runs.
    V_min, V_max : float
        Crank-speed range of the sweep (non-dimensional, eq. 34).
    n_seeds : int
        Homotopies at V_min and at n_seeds - 1 further speeds: a curve whose resonance
        peaks pass `amp_max` falls into pieces below it, and each seed whose orbit is on
        no piece found so far starts a new one, continued both ways.
    out : path
        Directory for ``curve.csv``, ``multipliers.csv``, ``events.json`` and AUTO's raw
        files.
    refine : bool
        Re-run every count change no AUTO label explains (default); without it they are
        reported unresolved.
    sweep_overrides : dict, optional
        AUTO constants for the sweeps, by AUTO's names (e.g. ``{"DSMAX": 1e-3, "NTST":
        80, "NMX": 30000}`` for a finer run to check a curve against); re-runs scale from
        them.
    workers : int, optional
        AUTO re-runs in parallel (default: one per core).
    seed_all : bool
        Run every seed homotopy even where the sweep from V_min reaches V_max below
        `amp_max` (the curve is then whole, and by default the further seeds are skipped);
        a seed finds a branch that is not connected to that sweep (an isola) only if it
        happens to start on one.

    Raises
    ------
    ValueError
        For a parameter outside its range or an unknown name, before AUTO runs.
    """
    say = progress or (lambda m: None)
    wall = time.perf_counter()
    entry = catalog_entry(name)
    cont = entry.continuation
    if cont in values:
        raise ValueError(f"{cont} is the crank speed the curve sweeps: give its range as V_min and V_max "
                         f"(--V-min/--V-max), not a value of {cont}")
    if not (0 < V_min < V_max):
        raise ValueError(f"the crank-speed range needs 0 < V_min < V_max; got V_min={V_min}, V_max={V_max}")
    if not amp_max > 0:
        raise ValueError(f"amp_max must be > 0; got {amp_max}")
    model = prepare_model(name, install)
    params = model.parameters.validate(dict(values))
    layout = model.layout
    out = Path(out)
    raw = out / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    # events.json marks a finished case: it goes first, so that a run stopped half-way
    # (its raw files new, its events not) is never taken for a finished one.
    for stale in ("events.json", "failed.txt"):
        (out / stale).unlink(missing_ok=True)
    amp_name = layout.amplitude_name
    target = params[entry.homotopy]
    seeds = seed_speeds(V_min, V_max, n_seeds)
    pieces, runs_of_piece, raw_files = [], [], {}
    ledger = Ledger()

    def homotopy(k: int):
        """Stage 1: homotopy from STPNT's exact orbit (homotopy parameter 0) at V = seeds[k]."""
        tag = "" if k == 0 else str(k)
        start = {n: v for n, v in params.items() if n != entry.homotopy}
        start[cont] = seeds[k]
        c1 = homotopy_constants(layout, entry.homotopy, target).with_(PAR={**start, entry.homotopy: 0.0})
        r = run_auto(model.executable, write_constants(raw / f"c.in.homotopy{tag}", c1), raw, f"homotopy{tag}")
        ledger.add(r)
        return r

    # Seeds beyond the first look for pieces that the sweep from V_min cannot reach past
    # an amplitude stop.  Where that sweep reaches V_max with no such stop, the curve is
    # whole and they are not run (unless seed_all); otherwise their homotopies, which
    # need nothing from one another, run together, one per core.
    pool, ahead = None, {}
    n_workers = workers or os.cpu_count() or 1
    try:
        for k, V_seed in enumerate(seeds):
            tag = "" if k == 0 else str(k)
            if k == 1 and not seed_all and len(pieces) == 1 and _whole(pieces[0], V_min, V_max, amp_max):
                say(f"[{name}]   the sweep from {cont} = {V_min:g} reached {cont} = {V_max:g} below the amplitude "
                    f"stop: the curve is whole, no further seeds")
                break
            if k == 1 and n_workers > 1:
                pool = ThreadPoolExecutor(max_workers=min(n_workers, len(seeds) - 1))
                ahead = {j: pool.submit(homotopy, j) for j in range(1, len(seeds))}
            say(f"[{name}] seed {k}: homotopy {entry.homotopy} 0 -> {target:g} at {cont} = {V_seed:.4g}")
            r1 = ahead[k].result() if k in ahead else homotopy(k)
            raw_files[f"b.homotopy{tag}"] = r1.b
            branches = read_fort7(r1.b)
            if r1.stopped or not branches or len(branches[-1].pt) == 0:
                say(f"[{name}]   the homotopy failed ({r1.stopped or 'AUTO wrote no point'}); seed skipped")
                continue
            end = branches[-1]
            amp_seed = float(end.column(amp_name)[-1])
            reached = float(end.column(entry.homotopy)[-1])
            if not (np.isfinite(amp_seed) and abs(reached - target) <= 1e-6 * max(1.0, abs(target))):
                say(f"[{name}]   the homotopy did not reach {entry.homotopy} = {target:g} (a fold in {entry.homotopy}); seed skipped")
                continue
            if amp_seed > amp_max:
                say(f"[{name}]   {amp_name} = {amp_seed:.3g} > {amp_max:g} there; seed skipped")
                continue
            if pieces and any(p.passes_through(V_seed, amp_seed, V_max - V_min, amp_max) for p in pieces):
                say(f"[{name}]   the seed orbit lies on a piece already found")
                continue
            # Stage 2: the sweep, both ways from the seed (only upward from V_min).
            parts, names = [], []
            for sign in ((+1,) if k == 0 else (-1, +1)):
                run_name = f"sweep{tag}" + ("-" if sign < 0 else "")
                c2 = sweep_constants(layout, cont, V_min, V_max, amp_max, irs="UZ1")
                c2 = c2.with_(**(sweep_overrides or {}))
                # AUTO takes DS as its first step even above DSMAX: never past DSMAX here,
                # so that every step of a sweep is at most DSMAX (the re-runs' budgets)
                c2 = c2.with_(DS=sign * min(abs(c2.DS), c2.DSMAX))
                sub, used = _sweep(model, params, c2, run_name, r1.s, raw, say, ledger, refine, workers)
                for r in used:
                    raw_files.update({f"b.{r}": raw / f"b.{r}", f"s.{r}": raw / f"s.{r}", f"d.{r}": raw / f"d.{r}"})
                parts.append((sub, sign < 0))
                names.append([used, sign < 0])
            pieces.append(join_runs(parts))
            runs_of_piece.append(names)
            say(f"[{name}]   piece {len(pieces) - 1}: {len(pieces[-1].V)} points, {len(pieces[-1].events)} events")
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    if not pieces:
        raise ValueError(f"no periodic orbit of {name} with {amp_name} <= {amp_max:g} was found at the seed speeds "
                         f"{', '.join(f'{v:.4g}' for v in seeds)}; raise --amp-max or change the range")
    for r in ledger.names:                      # every AUTO run of the call keeps its raw files
        for kind in "bsd":
            if (raw / f"{kind}.{r}").is_file():
                raw_files.setdefault(f"{kind}.{r}", raw / f"{kind}.{r}")
    curve = combine_pieces(pieces, raw=raw_files)
    say(f"[{name}] {len(curve.V)} points in {len(pieces)} piece(s), {len(curve.events)} events, "
        f"{len(curve.rejected)} labels rejected, {len(curve.unresolved)} unresolved; {ledger.runs} AUTO runs "
        f"({ledger.reruns} re-runs) took {ledger.seconds:.2f} s, the call {time.perf_counter() - wall:.2f} s")
    write_curve_outputs(curve, out, request=_request(params, V_min, V_max, amp_max, n_seeds, model.content_hash),
                        continuation=cont, amplitude=amp_name, pieces=runs_of_piece, origin=entry.spec.origin,
                        conventions=model.conventions,
                        cost={"auto_runs": ledger.runs, "reruns": ledger.reruns, "auto_seconds": ledger.seconds})
    return curve


# A sweep that reverses without a fold is restarted past the reversal at most this often.
MAX_RESTARTS = 3


def _sweep(model: Model, params: dict, c2, run_name: str, seed: Path, raw: Path, say, ledger: Ledger,
           refine: bool, workers: int | None = None) -> tuple[ResonanceCurve, list[str]]:
    """One direction of stage 2 from the seed orbit: the sweep run, its events confirmed
    or located by AUTO (`relocation.settle_run`), and, where the continuation turned in V
    without a fold, a restart past that point with smaller steps.  Returns the run (the
    runs chained) and the names of the runs that make it."""
    r2 = run_auto(model.executable, write_constants(raw / f"c.in.{run_name}", c2), raw, run_name, restart=seed)
    ledger.add(r2)
    if r2.stopped:
        say(f"[{model.name}]   {run_name}: {r2.stopped}; the piece ends at the last good point")
    run = _within_stops(read_run(model, params, r2, run_name), c2)
    if not refine:
        # every count change and every on-target label without one stays unresolved; a
        # multiplier that only comes near the circle claimed nothing
        account = account_run(run, near_misses=False)
        pending = [Unresolved(c.label.type if c.kind == "pair" else c.kind, *c.bracket(run), c.counts_before,
                              c.counts_after, run_name, "not re-run (refine=False)") for c in account.pending]
        return run.with_events(account.events, account.rejected, pending), [run_name]
    return _settle_sweep(model, params, run, r2, c2, raw, say, ledger, seed, 1, workers)


def _within_stops(run: ResonanceCurve, c2) -> ResonanceCurve:
    """The run up to its first point outside the sweep's stops (UZSTOP in V and the
    amplitude).  AUTO stops there only when it locates the stop: where its secant
    iterations do not converge within ITMX it notes a "possible special point" and runs
    on (seen: a four-bar sweep past V_min = 0.2 into negative speeds)."""
    cont = c2.ICP[0]
    lo, hi = min(c2.UZSTOP[cont]), max(c2.UZSTOP[cont])
    amax = min((v for k, values in c2.UZSTOP.items() if k != cont for v in values), default=np.inf)
    # AUTO locates a stop to its own tolerance: the 2- and 3-mode sweeps end at V_max + 9e-8
    pad = 1e-6 * max(1.0, abs(hi))
    outside = np.flatnonzero((run.V < lo - pad) | (run.V > hi + pad) | (run.amplitude > amax * (1 + 1e-6)))
    return run if len(outside) == 0 else slice_run(run, 0, int(outside[0]))


def _settle_sweep(model, params, run, result, c2, raw, say, ledger, seed, attempt, workers=None):
    """`relocation.settle_run` of a sweep, and its restart past a reversal (at most
    MAX_RESTARTS times along one direction)."""
    reversal = account_run(run).reversal
    past = None
    if reversal is not None and attempt <= MAX_RESTARTS:
        say(f"[{model.name}]   {result.name} turns at V = {run.V[reversal]:.6g} with no multiplier at +1: "
            f"restarting past it with smaller steps")
        past = _restart_past(model, params, run, reversal, result, c2, raw, say, ledger, attempt)
    if past is None or past[0] == "turned":
        settled, _ = settle_run(model, params, run, result, c2, raw, say, ledger, seed=seed, workers=workers)
        folds = past[1] if past is not None else []
        if folds:
            # the turn is a fold after all: the finer re-run (steps and mesh) locates it
            # where the sweep's mesh had the multipliers wrong
            say(f"[{model.name}]   located: " + ", ".join(f"LP at V = {e.V:.6g}" for e in folds))
            events = merge_events(sorted(settled.events + [replace(e, index=reversal - 1, between=True) for e in folds],
                                         key=lambda e: (e.index, e.between)))
            settled = settled.with_events(events)
        elif reversal is not None:
            settled = settled.with_events(settled.events, settled.rejected, settled.unresolved + [Unresolved(
                "reversal", (float(run.V[reversal - 1]), float(run.V[reversal])),
                (float(run.amplitude[reversal - 1]), float(run.amplitude[reversal])), None, None, result.name,
                "the continuation turns in V where no multiplier is near +1, also with smaller steps; "
                "the curve after it is kept as AUTO continued it")])
        return settled, [result.name] + ([past[2]] if past is not None else [])
    _, bridge, bridge_name, r3, run3 = past
    cut, _ = settle_run(model, params, slice_run(run, 0, reversal), result, c2, raw, say, ledger, seed=seed,
                        workers=workers)
    label = next(e for e in run.events if e.index == reversal)
    cut = cut.with_events(cut.events, cut.rejected + [RejectedLabel(
        label.type, label.V, label.amplitude, label.source, label.label,
        f"a reversal of the continuation, not a fold: no multiplier near +1 ({label.critical_multiplier:.5g}), and "
        f"re-run {bridge_name} with smaller steps goes on past it; the sweep's points after it are dropped",
        label.critical_multiplier)])
    rest, names = _settle_sweep(model, params, run3, r3, c2, raw, say, ledger, None, attempt + 1, workers)
    return chain_runs([cut, bridge, rest]), [result.name, bridge_name] + names


def _restart_past(model, params, run, reversal, result, c2, raw, say, ledger, attempt):
    """Re-run the stretch before a reversal with DSMAX / REFINE_FACTOR on the re-runs'
    mesh (`relocation.REFINE_NTST`).  Where the re-run goes on past the reversal's V (it
    does not turn there), sweep on from its last orbit: returns ("passed", bridge, its
    run name, the new sweep's AUTO result, its run) -- the bridge from the reversal's
    last good orbit on.  Where it turns there too, returns ("turned", the folds it
    confirmed there, its run name): on the finer mesh a wrong multiplier may come right.
    None when no re-run could be made."""
    labels = [(p, lab) for p, lab in sorted((abs(s.point), s.label) for s in read_fort8(result.s, allow_empty=True))
              if p <= int(run.point[reversal - 1])]
    if not labels:
        return None
    p0, lab = labels[-1]
    start = int(np.flatnonzero(run.point == p0)[0])
    dsmax = c2.DSMAX / REFINE_FACTOR
    nmx = int((reversal - start + 1) * REFINE_FACTOR * STEP_MARGIN) + 4 * EXTRA_STEPS
    base = result.name.split(".")[0]
    tag = f"{base}.past{attempt}"
    sign = 1.0 if c2.DS > 0 else -1.0                 # the sweep's way (see relocation._relocate)
    c = c2.with_(IRS=lab, DS=sign * dsmax, DSMAX=dsmax, NMX=nmx, NPR=nmx,
                 NTST=max(REFINE_NTST, int(c2.settings.get("NTST", 0))))
    try:
        rb = run_auto(model.executable, write_constants(raw / f"c.in.{tag}", c), raw, tag, restart=result.s)
        ledger.add(rb)
        bridge = _within_stops(read_run(model, params, rb, tag), c2)
    except (AutoError, ParseError):
        return None
    heading = np.sign(run.V[reversal] - run.V[reversal - 1])
    account = account_run(bridge)
    if len(bridge.V) < 2 or not np.max(heading * (bridge.V - run.V[reversal])) > FOLD_V_TOL * abs(run.V[reversal]) \
            or account.reversal is not None:
        near = abs(run.V[reversal] - run.V[reversal - 1]) + FOLD_V_TOL * abs(run.V[reversal])
        return "turned", [e for e in account.events if e.type == "LP" and abs(e.V - run.V[reversal]) <= near], tag
    # the bridge from the reversal's last good orbit on; a sweep from its end (its last
    # label, the EP at NMX) goes on with the sweep's own steps
    j0 = int(np.argmin(np.hypot(bridge.V - run.V[reversal - 1], bridge.amplitude - run.amplitude[reversal - 1])))
    last = max(s.label for s in read_fort8(rb.s, allow_empty=True))
    name = f"{base}.on{attempt}"
    c3 = c2.with_(IRS=last)
    r3 = run_auto(model.executable, write_constants(raw / f"c.in.{name}", c3), raw, name, restart=rb.s)
    ledger.add(r3)
    run3 = _within_stops(read_run(model, params, r3, name), c2)
    # the bridge's own labels are the sweeps' events met again, or the reversal's
    return "passed", slice_run(bridge, j0, len(bridge.V)).with_events([], [], []), tag, r3, run3


def _whole(piece: ResonanceCurve, V_min: float, V_max: float, amp_max: float) -> bool:
    """Whether a piece runs from V_min to V_max without reaching the amplitude stop (AUTO
    locates its stop in V to about 1e-8; a run that ends within 1e-6 of the range short of
    V_max, for any other reason, is not taken for whole)."""
    pad = 1e-6 * (V_max - V_min)
    return bool(len(piece.V) and piece.V[0] <= V_min + pad and piece.V[-1] >= V_max - pad
                and np.max(piece.amplitude) < amp_max * (1 - 1e-9))


def seed_speeds(V_min: float, V_max: float, n_seeds: int) -> list[float]:
    """V_min, then n_seeds - 1 speeds spread over the range (its inner points), where
    homotopies look for pieces of the curve that the sweep from V_min cannot reach."""
    if n_seeds < 1:
        raise ValueError(f"n_seeds must be >= 1; got {n_seeds}")
    return [V_min] + [V_min + (V_max - V_min) * k / n_seeds for k in range(1, n_seeds)]


def write_curve_outputs(curve: ResonanceCurve, out: Path, request: dict | None = None,
                        continuation: str = "V", amplitude: str = "AMPLITUDE", pieces: list | None = None,
                        origin: str = "", cost: dict | None = None, conventions: str = "") -> None:
    """``curve.csv``, ``multipliers.csv`` and ``events.json`` in `out`, each written
    atomically (events.json last: its presence, with the same `request`, marks the case
    finished).  events.json holds the confirmed `events`, the `rejected` AUTO labels with
    their reasons and the `unresolved` count changes with their brackets."""
    out.mkdir(parents=True, exist_ok=True)
    _atomic(out / "curve.csv", lambda tmp: write_curve_csv(curve, tmp))
    _atomic(out / "multipliers.csv", lambda tmp: write_multipliers_csv(curve, tmp))
    doc = {
        "model": curve.model,
        "origin": origin,     # the mechanism and its conventions (e.g. the four-bar's rotation and branch)
        "conventions": conventions,   # the model's description: coordinates, scaling, frames, branch
        "parameters": curve.parameters,
        "events": [e.to_dict() for e in curve.events],
        "rejected": [r.to_dict() for r in curve.rejected],
        "unresolved": [u.to_dict() for u in curve.unresolved],
        "tolerances": {"label": LABEL_TOL, "count": COUNT_TOL, "fold_V": FOLD_V_TOL, "merge": MERGE_TOL},
        "raw": {k: os.path.relpath(v, out) for k, v in curve.raw.items()},
        "continuation": continuation,
        "amplitude": amplitude,
        "pieces": pieces if pieces is not None else [[[["sweep"], False]]],
        "cost": cost or {},
        "request": request,
    }
    write_text_atomic(out / "events.json", json.dumps(doc, indent=2) + "\n")


def write_multipliers_csv(curve: ResonanceCurve, path: Path) -> None:
    """``multipliers.csv``: every point's Floquet multipliers (fort.9), one row each:
    index (into curve.csv), k (AUTO's order, 1 = the trivial one), re, im."""
    lines = ["index,k,re,im"]
    for i, m in enumerate(curve.multipliers):
        lines += [f"{i},{k},{z.real!r},{z.imag!r}" for k, z in enumerate(np.asarray(m, complex).tolist(), start=1)]
    Path(path).write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------
# Finished cases on disk, parallel sweeps over R1, and loci (paper Fig. 5)
# ---------------------------------------------------------------------------------------

def load_curve(out: str | os.PathLike) -> ResonanceCurve:
    """A finished curve back from its directory: points from curve.csv, multipliers from
    multipliers.csv, events, rejected labels and unresolved changes from events.json
    (written last)."""
    out = Path(out)
    doc = json.loads((out / "events.json").read_text())
    raw = {k: (out / v).resolve() for k, v in doc["raw"].items()}
    table = np.genfromtxt(out / "curve.csv", delimiter=",", names=True, ndmin=1)
    n = len(table)
    mult = [[] for _ in range(n)]
    m = np.genfromtxt(out / "multipliers.csv", delimiter=",", names=True, ndmin=1)
    for i, re, im in zip(m["index"].astype(int).tolist(), m["re"].tolist(), m["im"].tolist()):
        mult[i].append(complex(re, im))
    curve = ResonanceCurve(doc["model"], doc["parameters"], table["V"].astype(float), table["amplitude"].astype(float),
                           table["stable"].astype(bool), table["branch"].astype(int), table["point"].astype(int),
                           [np.array(x, complex) for x in mult], [], raw, table["piece"].astype(int))
    return curve.with_events([Event.from_dict(e) for e in doc["events"]],
                             [RejectedLabel.from_dict(r) for r in doc.get("rejected", [])],
                             [Unresolved.from_dict(u) for u in doc.get("unresolved", [])])


def _finished(out: Path, request: dict) -> bool:
    try:
        return json.loads((out / "events.json").read_text()).get("request") == request
    except (OSError, ValueError):
        return False


@dataclass(frozen=True)
class SweepCase:
    """One curve of a sweep: its R1, directory, and what happened."""

    R1: float
    out: Path
    status: str            # "computed", "resumed" or "failed"
    message: str = ""


def _sweep_worker(args) -> tuple[str, str]:
    name, values, V_min, V_max, amp_max, out, auto_dir, cache_dir, n_seeds = args
    os.environ["OMP_NUM_THREADS"] = "1"
    if cache_dir:
        os.environ["FLEXMECH_CACHE"] = cache_dir
    try:
        install = AutoInstall.locate(auto_dir)
        compute_curve(name, values, V_min, V_max, out, amp_max=amp_max, install=install, progress=None,
                      n_seeds=n_seeds, workers=1)   # the sweep runs its curves in parallel instead
        return "computed", ""
    except Exception as err:  # reported per case; the sweep goes on
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "failed.txt").write_text(f"{type(err).__name__}: {err}\n")
        return "failed", f"{type(err).__name__}: {err}"


def _pool_context():
    """The sweep's worker processes start from a fork server that has imported this
    module once: a plain fork of this process (which runs threads: the seed homotopies,
    the re-runs, matplotlib's warm-up) may deadlock, and Python 3.12+ warns of it; a
    spawned worker would import numpy and the package anew for every pool."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["flexmech_auto.pipeline"])
    return context


def run_sweep(
    name: str,
    values: dict,
    R1_values,
    V_min: float,
    V_max: float,
    out: str | os.PathLike,
    *,
    amp_max: float = DEFAULT_AMP_MAX,
    workers: int | None = None,
    install: AutoInstall | None = None,
    progress: Callable[[str], None] | None = _progress_default,
    scheduler: str | None = None,
    n_seeds: int = DEFAULT_SEEDS,
) -> tuple[list[ResonanceCurve], list[SweepCase]]:
    """Resonance curves at every crank length of `R1_values`, each in ``out/R1_<value>/``.

    Cases run in parallel (a local process pool of `workers`, default the number of
    cores; or a dask.distributed scheduler at address `scheduler`).  The pool's workers
    start from a fork server (`_pool_context`), which imports a script's main module in
    each worker: a script that calls this must keep its work under
    ``if __name__ == "__main__":``, as with any multiprocessing outside plain fork.  A finished case
    (its events.json, written last, records the same request) is resumed, not rerun; a
    failed case is reported with its parameters and AUTO's message, the others go on.
    """
    say = progress or (lambda m: None)
    entry = catalog_entry(name)
    homotopy = entry.homotopy
    if entry.continuation in values:
        raise ValueError(f"{entry.continuation} is the crank speed the curves sweep: give its range as V_min and "
                         f"V_max (--V-min/--V-max), not a value of {entry.continuation}")
    if not (0 < V_min < V_max):
        raise ValueError(f"the crank-speed range needs 0 < V_min < V_max; got V_min={V_min}, V_max={V_max}")
    R1_values = list(dict.fromkeys(float(r) for r in R1_values))      # each crank length once, in order
    dirs = {r: f"{homotopy}_{r:.10g}" for r in R1_values}
    if len(set(dirs.values())) != len(dirs):
        raise ValueError(f"crank lengths too close to keep apart in directory names: {sorted(R1_values)}")
    install = install or AutoInstall.locate()
    model = prepare_model(name, install)   # derive, render, build once, before the workers
    for r in R1_values:                                                # every case valid before any runs
        model.parameters.validate({**values, homotopy: r})
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases, todo = {}, []
    for r in R1_values:
        case_values = {**values, homotopy: r}
        params = model.parameters.validate(case_values)
        case_dir = out / dirs[r]
        request = _request(params, V_min, V_max, amp_max, n_seeds, model.content_hash)  # as compute_curve writes it
        if _finished(case_dir, request):
            cases[r] = SweepCase(r, case_dir, "resumed")
        else:
            todo.append((r, (name, case_values, V_min, V_max, amp_max, str(case_dir), str(install.root),
                             os.environ.get("FLEXMECH_CACHE"), n_seeds)))
    n, done = len(R1_values), len(cases)
    if done:
        say(f"[{name}] sweep: {done} of {n} cases already finished in {out}, resumed")
    workers = workers or os.cpu_count() or 1
    start = time.perf_counter()

    def report(r, status, message):
        nonlocal done
        done += 1
        cases[r] = SweepCase(r, out / dirs[r], status, message)
        elapsed = time.perf_counter() - start
        bar = "#" * int(30 * done / n) + "." * (30 - int(30 * done / n))
        say(f"[{name}] [{bar}] {done}/{n}  {homotopy} = {r:g}: {status}"
            + (f" ({message})" if message else "") + f"  {elapsed:.1f} s")

    if todo and scheduler:
        from dask.distributed import Client  # optional extra: pip install flexmech-auto[dask]

        with Client(scheduler) as client:
            futures = {client.submit(_sweep_worker, args, pure=False): r for r, args in todo}
            for future, r in futures.items():
                report(r, *future.result())
    elif todo and (workers == 1 or len(todo) == 1):
        for r, args in todo:
            report(r, *_sweep_worker(args))
    elif todo:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context()) as pool:
            futures = {pool.submit(_sweep_worker, args): r for r, args in todo}
            for future in as_completed(futures):
                report(futures[future], *future.result())
    ordered = [cases[r] for r in R1_values]
    curves = [load_curve(c.out) for c in ordered if c.status != "failed"]
    for c in ordered:
        if c.status == "failed":
            say(f"[{name}] FAILED {homotopy} = {c.R1:g}: {c.message}")
    return curves, ordered


def _request(values: dict, V_min: float, V_max: float, amp_max: float, n_seeds: int, model_hash: str) -> dict:
    """What decides a case's result: a finished case with the same request is reused.
    `model_hash` is the generated C file's content hash, so a changed model reruns;
    `format` the layout of a case's files and the event bookkeeping that made them."""
    return {"parameters": {k: float(v) for k, v in sorted(values.items())}, "V_min": V_min, "V_max": V_max,
            "amp_max": amp_max, "n_seeds": n_seeds, "model": model_hash, "format": CASE_FORMAT}


# How far past its R1 or V bound (a share of the range) a locus is followed.
LOCUS_OVERSHOOT = 0.05


def compute_locus(model: Model, curve: ResonanceCurve, event: Event, bounds: dict, amp_max: float,
                  out: Path, tag: str, workers: int = 1):
    """Continue the fold or period doubling `event` of `curve` in (V, R1), both ways.

    Returns (R1, V, amplitude) arrays along the locus, or None when AUTO could not start."""
    from .codegen.constants import locus_constants

    entry = model.entry
    raw = Path(next(iter(curve.raw.values()))).parent
    restart = raw / f"s.{event.source}"
    out.mkdir(parents=True, exist_ok=True)
    c0 = locus_constants(model.layout, entry.continuation, entry.homotopy, event.label, bounds, amp_max, ds=0.005)
    start = run_auto(model.executable, write_constants(out / f"c.in.{tag}.start", c0), out, f"{tag}.start",
                     restart=restart)
    branches = read_fort7(start.b)
    if not branches or len(branches[-1].lab) == 0 or branches[-1].lab[-1] == 0:
        return None
    last = int(branches[-1].lab[-1])

    def way(sign):
        c = c0.with_(IRS=last, DS=sign * 0.005)
        return run_auto(model.executable, write_constants(out / f"c.in.{tag}.{'+' if sign > 0 else '-'}", c), out,
                        f"{tag}.{'fw' if sign > 0 else 'bw'}", restart=start.s)

    # the two ways from the start need nothing from each other: with a core to spare
    # they run side by side
    if workers > 1:
        with ThreadPoolExecutor(max_workers=2) as pool:
            runs = list(pool.map(way, (+1, -1)))
    else:
        runs = [way(+1), way(-1)]
    pieces = []
    for sign, run in zip((+1, -1), runs):
        for b in read_fort7(run.b):
            cols = [b.column(entry.homotopy), b.column(entry.continuation), b.column(model.layout.amplitude_name)]
            # up to AUTO's first NaN point, and to the first point well past a bound:
            # AUTO runs on past a UZSTOP it does not locate (a 2-mode locus ran to R1 = 1
            # on a map to 0.25).  A locus that turns just past a bound and comes back (the
            # slider-crank's J2 locus turns at R1 = 0.2002 on a map to 0.2) is kept.
            outside = ~np.all(np.isfinite(cols), axis=0)
            for column, name in ((cols[0], entry.homotopy), (cols[1], entry.continuation)):
                lo, hi = bounds[name]
                pad = LOCUS_OVERSHOOT * (hi - lo)
                with np.errstate(invalid="ignore"):
                    outside |= (column < lo - pad) | (column > hi + pad)
            bad = np.flatnonzero(outside)
            n = int(bad[0]) if len(bad) else len(cols[0])
            pieces.append((sign, *(c[:n] for c in cols)))
    bw = [p for p in pieces if p[0] < 0]
    fw = [p for p in pieces if p[0] > 0]
    # the backward run reversed (its branches in reverse order too), then the forward run
    # without its first point, which is the backward run's first point as well
    ordered = [tuple(column[::-1] for column in p[1:]) for p in reversed(bw)]
    for k, p in enumerate(fw):
        columns = p[1:]
        ordered.append(tuple(c[1:] for c in columns) if k == 0 and bw else columns)
    if not ordered:
        return None
    R1, V, amp = (np.concatenate([o[i] for o in ordered]) for i in range(3))
    return R1, V, amp


@dataclass(frozen=True)
class Boundaries:
    """Events, loci and curves of one R1-V study (paper Fig. 5).

    `points` are the LP and PD events of every curve; `seeds` the crank lengths of the
    curves whose events seeded the loci; `missed` the events of the other curves (a
    cross-checking sweep) that no locus seeded from the seed curves explains: each of
    them seeded a locus of its own."""

    points: list
    loci: list
    curves: list
    cases: list
    seeds: tuple = ()
    missed: list = field(default_factory=list)
    fills: tuple = ()


# Seed curves of a boundary map by default (`seed_crank_lengths`).
DEFAULT_BOUNDARY_SEEDS = 4
# Curves added where the loci's arrangement changes between curves: at most FILL_CURVES
# in each of FILL_ROUNDS rounds, in intervals wider than FILL_MIN_GAP of the R1 range.
FILL_CURVES = 6
FILL_ROUNDS = 2
FILL_MIN_GAP = 0.01


def crank_length_grid(lo: float, hi: float, step: float) -> list[float]:
    """lo, lo + step, ..., never past hi (rounded to 1e-10): a sweep's crank lengths."""
    if not step > 0:
        raise ValueError(f"the sweep's step in R1 must be > 0, got {step}")
    n = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return [round(lo + k * step, 10) for k in range(n)]


def seed_crank_lengths(lo: float, hi: float, n: int = DEFAULT_BOUNDARY_SEEDS) -> list[float]:
    """n crank lengths at the middles of n equal parts of [lo, hi] (rounded to 1e-4):
    the seed curves of a boundary map.  For the paper's Fig. 5 range 0.01-0.25 they are
    0.04, 0.10, 0.16, 0.22: every locus of that map crosses one of them."""
    if not (0 < lo < hi) or n < 1:
        raise ValueError(f"seed crank lengths need 0 < lo < hi and n >= 1; got lo={lo}, hi={hi}, n={n}")
    return list(dict.fromkeys(round(lo + (k + 0.5) * (hi - lo) / n, 4) for k in range(n)))


def compute_boundaries(
    name: str,
    values: dict,
    R1_values,
    V_min: float,
    V_max: float,
    out: str | os.PathLike,
    *,
    amp_max: float = DEFAULT_AMP_MAX,
    workers: int | None = None,
    install: AutoInstall | None = None,
    progress: Callable[[str], None] | None = _progress_default,
    scheduler: str | None = None,
    tol: float = 1e-3,
    R1_range: tuple[float, float] | None = None,
    sweep_values=None,
    fill: bool = True,
) -> Boundaries:
    """Stability boundaries in the (R1, V) plane: AUTO loci (ISW=2) continued from the
    events of the seed curves at `R1_values`, over `R1_range` (default: the curves' own
    range), each from an event that no earlier locus passes within `tol` of.

    With `sweep_values`, curves at those crank lengths too (in the same parallel sweep):
    a cross-check.  Their events that no seed locus explains are listed in `missed` and
    seed loci of their own, after the seed curves'.  With `fill`, curves are added (in
    `fills`) in every interval of R1 between the breakpoints of the loci's arrangement
    that holds none (`analysis.zones.uncovered`), so that each zone is known there.

    Writes ``sweep_events.csv`` (every curve's events) and ``loci.csv`` in `out`
    (atomically); the curves are in ``out/R1_*/`` and the loci's AUTO files in
    ``out/loci/``."""
    from .analysis.boundaries import (Locus, label_events, locus_of, retraces, write_loci_csv,
                                      write_sweep_events_csv)
    from .analysis.zones import uncovered

    say = progress or (lambda m: None)
    out = Path(out)
    install = install or AutoInstall.locate()
    seeds = list(dict.fromkeys(float(r) for r in R1_values))
    checks = [float(r) for r in (sweep_values or ()) if float(r) not in seeds]
    curves, cases = run_sweep(name, values, seeds + checks, V_min, V_max, out, amp_max=amp_max, workers=workers,
                              install=install, progress=progress, scheduler=scheduler)
    points = [p for c in curves for p in label_events(c)]
    _atomic(out / "sweep_events.csv", lambda path: write_sweep_events_csv(points, path))
    model = prepare_model(name, install)
    entry = model.entry
    every = seeds + checks
    lo, hi = R1_range if R1_range is not None else (float(min(every)), float(max(every)))
    bounds = {entry.homotopy: (lo, hi), entry.continuation: (V_min, V_max)}
    loci: list = []
    missed: list = []
    retraced: list = []      # events whose own locus retraced an earlier one: on that locus
    homotopy = entry.homotopy

    def continue_loci(group, role):
        """Loci from the events of `group` that no locus so far explains."""
        for curve in group:
            events = [e for e in curve.events if e.type in ("LP", "PD")]
            for event, point in zip(events, label_events(curve)):
                if locus_of(point, loci, tol) is not None:
                    continue
                tag = f"locus{len(loci) + 1}"
                say(f"[{name}] {tag}: continuing {point.label} ({event.type}) of {role} curve {homotopy} = "
                    f"{point.R1:g}, {entry.continuation} = {point.V:.5g} in ({entry.continuation}, {homotopy})")
                try:
                    found = compute_locus(model, curve, event, bounds, amp_max, out / "loci", tag,
                                          workers=workers or os.cpu_count() or 1)
                except (AutoError, ParseError) as err:  # a locus AUTO cannot follow is reported, the rest go on
                    say(f"[{name}]   {tag} failed: {err}".splitlines()[0])
                    continue
                if found is None:
                    say(f"[{name}]   {tag}: AUTO could not start the locus")
                    continue
                locus = Locus(len(loci) + 1, event.type, *found, seed=point)
                same = retraces(locus, loci, tol)
                if same is not None:
                    # an event a locus's polyline cuts past (near a cusp, where AUTO's
                    # steps are long) continues that very locus again: not kept
                    say(f"[{name}]   {tag} retraces locus{same.number}: not kept")
                    retraced.append(point)
                    continue
                if role == "sweep":
                    missed.append(point)
                loci.append(locus)

    continue_loci([c for c in curves if float(c.parameters[homotopy]) in seeds], "seed")
    continue_loci([c for c in curves if float(c.parameters[homotopy]) not in seeds], "sweep")
    # Zones follow the loci between the crank lengths where the loci's arrangement
    # changes (analysis.zones.breakpoints); an interval between two of them that holds no
    # curve gets one, so that its zones are known, not guessed.
    fills: list[float] = []
    for _ in range(FILL_ROUNDS if fill else 0):
        have = [float(c.parameters[homotopy]) for c in curves] + [c.R1 for c in cases if c.status == "failed"]
        extra = uncovered(loci, have, (lo, hi), FILL_MIN_GAP * (hi - lo))[:FILL_CURVES]
        if not extra:
            break
        say(f"[{name}] {len(extra)} more curve(s) where the loci's arrangement changes between curves: "
            f"{homotopy} = " + ", ".join(f"{r:g}" for r in extra))
        more, more_cases = run_sweep(name, values, extra, V_min, V_max, out, amp_max=amp_max, workers=workers,
                                     install=install, progress=progress, scheduler=scheduler)
        curves, cases, fills = curves + more, cases + more_cases, fills + extra
        points += [p for c in more for p in label_events(c)]
        continue_loci(more, "fill")
    _atomic(out / "sweep_events.csv", lambda path: write_sweep_events_csv(points, path))
    _atomic(out / "loci.csv", lambda path: write_loci_csv(loci, path))
    unexplained = [p for p in points if locus_of(p, loci, tol) is None and p not in retraced]
    check_note = (f"; of the {sum(p.R1 in checks for p in points)} events of the {len(checks)} cross-check "
                  f"curves, {len(missed)} were on no seed locus") if checks else ""
    say(f"[{name}] {len(points)} events on {len(curves)} curves, {len(loci)} loci; {len(unexplained)} events on no "
        f"locus{check_note}")
    return Boundaries(points, loci, curves, cases, tuple(seeds), missed, tuple(fills))


@dataclass(frozen=True)
class ExperimentCase:
    """One crank length of the section 4.1.2 apparatus: its curve and the paper's events."""

    crank_length_in: float
    R1: float
    curve: ResonanceCurve
    comparisons: list      # (ReportedEvent, computed rpm or None)


def compute_experiment(out: str | os.PathLike, *, M: float | None = None, rpm_max: float = 2300.0,
                       install: AutoInstall | None = None, progress: Callable[[str], None] | None = _progress_default,
                       workers: int | None = None) -> list[ExperimentCase]:
    """The M = 9.2 apparatus of section 4.1.2 in physical units: resonance curves of the
    four crank lengths, and every analytical speed the paper reports next to the computed one.

    R1 = a / L from the crank lengths (physical.paper_experiment_rig); M defaults to the
    paper's analysis value 9.2 (the masses give 9.237, see physical.PAPER_M_PRINTED);
    mu1 = 0.085 as the paper pairs with the damping ratio 0.02.  The k-th reported jump
    of a crank is compared with the k-th fold (LP) along its curve, the k-th reported
    period doubling with the k-th flip (PD)."""
    from .physical import EXPERIMENT_EVENTS, INCH, PAPER_M_PRINTED, PAPER_MU1, paper_experiment_rig

    rig = paper_experiment_rig()
    M = PAPER_M_PRINTED if M is None else M
    out = Path(out)
    V_max = rig.V_from_rpm(rpm_max)
    R1s = list(rig.crank_ratios)
    curves, cases = run_sweep("slider_crank", {"M": M, "mu1": PAPER_MU1, "F": 0.0}, R1s, 0.1, V_max, out,
                              workers=workers, install=install, progress=progress)
    failed = [c for c in cases if c.status == "failed"]
    if failed:
        raise RuntimeError("experiment cases failed: " + "; ".join(f"R1 = {c.R1:g}: {c.message}" for c in failed))
    result = []
    for crank, R1, curve in zip(rig.crank_lengths, R1s, curves):
        crank_in = crank / INCH
        reported = [e for e in EXPERIMENT_EVENTS if abs(e.crank_length_in - crank_in) < 1e-9]
        rows = []
        for kind in ("LP", "PD"):
            computed = [rig.rpm_from_V(e.V) for e in curve.events_of(kind)]
            mine = [e for e in reported if e.type == kind]
            if kind == "PD" and any(e.rpm_low != e.rpm_high for e in mine):
                # "between 1400 and 1467 rpm": the period-2 zone's two ends
                for e in mine:
                    rows.append((e, computed[0] if computed else None, "low end"))
                    rows.append((e, computed[1] if len(computed) > 1 else None, "high end"))
            else:
                for k, e in enumerate(mine):
                    rows.append((e, computed[k] if len(computed) > k else None, ""))
        result.append(ExperimentCase(crank_in, R1, curve, rows))
    return result


def experiment_table(cases: list[ExperimentCase]) -> tuple[str, str]:
    """(CSV, Markdown) of the paper's section 4.1.2 speeds next to the computed ones."""
    csv = ["crank_in,R1,type,which,paper_rpm,computed_rpm,relative_error,tolerance,source"]
    md = ["| crank [in] | R1 = a/L | event | paper [rpm] | computed [rpm] | relative error | tolerance |",
          "|---|---|---|---|---|---|---|"]
    for case in cases:
        for e, rpm, which in case.comparisons:
            paper = e.rpm_low if which in ("", "low end") else e.rpm_high
            err = None if rpm is None else abs(rpm - paper) / paper
            cv = "" if rpm is None else f"{rpm:.1f}"
            es = "" if err is None else f"{err:.2e}"
            label = e.type + (f" ({which})" if which else "")
            csv.append(f"{case.crank_length_in:g},{case.R1:.6f},{e.type},{which},{paper:g},{cv},{es},{e.rel_tol:g},\"{e.source}\"")
            md.append(f"| {case.crank_length_in:g} | {case.R1:.5f} | {label} | {paper:g} | {cv or 'not found'} | {es or '-'} | {e.rel_tol:g} |")
    return "\n".join(csv) + "\n", "\n".join(md) + "\n"
