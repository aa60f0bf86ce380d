"""Loci of folds, flips and tori: AUTO's two-parameter continuation (ISW = 2) of one LP,
PD or TR event of a curve in (V, p), p the map's parameter (R1 in paper Fig. 5; S3, M,
... alike), both ways from it.

The first run from the event's label only generates AUTO's starting data; the two ways
from its end go through the one both-ways driver (`continuation.run.both_ways`), with
this module's cut rule: up to AUTO's first NaN point, and to the first point well past a
bound of the map.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.resonance import Event, ResonanceCurve
from ..continuation.constants import AutoConstants, locus_constants
from ..continuation.model import Model
from ..continuation.run import Ledger, RunContext, Ways, both_ways, run_constants
from ..fortfiles import read_fort7
from ..progress import quiet
from ..runner import RunResult

# How far past its bound in p or V (a share of the range) a locus is followed.
LOCUS_OVERSHOOT = 0.05
# The locus runs' first step (and its sign for each way).
LOCUS_DS = 0.005


def _read_locus(bounds: dict, names: tuple[str, str, str]):
    """The cut rule of a locus run as a reader: each branch of the run as (p, V,
    amplitude) columns, up to its first NaN point and to its first point well past a
    bound (AUTO runs on past a UZSTOP it does not locate: a 2-mode locus ran to R1 = 1 on
    a map to 0.25).  A locus that turns just past a bound and comes back (the
    slider-crank's J2 locus turns at R1 = 0.2002 on a map to 0.2) is kept."""
    second, continuation, amplitude = names

    def read(ctx: RunContext, result: RunResult, constants: AutoConstants) -> list:
        columns_of_branches = []
        for b in read_fort7(result.b):
            cols = [b.column(second), b.column(continuation), b.column(amplitude)]
            outside = ~np.all(np.isfinite(cols), axis=0)
            for column, name in ((cols[0], second), (cols[1], continuation)):
                lo, hi = bounds[name]
                pad = LOCUS_OVERSHOOT * (hi - lo)
                with np.errstate(invalid="ignore"):
                    outside |= (column < lo - pad) | (column > hi + pad)
            bad = np.flatnonzero(outside)
            n = int(bad[0]) if len(bad) else len(cols[0])
            columns_of_branches.append(tuple(c[:n] for c in cols))
        return columns_of_branches

    return read


def compute_locus(model: Model, curve: ResonanceCurve, event: Event, parameter: str, bounds: dict,
                  amp_max: float, out: Path, tag: str, workers: int = 1):
    """Continue the fold, period doubling or torus bifurcation `event` of `curve` in
    (V, `parameter`), both ways; `bounds` gives the range of each.  A torus locus frees
    AUTO's torus angle too (`locus_constants(torus=True)`).

    Returns (p, V, amplitude) arrays along the locus, or None when AUTO could not start."""
    raw = Path(next(iter(curve.raw.values()))).parent
    out.mkdir(parents=True, exist_ok=True)
    ctx = RunContext(model, dict(curve.parameters), out, quiet, Ledger(), workers)
    c0 = locus_constants(model.layout, model.continuation, parameter, event.label, bounds, amp_max, ds=LOCUS_DS,
                         torus=event.type == "TR")
    start = run_constants(ctx, c0, f"{tag}.start", restart=raw / f"s.{event.source}")
    branches = read_fort7(start.b)
    if not branches or len(branches[-1].lab) == 0 or branches[-1].lab[-1] == 0:
        return None
    last = int(branches[-1].lab[-1])
    ways = both_ways(ctx, Ways(c0.with_(IRS=last), start.s, {+1: f"{tag}.fw", -1: f"{tag}.bw"}, signs=(+1, -1),
                               read=_read_locus(bounds, (parameter, model.continuation, model.amplitude)),
                               parallel=workers > 1))
    bw = [cols for way in ways if way is not None and way.sign < 0 for cols in way.run]
    fw = [cols for way in ways if way is not None and way.sign > 0 for cols in way.run]
    # the backward run reversed (its branches in reverse order too), then the forward run
    # without its first point, which is the backward run's first point as well
    ordered = [tuple(column[::-1] for column in cols) for cols in reversed(bw)]
    for k, cols in enumerate(fw):
        ordered.append(tuple(c[1:] for c in cols) if k == 0 and bw else cols)
    if not ordered:
        return None
    p, V, amp = (np.concatenate([o[i] for o in ordered]) for i in range(3))
    return p, V, amp
