"""One resonance curve of a catalog model: homotopies to the requested crank length at
several seed speeds, the sweeps in crank speed from each seed that starts a new piece,
every stability change settled (`settle.settle`), the files written (`store`).

`compute_curve` is the pipeline of one curve: model (`model.prepare_model`) -> seed
homotopies -> sweeps both ways (`run.both_ways`) -> settled pieces -> the curve, written
with AUTO's raw files beside it.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np

from ..analysis.resonance import ResonanceCurve, combine_pieces, join_runs
from ..catalog import catalog_entry
from ..fortfiles import read_fort7
from ..progress import Say, quiet, to_stderr
from ..runner import AutoInstall, RunResult
from .constants import homotopy_constants, sweep_constants
from .model import prepare_model
from .run import Ledger, RunContext, Ways, both_ways, run_constants
from .settle import settle
from .store import case_request, start_case, write_curve_outputs

DEFAULT_AMP_MAX = 0.5
DEFAULT_SEEDS = 5
# A seed orbit lies on a piece already found when the piece passes within this of it
# (V over the sweep's range, the amplitude over amp_max).
SEED_ON_PIECE_TOL = 2e-3


def check_sweep_request(continuation: str, values: dict, V_min: float, V_max: float) -> None:
    """The one-line errors of a request for curves swept in `continuation` over
    V_min..V_max, before any work starts."""
    if continuation in values:
        raise ValueError(f"{continuation} is the crank speed the curve sweeps: give its range as V_min and V_max "
                         f"(--V-min/--V-max), not a value of {continuation}")
    if not (0 < V_min < V_max):
        raise ValueError(f"the crank-speed range needs 0 < V_min < V_max; got V_min={V_min}, V_max={V_max}")


def seed_speeds(V_min: float, V_max: float, n_seeds: int) -> list[float]:
    """V_min, then n_seeds - 1 speeds spread over the range (its inner points), where
    homotopies look for pieces of the curve that the sweep from V_min cannot reach."""
    if n_seeds < 1:
        raise ValueError(f"n_seeds must be >= 1; got {n_seeds}")
    return [V_min] + [V_min + (V_max - V_min) * k / n_seeds for k in range(1, n_seeds)]


def _whole(piece: ResonanceCurve, V_min: float, V_max: float, amp_max: float) -> bool:
    """Whether a piece runs from V_min to V_max without reaching the amplitude stop (AUTO
    locates its stop in V to about 1e-8; a run that ends within 1e-6 of the range short of
    V_max, for any other reason, is not taken for whole)."""
    pad = 1e-6 * (V_max - V_min)
    return bool(len(piece.V) and piece.V[0] <= V_min + pad and piece.V[-1] >= V_max - pad
                and np.max(piece.amplitude) < amp_max * (1 - 1e-9))


def _seed_rejection(ctx: RunContext, r1: RunResult, V_seed: float, pieces: list, V_range: float,
                    amp_max: float) -> str | None:
    """Why the homotopy `r1` starts no new piece (a failed homotopy, one that did not
    reach its target, an orbit above the amplitude stop or on a piece already found), or
    None when it does."""
    model, target = ctx.model, ctx.params[ctx.model.homotopy]
    branches = read_fort7(r1.b)
    if r1.stopped or not branches or len(branches[-1].pt) == 0:
        return f"the homotopy failed ({r1.stopped or 'AUTO wrote no point'}); seed skipped"
    end = branches[-1]
    amp_seed = float(end.column(model.amplitude)[-1])
    reached = float(end.column(model.homotopy)[-1])
    if not (np.isfinite(amp_seed) and abs(reached - target) <= 1e-6 * max(1.0, abs(target))):
        return f"the homotopy did not reach {model.homotopy} = {target:g} (a fold in {model.homotopy}); seed skipped"
    if amp_seed > amp_max:
        return f"{model.amplitude} = {amp_seed:.3g} > {amp_max:g} there; seed skipped"
    if any(p.passes_through(V_seed, amp_seed, V_range, amp_max, SEED_ON_PIECE_TOL) for p in pieces):
        return "the seed orbit lies on a piece already found"
    return None


def compute_curve(
    name: str,
    values: dict,
    V_min: float,
    V_max: float,
    out: str | os.PathLike,
    *,
    amp_max: float = DEFAULT_AMP_MAX,
    install: AutoInstall | None = None,
    progress: Say | None = to_stderr,
    refine: bool = True,
    n_seeds: int = DEFAULT_SEEDS,
    sweep_overrides: dict | None = None,
    workers: int | None = None,
    seed_all: bool = False,
    cache_dir: Path | None = None,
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
    cache_dir : path, optional
        The model cache (default: `model.cache_root`).

    Raises
    ------
    ValueError
        For a parameter outside its range or an unknown name, before AUTO runs.
    """
    say = progress or quiet
    wall = time.perf_counter()
    check_sweep_request(catalog_entry(name).continuation, values, V_min, V_max)
    if not amp_max > 0:
        raise ValueError(f"amp_max must be > 0; got {amp_max}")
    model = prepare_model(name, install, cache_dir)
    params = model.parameters.validate(dict(values))
    out = Path(out)
    ctx = RunContext(model, params, start_case(out), say, Ledger(), workers)
    cont, homotopy, target = model.continuation, model.homotopy, params[model.homotopy]
    seeds = seed_speeds(V_min, V_max, n_seeds)
    pieces, runs_of_piece, raw_files = [], [], {}

    def run_homotopy(k: int) -> RunResult:
        """Stage 1: homotopy from STPNT's exact orbit (homotopy parameter 0) at V = seeds[k]."""
        start = {n: v for n, v in params.items() if n != homotopy}
        start[cont] = seeds[k]
        c1 = homotopy_constants(model.layout, homotopy, target).with_(PAR={**start, homotopy: 0.0})
        return run_constants(ctx, c1, "homotopy" + ("" if k == 0 else str(k)))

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
                ctx.tell(f"  the sweep from {cont} = {V_min:g} reached {cont} = {V_max:g} below the amplitude "
                         f"stop: the curve is whole, no further seeds")
                break
            if k == 1 and n_workers > 1:
                pool = ThreadPoolExecutor(max_workers=min(n_workers, len(seeds) - 1))
                ahead = {j: pool.submit(run_homotopy, j) for j in range(1, len(seeds))}
            ctx.tell(f"seed {k}: homotopy {homotopy} 0 -> {target:g} at {cont} = {V_seed:.4g}")
            r1 = ahead[k].result() if k in ahead else run_homotopy(k)
            raw_files[f"b.homotopy{tag}"] = r1.b
            rejection = _seed_rejection(ctx, r1, V_seed, pieces, V_max - V_min, amp_max)
            if rejection is not None:
                ctx.tell(f"  {rejection}")
                continue
            # Stage 2: the sweep, both ways from the seed (only upward from V_min).
            c2 = sweep_constants(model.layout, cont, V_min, V_max, amp_max, irs="UZ1").with_(**(sweep_overrides or {}))
            ways = both_ways(ctx, Ways(
                c2, r1.s, {+1: f"sweep{tag}", -1: f"sweep{tag}-"}, signs=(+1,) if k == 0 else (-1, +1),
                # every step of a sweep at most DSMAX (the re-runs' budgets), its first too
                clip_ds=True, settle=partial(settle, seed=r1.s, refine=refine)))
            for way in ways:
                for r in way.names:
                    raw_files.update({f"{kind}.{r}": ctx.raw / f"{kind}.{r}" for kind in "bsd"})
            pieces.append(join_runs([(way.run, way.sign < 0) for way in ways]))
            runs_of_piece.append([[list(way.names), way.sign < 0] for way in ways])
            ctx.tell(f"  piece {len(pieces) - 1}: {len(pieces[-1].V)} points, {len(pieces[-1].events)} events")
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    if not pieces:
        raise ValueError(f"no periodic orbit of {name} with {model.amplitude} <= {amp_max:g} was found at the seed "
                         f"speeds {', '.join(f'{v:.4g}' for v in seeds)}; raise --amp-max or change the range")
    for key, path in ctx.ledger.raw_files(ctx.raw).items():      # every AUTO run of the call keeps its raw files
        raw_files.setdefault(key, path)
    curve = combine_pieces(pieces, raw=raw_files)
    ledger = ctx.ledger
    ctx.tell(f"{len(curve.V)} points in {len(pieces)} piece(s), {len(curve.events)} events, "
             f"{len(curve.rejected)} labels rejected, {len(curve.unresolved)} unresolved; {ledger.runs} AUTO runs "
             f"({ledger.reruns} re-runs) took {ledger.seconds:.2f} s, the call {time.perf_counter() - wall:.2f} s")
    write_curve_outputs(curve, out, request=case_request(params, V_min, V_max, amp_max, n_seeds, model.content_hash),
                        continuation=cont, amplitude=model.amplitude, pieces=runs_of_piece, origin=model.entry.spec.origin,
                        conventions=model.conventions, cost=ledger.cost())
    return curve
