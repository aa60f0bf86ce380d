"""AUTO locates every stability change of a run: short re-runs with smaller steps.

`settle_run` takes one AUTO run (a sweep) and its account (`analysis.events`): labels
confirmed, labels rejected, count changes pending.  Each pending change is re-run by
AUTO from the nearest saved orbit before it, with DSMAX divided by REFINE_FACTOR and a
step budget that carries the run just past the change's bracket, writing every orbit
(NPR = 1) so that a deeper round can restart right before what is still pending.  A
change AUTO locates becomes an event between the bracket's two orbits; one that
REFINE_DEPTH rounds cannot locate is reported as unresolved, with its bracket.

A re-run is local: it starts at most NPR steps of the sweep before the change and takes
about REFINE_FACTOR times the steps of the bracket, never the rest of the curve (NOTES:
"a period doubling can be stepped over when a complex pair of multipliers reaches -1
within one step"; AUTO's own test function for flips looks only at the multiplier
nearest the unit circle, so a flip next to a fold needs steps small enough that the
flip's multiplier is the nearest one, src/periodic.f90 FNSPBV).
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from .analysis.events import Change, account_run, merge_events
from .analysis.resonance import Event, RejectedLabel, ResonanceCurve, Unresolved, resonance_curve
from .atomic import write_text_atomic
from .codegen.constants import AutoConstants, render_constants
from .fortfiles import ParseError, read_fort7, read_fort8, read_fort9
from .runner import AutoError, run_auto

# Re-runs use at least this many mesh intervals.  The sweep's NTST = 40 resolves the
# orbits well except at the largest amplitudes, where its multipliers can be wrong by
# 0.1 and its counts change where none changes (slider-crank M = 5, mu1 = 0.05, R1 = 0.1
# at amplitude 0.47: three +1 crossings with NTST 40 where NTST 80 shows one fold).
REFINE_NTST = 80
# Each round divides DSMAX by this; a change still pending after REFINE_DEPTH rounds
# (DSMAX / 512 of the sweep's) is unresolved.
REFINE_FACTOR = 8.0
REFINE_DEPTH = 3
# Steps a re-run may take: REFINE_FACTOR times the sweep's steps from the restart orbit
# to the far end of the bracket, times this margin (AUTO may shorten its steps further
# near a sharp fold), plus a few to pass the bracket.
STEP_MARGIN = 1.2
EXTRA_STEPS = 4
# At most this many re-runs for one curve (a stretch where the curve zig-zags at the
# scale of the steps could otherwise ask for many): the rest is reported unresolved.
MAX_RERUNS = 60
# Re-runs of one sweep's changes in parallel, this many at a time (one per core; a sweep
# over crank lengths runs its curves in parallel instead and passes workers=1).
RERUN_WORKERS = os.cpu_count() or 1
# A re-run reached a sweep orbit when it passes within this fraction of the run's extent
# in V and amplitude of it.
REACH_TOL = 2e-3
# Re-run points within this (same units) of the nearest one count as equally near.
WINDOW_SLACK = 2e-4


@dataclass
class Ledger:
    """What the AUTO runs of one curve cost: every run counts (the honest total).
    `seconds` adds up the runs' own wall times (re-runs in parallel overlap)."""

    runs: int = 0
    seconds: float = 0.0
    reruns: int = 0
    names: list = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def add(self, result) -> None:
        with self.lock:
            self.runs += 1
            self.seconds += result.seconds
            self.names.append(result.name)

    def take_rerun(self) -> bool:
        """Count one more re-run; False when the curve's budget (MAX_RERUNS) is spent."""
        with self.lock:
            if self.reruns >= MAX_RERUNS:
                return False
            self.reruns += 1
            return True


@dataclass(frozen=True)
class Found:
    events: list
    rejected: list
    unresolved: list


def write_constants(path: Path, constants: AutoConstants) -> Path:
    write_text_atomic(path, render_constants(constants))
    return path


def read_run(model, params: dict, result, source: str) -> ResonanceCurve:
    """One AUTO run as a curve of its own points, its labels as candidate events."""
    return resonance_curve(model.name, params, read_fort7(result.b), read_fort9(result.d),
                           continuation=model.entry.continuation, amplitude=model.layout.amplitude_name,
                           source=source)


def settle_run(model, params: dict, run: ResonanceCurve, result, constants: AutoConstants, raw: Path,
               say: Callable[[str], None], ledger: Ledger, seed: Path | None = None,
               workers: int | None = None) -> tuple[ResonanceCurve, int | None]:
    """The run with every event confirmed or located by AUTO, rejected labels and
    unresolved changes attached; and the index of a reversal (the run is cut there), or None.

    `seed` is the solutions file whose label UZ1 is the run's starting orbit (a restart
    before the run's first label).  The changes are independent: their re-runs go in
    parallel, `workers` at a time (default RERUN_WORKERS); each re-run's name says which
    change and round it is (``sweep.r3`` the third change, ``sweep.r3.1`` a deeper round
    of its first inner change), whatever order they finish in."""
    account = account_run(run)
    events, rejected, unresolved = list(account.events), list(account.rejected), []
    labels = _labels(result.s)
    base = result.name.split(".r")[0]

    def one(k_change):
        k, change = k_change
        return _relocate(model, params, run, change, result.name, f"{base}.r{k}", constants, result.s, labels, raw,
                         say, ledger, seed, 1)

    jobs = list(enumerate(account.pending, start=1))
    n = min(workers or RERUN_WORKERS, len(jobs))
    if n > 1:
        with ThreadPoolExecutor(max_workers=n) as pool:      # each job waits on its own AUTO process
            results = list(pool.map(one, jobs))
    else:
        results = [one(job) for job in jobs]
    for change, found in zip(account.pending, results):
        # located events lie between the bracket's two orbits of this run
        events += [replace(e, index=change.lo, between=True) for e in found.events]
        rejected += found.rejected
        unresolved += found.unresolved
    events = merge_events(sorted(events, key=lambda e: (e.index, e.between)))
    return run.with_events(events, rejected, unresolved), account.reversal


def _labels(solutions: Path) -> list[tuple[int, int]]:
    try:
        return sorted((abs(s.point), s.label) for s in read_fort8(solutions, allow_empty=True))
    except (OSError, ParseError):        # e.g. a run stopped at a NaN: restart from the seed only
        return []


def _relocate(model, params: dict, run: ResonanceCurve, change: Change, run_name: str, tag: str,
              constants: AutoConstants, solutions: Path, labels: list, raw: Path, say, ledger: Ledger,
              seed: Path | None, depth: int) -> Found:
    """Re-run the stretch of `change` with smaller steps; recurse into what is still pending."""
    (v0, v1), (a0, a1) = change.bracket(run)
    what = change.label.type + " pair" if change.kind == "pair" else change.kind

    def unresolved(reason: str) -> Found:
        say(f"[{model.name}]   {what} between V = {v0:.6g} and {v1:.6g} not located: {reason}")
        return Found([], [], [Unresolved(change.kind if change.kind != "pair" else change.label.type, (v0, v1),
                                         (a0, a1), change.counts_before, change.counts_after, run_name, reason)])

    if not ledger.take_rerun():
        return unresolved(f"the curve's budget of {MAX_RERUNS} re-runs is spent")
    before = [(p, lab) for p, lab in labels if p <= int(run.point[change.lo])]
    if before:
        (p0, lab), restart, sign = before[-1], solutions, 1.0       # a label keeps its run's direction
        start = int(np.flatnonzero(run.point == p0)[0]) if np.any(run.point == p0) else 0
    elif seed is not None and depth == 1:
        (p0, lab), restart, sign, start = (1, "UZ1"), seed, (1.0 if constants.DS > 0 else -1.0), 0
    else:
        return unresolved("no saved orbit before it to restart from")
    dsmax = constants.DSMAX / REFINE_FACTOR
    nmx = int((change.hi - start + 1) * REFINE_FACTOR * STEP_MARGIN) + EXTRA_STEPS
    c = constants.with_(IRS=lab, DS=sign * dsmax, DSMAX=dsmax, DSMIN=min(constants.DSMIN, dsmax / 100),
                        NMX=nmx, NPR=1, NTST=max(REFINE_NTST, int(constants.settings.get("NTST", 0))))
    say(f"[{model.name}] {what} between V = {v0:.6g} and {v1:.6g} without an AUTO label: re-run {tag} "
        f"from label {lab} with DSMAX = {dsmax:.3g}, at most {nmx} steps")
    try:
        result = run_auto(model.executable, write_constants(raw / f"c.in.{tag}", c), raw, tag, restart=restart)
        ledger.add(result)
        sub = read_run(model, params, result, tag)
    except (AutoError, ParseError) as err:
        return unresolved(f"re-run {tag} failed: {str(err).splitlines()[0]}")
    window = _window(run, change, sub)
    if window is None:
        return unresolved(f"re-run {tag} did not reach the bracket within {nmx} steps")
    j0, j1 = window
    account = account_run(sub)
    events = [e for e in account.events if j0 <= e.index <= j1]
    rejected = [r for r in account.rejected if j0 <= _index_of(sub, r) <= j1]
    found = Found(events, rejected, [])
    sub_labels = _labels(result.s)
    for k, inner in enumerate(account.pending, start=1):
        if not (j0 <= inner.lo and inner.hi <= j1):
            continue
        if depth >= REFINE_DEPTH:
            (w0, w1), (b0, b1) = inner.bracket(sub)
            if inner.kind == "pair":       # a label on target with no count change, at the finest steps
                lab = inner.label
                found.rejected.append(RejectedLabel(lab.type, lab.V, lab.amplitude, lab.source, lab.label,
                                                    _NO_COUNT_CHANGE, lab.critical_multiplier))
                continue
            reason = f"still pending after {depth} rounds (DSMAX = {dsmax:.3g})"
            say(f"[{model.name}]   {inner.kind} between V = {w0:.6g} and {w1:.6g} not located: {reason}")
            found.unresolved.append(Unresolved(inner.kind, (w0, w1), (b0, b1), inner.counts_before,
                                               inner.counts_after, tag, reason))
            continue
        deeper = _relocate(model, params, sub, inner, tag, f"{tag}.{k}", c, result.s, sub_labels, raw, say, ledger,
                           None, depth + 1)
        found.events.extend(deeper.events)
        found.rejected.extend(deeper.rejected)
        found.unresolved.extend(deeper.unresolved)
    if change.kind == "pair":
        lab = change.label
        if not any(e.type == lab.type for e in found.events) and not found.unresolved:
            found.rejected.append(RejectedLabel(lab.type, lab.V, lab.amplitude, lab.source, lab.label,
                                                _NO_COUNT_CHANGE + f" (re-run {tag})", lab.critical_multiplier))
    elif not any(_crossing_kind(e.type) == change.kind for e in found.events) \
            and not any(u.kind == change.kind for u in found.unresolved):
        kind = change.kind
        # The finer run crosses nothing of this kind between the bracket's two orbits: the
        # coarser run's counts were off at one of them (its mesh or its step).
        fine = (sub.counts[j0], sub.counts[j1])
        found.rejected.append(RejectedLabel(kind, v0, a0, run_name, 0,
                                            f"count change {change.counts_before} -> {change.counts_after} between "
                                            f"V = {v0:.6g} and {v1:.6g} is not there in re-run {tag} (NTST "
                                            f"{c.settings['NTST']}, DSMAX {dsmax:.3g}: {fine[0]} -> {fine[1]})"))
        say(f"[{model.name}]   no {kind} there with finer steps and mesh: the coarser run's counts were off")
    if found.events:
        say(f"[{model.name}]   located: " + ", ".join(f"{e.type} at V = {e.V:.6g}" for e in found.events))
    return found


_NO_COUNT_CHANGE = ("changes no count: the multipliers stay on one side of the unit circle on both sides of it, "
                    "also with smaller steps")


def _crossing_kind(event_type: str) -> str:
    return "LP" if event_type in ("LP", "BP") else event_type


def _index_of(run: ResonanceCurve, label: RejectedLabel) -> int:
    hits = np.flatnonzero((run.V == label.V) & (run.amplitude == label.amplitude))
    return int(hits[0]) if len(hits) else -1


def _window(run: ResonanceCurve, change: Change, sub: ResonanceCurve) -> tuple[int, int] | None:
    """The re-run's points matching the bracket: (j0, j1), from the start of the re-run's
    segment nearest to the run's orbit `lo` to the end of its segment nearest to `hi`;
    None when the re-run never comes within REACH_TOL of `hi`.

    Distances are to segments, not points: a re-run with a smaller DSMAX may still step
    past both orbits in one step.  Near a sharp fold the amplitude (a maximum over the
    mesh) scatters by ~1e-5 from step to step, so several segments can be about equally
    near one orbit: the window takes the first of those for `lo` and the last for `hi`."""
    if len(sub.V) < 2:
        return None
    sv = max(float(np.ptp(run.V)), 1e-12)
    sa = max(float(np.ptp(run.amplitude)), 1e-12)
    xy = np.column_stack([sub.V / sv, sub.amplitude / sa])
    a, ab = xy[:-1], xy[1:] - xy[:-1]

    def to_segments(k):
        p = np.array([run.V[k] / sv, run.amplitude[k] / sa])
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
        return np.linalg.norm(a + t[:, None] * ab - p, axis=1)

    d0 = to_segments(change.lo)
    j0 = int(np.flatnonzero(d0 <= d0.min() + WINDOW_SLACK)[0])
    d1 = to_segments(change.hi)[j0:]
    if d1.min() > REACH_TOL:
        return None
    j1 = j0 + int(np.flatnonzero(d1 <= d1.min() + WINDOW_SLACK)[-1]) + 1
    return j0, j1
