"""AUTO locates a stability change of a run: short re-runs with smaller steps, for
`settle.settle_run` (the settling step, which is the only caller).

One group of pending changes (`analysis.events.Change`, neighbouring steps together:
`group_changes`) is re-run by AUTO from the nearest saved orbit before it (else from the
run's start: a sweep's seed, a doubled branch's switch point at its parent's flip; else
from the nearest saved orbit after it, the other way), with DSMAX
divided by REFINE_FACTOR and a step budget that carries the run just past the change's
bracket, writing every orbit (NPR = 1) so that a deeper round can restart right before
what is still pending.  A change AUTO locates becomes an event between the bracket's two
orbits; one that REFINE_DEPTH rounds cannot locate is reported as unresolved, with its
bracket.

A re-run is local: it starts at most NPR steps of the sweep before the change and takes
about REFINE_FACTOR times the steps of the bracket, never the rest of the curve (NOTES:
"a period doubling can be stepped over when a complex pair of multipliers reaches -1
within one step"; AUTO's own test function for flips looks only at the multiplier
nearest the unit circle, so a flip next to a fold needs steps small enough that the
flip's multiplier is the nearest one, src/periodic.f90 FNSPBV).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..analysis.events import Change, account_run, merge_events
from ..analysis.geometry import segment_distances
from ..analysis.resonance import RejectedLabel, ResonanceCurve
from ..fortfiles import ParseError, read_fort8
from ..runner import AutoError
from .constants import AutoConstants
from .run import MAX_RERUNS, RunContext, read_run, run_constants

# Re-runs use at least this many mesh intervals.  The sweep's NTST = 40 resolves the
# orbits well except at the largest amplitudes, where its multipliers can be wrong by
# 0.1 and its counts change where none changes (slider-crank M = 5, mu1 = 0.05, R1 = 0.1
# at amplitude 0.47: three +1 crossings with NTST 40 where NTST 80 shows one fold).
REFINE_NTST = 80
# Each round divides DSMAX by this; a change still pending after REFINE_DEPTH rounds
# (DSMAX / 32768 of the sweep's, 3e-7: near the sharpest folds of the regression family a
# multiplier goes from -4.5 round the circle |z| = 0.85 to +1.2 within 1e-7 in V) is
# unresolved.  Rounds are cheap: each re-runs one group of neighbouring changes over a
# few steps of the round before.
REFINE_FACTOR = 8.0
REFINE_DEPTH = 5
# Changes this many steps apart or closer are re-run together.
GROUP_GAP = 3
# A re-run locates its special points to this fraction of its largest step.
EPSS_PER_STEP = 1e-3
# Steps a re-run may take: REFINE_FACTOR times the sweep's steps from the restart orbit
# to the far end of the bracket, times this margin (AUTO may shorten its steps further
# near a sharp fold), plus a few to pass the bracket.
STEP_MARGIN = 1.2
EXTRA_STEPS = 4
# Re-runs of one sweep's changes in parallel, this many at a time (one per core; a sweep
# over crank lengths runs its curves in parallel instead and passes workers=1).
RERUN_WORKERS = os.cpu_count() or 1
# A re-run reached a sweep orbit when it passes within this fraction of the run's extent
# in V and amplitude of it.
REACH_TOL = 2e-3
# Re-run segments within this (same units) of the nearest one count as equally near: the
# re-runs' finer mesh moves a large orbit's amplitude (a maximum over the mesh) by up to
# 1e-4, a few 1e-4 of a curve's extent (slider-crank M = 4.27, mu1 = 0.139, R1 = 0.26,
# F = 0.024: a fold at amplitude 0.21026 on NTST 80 between sweep orbits at 0.21010 and
# 0.21018 on NTST 40).
WINDOW_SLACK = 1e-3


@dataclass(frozen=True)
class Found:
    events: list
    rejected: list
    unresolved: list


@dataclass(frozen=True)
class Restart:
    """An orbit a re-run starts from: the solutions file, its label, and the constants
    the start needs (a doubled branch's switch point, the parent's flip: ISW = -1)."""

    solutions: Path
    label: int | str
    changes: dict = field(default_factory=dict)


def as_restart(seed: "Path | Restart | None") -> Restart | None:
    """The start of a run as a `Restart`: a solutions file alone is a sweep's seed, its
    label UZ1 (the homotopy's end)."""
    if seed is None or isinstance(seed, Restart):
        return seed
    return Restart(Path(seed), "UZ1")


def _index(run: ResonanceCurve, point: int) -> int | None:
    hits = np.flatnonzero(run.point == point)
    return int(hits[0]) if len(hits) else None


def restart_before(run: ResonanceCurve, lo: int, labels: list, solutions: Path,
                   seed: Restart | None) -> tuple[Restart, int] | None:
    """Where a re-run of a change from point `lo` of `run` on starts: the run's last
    saved orbit strictly before it, else the run's own start `seed`; with the index of
    that orbit in the run (0 for the start).  None when neither is there."""
    # strictly before the bracket: its first orbit may be a label of its own (a fold AUTO
    # located just off +1, rejected), and a restart there could start past the change
    before = [(p, lab) for p, lab in labels if p < int(run.point[lo])]
    if before:
        p0, lab = before[-1]
        start = _index(run, p0)
        return Restart(solutions, lab), 0 if start is None else start
    if seed is not None:
        return seed, 0
    return None


def restart_after(run: ResonanceCurve, hi: int, labels: list, solutions: Path) -> tuple[Restart, int] | None:
    """The run's first saved orbit strictly after point `hi` that is a point of the run
    (not past where it was cut), with its index: a re-run from it goes the other way."""
    for p, lab in labels:
        k = _index(run, p) if p > int(run.point[hi]) else None
        if k is not None:
            return Restart(solutions, lab), k
    return None


def group_changes(changes: list[Change]) -> list[list[Change]]:
    """Pending changes whose brackets lie within GROUP_GAP steps of one another (a flip and
    a fold on neighbouring steps, the flickering counts of a large orbit on the sweep's
    mesh), in groups that one re-run covers."""
    groups: list[list[Change]] = []
    for c in sorted(changes, key=lambda c: (c.lo, c.hi)):
        if groups and c.lo <= max(g.hi for g in groups[-1]) + GROUP_GAP:
            groups[-1].append(c)
        else:
            groups.append([c])
    return groups


def saved_labels(solutions: Path) -> list[tuple[int, int]]:
    """(point, label) of every orbit saved in a solutions file, by point; none where
    the file cannot be read."""
    try:
        return sorted((abs(s.point), s.label) for s in read_fort8(solutions, allow_empty=True))
    except (OSError, ParseError):        # e.g. a run stopped at a NaN: restart from the seed only
        return []


def relocate(ctx: RunContext, run: ResonanceCurve, group: list[Change], run_name: str, tag: str,
             constants: AutoConstants, solutions: Path, labels: list, seed: "Path | Restart | None", depth: int,
             scale: tuple[float, float]) -> Found:
    """Re-run the stretch of a group of changes with smaller steps; recurse into what is
    still pending there.  `scale` (the sweep's extent in V and amplitude) measures every
    distance, at every depth.

    The re-run starts from the run's last saved orbit before the change, else from the
    run's own start `seed` (a sweep's seed file, whose UZ1 is its first orbit, or a
    `Restart`: a doubled branch's switch point), else from its first saved orbit after
    the change, going the other way.  A deeper round starts where its round did when its
    round saved nothing before what is still pending there."""
    lo, hi = group[0].lo, max(c.hi for c in group)
    v0, v1 = float(run.V[lo]), float(run.V[hi])
    what = " and ".join(_what(c) for c in group)

    def unresolved(reason: str) -> Found:
        ctx.tell(f"  {what} between V = {v0:.6g} and {v1:.6g} not located: {reason}")
        # a "near" change is only a suspicion, no count change: nothing to report
        return Found([], [], [c.unresolved(run, run_name, reason) for c in group if c.kind != "near"])

    if not ctx.ledger.take_rerun():
        return unresolved(f"the curve's budget of {MAX_RERUNS} re-runs is spent")
    # A restart goes the run's way with the run's sign of DS, from one of its labels as
    # from the seed (a backward sweep's label restarted with DS > 0 turns forward).
    sign = 1.0 if constants.DS > 0 else -1.0
    start_at = restart_before(run, lo, labels, solutions, as_restart(seed))
    backward = start_at is None
    if backward:
        # nothing before the change (a run whose first saved orbit lies past it): from the
        # first saved orbit after it, the other way
        start_at = restart_after(run, hi, labels, solutions)
        if start_at is None:
            return unresolved("the run saved no orbit on either side of it and has no start to restart from")
    origin, start = start_at
    dsmax = constants.DSMAX / REFINE_FACTOR
    nmx = int((abs(hi - start) + 1 if backward else hi - start + 1) * REFINE_FACTOR * STEP_MARGIN) + EXTRA_STEPS
    # AUTO stops locating a special point once the secant's correction is below EPSS (in
    # arclength, src/bvp.f90 LCSPBV): with steps near EPSS it would take the first guess,
    # so the tolerance shrinks with the step.
    epss = min(float(constants.settings.get("EPSS", 1e-6)), dsmax * EPSS_PER_STEP)
    way = -sign if backward else sign
    # `c` is the re-run as its own run (deeper rounds restart from its labels, ISW as the
    # run's); it starts from `origin` with the origin's own changes (a switch point's ISW)
    c = constants.with_(IRS=origin.label, DS=way * dsmax, DSMAX=dsmax, DSMIN=min(constants.DSMIN, dsmax / 100),
                        NMX=nmx, NPR=1, NTST=max(REFINE_NTST, int(constants.settings.get("NTST", 0))), EPSS=epss)
    lab, restart = origin.label, origin.solutions
    ctx.tell(f"{what} between V = {v0:.6g} and {v1:.6g}, no AUTO label: re-run {tag} "
             f"from label {lab}{' (after it, backward)' if backward else ''} with DSMAX = {dsmax:.3g}, "
             f"at most {nmx} steps")
    window = None
    for attempt in range(2):
        # AUTO may shorten its steps well below DSMAX near a sharp fold: a re-run that
        # spends its budget short of the bracket's end goes again with four times as many
        if attempt:
            nmx *= 4
            c = c.with_(NMX=nmx)
        try:
            result = run_constants(ctx, c.with_(**origin.changes), tag, restart=restart)
            sub = read_run(ctx, result, tag)
        except (AutoError, ParseError) as err:
            return unresolved(f"re-run {tag} failed: {str(err).splitlines()[0]}")
        window = _window(run, hi, lo, sub, scale) if backward else _window(run, lo, hi, sub, scale)
        if window is not None or len(sub.V) < nmx:
            break
    if window is None:
        return unresolved(f"re-run {tag} did not reach the bracket within {nmx} steps")
    j0, j1 = window
    account = account_run(sub, near_misses=False, rates=ctx.modal_rates)
    found = Found([e for e in account.events if j0 <= e.index <= j1],
                  [r for r in account.rejected if j0 <= _index_of(sub, r) <= j1], [])
    inner = group_changes([x for x in account.pending if j0 <= x.lo and x.hi <= j1])
    sub_labels = saved_labels(result.s)
    for k, g in enumerate(inner, start=1):
        if depth >= REFINE_DEPTH:
            for x in g:
                if x.kind == "near":       # no count change, only a multiplier near the circle
                    continue
                if x.kind == "pair":       # a label on target with no count change, at the finest steps
                    lab = x.label
                    found.rejected.append(RejectedLabel.of(x.label, _NO_COUNT_CHANGE))
                    continue
                (w0, w1), _ = x.bracket(sub)
                reason = f"still pending after {depth} rounds (DSMAX = {dsmax:.3g})"
                ctx.tell(f"  {x.kind} between V = {w0:.6g} and {w1:.6g} not located: {reason}")
                found.unresolved.append(x.unresolved(sub, tag, reason))
            continue
        # a deeper round may start where this one did: before everything of its run
        deeper = relocate(ctx, sub, g, tag, f"{tag}.{k}", c, result.s, sub_labels, origin, depth + 1, scale)
        found.events.extend(deeper.events)
        found.rejected.extend(deeper.rejected)
        found.unresolved.extend(deeper.unresolved)
    for x in group:
        if x.kind == "near":
            continue                      # nothing was claimed: what the re-run found, it found
        if x.kind == "pair":
            lab = x.label
            if not any(e.type == lab.type for e in found.events) and not found.unresolved:
                found.rejected.append(RejectedLabel.of(lab, _NO_COUNT_CHANGE + f" (re-run {tag})"))
        elif not any(_crossing_kind(e.type) == x.kind for e in found.events) \
                and not any(u.kind == x.kind for u in found.unresolved):
            # The finer run crosses nothing of this kind between the bracket's two orbits:
            # the coarser run's counts were off at one of them (its mesh or its step).
            (w0, w1), _ = x.bracket(run)
            fine = (sub.counts[j0], sub.counts[j1])
            found.rejected.append(x.refuted(run, run_name, f"count change {x.counts_before} -> {x.counts_after} between "
                                            f"V = {w0:.6g} and {w1:.6g} is not there in re-run {tag} (NTST "
                                            f"{c.settings['NTST']}, DSMAX {dsmax:.3g}: {fine[0]} -> {fine[1]})"))
            ctx.tell(f"  no {x.kind} there with finer steps and mesh: the coarser run's counts were off")
    if backward:
        # what the backward re-run found, in the run's direction
        found = Found([replace(e, counts_before=e.counts_after, counts_after=e.counts_before) for e in found.events],
                      found.rejected, [replace(u, V=u.V[::-1], amplitude=u.amplitude[::-1],
                                               counts_before=u.counts_after, counts_after=u.counts_before)
                                       for u in found.unresolved])
    found = Found(merge_events(found.events), found.rejected, list(dict.fromkeys(found.unresolved)))
    if found.events:
        ctx.tell("  located: " + ", ".join(f"{e.type} at V = {e.V:.6g}" for e in found.events))
    return found


_NO_COUNT_CHANGE = ("changes no count: the multipliers stay on one side of the unit circle on both sides of it, "
                    "also with smaller steps")


def _what(c: Change) -> str:
    if c.kind == "pair":
        return f"{c.label.type} label with no count change"
    if c.kind == "near":
        return f"a multiplier near the circle ({c.near_kind}?)"
    return c.kind


def _crossing_kind(event_type: str) -> str:
    return "LP" if event_type in ("LP", "BP") else event_type


def _index_of(run: ResonanceCurve, label: RejectedLabel) -> int:
    hits = np.flatnonzero((run.V == label.V) & (run.amplitude == label.amplitude))
    return int(hits[0]) if len(hits) else -1


def _window(run: ResonanceCurve, lo: int, hi: int, sub: ResonanceCurve,
            scale: tuple[float, float]) -> tuple[int, int] | None:
    """The re-run's points matching the run's orbits `lo` .. `hi`: (j0, j1), from the
    start of the re-run's segment nearest to orbit `lo` to the end of its segment nearest
    to `hi`; None when the re-run never comes within REACH_TOL of `hi`.  Distances are in
    units of `scale` (the sweep's extent in V and amplitude).

    Distances are to segments, not points: a re-run with a smaller DSMAX may still step
    past both orbits in one step.  Near a sharp fold the amplitude (a maximum over the
    mesh) scatters by ~1e-5 from step to step, so several segments can be about equally
    near one orbit: the window takes the first of those for `lo` and the last for `hi`."""
    if len(sub.V) < 2:
        return None
    sv, sa = scale

    def to_segments(k):
        return segment_distances(sub.V / sv, sub.amplitude / sa, (run.V[k] / sv, run.amplitude[k] / sa))

    d0 = to_segments(lo)
    j0 = int(np.flatnonzero(d0 <= d0.min() + WINDOW_SLACK)[0])
    d1 = to_segments(hi)[j0:]
    if d1.min() > REACH_TOL:
        return None
    j1 = j0 + int(np.flatnonzero(d1 <= d1.min() + WINDOW_SLACK)[-1]) + 1
    return j0, j1
