"""THE place a run's events are settled: every stability change of one AUTO run
confirmed, located by AUTO, rejected or reported unresolved, and a reversal of the
continuation restarted past.

`settle(ctx, run, result, constants)` takes one run (a sweep, a doubled branch) and its
account (`analysis.events.account_run`: labels confirmed, labels rejected, count changes
pending).  Each pending change (or group of changes on neighbouring steps) is re-run by
AUTO from the nearest saved orbit before it, with DSMAX divided by REFINE_FACTOR and a
step budget that carries the run just past the change's bracket, writing every orbit
(NPR = 1) so that a deeper round can restart right before what is still pending
(`relocate.py`).  A change AUTO locates becomes an event between the bracket's two
orbits; one that REFINE_DEPTH rounds cannot locate is reported as unresolved, with its
bracket.  A rejected fold at which the run turns in V with no multiplier near +1 is a
reversal: the stretch before it is re-run with smaller steps (`restart_past`) and, where
that re-run goes on, the sweep goes on from it.

Every curve and doubled branch is settled here and nowhere else (its records built by
`analysis.events.Change.unresolved`, `Unresolved.reversal` and `RejectedLabel.of`).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..analysis.events import FOLD_V_TOL, RunAccount, account_run, merge_events
from ..analysis.resonance import RejectedLabel, ResonanceCurve, Unresolved, chain_runs, slice_run
from ..fortfiles import ParseError, read_fort8
from ..runner import AutoError, RunResult
from .constants import AutoConstants
from .relocate import (EXTRA_STEPS, REFINE_FACTOR, REFINE_NTST, RERUN_WORKERS, STEP_MARGIN, group_changes,
                       relocate, saved_labels)
from .run import RunContext, read_run, run_constants, within_stops

# A sweep that reverses without a fold is restarted past the reversal at most this often.
MAX_RESTARTS = 3

NOT_RERUN = "not re-run (refine=False)"
REVERSAL_KEPT = ("the continuation turns in V where no multiplier is near +1, also with smaller steps; "
                 "the curve after it is kept as AUTO continued it")


def settle(ctx: RunContext, run: ResonanceCurve, result: RunResult, constants: AutoConstants,
           seed: Path | None = None, refine: bool = True) -> tuple[ResonanceCurve, list[str]]:
    """The run with every event confirmed or located by AUTO, rejected labels and
    unresolved changes attached; and the names of the runs that make it (a restart past
    a reversal chains runs).  `seed` is the solutions file whose label UZ1 is the run's
    starting orbit (a restart before the run's first label).  Without `refine`, every
    pending change is reported unresolved, unrun."""
    account = account_run(run, near_misses=refine, hidden=refine)
    if not refine:
        # every count change and every on-target label without one stays unresolved; a
        # multiplier that only comes near the circle claimed nothing
        pending = [c.unresolved(run, result.name, NOT_RERUN) for c in account.pending]
        return run.with_events(account.events, account.rejected, pending), [result.name]
    return _settle_sweep(ctx, run, account, result, constants, seed, 1)


def settle_run(ctx: RunContext, run: ResonanceCurve, result: RunResult, constants: AutoConstants,
               account: RunAccount | None = None, seed: Path | None = None) -> ResonanceCurve:
    """The run's account with its pending changes re-run (`relocate.relocate`), groups
    in parallel, ``ctx.workers`` at a time (default RERUN_WORKERS).  Each re-run's name
    says which group and round it is (``sweep.r3`` the third group, ``sweep.r3.1`` a
    deeper round of its first inner group), whatever order they finish in."""
    account = account or account_run(run)
    events, rejected, unresolved = list(account.events), list(account.rejected), []
    labels = saved_labels(result.s)
    base = result.name.split(".r")[0]
    scale = (max(float(np.ptp(run.V)), 1e-12), max(float(np.ptp(run.amplitude)), 1e-12))
    groups = group_changes(account.pending)

    def one(k_group):
        k, group = k_group
        return relocate(ctx, run, group, result.name, f"{base}.r{k}", constants, result.s, labels, seed, 1, scale)

    jobs = list(enumerate(groups, start=1))
    n = min(ctx.workers or RERUN_WORKERS, len(jobs))
    if n > 1:
        with ThreadPoolExecutor(max_workers=n) as pool:      # each job waits on its own AUTO process
            results = list(pool.map(one, jobs))
    else:
        results = [one(job) for job in jobs]
    for group, found in zip(groups, results):
        # located events lie between the bracket's two orbits of this run
        events += [replace(e, index=group[0].lo, between=True) for e in found.events]
        rejected += found.rejected
        unresolved += found.unresolved
    events = merge_events(sorted(events, key=lambda e: (e.index, e.between)))
    return run.with_events(events, rejected, list(dict.fromkeys(unresolved)))


def _settle_sweep(ctx: RunContext, run: ResonanceCurve, account: RunAccount, result: RunResult,
                  constants: AutoConstants, seed: Path | None, attempt: int) -> tuple[ResonanceCurve, list[str]]:
    """`settle_run`, and the restart past a reversal (at most MAX_RESTARTS times along
    one direction)."""
    reversal = account.reversal
    past = None
    if reversal is not None and attempt <= MAX_RESTARTS:
        ctx.tell(f"  {result.name} turns at V = {run.V[reversal]:.6g} with no multiplier at +1: "
                 f"restarting past it with smaller steps")
        past = restart_past(ctx, run, reversal, result, constants, attempt)
    if past is None or past[0] == "turned":
        settled = settle_run(ctx, run, result, constants, account, seed)
        folds = past[1] if past is not None else []
        if folds:
            # the turn is a fold after all: the finer re-run (steps and mesh) locates it
            # where the sweep's mesh had the multipliers wrong
            ctx.tell("  located: " + ", ".join(f"LP at V = {e.V:.6g}" for e in folds))
            events = merge_events(sorted(settled.events + [replace(e, index=reversal - 1, between=True) for e in folds],
                                         key=lambda e: (e.index, e.between)))
            settled = settled.with_events(events)
        elif reversal is not None:
            settled = settled.with_events(settled.events, settled.rejected, settled.unresolved + [
                Unresolved.reversal(run, reversal, result.name, REVERSAL_KEPT)])
        return settled, [result.name] + ([past[2]] if past is not None else [])
    _, bridge, bridge_name, r3, run3 = past
    cut = settle_run(ctx, slice_run(run, 0, reversal), result, constants, seed=seed)
    label = next(e for e in run.events if e.index == reversal)
    cut = cut.with_events(cut.events, cut.rejected + [RejectedLabel.of(
        label, f"a reversal of the continuation, not a fold: no multiplier near +1 ({label.critical_multiplier:.5g}), "
               f"and re-run {bridge_name} with smaller steps goes on past it; the sweep's points after it are dropped")])
    rest, names = _settle_sweep(ctx, run3, account_run(run3), r3, constants, None, attempt + 1)
    return chain_runs([cut, bridge, rest]), [result.name, bridge_name] + names


def restart_past(ctx: RunContext, run: ResonanceCurve, reversal: int, result: RunResult, c2: AutoConstants,
                 attempt: int):
    """Re-run the stretch before a reversal with DSMAX / REFINE_FACTOR on the re-runs'
    mesh (`relocate.REFINE_NTST`).  Where the re-run goes on past the reversal's V (it
    does not turn there), sweep on from its last orbit: returns ("passed", bridge, its
    run name, the new sweep's AUTO result, its run) -- the bridge from the reversal's
    last good orbit on.  Where it turns there too, returns ("turned", the folds it
    confirmed there, its run name): on the finer mesh a wrong multiplier may come right.
    None when no re-run could be made."""
    labels = [(p, lab) for p, lab in saved_labels(result.s) if p <= int(run.point[reversal - 1])]
    if not labels:
        return None
    p0, lab = labels[-1]
    start = int(np.flatnonzero(run.point == p0)[0])
    dsmax = c2.DSMAX / REFINE_FACTOR
    nmx = int((reversal - start + 1) * REFINE_FACTOR * STEP_MARGIN) + 4 * EXTRA_STEPS
    base = result.name.split(".")[0]
    tag = f"{base}.past{attempt}"
    sign = 1.0 if c2.DS > 0 else -1.0                 # the sweep's way (see relocate.relocate)
    c = c2.with_(IRS=lab, DS=sign * dsmax, DSMAX=dsmax, NMX=nmx, NPR=nmx,
                 NTST=max(REFINE_NTST, int(c2.settings.get("NTST", 0))))
    try:
        rb = run_constants(ctx, c, tag, restart=result.s)
        bridge = within_stops(read_run(ctx, rb, tag), c2)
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
    r3 = run_constants(ctx, c2.with_(IRS=last), name, restart=rb.s)
    run3 = within_stops(read_run(ctx, r3, name), c2)
    # the bridge's own labels are the sweeps' events met again, or the reversal's
    return "passed", slice_run(bridge, j0, len(bridge.V)).with_events([], [], []), tag, r3, run3
