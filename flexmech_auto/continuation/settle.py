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
that re-run goes on, the sweep goes on from it.  A sweep step across which a complex pair
passes +1 (a resonance V = r_k / n of a flexible link's mode, `analysis.hidden`) is
re-swept the same way (`resweep_resonances`): where the re-sweep does not come back to
the step's far orbit, the step jumped the resonance's loop, and the sweep goes on from the
re-sweep instead (issue 19: four_bar_2flex S3 = 3 at V = r / 4).

Every curve and doubled branch is settled here and nowhere else (its records built by
`analysis.events.Change.unresolved`, `Unresolved.reversal` and `RejectedLabel.of`).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..analysis import flicker
from ..analysis.events import FOLD_V_TOL, RunAccount, account_run, merge_events
from ..analysis.geometry import polyline_distance
from ..analysis.hidden import POSITIVE_AXIS
from ..analysis.resonance import RejectedLabel, ResonanceCurve, Unresolved, chain_runs, slice_run
from ..fortfiles import ParseError, read_fort8
from ..runner import AutoError, RunResult
from .constants import SWEEP_STEPS, AutoConstants
from .relocate import (EXTRA_STEPS, REFINE_FACTOR, REFINE_NTST, RERUN_WORKERS, STEP_MARGIN, Restart,
                       group_changes, relocate, saved_labels)
from .run import RunContext, reached_stop, read_run, run_constants, within_stops

# A sweep that reverses without a fold is restarted past the reversal at most this often.
MAX_RESTARTS = 3
# A sweep step across which a multiplier can reach +1 (`hidden.POSITIVE_AXIS`: a complex
# pair through +1 at a resonance V = r_k / n, or a fold pair) is re-swept with DSMAX /
# REFINE_FACTOR; the step jumped a loop when the re-sweep ends farther than this from
# the sweep's path from the step on (in units of the sweep's extent in V and amplitude,
# as relocate's REACH_TOL).  At most MAX_RESWEEPS a run.
LEFT_PATH_TOL = 2e-3
MAX_RESWEEPS = 6
# A re-sweep labels an orbit every this many steps (the sweep's NPR), for its own re-runs.
PERIODIC_NPR = SWEEP_STEPS["NPR"]

NOT_RERUN = "not re-run (refine=False)"
REVERSAL_KEPT = ("the continuation turns in V where no multiplier is near +1, also with smaller steps; "
                 "the curve after it is kept as AUTO continued it")


def settle(ctx: RunContext, run: ResonanceCurve, result: RunResult, constants: AutoConstants,
           seed: Path | Restart | None = None, refine: bool = True) -> tuple[ResonanceCurve, list[str]]:
    """The run with every event confirmed or located by AUTO, rejected labels and
    unresolved changes attached; and the names of the runs that make it (a restart past
    a reversal chains runs).  `seed` is the run's starting orbit (a restart before the
    run's first label): a solutions file whose label UZ1 it is, or a `relocate.Restart`
    (a doubled branch's switch point).  Without `refine`, every
    pending change is reported unresolved, unrun."""
    account = account_run(run, near_misses=refine, hidden=refine, rates=ctx.modal_rates)
    if not refine:
        # every count change and every on-target label without one stays unresolved; a
        # multiplier that only comes near the circle claimed nothing
        pending = [c.unresolved(run, result.name, NOT_RERUN) for c in account.pending]
        return run.with_events(account.events, account.rejected, pending), [result.name]
    return _settle_sweep(ctx, run, account, result, constants, seed, 1)


def settle_run(ctx: RunContext, run: ResonanceCurve, result: RunResult, constants: AutoConstants,
               account: RunAccount | None = None, seed: Path | Restart | None = None) -> ResonanceCurve:
    """The run's account with its pending changes re-run (`relocate.relocate`), groups
    in parallel, ``ctx.workers`` at a time (default RERUN_WORKERS).  Each re-run's name
    says which group and round it is (``sweep.r3`` the third group, ``sweep.r3.1`` a
    deeper round of its first inner group), whatever order they finish in.  Unresolved
    changes that flicker at one sharp fold are one record (`analysis.flicker`)."""
    account = account or account_run(run, rates=ctx.modal_rates)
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
    return run.with_events(events, rejected, flicker.merged(list(dict.fromkeys(unresolved))))


def _settle_sweep(ctx: RunContext, run: ResonanceCurve, account: RunAccount, result: RunResult,
                  constants: AutoConstants, seed: Path | Restart | None, attempt: int) -> tuple[ResonanceCurve, list[str]]:
    """`settle_run`, the re-sweep of a step that jumped a resonance's loop
    (`resweep_resonances`) and the restart past a reversal (together at most
    MAX_RESTARTS times along one direction)."""
    reversal = account.reversal
    if attempt <= MAX_RESTARTS:
        jumped = resweep_resonances(ctx, run, account, result, constants, attempt, reversal)
        if jumped is not None:
            k, bridge, bridge_name, r3, run3 = jumped
            cut = settle_run(ctx, slice_run(run, 0, k + 1), result, constants, seed=seed)
            if run3 is None:
                return chain_runs([cut, bridge]), [result.name, bridge_name]
            rest, names = _settle_sweep(ctx, run3, account_run(run3, rates=ctx.modal_rates), r3, constants, None, attempt + 1)
            return chain_runs([cut, bridge, rest]), [result.name, bridge_name] + names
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
    if run3 is None:
        return chain_runs([cut, bridge]), [result.name, bridge_name]
    rest, names = _settle_sweep(ctx, run3, account_run(run3, rates=ctx.modal_rates), r3, constants, None, attempt + 1)
    return chain_runs([cut, bridge, rest]), [result.name, bridge_name] + names


def _bridge(ctx: RunContext, run: ResonanceCurve, k: int, result: RunResult, c2: AutoConstants, tag: str,
            npr: int | None = None):
    """Re-run the sweep from its last saved orbit at or before point `k - 1` up to just
    past point `k`, with DSMAX / REFINE_FACTOR on the re-runs' mesh
    (`relocate.REFINE_NTST`): (its AUTO result, the run cut at its stops, its constants,
    whether it got to a stop: `run.reached_stop`); None when no re-run could be made."""
    labels = [(p, lab) for p, lab in saved_labels(result.s) if p <= int(run.point[k - 1])]
    if not labels:
        return None
    p0, lab = labels[-1]
    start = int(np.flatnonzero(run.point == p0)[0])
    dsmax = c2.DSMAX / REFINE_FACTOR
    nmx = int((k - start + 1) * REFINE_FACTOR * STEP_MARGIN) + 4 * EXTRA_STEPS
    sign = 1.0 if c2.DS > 0 else -1.0                 # the sweep's way (see relocate.relocate)
    c = c2.with_(IRS=lab, DS=sign * dsmax, DSMAX=dsmax, NMX=nmx, NPR=npr or nmx,
                 NTST=max(REFINE_NTST, int(c2.settings.get("NTST", 0))))
    try:
        rb = run_constants(ctx, c, tag, restart=result.s)
        whole = read_run(ctx, rb, tag)
        return rb, within_stops(whole, c2), c, reached_stop(whole, c2)
    except (AutoError, ParseError):
        return None


def _sweep_on(ctx: RunContext, rb: RunResult, c2: AutoConstants, name: str):
    """The sweep on from a bridge's last label (the EP at its NMX) with the sweep's own
    constants: (its AUTO result, its run cut at the stops)."""
    last = max(s.label for s in read_fort8(rb.s, allow_empty=True))
    r3 = run_constants(ctx, c2.with_(IRS=last), name, restart=rb.s)
    return r3, within_stops(read_run(ctx, r3, name), c2)


def resweep_resonances(ctx: RunContext, run: ResonanceCurve, account: RunAccount, result: RunResult,
                       c2: AutoConstants, attempt: int = 1, before: int | None = None):
    """The first sweep step, before point `before` (a reversal) if given, across which a
    complex pair passes +1 (a resonance V = r_k / n: `hidden.POSITIVE_AXIS`) and which
    jumped the resonance's loop: re-swept with smaller steps (`_bridge`), the re-sweep
    ends off the sweep's path from the step on (farther than LEFT_PATH_TOL).  Returns (k, the bridge
    from its orbit nearest point k on, settled, its run name, the sweep on from its end:
    AUTO result and run, None and None where the re-sweep got to a stop) -- the sweep's
    points after k are dropped -- or None where no step jumped (at most MAX_RESWEEPS
    steps re-swept)."""
    steps = [c for c in account.pending if c.why == POSITIVE_AXIS and (before is None or c.hi < before)]
    scale = (max(float(np.ptp(run.V)), 1e-12), max(float(np.ptp(run.amplitude)), 1e-12))
    base = result.name.split(".")[0]
    for n, step in enumerate(steps[:MAX_RESWEEPS], start=1):
        if not ctx.ledger.take_rerun():
            return None
        tag = f"{base}.skip{attempt}_{n}"      # no ".r" in a name: settle_run's re-runs are NAME.rK
        made = _bridge(ctx, run, step.hi, result, c2, tag, npr=int(PERIODIC_NPR))
        if made is None or len(made[1].V) < 2:
            continue
        rb, bridge, cb, ended = made
        # where the re-sweep ends: on the sweep's own path from the step on (it followed the
        # sweep, or ran out of steps on the way), or off it (the step jumped what it follows)
        end = (bridge.V[-1] / scale[0], bridge.amplitude[-1] / scale[1])
        if polyline_distance(run.V[step.lo:] / scale[0], run.amplitude[step.lo:] / scale[1], end) <= LEFT_PATH_TOL:
            continue                          # the step did not jump: relocate re-runs it
        ctx.tell(f"  {result.name} steps across a resonance between V = {run.V[step.lo]:.6g} and "
                 f"{run.V[step.hi]:.6g} that {tag}, with smaller steps, does not follow: sweeping on from it")
        j0 = int(np.argmin(np.hypot((bridge.V - run.V[step.lo]) / scale[0],
                                    (bridge.amplitude - run.amplitude[step.lo]) / scale[1])))
        piece = slice_run(bridge, j0, len(bridge.V))
        settled = settle_run(ctx, piece, rb, cb)
        if ended:
            return step.lo, settled, tag, None, None      # the re-sweep got to a stop: nothing to sweep on
        try:
            r3, run3 = _sweep_on(ctx, rb, c2, f"{base}.on{attempt}_{n}")
        except (AutoError, ParseError, ValueError):
            return None
        return step.lo, settled, tag, r3, run3
    return None


def restart_past(ctx: RunContext, run: ResonanceCurve, reversal: int, result: RunResult, c2: AutoConstants,
                 attempt: int):
    """Re-run the stretch before a reversal with DSMAX / REFINE_FACTOR on the re-runs'
    mesh (`relocate.REFINE_NTST`).  Where the re-run goes on past the reversal's V (it
    does not turn there), sweep on from its last orbit: returns ("passed", bridge, its
    run name, the new sweep's AUTO result, its run) -- the bridge from the reversal's
    last good orbit on; where the re-run got to a stop, the bridge settled and no sweep
    (None, None).  Where it turns there too, returns ("turned", the folds it
    confirmed there, its run name): on the finer mesh a wrong multiplier may come right.
    None when no re-run could be made."""
    base = result.name.split(".")[0]
    tag = f"{base}.past{attempt}"
    made = _bridge(ctx, run, reversal, result, c2, tag)
    if made is None:
        return None
    rb, bridge, cb, ended = made
    heading = np.sign(run.V[reversal] - run.V[reversal - 1])
    account = account_run(bridge, rates=ctx.modal_rates)
    if len(bridge.V) < 2 or not np.max(heading * (bridge.V - run.V[reversal])) > FOLD_V_TOL * abs(run.V[reversal]) \
            or account.reversal is not None:
        near = abs(run.V[reversal] - run.V[reversal - 1]) + FOLD_V_TOL * abs(run.V[reversal])
        return "turned", [e for e in account.events if e.type == "LP" and abs(e.V - run.V[reversal]) <= near], tag
    # the bridge from the reversal's last good orbit on; a sweep from its end (its last
    # label, the EP at NMX) goes on with the sweep's own steps
    j0 = int(np.argmin(np.hypot(bridge.V - run.V[reversal - 1], bridge.amplitude - run.amplitude[reversal - 1])))
    piece = slice_run(bridge, j0, len(bridge.V))
    if ended:
        # the re-run got to a stop: it is the rest of the sweep, settled as such
        return "passed", settle_run(ctx, piece, rb, cb), tag, None, None
    r3, run3 = _sweep_on(ctx, rb, c2, f"{base}.on{attempt}")
    # the bridge's own labels are the sweeps' events met again, or the reversal's
    return "passed", piece.with_events([], [], []), tag, r3, run3
